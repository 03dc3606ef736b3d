# Issue 13's start: the NMPC with the adjustment law (thesis §3.8.3) at 700 x 700 px (thesis
# field of view) from a start at 2.5 m where the whole board is in the image. The first NMPC
# steps dive and tilt the board out of the image; the recover law (controller.lost_target)
# brakes, re-acquires at the border, centres it, and hands back. With
# --set controller.lost_target.policy=thesis --set observer.gap_reset_s=0 the vehicle falls to
# the ground at 2.47 m/s (outcome crashed).
name: recovery_nmpc_adaptive_edge_start
duration_s: 20
seed: 1
initial: {position_ned: [0.8, -0.9, -2.5], euler_rpy: [0, 0, 0.5]}
camera: {width: 700, height: 700, focal_length_m: 2.8e-3, pixel_size_m: 5.6e-6}
controller:
  type: nmpc
  nmpc: {Np: 10, Nc: 1, q_diag: [10, 10, 10, 1, 1, 1, 1], r_diag: [0, 0, 0, 0]}
  fov_adjustment:
    enabled: true
    p: 10
    q: 5
    boundary: 0               # 0 = the image border (half the shorter side): 350 px at 700 px
    roll_max_initial_rad: 0.3
    pitch_max_initial_rad: 0.3
    average_with_previous: true
