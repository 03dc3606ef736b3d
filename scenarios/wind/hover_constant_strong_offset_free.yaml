# Wind study: hover_constant_strong.yaml (5 m/s constant wind, quadratic drag) with the
# offset-free prediction (controller.nmpc.disturbance): the drag's acceleration, estimated from
# the accelerometer, is in the NMPC's model, and the vehicle holds the goal (4.7 mm at 700 px,
# against 8.8 cm without).
name: wind_hover_constant_strong_offset_free
duration_s: 15
seed: 1
initial: {position_ned: [0, 0, -1], euler_rpy: [0, 0, 0]}
camera: {width: 2800, height: 2800, focal_length_m: 2.8e-3, pixel_size_m: 1.4e-6}
controller: {type: nmpc, nmpc: {disturbance: {enabled: true}}}   # d̂ from the accelerometer, τ = 1 s
drag: {enabled: true}
wind: {constant_ned_mps: [0, 5, 0]}
