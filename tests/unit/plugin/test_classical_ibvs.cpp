// The classical IBVS law (src/plugins/classical_ibvs): its desired velocity inverts the feature
// dynamics (2.28) — with v = v_d the features decay as ė = −Λ e, checked against (2.28)
// written out here — its velocity loop cancels the ψ̇ coupling of (3.2), its outputs respect
// the tilt and thrust bounds, and without a measurement it holds, then hovers.
#include <gtest/gtest.h>

#include <cmath>

#include "plugins/classical_ibvs/classical_ibvs.hpp"

namespace ibvs::classical_ibvs {
namespace {

OuterLoopInput Input(const ImageMoments& s, const Vec3& v, double t = 0.0) {
  OuterLoopInput in;
  in.t_s = t;
  in.features.t_s = t;
  in.features.valid = true;
  in.features.s = s;
  in.velocity.v_V = v;
  return in;
}

Params Unbounded() {
  Params p;
  p.gain_per_s = 0.7;
  p.height_gain_per_s = 0.4;
  p.yaw_gain_per_s = 0.9;
  p.velocity_gain_per_s = 2.5;
  p.z_star_m = 1.3;
  p.speed_max_mps = 1e9;
  p.tilt_max_rad = 1.5;
  p.yaw_rate_max_radps = 1e9;
  p.thrust_max_N = 1e9;
  return p;
}

TEST(ClassicalIbvs, DesiredVelocityMakesTheFeatureErrorDecayExponentially) {
  const Params p = Unbounded();
  const ImageMoments s{0.31, -0.22, 1.8, 0.25};
  ClassicalIbvs law(p);
  // With v̂ = 0 the loop's f is k_v v_d (the coupling term vanishes): v_d = f / k_v.
  const OuterCommand u = law.Compute(Input(s, Vec3::Zero()));
  const Vec3 v_d = u.f_V / p.velocity_gain_per_s;
  const double w = u.psi_rate_d;
  // (2.28) with v = v_d and ψ̇ = ψ̇_d
  const double Z = p.z_star_m;
  const Eigen::Vector4d s_dot(-v_d.x() / Z + s.s2 * w, -v_d.y() / Z - s.s1 * w, -v_d.z() / Z, -w);
  const Eigen::Vector4d e(s.s1, s.s2, s.s3 - 1.0, s.s4);
  const Eigen::Vector4d expected(-p.gain_per_s * e[0], -p.gain_per_s * e[1],
                                 -p.height_gain_per_s * e[2], -p.yaw_gain_per_s * e[3]);
  EXPECT_LT((s_dot - expected).norm(), 1e-12)
      << s_dot.transpose() << " vs " << expected.transpose();
}

TEST(ClassicalIbvs, VelocityLoopCancelsTheYawCoupling) {
  const Params p = Unbounded();
  const ImageMoments s{0.31, -0.22, 1.8, 0.25};
  ClassicalIbvs law(p);
  const OuterCommand u0 = law.Compute(Input(s, Vec3::Zero()));
  const Vec3 v_d = u0.f_V / p.velocity_gain_per_s;
  // At v̂ = v_d, (3.2) v̇ = (ψ̇ v2, −ψ̇ v1, 0) + f must vanish: the velocity is held.
  const OuterCommand u = law.Compute(Input(s, v_d));
  const double w = u.psi_rate_d;
  const Vec3 v_dot = Vec3(w * v_d.y(), -w * v_d.x(), 0.0) + u.f_V;
  EXPECT_LT(v_dot.norm(), 1e-12) << v_dot.transpose();
}

TEST(ClassicalIbvs, OutputsRespectTheTiltThrustAndYawRateBounds) {
  Params p;  // defaults: tilt 0.1 rad, speed 1 m/s, yaw rate 0.4 rad/s
  p.thrust_min_N = 0.5 * p.mass_kg * p.gravity_mps2;
  p.thrust_max_N = 1.5 * p.mass_kg * p.gravity_mps2;
  ClassicalIbvs law(p);
  for (const ImageMoments& s :
       {ImageMoments{3.0, -2.0, 6.0, 3.0}, ImageMoments{-4.0, 0.5, 0.1, -3.0}}) {
    const OuterCommand u = law.Compute(Input(s, Vec3(-2, 1, 3)));
    EXPECT_GE(u.f_V.z(), -0.5 * p.gravity_mps2 - 1e-12);
    EXPECT_LE(u.f_V.z(), 0.5 * p.gravity_mps2 + 1e-12);
    // The tilt (3.23) asks for: atan(|f_h| / (g − f3)), here at its bound
    const double tilt = std::atan2(u.f_V.head<2>().norm(), p.gravity_mps2 - u.f_V.z());
    EXPECT_NEAR(tilt, p.tilt_max_rad, 1e-12);
    EXPECT_LE(std::fabs(u.psi_rate_d), p.yaw_rate_max_radps + 1e-15);
    EXPECT_STREQ(law.diagnostics().mode, "classical_ibvs");
  }
}

TEST(ClassicalIbvs, WithoutAMeasurementItHoldsThenHovers) {
  Params p;
  p.lost_hold_s = 0.5;
  ClassicalIbvs law(p);
  const OuterCommand u = law.Compute(Input({0.2, 0.1, 1.5, 0.1}, Vec3::Zero(), 1.0));
  OuterLoopInput lost = Input({}, Vec3::Zero(), 1.3);
  lost.features.valid = false;
  const OuterCommand held = law.Compute(lost);
  EXPECT_STREQ(law.diagnostics().mode, "hold");
  EXPECT_EQ(held.f_V, u.f_V);
  lost.t_s = 1.6;
  const OuterCommand hover = law.Compute(lost);
  EXPECT_STREQ(law.diagnostics().mode, "hover");
  EXPECT_EQ(hover.f_V, Vec3::Zero());
  EXPECT_EQ(hover.psi_rate_d, 0.0);
}

}  // namespace
}  // namespace ibvs::classical_ibvs
