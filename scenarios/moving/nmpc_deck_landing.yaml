# Moving target (issue 17): the thesis/nmpc.yaml set-up at 700 x 700 px (same FOV), started
# above the board (the thesis start loses it: the 0.1-rad NMPC cannot catch up), over a board
# on a heaving, rolling and pitching deck. The features of the tilted board are those of the
# level virtual image of a tilted plane: the NMPC regulates the vehicle above the board's
# centroid at the height its image area gives (scenarios/moving/README.md). The deck rides
# 0.5 m above the ground. Landing (§4.4.1): once the weighted error (3.19) is below 0.1, the
# landing law descends at 0.3 m/s relative to the deck (the observer's velocity is relative)
# and cuts the motors 2.5 cm above it (the COG rests 2 cm above it; the default 5 cm adds a
# free fall of 3 cm, 0.77 m/s); a touchdown within the issue's limits (0.5 m/s down and 10 cm
# from the board centre, both relative to the deck, plus the default tangential-speed and tilt
# limits) is `landed`, any other contact a crash.
# Keys not listed keep their defaults (`build/ibvs resolve FILE` prints every key).
name: moving_nmpc_deck_landing
duration_s: 30
seed: 1
rates: {physics_dt_s: 0.001, inner_period_s: 0.003, outer_period_s: 0.03}
vehicle: {mass_kg: 1.2, inertia_diag_kgm2: [0.013, 0.013, 0.023], gravity_mps2: 9.8}
initial:
  position_ned: [-0.3, -0.2, -2.5]   # the board in view, 0.36 m off the goal
  euler_rpy: [0, 0, -0.174]
  velocity_ned: [0, 0, 0]
camera: {width: 700, height: 700, focal_length_m: 2.8e-3, pixel_size_m: 5.6e-6}
perception: {mode: rendered}
observer: {epsilon: 0.01, alpha1: [10, 10, 10], alpha2: [9, 9, 9], init: first_measurement}
target:
  motion:   # the issue's deck: 0.2 m heave at 0.2 Hz, 5 deg roll at 0.1 Hz, plus 2 deg pitch
    type: ship_deck
    height_m: 0.5                # the deck above the ground plane (its lowest edge at 0.25 m)
    heave_m: [[0.2, 0.2, 0]]
    roll_rad: [[0.0873, 0.1, 0]]
    pitch_rad: [[0.0349, 0.13, 0.5]]
controller:
  type: nmpc
  z_star_m: 1
  disturbance_feedforward:   # the board's acceleration, estimated (scenarios/moving/README.md), and the
    enabled: true            # turbulence's, also while landing (blind below 0.45 m: from the
    during_landing: true     # optical-flow sensor there)
  termination_weighted_error: 0.1
  landing: {descent_rate_mps: 0.3, touchdown_height_m: 0.025,   # the COG rests 2 cm above the deck
            position_gain_per_s2: 1}   # centre on the features while they are measured
  nmpc:
    Np: 10
    Nc: 1
    prediction_step_s: 0.03
    q_diag: [10, 10, 10, 1, 1, 1, 1]
    r_diag: [0, 0, 0, 0]
    roll_max_rad: 0.1
    pitch_max_rad: 0.1
    yaw_rate_max_radps: 0.4
    thrust_min_mg: 0.5
    thrust_max_mg: 1.5
safety: {touchdown_max_normal_speed_mps: 0.5, touchdown_max_lateral_error_m: 0.1}
inner_loop: {kp: [3600, 3600, 3600], kd: [100, 100, 100]}
