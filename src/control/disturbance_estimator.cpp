#include "control/disturbance_estimator.hpp"

#include <cmath>
#include <stdexcept>

#include "common/frames.hpp"

namespace ibvs {

DisturbanceEstimator::DisturbanceEstimator(const DisturbanceEstimatorParams& params)
    : params_(params) {
  if (!(params_.time_constant_s > 0.0) || !(params_.max_mps2 > 0.0) || !(params_.mass_kg > 0.0)) {
    throw std::invalid_argument(
        "DisturbanceEstimator: time_constant_s, max_mps2 and mass_kg must be > 0");
  }
}

void DisturbanceEstimator::Update(const ImuReading& imu, double thrust_cmd_N) {
  const EulerRPY tilt{imu.euler.roll_rad, imu.euler.pitch_rad, 0.0};
  const Vec3 d_B = imu.specific_force_B + Vec3(0.0, 0.0, thrust_cmd_N / params_.mass_kg);
  const Vec3 d_V = RotationVirtualFromCamera(tilt) * d_B;
  if (!d_V.allFinite() || !std::isfinite(imu.t_s)) return;
  const double dt = imu.t_s - t_prev_s_;  // NaN at the first sample
  if (dt > 0.0 && dt <= params_.time_constant_s) {
    d_V_ += dt / (params_.time_constant_s + dt) * (d_V - d_V_);
    const double n = d_V_.norm();
    if (n > params_.max_mps2) d_V_ *= params_.max_mps2 / n;
  }
  t_prev_s_ = imu.t_s;
}

}  // namespace ibvs
