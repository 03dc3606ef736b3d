// What the closed loop reports once per outer period (one row of log.csv) and where the wall
// time of a run went.
#pragma once

#include "common/signals.hpp"
#include "control/outer_loop.hpp"
#include "features/feature_pipeline.hpp"
#include "safety/safety_monitor.hpp"
#include "sensing/renderer.hpp"
#include "target/target_motion.hpp"

namespace ibvs {

/// Everything known at one outer-loop instant (what log.csv records).
struct StepRecord {
  long step = 0;
  double t_s = 0.0;
  PlantState truth;              ///< true state at the instant
  Vec3 v_V_true = Vec3::Zero();  ///< true velocity relative to the board, expressed in V
  Vec3 wind_N = Vec3::Zero();    ///< air velocity at the vehicle, m/s in N
  TargetState target;            ///< true pose and velocity of the board frame T (N)
  ImuReading imu;
  VelocityMeasurement velocity_sensor;  ///< onboard velocity sensor (V frame)
  const CameraFrame* frame = nullptr;   ///< frame delivered at this instant (null: none)
  TargetPointsPx points;                ///< extraction result (real image, px)
  std::array<Vec2, kNumTargetPoints> true_points_px{};  ///< (2.15)–(2.16) of the disc centres
  /// The same from the delivered frame's camera pose: where the discs are in the image the
  /// perception got (with latency, an older pose); NaN without a frame or behind the camera.
  std::array<Vec2, kNumTargetPoints> frame_true_points_px{
      Vec2::Constant(kNaN), Vec2::Constant(kNaN), Vec2::Constant(kNaN), Vec2::Constant(kNaN)};
  /// The ideal features of the delivered frame's camera pose (what a perfect extraction of that
  /// image gives; NaN without a frame): the reference of the feature error metrics.
  ImageMoments frame_ideal_features;
  FeatureIntermediates feature_detail;  ///< metric and virtual-plane points, raw moments
  FeatureMeasurement features;          ///< measured s (valid == false when not measured)
  /// What the controller receives: `features`, or the estimator's prediction to now.
  FeatureMeasurement features_used;
  VelocityEstimate velocity;         ///< velocity the controller uses (observer or truth)
  OuterCommand command;              ///< u in effect over the next period
  AttitudeSetpoint setpoint;         ///< (3.23)–(3.24) in effect over the next period
  OuterLoopDiagnostics outer;        ///< active law, solver status, roll/pitch bounds
  double controller_solve_ms = 0.0;  ///< wall time of the outer-loop computation
};

class StepObserver {
 public:
  virtual ~StepObserver() = default;
  virtual void OnStep(const StepRecord& r) = 0;
};

/// Where the wall time of a run went, s (metrics.json `wall_time_breakdown_s`; varies run to
/// run like `wall_time_s`).
struct StageWallTimes {
  double render_s = 0.0;      ///< rendering and the sensor effects (camera instants)
  double perception_s = 0.0;  ///< blob extraction and features (or the ideal features)
  double observer_s = 0.0;    ///< observer updates at camera instants (ideal mode: in inner_s)
  double controller_s = 0.0;  ///< outer loop (MPC solve, landing law)
  double inner_s = 0.0;       ///< inner loop, mixer, physics, wind
  double logging_s = 0.0;     ///< the step observer (log.csv rows, frames, metrics)
};

struct RunSummary {
  long outer_steps = 0;
  double sim_time_s = 0.0;
  double wall_time_s = 0.0;
  StageWallTimes stages;
  SafetyReport safety;          ///< impacts, fly-away, why the run was stopped early (if it was)
  bool landed = false;          ///< the §4.4.1 landing reached touchdown
  std::string numerical_error;  ///< non-empty: a health check stopped the run (its message)
};

}  // namespace ibvs
