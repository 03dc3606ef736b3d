# Monte Carlo robustness study: the explicit MPC + yaw law K_psi = 2 with switching (thesis §3.8.4)
# from 200 random initial poses in Dryden turbulence. robustness_nmpc.yaml,
# robustness_nmpc_adaptive.yaml and robustness_empc.yaml differ only in base: and duration_s:
# (one sweep file cannot select three controller configurations without an invalid
# empc + adjustment-law combination); their random: section, count and seed are identical, so
# run rNNNN starts from the same pose with the same turbulence seed for every controller.
#
# Envelope (the whole board in the image at the start, with margin): the camera looks straight
# down (initial roll = pitch = 0) with the thesis field of view, half-angle atan(0.7) = 35 deg
# (700 px x 5.6e-6 m = 3.92 mm sensor, lambda = 2.8 mm), so at height h the image covers
# |x|, |y| <= 0.7 h on the ground. The 0.8 x 0.6 m board rotated by |yaw| <= 0.5 rad extends at
# most 0.4 cos 0.5 + 0.3 sin 0.5 = 0.495 m from its centre along either image axis. Keeping it
# inside 90 % of the half-image at the lowest height (1.5 m): |x|, |y| <= 0.9 * 0.7 * 1.5 - 0.495
# = 0.45 m -> sampled in [-0.44, 0.44] m, independently of the height (the sampler has no
# height-dependent bounds). Height h = -z in [1.5, 3.5] m, yaw in [-0.5, 0.5] rad.
# Wind: Dryden turbulence W20 = 7.7 m/s (MIL-HDBK-1797 low altitude, 3 m) with quadratic drag,
# no mean wind; the scenario seed (drawn per run, 6-digit integer) changes the turbulence.
# Reduced resolution, same field of view: 700 x 700 px, 5.6e-6 m pixels.
#   build/ibvs batch scenarios/sweeps/robustness_empc.yaml --out /tmp/mc/empc --jobs 2
#   scripts/mc_report.py scenarios/sweeps/robustness/report.md /tmp/mc/nmpc /tmp/mc/nmpc_adaptive /tmp/mc/empc
name: robustness_empc
base: ../thesis/empc.yaml
set:
  duration_s: 25
  camera: {width: 700, height: 700, pixel_size_m: 5.6e-6}
  drag: {enabled: true}
  wind:
    dryden: {enabled: true, altitude_m: 3, wind_speed_20ft_mps: 7.7}
random:
  initial.position_ned:
    - {uniform: [-0.44, 0.44]}
    - {uniform: [-0.44, 0.44]}
    - {uniform: [-3.5, -1.5]}
  initial.euler_rpy: [0, 0, {uniform: [-0.5, 0.5]}]
  seed: {uniform: [100000, 999000]}   # 6 significant digits: an integer in the text
count: 200
seed: 2024
digits: 6
