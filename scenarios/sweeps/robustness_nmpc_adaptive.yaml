# Monte Carlo robustness study: the NMPC with the adjustment law (3.27)-(3.29), initial bounds 0.3 rad (thesis §3.8.3)
# from 1000 random starts in Dryden turbulence, drawn uniformly over the whole set of starts
# where the entire board is in the image. robustness_nmpc.yaml, robustness_nmpc_adaptive.yaml and
# robustness_empc.yaml differ only in name:, base:, duration_s: and controller: (one sweep file
# cannot select three controller configurations without an invalid empc + adjustment-law
# combination); their random:, require:, count and seed are identical, so run rNNNN starts from
# the same state with the same turbulence seed for every controller (paired comparison).
#
# Envelope: height h = -z in [1.5, 3.5] m; roll, pitch in [-0.15, 0.15] rad; yaw in [-1.2, 1.2]
# rad; initial velocity in the ball |v| <= 1 m/s (uniform in the box [-1, 1]^3, kept when
# max_norm <= 1: acceptance pi/6 = 52 %). North/east: the camera has the thesis field of view,
# half-angle atan(0.7) = 35 deg (700 px x 5.6e-6 m = 3.92 mm sensor, lambda = 2.8 mm), so looking
# straight down from 3.5 m the image covers a square of half-width 0.7 * 3.5 = 2.45 m on the
# ground; rotated by yaw 45 deg its corner reaches 2.45 * sqrt(2) = 3.46 m along n1 or n2, and a
# 0.15 rad tilt moves the footprint by up to 3.5 * (tan(atan(0.7) + 0.15) - 0.7) = 0.88 m. A
# Monte Carlo estimate of the accepted set (4e6 draws, /usr/bin/python3 with the projection of
# require: target_in_image) gives max |n|, |e| = 3.92 m and none outside +-4 m, so north/east are
# sampled in the box [-4, 4] m, which contains the whole set. require: target_in_image keeps a
# draw when the four board corners (0.8 x 0.6 m) project at least 0.02 (10 px) inside the image at the
# initial pose (position, attitude, camera offset; src/batch/sweep.hpp TargetImageMarginPx);
# about 11 % of the position/attitude draws pass, so a sample takes about 17 draws (both
# requirements). The accepted starts are uniform over the set, which is larger at greater height:
# about 8 / 17 / 30 / 45 % of them in the height bands 1.5-2 / 2-2.5 / 2.5-3 / 3-3.5 m, median
# horizontal offset 1.2 m (p90 2.1 m).
# Wind: Dryden turbulence W20 = 7.7 m/s (MIL-HDBK-1797 low altitude, 3 m) with quadratic drag,
# no mean wind; the scenario seed (drawn per run, 6-digit integer) changes the turbulence.
# Reduced resolution, same field of view: 700 x 700 px, 5.6e-6 m pixels.
# Commands and report: scenarios/sweeps/robustness/README.md.
name: robustness_nmpc_adaptive
base: ../thesis/nmpc_adaptive.yaml
set:
  duration_s: 20
  camera: {width: 700, height: 700, pixel_size_m: 5.6e-6}
  drag: {enabled: true}
  controller: {nmpc: {disturbance: {enabled: false}}}   # offset-free prediction off (the thesis NMPC)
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
