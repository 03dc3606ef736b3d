// The metrics of metrics.json (sim/metrics.hpp) on hand-made step sequences: each metric's
// definition checked against values worked out by hand.
#include <gtest/gtest.h>

#include <cmath>

#include "sim/metrics.hpp"

namespace ibvs {
namespace {

MetricsParams Params() {
  MetricsParams p;
  p.convergence_tolerance = 0.02;
  p.target_centre_N = Vec2(0.1, -0.1);
  p.z_star_m = 1.0;
  p.image_width_px = 101;  // border distance of a point: min(x, 100 − x, y, 100 − y)
  p.image_height_px = 101;
  return p;
}

/// A servoing step at time t with features s (error e = s − (0, 0, 1, 0)) and the vehicle at
/// the desired point.
StepRecord Step(long k, double t, double e1, const CameraFrame* frame) {
  StepRecord r;
  r.step = k;
  r.t_s = t;
  r.truth.p_NB_N = Vec3(0.1, -0.1, -1.0);
  r.frame = frame;
  r.features.valid = std::isfinite(e1);
  if (r.features.valid) r.features.s = ImageMoments{e1, 0.0, 1.0, 0.0};
  r.points.status = ExtractionStatus::kFound;
  for (auto& p : r.points.point_px) p = Vec2(50, 50);
  r.outer.mode = "nmpc";
  return r;
}

nlohmann::ordered_json Accumulate(MetricsAccumulator& m, const std::vector<StepRecord>& steps) {
  for (const StepRecord& r : steps) m.OnStep(r);
  RunSummary sum;
  sum.outer_steps = static_cast<long>(steps.size());
  sum.sim_time_s = 2.0;
  sum.wall_time_s = 0.5;
  return m.Json(sum);
}

TEST(Metrics, ConvergenceTimeIsTheStartOfTheLastRunWithinTolerance) {
  const CameraFrame f;
  MetricsAccumulator m(Params());
  // Errors: 0.5, 0.01 (in), 0.03 (out), 0.01, 0.015, 0.005 → converged since t = 0.3.
  const std::vector<double> e{0.5, 0.01, 0.03, 0.01, 0.015, 0.005};
  std::vector<StepRecord> steps;
  for (size_t k = 0; k < e.size(); ++k) steps.push_back(Step(k, 0.1 * k, e[k], &f));
  const auto j = Accumulate(m, steps);
  EXPECT_TRUE(j["converged"].get<bool>());
  EXPECT_DOUBLE_EQ(j["convergence_time_s"].get<double>(), 0.30000000000000004);  // 0.1 · 3
  EXPECT_DOUBLE_EQ(j["final_feature_error"][0].get<double>(), 0.005);
  EXPECT_DOUBLE_EQ(j["final_position_error_m"].get<double>(), 0.0);
  EXPECT_EQ(j["frames_target_lost"].get<long>(), 0);
  EXPECT_DOUBLE_EQ(j["min_fov_margin_px"].get<double>(), 50.0);
  EXPECT_DOUBLE_EQ(j["realtime_factor"].get<double>(), 4.0);
  EXPECT_EQ(j["outer_steps"].get<long>(), 6);
}

TEST(Metrics, NotConvergedWhenTheLastStepIsOutsideOrUnmeasured) {
  const CameraFrame f;
  for (double last : {0.05, std::nan("")}) {
    MetricsAccumulator m(Params());
    const auto j = Accumulate(m, {Step(0, 0.0, 0.01, &f), Step(1, 0.1, last, &f)});
    EXPECT_FALSE(j["converged"].get<bool>()) << last;
    EXPECT_TRUE(j["convergence_time_s"].is_null());
  }
}

TEST(Metrics, FramesLostDroppedAndTheFovMarginOfALostTarget) {
  const CameraFrame f;
  MetricsAccumulator m(Params());
  StepRecord lost = Step(1, 0.1, std::nan(""), &f);
  lost.points.status = ExtractionStatus::kNotFound;
  for (auto& p : lost.true_points_px) p = Vec2(-7, 40);  // left the image by 7 px
  StepRecord dropped = Step(2, 0.2, std::nan(""), nullptr);
  StepRecord near_border = Step(3, 0.3, 0.01, &f);
  near_border.points.point_px[2] = Vec2(97, 50);  // 3 px from the right border
  const auto j = Accumulate(m, {Step(0, 0.0, 0.01, &f), lost, dropped, near_border});
  EXPECT_EQ(j["frames_target_lost"].get<long>(), 1);  // a frame without a measurement
  EXPECT_EQ(j["frames_dropped"].get<long>(), 1);      // an instant without a frame
  EXPECT_DOUBLE_EQ(j["min_fov_margin_px"].get<double>(), -7.0);
}

TEST(Metrics, LostFramesByCause) {
  const CameraFrame f;
  MetricsParams p = Params();
  p.small_disc_radius_px = 3.0;
  MetricsAccumulator m(p);
  // The disc centres (±0.25, ±0.2) m seen at k px/m: a 0.5k × 0.4k px rectangle, discs of
  // radius 0.05k px: 2 px at k = 40, 4 px at k = 80.
  auto lost = [&](long k, double scale, Vec2 shift) {
    StepRecord r = Step(k, 0.1 * k, std::nan(""), &f);
    r.points.status = ExtractionStatus::kNotFound;
    const double a = 0.25 * scale, b = 0.2 * scale;
    r.frame_true_points_px = {Vec2(50 + a, 50 + b), Vec2(50 - a, 50 + b), Vec2(50 - a, 50 - b),
                              Vec2(50 + a, 50 - b)};
    for (Vec2& q : r.frame_true_points_px) q += shift;
    return r;
  };
  StepRecord behind = lost(4, 80, Vec2::Zero());
  behind.frame_true_points_px[1] = Vec2::Constant(std::nan(""));
  const auto j = Accumulate(m, {lost(0, 80, Vec2::Zero()), lost(1, 40, Vec2::Zero()),
                                lost(2, 40, Vec2(36, 0)),  // x ≤ 60 + 36: 4 px inside
                                lost(3, 40, Vec2(41, 0)),  // x = 101: 1 px outside (and small)
                                behind, Step(5, 0.5, 0.01, &f)});
  EXPECT_EQ(j["frames_target_lost"].get<long>(), 5);
  EXPECT_EQ(j["frames_target_lost_outside_image"].get<long>(), 2);  // steps 3 and 4
  EXPECT_EQ(j["frames_target_lost_small_discs"].get<long>(), 2);    // steps 1 and 2
  EXPECT_EQ(j["frames_target_lost_in_image"].get<long>(), 1);       // step 0
}

TEST(Metrics, AWrongPointSetReportedAsFoundIsCounted) {
  const CameraFrame f;
  MetricsAccumulator m(Params());  // wrong_point_px = 5
  auto step = [&](long k, const std::array<Vec2, kNumTargetPoints>& detected) {
    StepRecord r = Step(k, 0.1 * k, 0.01, &f);
    r.frame_true_points_px = {Vec2(40, 40), Vec2(60, 40), Vec2(60, 60), Vec2(40, 60)};
    r.points.point_px = detected;
    return r;
  };
  // In another order and within 4.9 px: the right set. One point 5.1 px off, two points on
  // one disc (a disc without a point), a distractor taken for a disc: wrong. A lost frame is
  // not a wrong one.
  StepRecord lost = step(3, {Vec2(0, 0), Vec2(0, 0), Vec2(0, 0), Vec2(0, 0)});
  lost.points.status = ExtractionStatus::kNotFound;
  const auto j =
      Accumulate(m, {step(0, {Vec2(60, 60), Vec2(40, 40), Vec2(40, 64.9), Vec2(60, 40)}),
                     step(1, {Vec2(40, 40), Vec2(60, 40), Vec2(60, 60), Vec2(40, 65.1)}),
                     step(2, {Vec2(40, 40), Vec2(60, 40), Vec2(60, 60), Vec2(40.5, 40.5)}), lost,
                     step(4, {Vec2(40, 40), Vec2(60, 40), Vec2(60, 60), Vec2(10, 60)})});
  EXPECT_EQ(j["frames_wrong_points"].get<long>(), 3);  // steps 1, 2 and 4
}

TEST(Metrics, FeatureErrorAgainstTheIdealFeaturesOfTheFrame) {
  const CameraFrame f;
  MetricsAccumulator m(Params());
  StepRecord a = Step(0, 0.0, 0.01, &f), b = Step(1, 0.1, 0.01, &f), c = Step(2, 0.2, 0.01, &f);
  a.frame_ideal_features = ImageMoments{0.013, 0.0, 1.0, 0.0};              // |Δs|∞ = 0.003 (s1)
  b.frame_ideal_features = ImageMoments{0.01, 0.0, 1.0, 2 * M_PI - 0.004};  // 0.004 (s4, wrapped)
  // c: no ideal features (ideal perception, no frame): not counted
  const auto j = Accumulate(m, {a, b, c});
  EXPECT_NEAR(j["feature_error_vs_ideal_max"].get<double>(), 0.004, 1e-12);
  EXPECT_NEAR(j["feature_error_vs_ideal_rms"].get<double>(), std::sqrt((9e-6 + 16e-6) / 2), 1e-12);
}

TEST(Metrics, CommandsSolverObserverAndSequence) {
  const CameraFrame f;
  MetricsAccumulator m(Params());
  std::vector<StepRecord> steps;
  for (int k = 0; k < 40; ++k) {
    StepRecord r = Step(k, 0.05 * k, 0.01, &f);
    r.setpoint.euler_d = EulerRPY{k == 5 ? -0.08 : 0.01, k == 7 ? 0.06 : 0.0, 0.0};
    r.outer.solver_failed = k == 3 || k == 9;
    r.outer.mode = k >= 10 && k < 20 ? "hold" : "nmpc";
    r.controller_solve_ms = k;  // 0 … 39 ms
    // Observer error 0.3 m/s before 1 s (ignored), then 0.1 m/s, then 0.2 m/s at one step.
    r.velocity.v_V = Vec3(r.t_s < 1.0 ? 0.3 : (k == 30 ? 0.2 : 0.1), 0, 0);
    steps.push_back(r);
  }
  const auto j = Accumulate(m, steps);
  EXPECT_DOUBLE_EQ(j["max_abs_roll_cmd_rad"].get<double>(), 0.08);
  EXPECT_DOUBLE_EQ(j["max_abs_pitch_cmd_rad"].get<double>(), 0.06);
  EXPECT_EQ(j["solver_failures"].get<long>(), 2);
  EXPECT_DOUBLE_EQ(j["controller_solve_ms"]["median"].get<double>(), 20.0);
  EXPECT_DOUBLE_EQ(j["controller_solve_ms"]["p99"].get<double>(), 39.0);
  EXPECT_DOUBLE_EQ(j["controller_solve_ms"]["max"].get<double>(), 39.0);
  // t ≥ 1 s: steps 20…39, nineteen at 0.1 and one at 0.2.
  EXPECT_NEAR(j["observer_error_rms_mps"].get<double>(), std::sqrt((19 * 0.01 + 0.04) / 20), 1e-12);
  EXPECT_NEAR(j["observer_error_max_mps"].get<double>(), 0.2, 1e-12);
  EXPECT_EQ(j["controller_sequence"], nlohmann::ordered_json({"nmpc", "hold", "nmpc"}));
  EXPECT_EQ(j["controller_switch_times_s"][1].get<double>(), 0.05 * 10);
  EXPECT_EQ(j["controller_switch_times_s"][2].get<double>(), 0.05 * 20);
}

TEST(Metrics, GustRecoveryAndDeviationAfterConvergence) {
  const CameraFrame f;
  MetricsParams p = Params();
  p.gust_end_times_s = {0.25, 10.0};
  MetricsAccumulator m(p);
  std::vector<StepRecord> steps{Step(0, 0.0, 0.5, &f), Step(1, 0.1, 0.01, &f),
                                Step(2, 0.2, 0.06, &f), Step(3, 0.3, 0.05, &f),
                                Step(4, 0.4, 0.01, &f)};
  steps[2].truth.p_NB_N.x() += 0.3;  // pushed 0.3 m away after the first convergence
  steps[0].truth.p_NB_N.x() += 5.0;  // before convergence: not counted
  const auto j = Accumulate(m, steps);
  EXPECT_NEAR(j["gust_recovery_s"][0].get<double>(), 0.4 - 0.25, 1e-12);
  EXPECT_TRUE(j["gust_recovery_s"][1].is_null());  // never after the second gust
  EXPECT_NEAR(j["max_position_deviation_after_convergence_m"].get<double>(), 0.3, 1e-12);
}

TEST(Metrics, AttitudeErrorOnceTheSetpointIsSettled) {
  const CameraFrame f;
  MetricsAccumulator m(Params());
  std::vector<StepRecord> steps;
  for (int k = 0; k < 20; ++k) {  // set-point 0.1 rad roll from t = 0, constant
    StepRecord r = Step(k, 0.05 * k, 0.01, &f);
    r.setpoint.euler_d = EulerRPY{0.1, 0, 0};
    // The IMU reaches 0.1 but has a 0.003 rad error at t = 0.5 s (settled after 0.3 s).
    r.imu.euler = EulerRPY{k == 10 ? 0.103 : (k < 3 ? 0.0 : 0.1), 0, 0};
    steps.push_back(r);
  }
  const auto j = Accumulate(m, steps);
  EXPECT_NEAR(j["attitude_error_settled_max_rad"].get<double>(), 0.003, 1e-12);
}

TEST(Metrics, TerminationCountsAsConvergedAndFreezesTheServoingMetrics) {
  const CameraFrame f;
  MetricsAccumulator m(Params());
  std::vector<StepRecord> steps{Step(0, 0.0, 0.3, &f), Step(1, 0.1, 0.2, &f)};
  steps[1].truth.p_NB_N = Vec3(0.1, 0.3, -1.0);  // 0.4 m off in n2 when servoing ends
  StepRecord landing = Step(2, 0.2, 0.5, &f);
  landing.outer.mode = "landing";
  landing.setpoint.euler_d = EulerRPY{0.5, 0, 0};  // not counted after termination
  StepRecord landed = Step(3, 0.3, std::nan(""), &f);
  landed.outer.mode = "landed";
  landed.truth.p_NB_N = Vec3(0.4, -0.5, -0.05);  // touchdown 0.5 m from the centre
  const auto j = Accumulate(m, {steps[0], steps[1], landing, landed});
  EXPECT_TRUE(j["converged"].get<bool>());
  EXPECT_DOUBLE_EQ(j["convergence_time_s"].get<double>(), 0.2);        // the termination time
  EXPECT_NEAR(j["final_position_error_m"].get<double>(), 0.4, 1e-12);  // at the last servo step
  EXPECT_NEAR(j["landing_position_error_m"].get<double>(), 0.5, 1e-12);
  EXPECT_DOUBLE_EQ(j["max_abs_roll_cmd_rad"].get<double>(), 0.0);
  EXPECT_EQ(j["controller_sequence"], nlohmann::ordered_json({"nmpc", "landing", "landed"}));
}

TEST(Metrics, FinalYawErrorIsModuloAHalfTurn) {
  const CameraFrame f;
  MetricsAccumulator m(Params());
  StepRecord r = Step(0, 0.0, 0.01, &f);
  r.truth.R_NB = RotationFromEuler(EulerRPY{0, 0, M_PI - 0.05});  // the board looks the same
  const auto j = Accumulate(m, {r});
  EXPECT_NEAR(j["final_yaw_error_rad"].get<double>(), -0.05, 1e-12);
}

// ---- Outcome (issue 13): every rule on hand-made sequences --------------------------------
// Steps every 0.03 s (MetricsParams::outer_period_s), the vehicle at the goal unless moved.
std::vector<StepRecord> Steps(int n, double e1, const CameraFrame* f) {
  std::vector<StepRecord> v;
  for (int k = 0; k < n; ++k) v.push_back(Step(k, 0.03 * k, e1, f));
  return v;
}

nlohmann::ordered_json Outcome(const std::vector<StepRecord>& steps, const RunSummary& sum) {
  MetricsAccumulator m(Params());
  for (const StepRecord& r : steps) m.OnStep(r);
  return m.Json(sum);
}

TEST(MetricsOutcome, ConvergedAndSettledAreSuccesses) {
  const CameraFrame f;
  auto j = Outcome(Steps(10, 0.01, &f), RunSummary{});
  EXPECT_EQ(j["outcome"], "converged");
  EXPECT_TRUE(j["success"].get<bool>());
  // Feature error 0.05 (not converged) but at the goal pose for 3 s (101 steps: 0 … 3.0 s).
  j = Outcome(Steps(101, 0.05, &f), RunSummary{});
  EXPECT_EQ(j["outcome"], "settled");
  EXPECT_TRUE(j["success"].get<bool>());
  EXPECT_DOUBLE_EQ(j["settle_time_s"].get<double>(), 0.0);
}

TEST(MetricsOutcome, SettledNeedsTheWholeWindowWithinTheRadiusAndYaw) {
  const CameraFrame f;
  std::vector<StepRecord> steps = Steps(121, 0.05, &f);            // 0 … 3.6 s
  for (int k = 0; k < 20; ++k) steps[k].truth.p_NB_N.x() += 0.11;  // outside until t = 0.57
  auto j = Outcome(steps, RunSummary{});
  EXPECT_EQ(j["outcome"], "settled");  // within from 0.6 s to 3.6 s: the whole 3-s window
  EXPECT_NEAR(j["settle_time_s"].get<double>(), 0.6, 1e-12);
  steps.pop_back();  // … to 3.57 s: 2.97 s
  EXPECT_EQ(Outcome(steps, RunSummary{})["outcome"], "not_settled");
  steps[30].truth.p_NB_N.y() += 0.099;                             // 0.099 m: still within
  steps[40].truth.R_NB = RotationFromEuler(EulerRPY{0, 0, 0.11});  // yaw 0.11 rad: outside
  j = Outcome(steps, RunSummary{});
  EXPECT_EQ(j["outcome"], "not_settled");  // within only from 1.23 s: 2.34 s < 3 s
  EXPECT_TRUE(j["settle_time_s"].is_null());
  EXPECT_FALSE(j["success"].get<bool>());
}

TEST(MetricsOutcome, TargetLostWhenTheRunEndsWithoutAMeasurementForOverHalfASecond) {
  const CameraFrame f;
  std::vector<StepRecord> steps = Steps(60, 0.05, &f);
  for (StepRecord& r : steps) r.truth.p_NB_N.x() += 1.0;  // not settled
  for (int k = 42; k < 60; ++k) steps[k] = Step(k, 0.03 * k, std::nan(""), &f);
  for (int k = 42; k < 60; ++k) steps[k].truth.p_NB_N.x() += 1.0;
  // Last valid at 1.23 s, last step at 1.77 s: 0.54 s > 0.5 s.
  auto j = Outcome(steps, RunSummary{});
  EXPECT_EQ(j["outcome"], "target_lost");
  EXPECT_NEAR(j["time_target_lost_s"].get<double>(), 18 * 0.03, 1e-12);
  EXPECT_EQ(j["reacquisitions"], 0);
  steps.resize(57);  // 0.45 s without a measurement: not (yet) lost for good
  j = Outcome(steps, RunSummary{});
  EXPECT_EQ(j["outcome"], "not_settled");
}

TEST(MetricsOutcome, ReacquisitionsAndTimeLostCountFromTheFirstMeasurement) {
  const CameraFrame f;
  // invalid ×2 (before the first measurement: not counted), valid, invalid ×3, valid,
  // invalid ×2, valid.
  const double n = std::nan("");
  const std::vector<double> e{n, n, 0.01, n, n, n, 0.01, n, n, 0.01};
  std::vector<StepRecord> steps;
  for (size_t k = 0; k < e.size(); ++k) steps.push_back(Step(k, 0.03 * k, e[k], &f));
  const auto j = Outcome(steps, RunSummary{});
  // The return at step 6 is lost again after one step (< 0.3 s: a flicker, not counted); the
  // one at step 9 is valid to the end of the run (counted).
  EXPECT_EQ(j["reacquisitions"], 1);
  EXPECT_NEAR(j["time_target_lost_s"].get<double>(), 5 * 0.03, 1e-12);
}

TEST(MetricsOutcome, ABorderFlickerIsOneLossEventAndOneReacquisition) {
  const CameraFrame f;
  // valid ×5; a flicker: invalid, valid ×2, invalid ×3, valid ×9, invalid (returns of 0.03 s
  // and 0.24 s < 0.3 s); valid × gap (a return that stays: one re-acquisition, 0.3 s after
  // it); invalid ×2, valid ×12 (a second loss and return).
  auto run = [&](int gap) {
    const double n = std::nan("");
    std::vector<double> e(5, 0.01);
    for (double v : {n, 0.01, 0.01, n, n, n}) e.push_back(v);
    e.insert(e.end(), 9, 0.01);
    e.push_back(n);
    e.insert(e.end(), gap, 0.01);
    e.insert(e.end(), 2, n);
    e.insert(e.end(), 12, 0.01);
    std::vector<StepRecord> steps;
    for (size_t k = 0; k < e.size(); ++k) steps.push_back(Step(k, 0.03 * k, e[k], &f));
    return Outcome(steps, RunSummary{});
  };
  // 40 steps valid (1.2 s ≥ 1 s) end the first loss event: two events of one re-acquisition.
  auto j = run(40);
  EXPECT_EQ(j["reacquisitions"], 2);
  EXPECT_EQ(j["loss_events"], 2);
  EXPECT_EQ(j["max_reacquisitions_per_loss_event"], 1);
  // 30 steps (0.9 s) do not: one event with both re-acquisitions.
  j = run(30);
  EXPECT_EQ(j["reacquisitions"], 2);
  EXPECT_EQ(j["loss_events"], 1);
  EXPECT_EQ(j["max_reacquisitions_per_loss_event"], 2);
}

TEST(MetricsOutcome, SafetyEventsDecideBeforeConvergence) {
  const CameraFrame f;
  const std::vector<StepRecord> ok = Steps(10, 0.01, &f);
  RunSummary crash;
  ImpactEvent e;
  e.kind = ImpactEvent::Kind::kCrash;
  e.t_s = 0.2;
  e.surface = "ground";
  e.normal_speed_mps = 2.5;
  crash.safety.events.push_back(e);
  crash.safety.stop_reason = "crash: ground contact at t=0.200 s";
  auto j = Outcome(ok, crash);
  EXPECT_EQ(j["outcome"], "crashed");
  EXPECT_FALSE(j["success"].get<bool>());
  EXPECT_EQ(j["impacts"], 1);
  EXPECT_EQ(j["impact_events"][0]["kind"], "crash");
  EXPECT_DOUBLE_EQ(j["impact_events"][0]["normal_speed_mps"].get<double>(), 2.5);
  EXPECT_EQ(j["stop_reason"], "crash: ground contact at t=0.200 s");

  RunSummary touchdown;  // a landing's touchdown is an event but not an impact
  e.kind = ImpactEvent::Kind::kTouchdown;
  touchdown.safety.events = {e};
  touchdown.landed = true;
  j = Outcome(ok, touchdown);
  EXPECT_EQ(j["outcome"], "landed");
  EXPECT_TRUE(j["success"].get<bool>());
  EXPECT_EQ(j["impacts"], 0);
  EXPECT_TRUE(j["stop_reason"].is_null());

  MetricsParams study = Params();  // the inner-loop study has no goal pose
  study.servoing_task = false;
  MetricsAccumulator ms(study);
  for (const StepRecord& r : Steps(3, 0.5, &f)) ms.OnStep(r);
  EXPECT_EQ(ms.Json(RunSummary{})["outcome"], "no_servoing");
  EXPECT_TRUE(ms.Json(RunSummary{})["success"].get<bool>());
  EXPECT_EQ(ms.Json(crash)["outcome"], "crashed");

  RunSummary away;
  away.safety.flyaway = true;
  EXPECT_EQ(Outcome(ok, away)["outcome"], "flyaway");
  RunSummary nan;
  nan.numerical_error = "non-finite velocity estimate at t=0.1 s";
  EXPECT_EQ(Outcome(ok, nan)["outcome"], "numerical_error");
}

TEST(MetricsOutcome, MinimumAltitudeAndMaximumSpeed) {
  const CameraFrame f;
  std::vector<StepRecord> steps = Steps(3, 0.01, &f);
  steps[1].truth.p_NB_N.z() = -0.3;  // 0.298 m above the ground (2 mm below z_N = 0)
  steps[2].truth.v_NB_N = Vec3(3, 0, 4);
  const auto j = Outcome(steps, RunSummary{});
  EXPECT_NEAR(j["min_altitude_m"].get<double>(), 0.298, 1e-12);
  EXPECT_DOUBLE_EQ(j["max_speed_mps"].get<double>(), 5.0);
}

}  // namespace
}  // namespace ibvs
