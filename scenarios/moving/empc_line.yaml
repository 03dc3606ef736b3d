# Moving target (issue 17): the thesis/empc.yaml set-up (explicit MPC + yaw law, §3.8.4) at
# 700 x 700 px (same FOV), started above the board, over a board that drives along n1 at
# 0.5 m/s from t = 0. The EMPC's velocity state is the relative one, the velocity the
# high-gain observer estimates for a board at constant velocity (scenarios/moving/README.md).
name: moving_empc_line
duration_s: 30
seed: 1
initial: {position_ned: [-0.3, -0.2, -2.5], euler_rpy: [0, 0, -0.174]}   # the board in view
camera: {width: 700, height: 700, focal_length_m: 2.8e-3, pixel_size_m: 5.6e-6}
target:
  motion: {type: constant_velocity, velocity_ned_mps: [0.5, 0, 0]}
controller:
  type: empc
  z_star_m: 1
  disturbance_feedforward: {enabled: true}   # the board's acceleration, estimated (scenarios/moving/README.md)
  empc:
    prediction_step_s: 0.5
    horizon_steps: 10
    q_diag: [100, 100, 100, 10, 10, 10]
    r_diag: [1, 1, 1]
    state_min: [-2, -2, -5, -0.5, -0.5, -0.5]
    state_max: [2, 2, 5, 0.5, 0.5, 0.5]
    input_min: [-2, -2, -2]
    input_max: [2, 2, 2]
    penalize_terminal_state: false   # MPT's default cost; gives the thesis's 3825 regions
    form: separated                  # the exact decomposition; `joint` builds the 6-D partition
    yaw_gain: 2
    switch_to_yaw_below: 0.1         # weighted position error (3.19 over the six states)
    switch_back_above: 1.0
    yaw_tolerance_rad: 0.01
    yaw_retrigger_rad: 0.03
