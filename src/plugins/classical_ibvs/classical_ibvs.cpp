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

Params ParamsFrom(const plugin::ControllerContext& c) {
  const plugin::ParamBlock& b = c.params;
  const Params d;
  Params p;
  p.gain_per_s = b.Number("gain_per_s", d.gain_per_s, 1e-9);
  p.height_gain_per_s = b.Number("height_gain_per_s", d.height_gain_per_s, 1e-9);
  p.yaw_gain_per_s = b.Number("yaw_gain_per_s", d.yaw_gain_per_s, 0.0);
  p.velocity_gain_per_s = b.Number("velocity_gain_per_s", d.velocity_gain_per_s, 1e-9);
  p.speed_max_mps = b.Number("speed_max_mps", d.speed_max_mps, 1e-9);
  p.tilt_max_rad = b.Number("tilt_max_rad", d.tilt_max_rad, 1e-9, 1.5);
  p.yaw_rate_max_radps = b.Number("yaw_rate_max_radps", d.yaw_rate_max_radps, 1e-9);
  const std::vector<double> r =
      b.Numbers("reference", {d.reference[0], d.reference[1], d.reference[2], d.reference[3]}, 4);
  p.reference = Eigen::Vector4d(r[0], r[1], r[2], r[3]);
  p.z_star_m = c.z_star_m;
  p.gravity_mps2 = c.gravity_mps2;
  p.mass_kg = c.mass_kg;
  p.thrust_min_N = c.thrust_min_N;
  p.thrust_max_N = c.thrust_max_N;
  p.lost_hold_s = c.lost_hold_s;
  return p;
}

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
