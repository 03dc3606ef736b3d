#include "estimation/acceleration_disturbance.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace ibvs {

AccelerationDisturbanceEstimator::AccelerationDisturbanceEstimator(
    const AccelerationDisturbanceParams& p)
    : p_(p) {
  if (!(p.time_constant_s > 0.0) || !(p.max_mps2 > 0.0)) {
    throw std::invalid_argument("disturbance estimator: need time_constant_s > 0, max_mps2 > 0");
  }
}

void AccelerationDisturbanceEstimator::Update(double dt_s, const Vec3& v_hat_V,
                                              double psi_rate_radps, const Vec3& f_V) {
  if (!v_hat_V.allFinite() || !f_V.allFinite() || !std::isfinite(psi_rate_radps) || !(dt_s > 0.0)) {
    have_prev_ = false;
    return;
  }
  if (have_prev_) {
    const Vec3 coupling(psi_rate_radps * v_prev_.y(), -psi_rate_radps * v_prev_.x(), 0.0);
    const Vec3 raw = (v_hat_V - v_prev_) / dt_s - f_V - coupling;
    d_ += dt_s / (p_.time_constant_s + dt_s) * (raw - d_);
    d_ = d_.cwiseMax(-p_.max_mps2).cwiseMin(p_.max_mps2);
  }
  v_prev_ = v_hat_V;
  have_prev_ = true;
}

}  // namespace ibvs
