#include "sim/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "common/camera_model.hpp"

namespace ibvs {

namespace {

/// Steps, simulated and wall time, real-time factor and where the wall time went.
void AppendRunTimes(const RunSummary& sum, nlohmann::ordered_json& j) {
  j["outer_steps"] = sum.outer_steps;
  j["sim_time_s"] = sum.sim_time_s;
  j["wall_time_s"] = sum.wall_time_s;
  j["realtime_factor"] = sum.wall_time_s > 0 ? sum.sim_time_s / sum.wall_time_s : 0.0;
  const StageWallTimes& st = sum.stages;
  j["wall_time_breakdown_s"] = {{"render", st.render_s},     {"perception", st.perception_s},
                                {"observer", st.observer_s}, {"controller", st.controller_s},
                                {"inner_loop", st.inner_s},  {"logging", st.logging_s}};
}

/// Area of the quadrilateral of four points: the largest |shoelace area| over their three
/// cyclic orders (the convex hull's area when the points are in convex position).
double QuadArea(const std::array<Vec2, kNumTargetPoints>& p) {
  auto shoelace = [&](int a, int b, int c, int d) {
    const std::array<Vec2, 4> q{p[a], p[b], p[c], p[d]};
    double twice = 0.0;
    for (int k = 0; k < 4; ++k) {
      const Vec2& u = q[k];
      const Vec2& v = q[(k + 1) % 4];
      twice += u.x() * v.y() - v.x() * u.y();
    }
    return 0.5 * std::fabs(twice);
  };
  return std::max({shoelace(0, 1, 2, 3), shoelace(0, 1, 3, 2), shoelace(0, 2, 1, 3)});
}

}  // namespace

MetricsAccumulator::MetricsAccumulator(const MetricsParams& params)
    : p_(params),
      layout_area_m2_(QuadArea(p_.target.disc_centres_N)),
      gust_recovery_s_(p_.gust_end_times_s.size(), -1.0) {}

void MetricsAccumulator::OnStep(const StepRecord& r) {
  // After the §4.4.1 termination (landing) the servoing metrics are frozen; the final pose
  // metrics still use the last step.
  const bool servoing =
      std::strcmp(r.outer.mode, "landing") != 0 && std::strcmp(r.outer.mode, "landed") != 0;
  // Sequence of active outer-loop laws (e.g. empc → yaw → empc, Fig. 3.12c).
  if (sequence_.empty() || sequence_.back() != r.outer.mode) {
    sequence_.push_back(r.outer.mode);
    switch_times_.push_back(r.t_s);
  }
  last_ = r;
  min_altitude_ = std::min(min_altitude_, -r.truth.p_NB_N.z() - p_.ground_depth_m);
  max_speed_ = std::max(max_speed_, r.truth.v_NB_N.norm());
  if (servoing) last_servo_ = r;
  if (!servoing) {
    if (!landing_started_) landing_t_ = r.t_s;
    landing_started_ = true;
    return;
  }
  AccumulateCommands(r);
  AccumulateCamera(r);
  AccumulateConvergence(r);
  AccumulateOutcome(r);
}

Vec3 MetricsAccumulator::GoalPosition(const StepRecord& r) const {
  // Above the disc-centre centroid of the board where it is now (a moving target: T's origin
  // has moved by p_NT_N; its tilt is left out), at Z*.
  const Vec3& d = r.target.p_NT_N;
  return Vec3(p_.target_centre_N.x() + d.x(), p_.target_centre_N.y() + d.y(), d.z() - p_.z_star_m);
}

void MetricsAccumulator::AccumulateOutcome(const StepRecord& r) {
  const bool valid = r.features.valid;
  if (valid) {
    if (!seen_ || !prev_valid_) valid_since_t_ = r.t_s;
    pending_return_ = pending_return_ || (seen_ && !prev_valid_);
    seen_ = true;
    last_valid_t_ = r.t_s;
    // A return counts once the measurement has stayed valid for reacquire_confirm_s (a
    // shorter return is a flicker, part of the same loss); a loss event ends after
    // loss_event_gap_s of valid measurements without a break.
    if (pending_return_ && r.t_s - valid_since_t_ >= p_.reacquire_confirm_s - 1e-9) {
      ++reacquisitions_;
      ++event_reacquisitions_;
      pending_return_ = false;
    }
    if (in_loss_event_ && r.t_s - valid_since_t_ >= p_.loss_event_gap_s - 1e-9) {
      max_event_reacquisitions_ = std::max(max_event_reacquisitions_, event_reacquisitions_);
      in_loss_event_ = false;
    }
  } else if (seen_) {
    lost_time_ += p_.outer_period_s;
    pending_return_ = false;
    if (!in_loss_event_) {
      in_loss_event_ = true;
      ++loss_events_;
      event_reacquisitions_ = 0;
    }
  }
  prev_valid_ = valid;
  // Settled interval: within the success radius and yaw of the goal pose.
  const double yaw_err = WrapAngle(2.0 * EulerFromRotation(r.truth.R_NB).yaw_rad) / 2.0;
  const bool within = (r.truth.p_NB_N - GoalPosition(r)).norm() <= p_.success_radius_m &&
                      std::fabs(yaw_err) <= p_.success_yaw_rad;
  if (!within) settle_since_ = -1.0;
  if (p_.target_moving && r.t_s >= p_.tracking_from_s - 1e-9) {
    const double e = (r.truth.p_NB_N - GoalPosition(r)).norm();
    track_sq_sum_ += e * e;
    track_max_ = std::max(track_max_, e);
    ++track_rows_;
  }
  if (within && settle_since_ < 0) settle_since_ = r.t_s;
}

bool MetricsAccumulator::Settled() const {
  return settle_since_ >= 0 && last_servo_.t_s - settle_since_ >= p_.settle_window_s - 1e-9;
}

const char* MetricsAccumulator::Outcome(const RunSummary& sum, bool converged) const {
  constexpr double kLostAtEndS = 0.5;
  if (!sum.numerical_error.empty()) return "numerical_error";
  if (sum.safety.crashes() > 0) return "crashed";
  if (sum.safety.flyaway) return "flyaway";
  if (!p_.servoing_task) return "no_servoing";
  if (sum.landed) return "landed";
  if (converged) return "converged";
  if (Settled()) return "settled";
  if (!last_servo_.features.valid && last_servo_.t_s - last_valid_t_ > kLostAtEndS)
    return "target_lost";
  return "not_settled";
}

void MetricsAccumulator::AccumulateCommands(const StepRecord& r) {
  // Inner-loop health: attitude error once the set-point has been constant for 0.3 s.
  const Vec3 eta_d = r.setpoint.euler_d.vec();
  if ((eta_d - last_eta_d_).cwiseAbs().maxCoeff() > 1e-3) last_change_t_ = r.t_s;
  last_eta_d_ = eta_d;
  if (r.t_s - last_change_t_ >= kSettleS && r.step > 0) {
    Vec3 e = r.imu.euler.vec() - prev_eta_d_;
    e.z() = WrapAngle(e.z());
    att_settled_max_ = std::max(att_settled_max_, e.cwiseAbs().maxCoeff());
  }
  prev_eta_d_ = eta_d;
  max_roll_ = std::max(max_roll_, std::fabs(r.setpoint.euler_d.roll_rad));
  max_pitch_ = std::max(max_pitch_, std::fabs(r.setpoint.euler_d.pitch_rad));
  solve_ms_.push_back(r.controller_solve_ms);
  if (r.outer.solver_failed) ++solver_failures_;
  if (r.outer.outside_feasible_set) ++empc_outside_;
  // Observer error after its transient (velocity estimate vs the true velocity in V).
  if (r.t_s >= kObserverTransientS) {
    const double e = (r.velocity.v_V - r.v_V_true).norm();
    obs_err_sq_ += e * e;
    obs_err_max_ = std::max(obs_err_max_, e);
    ++obs_n_;
  }
  if (r.features_used.valid) {
    const double age = r.t_s - r.features_used.t_s;
    age_sum_s_ += age;
    age_max_s_ = std::max(age_max_s_, age);
    ++age_n_;
  }
}

void MetricsAccumulator::AccumulateCamera(const StepRecord& r) {
  if (r.frame && !r.features.valid) {
    ++frames_lost_;
    const auto& tp = r.frame_true_points_px;
    const bool outside = std::any_of(tp.begin(), tp.end(), [&](const Vec2& q) {
      return !q.allFinite() || BorderMarginPx(q, p_.image_width_px, p_.image_height_px) < 0.0;
    });
    // The discs' mean image radius (px): r times the image's scale, the square root of the
    // ratio of the disc centres' quadrilateral in the image to that on the board.
    const double r_px = layout_area_m2_ > 0.0
                            ? p_.target.disc_radius_m * std::sqrt(QuadArea(tp) / layout_area_m2_)
                            : HUGE_VAL;
    if (outside) {
      ++lost_outside_;
    } else if (r_px < p_.small_disc_radius_px) {
      ++lost_small_;
    }
  }
  if (r.frame && r.features.valid && r.frame_ideal_features.finite()) {
    const ImageMoments& s = r.features.s;
    const ImageMoments& i = r.frame_ideal_features;
    const double e = std::max({std::fabs(s.s1 - i.s1), std::fabs(s.s2 - i.s2),
                               std::fabs(s.s3 - i.s3), std::fabs(WrapAngle(s.s4 - i.s4))});
    feature_error_sq_ += e * e;
    feature_error_max_ = std::max(feature_error_max_, e);
    ++feature_error_n_;
  }
  if (r.frame && r.points.valid()) {
    // The Hausdorff distance of the detected and the true point sets (the latter's finite
    // points): a detected point far from every disc, or a disc with no detected point near it.
    // The farthest point of `from` from its nearest (finite) point of `to`
    auto directed = [](const auto& from, const auto& to) {
      double worst = 0.0;
      for (const Vec2& p : from) {
        if (!p.allFinite()) continue;
        double nearest = HUGE_VAL;
        for (const Vec2& q : to) {
          if (q.allFinite()) nearest = std::min(nearest, (p - q).norm());
        }
        worst = std::max(worst, nearest);
      }
      return worst;
    };
    const double hausdorff = std::max(directed(r.points.point_px, r.frame_true_points_px),
                                      directed(r.frame_true_points_px, r.points.point_px));
    frames_wrong_points_ += hausdorff > p_.wrong_point_px;
  }
  if (!r.frame && p_.count_dropped_frames) ++frames_dropped_;
  // FOV margin: detected points; where the target was lost, the true projections (so a
  // target that left the image gives a negative margin).
  if (r.frame) {
    const bool detected = r.points.valid();
    const auto& pts = detected ? r.points.point_px : r.true_points_px;
    for (const Vec2& p : pts) {
      min_margin_ = std::min(min_margin_, BorderMarginPx(p, p_.image_width_px, p_.image_height_px));
    }
    any_point_ = any_point_ || detected;
  }
}

void MetricsAccumulator::AccumulateConvergence(const StepRecord& r) {
  if (r.features.valid) {
    const ImageMoments& s = r.features.s;
    last_error_ = {s.s1, s.s2, s.s3 - 1.0, s.s4};
    have_error_ = true;
    const double e =
        std::max({std::fabs(s.s1), std::fabs(s.s2), std::fabs(s.s3 - 1.0), std::fabs(s.s4)});
    const bool within = e < p_.convergence_tolerance;
    if (within) {
      if (converged_since_ < 0) converged_since_ = r.t_s;
      ever_converged_ = true;
      // Recovery after each gust: first step within tolerance after the gust has passed.
      for (size_t g = 0; g < p_.gust_end_times_s.size(); ++g) {
        if (gust_recovery_s_[g] < 0 && r.t_s >= p_.gust_end_times_s[g]) {
          gust_recovery_s_[g] = r.t_s - p_.gust_end_times_s[g];
        }
      }
    } else {
      converged_since_ = -1;
    }
  }
  last_valid_converged_ = r.features.valid && converged_since_ >= 0;
  // Wind: largest position deviation from the desired point after the first convergence.
  if (ever_converged_) {
    max_dev_after_conv_ = std::max(max_dev_after_conv_, (r.truth.p_NB_N - GoalPosition(r)).norm());
  }
}

nlohmann::ordered_json MetricsAccumulator::Json(const RunSummary& sum) const {
  using nlohmann::ordered_json;
  ordered_json j;
  // With a termination rule, reaching it is convergence (the run then lands).
  const bool converged = last_valid_converged_ || landing_started_;
  j["converged"] = converged;
  const double t_conv = landing_started_ && converged_since_ < 0 ? landing_t_ : converged_since_;
  j["convergence_time_s"] = converged ? ordered_json(t_conv) : ordered_json(nullptr);
  ordered_json fe = ordered_json::array();
  for (double e : last_error_) fe.push_back(have_error_ ? ordered_json(e) : ordered_json(nullptr));
  j["final_feature_error"] = fe;
  j["final_position_error_m"] = (last_servo_.truth.p_NB_N - GoalPosition(last_servo_)).norm();
  const double yaw = EulerFromRotation(last_servo_.truth.R_NB).yaw_rad;
  double yaw_err = WrapAngle(2.0 * yaw) / 2.0;  // (−π/2, π/2]
  j["final_yaw_error_rad"] = yaw_err;
  if (landing_started_) {
    j["landing_position_error_m"] =
        (last_.truth.p_NB_N.head<2>() - GoalPosition(last_).head<2>()).norm();
  }
  j["max_abs_roll_cmd_rad"] = max_roll_;
  j["max_abs_pitch_cmd_rad"] = max_pitch_;
  j["min_fov_margin_px"] =
      any_point_ && std::isfinite(min_margin_) ? ordered_json(min_margin_) : ordered_json(nullptr);
  j["frames_target_lost"] = frames_lost_;
  j["frames_target_lost_outside_image"] = lost_outside_;
  j["frames_target_lost_small_discs"] = lost_small_;
  j["frames_target_lost_in_image"] = frames_lost_ - lost_outside_ - lost_small_;
  j["frames_dropped"] = frames_dropped_;
  j["frames_wrong_points"] = frames_wrong_points_;
  j["feature_error_vs_ideal_rms"] =
      feature_error_n_ ? ordered_json(std::sqrt(feature_error_sq_ / feature_error_n_))
                       : ordered_json(nullptr);
  j["feature_error_vs_ideal_max"] =
      feature_error_n_ ? ordered_json(feature_error_max_) : ordered_json(nullptr);
  j["solver_failures"] = solver_failures_;
  j["empc_outside_steps"] = empc_outside_;
  std::vector<double> t = solve_ms_;
  std::sort(t.begin(), t.end());
  auto q = [&](double f) {
    return t.empty() ? 0.0 : t[std::min(t.size() - 1, size_t(f * t.size()))];
  };
  j["controller_solve_ms"] = {
      {"median", q(0.5)}, {"p99", q(0.99)}, {"max", t.empty() ? 0.0 : t.back()}};
  j["attitude_error_settled_max_rad"] = att_settled_max_;
  j["max_position_deviation_after_convergence_m"] =
      ever_converged_ ? ordered_json(max_dev_after_conv_) : ordered_json(nullptr);
  ordered_json rec = ordered_json::array();
  for (double g : gust_recovery_s_) rec.push_back(g >= 0 ? ordered_json(g) : ordered_json(nullptr));
  j["gust_recovery_s"] = rec;
  if (p_.target_moving) {
    j["tracking_error_rms_m"] =
        track_rows_ ? ordered_json(std::sqrt(track_sq_sum_ / track_rows_)) : ordered_json(nullptr);
    j["tracking_error_max_m"] = track_rows_ ? ordered_json(track_max_) : ordered_json(nullptr);
  }
  j["observer_error_rms_mps"] = obs_n_ ? std::sqrt(obs_err_sq_ / obs_n_) : 0.0;
  j["observer_error_max_mps"] = obs_err_max_;
  j["measurement_age_mean_s"] = age_n_ ? nlohmann::json(age_sum_s_ / age_n_) : nlohmann::json();
  j["measurement_age_max_s"] = age_n_ ? nlohmann::json(age_max_s_) : nlohmann::json();
  const std::string o = Outcome(sum, converged);
  ordered_json events = ordered_json::array();
  for (const ImpactEvent& e : sum.safety.events) {
    events.push_back({{"kind", ToString(e.kind)},
                      {"t_s", e.t_s},
                      {"surface", e.surface},
                      {"position_ned_m", {e.p_NB_N.x(), e.p_NB_N.y(), e.p_NB_N.z()}},
                      {"normal_speed_mps", e.normal_speed_mps},
                      {"tangential_speed_mps", e.tangential_speed_mps},
                      {"lateral_error_m", e.lateral_error_m},
                      {"roll_rad", e.roll_rad},
                      {"pitch_rad", e.pitch_rad}});
  }
  j["outcome"] = o;
  j["success"] = o == "converged" || o == "settled" || o == "landed" || o == "no_servoing";
  j["impacts"] = sum.safety.crashes();
  j["impact_events"] = events;
  j["stop_reason"] =
      sum.safety.stop_reason.empty() ? ordered_json(nullptr) : ordered_json(sum.safety.stop_reason);
  j["settle_time_s"] = Settled() ? ordered_json(settle_since_) : ordered_json(nullptr);
  j["min_altitude_m"] = min_altitude_ < 1e300 ? min_altitude_ : 0.0;
  j["max_speed_mps"] = max_speed_;
  j["time_target_lost_s"] = lost_time_;
  // A return still valid at the end of the run counts, however short.
  const long pending = pending_return_ ? 1 : 0;
  j["reacquisitions"] = reacquisitions_ + pending;
  j["controller_sequence"] = sequence_;
  j["controller_switch_times_s"] = switch_times_;
  AppendRunTimes(sum, j);
  j["loss_events"] = loss_events_;
  j["max_reacquisitions_per_loss_event"] =
      std::max(max_event_reacquisitions_, in_loss_event_ ? event_reacquisitions_ + pending : 0L);
  return j;
}

}  // namespace ibvs
