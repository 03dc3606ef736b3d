#include "classical_ibvs.hpp"

#include <algorithm>
#include <cmath>

namespace ibvs::classical_ibvs {
namespace {

/// v scaled down to norm ≤ max (the direction kept).
template <class V>
V Limited(const V& v, double max) {
  const double n = v.norm();
  return n > max ? V(v * (max / n)) : v;
}

}  // namespace

OuterCommand ClassicalIbvs::Compute(const OuterLoopInput& in) {
  OuterCommand u;
  diag_ = OuterLoopDiagnostics{};
  if (lost_.Handle(in, &u, &diag_.mode)) return u;
  diag_.mode = "classical_ibvs";
  const ImageMoments& s = in.features.s;
  const Vec3& v = in.velocity.v_V;
  const double e4 = std::remainder(s.s4 - p_.reference[3], 2.0 * M_PI);
  u.psi_rate_d = std::clamp(p_.yaw_gain_per_s * e4, -p_.yaw_rate_max_radps, p_.yaw_rate_max_radps);
  const double w = u.psi_rate_d;
  Vec3 v_d = p_.z_star_m * Vec3(p_.gain_per_s * (s.s1 - p_.reference[0]) + s.s2 * w,
                                p_.gain_per_s * (s.s2 - p_.reference[1]) - s.s1 * w,
                                p_.height_gain_per_s * (s.s3 - p_.reference[2]));
  v_d.head<2>() = Limited(Vec2(v_d.head<2>()), p_.speed_max_mps);
  v_d.z() = std::clamp(v_d.z(), -p_.speed_max_mps, p_.speed_max_mps);
  Vec3 f = p_.velocity_gain_per_s * (v_d - v) - Vec3(w * v.y(), -w * v.x(), 0.0);
  f.z() = std::clamp(f.z(), p_.gravity_mps2 - p_.thrust_max_N / p_.mass_kg,
                     p_.gravity_mps2 - p_.thrust_min_N / p_.mass_kg);
  f.head<2>() = Limited(Vec2(f.head<2>()), (p_.gravity_mps2 - f.z()) * std::tan(p_.tilt_max_rad));
  u.f_V = f;
  lost_.Remember(u);
  return u;
}

}  // namespace ibvs::classical_ibvs
