#include "control/landing.hpp"

namespace ibvs {

OuterCommand LandingCommand(const LandingParams& p, const Vec3& v_V, const Vec2* offset_V) {
  OuterCommand u;
  u.psi_rate_d = 0.0;
  u.f_V = Vec3(-p.velocity_gain_per_s * v_V.x(), -p.velocity_gain_per_s * v_V.y(),
               p.velocity_gain_per_s * (p.descent_rate_mps - v_V.z()));
  if (p.position_gain_per_s2 > 0.0 && offset_V != nullptr) {
    u.f_V.x() += p.position_gain_per_s2 * offset_V->x();
    u.f_V.y() += p.position_gain_per_s2 * offset_V->y();
  }
  return u;
}

double WeightedStateError(const ImageMoments& s, const Vec3& v_V,
                          const Eigen::Matrix<double, 7, 1>& q_diag,
                          const Eigen::Matrix<double, 7, 1>& x_ref) {
  Eigen::Matrix<double, 7, 1> x;
  x << s.s1, s.s2, s.s3, s.s4, v_V.x(), v_V.y(), v_V.z();
  const Eigen::Matrix<double, 7, 1> e = x - x_ref;
  return e.dot(q_diag.cwiseProduct(e));
}

}  // namespace ibvs
