# Thesis §3.8.2 with the perception-aware NMPC and move blocking (issue 16):
# thesis/nmpc_visibility.yaml with two inputs of 0.5 s each (Nc 2, move_block_stages 5) instead
# of one held over the 1-s horizon. The plan can descend and then brake, which halves the
# convergence time from the thesis start (2.49 s vs 4.68 s at 700 x 700); over the envelope it
# succeeds more often (97/100 vs 93/100) and loses the target in 4 runs (vs 3): README
# "Perception-aware NMPC".
# Keys not listed keep their defaults (`build/ibvs resolve FILE` prints every key).
name: thesis_nmpc_visibility_blocked
duration_s: 20
seed: 1
rates: {physics_dt_s: 0.001, inner_period_s: 0.003, outer_period_s: 0.03}   # inner = Ts/10
vehicle: {mass_kg: 1.2, inertia_diag_kgm2: [0.013, 0.013, 0.023], gravity_mps2: 9.8}
initial:
  position_ned: [-1, -0.6, -3]
  euler_rpy: [0, 0, -0.174]
  velocity_ned: [0, 0, 0]
camera: {width: 2800, height: 2800, focal_length_m: 2.8e-3, pixel_size_m: 1.4e-6}
perception: {mode: rendered}
observer: {epsilon: 0.01, alpha1: [10, 10, 10], alpha2: [9, 9, 9], init: first_measurement}
controller:
  type: nmpc
  z_star_m: 1
  nmpc:
    Np: 10                   # a 1-s horizon: with 0.3 s (Np 10, 0.03 s) the plan from an edge
    Nc: 2                    # start tilts away from the target to keep it in view, and flies off
    move_block_stages: 5     # input 0 on stages 0-4, input 1 on 5-9
    prediction_step_s: 0.1   # 10 x 0.1 s: half the stage rows of 20 x 0.05 s, so the terminal
                             # row weighs more (scenarios/sweeps/robustness/visibility/README.md: the trade-off)
    warm_start_shift: 0      # the 0.1-s stages do not move by a 0.03-s step: start from the plan
    q_diag: [10, 10, 10, 1, 1, 1, 1]
    r_diag: [0, 0, 0, 0]
    roll_max_rad: 0.35
    pitch_max_rad: 0.35
    yaw_rate_max_radps: 0.4
    thrust_min_mg: 0.5
    thrust_max_mg: 1.5
    # Image lengths in normalised units (pixels / fx; fx = 2000 px here, 500 px at 700 x 700):
    # margin 0.12 = 240 px (60 px at 700), softness 0.02 = 40 px; the slack costs 5e4 per unit
    # (25 / px) plus 2.5e5 per unit² (0.0625 / px²).
    visibility: {enabled: true, margin: 0.12, softness: 0.02, penalty: 50000, penalty_sq: 250000,
                 terminal_level_view: true, terminal_margin: 0.3,   # the plan ends where a level camera sees the board 600 px (150 px at 700) inside
                 tilt_overshoot: 0.4, tilt_overshoot_s: 0.2}   # the attitude loop overshoots 0.3-rad steps by up to 34 %, peaking at 0.12-0.15 s
inner_loop: {kp: [3600, 3600, 3600], kd: [100, 100, 100]}
