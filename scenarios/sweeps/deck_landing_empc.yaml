# Landing on a moving deck (issue 17): scenarios/moving/empc_deck_landing.yaml (the deck heaves
# 0.2 m at 0.2 Hz, rolls 5 deg at 0.1 Hz and pitches 2 deg, 0.5 m above the ground) from 100
# random starts above it, in Dryden turbulence with quadratic drag; the seed (one per run)
# changes the turbulence. The issue's goal: lateral touchdown error <= 10 cm and relative
# vertical speed <= 0.5 m/s in >= 95 % of the runs (scenarios/moving/README.md: the numbers, and
# scripts/deck_landing_report.py, which checks them).
name: deck_landing_empc
base: ../moving/empc_deck_landing.yaml
set:
  duration_s: 20
  drag: {enabled: true}
  wind:
    dryden: {enabled: true, altitude_m: 3, wind_speed_20ft_mps: 7.7}
random:
  initial.position_ned:
    - {uniform: [-0.4, 0.4]}
    - {uniform: [-0.4, 0.4]}
    - {uniform: [-3.0, -2.0]}
  initial.euler_rpy:
    - {uniform: [-0.05, 0.05]}
    - {uniform: [-0.05, 0.05]}
    - {uniform: [-0.5, 0.5]}
  seed: {uniform: [100000, 999000]}   # 6 significant digits: an integer in the text
count: 100
seed: 17
digits: 6
