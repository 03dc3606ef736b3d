// The closed loop — the multi-rate scheduler and the one place where the stages of
// src/README.md are wired together. Each stage is an object with its own header and tests;
// this file only calls them, at their rates, with zero-order holds in between:
//
//   every outer period Ts (camera instant, outer step k)
//     Sense     truth → IMU (sensing/imu) → camera frame (sensing/camera_sensor)
//     Perceive  blob extraction (vision/blob_extractor) → features s (features/) with the
//               attitude at the frame's measurement time (sensing/imu_history) and that time;
//               or the ideal features of the true pose (perception.mode: ideal)
//     Estimate  velocity estimator (estimation/, observer.type) → v̂ (or the true v:
//               velocity_source true); estimators that predict to the present also give the
//               controller the features predicted to now
//     Decide    supervised outer loop (control/supervisor over NMPC | EMPC | hover) → u,
//               queued with its computation delay (sim/command_queue)
//   every inner period Ti = Ts/10
//     the due command becomes active → IMU sample and command to the estimator and the IMU
//     history → set-point (3.23)–(3.24) → attitude PD (3.41) → mixer
//     (2.14) → rotor commands, held over the physics steps
//   every physics step
//     air (disturbance/air: drag of the wind) → plant step (plant/) → wind step → safety
//     monitor (safety/: contacts, touchdown vs crash, altitude floor, fly-away)
// The safety monitor can end the run: the current outer period is finished, one last row is
// sensed and logged (controller "stopped"), and Run returns.
//
// All periods are integer multiples (checked by the scenario loader) and time is kept as
// integer step counts. A non-finite signal at any stage boundary stops the run
// (sim/fault_injection.hpp). One StepRecord per outer period goes to the StepObserver (the
// run's log and metrics), in time order.
#pragma once

#include <chrono>
#include <memory>
#include <vector>

#include "common/signals.hpp"
#include "control/attitude_pd.hpp"
#include "control/mixer.hpp"
#include "disturbance/air.hpp"
#include "estimation/velocity_estimator.hpp"
#include "features/feature_pipeline.hpp"
#include "plant/plant.hpp"
#include "safety/safety_monitor.hpp"
#include "sensing/camera_sensor.hpp"
#include "sensing/imu.hpp"
#include "sensing/imu_history.hpp"
#include "sensing/velocity_sensor.hpp"
#include "sim/command_queue.hpp"
#include "sim/fault_injection.hpp"
#include "sim/outer_loop_factory.hpp"
#include "sim/scenario.hpp"
#include "sim/step_record.hpp"
#include "vision/blob_extractor.hpp"

namespace ibvs {

class ClosedLoop {
 public:
  /// Builds every stage from the scenario; throws on invalid models or parameters. `servo`,
  /// when given, is the servoing law instead of the scenario's controller.type (the Python
  /// module's step-by-step commands).
  explicit ClosedLoop(const Scenario& scenario,
                      std::unique_ptr<OuterLoopController> servo = nullptr);
  ~ClosedLoop();
  /// The whole run: Start, then Advance until it ends.
  RunSummary Run(StepObserver* observer);

  // Step by step (what Run does, one outer period at a time):
  /// Senses the first instant (t = 0); once, and implicitly by the first Advance.
  void Start();
  /// The pending instant's decision, its outer period (inner loop and physics) and the next
  /// instant's sensing; the record goes to the observer. False once the run has ended (the
  /// duration, or a safety stop: then the stopped row is logged too).
  bool Advance(StepObserver* observer);
  /// The instant sensed and not yet decided (its features, estimate, IMU, truth, frame).
  const StepRecord& pending() const { return pending_; }
  bool finished() const { return finished_; }
  /// The run so far (all of it once finished).
  RunSummary Summary() const;

  const QuadrotorPlant& plant() const { return *plant_; }
  /// Time the §4.4.1 termination rule fired (negative: never).
  double terminated_at_s() const { return outer_.supervisor->terminated_at_s(); }
  bool landed() const { return outer_.supervisor->landed(); }
  /// The mission phase (servoing, landing, landed).
  Supervisor::Phase phase() const { return outer_.supervisor->phase(); }
  /// Inner steps whose IMU sample was non-finite or stale (the last valid one was used).
  long imu_fault_steps() const { return imu_.fault_samples(); }
  /// Impacts, fly-away and the stop reason so far.
  const SafetyReport& safety_report() const { return safety_.report(); }
  /// Regions of the explicit controller (0 unless controller.type is empc).
  long long empc_regions() const { return outer_.empc_regions; }
  /// End times of the configured 1-cosine gusts, s (for the recovery metric).
  std::vector<double> gust_end_times_s() const { return air_.gust_end_times_s(); }
  const FeatureParams& feature_params() const { return features_; }

