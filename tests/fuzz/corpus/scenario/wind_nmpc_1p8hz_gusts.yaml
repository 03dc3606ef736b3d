# The thesis's claim (§4.4.2): the faster EMPC loop (5.4 Hz) rejects wind gusts better than the
# slower NMPC loop (1.8 Hz). This pair runs the Bebop set-up of §4.4 hovering at the desired
# pose (1.35 m above the target) with the same three lateral/longitudinal 1-cosine gusts; each
# controller runs at its experimental rate (controller.delay.mode = rate: a frame is processed
# for one loop period, the command then held). Camera at 50 Hz, so 1.8 Hz = every 28th frame.
# Compare max_position_deviation_after_convergence_m and gust_recovery_s with empc_5p4hz_gusts.
name: wind_nmpc_1p8hz_gusts
duration_s: 30
seed: 1
rates: {physics_dt_s: 0.001, inner_period_s: 0.002, outer_period_s: 0.02}
vehicle:
  mass_kg: 0.5
  inertia_diag_kgm2: [0.0022, 0.0030, 0.0048]
  arm_length_m: 0.12
  yaw_moment_per_thrust_m: 0.012
  rotor_thrust_max_N: 2.45
initial: {position_ned: [0, 0, -1.35], euler_rpy: [0, 0, 0]}
camera:
  width: 856
  height: 480
  focal_length_m: 2.8e-3
  pixel_size_m: 5.230516326e-6
  pixel_height_m: 5.325749643e-6
  principal_offset_col_px: 6.96
  principal_offset_row_px: -1.16
  offset_body_m: [0.12, 0, 0]
perception: {mode: rendered, offset_compensation: approx}
observer: {velocity_source: "true"}
drag: {enabled: true}
wind:
  gusts:
    - {amplitude_mps: 1.5, direction_ned: [0, 1, 0], start_s: 5, duration_s: 3}
    - {amplitude_mps: 1.5, direction_ned: [1, 0, 0], start_s: 13, duration_s: 3}
    - {amplitude_mps: 1.5, direction_ned: [0, -1, 0], start_s: 21, duration_s: 3}
controller:
  type: nmpc
  z_star_m: 1.35
  delay: {mode: rate, loop_rate_hz: 1.8}
  nmpc:
    Np: 4
    Nc: 4
    prediction_step_s: 1.0
    q_diag: [200, 200, 200, 2, 10, 10, 10]
    r_diag: [1, 1, 1, 1]
    tilt_constraints: false
    thrust_constraints: false
    yaw_rate_max_radps: 0.06
    state_min: [-2, -2, -5, -3.14, -0.5, -0.5, -0.5]
    state_max: [2, 2, 5, 3.14, 0.5, 0.5, 0.5]
    input_min: [-0.06, -2, -2, -2]
    input_max: [0.06, 2, 2, 2]
    warm_start_shift: 0
