# The same start as nmpc_adaptive_edge_start.yaml with the thesis-era lost-target behaviour
# (hold the last command 0.5 s, then hover open loop) and the observer predicting through the
# whole gap: the vehicle keeps falling and hits the ground at 2.47 m/s. The safety monitor ends
# the run there (safety.on_crash: stop) and metrics.json says outcome crashed.
name: recovery_thesis_policy_crash
duration_s: 20
seed: 1
initial: {position_ned: [0.8, -0.9, -2.5], euler_rpy: [0, 0, 0.5]}
camera: {width: 700, height: 700, focal_length_m: 2.8e-3, pixel_size_m: 5.6e-6}
observer: {gap_reset_s: 0}
controller:
  type: nmpc
  lost_target: {policy: thesis}
  nmpc: {Np: 10, Nc: 1, q_diag: [10, 10, 10, 1, 1, 1, 1], r_diag: [0, 0, 0, 0]}
  fov_adjustment:
    enabled: true
    p: 10
    q: 5
    boundary: 0               # 0 = the image border (half the shorter side)
    roll_max_initial_rad: 0.3
    pitch_max_initial_rad: 0.3
    average_with_previous: true
