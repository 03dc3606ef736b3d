# Wind study: the §3.8.4 explicit MPC + yaw law in the Dryden turbulence of nmpc_dryden_strong.yaml.
name: wind_empc_dryden_strong
duration_s: 25
seed: 1
camera: {width: 2800, height: 2800, focal_length_m: 2.8e-3, pixel_size_m: 1.4e-6}
controller: {type: empc}
drag: {enabled: true}
wind:
  constant_ned_mps: [2, 0, 0]
  dryden: {enabled: true, altitude_m: 3, wind_speed_20ft_mps: 15.4}
