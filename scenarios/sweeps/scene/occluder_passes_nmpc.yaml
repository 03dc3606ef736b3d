# Occluder passes nobody tuned for: the thesis NMPC set-up (thesis/nmpc.yaml) at 700 x 700 px (the
# 2800-px field of view) from the thesis start in the lab preset, with the dark bar crossing over
# the board at a random height (0.2-0.8 m: below the camera's final 1 m), speed (0.2-1.2 m/s),
# time over the board's centre (1-14 s: during the approach and after convergence) and direction
# of travel (0-360 deg from n1 towards n2, the bar's long axis across it). 30 seeded passes; the
# same samples as occluder_passes_empc.yaml. The check: frames_wrong_points = 0 in every run
# (summary.csv), and the lost frames (frames_target_lost) the passes cost.
#   build/ibvs batch scenarios/sweeps/scene/occluder_passes_nmpc.yaml --out OUT --jobs 2
name: occluder_passes_nmpc
base: ../../thesis/nmpc.yaml
set:
  camera: {width: 700, height: 700, pixel_size_m: 5.6e-6}
  scene.preset: lab
  scene.occluder.enabled: true
random:
  scene.occluder.height_m: {uniform: [0.2, 0.8]}
  scene.occluder.speed_mps: {uniform: [0.2, 1.2]}
  scene.occluder.pass_s: {uniform: [1, 14]}
  scene.occluder.direction_deg: {uniform: [0, 360]}
count: 30
seed: 2027
digits: 4
