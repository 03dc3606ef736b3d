# Thesis §3.8.4: explicit MPC of the linear model (3.30) for position — 0.5-s prediction steps
# over 5 s, Q = diag(100, 100, 100, 10, 10, 10), R = diag(1, 1, 1), |s1|, |s2| ≤ 2, |s3| ≤ 5,
# |v| ≤ 0.5 m/s, |f| ≤ 2 m/s² (3825 regions, thesis and here) — and the proportional yaw law
# (3.31) with K_ψ = 2, switched as in §3.6 (thesis Fig. 3.12–3.13) — here on the position
# error; the thesis's six-state error is `switch_rule: weighted_state` (same convergence within
# 0.03 s from this start; see src/control/empc/yaw_switch.hpp). Initial pose of §3.8.1.
name: thesis_empc
duration_s: 25
seed: 1
initial: {position_ned: [-1, -0.6, -3], euler_rpy: [0, 0, -0.174]}
camera: {width: 2800, height: 2800, focal_length_m: 2.8e-3, pixel_size_m: 1.4e-6}
controller:
  type: empc
  z_star_m: 1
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
    switch_rule: position            # e = the (s1, s2, s3) part of (3.19)'s weighted error (the
    switch_filter_time_constant_s: 0 # velocity noise of turbulence cannot hold it off);
                                     # weighted_state: §4.4.2's six-state error
    switch_to_yaw_below: 0.1         # e below which the yaw law starts (§4.4.2: 0.1)
    switch_back_above: 1.0
    yaw_tolerance_rad: 0.01
    yaw_retrigger_rad: 0.03
