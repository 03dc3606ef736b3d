// The closed loop — the one place where the blocks of DESIGN.md §2 are wired together.
//
// Multi-rate, with zero-order holds between the rates (all periods are integer multiples,
// checked by the scenario loader, and time is kept as integer step counts):
//   every outer period Ts   : IMU sample, camera render, perception → features, observer,
//                             outer-loop command u = (ψ̇_d, f) → set-point (3.23)–(3.24), held;
//   every inner period Ts/10: IMU sample, attitude PD (3.41) → torque, mixer (2.14) → rotor
//                             commands, held;
//   every physics step      : plant step with the held rotor commands.
// One StepRecord per outer period goes to the observer (the logger), in time order.
#pragma once

#include <deque>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>

#include "camera_effects/camera_effects.hpp"
#include "camera_effects/frame_delay_line.hpp"
#include "common/signals.hpp"
#include "control/attitude_pd.hpp"
#include "control/attitude_reference.hpp"
#include "control/landing.hpp"
#include "control/mixer.hpp"
#include "control/nmpc_outer_loop.hpp"
#include "control/outer_loop.hpp"
#include "estimation/high_gain_observer.hpp"
#include "features/feature_pipeline.hpp"
#include "plant/plant.hpp"
#include "sensing/imu.hpp"
#include "sensing/renderer.hpp"
#include "sim/scenario.hpp"
#include "vision/blob_extractor.hpp"

namespace ibvs {

/// Everything known at one outer-loop instant (what log.csv records).
struct StepRecord {
  long step = 0;
  double t_s = 0.0;
  PlantState truth;              ///< true state at the instant
  Vec3 v_V_true = Vec3::Zero();  ///< true velocity expressed in V
  Vec3 wind_N = Vec3::Zero();    ///< air velocity at the vehicle, m/s in N
  ImuReading imu;
  const CameraFrame* frame = nullptr;  ///< rendered image at this instant (null: camera off)
  TargetPointsPx points;               ///< extraction result (real image, px)
  std::array<Vec2, kNumTargetPoints> true_points_px{};  ///< (2.15)–(2.16) of the disc centres
  FeatureIntermediates feature_detail;  ///< metric and virtual-plane points, raw moments
  FeatureMeasurement features;          ///< measured s (valid == false when not measured)
  VelocityEstimate velocity;            ///< observer estimate
  OuterCommand command;                 ///< u applied over the next period
  AttitudeSetpoint setpoint;            ///< (3.23)–(3.24) applied over the next period
  OuterLoopDiagnostics outer;           ///< active law, solver status, roll/pitch bounds
  double controller_solve_ms = 0.0;     ///< wall time of the outer-loop computation
};

/// A non-finite value found by the per-step health check (which signal, at which time).
struct NumericalHealthError : std::runtime_error {
  NumericalHealthError(const std::string& signal, double t_s);
  std::string signal;
  double t_s;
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
};

class ClosedLoop {
 public:
  /// Builds every block from the scenario; throws on invalid models or parameters.
  explicit ClosedLoop(const Scenario& scenario);
  ~ClosedLoop();
  RunSummary Run(StepObserver* observer);

  const QuadrotorPlant& plant() const { return *plant_; }
  /// Time the §4.4.1 termination rule fired (negative: never).
  double terminated_at_s() const { return terminated_at_s_; }
  bool landed() const { return phase_ == Phase::kLanded; }
  /// Inner steps whose IMU sample was non-finite or stale (the last valid one was used).
  long imu_fault_steps() const { return imu_fault_steps_; }
  /// Regions of the explicit controller (0 unless controller.type is empc).
  long long empc_regions() const { return empc_regions_; }
  /// End times of the configured 1-cosine gusts, s (for the recovery metric).
  std::vector<double> gust_end_times_s() const;
  const FeatureParams& feature_params() const { return features_; }

