// Mixer (2.12)–(2.14): forward/inverse consistency and the saturation priority.
#include <gtest/gtest.h>

#include <cmath>

#include "control/mixer.hpp"

namespace ibvs {
namespace {

constexpr double kTol = 1e-12;

void ExpectWithinLimits(const MixerParams& p, const RotorCommand& f) {
  for (double fi : f.thrust_N) {
    ASSERT_TRUE(std::isfinite(fi));
    EXPECT_GE(fi, p.rotor_thrust_min_N);
    EXPECT_LE(fi, p.rotor_thrust_max_N);
  }
}

TEST(Mixer, ForwardMapMatches212) {
  const MixerParams p;
  const RotorCommand f{{1.0, 2.0, 3.0, 4.5}};
  const BodyWrenchCommand w = WrenchFromRotorThrusts(p, f);
  const double a = std::sqrt(2.0) / 2.0 * p.arm_length_m;
  EXPECT_NEAR(w.thrust_N, 10.5, kTol);
  EXPECT_NEAR(w.tau_B.x(), a * (3.0 + 4.5 - 1.0 - 2.0), kTol);
  EXPECT_NEAR(w.tau_B.y(), a * (1.0 + 4.5 - 2.0 - 3.0), kTol);
  EXPECT_NEAR(w.tau_B.z(), p.yaw_moment_per_thrust_m * (2.0 + 4.5 - 1.0 - 3.0), kTol);
}

TEST(Mixer, SignsFollowFrdGeometry) {
  // More thrust on the left rotors (3, 4) rolls right (+τ1 about b1 forward); more on the front
  // rotors (1, 4) pitches nose up (+τ2 about b2 right).
  const MixerParams p;
  EXPECT_GT(WrenchFromRotorThrusts(p, {{0, 0, 1, 1}}).tau_B.x(), 0.0);
  EXPECT_GT(WrenchFromRotorThrusts(p, {{1, 0, 0, 1}}).tau_B.y(), 0.0);
}

TEST(Mixer, RoundTripUnsaturated) {
  const MixerParams p;
  for (int i = 0; i < 200; ++i) {
    BodyWrenchCommand w;
    w.thrust_N = 11.76 + 2.0 * std::sin(0.3 * i);
    w.tau_B = Vec3(0.3 * std::sin(1.1 * i), 0.3 * std::cos(0.7 * i), 0.05 * std::sin(2.3 * i));
    MixerReport rep;
    const RotorCommand f = MixWithSaturation(p, w, &rep);
    ExpectWithinLimits(p, f);
    EXPECT_FALSE(rep.yaw_saturated || rep.roll_pitch_saturated || rep.thrust_saturated);
    const BodyWrenchCommand back = WrenchFromRotorThrusts(p, f);
    EXPECT_NEAR(back.thrust_N, w.thrust_N, kTol);
    EXPECT_LT((back.tau_B - w.tau_B).norm(), kTol);
    // And the unlimited inverse gives the same thrusts.
    const RotorCommand g = RotorThrustsFromWrench(p, w);
    for (int r = 0; r < 4; ++r) EXPECT_NEAR(f.thrust_N[r], g.thrust_N[r], kTol);
  }
}

TEST(Mixer, YawGivenUpFirst) {
  // Hover thrust, moderate roll/pitch, a yaw demand far beyond what fits.
  const MixerParams p;
  BodyWrenchCommand w;
  w.thrust_N = 11.76;
  w.tau_B = Vec3(0.2, -0.15, 5.0);
  MixerReport rep;
  const RotorCommand f = MixWithSaturation(p, w, &rep);
  ExpectWithinLimits(p, f);
  EXPECT_TRUE(rep.yaw_saturated);
  EXPECT_FALSE(rep.roll_pitch_saturated);
  EXPECT_FALSE(rep.thrust_saturated);
  const BodyWrenchCommand back = WrenchFromRotorThrusts(p, f);
  EXPECT_NEAR(back.thrust_N, w.thrust_N, kTol);
  EXPECT_NEAR(back.tau_B.x(), w.tau_B.x(), kTol);
  EXPECT_NEAR(back.tau_B.y(), w.tau_B.y(), kTol);
  // Yaw kept with its sign, as large as possible: some rotor sits on a limit.
  EXPECT_GT(back.tau_B.z(), 0.0);
  EXPECT_LT(back.tau_B.z(), w.tau_B.z());
  EXPECT_NEAR(back.tau_B.z(), rep.yaw_scale * w.tau_B.z(), kTol);
  double margin = 1e9;
  for (double fi : f.thrust_N) {
    margin = std::min({margin, fi - p.rotor_thrust_min_N, p.rotor_thrust_max_N - fi});
  }
  EXPECT_NEAR(margin, 0.0, kTol);
}

TEST(Mixer, RollPitchScaledWhenInfeasibleWithoutYaw) {
  const MixerParams p;
  BodyWrenchCommand w;
  w.thrust_N = 11.76;
  w.tau_B = Vec3(3.0, 1.0, 0.0);  // far beyond (√2/2) l · f_max
  MixerReport rep;
  const RotorCommand f = MixWithSaturation(p, w, &rep);
  ExpectWithinLimits(p, f);
  EXPECT_TRUE(rep.roll_pitch_saturated);
  EXPECT_FALSE(rep.thrust_saturated);
  const BodyWrenchCommand back = WrenchFromRotorThrusts(p, f);
  EXPECT_NEAR(back.thrust_N, w.thrust_N, kTol);  // thrust kept
  // Direction of the roll/pitch torque kept, magnitude scaled by β.
  EXPECT_NEAR(back.tau_B.x(), rep.roll_pitch_scale * 3.0, kTol);
  EXPECT_NEAR(back.tau_B.y(), rep.roll_pitch_scale * 1.0, kTol);
  EXPECT_GT(rep.roll_pitch_scale, 0.0);
  EXPECT_LT(rep.roll_pitch_scale, 1.0);
}

TEST(Mixer, ThrustClampedLast) {
  const MixerParams p;
  BodyWrenchCommand w;
  w.thrust_N = 100.0;
  w.tau_B = Vec3(0.1, 0.1, 0.1);
  MixerReport rep;
  const RotorCommand f = MixWithSaturation(p, w, &rep);
  ExpectWithinLimits(p, f);
  EXPECT_TRUE(rep.thrust_saturated);
  EXPECT_NEAR(rep.achieved.thrust_N, 4.0 * p.rotor_thrust_max_N, kTol);
  w.thrust_N = -5.0;
  const RotorCommand g = MixWithSaturation(p, w, &rep);
  ExpectWithinLimits(p, g);
  EXPECT_TRUE(rep.thrust_saturated);
  EXPECT_NEAR(rep.achieved.thrust_N, 0.0, kTol);
}

TEST(Mixer, GridOfExtremeDemandsNeverExceedsLimitsOrNaN) {
  MixerParams p;
  p.rotor_thrust_min_N = 0.3;  // a non-zero idle thrust exercises both limits
  const double thrusts[] = {-1e9, -10.0, 0.0, 1.0, 11.76, 23.0, 23.52, 30.0, 1e9};
  const double torques[] = {-1e6, -2.0, -0.3, -1e-3, 0.0, 1e-3, 0.3, 2.0, 1e6};
  int n = 0;
  for (double T : thrusts)
    for (double t1 : torques)
      for (double t2 : torques)
        for (double t3 : torques) {
          BodyWrenchCommand w;
          w.thrust_N = T;
          w.tau_B = Vec3(t1, t2, t3);
          MixerReport rep;
          const RotorCommand f = MixWithSaturation(p, w, &rep);
          ExpectWithinLimits(p, f);
          ASSERT_TRUE(std::isfinite(rep.achieved.thrust_N) && rep.achieved.tau_B.allFinite());
          // Achieved torque components never change sign and never exceed the demand.
          for (int i = 0; i < 3; ++i) {
            EXPECT_GE(rep.achieved.tau_B[i] * w.tau_B[i], -1e-9);
            EXPECT_LE(std::abs(rep.achieved.tau_B[i]), std::abs(w.tau_B[i]) + 1e-9);
          }
          ++n;
        }
  EXPECT_EQ(n, 9 * 9 * 9 * 9);
  // Non-finite demands are sanitised, not propagated.
  BodyWrenchCommand bad;
  bad.thrust_N = kNaN;
  bad.tau_B = Vec3(std::numeric_limits<double>::infinity(), kNaN, -1.0);
  ExpectWithinLimits(p, MixWithSaturation(p, bad));
}

}  // namespace
}  // namespace ibvs
