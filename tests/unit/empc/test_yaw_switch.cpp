// The switching rules between the position law (3.30) and the yaw law (3.31) of §3.6
// (control/empc/yaw_switch.hpp): the thesis rule is held off by velocity noise that the
// position rule ignores, both agree without noise, the state filter and the hysteresis.
#include <gtest/gtest.h>

#include <cmath>

#include "control/empc/yaw_switch.hpp"

namespace ibvs::empc {
namespace {

constexpr double kTs = 0.03;
const Vector6d kRef = (Vector6d() << 0, 0, 1, 0, 0, 0).finished();
const Vector6d kQ = (Vector6d() << 100, 100, 100, 10, 10, 10).finished();  // §3.8.4

Vector6d State(double s1, double s2, double s3, double v1, double v2, double v3) {
  return (Vector6d() << s1, s2, s3, v1, v2, v3).finished();
}

TEST(YawSwitch, SwitchingErrorIsTheWeightedErrorOverSixOrThreeStates) {
  const Vector6d x = State(0.01, -0.02, 1.03, 0.1, 0.0, -0.2);
  // 100 (1e-4 + 4e-4 + 9e-4) = 0.14; + 10 (0.01 + 0.04) = 0.64.
  EXPECT_NEAR(SwitchingError(YawSwitchRule::kPosition, x, kRef, kQ), 0.14, 1e-12);
  EXPECT_NEAR(SwitchingError(YawSwitchRule::kWeightedState, x, kRef, kQ), 0.64, 1e-12);
}

TEST(YawSwitch, TurbulentVelocityHoldsOffTheThesisRuleButNotThePositionRule) {
  // Hover 1.5 cm off the goal in s1 (weighted position error 100 · 0.015² = 0.0225), the
  // velocity a turbulent 0.12–0.2 m/s turning at 2 rad/s: 10 ‖v‖² ≥ 0.144 > 0.1 at every step,
  // so the thesis rule never switches in 20 s; the position rule (filtered with τ = 1 s)
  // switches once its filter has passed below 0.1 — here at once, the filter starts at x.
  YawSwitchParams thesis;  // §4.4.2: the six-state error, unfiltered
  thesis.rule = YawSwitchRule::kWeightedState;
  thesis.filter_time_constant_s = 0.0;
  YawSwitchParams position;
  position.rule = YawSwitchRule::kPosition;
  position.filter_time_constant_s = 1.0;
  YawSwitchState st_thesis, st_position;
  int thesis_yaw = 0, position_yaw = 0, first_position_yaw = -1;
  for (int k = 0; k < 667; ++k) {
    const double t = k * kTs;
    const double speed = 0.16 + 0.04 * std::sin(5.3 * t);  // 0.12–0.2 m/s
    const Vector6d x = State(0.015 + 0.005 * std::sin(1.1 * t), 0.0, 1.0, speed * std::cos(2 * t),
                             speed * std::sin(2 * t), 0.0);
    const double s4 = 0.5;  // yaw far from regulated, held (no yaw law in this test)
    if (UpdateYawSwitch(thesis, kRef, kQ, t, x, s4, &st_thesis)) ++thesis_yaw;
    if (UpdateYawSwitch(position, kRef, kQ, t, x, s4, &st_position)) {
      if (first_position_yaw < 0) first_position_yaw = k;
      ++position_yaw;
    }
  }
  EXPECT_EQ(thesis_yaw, 0);
  EXPECT_EQ(first_position_yaw, 0);
  EXPECT_EQ(position_yaw, 667);  // e ≤ 100 · 0.02² = 0.04 < switch_back_above: stays
}

TEST(YawSwitch, WithoutNoiseBothRulesSwitchWithinOneStepOfEachOther) {
  // Exponential convergence s1 = 0.3 e^{−t/1.5}, v1 = −Z* ṡ1 = 0.2 e^{−t/1.5} (Z* = 1): the
  // weighted six-state error is 100 s1² (1 + 0.1 / 1.5²) = 1.044 · 100 s1², so the thesis rule
  // fires (1.5/2) ln 1.044 = 0.032 s after the unfiltered position rule: one 30-ms step or two.
  YawSwitchParams thesis;  // §4.4.2: the six-state error, unfiltered
  thesis.rule = YawSwitchRule::kWeightedState;
  thesis.filter_time_constant_s = 0.0;
  YawSwitchParams position;  // default rule, unfiltered here
  position.filter_time_constant_s = 0.0;
  YawSwitchState a, b;
  int ka = -1, kb = -1;
  for (int k = 0; k < 400 && (ka < 0 || kb < 0); ++k) {
    const double t = k * kTs, s1 = 0.3 * std::exp(-t / 1.5);
    const Vector6d x = State(s1, 0, 1, s1 / 1.5, 0, 0);
    if (UpdateYawSwitch(thesis, kRef, kQ, t, x, 0.2, &a) && ka < 0) ka = k;
    if (UpdateYawSwitch(position, kRef, kQ, t, x, 0.2, &b) && kb < 0) kb = k;
  }
  // 100 s1² < 0.1 ⇔ t > 1.5 ln(0.3 / 0.0316) = 3.38 s: step 113.
  EXPECT_EQ(kb, 113);
  EXPECT_GE(ka - kb, 0);
  EXPECT_LE(ka - kb, 2);
}

TEST(YawSwitch, TheFilterIsFirstOrderAndRestartsAfterAGap) {
  // A step of s1 from 0 to 0.1 at t = 0.03 s: after τ = 1 s (34 steps) the filtered s1 is
  // 0.1 (1 − e^{−1.02}) = 0.0640 within 1e-9 (the exact discretisation).
  YawSwitchParams p;
  p.filter_time_constant_s = 1.0;
  YawSwitchState st;
  UpdateYawSwitch(p, kRef, kQ, 0.0, State(0, 0, 1, 0, 0, 0), 0.5, &st);
  for (int k = 1; k <= 34; ++k)
    UpdateYawSwitch(p, kRef, kQ, k * kTs, State(0.1, 0, 1, 0, 0, 0), 0.5, &st);
  EXPECT_NEAR(st.x_filtered(0), 0.1 * (1 - std::exp(-1.02)), 1e-9);
  EXPECT_NEAR(st.error, 100 * std::pow(st.x_filtered(0), 2), 1e-12);
  // A sample 1.5 s later (more than τ) restarts the filter at the sample.
  UpdateYawSwitch(p, kRef, kQ, 34 * kTs + 1.5, State(0.2, 0, 1, 0, 0, 0), 0.5, &st);
  EXPECT_DOUBLE_EQ(st.x_filtered(0), 0.2);
}

TEST(YawSwitch, HysteresisOnTheErrorAndOnYaw) {
  YawSwitchParams p;  // position rule, thresholds 0.1 / 1, yaw 0.01 / 0.03
  p.filter_time_constant_s = 0.0;
  YawSwitchState st;
  double t = 0.0;
  auto step = [&](double s1, double s4) {
    t += kTs;
    return UpdateYawSwitch(p, kRef, kQ, t, State(s1, 0, 1, 0, 0, 0), s4, &st);
  };
  EXPECT_FALSE(step(0.05, 0.3));  // e = 0.25 ≥ 0.1: position law
  EXPECT_TRUE(step(0.02, 0.3));   // e = 0.04: yaw law
  EXPECT_TRUE(step(0.09, 0.2));   // e = 0.81 < 1: still yaw (hysteresis)
  EXPECT_FALSE(step(0.11, 0.2));  // e = 1.21 > 1: interrupted (a gust)
  EXPECT_FALSE(step(0.05, 0.2));  // e = 0.25: not yet back
  EXPECT_TRUE(step(0.0, 0.2));
  EXPECT_FALSE(step(0.0, 0.009));  // regulated: position law
  EXPECT_FALSE(step(0.0, 0.02));   // 0.02 ≤ retrigger 0.03: stays regulated
  EXPECT_TRUE(step(0.0, 0.031));   // beyond retrigger: regulated again
}

}  // namespace
}  // namespace ibvs::empc
