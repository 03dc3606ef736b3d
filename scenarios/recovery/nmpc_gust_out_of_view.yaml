# A 20-m/s, 1.5-s gust across n2 after the thesis NMPC has converged at 1 m (footprint
# +-0.7 m at 700 x 700 px with the thesis field of view): the board leaves the image, the
# recover law brakes, climbs to widen the view while back-tracking, re-acquires and centres it.
name: recovery_nmpc_gust_out_of_view
duration_s: 22
seed: 1
camera: {width: 700, height: 700, focal_length_m: 2.8e-3, pixel_size_m: 5.6e-6}
controller: {type: nmpc}
drag: {enabled: true}
wind:
  gusts:
    - {amplitude_mps: 20, direction_ned: [0, 1, 0], start_s: 8, duration_s: 1.5}
