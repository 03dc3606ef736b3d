// Input transformation (3.23), yaw reference (3.24), forward map (3.1).
#include <gtest/gtest.h>

#include <cmath>

#include "control/input_transform.hpp"

namespace ibvs {
namespace {

constexpr double kMass = 1.2, kG = 9.8, kTs = 0.03;

TEST(InputTransform, ZeroInputIsHoverLevel) {
  OuterCommand u;
  const AttitudeSetpoint sp = SetpointFromOuterCommand(u, kMass, kG, 0.7, kTs);
  EXPECT_NEAR(sp.thrust_N, kMass * kG, 1e-12);
  EXPECT_NEAR(sp.euler_d.roll_rad, 0.0, 1e-15);
  EXPECT_NEAR(sp.euler_d.pitch_rad, 0.0, 1e-15);
  EXPECT_NEAR(sp.euler_d.yaw_rad, 0.7, 1e-15);
}

TEST(InputTransform, LeftHandSideOf323MatchesForwardMap31) {
  for (int i = 0; i < 20; ++i) {
    const double T = 5.0 + i, phi = 0.4 * std::sin(i), theta = 0.5 * std::cos(1.3 * i);
    const Vec3 f = OuterInputFromThrustAttitude(T, {phi, theta, 2.0}, kMass, kG);
    EXPECT_NEAR(f.x(), -T / kMass * std::sin(theta) * std::cos(phi), 1e-12);
    EXPECT_NEAR(f.y(), T / kMass * std::sin(phi), 1e-12);
    EXPECT_NEAR(f.z(), -T / kMass * std::cos(theta) * std::cos(phi) + kG, 1e-12);
  }
}

// Round trip forward(inverse(f)) = f within 1e-12 over a grid that includes f3 > g.
TEST(InputTransform, RoundTripGrid) {
  const double vals[] = {-15.0, -5.0, -1.0, -0.1, 0.0, 0.1, 1.0, 5.0, 15.0};
  const double f3s[] = {-20.0, -5.0, 0.0, 4.0, 9.0, 9.7, 10.5, 20.0};
  for (double f1 : vals)
    for (double f2 : vals)
      for (double f3 : f3s) {
        OuterCommand u;
        u.f_V = Vec3(f1, f2, f3);
        const AttitudeSetpoint sp = SetpointFromOuterCommand(u, kMass, kG, 0.0, kTs);
        const Vec3 back = OuterInputFromThrustAttitude(sp.thrust_N, sp.euler_d, kMass, kG);
        EXPECT_LT((back - u.f_V).norm(), 1e-12 * (1.0 + u.f_V.norm()))
            << f1 << " " << f2 << " " << f3;
      }
}

// Inverse(forward(T, φ, θ)) recovers the set-point in normal flight (|φ|, |θ| < π/2).
TEST(InputTransform, InverseRecoversAttitude) {
  for (int i = 0; i < 50; ++i) {
    const double T = 2.0 + 0.5 * i, phi = 1.4 * std::sin(0.7 * i), theta = 1.4 * std::cos(1.1 * i);
    OuterCommand u;
    u.f_V = OuterInputFromThrustAttitude(T, {phi, theta, 0.0}, kMass, kG);
    const AttitudeSetpoint sp = SetpointFromOuterCommand(u, kMass, kG, 0.0, kTs);
    EXPECT_NEAR(sp.thrust_N, T, 1e-11);
    EXPECT_NEAR(sp.euler_d.roll_rad, phi, 1e-11);
    EXPECT_NEAR(sp.euler_d.pitch_rad, theta, 1e-11);
  }
}

// Erratum check: the thesis's atan(f1/(f3 − g)) equals atan2 for f3 < g but not for f3 ≥ g.
TEST(InputTransform, ThesisAtanFormValidOnlyBelowGravity) {
  // f3 < g: identical.
  for (double f1 : {-3.0, -0.5, 0.5, 3.0}) {
    const Vec3 f(f1, 0.7, 2.0);
    OuterCommand u;
    u.f_V = f;
    EXPECT_NEAR(ThesisPitchFromOuterInput(f, kG),
                SetpointFromOuterCommand(u, kMass, kG, 0.0, kTs).euler_d.pitch_rad, 1e-14);
  }
  // f3 > g: the atan form does not reproduce f through (3.1).
  const Vec3 f(1.0, 0.5, 12.0);
  const double rho = std::sqrt(1.0 + 0.25 + (12.0 - kG) * (12.0 - kG));
  const EulerRPY eta{std::asin(0.5 / rho), ThesisPitchFromOuterInput(f, kG), 0.0};
  const Vec3 back = OuterInputFromThrustAttitude(kMass * rho, eta, kMass, kG);
  EXPECT_GT((back - f).norm(), 1.0);
  // f3 = g exactly: atan(f1 / +0) = +π/2 while f1 > 0 needs θ = −π/2.
  EXPECT_NEAR(ThesisPitchFromOuterInput(Vec3(1.0, 0.0, kG), kG), M_PI / 2, 1e-15);
  OuterCommand u;
  u.f_V = Vec3(1.0, 0.0, kG);
  EXPECT_NEAR(SetpointFromOuterCommand(u, kMass, kG, 0.0, kTs).euler_d.pitch_rad, -M_PI / 2, 1e-15);
}

TEST(InputTransform, FreeFallDemandIsFinite) {
  OuterCommand u;
  u.f_V = Vec3(0.0, 0.0, kG);
  const AttitudeSetpoint sp = SetpointFromOuterCommand(u, kMass, kG, 0.0, kTs);
  EXPECT_EQ(sp.thrust_N, 0.0);
  EXPECT_EQ(sp.euler_d.roll_rad, 0.0);
  EXPECT_EQ(sp.euler_d.pitch_rad, 0.0);
}

TEST(InputTransform, YawReference324) {
  OuterCommand u;
  u.psi_rate_d = 0.4;
  EXPECT_NEAR(SetpointFromOuterCommand(u, kMass, kG, -0.174, kTs).euler_d.yaw_rad,
              -0.174 + 0.4 * kTs, 1e-15);
  // Wrapped across ±π.
  u.psi_rate_d = 1.0;
  EXPECT_NEAR(SetpointFromOuterCommand(u, kMass, kG, M_PI - 0.01, kTs).euler_d.yaw_rad,
              -M_PI + 0.02, 1e-12);
}

}  // namespace
}  // namespace ibvs
