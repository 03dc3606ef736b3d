# Starts with the board cut by the image border: the thesis EMPC set-up (thesis/empc.yaml) at
# 700 x 700 px (the 2800-px field of view) in the lab preset, from random starts (1.5-3 m high,
# up to 2.5 m off the board's centre, tilted up to 0.1 rad, yawed up to 0.6 rad) drawn again until a
# board corner is outside the start image while every disc centre is at least 15 px inside it
# (require: board_cut_by_border). 30 seeded starts; the same samples as border_cut_starts_nmpc.yaml.
# The check: frames_wrong_points = 0 in every run (summary.csv), and the lost frames.
#   build/ibvs batch scenarios/sweeps/scene/border_cut_starts_empc.yaml --out OUT --jobs 2
name: border_cut_starts_empc
base: ../../thesis/empc.yaml
set:
  camera: {width: 700, height: 700, pixel_size_m: 5.6e-6}
  scene.preset: lab
random:
  initial.position_ned: [{uniform: [-2.5, 2.5]}, {uniform: [-2.5, 2.5]}, {uniform: [-3, -1.5]}]
  initial.euler_rpy: [{uniform: [-0.1, 0.1]}, {uniform: [-0.1, 0.1]}, {uniform: [-0.6, 0.6]}]
require:
  board_cut_by_border: {disc_margin: 0.03}   # 15 px at 700 x 700
count: 30
seed: 2028
digits: 4
