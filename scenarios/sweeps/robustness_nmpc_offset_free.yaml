# robustness_nmpc.yaml (the same starts, seeds and turbulence: paired) with the offset-free
# prediction (controller.nmpc.disturbance): the NMPC estimates the disturbance acceleration and
# predicts with it, which removes the 8-11 cm offset turbulence leaves without integral action
# (README "Offset-free NMPC"; both configurations in scenarios/sweeps/robustness/README.md).
name: robustness_nmpc_offset_free
base: ../thesis/nmpc.yaml
set:
  duration_s: 20
  camera: {width: 700, height: 700, pixel_size_m: 5.6e-6}
  drag: {enabled: true}
  controller: {nmpc: {disturbance: {enabled: true}}}   # offset-free prediction on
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
  target_in_image: {margin_px: 10}
  max_norm: {initial.velocity_ned: 1.0}
count: 1000
seed: 2024
digits: 6
