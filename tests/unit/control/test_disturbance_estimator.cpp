// The disturbance estimate of the offset-free NMPC (control/disturbance_estimator.hpp) on
// synthetic IMU readings: what the accelerometer shows beyond the commanded thrust, rotated
// into V, low-passed with the stated time constant and bounded.
#include <gtest/gtest.h>

#include <cmath>

#include "common/frames.hpp"
#include "control/disturbance_estimator.hpp"

namespace ibvs {
namespace {

constexpr double kMass = 1.2;

/// The reading of a vehicle at (φ, θ, ψ) whose thrust T and an extra acceleration d_V (V frame)
/// act on it: f_B = −(T/m) b3 + R_VBᵀ d_V.
ImuReading Reading(double t, double roll, double pitch, double yaw, double thrust_N,
                   const Vec3& d_V) {
  ImuReading r;
  r.t_s = t;
  r.euler = {roll, pitch, yaw};
  r.specific_force_B = Vec3(0, 0, -thrust_N / kMass) +
                       RotationVirtualFromCamera({roll, pitch, 0.0}).transpose() * d_V;
  return r;
}

TEST(DisturbanceEstimator, ConvergesToAConstantDisturbanceWithItsTimeConstant) {
  DisturbanceEstimatorParams p;
  p.time_constant_s = 0.5;
  p.max_mps2 = 5.0;
  p.mass_kg = kMass;
  const Vec3 d(0.4, -0.3, 0.2);
  // Tilted and yawed: the estimate is in V whatever the attitude and the heading.
  DisturbanceEstimator e(p);
  const double dt = 0.001, T = 14.0;
  e.Update(Reading(0.0, 0.1, -0.15, 1.0, T, d), T);
  EXPECT_EQ(e.estimate_V(), Vec3::Zero());  // the first sample starts the clock
  double t = 0.0;
  while (t < 0.5 - 1e-9) {
    t += dt;
    e.Update(Reading(t, 0.1, -0.15, 1.0, T, d), T);
  }
  // After τ: 1 − (τ/(τ + Δt))^(τ/Δt) = 63.2 % of the step (1 − e⁻¹ for Δt ≪ τ)
  const double frac = 1.0 - std::pow(0.5 / (0.5 + dt), 500.0);
  EXPECT_NEAR(frac, 1.0 - std::exp(-1.0), 1e-3);
  EXPECT_LT((e.estimate_V() - frac * d).norm(), 1e-9);
  for (int k = 0; k < 10000; ++k) {
    t += dt;
    e.Update(Reading(t, 0.1, -0.15, 1.0, T, d), T);
  }
  EXPECT_LT((e.estimate_V() - d).norm(), 1e-9);
  // After a gap longer than τ (another law was flying) the next sample only restarts the clock
  t += 0.6;
  e.Update(Reading(t, 0.0, 0.0, 0.0, T, Vec3::Zero()), 5.0);
  EXPECT_LT((e.estimate_V() - d).norm(), 1e-9);
  t += dt;
  e.Update(Reading(t, 0.1, -0.15, 1.0, T, d), T);
  EXPECT_LT((e.estimate_V() - d).norm(), 1e-9);
}

TEST(DisturbanceEstimator, HoverShowsNoneAndTheBoundHolds) {
  DisturbanceEstimatorParams p;
  p.mass_kg = kMass;
  p.max_mps2 = 0.5;
  DisturbanceEstimator hover(p), strong(p);
  for (int k = 0; k <= 5000; ++k) {
    const double t = 0.003 * k;
    hover.Update(Reading(t, 0.0, 0.0, 0.3, kMass * 9.8, Vec3::Zero()), kMass * 9.8);
    strong.Update(Reading(t, 0.0, 0.0, 0.0, 11.0, Vec3(3.0, 0.0, 4.0)), 11.0);
  }
  EXPECT_LT(hover.estimate_V().norm(), 1e-12);
  EXPECT_NEAR(strong.estimate_V().norm(), 0.5, 1e-12);  // along (3, 0, 4)/5
  EXPECT_NEAR(strong.estimate_V().x() / strong.estimate_V().z(), 0.75, 1e-9);
}

TEST(DisturbanceEstimator, SkipsNonFiniteSamplesAndRejectsBadParameters) {
  DisturbanceEstimatorParams p;
  p.mass_kg = kMass;
  DisturbanceEstimator e(p);
  e.Update(Reading(0.0, 0.0, 0.0, 0.0, 11.0, Vec3(0.2, 0, 0)), 11.0);
  ImuReading bad = Reading(0.003, 0.0, 0.0, 0.0, 11.0, Vec3(0.2, 0, 0));
  bad.specific_force_B.x() = std::nan("");
  e.Update(bad, 11.0);
  EXPECT_EQ(e.estimate_V(), Vec3::Zero());
  e.Update(Reading(0.006, 0.0, 0.0, 0.0, 11.0, Vec3(0.2, 0, 0)), 11.0);
  EXPECT_TRUE(e.estimate_V().allFinite());
  EXPECT_GT(e.estimate_V().x(), 0.0);
  for (const double bad_value : {0.0, -1.0, std::nan("")}) {
    DisturbanceEstimatorParams q = p;
    q.time_constant_s = bad_value;
    EXPECT_THROW(DisturbanceEstimator{q}, std::invalid_argument);
    q = p;
    q.max_mps2 = bad_value;
    EXPECT_THROW(DisturbanceEstimator{q}, std::invalid_argument);
  }
}

}  // namespace
}  // namespace ibvs
