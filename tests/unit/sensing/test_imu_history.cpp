// ImuHistory: the attitude at a past instant, exact at the samples, interpolated between them
// (yaw across ±π), clamped and counted outside the span.
#include <gtest/gtest.h>

#include <cmath>

#include "sensing/imu_history.hpp"

namespace ibvs {
namespace {

ImuReading Sample(double t, double roll, double pitch, double yaw) {
  ImuReading r;
  r.t_s = t;
  r.euler = {roll, pitch, yaw};
  return r;
}

TEST(ImuHistory, ExactAtSamplesAndLinearBetween) {
  ImuHistory h(1.0);
  h.Push(Sample(0.000, 0.10, -0.20, 1.0));
  h.Push(Sample(0.003, 0.13, -0.26, 1.3));
  const EulerRPY a = h.AttitudeAt(0.003);
  EXPECT_EQ(a.roll_rad, 0.13);  // the sample itself, bit for bit
  EXPECT_EQ(a.yaw_rad, 1.3);
  const EulerRPY m = h.AttitudeAt(0.001);
  EXPECT_NEAR(m.roll_rad, 0.11, 1e-12);
  EXPECT_NEAR(m.pitch_rad, -0.22, 1e-12);
  EXPECT_NEAR(m.yaw_rad, 1.1, 1e-12);
  EXPECT_EQ(h.clamped(), 0);
}

TEST(ImuHistory, YawInterpolatesTheShortWayAcrossPi) {
  ImuHistory h(1.0);
  h.Push(Sample(0.0, 0.0, 0.0, M_PI - 0.1));
  h.Push(Sample(0.1, 0.0, 0.0, -M_PI + 0.1));  // 0.2 rad further, across ±π
  EXPECT_NEAR(std::fabs(h.AttitudeAt(0.05).yaw_rad), M_PI, 1e-12);
  EXPECT_NEAR(h.AttitudeAt(0.025).yaw_rad, M_PI - 0.05, 1e-12);
}

TEST(ImuHistory, KeepsItsSpanAndClampsOutside) {
  ImuHistory h(0.1);
  for (int k = 0; k <= 100; ++k) h.Push(Sample(0.003 * k, 0.001 * k, 0.0, 0.0));
  // The oldest kept sample is within 0.1 s of the newest (0.3 s): a query at 0.15 s is clamped.
  const EulerRPY old = h.AttitudeAt(0.15);
  EXPECT_EQ(h.clamped(), 1);
  EXPECT_GE(old.roll_rad, 0.001 * 66 - 1e-12);
  EXPECT_NEAR(h.AttitudeAt(0.25).roll_rad, 0.25 / 3.0, 1e-12);  // inside: interpolated
  EXPECT_EQ(h.AttitudeAt(0.5).roll_rad, 0.1);                   // after the newest: clamped
  EXPECT_EQ(h.clamped(), 2);
}

TEST(ImuHistory, ASampleAtTheSameTimeReplacesTheLast) {
  ImuHistory h(1.0);
  h.Push(Sample(0.0, 0.0, 0.0, 0.0));
  h.Push(Sample(0.03, 0.1, 0.0, 0.0));
  h.Push(Sample(0.03, 0.2, 0.0, 0.0));
  EXPECT_EQ(h.AttitudeAt(0.03).roll_rad, 0.2);
  EXPECT_NEAR(h.AttitudeAt(0.015).roll_rad, 0.1, 1e-12);
}

TEST(ImuHistory, EmptyIsAnError) {
  ImuHistory h(1.0);
  EXPECT_THROW(h.AttitudeAt(0.0), std::logic_error);
}

}  // namespace
}  // namespace ibvs
