// Unmodelled-acceleration estimate (estimation/acceleration_disturbance.hpp): on the exact
// dynamics v̇ = f + c(v, ψ̇) + d it converges to d (constant: to 1e-9; rotating like a circle's
// centripetal acceleration: within the low-pass's lag), is bounded by max_mps2, and ignores
// non-finite input.
#include <gtest/gtest.h>

#include <cmath>

#include "estimation/acceleration_disturbance.hpp"

namespace ibvs {
namespace {

// Euler-exact velocity sequence of v̇ = f + c(v, ψ̇) + d over steps of dt (the estimator's own
// discretisation, so a constant d is recovered exactly).
TEST(AccelerationDisturbance, ConvergesToAConstantDisturbance) {
  AccelerationDisturbanceParams p;
  p.time_constant_s = 0.5;
  AccelerationDisturbanceEstimator est(p);
  const double dt = 0.03, r = 0.2;
  const Vec3 d(0.3, -0.2, 0.1), f(0.05, 0.1, -0.4);
  Vec3 v(0.4, -0.1, 0.2);
  for (int k = 0; k < 300; ++k) {  // 9 s = 18 τ
    est.Update(dt, v, r, f);
    v += dt * (f + Vec3(r * v.y(), -r * v.x(), 0.0) + d);
  }
  EXPECT_LT((est.estimate_mps2() - d).norm(), 1e-6);
}

TEST(AccelerationDisturbance, FollowsARotatingDisturbanceWithTheFilterLag) {
  AccelerationDisturbanceParams p;
  p.time_constant_s = 1.0;
  AccelerationDisturbanceEstimator est(p);
  const double dt = 0.03, a = 0.125, w = 0.25;  // the 2-m, 0.5-m/s circle
  Vec3 v = Vec3::Zero();
  double worst = 0.0;
  for (int k = 0; k < 2000; ++k) {
    const double t = k * dt;
    est.Update(dt, v, 0.0, Vec3::Zero());
    const Vec3 d(a * std::cos(w * t), a * std::sin(w * t), 0.0);
    v += dt * d;
    // the first-order filter's steady response: gain 1/√(1 + (wτ)²) = 0.970, lag atan(wτ)
    if (t > 10.0) worst = std::max(worst, (est.estimate_mps2() - d).norm());
  }
  // |1 − 1/(1 + i w τ)| a = a w τ / √(1 + (w τ)²) = 0.0303 m/s², plus the one-step delay
  EXPECT_LT(worst, 0.035);
  EXPECT_GT(worst, 0.025);
}

TEST(AccelerationDisturbance, IsBoundedAndSkipsBadInput) {
  AccelerationDisturbanceParams p;
  p.max_mps2 = 0.5;
  p.time_constant_s = 0.01;
  AccelerationDisturbanceEstimator est(p);
  est.Update(0.03, Vec3::Zero(), 0.0, Vec3::Zero());
  est.Update(0.03, Vec3(1.0, -1.0, 0.0), 0.0, Vec3::Zero());  // 33 m/s² apparent
  EXPECT_EQ(est.estimate_mps2(), Vec3(0.5, -0.5, 0.0));
  const Vec3 before = est.estimate_mps2();
  est.Update(0.03, Vec3(NAN, 0.0, 0.0), 0.0, Vec3::Zero());
  EXPECT_EQ(est.estimate_mps2(), before);
  // after bad input the history restarts: the next finite v̂ is only stored
  est.Update(0.03, Vec3(5.0, 5.0, 5.0), 0.0, Vec3::Zero());
  EXPECT_EQ(est.estimate_mps2(), before);
  EXPECT_THROW(AccelerationDisturbanceEstimator({true, 0.0, 1.0}), std::invalid_argument);
}

}  // namespace
}  // namespace ibvs
