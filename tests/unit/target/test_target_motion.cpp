// Scripted target motion (target/target_motion.hpp): velocities are the time derivatives of the
// positions (central differences), each motion has its defining geometry, the random walk is
// seeded and has its stationary spread, and bad parameters are rejected by name.
#include <gtest/gtest.h>

#include <cmath>

#include "common/frames.hpp"
#include "target/target_motion.hpp"

namespace ibvs {
namespace {

TargetMotionParams Deck() {
  TargetMotionParams p;
  p.type = TargetMotionType::kShipDeck;
  p.velocity_ned_mps = Vec3(0.3, 0.0, 0.0);
  p.heave_m = {{0.2, 0.2, 0.0}, {0.05, 0.53, 1.0}};
  p.roll_rad = {{5.0 * M_PI / 180.0, 0.1, 0.0}};
  p.pitch_rad = {{2.0 * M_PI / 180.0, 0.13, 0.4}};
  return p;
}

std::vector<TargetMotionParams> Smooth() {
  std::vector<TargetMotionParams> out;
  TargetMotionParams p;
  p.type = TargetMotionType::kConstantVelocity;
  p.velocity_ned_mps = Vec3(0.5, -0.2, 0.0);
  out.push_back(p);
  p = TargetMotionParams();
  p.type = TargetMotionType::kCircle;
  p.circle_centre_ne_m = Vec2(0.0, 2.0);
  p.speed_mps = 0.5;
  out.push_back(p);
  p.speed_mps = -0.7;
  p.circle_centre_ne_m = Vec2(1.0, -1.5);
  out.push_back(p);
  p = TargetMotionParams();
  p.type = TargetMotionType::kWaypoints;
  p.waypoints_ne_m = {Vec2(2.0, 0.0), Vec2(2.0, 0.1), Vec2(0.0, 1.0)};  // 0.1 m: triangular
  p.speed_mps = 0.5;
  p.accel_mps2 = 0.4;
  out.push_back(p);
  out.push_back(Deck());
  return out;
}

// v = dp/dt and ω_T from dR/dt = R [ω_T]× by central differences (h = 1e-5 s; tolerance 1e-6).
TEST(TargetMotion, VelocitiesAreTheDerivativesOfThePose) {
  const double h = 1e-5;
  for (const TargetMotionParams& p : Smooth()) {
    TargetMotion m(p);
    for (double t = 0.013; t < 30.0; t += 0.731) {
      const TargetState x = m.At(t), xp = m.At(t + h), xm = m.At(t - h);
      const Vec3 v_fd = (xp.p_NT_N - xm.p_NT_N) / (2 * h);
      EXPECT_LT((v_fd - x.v_NT_N).norm(), 1e-6) << static_cast<int>(p.type) << " t " << t;
      const Mat3 W = x.R_NT.transpose() * (xp.R_NT - xm.R_NT) / (2 * h);
      const Vec3 w_fd(W(2, 1), W(0, 2), W(1, 0));
      EXPECT_LT((w_fd - x.w_NT_T).norm(), 1e-6) << static_cast<int>(p.type) << " t " << t;
    }
  }
}

TEST(TargetMotion, EveryMotionStartsAtTheStaticPose) {
  for (TargetMotionParams p : Smooth()) {
    const TargetState x = TargetMotion(p).At(0.0);
    // the deck's heave and tilt start at their sinusoids' values, the others at rest pose
    if (p.type == TargetMotionType::kShipDeck) continue;
    EXPECT_LT(x.p_NT_N.norm(), 1e-12);
    EXPECT_TRUE(x.R_NT.isIdentity(0.0));
  }
  TargetMotionParams s;
  const TargetState x = TargetMotion(s).At(12.0);
  EXPECT_EQ(x.p_NT_N, Vec3::Zero());
  EXPECT_EQ(x.v_NT_N, Vec3::Zero());
  EXPECT_FALSE(s.moving());
  // height_m lifts every motion (and makes a static board a moved one)
  s.height_m = 0.5;
  EXPECT_TRUE(s.moving());
  EXPECT_EQ(TargetMotion(s).At(3.0).p_NT_N, Vec3(0.0, 0.0, -0.5));
  TargetMotionParams d = Deck();
  d.height_m = 0.5;
  EXPECT_NEAR(TargetMotion(d).At(2.0).p_NT_N.z() - TargetMotion(Deck()).At(2.0).p_NT_N.z(), -0.5,
              1e-15);
  s.height_m = -0.1;
  EXPECT_THROW(TargetMotion{s}, std::invalid_argument);
}

TEST(TargetMotion, CircleKeepsItsRadiusAndSpeed) {
  TargetMotionParams p;
  p.type = TargetMotionType::kCircle;
  p.circle_centre_ne_m = Vec2(0.0, 2.0);
  p.speed_mps = 0.5;
  TargetMotion m(p);
  for (double t = 0.0; t < 40.0; t += 1.3) {
    const TargetState x = m.At(t);
    EXPECT_NEAR((x.p_NT_N.head<2>() - p.circle_centre_ne_m).norm(), 2.0, 1e-12);
    EXPECT_NEAR(x.v_NT_N.norm(), 0.5, 1e-12);
    EXPECT_EQ(x.p_NT_N.z(), 0.0);
  }
  // positive speed: positive about the down axis (n towards e). The start lies on the −e side
  // of the centre (0, 2), so the board first moves +n
  EXPECT_GT(m.At(0.1).p_NT_N.x(), 0.0);
  EXPECT_NEAR(m.At(0.1).v_NT_N.x(), 0.5, 1e-3);
  // one lap takes 2π r / v
  EXPECT_LT(m.At(2.0 * M_PI * 2.0 / 0.5).p_NT_N.norm(), 1e-9);
}

TEST(TargetMotion, WaypointsStopAtEachWaypointAndKeepTheSpeedLimits) {
  TargetMotionParams p = Smooth()[3];
  TargetMotion m(p);
  // Segment 1: 2 m at 0.5 m/s, a = 0.4: 1.25 s ramps, 2.75 s cruise (0.3125 m per ramp)
  EXPECT_NEAR(m.At(1.25).v_NT_N.norm(), 0.5, 1e-12);
  EXPECT_NEAR(m.At(1.25).p_NT_N.x(), 0.3125, 1e-12);
  const TargetState w1 = m.At(5.25);
  EXPECT_LT((w1.p_NT_N.head<2>() - Vec2(2.0, 0.0)).norm(), 1e-12);
  EXPECT_LT(w1.v_NT_N.norm(), 1e-12);
  // Segment 2: 0.1 m, triangular: peak √(a L) = 0.2 m/s after 0.5 s, at the waypoint after 1 s
  EXPECT_NEAR(m.At(5.75).v_NT_N.norm(), 0.2, 1e-12);
  EXPECT_LT((m.At(6.25).p_NT_N.head<2>() - Vec2(2.0, 0.1)).norm(), 1e-12);
  double vmax = 0.0;
  for (double t = 0.0; t < 30.0; t += 0.01) vmax = std::max(vmax, m.At(t).v_NT_N.norm());
  EXPECT_LE(vmax, 0.5 + 1e-12);
  // rest at the last one
  EXPECT_LT((m.At(100.0).p_NT_N.head<2>() - Vec2(0.0, 1.0)).norm(), 1e-12);
  EXPECT_EQ(m.At(100.0).v_NT_N.norm(), 0.0);
}

TEST(TargetMotion, DeckHeavesRollsAndPitches) {
  TargetMotion m(Deck());
  double zmax = 0.0, rmax = 0.0;
  for (double t = 0.0; t < 100.0; t += 0.01) {
    const TargetState x = m.At(t);
    const EulerRPY e = EulerFromRotation(x.R_NT);
    zmax = std::max(zmax, std::fabs(x.p_NT_N.z()));
    rmax = std::max(rmax, std::fabs(e.roll_rad));
    EXPECT_NEAR(e.yaw_rad, 0.0, 1e-12);
    EXPECT_NEAR(x.p_NT_N.x(), 0.3 * t, 1e-12);
  }
  EXPECT_LE(zmax, 0.25 + 1e-12);
  EXPECT_GT(zmax, 0.2);  // the two heave terms meet within 100 s
  EXPECT_NEAR(rmax, 5.0 * M_PI / 180.0, 1e-4);
}

TEST(TargetMotion, RandomWalkIsSeededTrapezoidalAndHasItsSpread) {
  TargetMotionParams p;
  p.type = TargetMotionType::kRandomWalk;
  p.speed_std_mps = 0.3;
  p.correlation_time_s = 2.0;
  p.dt_s = 0.01;
  p.seed = 7;
  TargetMotion a(p), b(p);
  p.seed = 8;
  TargetMotion c(p);
  double sum2 = 0.0;
  int n = 0;
  TargetState prev = a.At(0.0);
  EXPECT_EQ(prev.v_NT_N, Vec3::Zero());
  for (int k = 1; k <= 200000; ++k) {  // 2000 s = 1000 τ
    const double t = k * p.dt_s;
    const TargetState x = a.At(t);
    ASSERT_EQ(x.p_NT_N, b.At(t).p_NT_N);  // same seed: same walk, bit for bit
    EXPECT_NEAR((x.p_NT_N - prev.p_NT_N - 0.5 * p.dt_s * (x.v_NT_N + prev.v_NT_N)).norm(), 0.0,
                1e-12);
    const Vec3 pc = c.At(t).p_NT_N;
    if (k == 1000) {
      EXPECT_NE(x.p_NT_N, pc);  // another seed: another walk
    }
    if (t > 20.0) {
      sum2 += x.v_NT_N.head<2>().squaredNorm();
      n += 2;
    }
    prev = x;
  }
  // Stationary std σ; with ≈ 1000 independent τ-blocks per axis the estimate is within ≈ 5 %
  EXPECT_NEAR(std::sqrt(sum2 / n), 0.3, 0.03);
  // Between grid points: linear interpolation; earlier than the grid reached: an error
  const TargetState m = a.At(200000.5 * p.dt_s);
  EXPECT_TRUE(m.p_NT_N.allFinite());
  EXPECT_THROW(a.At(100.0), std::logic_error);
}

TEST(TargetMotion, BadParametersAreRejectedByName) {
  auto message = [](const TargetMotionParams& p) {
    try {
      TargetMotion m(p);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  TargetMotionParams p;
  p.type = TargetMotionType::kWaypoints;
  EXPECT_NE(message(p).find("waypoints_ne_m"), std::string::npos);
  p.waypoints_ne_m = {Vec2(1.0, 0.0), Vec2(1.0, 0.0)};
  EXPECT_NE(message(p).find("differ from the one before"), std::string::npos);
  p.waypoints_ne_m = {Vec2(1.0, 0.0)};
  p.speed_mps = 0.0;
  EXPECT_NE(message(p).find("speed_mps"), std::string::npos);
  p = TargetMotionParams();
  p.type = TargetMotionType::kCircle;
  p.circle_centre_ne_m = Vec2::Zero();
  EXPECT_NE(message(p).find("circle_centre_ne_m"), std::string::npos);
  p = TargetMotionParams();
  p.type = TargetMotionType::kRandomWalk;
  p.correlation_time_s = 0.0;
  EXPECT_NE(message(p).find("correlation_time_s"), std::string::npos);
  p = Deck();
  p.roll_rad = {{1.0, 0.1, 0.0}, {0.6, 0.2, 0.0}};
  EXPECT_NE(message(p).find("roll"), std::string::npos);
  p = Deck();
  p.heave_m = {{0.2, -1.0, 0.0}};
  EXPECT_NE(message(p).find("heave"), std::string::npos);
}

}  // namespace
}  // namespace ibvs
