#include "sensing/imu.hpp"

namespace ibvs {

Imu::Imu(const ImuParams& params, std::uint64_t seed) : params_(params), rng_(seed) {}

ImuReading Imu::Measure(const PlantState& x) {
  ImuReading r;
  r.t_s = x.t_s;
  // Gyro: true body rate plus bias and noise (the noise draw happens only when enabled, so the
  // ideal IMU consumes no random numbers).
  r.w_NB_B = x.w_NB_B + params_.gyro_bias_radps;
  if (params_.rate_noise_std_radps > 0) {
    for (int i = 0; i < 3; ++i) r.w_NB_B[i] += params_.rate_noise_std_radps * normal_(rng_);
  }
  // Attitude: Euler angles of the true rotation plus bias and noise.
  Vec3 eta = EulerFromRotation(x.R_NB).vec() + params_.attitude_bias_rad;
  if (params_.attitude_noise_std_rad > 0) {
    for (int i = 0; i < 3; ++i) eta[i] += params_.attitude_noise_std_rad * normal_(rng_);
  }
  eta.z() = WrapAngle(eta.z());
  r.euler = EulerRPY::from(eta);
  // Euler rates (2.8) from the measured attitude and rate.
  r.euler_rate = BodyRateToEulerRate(r.euler) * r.w_NB_B;
  return r;
}

}  // namespace ibvs
