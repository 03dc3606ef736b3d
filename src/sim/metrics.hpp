// The metrics of metrics.json, accumulated over the StepRecords of a run (src/README.md).
//
// Definitions (s_ref = (0, 0, 1, 0), e = s − s_ref, tol = convergence_tolerance):
//   converged            the last outer step has a valid measurement with |e|∞ < tol, and
//   convergence_time_s   is the time of the first step after which every step with a valid
//                        measurement has |e|∞ < tol (null when not converged);
//   final_feature_error  e at the last step with a valid measurement (nulls if none);
//   final_position_error_m  ‖p_NB_N − p*‖ at the end, p* = (disc-centre centroid, −Z*), moved
//                    with a moving board (StepRecord::target);
//   final_yaw_error_rad  ψ − β at the end wrapped to (−π/2, π/2] (the target is symmetric
//                        under a half turn; β = 0: board long axis along n1);
//   max_abs_roll_cmd_rad, max_abs_pitch_cmd_rad  largest |φ_d|, |θ_d| while servoing;
//   min_fov_margin_px    smallest distance from a point to the image border over the camera
//                        frames: the detected points, or — in frames where the target was
//                        lost — the true projections of the disc centres (negative when the
//                        target left the image); null when no point was ever detected or a
//                        disc went behind the camera;
//   frames_target_lost   camera frames without a valid measurement;
//   frames_target_lost_outside_image, _small_discs, _in_image  the same frames by what the
//                        true disc-centre projections of the frame (log.csv tp1..tp4) show:
//                        outside_image — a disc centre outside the image or behind the
//                        camera; small_discs — all inside, with discs of a mean image radius
//                        below small_disc_radius_px (r times the square root of the ratio of
//                        the disc centres' quadrilateral in the image to that on the board;
//                        exact for an affine view): the camera is far for the extractor (at
//                        700 × 700 px a level view loses the target from 9.5–10 m, r ≈ 2.6 px;
//                        at 240 × 240 from 7 m, r ≈ 1.2 px); in_image — the rest (an occluder,
//                        a shadow, glare, blur, the board's edge cut by the border, an
//                        extraction failure);
//   frames_wrong_points  camera frames whose extraction reported the target found (or
//                        completed) with a point farther than wrong_point_px from every true
//                        disc-centre projection of that frame (log.csv tp1..tp4), or a true
//                        projection with no reported point that near (the two sets' Hausdorff
//                        distance): a wrong point set taken for the target (a distractor, a
//                        shadow, glare);
//   feature_error_vs_ideal_rms, _max  over the frames with a measurement: |s − s_ideal|∞ (s4
//                        wrapped), s_ideal the features of the frame's true camera pose
//                        (rendered perception; null otherwise or without a measurement);
//   frames_dropped       camera instants without a frame (camera.drop_*, latency warm-up);
//   solver_failures      controller instants whose optimiser did not converge;
//   empc_outside_steps   EMPC steps whose state was outside the explored partition;
//   controller_solve_ms  median / p99 / max wall time of the outer-loop computation;
//   attitude_error_settled_max_rad  largest |η − η_d| (IMU vs the set-point of the previous
//                        step) once η_d has been constant (within 1e-3 rad) for 0.3 s;
//   max_position_deviation_after_convergence_m  largest ‖p_NB_N − p*‖ after the first step
//                        with |e|∞ < tol (wind rejection; null if never within tolerance);
//   gust_recovery_s      per 1-cosine gust: time from the gust's end to the first step with
//                        |e|∞ < tol (null: never recovered);
//   observer_error_rms_mps, observer_error_max_mps  ‖v̂ − v‖ (V frame) over t ≥ 1 s (after the
//                        observer's transient), while servoing;
//   measurement_age_mean_s, measurement_age_max_s  age t − t_meas of the measurement the
//                        controller used (log.csv meas_age), over the servoing steps that had
//                        one (null: none);
//   controller_sequence, controller_switch_times_s  the active outer-loop laws in order
//                        (nmpc, empc, yaw, hold, hover, landing, …) and when each started;
//   landing_position_error_m (horizontal, at the end; only after a termination)
//   outer_steps, sim_time_s, wall_time_s, realtime_factor, wall_time_breakdown_s.
// Outcome (issue 13), decided from the truth, the first rule that holds:
//   numerical_error  a health check stopped the run (status numerical_error);
//   crashed          a crash impact or an altitude-floor breach (safety/safety_monitor.hpp);
//   flyaway          beyond the fly-away distance or the altitude ceiling;
//   no_servoing      the §3.8.5 inner-loop study (controller.type attitude_square_wave): no
//                    goal pose to reach;
//   landed           the §4.4.1 landing reached touchdown (a gentle contact: a touchdown);
//   converged        as `converged` below (strict feature tolerance at the last step);
//   settled          ‖p − p*‖ ≤ success_radius_m and |yaw error| ≤ success_yaw_rad at every
//                    step of (at least) the last settle_window_s of the run;
//   target_lost      the run ends without a valid measurement for more than 0.5 s (lost and
//                    not re-acquired);
//   not_settled      anything else;
//   success          converged, settled, landed or no_servoing.
//   impacts          crash impacts and floor breaches; impact_events every contact onset
//                    (kind crash | touchdown | floor, time, surface, COG position, normal and
//                    tangential speed, roll, pitch); stop_reason why the run ended early (null);
//   settle_time_s    start of the final settled interval (null when not settled);
//   min_altitude_m   lowest COG height above the ground over the outer steps;
//   max_speed_mps    largest ‖v_NB_N‖ over the outer steps;
//   time_target_lost_s  servoing time without a valid measurement after the first one;
//   reacquisitions   returns of a valid measurement after a loss (servoing) that stay valid for
//                    reacquire_confirm_s (0.3 s, the lost-target law's handover_confirm_s) or
//                    until the end of the run: a return lost again sooner is a flicker at the
//                    border, part of the same loss (hysteresis: one loss, one re-acquisition);
//   loss_events      losses of the target while servoing (steps without a valid measurement
//                    after the first valid one), where losses separated by less than
//                    loss_event_gap_s of uninterrupted valid measurement are one event;
//   max_reacquisitions_per_loss_event  the most re-acquisitions (as reacquisitions) within
//                    one loss event (0 without a loss).
// With a §4.4.1 termination rule the servoing metrics cover the servoing phase only, and
// reaching the rule counts as converged (convergence_time_s is the tolerance time if it was
// reached, else the termination time). The run driver (sim/run.hpp) adds status,
// imu_fault_steps, terminated_at_s, landed and empc_regions.
#pragma once

