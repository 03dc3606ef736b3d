# Wind study: the §3.8.2 NMPC in Dryden turbulence (MIL-HDBK-1797 low-altitude form at 3 m,
# W20 = 7.7 m/s = 15 kt, "light": σ_u = 1.5 m/s, σ_w = 0.77 m/s) over a 2 m/s mean wind.
name: wind_nmpc_dryden
duration_s: 20
seed: 1
camera: {width: 2800, height: 2800, focal_length_m: 2.8e-3, pixel_size_m: 1.4e-6}
controller: {type: nmpc}
drag: {enabled: true}
wind:
  constant_ned_mps: [2, 0, 0]
  dryden: {enabled: true, altitude_m: 3, wind_speed_20ft_mps: 7.7}
