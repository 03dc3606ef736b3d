# Thesis §4.4.2: the Bebop 2 experiment with the explicit MPC, in simulation. Vehicle, camera
# (856×480, intrinsics (4.3), offset d = (0.12, 0, 0) m with (4.9)), Z* = 1.35 m and the true
# velocity as in experiment/bebop_nmpc.yaml; the EMPC settings of §3.8.4 with K_ψ = 10; the
# yaw regulator is switched on when the weighted state error (the six EMPC states) falls below
# 0.1 (§4.4.2: switch_rule weighted_state, unfiltered, stated below).
name: bebop_empc
duration_s: 30
seed: 1
rates: {physics_dt_s: 0.001, inner_period_s: 0.002, outer_period_s: 0.1}
vehicle:
  mass_kg: 0.5
  inertia_diag_kgm2: [0.0022, 0.0030, 0.0048]
  arm_length_m: 0.12
  yaw_moment_per_thrust_m: 0.012
  rotor_thrust_max_N: 2.45
initial: {position_ned: [-0.5, -0.3, -2.0], euler_rpy: [0, 0, 0.3]}
camera:
  width: 856
  height: 480
  focal_length_m: 2.8e-3
  pixel_size_m: 5.230516326e-6     # λ / 535.32
  pixel_height_m: 5.325749643e-6   # λ / 525.75
  principal_offset_col_px: 6.96
  principal_offset_row_px: -1.16
  offset_body_m: [0.12, 0, 0]
perception: {mode: rendered, offset_compensation: approx}
observer: {velocity_source: "true"}
controller:
  type: empc
  z_star_m: 1.35
  empc:
    prediction_step_s: 0.5
    horizon_steps: 10
    q_diag: [100, 100, 100, 10, 10, 10]
    r_diag: [1, 1, 1]
    form: separated
    yaw_gain: 10
    switch_rule: weighted_state      # §4.4.2's rule (the default is position)
    switch_filter_time_constant_s: 0
    switch_to_yaw_below: 0.1
    switch_back_above: 1.0
    yaw_tolerance_rad: 0.01
    yaw_retrigger_rad: 0.03
