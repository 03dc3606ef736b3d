#include "sim/closed_loop.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "estimation/delay_compensated_hgo.hpp"
#include "estimation/feature_ekf.hpp"
#include "estimation/high_gain_observer.hpp"
#include "plugin/registry.hpp"

namespace ibvs {
namespace {

using Clock = std::chrono::steady_clock;

/// Adds the wall time of its scope to an accumulator (s).
class ScopedWallTime {
 public:
  explicit ScopedWallTime(double& total_s) : total_s_(total_s), t0_(Clock::now()) {}
  ~ScopedWallTime() { total_s_ += std::chrono::duration<double>(Clock::now() - t0_).count(); }
  ScopedWallTime(const ScopedWallTime&) = delete;
  ScopedWallTime& operator=(const ScopedWallTime&) = delete;

 private:
  double& total_s_;
  Clock::time_point t0_;
};

// ---- Stage parameters from the scenario -----------------------------------------------------

AirParams AirParamsOf(const Scenario& s) {
  AirParams a;
  a.drag_enabled = s.drag_enabled;
  a.drag = s.drag;
  a.wind_enabled = s.wind_configured();
  a.wind.dt_s = s.physics_dt_s;  // the wind is sampled at the physics rate
  if (!s.wind_constant_ned_mps.isZero()) a.wind.constant.push_back({s.wind_constant_ned_mps});
  a.wind.gusts = s.wind_gusts;
  if (s.dryden_enabled) a.wind.dryden.push_back(s.dryden);
  return a;
}

CameraSensorParams CameraSensorParamsOf(const Scenario& s) {
  CameraSensorParams c;
  c.intrinsics = s.camera;
  c.render = s.render;
  c.effects = s.camera_effects;
  c.fault = s.camera_fault;
  c.physics_dt_s = s.physics_dt_s;
  c.rolling_shutter_readout_s = s.rolling_shutter_readout_s;
  c.rolling_shutter_max_row_error_px = s.rolling_shutter_max_row_error_px;
  return c;
}

FeatureParams FeatureParamsOf(const Scenario& s) {
  FeatureParams f;
  f.intrinsics = s.camera;
  f.z_star_m = s.z_star_m;
  f.target_N = s.target.points_N();
  if (s.a_star_m2 > 0) f.a_star_override_m2 = s.a_star_m2;
  f.offset_mode = s.offset_compensation;
  f.d_C_m = s.camera_offset_body_m;  // C has the orientation of B
  if (!f.is_valid()) throw std::invalid_argument("invalid feature parameters");
  return f;
}

vision::BlobExtractorParams TrackerParamsOf(const Scenario& s) {
  vision::BlobExtractorParams bp;
  bp.target = s.target;
  return bp;
}

CommandQueueParams QueueParamsOf(const Scenario& s) {
  CommandQueueParams q;
  q.mode = s.delay_mode;
  q.fixed_delay_s = s.fixed_delay_s;
  q.loop_rate_hz = s.loop_rate_hz;
  q.outer_period_s = s.outer_period_s;
  q.inner_period_s = s.inner_period_s;
  return q;
}

MixerParams MixerParamsOf(const Scenario& s) {
  MixerParams m;
  m.arm_length_m = s.arm_length_m;
  m.yaw_moment_per_thrust_m = s.yaw_moment_per_thrust_m;
  m.rotor_thrust_min_N = s.rotor_thrust_min_N;
  m.rotor_thrust_max_N = s.rotor_thrust_max_N;
  return m;
}

std::unique_ptr<VelocityEstimator> MakeEstimator(const Scenario& s) {
  switch (s.observer_type) {
    case ObserverType::kHighGainDelayCompensated:
      return std::make_unique<DelayCompensatedHgo>(s.observer);
    case ObserverType::kEkf:
      return std::make_unique<FeatureEkf>(s.ekf);
    case ObserverType::kPlugin:
      return plugin::MakeEstimator(s.observer_plugin.name, EstimatorContextOf(s));
    case ObserverType::kHighGain:
      break;
  }
  return std::make_unique<HighGainEstimator>(s.observer);
}

/// What the IMU history must span: the oldest measurement time a delivered frame can have.
double ImuHistorySpan(const Scenario& s) {
  return (s.camera_effects.latency_frames + 2) * s.outer_period_s +
         s.camera_effects.exposure_time_s + 0.1;
}

}  // namespace

PlantParams PlantParamsFromScenario(const Scenario& s) {
  PlantParams p;
  p.model_path = s.model;
  p.physics_dt_s = s.physics_dt_s;
  p.gravity_mps2 = s.gravity_mps2;
  p.mass_kg = s.mass_kg;
  p.inertia_diag_kgm2 = s.inertia_diag_kgm2;
  p.arm_length_m = s.arm_length_m;
  p.yaw_moment_per_thrust_m = s.yaw_moment_per_thrust_m;
  p.rotor_thrust_min_N = s.rotor_thrust_min_N;
  p.rotor_thrust_max_N = s.rotor_thrust_max_N;
  p.motor_time_constant_s = s.motor_time_constant_s;
  p.camera_offset_B_m = s.camera_offset_body_m;
  p.target = s.target;
  p.distractors = s.scene_distractors;
  p.distractor_distance_m = s.scene_distractor_distance_m;
  p.glossy_board = s.scene_glossy_board;
  return p;
}

// Each random stream has its own seed (IMU noise draws do not change the wind, etc.).
ClosedLoop::ClosedLoop(const Scenario& scenario, std::unique_ptr<OuterLoopController> servo)
    : sc_(scenario),
      plant_(std::make_unique<QuadrotorPlant>(PlantParamsFromScenario(sc_))),
      imu_(sc_.imu, sc_.imu_fault, sc_.seed),
      velocity_sensor_(sc_.velocity_sensor, sc_.seed ^ 0x76656c6fULL),  // "velo"
      air_(AirParamsOf(sc_), sc_.seed ^ 0x77696e64ULL),                 // "wind"
      safety_(sc_.safety),
      tracker_(std::make_unique<vision::BlobTracker>(TrackerParamsOf(sc_))),
      features_(FeatureParamsOf(sc_)),
      target_motion_(sc_.target_motion),
      target_points_N_(features_.target_N),
      imu_history_(ImuHistorySpan(sc_)),
      estimator_(MakeEstimator(sc_)),
      disturbance_(sc_.disturbance_ff),
      outer_(MakeOuterLoop(sc_, std::move(servo))),
      queue_(QueueParamsOf(sc_)),
      inject_(sc_.inject_nan),
      pd_(sc_.inner_loop),
      mixer_(MixerParamsOf(sc_)),
      physics_per_inner_(std::lround(sc_.inner_period_s / sc_.physics_dt_s)),
      inner_per_outer_(std::lround(sc_.outer_period_s / sc_.inner_period_s)) {
  if (sc_.camera_enabled) {
    camera_ = std::make_unique<CameraSensor>(plant_->model(), plant_->camera_id(),
                                             CameraSensorParamsOf(sc_), sc_.seed);
  }
  InitialState x0;
  x0.p_NB_N = sc_.initial_position_ned;
  x0.euler = EulerRPY::from(sc_.initial_euler_rpy);
  x0.v_NB_N = sc_.initial_velocity_ned;
  x0.w_NB_B = sc_.initial_body_rates;
  plant_->Reset(x0);
  if (sc_.target_motion.moving()) {
    target_body_ = RequireId(plant_->model(), mjOBJ_BODY, "target");
    MoveTarget(0.0);
  }
  if (sc_.scene_occluder && camera_) {
    occluder_body_ = RequireId(plant_->model(), mjOBJ_BODY, "occluder");
  }
}

void ClosedLoop::MoveOccluder(double t_s) {
  if (occluder_body_ < 0) return;
  // The bar's yaw about n3 from its rest pose (long axis along n1, travelling along +n2).
  const double yaw = (sc_.scene_occluder_direction_deg - 90.0) * (M_PI / 180.0);
  const double d = sc_.scene_occluder_speed_mps * (t_s - sc_.scene_occluder_pass_s);
  const Vec3 p_N(-std::sin(yaw) * d, std::cos(yaw) * d, -sc_.scene_occluder_height_m);
  camera_->SetBodyPose(occluder_body_,
                       QuadrotorPlant::TargetBodyPose(
                           p_N, Eigen::AngleAxisd(yaw, Vec3::UnitZ()).toRotationMatrix()));
}

bool ClosedLoop::OverMovingBoard(const Vec3& p_NB_N, double* height_m) const {
  if (target_body_ < 0) return false;
  const Vec3 p_T = target_.R_NT.transpose() * (p_NB_N - target_.p_NT_N);
  *height_m = -p_T.z();
  return std::fabs(p_T.x()) <= 0.5 * sc_.target.board_length_m &&
         std::fabs(p_T.y()) <= 0.5 * sc_.target.board_width_m;
}

double ClosedLoop::HeightAboveSurface(const Vec3& p_NB_N) const {
  double h = 0.0;
  return OverMovingBoard(p_NB_N, &h) ? h : -p_NB_N.z() - sc_.safety.ground_depth_m;
}

PlantState ClosedLoop::SensedOverSurface(const PlantState& x) const {
  double h = 0.0;
  if (!OverMovingBoard(x.p_NB_N, &h)) return x;
  PlantState rel = x;
  rel.v_NB_N -= target_.v_NT_N;
  return rel;
}

void ClosedLoop::MoveTarget(double t_s) {
  if (target_body_ < 0) return;
  target_ = target_motion_.At(t_s);
  const BodyPose pose = QuadrotorPlant::TargetBodyPose(target_.p_NT_N, target_.R_NT);
  plant_->SetTargetPose(pose);
  if (camera_) camera_->SetBodyPose(target_body_, pose);
  for (int k = 0; k < kNumTargetPoints; ++k) {
    target_points_N_[k] = target_.PointN(features_.target_N[k]);
  }
  safety_.SetTargetMotion(target_.p_NT_N, target_.v_NT_N);
}

ClosedLoop::~ClosedLoop() = default;

double ClosedLoop::StepTime(long physics_steps) const {
  // n / rate is correctly rounded when the rate 1/dt is an integer (5520 / 1000 = 5.52), where
  // n · dt is not (5520 · 0.001 = 5.5200000000000005).
  const double rate = std::round(1.0 / sc_.physics_dt_s);
  if (std::fabs(rate * sc_.physics_dt_s - 1.0) < 1e-12)
    return static_cast<double>(physics_steps) / rate;
  return static_cast<double>(physics_steps) * sc_.physics_dt_s;
}

RunSummary ClosedLoop::Run(StepObserver* observer) {
  Start();
  while (Advance(observer)) {
  }
  return Summary();
}

void ClosedLoop::Start() {
  if (started_) return;
  started_ = true;
  wall0_ = Clock::now();
  outer_steps_ = std::lround(sc_.duration_s / sc_.physics_dt_s) / physics_per_outer();
  pending_ = Sense(0, 0.0);
}

bool ClosedLoop::Advance(StepObserver* observer) {
  Start();
  if (finished_) return false;
  StepRecord& r = pending_;
  Decide(r);
  // What is applied from now on: the commands due at this inner step.
  const long inner0 = k_ * inner_per_outer_;
  queue_.Activate(inner0);
  UpdateSetpoint(r.imu.euler.yaw_rad, r.t_s);
  r.command = queue_.active();
  r.setpoint = setpoint_;
  if (observer) {
    ScopedWallTime timer(stage_times_.logging_s);
    observer->OnStep(r);
  }
  {
    ScopedWallTime timer(stage_times_.inner_s);
    RunInnerLoop(r, inner0);
  }
  ++k_;
  if (safety_.stop_requested()) {
    steps_run_ = k_ < outer_steps_ ? LogStoppedRow(k_, observer) : k_;
    finished_ = true;
  } else if (k_ >= outer_steps_) {
    steps_run_ = k_;
    finished_ = true;
  } else {
    pending_ = Sense(k_, StepTime(k_ * physics_per_outer()));
  }
  return !finished_;
}

RunSummary ClosedLoop::Summary() const {
  RunSummary summary;
  summary.outer_steps = steps_run_;
  summary.sim_time_s = StepTime(steps_run_ * physics_per_outer());
  summary.wall_time_s = std::chrono::duration<double>(Clock::now() - wall0_).count();
  summary.stages = stage_times_;
  summary.safety = safety_.report();
  summary.landed = landed();
  return summary;
}

long ClosedLoop::LogStoppedRow(long k, StepObserver* observer) {
  StepRecord last = Sense(k, StepTime(k * physics_per_outer()));
  last.outer = OuterLoopDiagnostics{};
  last.outer.mode = "stopped";
  last.command = queue_.active();
  last.setpoint = setpoint_;
  if (observer) observer->OnStep(last);
  return k + 1;
}

StepRecord ClosedLoop::Sense(long k, double t_s) {
  StepRecord r;
  r.step = k;
  r.t_s = t_s;
  r.truth = plant_->state();
  r.truth.t_s = t_s;
  if (inject_.Fire(NanInjectionStage::kState, t_s)) r.truth.v_NB_N.x() = kNaN;
  RequireFinite(r.truth.p_NB_N.allFinite() && r.truth.R_NB.allFinite() &&
                    r.truth.v_NB_N.allFinite() && r.truth.w_NB_B.allFinite(),
                "plant state", t_s);
  // Relative to the board (what the features' dynamics (2.28) see; = v_NB for a static one)
  MoveTarget(t_s);
  r.target = target_;
  r.v_V_true =
      Rz(EulerFromRotation(r.truth.R_NB).yaw_rad).transpose() * (r.truth.v_NB_N - r.target.v_NT_N);
  r.imu = imu_.Measure(r.truth);
  imu_history_.Push(r.imu);
  r.velocity_sensor = velocity_sensor_.Measure(SensedOverSurface(r.truth));
  r.wind_N = air_.wind_N();
  if (camera_) {
    ScopedWallTime timer(stage_times_.render_s);
    MoveOccluder(t_s);
    r.frame = camera_->Capture(plant_->data(), k, t_s);
  }
  {
    ScopedWallTime timer(stage_times_.perception_s);
    Perceive(r);
  }
  if (inject_.Fire(NanInjectionStage::kFeatures, t_s)) r.features.s.s1 = kNaN;
  RequireFinite(!r.features.valid || r.features.s.finite(), "features s", t_s);
  Estimate(r);
  return r;
}

void ClosedLoop::Perceive(StepRecord& r) {
  // True camera pose (for the ideal mode and the FOV metric): O_c = COG + R_NB d, R_NC = R_NB.
  const Mat3& R_NC = r.truth.R_NB;
  const Vec3 p_NC_N = r.truth.p_NB_N + r.truth.R_NB * sc_.camera_offset_body_m;
  for (int k = 0; k < kNumTargetPoints; ++k) {
    const Vec3 p_C = R_NC.transpose() * (target_points_N_[k] - p_NC_N);
    r.true_points_px[k] = p_C.z() > 0 ? ProjectToPixel(sc_.camera, p_C) : Vec2(kNaN, kNaN);
    r.frame_true_points_px[k] = Vec2(kNaN, kNaN);
    if (r.frame && sc_.rolling_shutter_readout_s > 0 && sc_.camera_effects.latency_frames == 0) {
      // each disc as its own row band saw it
      r.frame_true_points_px[k] = camera_->ProjectInLastRollingFrame(target_points_N_[k]);
    } else if (r.frame) {
      const Vec3 q_C = r.frame->R_NC.transpose() * (target_points_N_[k] - r.frame->p_NC_N);
      if (q_C.z() > 0) r.frame_true_points_px[k] = ProjectToPixel(sc_.camera, q_C);
    }
  }
  if (r.frame && sc_.perception_mode == PerceptionMode::kRendered) {
    r.frame_ideal_features =
        MomentsFromPose(r.frame->p_NC_N, r.frame->R_NC, target_points_N_, features_);
  }
  r.features.t_s = r.t_s;  // ideal features, or no frame
  if (sc_.perception_mode == PerceptionMode::kIdeal) {
    r.features.s = MomentsFromPose(p_NC_N, R_NC, target_points_N_, features_);
    r.features.valid = r.features.s.finite();
  } else if (r.frame) {
    // The image shows the scene at its measurement time: project it with the attitude then.
    const double t_m = r.frame->measurement_time_s();
    const EulerRPY eta_m = imu_history_.AttitudeAt(t_m);
    r.points = tracker_->Update(r.frame->gray);
    const FeatureResult fr = ComputeFeaturesDetailed(r.points, eta_m, features_);
    r.features = fr.measurement;
    r.feature_detail = fr.intermediates;
    r.features.t_s = t_m;
    if (r.features.valid) {  // for the features predicted to now (Estimate)
      last_s4_ = r.features.s.s4;
      last_s4_yaw_rad_ = eta_m.yaw_rad;
    }
  }
}

void ClosedLoop::Estimate(StepRecord& r) {
  // Rendered frames update the observer once per camera period (dt = Ts, with the command in
  // effect over that period); in ideal mode it runs at the inner rate (RunInnerLoop).
  const Vec3 y = r.features.valid ? Vec3(r.features.s.s1, r.features.s.s2, r.features.s.s3)
                                  : Vec3::Constant(kNaN);
  FeatureVelocityEstimate e;
  {
    ScopedWallTime timer(stage_times_.observer_s);
    if (r.step == 0 || sc_.perception_mode != PerceptionMode::kIdeal) {
      if (r.velocity_sensor.valid) estimator_->SetVelocityHint(r.velocity_sensor.v_V);
      estimator_->OnMeasurement(sc_.outer_period_s, r.features.t_s, y);
    }
    e = estimator_->Estimate(r.t_s);
  }
  r.velocity.v_V = e.v_V;
  // After a long gap the estimator is stale: the onboard velocity sensor stands in.
  if (estimator_->stale() && r.velocity_sensor.valid) r.velocity.v_V = r.velocity_sensor.v_V;
  // What the controller sees: the measurement (with its time), or the estimator's prediction
  // of s1..s3 to now with s4 from the last valid one and the yaw turned since (ṡ4 = −ψ̇).
  r.features_used = r.features;
  if (e.s123.allFinite() && !estimator_->stale() && std::isfinite(last_s4_)) {
    r.features_used.valid = true;
    r.features_used.predicted = true;
    r.features_used.t_s = e.measurement_t_s;
    r.features_used.s = {e.s123.x(), e.s123.y(), e.s123.z(),
                         last_s4_ - WrapAngle(r.imu.euler.yaw_rad - last_s4_yaw_rad_)};
  }
  if (sc_.velocity_source == VelocitySource::kTrue) r.velocity.v_V = r.v_V_true;
  // The unmodelled acceleration since the last instant, under the command applied over it
  // (from the observer while the features are measured; when landing with the option, from
  // the velocity sensor once the observer is stale; a change of source restarts the history)
  if (sc_.disturbance_ff.enabled) {
    const bool landing = sc_.disturbance_ff.during_landing &&
                         outer_.supervisor->phase() == Supervisor::Phase::kLanding;
    const int source = r.features.valid && !estimator_->stale()                    ? 1
                       : landing && estimator_->stale() && r.velocity_sensor.valid ? 2
                                                                                   : 0;
    if (source != disturbance_source_) disturbance_.Restart();
    disturbance_source_ = source;
    if (source != 0) {
      const OuterCommand& applied = queue_.active();
      disturbance_.Update(sc_.outer_period_s, r.velocity.v_V, applied.psi_rate_d, applied.f_V);
    }
  }
  if (inject_.Fire(NanInjectionStage::kEstimate, r.t_s)) r.velocity.v_V.y() = kNaN;
  RequireFinite(r.velocity.v_V.allFinite(), "velocity estimate", r.t_s);
}

void ClosedLoop::Decide(StepRecord& r) {
  if (!queue_.ControllerRunsAt(r.step)) {  // between loop instants: the last command stays
    r.outer = last_diag_;
    r.outer.solver_failed = false;
    return;
  }
  OuterLoopInput in;
  in.t_s = r.t_s;
  in.features = r.features_used;
  in.velocity = r.velocity;
  in.imu = r.imu;
  in.points = r.points;
  in.height_above_ground_m = HeightAboveSurface(r.truth.p_NB_N);
  in.velocity_sensor = r.velocity_sensor;
  const auto c0 = Clock::now();
  OuterCommand u = outer_.supervisor->Compute(in);
  r.outer = outer_.supervisor->diagnostics();
  // Feed-forward: the MPC's f is for v̇ = f (+ ψ̇ coupling); the plant adds d̂ to it
  const Supervisor::Phase phase = outer_.supervisor->phase();
  if (sc_.disturbance_ff.enabled &&
      ((in.features.valid && phase == Supervisor::Phase::kServoing) ||
       (sc_.disturbance_ff.during_landing && phase == Supervisor::Phase::kLanding))) {
    u.f_V -= disturbance_.estimate_mps2();
  }
  r.controller_solve_ms = std::chrono::duration<double, std::milli>(Clock::now() - c0).count();
  stage_times_.controller_s += 1e-3 * r.controller_solve_ms;
  last_diag_ = r.outer;
  if (inject_.Fire(NanInjectionStage::kCommand, r.t_s)) u.f_V.z() = kNaN;
  RequireFinite(std::isfinite(u.psi_rate_d) && u.f_V.allFinite(), "outer-loop command", r.t_s);
  queue_.Push(r.step, 1e-3 * r.controller_solve_ms, u);
}

void ClosedLoop::UpdateSetpoint(double yaw_m_rad, double t_s) {
  setpoint_ = outer_.supervisor->Setpoint(queue_.active(), yaw_m_rad, t_s);
  if (inject_.Fire(NanInjectionStage::kSetpoint, t_s)) setpoint_.euler_d.pitch_rad = kNaN;
  RequireFinite(std::isfinite(setpoint_.thrust_N) && setpoint_.euler_d.vec().allFinite(),
                "attitude set-point", t_s);
}

void ClosedLoop::RunInnerLoop(const StepRecord& r, long inner0) {
  for (long i = 0; i < inner_per_outer_; ++i) {
    // A delayed command takes effect at the first inner step at or after its due time.
    const ImuReading imu = i == 0 ? r.imu : imu_.Measure(plant_->state());
    if (i > 0 && queue_.Activate(inner0 + i)) UpdateSetpoint(imu.euler.yaw_rad, r.t_s);
    if (i > 0) imu_history_.Push(imu);
    estimator_->OnInnerSample(imu, queue_.active());
    BodyWrenchCommand w;
    w.thrust_N = setpoint_.thrust_N;
    w.tau_B = AttitudePdTorque(pd_, setpoint_, imu);
    RotorCommand rotors = MixWithSaturation(mixer_, w);
    if (inject_.Fire(NanInjectionStage::kRotors, r.t_s)) rotors.thrust_N[2] = kNaN;
    RequireFinite(std::all_of(rotors.thrust_N.begin(), rotors.thrust_N.end(),
                              [](double f) { return std::isfinite(f); }),
                  "rotor command", r.t_s);
    for (long p = 0; p < physics_per_inner_; ++p) PhysicsStep(rotors);
    // Ideal measurements (thesis simulation assumption): the observer runs at the inner rate.
    if (sc_.perception_mode == PerceptionMode::kIdeal) {
      const PlantState x = plant_->state();
      MoveTarget(x.t_s);  // the board at the measurement's time
      const ImageMoments s = MomentsFromPose(x.p_NB_N + x.R_NB * sc_.camera_offset_body_m, x.R_NB,
                                             target_points_N_, features_);
      estimator_->OnMeasurement(sc_.inner_period_s, x.t_s, Vec3(s.s1, s.s2, s.s3));
    }
  }
}

void ClosedLoop::PhysicsStep(const RotorCommand& rotors) {
  // Drag through xfrc_applied (the plant's external wrench): MuJoCo 2.2.2's own wind/fluid
  // model has one global wind and no per-axis quadratic drag.
  const PlantState x = plant_->state();
  MoveTarget(x.t_s);  // the board where it is at the start of the step (contacts, render)
  if (air_.drag_enabled()) {
    const AeroWrench w = air_.Wrench(x.R_NB, x.v_NB_N);
    plant_->SetExternalWrench(w.force_N, w.torque_B);
  }
  plant_->Step(rotors);
  air_.Step();
  // The step's contacts were computed at the pose x (before the integration).
  plant_->VehicleContacts(&contacts_);
  safety_.Step(x, contacts_, outer_.supervisor->phase() != Supervisor::Phase::kServoing);
  if (camera_ && camera_->records_poses()) camera_->RecordPose(plant_->data());
}

}  // namespace ibvs
