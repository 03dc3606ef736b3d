# Latency-tolerance study, factor 1 continued: where the NMPC's tolerance ends. latency.yaml
# finds every estimator at 100 % with the NMPC up to its 6 frames, so this sweep carries the NMPC
# cells on to 8, 10, 13 and 16 frames (240-480 ms) with the same 20 paired starts and
# turbulence seeds: 4 x 1 x 4 x 20 = 320 runs. It differs from latency.yaml only in name:, the
# latency and controller lists and observer.ekf.history_s (the filter must reach back 480 ms).
name: latency_long
base: ../../thesis/nmpc.yaml
set:
  duration_s: 20
  camera: {width: 700, height: 700, pixel_size_m: 5.6e-6}
  initial.velocity_ned: [0, 0, 0]
  observer.ekf.history_s: 1.0
  drag: {enabled: true}
  wind:
    dryden: {enabled: true, altitude_m: 3, wind_speed_20ft_mps: 7.7}
grid:
  camera.latency_frames: [8, 10, 13, 16]
  controller.type: [nmpc]
cases:
  estimator:
    - {name: high_gain, set: {observer.type: high_gain}}
    - {name: delay_compensated, set: {observer.type: high_gain_delay_compensated}}
    - {name: ekf, set: {observer.type: ekf}}
    - {name: true_velocity, set: {observer.type: high_gain, observer.velocity_source: "true"}}
random:
  initial.position_ned:
    - {uniform: [-1.0, 1.0]}
    - {uniform: [-1.0, 1.0]}
    - {uniform: [-3.0, -2.0]}
  initial.euler_rpy:
    - {uniform: [-0.05, 0.05]}
    - {uniform: [-0.05, 0.05]}
    - {uniform: [-0.5, 0.5]}
  seed: {uniform: [100000, 999000]}   # 6 significant digits: an integer in the text
require:
  target_in_image: {margin: 0.04}
count: 20
seed: 2025
digits: 6
