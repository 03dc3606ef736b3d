# The set-up a user should try first: the thesis EMPC (§3.8.4) with a camera and an IMU that
# behave like real ones, at 700 x 700 px (the thesis field of view, 5.6-um pixels).
#   camera: 2 frames (60 ms) of latency, a 5-ms exposure with motion blur (4 sub-frames), read
#           noise, 5 % of the frames dropped;
#   IMU:    attitude and gyro noise and biases, accelerometer noise and bias;
#   air:    Dryden turbulence (W20 = 7.7 m/s, light) with drag;
#   estimator: the IMU-aided Kalman filter (observer.type ekf), which takes each measurement at
#           its mid-exposure time; the thesis's high-gain observer is one key away
#           (--set observer.type=high_gain, or high_gain_delay_compensated);
#   controller: the thesis EMPC without integral action — the disturbance feed-forward
#           (controller.disturbance_feedforward; the EMPC has no offset-free prediction of its
#           own) is off, stated below; yaw switching on the filtered position error (the
#           default controller.empc.switch_rule).
name: realistic_empc
duration_s: 30
seed: 1
camera:
  width: 700
  height: 700
  focal_length_m: 2.8e-3
  pixel_size_m: 5.6e-6
  latency_frames: 2
  drop_probability: 0.05
  blur: {exposure_time_s: 0.005, subframes: 4}
  noise: {read_std: 3}
imu:
  attitude_noise_std_rad: 0.001
  rate_noise_std_radps: 0.005
  attitude_bias_rad: [0.002, -0.002, 0.0]
  gyro_bias_radps: [0.002, -0.002, 0.001]
  accel_noise_std_mps2: 0.1
  accel_bias_mps2: [0.05, -0.05, 0.1]
observer: {type: ekf}
controller: {type: empc, disturbance_feedforward: {enabled: false}}
drag: {enabled: true}
wind:
  dryden: {enabled: true, altitude_m: 3, wind_speed_20ft_mps: 7.7}