#include <array>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/target.hpp"
#include "sim/step_record.hpp"

namespace ibvs {

struct MetricsParams {
  double convergence_tolerance = 0.02;  ///< |e|∞ below which a step counts as converged
  Vec2 target_centre_N = Vec2::Zero();  ///< centroid of the disc centres (x, y in N), m
  double z_star_m = 1.0;                ///< desired height Z*, m
  int image_width_px = 2800, image_height_px = 2800;
  bool count_dropped_frames = true;      ///< rendered perception: an instant without a frame counts
  std::vector<double> gust_end_times_s;  ///< for gust_recovery_s
  double success_radius_m = 0.1;         ///< outcome settled: position radius, m
  double success_yaw_rad = 0.1;          ///< … yaw error, rad
  double settle_window_s = 3.0;          ///< … over the last this long, s
  double outer_period_s = 0.03;          ///< Ts: the time one step stands for
  double ground_depth_m = 0.002;         ///< ground plane below z_N = 0 (altitude reference)
  bool servoing_task = true;             ///< false: the inner-loop study (outcome no_servoing)
  /// A moving target (issue 17): also tracking_error_rms_m / _max_m, the position error
  /// relative to the goal above the moving board over t ≥ tracking_from_s.
  bool target_moving = false;
  double tracking_from_s = 0.0;
  double wrong_point_px = 5.0;  ///< metrics.wrong_point_px: a detected point this far is wrong
  /// Lost frames by cause: the target's layout and metrics.small_disc_radius_px.
  TargetGeometry target;
  double small_disc_radius_px = 3.0;
  double loss_event_gap_s = 1.0;     ///< loss_events: valid this long without a break ends one
  double reacquire_confirm_s = 0.3;  ///< reacquisitions: a return valid this long counts
};

class MetricsAccumulator final : public StepObserver {
 public:
  explicit MetricsAccumulator(const MetricsParams& params);
  void OnStep(const StepRecord& r) override;
  /// The metrics so far, in metrics.json order.
  nlohmann::ordered_json Json(const RunSummary& summary) const;
  /// p* of a row: above the board's disc-centre centroid where the board is then, at Z*.
  Vec3 GoalPosition(const StepRecord& r) const;

