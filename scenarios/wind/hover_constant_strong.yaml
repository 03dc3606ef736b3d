# Wind study: the §3.8.2 NMPC holding the desired pose in a constant 5 m/s wind from the west
# (air moving east, +n2), with quadratic drag. The thesis's model has no disturbance: at rest the
# drag is balanced by the state error's feedback, and the vehicle holds 8.8 cm downwind of the
# goal (never within the 0.02 feature tolerance). hover_constant_strong_offset_free.yaml: the
# same with the offset-free prediction.
name: wind_hover_constant_strong
duration_s: 15
seed: 1
initial: {position_ned: [0, 0, -1], euler_rpy: [0, 0, 0]}
camera: {width: 2800, height: 2800, focal_length_m: 2.8e-3, pixel_size_m: 1.4e-6}
controller: {type: nmpc}
drag: {enabled: true}
wind: {constant_ned_mps: [0, 5, 0]}
