// Discrete 1-cosine gust shape (MIL-F-8785C), tolerance 1e-12 unless stated.
#include <gtest/gtest.h>

#include <stdexcept>

#include "disturbance/gust.hpp"

namespace ibvs {
namespace {

TEST(Gust, OneCosineShapeFromDuration) {
  GustParams p;
  p.amplitude_mps = 3.0;
  p.direction_N = Vec3(0.0, 2.0, 0.0);  // normalised: towards east
  p.start_s = 1.0;
  p.duration_s = 4.0;
  const ResolvedGust g = ResolveGust(p, /*airspeed unused*/ 0.0);
  EXPECT_DOUBLE_EQ(g.end_s(), 5.0);
  // Zero before the start, at the start, at the end and after.
  for (double t : {-10.0, 0.0, 0.999999, 1.0, 5.0, 5.000001, 100.0})
    EXPECT_EQ(GustVelocityN(g, t), Vec3::Zero()) << "t = " << t;
  // Peak at the middle, half amplitude at the quarter points, along the direction.
  EXPECT_LT((GustVelocityN(g, 3.0) - Vec3(0, 3, 0)).norm(), 1e-12);
  EXPECT_NEAR(GustShape(g, 2.0), 0.5, 1e-12);
  EXPECT_NEAR(GustShape(g, 4.0), 0.5, 1e-12);
  // Closed form (1 − cos(2π τ / T)) / 2 everywhere in the pulse; symmetric about the peak.
  for (double tau = 0.0; tau <= 4.0; tau += 0.137) {
    EXPECT_NEAR(GustShape(g, 1.0 + tau), 0.5 * (1 - std::cos(2 * M_PI * tau / 4.0)), 1e-12);
    EXPECT_NEAR(GustShape(g, 3.0 + tau / 2), GustShape(g, 3.0 - tau / 2), 1e-12);
  }
  // Continuous near the joins (|Δ| ≤ slope · δ).
  EXPECT_NEAR(GustShape(g, 1.0 + 1e-9), 0.0, 1e-12);
  EXPECT_NEAR(GustShape(g, 5.0 - 1e-9), 0.0, 1e-12);
}

TEST(Gust, LengthUsesAirspeedAndHold) {
  GustParams p;
  p.amplitude_mps = -2.0;  // a negative amplitude blows against direction_N
  p.length_m = 10.0;       // d_m
  p.hold_s = 1.0;
  p.start_s = 0.5;
  const ResolvedGust g = ResolveGust(p, /*V=*/4.0);
  EXPECT_DOUBLE_EQ(g.rise_s, 2.5);  // d_m / V
  EXPECT_DOUBLE_EQ(g.end_s(), 0.5 + 2 * 2.5 + 1.0);
  EXPECT_NEAR(GustShape(g, 0.5 + 1.25), 0.5, 1e-12);  // quarter of the rise+fall
  EXPECT_NEAR(GustShape(g, 3.0), 1.0, 1e-12);         // end of the rise
  EXPECT_NEAR(GustShape(g, 3.7), 1.0, 1e-12);         // hold
  EXPECT_NEAR(GustShape(g, 4.0 + 1.25), 0.5, 1e-12);  // quarter of the fall
  EXPECT_LT((GustVelocityN(g, 3.5) - Vec3(-2, 0, 0)).norm(), 1e-12);
  EXPECT_EQ(GustShape(g, 6.5), 0.0);
}

TEST(Gust, RejectsInvalid) {
  GustParams p;
  p.direction_N = Vec3::Zero();
  EXPECT_THROW(ResolveGust(p, 1.0), std::invalid_argument);
  p = GustParams{};
  p.duration_s = 0.0;
  EXPECT_THROW(ResolveGust(p, 1.0), std::invalid_argument);
  p = GustParams{};
  p.length_m = 5.0;
  EXPECT_THROW(ResolveGust(p, 0.0), std::invalid_argument);
  p = GustParams{};
  p.hold_s = -1.0;
  EXPECT_THROW(ResolveGust(p, 1.0), std::invalid_argument);
}

}  // namespace
}  // namespace ibvs