 private:
  /// Set-points, attitude error, solver and observer (servoing steps).
  void AccumulateCommands(const StepRecord& r);
  /// Frames lost and dropped, FOV margin.
  void AccumulateCamera(const StepRecord& r);
  /// Feature error, convergence, gust recovery, deviation after convergence.
  void AccumulateConvergence(const StepRecord& r);
  /// Altitude, speed, target loss and re-acquisition, the settled interval.
  void AccumulateOutcome(const StepRecord& r);
  /// Within the success radius for the last settle_window_s of the servoing.
  bool Settled() const;
  /// The outcome rule of the header from what was accumulated.
  const char* Outcome(const RunSummary& summary, bool converged) const;

  static constexpr double kObserverTransientS = 1.0;
  static constexpr double kSettleS = 0.3;

  MetricsParams p_;
  double layout_area_m2_;  // the disc centres' quadrilateral on the board (lost-frame causes)
  std::vector<double> gust_recovery_s_;
  bool ever_converged_ = false;
  double max_dev_after_conv_ = 0.0;
  double track_sq_sum_ = 0.0, track_max_ = 0.0;  // tracking error over t ≥ tracking_from_s
  long track_rows_ = 0;
  StepRecord last_, last_servo_;
  double max_roll_ = 0, max_pitch_ = 0, min_margin_ = 1e300, converged_since_ = -1;
  bool any_point_ = false, have_error_ = false, last_valid_converged_ = false;
  bool landing_started_ = false;
  Vec3 last_eta_d_ = Vec3::Constant(1e9), prev_eta_d_ = Vec3::Zero();
  double last_change_t_ = 0.0, att_settled_max_ = 0.0;
  double obs_err_sq_ = 0.0, obs_err_max_ = 0.0;
  long obs_n_ = 0;
  double age_sum_s_ = 0.0, age_max_s_ = 0.0;
  long age_n_ = 0;
  double landing_t_ = 0.0;
  std::array<double, 4> last_error_{};
  long frames_wrong_points_ = 0, feature_error_n_ = 0;
  double feature_error_sq_ = 0.0, feature_error_max_ = 0.0;
  long lost_outside_ = 0, lost_small_ = 0;  // frames_lost_ by cause (the rest: in image)
  long frames_lost_ = 0, frames_dropped_ = 0, solver_failures_ = 0, empc_outside_ = 0;
  std::vector<double> solve_ms_;
  double min_altitude_ = 1e300, max_speed_ = 0.0, lost_time_ = 0.0, last_valid_t_ = -1.0;
  double settle_since_ = -1.0;
  long reacquisitions_ = 0;
  long loss_events_ = 0, event_reacquisitions_ = 0, max_event_reacquisitions_ = 0;
  bool in_loss_event_ = false, pending_return_ = false;
  double valid_since_t_ = 0.0;  // start of the current run of valid steps
  bool seen_ = false, prev_valid_ = false;
  std::vector<std::string> sequence_;
  std::vector<double> switch_times_;
};

}  // namespace ibvs
