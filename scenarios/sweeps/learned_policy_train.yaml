# Starts of the learned-policy baseline (scripts/examples/learned_policy.py, src/python/README.md):
# the thesis NMPC scenario (thesis/nmpc.yaml, roll and pitch bounded at 0.1 rad, no wind) from
# random starts at rest whose whole board is in the start image and in a level camera's image at
# the start position (require target_in_image level: true). learned_policy_train.yaml (seed 3401)
# gives the demonstration starts, learned_policy_test.yaml (seed 3402) the held-out ones; they
# differ only in name, count and seed. 240 x 240 px with the thesis field of view (the acceptance
# is in normalised image units, so it is the same at every resolution with that field of view).
# Envelope: north/east in [-2.5, 2.5] m, height 1.5-3.5 m, roll/pitch +-0.1 rad, yaw +-1 rad.
name: learned_policy_train
base: ../thesis/nmpc.yaml
set:
  duration_s: 20
  camera: {width: 240, height: 240, pixel_size_m: 1.63333e-5}
random:
  initial.position_ned:
    - {uniform: [-2.5, 2.5]}
    - {uniform: [-2.5, 2.5]}
    - {uniform: [-3.5, -1.5]}
  initial.euler_rpy:
    - {uniform: [-0.1, 0.1]}
    - {uniform: [-0.1, 0.1]}
    - {uniform: [-1.0, 1.0]}
require:
  target_in_image: {margin: 0.02, level: true}
count: 64
seed: 3401
digits: 6
