# The classical moment-based IBVS baseline (issue 18; src/plugins/classical_ibvs: a proportional
# law on the virtual-plane features through the interaction matrix of (2.28), with a velocity
# loop on (3.2)) from the thesis start of §3.8.1, on rendered 2800x2800 images, with the
# thesis's visibility means: the tilt the law may ask for is bounded at 0.1 rad, as the NMPC's
# roll and pitch (thesis/nmpc.yaml). scenarios/thesis/README.md compares them.
# Keys not listed keep their defaults (`build/ibvs resolve FILE` prints every key).
name: thesis_classical_ibvs
duration_s: 20
seed: 1
rates: {physics_dt_s: 0.001, inner_period_s: 0.003, outer_period_s: 0.03}
vehicle: {mass_kg: 1.2, inertia_diag_kgm2: [0.013, 0.013, 0.023], gravity_mps2: 9.8}
initial:
  position_ned: [-1, -0.6, -3]
  euler_rpy: [0, 0, -0.174]
  velocity_ned: [0, 0, 0]
camera: {width: 2800, height: 2800, focal_length_m: 2.8e-3, pixel_size_m: 1.4e-6}
perception: {mode: rendered}
observer: {epsilon: 0.01, alpha1: [10, 10, 10], alpha2: [9, 9, 9], init: first_measurement}
controller:
  type: classical_ibvs
  z_star_m: 1
  params:
    gain_per_s: 0.6           # lambda of s1, s2
    height_gain_per_s: 0.6    # lambda_z of s3
    yaw_gain_per_s: 0.6       # lambda_psi of s4
    velocity_gain_per_s: 3    # k_v of the velocity loop
    speed_max_mps: 1
    tilt_max_rad: 0.1         # as the NMPC's roll/pitch bounds
    yaw_rate_max_radps: 0.4   # as the NMPC's
    reference: [0, 0, 1, 0]
inner_loop: {kp: [3600, 3600, 3600], kd: [100, 100, 100]}
