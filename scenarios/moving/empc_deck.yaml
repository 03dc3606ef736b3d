# Moving target (issue 17): the thesis/empc.yaml set-up (explicit MPC + yaw law, §3.8.4) at
# 700 x 700 px (same FOV), started above the board, on the heaving, rolling and pitching deck
# of nmpc_deck.yaml (scenarios/moving/README.md). No landing yet.
name: moving_empc_deck
duration_s: 30
seed: 1
initial: {position_ned: [-0.3, -0.2, -2.5], euler_rpy: [0, 0, -0.174]}   # the board in view
camera: {width: 700, height: 700, focal_length_m: 2.8e-3, pixel_size_m: 5.6e-6}
target:
  motion:   # the issue's deck: 0.2 m heave at 0.2 Hz, 5 deg roll at 0.1 Hz, plus 2 deg pitch
    type: ship_deck
    height_m: 0.5                # the deck above the ground plane (its lowest edge at 0.25 m)
    heave_m: [[0.2, 0.2, 0]]
    roll_rad: [[0.0873, 0.1, 0]]
    pitch_rad: [[0.0349, 0.13, 0.5]]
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
