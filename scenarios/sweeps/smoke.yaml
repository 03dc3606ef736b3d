# Smoke sweep: 8 short runs of the thesis NMPC set-up at reduced resolution —
# 2 controllers (grid) x 4 random initial positions (the same 4 for both controllers).
# 240x240 px with 1.633e-5 m pixels keeps the thesis field of view (fovy = 69.98°); at
# 160x160 (2.45e-5 m) the 0.05-m discs are ~2 px wide from 3 m and the target is not detected.
# Run ids r0000..r0003 are nmpc, r0004..r0007 empc (index = grid combination * count + sample).
#   build/ibvs batch scenarios/sweeps/smoke.yaml --out out/smoke
base: ../thesis/nmpc.yaml
set:
  duration_s: 2
  camera: {width: 240, height: 240, pixel_size_m: 1.633e-5}
grid:
  controller.type: [nmpc, empc]
random:
  initial.position_ned:
    - {uniform: [-1.0, 0.6]}
    - {uniform: [-0.6, 0.6]}
    - {uniform: [-3.0, -2.2]}
count: 4
seed: 7
