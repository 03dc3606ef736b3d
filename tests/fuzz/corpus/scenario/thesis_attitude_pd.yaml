# Thesis §3.8.5: inner-loop dynamics-inversion PD (3.38)–(3.41), Kp = 3600, Kd = 100, tracking
# the same square wave on φ_d, θ_d and ψ_d (thesis Fig. 3.14) at Ts/10 = 3 ms; the thrust
# m g / (cos φ_d cos θ_d) holds the altitude.
# No servoing and no camera. The thesis applies the PD torques directly: a 0.1-rad step with
# Kp = 3600 asks for I·Kp·e ≈ 4.7 N·m of roll torque (60 N of differential rotor thrust) and
# 8.3 N·m of yaw torque, far beyond real rotors at hover thrust (≈ 1.9 and 0.19 N·m). To study
# the control law itself, this scenario gives the vehicle idealised reversible rotors with a
# ±2000-N range, so the mixer never saturates (the thesis's assumption).
name: thesis_attitude_pd
duration_s: 8
seed: 1
initial: {position_ned: [0, 0, -3], euler_rpy: [0, 0, 0]}
vehicle: {rotor_thrust_min_N: -2000, rotor_thrust_max_N: 2000}
camera: {enabled: false}
perception: {mode: ideal}
controller:
  type: attitude_square_wave
  square_wave: {amplitude_rad: 0.1, period_s: 2}
inner_loop: {kp: [3600, 3600, 3600], kd: [100, 100, 100], feedforward: false}
