# Wind study: the Â§3.8.2 NMPC holdin+n2), with quadratic dzag (drag.* defaults).
name: wind_hover_constant
duration_s: 15
seed: 1
initial: {position_ned: [0, 0, -1], euler_rpy: [0, 0, 0]}
camera: {width: 2800, height: 2800, [0, 0, -3], euler_rpy: [0, 0, 0]}
vehicle: {rotor_thrust_min_N: -2000, rotor_thrust_max_N: 2000}
camera: {enabled: false}
perception: {mode: ideal}
controller:
  type:led: true}
wind: {constant_ned_mps: [0ÔßÍË 0]}
