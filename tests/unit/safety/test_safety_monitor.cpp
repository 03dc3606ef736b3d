// Safety monitor (safety/safety_monitor.hpp) on hand-made state sequences: contact onsets are
// classified as crash or touchdown with the documented limits, the floor and the fly-away
// bounds fire once, and on_crash decides whether the run is stopped.
#include <gtest/gtest.h>

#include "safety/safety_monitor.hpp"

namespace ibvs {
namespace {

PlantState State(double t, const Vec3& p, const Vec3& v, double roll = 0.0) {
  PlantState x;
  x.t_s = t;
  x.p_NB_N = p;
  x.v_NB_N = v;
  x.R_NB = RotationFromEuler(EulerRPY{roll, 0.0, 0.0});
  return x;
}

const std::vector<VehicleContact> kNone;
const std::vector<VehicleContact> kGround{{"ground", Vec3::Zero()}};

TEST(SafetyMonitor, ADropFromTwoMetresIsACrashThatStopsTheRun) {
  SafetyMonitor m(SafetyParams{});
  m.Step(State(0.0, Vec3(0, 0, -2.0), Vec3(0, 0, 0)), kNone, false);
  EXPECT_FALSE(m.stop_requested());
  // sqrt(2 g h) = 6.26 m/s at the ground.
  m.Step(State(0.639, Vec3(0, 0, -0.02), Vec3(0.1, 0, 6.26)), kGround, false);
  ASSERT_EQ(m.report().events.size(), 1u);
  const ImpactEvent& e = m.report().events[0];
  EXPECT_EQ(e.kind, ImpactEvent::Kind::kCrash);
  EXPECT_EQ(e.surface, "ground");
  EXPECT_DOUBLE_EQ(e.normal_speed_mps, 6.26);
  EXPECT_DOUBLE_EQ(e.tangential_speed_mps, 0.1);
  EXPECT_DOUBLE_EQ(e.t_s, 0.639);
  EXPECT_TRUE(m.stop_requested());
  EXPECT_EQ(m.report().crashes(), 1);
  EXPECT_NE(m.report().stop_reason.find("crash: ground contact at t=0.639 s"), std::string::npos)
      << m.report().stop_reason;
}

TEST(SafetyMonitor, OneImpactPerContactOnsetWhenContinuing) {
  SafetyParams p;
  p.on_crash = OnCrash::kContinue;
  SafetyMonitor m(p);
  const Vec3 ground(0, 0, -0.02);
  m.Step(State(0.0, ground, Vec3(0, 0, 2)), kGround, false);    // impact
  m.Step(State(0.001, ground, Vec3(0, 0, 0)), kGround, false);  // still in contact
  m.Step(State(0.002, ground, Vec3(0, 0, -1)), kNone, false);   // bounced off
  m.Step(State(0.5, ground, Vec3(0, 0, 1.5)), kGround, false);  // second impact
  EXPECT_EQ(m.report().crashes(), 2);
  EXPECT_DOUBLE_EQ(m.report().events[1].normal_speed_mps, 1.5);
  EXPECT_FALSE(m.stop_requested());
}

TEST(SafetyMonitor, ACommandedGentleLandingIsATouchdown) {
  SafetyMonitor m(SafetyParams{});
  // Motors cut at 5 cm with 0.3 m/s of descent: sqrt(0.3² + 2 g 0.03) = 0.83 m/s at contact.
  m.Step(State(10.0, Vec3(0, 0, -0.02), Vec3(0.05, 0, 0.83)), kGround, true);
  ASSERT_EQ(m.report().events.size(), 1u);
  EXPECT_EQ(m.report().events[0].kind, ImpactEvent::Kind::kTouchdown);
  EXPECT_EQ(m.report().crashes(), 0);
  EXPECT_FALSE(m.stop_requested());
}

TEST(SafetyMonitor, ACommandedLandingOutsideTheLimitsIsACrash) {
  const SafetyParams p;
  for (const auto& [v, roll] : {std::pair<Vec3, double>{Vec3(0, 0, 1.2), 0.0},  // too fast down
                                {Vec3(0.6, 0, 0.5), 0.0},                       // sliding
                                {Vec3(0, 0, 0.5), 0.35}}) {                     // tilted
    SafetyMonitor m(p);
    m.Step(State(1.0, Vec3(0, 0, -0.02), v, roll), kGround, true);
    ASSERT_EQ(m.report().events.size(), 1u);
    EXPECT_EQ(m.report().events[0].kind, ImpactEvent::Kind::kCrash) << v.transpose() << " " << roll;
  }
}

TEST(SafetyMonitor, ALandingOffTheMovingTargetIsACrashWhenTheLateralLimitIsSet) {
  // The board's centre has moved to (1.0, 0.5); the vehicle lands gently at (1.08, 0.56), i.e.
  // 0.10 m from it. Limit 0.12 m: a touchdown; 0.09 m: a crash; 0 (default): no limit.
  const Vec3 at(1.08, 0.56, -0.02), board_velocity(0.5, 0, 0);
  const std::vector<VehicleContact> board{{"board", Vec3::Zero()}};
  for (const auto& [limit, kind] :
       {std::pair<double, ImpactEvent::Kind>{0.12, ImpactEvent::Kind::kTouchdown},
        {0.09, ImpactEvent::Kind::kCrash},
        {0.0, ImpactEvent::Kind::kTouchdown}}) {
    SafetyParams p;
    p.touchdown_max_lateral_error_m = limit;
    SafetyMonitor m(p);
    m.SetTargetMotion(Vec3(1.0, 0.5, 0), board_velocity);
    // 0.55 m/s over the ground, 0.05 m/s relative to the board: gentle relative to it
    m.Step(State(3.0, at, Vec3(0.55, 0, 0.3)), board, true);
    ASSERT_EQ(m.report().events.size(), 1u);
    const ImpactEvent& e = m.report().events[0];
    EXPECT_EQ(e.kind, kind) << "limit " << limit;
    EXPECT_NEAR(e.lateral_error_m, 0.1, 1e-12);
    EXPECT_NEAR(e.tangential_speed_mps, 0.05, 1e-12);
    if (kind == ImpactEvent::Kind::kCrash) {
      EXPECT_NE(m.report().stop_reason.find("0.100 m from the target"), std::string::npos)
          << m.report().stop_reason;
    }
  }
}

TEST(SafetyMonitor, AGrazeWhileServoingIsACrash) {
  // Skimming the board at 1.5 m/s horizontally, 0.05 m/s down: any uncommanded contact is one.
  SafetyMonitor m(SafetyParams{});
  m.Step(State(3.0, Vec3(0.2, 0, -0.021), Vec3(1.5, 0, 0.05)), {{"board", Vec3(0.2, 0, -0.0005)}},
         false);
  ASSERT_EQ(m.report().events.size(), 1u);
  EXPECT_EQ(m.report().events[0].kind, ImpactEvent::Kind::kCrash);
  EXPECT_EQ(m.report().events[0].surface, "board");
  EXPECT_DOUBLE_EQ(m.report().events[0].tangential_speed_mps, 1.5);
}

TEST(SafetyMonitor, AltitudeFloorOncePerDescentAndNotWhileLanding) {
  SafetyParams p;
  p.altitude_floor_m = 0.3;
  p.on_crash = OnCrash::kContinue;
  SafetyMonitor m(p);
  m.Step(State(0.0, Vec3(0, 0, -0.25), Vec3(0, 0, 1)), kNone, false);  // 0.248 m: breach
  m.Step(State(0.1, Vec3(0, 0, -0.2), Vec3(0, 0, 1)), kNone, false);   // still below
  m.Step(State(0.2, Vec3(0, 0, -0.5), Vec3(0, 0, -1)), kNone, false);  // back up
  m.Step(State(0.3, Vec3(0, 0, -0.1), Vec3(0, 0, 0.3)), kNone, true);  // landing: allowed
  ASSERT_EQ(m.report().events.size(), 1u);
  EXPECT_EQ(m.report().events[0].kind, ImpactEvent::Kind::kFloor);
  EXPECT_EQ(m.report().crashes(), 1);
}

TEST(SafetyMonitor, FlyAwayStopsTheRunEvenWhenContinuingAfterCrashes) {
  SafetyParams p;
  p.on_crash = OnCrash::kContinue;
  p.flyaway_distance_m = 10.0;
  p.altitude_ceiling_m = 8.0;
  p.target_centre_N = Vec2(1.0, 0.0);
  SafetyMonitor far(p);
  far.Step(State(0.0, Vec3(10.9, 0, -2), Vec3::Zero()), kNone, false);  // 9.9 m from the centre
  EXPECT_FALSE(far.stop_requested());
  far.Step(State(0.1, Vec3(11.1, 0, -2), Vec3::Zero()), kNone, false);  // 10.1 m
  EXPECT_TRUE(far.report().flyaway);
  EXPECT_TRUE(far.stop_requested());
  EXPECT_NE(far.report().stop_reason.find("flyaway_distance_m"), std::string::npos);
  SafetyMonitor high(p);
  high.Step(State(0.0, Vec3(1, 0, -8.1), Vec3::Zero()), kNone, false);
  EXPECT_TRUE(high.report().flyaway);
  EXPECT_NE(high.report().stop_reason.find("altitude_ceiling_m"), std::string::npos);
}

}  // namespace
}  // namespace ibvs
