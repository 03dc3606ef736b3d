# Latency-tolerance study, factor 1 of 3: camera latency. camera.latency_frames 0..6 (0-180 ms at
# the 33.3-Hz camera, rates.outer_period_s = 0.03 s) x controller (grid: nmpc, empc) x estimator
# (cases: high_gain, delay_compensated, ekf, true_velocity), each cell over the same 20 random
# starts with the same turbulence seeds (paired): 7 x 2 x 4 x 20 = 1120 runs.
# latency.yaml, drops.yaml and rate.yaml differ only in name:, the factor's set:/grid: lines and
# these comments; base:, the rest of set:, cases:, random:, require:, count, seed and digits are
# identical, so run k of every cell starts from the same state in the same turbulence
# (tests/unit/batch/test_sweep.cpp SweepFiles.LatencyStudySweepsArePairedAndValid).
# Nominal set-up: the thesis NMPC scenario (controller.type switches to the default EMPC, whose
# defaults are the thesis EMPC's) at 700 x 700 px with the thesis field of view (5.6e-6 m
# pixels), 20 s, quadratic drag, Dryden turbulence W20 = 7.7 m/s (as robustness_nmpc.yaml).
# Starts: a moderate envelope around the thesis start that every method should manage without
# delay: north/east in [-1, 1] m, height 2-3 m, yaw +-0.5 rad, roll/pitch +-0.05 rad, at rest,
# the whole board at least 20 px inside the image (require:).
# Commands, run counts and the report: README.md next to this file.
name: latency
base: ../../thesis/nmpc.yaml
set:
  duration_s: 20
  camera: {width: 700, height: 700, pixel_size_m: 5.6e-6}
  initial.velocity_ned: [0, 0, 0]
  drag: {enabled: true}
  wind:
    dryden: {enabled: true, altitude_m: 3, wind_speed_20ft_mps: 7.7}
grid:
  camera.latency_frames: [0, 1, 2, 3, 4, 5, 6]
  controller.type: [nmpc, empc]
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
