// The lost-target law (control/lost_target.hpp) on a point mass v̇ = f in V (exact for ψ̇ = 0,
// the law's own command): braking, the search phases, dropouts, re-acquisition at the image
// border and the hand-back to the servoing law, and the Supervisor running it.
#include <gtest/gtest.h>

#include <cmath>

#include "control/lost_target.hpp"
#include "control/supervisor.hpp"

namespace ibvs {
namespace {

constexpr double kTs = 0.03;

/// The point mass and the inputs the law sees (ideal velocity sensor and altimeter).
struct PointMass {
  Vec3 v_V = Vec3::Zero();
  double height_m = 2.0;
  void Apply(const OuterCommand& u) {
    const Vec3 v1 = v_V + kTs * u.f_V;
    height_m -= 0.5 * kTs * (v_V.z() + v1.z());  // V's third axis points down
    v_V = v1;
  }
  OuterLoopInput Input(double t_s) const {
    OuterLoopInput in;
    in.t_s = t_s;
    in.velocity_sensor.valid = true;
    in.velocity_sensor.v_V = v_V;
    in.height_above_ground_m = height_m;
    return in;
  }
};

OuterLoopInput WithTarget(OuterLoopInput in, const ImageMoments& s, double margin_px) {
  in.features.valid = true;
  in.features.s = s;
  in.points.status = ExtractionStatus::kFound;
  for (Vec2& p : in.points.point_px) p = Vec2(350, 350);
  in.points.point_px[2] = Vec2(margin_px, 350);  // one point margin_px from the left border
  return in;
}

TEST(LostTargetLaw, BrakesFromTwoMetresPerSecondWithinTwoSecondsWithoutLosingHeight) {
  // k = 2/s with |f_h| ≤ 3 m/s²: decelerate at 3 m/s² to 1.5 m/s (0.17 s), then e^{−2t} to
  // 0.1 m/s (ln 15 / 2 = 1.35 s), after the 0.1-s hold: 1.62 s in continuous time.
  LostTargetLaw law(LostTargetParams{});
  PointMass pm;
  pm.v_V = Vec3(2.0, 0.0, 0.0);
  double t = 0.0, stopped_at = -1.0;
  for (int k = 0; k < 200 && stopped_at < 0; ++k, t += kTs) {
    OuterLoopInput in = pm.Input(t);
    ASSERT_TRUE(law.Engaged(in));
    pm.Apply(law.Compute(in));
    if (pm.v_V.norm() < 0.1 && law.phase() != LostTargetPhase::kHold) stopped_at = t + kTs;
  }
  EXPECT_GT(stopped_at, 1.5);
  EXPECT_LT(stopped_at, 1.8);
  EXPECT_NEAR(pm.height_m, 2.0, 1e-12);  // v3 held at 0
}

TEST(LostTargetLaw, PhasesHoldBrakeClimbHoldAtTheCeiling) {
  LostTargetParams p;
  p.search_ceiling_m = 2.5;
  LostTargetLaw law(p);
  PointMass pm;
  pm.v_V = Vec3(0.0, 0.5, 0.0);
  // Servoing first: the last command (a small f) is what the hold phase repeats.
  OuterCommand servo;
  servo.f_V = Vec3(0.2, 0.0, 0.0);
  const ImageMoments s{0.3, -0.4, 1.5, 0.0};
  OuterLoopInput in = WithTarget(pm.Input(0.0), s, 300);
  ASSERT_FALSE(law.Engaged(in));
  law.OnServo(servo);
  std::vector<LostTargetPhase> seen;
  double t = kTs;
  for (int k = 0; k < 400; ++k, t += kTs) {
    in = pm.Input(t);
    ASSERT_TRUE(law.Engaged(in));
    const OuterCommand u = law.Compute(in);
    if (seen.empty() || seen.back() != law.phase()) seen.push_back(law.phase());
    if (law.phase() == LostTargetPhase::kHold) {
      EXPECT_EQ(u.f_V, servo.f_V);
    }
    pm.Apply(u);
  }
  const std::vector<LostTargetPhase> want{LostTargetPhase::kHold, LostTargetPhase::kBrake,
                                          LostTargetPhase::kSearchClimb,
                                          LostTargetPhase::kSearchHold};
  EXPECT_EQ(seen, want);
  // Climbed to the ceiling, then the velocity hold stops the 0.3-m/s climb with a time
  // constant 1/k = 0.5 s: an overshoot of 0.3 / 2 = 0.15 m.
  EXPECT_NEAR(pm.height_m, 2.5 + 0.15, 0.03);
  EXPECT_LT(pm.v_V.norm(), 0.01);
}

TEST(LostTargetLaw, SearchClimbBacktracksTowardsWhereTheTargetWasSeen) {
  // Last seen at s = (0.3, −0.4): the target lies along (0.6, −0.8) in V.
  EXPECT_LT((BacktrackDirectionV(ImageMoments{0.3, -0.4, 1, 0}) - Vec3(0.6, -0.8, 0)).norm(),
            1e-12);
  EXPECT_EQ(BacktrackDirectionV(ImageMoments{0, 0, 1, 0}), Vec3::Zero());
  LostTargetParams p;
  p.backtrack_speed_mps = 0.2;
  p.search_ceiling_m = 10.0;  // still climbing after 9 s
  LostTargetLaw law(p);
  PointMass pm;
  OuterLoopInput in = WithTarget(pm.Input(0.0), ImageMoments{0.3, -0.4, 1.5, 0}, 300);
  law.Engaged(in);
  double t = kTs;
  for (int k = 0; k < 300; ++k, t += kTs) {
    in = pm.Input(t);
    law.Engaged(in);
    pm.Apply(law.Compute(in));
  }
  ASSERT_EQ(law.phase(), LostTargetPhase::kSearchClimb);
  EXPECT_LT((pm.v_V - Vec3(0.12, -0.16, -0.3)).norm(), 1e-3);
}

TEST(LostTargetLaw, ADropoutShorterThanTheHoldDoesNotInterruptServoing) {
  LostTargetLaw law(LostTargetParams{});  // hold 0.1 s
  PointMass pm;
  const ImageMoments s{0.0, 0.0, 1.0, 0.0};
  EXPECT_FALSE(law.Engaged(WithTarget(pm.Input(0.0), s, 10)));
  EXPECT_TRUE(law.Engaged(pm.Input(0.03)));  // two frames lost
  law.Compute(pm.Input(0.03));
  EXPECT_TRUE(law.Engaged(pm.Input(0.06)));
  law.Compute(pm.Input(0.06));
  EXPECT_EQ(law.phase(), LostTargetPhase::kHold);
  // Back inside the margin: the servoing resumes (a dropout, not a loss).
  EXPECT_FALSE(law.Engaged(WithTarget(pm.Input(0.09), s, 150)));
}

TEST(LostTargetLaw, ReacquiresAtTheBorderThenHandsBackInsideTheMargin) {
  LostTargetLaw law(LostTargetParams{});  // margin 0.15 × 700 = 105 px
  PointMass pm;
  const ImageMoments s{0.0, 0.5, 1.0, 0.0};
  EXPECT_FALSE(law.Engaged(WithTarget(pm.Input(0.0), s, 200)));
  double t = kTs;
  for (; t < 1.0; t += kTs) {  // lost long enough to brake
    ASSERT_TRUE(law.Engaged(pm.Input(t)));
    pm.Apply(law.Compute(pm.Input(t)));
  }
  ASSERT_NE(law.phase(), LostTargetPhase::kHold);
  // Re-detected 40 px from the border: reacquire, towards +v2 (s2 > 0), level.
  OuterLoopInput in = WithTarget(pm.Input(t), s, 40);
  ASSERT_TRUE(law.Engaged(in));
  OuterCommand u = law.Compute(in);
  EXPECT_EQ(law.phase(), LostTargetPhase::kReacquire);
  EXPECT_GT(u.f_V.y(), 0.0);
  EXPECT_NEAR(u.f_V.x(), 0.0, 1e-12);
  // One frame lost while re-acquiring: still reacquire (for reacquire_hold_s), then found
  // inside: reacquire until it has been inside for handover_confirm_s (0.3 s: 11 steps).
  ASSERT_TRUE(law.Engaged(pm.Input(t + kTs)));
  law.Compute(pm.Input(t + kTs));
  EXPECT_EQ(law.phase(), LostTargetPhase::kReacquire);
  for (int k = 0; k < 10; ++k) {
    ASSERT_TRUE(law.Engaged(WithTarget(pm.Input(t + (2 + k) * kTs), s, 105))) << k;
  }
  EXPECT_FALSE(law.Engaged(WithTarget(pm.Input(t + 12 * kTs), s, 105)));
}

TEST(LostTargetLaw, ABorderFlickerIsOneReacquisition) {
  // After a loss (braked), the target flickers at the border — detected 40 px from it for two
  // frames, lost for one to three (turbulence tilting the camera), 8 times over 1.3 s — then
  // sits 150 px inside. Without the confirmation (handover_confirm_s = 0) each frame found
  // inside the margin in between (120, 110, 130 px) hands back at once and the servoing law
  // loses the target again: 4 hand-backs; with it, the law stays engaged through the flicker
  // and hands back exactly once, 0.3 s (10 steps) after the target is inside for good.
  const int pattern[] = {40, 40, -1, 40,  120, -1, -1, 40, 40, -1, -1, -1, 110, 40, -1, 40,
                         40, -1, -1, 130, -1,  40, 40, -1, 40, 40, -1, -1, 40,  40, -1};
  for (const double confirm_s : {0.0, 0.3}) {
    LostTargetParams lp;
    lp.handover_confirm_s = confirm_s;
    LostTargetLaw law(lp);
    PointMass pm;
    const ImageMoments s{0.0, 0.5, 1.0, 0.0};
    law.Engaged(WithTarget(pm.Input(0.0), s, 200));
    double t = kTs;
    for (; t < 1.0; t += kTs) {  // lost long enough to brake
      law.Engaged(pm.Input(t));
      law.Compute(pm.Input(t));
    }
    int handbacks = 0, engaged_steps = 0;
    bool engaged = true;
    auto step = [&](int margin_px) {
      const OuterLoopInput in = margin_px < 0 ? pm.Input(t) : WithTarget(pm.Input(t), s, margin_px);
      const bool e = law.Engaged(in);
      if (e) {
        pm.Apply(law.Compute(in));
        ++engaged_steps;
      }
      if (engaged && !e) ++handbacks;
      engaged = e;
      t += kTs;
    };
    for (const int m : pattern) step(m);
    for (int k = 0; k < 40; ++k) step(150);
    if (confirm_s == 0.0) {
      EXPECT_EQ(handbacks, 4);  // at the 120-, 110-, 130-px frames and at the first 150
    } else {
      EXPECT_EQ(handbacks, 1);
      EXPECT_EQ(engaged_steps, 31 + 10);  // through the flicker, then 10 steps inside
    }
  }
}

TEST(LostTargetLaw, ADropoutNearTheBorderReacquiresInsteadOfHandingBack) {
  // Lost for one frame (within hold_s) with the target then 40 px from the border: reacquire
  // (the servoing law put it there); 150 px inside within the hold: the servoing resumes.
  LostTargetLaw law(LostTargetParams{});
  PointMass pm;
  const ImageMoments s{0.0, 0.5, 1.0, 0.0};
  EXPECT_FALSE(law.Engaged(WithTarget(pm.Input(0.0), s, 200)));
  EXPECT_TRUE(law.Engaged(pm.Input(kTs)));
  EXPECT_TRUE(law.Engaged(WithTarget(pm.Input(2 * kTs), s, 40)));
  EXPECT_EQ(law.phase(), LostTargetPhase::kReacquire);
  LostTargetLaw law2(LostTargetParams{});
  EXPECT_FALSE(law2.Engaged(WithTarget(pm.Input(0.0), s, 200)));
  EXPECT_TRUE(law2.Engaged(pm.Input(kTs)));
  EXPECT_FALSE(law2.Engaged(WithTarget(pm.Input(2 * kTs), s, 150)));
}

TEST(LostTargetLaw, NoPointsMeansHandBackAtTheFirstMeasurement) {
  // perception.mode ideal has no extracted points: the margin cannot be checked.
  LostTargetLaw law(LostTargetParams{});
  PointMass pm;
  for (double t = 0.0; t < 1.0; t += kTs) {
    law.Engaged(pm.Input(t));
    law.Compute(pm.Input(t));
  }
  OuterLoopInput in = pm.Input(1.0);
  in.features.valid = true;
  in.features.s = ImageMoments{0.1, 0.1, 1.0, 0.0};
  EXPECT_FALSE(law.Engaged(in));
}

/// Returns a fixed command, counting calls (the servoing law under the supervisor).
class CountingLaw final : public OuterLoopController {
 public:
  const char* name() const override { return "counting"; }
  OuterCommand Compute(const OuterLoopInput&) override {
    ++calls;
    return OuterCommand{0.1, Vec3(0.5, 0.0, 0.0)};
  }
  int calls = 0;
};

TEST(LostTargetLaw, TheSupervisorRunsItInsteadOfTheServoingLaw) {
  for (const LostTargetPolicyKind policy :
       {LostTargetPolicyKind::kRecover, LostTargetPolicyKind::kThesis}) {
    SupervisorParams sp;
    sp.lost_target.policy = policy;
    auto law = std::make_unique<CountingLaw>();
    CountingLaw* raw = law.get();
    Supervisor sup(sp, std::move(law));
    PointMass pm;
    pm.v_V = Vec3(1.0, 0.0, 0.0);  // not integrated here: the law stays in brake
    sup.Compute(WithTarget(pm.Input(0.0), ImageMoments{0, 0, 1, 0}, 300));
    for (int k = 1; k <= 20; ++k) sup.Compute(pm.Input(k * kTs));
    if (policy == LostTargetPolicyKind::kRecover) {
      EXPECT_EQ(raw->calls, 1);  // never called without a measurement
      EXPECT_STREQ(sup.diagnostics().mode, "brake");
    } else {
      EXPECT_EQ(raw->calls, 21);  // thesis: the servoing law handles the loss itself
    }
  }
}

}  // namespace
}  // namespace ibvs