 private:
  /// The camera instant of outer step k: truth, IMU, camera, then Perceive and Estimate.
  StepRecord Sense(long k, double t_s);
  /// Extraction → features (rendered) or the features of the true pose (ideal).
  void Perceive(StepRecord& r);
  /// Observer update with this instant's measurement → the velocity the controller uses.
  void Estimate(StepRecord& r);
  /// Supervised outer loop at a controller instant, queued with its computation delay.
  void Decide(StepRecord& r);
  /// After a safety stop: the row of outer step k (sensed, controller "stopped", no decision)
  /// to the observer; returns the number of outer steps run.
  long LogStoppedRow(long k, StepObserver* observer);
  /// The inner loop over one outer period (with the physics), from inner step `inner0`.
  void RunInnerLoop(const StepRecord& r, long inner0);
  /// Set-point of the active command with the measured yaw, checked.
  void UpdateSetpoint(double yaw_m_rad, double t_s);
  /// One physics step with the air's drag wrench.
  void PhysicsStep(const RotorCommand& rotors);
  /// A moving target to its pose at t_s: in the plant, the rendered scene, the true points and
  /// the safety monitor (no-op for a static one).
  void MoveTarget(double t_s);
  /// The occluder (scene.occluder) to its pose at t_s in the rendered scene (it has no physics).
  void MoveOccluder(double t_s);
  /// Simulated time after a number of physics steps.
  double StepTime(long physics_steps) const;
  long physics_per_outer() const { return physics_per_inner_ * inner_per_outer_; }
  /// COG height (m) above the ground, or above a moving board's plane (along its normal) when
  /// the COG is over the board: what the landing's touchdown and the search ceiling use.
  double HeightAboveSurface(const Vec3& p_NB_N) const;
  /// Whether the COG is over a moving board (and its height above the board's plane, m).
  bool OverMovingBoard(const Vec3& p_NB_N, double* height_m) const;
  /// What the downward optical-flow sensor sees: the velocity over the surface below, i.e.
  /// relative to a moving board when over it (the truth otherwise).
  PlantState SensedOverSurface(const PlantState& x) const;

  Scenario sc_;
  std::unique_ptr<QuadrotorPlant> plant_;
  std::unique_ptr<CameraSensor> camera_;  ///< null: camera off
  ImuSensor imu_;
  VelocitySensor velocity_sensor_;
  AirDisturbance air_;
  SafetyMonitor safety_;
  std::vector<VehicleContact> contacts_;  ///< scratch: the vehicle's contacts of a step
  std::unique_ptr<vision::BlobTracker> tracker_;
  FeatureParams features_;
  TargetMotion target_motion_;
  TargetState target_;             ///< the board frame T now
  TargetPointsN target_points_N_;  ///< the disc centres in N now (features_.target_N at rest)
  int target_body_ = -1;           ///< MuJoCo body of the board (moving targets only)
  int occluder_body_ = -1;         ///< the scene preset's occluder (scene.occluder only)
  ImuHistory imu_history_;         ///< attitude at a frame's measurement time
  std::unique_ptr<VelocityEstimator> estimator_;
  AccelerationDisturbanceEstimator disturbance_;  ///< controller.disturbance_feedforward
  int disturbance_source_ = 0;  ///< v̂ it was fed last: 0 none, 1 observer, 2 velocity sensor
  /// The last valid s4 of a rendered frame and the measured yaw at its time: s4 predicted to
  /// the present by ṡ4 = −ψ̇ (2.28) for estimators that predict the features (in ideal mode the
  /// measurement is current and is used as it is).
  double last_s4_ = kNaN, last_s4_yaw_rad_ = kNaN;
  OuterLoop outer_;
  CommandQueue queue_;
  NanInjector inject_;
  AttitudePdParams pd_;
  MixerParams mixer_;
  long physics_per_inner_ = 1, inner_per_outer_ = 1;
  AttitudeSetpoint setpoint_;       ///< set-point in effect
  OuterLoopDiagnostics last_diag_;  ///< of the last controller instant
  StageWallTimes stage_times_;
  // Progress of the run (Start / Advance)
  StepRecord pending_;
  long k_ = 0, outer_steps_ = 0, steps_run_ = 0;
  bool started_ = false, finished_ = false;
  std::chrono::steady_clock::time_point wall0_;
};

/// Plant parameters from a scenario (shared with tests and benchmarks).
PlantParams PlantParamsFromScenario(const Scenario& s);

}  // namespace ibvs
