# Monte Carlo robustness study: the perception-aware NMPC (controller.nmpc.visibility, 1-s
# horizon of 10 x 0.1 s with the terminal level-view row, tilt limits 0.35 rad), the starts,
# turbulence and settings of robustness_nmpc.yaml (paired; see there).
name: robustness_nmpc_visibility
base: ../thesis/nmpc_visibility.yaml
set:
  duration_s: 20
  camera: {width: 700, height: 700, pixel_size_m: 5.6e-6}
  drag: {enabled: true}
  controller:
    nmpc:
      disturbance: {enabled: false}   # offset-free prediction off (the thesis NMPC; on: robustness_nmpc_visibility_level_offset_free.yaml)
  wind:
    dryden: {enabled: true, altitude_m: 3, wind_speed_20ft_mps: 7.7}
random:
  initial.position_ned:
    - {uniform: [-4.0, 4.0]}
    - {uniform: [-4.0, 4.0]}
    - {uniform: [-3.5, -1.5]}
  initial.euler_rpy:
    - {uniform: [-0.15, 0.15]}
    - {uniform: [-0.15, 0.15]}
    - {uniform: [-1.2, 1.2]}
  initial.velocity_ned:
    - {uniform: [-1.0, 1.0]}
    - {uniform: [-1.0, 1.0]}
    - {uniform: [-1.0, 1.0]}
  seed: {uniform: [100000, 999000]}   # 6 significant digits: an integer in the text
require:
  target_in_image: {margin: 0.02}
  max_norm: {initial.velocity_ned: 1.0}
count: 1000
seed: 2024
digits: 6
