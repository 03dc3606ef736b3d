# Moving target (issue 17): the thesis/nmpc.yaml set-up at 700 x 700 px (same FOV), started
# above the board (the thesis start loses it: the 0.1-rad NMPC cannot catch up), over a board
# that wanders: its horizontal velocity is an Ornstein-Uhlenbeck process (0.3 m/s per axis,
# correlation time 5 s). The board's acceleration is not in the controller's model; its
# estimate is fed forward (controller.disturbance_feedforward, scenarios/moving/README.md).
# Keys not listed keep their defaults (`build/ibvs resolve FILE` prints every key).
name: moving_nmpc_random_walk
duration_s: 40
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
  motion: {type: random_walk, speed_std_mps: 0.3, correlation_time_s: 5}   # seeded by `seed`
controller:
  type: nmpc
  z_star_m: 1
  disturbance_feedforward: {enabled: true}   # the board's acceleration, estimated (scenarios/moving/README.md)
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
inner_loop: {kp: [3600, 3600, 3600], kd: [100, 100, 100]}
