// Supervision (control/supervisor.hpp): the §4.4.1 termination rule, the landing phase and
// touchdown, motors off once landed, and the §3.8.5 square-wave study.
#include <gtest/gtest.h>

#include <cmath>

#include "control/input_transform.hpp"
#include "control/supervisor.hpp"

namespace ibvs {
namespace {

/// A servoing law that returns a fixed command and counts its calls.
class FixedLaw final : public OuterLoopController {
 public:
  const char* name() const override { return "fixed"; }
  OuterCommand Compute(const OuterLoopInput&) override {
    ++calls;
    OuterCommand u;
    u.f_V = Vec3(0.1, -0.2, 0.3);
    return u;
  }
  OuterLoopDiagnostics diagnostics() const override {
    OuterLoopDiagnostics d;
    d.mode = "fixed";
    return d;
  }
  int calls = 0;
};

OuterLoopInput Measured(double t_s, double s1, double height_m) {
  OuterLoopInput in;
  in.t_s = t_s;
  in.features.valid = true;
  in.features.s = ImageMoments{s1, 0.0, 1.0, 0.0};
  in.height_above_ground_m = height_m;
  return in;
}

TEST(Supervisor, WithoutTerminationItPassesTheServoLawThrough) {
  auto law = std::make_unique<FixedLaw>();
  FixedLaw* raw = law.get();
  Supervisor sup(SupervisorParams{}, std::move(law));
  for (int k = 0; k < 5; ++k) {
    const OuterCommand u = sup.Compute(Measured(0.03 * k, 0.0, 1.0));  // error 0: no rule
    EXPECT_EQ(u.f_V, Vec3(0.1, -0.2, 0.3));
    EXPECT_STREQ(sup.diagnostics().mode, "fixed");
  }
  EXPECT_EQ(raw->calls, 5);
  EXPECT_EQ(sup.phase(), Supervisor::Phase::kServoing);
  EXPECT_LT(sup.terminated_at_s(), 0);
}

TEST(Supervisor, TerminationThenLandingThenTouchdown) {
  SupervisorParams p;
  p.termination_weighted_error = 0.8;
  p.q_diag << 10, 10, 10, 1, 1, 1, 1;
  auto law = std::make_unique<FixedLaw>();
  FixedLaw* raw = law.get();
  Supervisor sup(p, std::move(law));
  // Weighted error 10 · 0.3² = 0.9 ≥ 0.8: servoing continues.
  sup.Compute(Measured(0.0, 0.3, 1.0));
  EXPECT_EQ(sup.phase(), Supervisor::Phase::kServoing);
  // 10 · 0.28² = 0.784 < 0.8: this step still returns the law's command, then landing starts.
  EXPECT_EQ(sup.Compute(Measured(0.03, 0.28, 1.0)).f_V, Vec3(0.1, -0.2, 0.3));
  EXPECT_EQ(sup.phase(), Supervisor::Phase::kLanding);
  EXPECT_DOUBLE_EQ(sup.terminated_at_s(), 0.03);
  // Landing: the descent law f3 = k (v_descent − v3) with v = 0, and the law is not called.
  OuterLoopInput in = Measured(0.06, 0.5, 0.5);
  const OuterCommand u = sup.Compute(in);
  EXPECT_NEAR(u.f_V.z(), p.landing.velocity_gain_per_s * p.landing.descent_rate_mps, 1e-12);
  EXPECT_STREQ(sup.diagnostics().mode, "landing");
  EXPECT_EQ(raw->calls, 2);
  // A lost measurement does not stop the landing (it needs no features).
  in.features.valid = false;
  sup.Compute(in);
  EXPECT_STREQ(sup.diagnostics().mode, "landing");
  // Touchdown below touchdown_height_m: landed, motors off.
  sup.Compute(Measured(0.09, 0.0, 0.5 * p.landing.touchdown_height_m));
  EXPECT_TRUE(sup.landed());
  EXPECT_STREQ(sup.diagnostics().mode, "landed");
  const AttitudeSetpoint sp = sup.Setpoint(u, 0.3, 0.09);
  EXPECT_EQ(sp.thrust_N, 0.0);
  EXPECT_EQ(sp.euler_d.vec(), Vec3::Zero());
}

// The landing's centring term (landing.position_gain_per_s2, issue 17): f_h += k_p r with the
// target offset r = Z* (s1, s2) while measured, then dead-reckoned r ← r − v Ts when the
// features are lost; without the gain the thesis's law (no horizontal term at v = 0).
TEST(Supervisor, LandingCentresOnTheMeasuredThenDeadReckonedOffset) {
  SupervisorParams p;
  p.termination_weighted_error = 0.8;
  p.q_diag << 10, 10, 10, 1, 1, 1, 1;
  p.z_star_m = 1.5;
  p.landing.position_gain_per_s2 = 2.0;
  Supervisor sup(p, std::make_unique<FixedLaw>());
  sup.Compute(Measured(0.0, 0.1, 1.0));  // 10 · 0.1² < 0.8: landing from the next step
  ASSERT_EQ(sup.phase(), Supervisor::Phase::kLanding);
  OuterLoopInput in = Measured(0.03, 0.1, 0.5);
  EXPECT_NEAR(sup.Compute(in).f_V.x(), 2.0 * 1.5 * 0.1, 1e-12);  // r1 = Z* s1 = 0.15 m
  EXPECT_NEAR(sup.Compute(in).f_V.y(), 0.0, 1e-12);
  // Lost: r1 ← 0.15 − 0.03 · 1.0 with v1 = 1 m/s; the damping −k v1 adds −2
  in.features.valid = false;
  in.velocity.v_V = Vec3(1.0, 0.0, 0.0);
  EXPECT_NEAR(sup.Compute(in).f_V.x(), 2.0 * (0.15 - 0.03) - 2.0 * 1.0, 1e-12);
  EXPECT_NEAR(sup.Compute(in).f_V.x(), 2.0 * (0.15 - 0.06) - 2.0 * 1.0, 1e-12);
  // Without the gain: no centring
  p.landing.position_gain_per_s2 = 0.0;
  Supervisor plain(p, std::make_unique<FixedLaw>());
  plain.Compute(Measured(0.0, 0.1, 1.0));
  EXPECT_EQ(plain.Compute(Measured(0.03, 0.1, 0.5)).f_V.x(), 0.0);
}

TEST(Supervisor, SetpointWhileServoingIsTheInputTransform) {
  SupervisorParams p;
  Supervisor sup(p, std::make_unique<FixedLaw>());
  OuterCommand u;
  u.psi_rate_d = 0.2;
  u.f_V = Vec3(0.5, -0.4, 0.3);
  const AttitudeSetpoint a = sup.Setpoint(u, 0.1, 0.0);
  const AttitudeSetpoint b =
      SetpointFromOuterCommand(u, p.mass_kg, p.gravity_mps2, 0.1, p.outer_period_s);
  EXPECT_EQ(a.thrust_N, b.thrust_N);
  EXPECT_EQ(a.euler_d.vec(), b.euler_d.vec());
}

TEST(Supervisor, SquareWaveStudyHoldsTheAltitudeAndNeverServos) {
  SupervisorParams p;
  p.square_wave_study = true;
  p.square_wave.amplitude_rad = 0.1;
  p.square_wave.period_s = 2.0;
  auto law = std::make_unique<FixedLaw>();
  FixedLaw* raw = law.get();
  Supervisor sup(p, std::move(law));
  EXPECT_EQ(sup.Compute(Measured(0.0, 0.0, 1.0)).f_V, Vec3::Zero());
  EXPECT_STREQ(sup.diagnostics().mode, "attitude_square_wave");
  EXPECT_EQ(raw->calls, 0);
  for (double t : {0.5, 1.5}) {  // positive half, then negative half
    const AttitudeSetpoint sp = sup.Setpoint(OuterCommand{}, 0.0, t);
    const double sign = t < 1.0 ? 1.0 : -1.0;
    EXPECT_DOUBLE_EQ(sp.euler_d.roll_rad, sign * 0.1);
    EXPECT_DOUBLE_EQ(sp.euler_d.pitch_rad, sign * 0.1);
    // T cos φ cos θ = m g: the vertical thrust balances the weight.
    EXPECT_NEAR(sp.thrust_N * std::cos(sp.euler_d.roll_rad) * std::cos(sp.euler_d.pitch_rad),
                p.mass_kg * p.gravity_mps2, 1e-12);
  }
}

TEST(Supervisor, RejectsAMissingServoLaw) {
  EXPECT_THROW(Supervisor(SupervisorParams{}, nullptr), std::invalid_argument);
}

}  // namespace
}  // namespace ibvs
