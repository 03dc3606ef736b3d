# Wind study: the §3.8.2 NMPC run disturbed, after it has converged, by two discrete
# 1-cosine gusts (MIL-F-8785C shape) of 2 m/s: lateral at 10 s, longitudinal at 16 s, 2 s each.
name: wind_nmpc_gust_1cos
duration_s: 22
seed: 1
camera: {width: 2800, height: 2800, focal_length_m: 2.8e-3, pixel_size_m: 1.4e-6}
controller: {type: nmpc}
drag: {enabled: true}
wind:
  gusts:
    - {amplitude_mps: 2, direction_ned: [0, 1, 0], start_s: 10, duration_s: 2}
    - {amplitude_mps: 2, direction_ned: [1, 0, 0], start_s: 16, duration_s: 2}
