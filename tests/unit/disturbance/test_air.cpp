// The air stage (disturbance/air.hpp): calm air without wind, the drag of a steady wind equal
// to ComputeAeroDrag on the relative velocity, the wind advancing one step per Step(), and the
// gust end times.
#include <gtest/gtest.h>

#include "disturbance/air.hpp"

namespace ibvs {
namespace {

TEST(AirDisturbance, CalmAirHasNoWindAndNoGusts) {
  AirDisturbance air(AirParams{}, 1);
  EXPECT_FALSE(air.drag_enabled());
  EXPECT_EQ(air.wind_N(), Vec3::Zero());
  air.Step();
  EXPECT_EQ(air.wind_N(), Vec3::Zero());
  EXPECT_TRUE(air.gust_end_times_s().empty());
}

TEST(AirDisturbance, SteadyWindDragIsTheDragOfTheRelativeVelocity) {
  AirParams p;
  p.drag_enabled = true;
  p.wind_enabled = true;
  p.wind.constant.push_back({Vec3(0.0, -2.0, 0.0)});
  AirDisturbance air(p, 1);
  air.Step();
  EXPECT_LT((air.wind_N() - Vec3(0.0, -2.0, 0.0)).norm(), 1e-12);
  const Mat3 R = RotationFromEuler(EulerRPY{0.1, -0.05, 0.4});
  const Vec3 v(0.5, 0.2, -0.1);
  const AeroWrench a = air.Wrench(R, v);
  const AeroWrench b = ComputeAeroDrag(p.drag, R, v, Vec3(0.0, -2.0, 0.0));
  EXPECT_LT((a.force_N - b.force_N).norm(), 1e-15);
  EXPECT_LT((a.torque_B - b.torque_B).norm(), 1e-15);
  // Pushed downwind (−n2): the drag force has a negative n2 component.
  EXPECT_LT(a.force_N.y(), 0.0);
}

TEST(AirDisturbance, GustEndTimesAndTheGustPassingWithTheSteps) {
  AirParams p;
  p.wind_enabled = true;
  p.wind.dt_s = 0.01;
  GustParams g;
  g.amplitude_mps = 2.0;
  g.direction_N = Vec3(1, 0, 0);
  g.start_s = 0.1;
  g.duration_s = 0.2;
  p.wind.gusts.push_back(g);
  AirDisturbance air(p, 1);
  ASSERT_EQ(air.gust_end_times_s().size(), 1u);
  EXPECT_NEAR(air.gust_end_times_s()[0], 0.3, 1e-12);
  for (int i = 0; i < 20; ++i) air.Step();  // t = 0.2: the middle of the 1-cosine
  EXPECT_NEAR(air.wind_N().x(), 2.0, 1e-9);
}

}  // namespace
}  // namespace ibvs
