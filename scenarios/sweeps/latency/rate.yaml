# Latency-tolerance study, factor 3 of 3: controller loop rate. controller.delay.mode rate with
# controller.delay.loop_rate_hz 33, 10, 5.4, 1.8 at camera.latency_frames 2 (60 ms) x controller
# (grid: nmpc, empc) x estimator (cases: high_gain, delay_compensated, ekf, true_velocity), each
# cell over the same 20 random starts with the same turbulence seeds (paired): 4 x 2 x 4 x 20 =
# 640 runs. Mode rate runs the controller every n = round(1 / (rate * 0.03 s)) camera frames and
# applies its command one loop period (n frames) later (src/sim/command_queue.hpp): 33 Hz -> n = 1
# (every frame, 33.3 Hz, +30 ms), 10 -> 3 (11.1 Hz, +90 ms), 5.4 -> 6 (5.56 Hz, +180 ms),
# 1.8 -> 19 (1.75 Hz, +570 ms; the thesis's 1.8 Hz NMPC and 5.4 Hz EMPC experiments). 33 Hz is
# the fastest level in mode rate rather than mode none: mode none is every frame with no
# computation delay — latency.yaml's cells at latency_frames 2 — and would mix two changes
# (rate and the one-period delay) into the first step of this factor.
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
name: rate
base: ../../thesis/nmpc.yaml
set:
  duration_s: 20
  camera: {width: 700, height: 700, pixel_size_m: 5.6e-6}
  initial.velocity_ned: [0, 0, 0]
  camera.latency_frames: 2
  controller.delay.mode: rate
  drag: {enabled: true}
  wind:
    dryden: {enabled: true, altitude_m: 3, wind_speed_20ft_mps: 7.7}
grid:
  controller.delay.loop_rate_hz: [33, 10, 5.4, 1.8]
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
