# Thesis §3.8.3: the NMPC of §3.8.2 with the roll/pitch constraints adjustment law
# (3.27)–(3.29): φmax, θmax = 0.3 rad / SF, SF from the largest real-image point coordinate
# (boundary = half the image side, 1400 px; p = 10, q = 5), averaged with the previous value
# (thesis Fig. 3.10–3.11).
name: thesis_nmpc_adaptive
duration_s: 20
seed: 1
initial: {position_ned: [-1, -0.6, -3], euler_rpy: [0, 0, -0.174]}
camera: {width: 2800, height: 2800, focal_length_m: 2.8e-3, pixel_size_m: 1.4e-6}
controller:
  type: nmpc
  nmpc: {Np: 10, Nc: 1, q_diag: [10, 10, 10, 1, 1, 1, 1], r_diag: [0, 0, 0, 0]}
  fov_adjustment:
    enabled: true
    p: 10
    q: 5
    boundary: 0               # 0 = the image border (half the shorter side): 1400 px at 2800 px
    roll_max_initial_rad: 0.3
    pitch_max_initial_rad: 0.3
    average_with_previous: true