 private:
  /// Perception at a camera instant: extraction → features (rendered) or the true pose (ideal).
  void Perceive(StepRecord& r);
  /// The camera instant of outer step k: truth, IMU, render, perception, observer.
  StepRecord Sense(long k, double t_s);
  /// Outer loop (or landing) for this step, queued with its computation delay.
  void ComputeOuterCommand(StepRecord& r);
  /// Makes the queued commands due at this inner step active; true if one was.
  bool ActivateDueCommands(long inner_index);
  /// Set-point (3.23)–(3.24) of the active command (or the study's reference) at this time.
  AttitudeSetpoint SetpointNow(double yaw_m, double t_s) const;
  /// Whether t_s lies in a `faults.*` window.
  bool InFaultWindow(double t_s, double start_s, double duration_s) const {
    return t_s >= start_s && t_s < start_s + duration_s;
  }
  /// The IMU sample with the configured fault; a non-finite sample is replaced by the last
  /// valid one (counted), so no NaN reaches the attitude controller.
  ImuReading MeasureImu(const PlantState& x);
  /// Throws NumericalHealthError naming `signal` and the time when `ok` is false.
  void Check(bool ok, const char* signal, double t_s) const;
  bool InjectNow(const char* stage, double t_s) const;
  /// Simulated time after a number of physics steps.
  double StepTime(long physics_steps) const;
  /// One physics step with the aerodynamic wrench of the current wind (when drag is on).
  void PhysicsStep(const RotorCommand& rotors);
  /// Ideal features of the current true state (perception.mode = ideal).
  ImageMoments IdealMoments() const;

  /// The ground plane lies 2 mm below the target plane (models/quadrotor_scene.xml).
  static constexpr double kGroundDepthM = 0.002;
  enum class Phase { kServoing, kLanding, kLanded };

  Scenario sc_;
  Phase phase_ = Phase::kServoing;
  double terminated_at_s_ = -1.0;
  long long empc_regions_ = 0;
  struct PendingCommand {
    long due_inner_index;
    OuterCommand command;
  };
  std::deque<PendingCommand> pending_;  ///< computed, not yet in effect (computation delay)
  OuterCommand active_;                 ///< u in effect (hover before the first command)
  AttitudeSetpoint setpoint_;           ///< set-point in effect
  OuterLoopDiagnostics last_diag_;
  CameraFrame faulty_frame_;  ///< copy of the frame when a camera fault alters it
  /// Sensor realism (null when every effect is off) and the latency/drop line.
  std::unique_ptr<CameraEffects> effects_;
  std::unique_ptr<FrameDelayLine> delay_line_;
  CameraFrame effect_frame_;
  std::deque<std::vector<double>> qpos_history_;  ///< past poses for motion-blur sub-frames
  DataPtr blur_data_;
  /// The frame as the sensor delivers it (effects, blur, latency, drops); null: no frame.
  const CameraFrame* SensorFrame(const CameraFrame* rendered, long k, double t_s);
  ImuReading last_valid_imu_;
  bool have_valid_imu_ = false;
  long imu_fault_steps_ = 0;
  std::mt19937_64 fault_rng_;
  mutable bool injected_ = false;
  std::unique_ptr<QuadrotorPlant> plant_;
  std::unique_ptr<OffscreenRenderer> renderer_;
  std::unique_ptr<Imu> imu_;
  std::unique_ptr<WindField> wind_;  ///< null without wind
  std::unique_ptr<vision::BlobTracker> tracker_;
  FeatureParams features_;
  std::unique_ptr<HighGainObserver> observer_;
  std::unique_ptr<OuterLoopController> outer_;
  AttitudePdParams pd_;
  MixerParams mixer_;
  long physics_per_inner_ = 1, inner_per_outer_ = 1;
  StageWallTimes stage_times_;
};

/// Plant parameters from a scenario (shared with tests and benchmarks).
PlantParams PlantParamsFromScenario(const Scenario& s);

}  // namespace ibvs
