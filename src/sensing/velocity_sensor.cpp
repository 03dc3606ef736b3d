#include "sensing/velocity_sensor.hpp"

namespace ibvs {

VelocitySensor::VelocitySensor(const VelocitySensorParams& params, std::uint64_t seed)
    : params_(params), rng_(seed) {}

VelocityMeasurement VelocitySensor::Measure(const PlantState& x) {
  if (!params_.enabled) return {};
  // A new sample when the period has elapsed (with a 1e-9 s tolerance for the time grid).
  const bool due =
      !have_sample_ || params_.rate_hz <= 0 || x.t_s - last_.t_s >= 1.0 / params_.rate_hz - 1e-9;
  if (!due) return last_;
  VelocityMeasurement m;
  m.t_s = x.t_s;
  m.v_V = Rz(EulerFromRotation(x.R_NB).yaw_rad).transpose() * x.v_NB_N + params_.bias_mps;
  if (params_.noise_std_mps > 0) {
    for (int i = 0; i < 3; ++i) m.v_V[i] += params_.noise_std_mps * normal_(rng_);
  }
  m.valid = true;
  last_ = m;
  have_sample_ = true;
  return m;
}

}  // namespace ibvs
