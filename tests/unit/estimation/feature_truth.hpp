// Truth model of the estimator tests: image kinematics (2.28) and translational dynamics in V
// (3.2) with Z* = 1, x = (s1, s2, s3, v1, v2, v3), and its RK4 step.
#pragma once

#include "common/signals.hpp"

namespace ibvs::test {

constexpr double kZ = 1.0;  // Z*
using Vec6d = Eigen::Matrix<double, 6, 1>;

inline Vec6d TrueDynamics(const Vec6d& x, const OuterCommand& u) {
  const double w = u.psi_rate_d;
  Vec6d dx;
  dx << -x[3] / kZ + x[1] * w, -x[4] / kZ - x[0] * w, -x[5] / kZ,  //
      w * x[4] + u.f_V.x(), -w * x[3] + u.f_V.y(), u.f_V.z();
  return dx;
}

inline void Rk4(Vec6d& x, const OuterCommand& u, double h) {
  const Vec6d k1 = TrueDynamics(x, u), k2 = TrueDynamics(x + h / 2 * k1, u);
  const Vec6d k3 = TrueDynamics(x + h / 2 * k2, u), k4 = TrueDynamics(x + h * k3, u);
  x += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
}

}  // namespace ibvs::test
