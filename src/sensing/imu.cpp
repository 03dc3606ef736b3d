#include "sensing/imu.hpp"

#include <cmath>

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
  // Accelerometer.
  r.specific_force_B =
      x.R_NB.transpose() * (x.a_NB_N - Vec3(0, 0, params_.gravity_mps2)) + params_.accel_bias_mps2;
  if (params_.accel_noise_std_mps2 > 0) {
    for (int i = 0; i < 3; ++i)
      r.specific_force_B[i] += params_.accel_noise_std_mps2 * normal_(rng_);
  }
  return r;
}

ImuSensor::ImuSensor(const ImuParams& params, const ImuFaultParams& fault, std::uint64_t seed)
    : imu_(params, seed), fault_(fault) {}

ImuReading ImuSensor::Measure(const PlantState& x) {
  ImuReading r = imu_.Measure(x);
  if (fault_.ActiveAt(x.t_s)) {
    if (fault_.mode == ImuFaultMode::kNan) r.euler = EulerRPY{kNaN, kNaN, kNaN};
    if (fault_.mode == ImuFaultMode::kStale && have_valid_) r = last_valid_;
  }
  const bool finite = std::isfinite(r.euler.roll_rad) && std::isfinite(r.euler.pitch_rad) &&
                      std::isfinite(r.euler.yaw_rad) && r.euler_rate.allFinite() &&
                      r.w_NB_B.allFinite() && r.specific_force_B.allFinite();
  const bool stale = have_valid_ && r.t_s <= last_valid_.t_s && x.t_s > last_valid_.t_s;
  if (!finite || stale) {
    ++fault_samples_;
    if (have_valid_) return last_valid_;
    ImuReading level;  // no valid sample yet: level, at rest
    level.t_s = x.t_s;
    return level;
  }
  last_valid_ = r;
  have_valid_ = true;
  return r;
}

}  // namespace ibvs
