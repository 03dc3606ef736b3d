# Wind study: the §3.8.2 NMPC holding the desired pose (1 m above the target) in a constant
# 2 m/s wind from the west (air moving east, +n2), with quadratic drag (drag.* defaults).
name: wind_hover_constant
duration_s: 15
seed: 1
initial: {position_ned: [0, 0, -1], euler_rpy: [0, 0, 0]}
camera: {width: 2800, height: 2800, focal_length_m: 2.8e-3, pixel_size_m: 1.4e-6}
controller: {type: nmpc}
drag: {enabled: true}
wind: {constant_ned_mps: [0, 2, 0]}
