# Thesis §4.4.1: the Parrot Bebop 2 experiment with NMPC, in simulation.
# - Vehicle: 0.5 kg; the thesis gives no inertia: diag(2.2e-3, 3.0e-3, 4.8e-3) kg m² is a
#   plausible value for a 0.5-kg, 0.33-m-diagonal airframe (published Bebop 2 identifications
#   are of this order); arm 0.12 m, thrust-to-weight 2.
# - Camera: 856×480 with the calibrated intrinsics (4.3): fx = 535.32, fy = 525.75,
#   (cx, cy) = (434.46, 238.34) px (λ = 2.8 mm is nominal: only λ/pixel matters); mounted
#   d = (0.12, 0, 0) m ahead of the COG, compensated with (4.9).
# - Z* = 1.35 m. a* is computed from the target geometry (the thesis measured 5.5e-8 with its
#   own λ units).
# - NMPC: 4-s horizon in 1-s steps (Np = Nc = 4), the first input applied for 0.1 s (controller
#   period 0.1 s), Q = diag(200, 200, 200, 2, 10, 10, 10), R = I; (3.25)–(3.26) replaced by the
#   boxes |s1|, |s2| ≤ 2, |s3| ≤ 5, |s4| ≤ 3.14, |v| ≤ 0.5 m/s, |ψ̇| ≤ 0.06 rad/s, |f| ≤ 2 m/s².
# - Velocity: the observer was not deployed in the experiment (§4.4): the controller uses the
#   true velocity in V, standing in for the drone's own estimate.
# - Termination when (x − x_ref)ᵀ Q (x − x_ref) < 0.8, then an automatic landing.
name: bebop_nmpc
duration_s: 40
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
  principal_offset_col_px: 6.96    # 434.46 − (856 − 1)/2
  principal_offset_row_px: -1.16   # 238.34 − (480 − 1)/2
  offset_body_m: [0.12, 0, 0]
perception: {mode: rendered, offset_compensation: approx}
observer: {velocity_source: "true"}
controller:
  type: nmpc
  z_star_m: 1.35
  termination_weighted_error: 0.8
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
