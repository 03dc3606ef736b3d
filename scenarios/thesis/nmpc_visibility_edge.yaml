# An edge start for the perception-aware NMPC (issue 16): thesis/nmpc_visibility.yaml from
# (0.8, -0.9, -2.5) m, yaw 0.5 rad, where the 0.1-rad NMPC and the adjustment law lose the target
# during the descent. Otherwise the same set-up as thesis/nmpc.yaml,
# but the target is kept in view by soft constraints on the predicted real-image position of
# every disc centre (controller.nmpc.visibility), not by the tilt bounds, which are physical
# limits here (0.35 rad). Measured at 700 x 700 (margin 60 px): scenarios/sweeps/robustness/visibility/README.md.
# Keys not listed keep their defaults (`build/ibvs resolve FILE` prints every key).
name: thesis_nmpc_visibility_edge
duration_s: 20
seed: 1
rates: {physics_dt_s: 0.001, inner_period_s: 0.003, outer_period_s: 0.03}   # inner = Ts/10
vehicle: {mass_kg: 1.2, inertia_diag_kgm2: [0.013, 0.013, 0.023], gravity_mps2: 9.8}
initial:
  position_ned: [0.8, -0.9, -2.5]   # the whole board in view, 56 px from the border at 700 px
  euler_rpy: [0, 0, 0.5]
  velocity_ned: [0, 0, 0]
camera: {width: 2800, height: 2800, focal_length_m: 2.8e-3, pixel_size_m: 1.4e-6}
perception: {mode: rendered}
observer: {epsilon: 0.01, alpha1: [10, 10, 10], alpha2: [9, 9, 9], init: first_measurement}
controller:
  type: nmpc
  z_star_m: 1
  nmpc:
    Np: 10                   # a 1-s horizon: with 0.3 s (Np 10, 0.03 s) the plan from an edge
    Nc: 1                    # start tilts away from the target to keep it in view, and flies off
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
