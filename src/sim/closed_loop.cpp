#include "sim/closed_loop.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "control/input_transform.hpp"
#include "sim/empc_controller.hpp"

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
  p.target.board_length_m = s.board_size_m.x();
  p.target.board_width_m = s.board_size_m.y();
  p.target.disc_radius_m = s.disc_radius_m;
  p.target.disc_centres_N = s.disc_centres_ned;
  return p;
}

ClosedLoop::ClosedLoop(const Scenario& scenario) : sc_(scenario) {
  // Plant, camera and IMU.
  plant_ = std::make_unique<QuadrotorPlant>(PlantParamsFromScenario(sc_));
  if (sc_.camera_enabled) {
    RenderOptions ro;
    ro.multisamples = sc_.camera_multisamples;
    ro.shadows = sc_.camera_shadows;
    ro.reflections = sc_.camera_reflections;
    ro.light_scale = sc_.camera_light_scale;
    ro.threads = sc_.camera_render_threads;
    renderer_ =
        std::make_unique<OffscreenRenderer>(plant_->model(), plant_->camera_id(), sc_.camera, ro);
  }
  // Sensor realism: only built when an effect is on (so the default path is untouched).
  const CameraEffectsParams& fx = sc_.camera_effects;
  fx.Validate();
  if (renderer_ && (fx.has_noise() || !fx.exposure.is_identity() || fx.has_blur())) {
    effects_ = std::make_unique<CameraEffects>(fx, sc_.seed ^ 0x63616d6572ULL);  // "camer"
  }
  if (renderer_ && (fx.latency_frames > 0 || fx.drop_probability > 0 || !fx.bursts.empty())) {
    delay_line_ = std::make_unique<FrameDelayLine>(fx, sc_.seed ^ 0x64726f70ULL);  // "drop"
  }
  if (renderer_ && fx.has_blur()) blur_data_.reset(mj_makeData(plant_->model()));

  ImuParams ip;
  ip.attitude_noise_std_rad = sc_.imu_attitude_noise_std_rad;
  ip.rate_noise_std_radps = sc_.imu_rate_noise_std_radps;
  ip.attitude_bias_rad = sc_.imu_attitude_bias_rad;
  ip.gyro_bias_radps = sc_.imu_gyro_bias_radps;
  imu_ = std::make_unique<Imu>(ip, sc_.seed);
  fault_rng_.seed(sc_.seed ^ 0x6661756c74ULL);  // "fault"

  // Wind field sampled at the physics rate (its own seed stream, so IMU noise draws do not
  // change the wind).
  if (sc_.wind_configured()) {
    WindFieldParams wp;
    wp.dt_s = sc_.physics_dt_s;
    if (!sc_.wind_constant_ned_mps.isZero()) wp.constant.push_back({sc_.wind_constant_ned_mps});
    wp.gusts = sc_.wind_gusts;
    if (sc_.dryden_enabled) wp.dryden.push_back(sc_.dryden);
    wind_ = std::make_unique<WindField>(wp, sc_.seed ^ 0x77696e64ULL);  // "wind"
  }

  // Perception: blob tracker (Alg. 1–3) and the feature pipeline (2.20)–(2.27), (4.4)–(4.9).
  vision::BlobExtractorParams bp;
  bp.layout.length_m = sc_.board_size_m.x();
  bp.layout.width_m = sc_.board_size_m.y();
  bp.layout.disc_radius_m = sc_.disc_radius_m;
  bp.layout.disc_center_m = sc_.disc_centres_ned;
  tracker_ = std::make_unique<vision::BlobTracker>(bp);
  features_.intrinsics = sc_.camera;
  features_.z_star_m = sc_.z_star_m;
  for (int k = 0; k < kNumTargetPoints; ++k) {
    features_.target_N[k] = Vec3(sc_.disc_centres_ned[k].x(), sc_.disc_centres_ned[k].y(), 0.0);
  }
  if (sc_.a_star_m2 > 0) features_.a_star_override_m2 = sc_.a_star_m2;
  features_.offset_mode = sc_.offset_compensation == "exact"    ? OffsetCompensation::kExact
                          : sc_.offset_compensation == "approx" ? OffsetCompensation::kApprox
                                                                : OffsetCompensation::kNone;
  features_.d_C_m = sc_.camera_offset_body_m;  // C has the orientation of B
  if (!features_.is_valid()) throw std::invalid_argument("invalid feature parameters");

  // High-gain observer of the velocity in V.
  HighGainObserverParams op;
  op.epsilon = sc_.observer_epsilon;
  op.alpha1 = sc_.observer_alpha1;
  op.alpha2 = sc_.observer_alpha2;
  op.z_star_m = sc_.z_star_m;
  op.init = sc_.observer_init == "zero" ? HighGainObserverParams::Init::kZero
                                        : HighGainObserverParams::Init::kFirstMeasurement;
  observer_ = std::make_unique<HighGainObserver>(op);

  // Outer loop (hover hold until the MPC controllers land), inner loop and mixer.
  if (sc_.controller_type == "nmpc") {
    NmpcOuterLoopParams np;
    np.nmpc = sc_.nmpc;
    np.nmpc.mass_kg = sc_.mass_kg;
    np.nmpc.g = sc_.gravity_mps2;
    np.nmpc.z_star_m = sc_.z_star_m;
    np.nmpc.T_pred_s =
        sc_.nmpc_prediction_step_s > 0 ? sc_.nmpc_prediction_step_s : sc_.outer_period_s;
    np.nmpc.thrust_min_N = sc_.nmpc_thrust_min_mg * sc_.mass_kg * sc_.gravity_mps2;
    np.nmpc.thrust_max_N = sc_.nmpc_thrust_max_mg * sc_.mass_kg * sc_.gravity_mps2;
    np.fov_adjustment = sc_.fov_adjustment;
    np.fov = sc_.fov;
    np.fov.image_centre_px = Vec2(sc_.camera.cx_px(), sc_.camera.cy_px());
    if (np.fov.boundary_px <= 0) {
      np.fov.boundary_px = 0.5 * std::min(sc_.camera.width_px, sc_.camera.height_px);
    }
    np.lost_hold_s = sc_.lost_hold_s;
    outer_ = std::make_unique<NmpcOuterLoop>(np);
  } else if (sc_.controller_type == "empc") {
    EmpcProvision e = ProvideEmpcController(sc_);
    empc_regions_ = e.controller->region_count();
    outer_ = std::make_unique<EmpcOuterLoop>(e.controller, sc_.empc_loop);
  } else {
    outer_ = std::make_unique<HoverHold>();  // hover, and attitude_square_wave's thrust
  }
  pd_.kp = sc_.inner_kp;
  pd_.kd = sc_.inner_kd;
  pd_.inertia_B = sc_.inertia_diag_kgm2.asDiagonal();
  pd_.use_feedforward = sc_.inner_feedforward;
  mixer_.arm_length_m = sc_.arm_length_m;
  mixer_.yaw_moment_per_thrust_m = sc_.yaw_moment_per_thrust_m;
  mixer_.rotor_thrust_min_N = sc_.rotor_thrust_min_N;
  mixer_.rotor_thrust_max_N = sc_.rotor_thrust_max_N;

  // Integer step ratios (the loader checked that they are integers).
  physics_per_inner_ = std::lround(sc_.inner_period_s / sc_.physics_dt_s);
  inner_per_outer_ = std::lround(sc_.outer_period_s / sc_.inner_period_s);

  InitialState x0;
  x0.p_NB_N = sc_.initial_position_ned;
  x0.euler = EulerRPY::from(sc_.initial_euler_rpy);
  x0.v_NB_N = sc_.initial_velocity_ned;
  x0.w_NB_B = sc_.initial_body_rates;
  plant_->Reset(x0);
}

ClosedLoop::~ClosedLoop() = default;

NumericalHealthError::NumericalHealthError(const std::string& sig, double t)
    : std::runtime_error("numerical health check: non-finite " + sig +
                         " at t = " + std::to_string(t) + " s"),
      signal(sig),
      t_s(t) {}

bool ClosedLoop::InjectNow(const char* stage, double t_s) const {
  if (injected_ || sc_.inject_nan_stage != stage || t_s < sc_.inject_nan_at_s) return false;
  injected_ = true;
  return true;
}

void ClosedLoop::Check(bool ok, const char* signal, double t_s) const {
  if (!ok) throw NumericalHealthError(signal, t_s);
}

ImuReading ClosedLoop::MeasureImu(const PlantState& x) {
  ImuReading r = imu_->Measure(x);
  if (InFaultWindow(x.t_s, sc_.fault_imu_start_s, sc_.fault_imu_duration_s)) {
    if (sc_.fault_imu == "nan") r.euler = EulerRPY{kNaN, kNaN, kNaN};
    if (sc_.fault_imu == "stale" && have_valid_imu_) r = last_valid_imu_;
  }
  const bool finite = std::isfinite(r.euler.roll_rad) && std::isfinite(r.euler.pitch_rad) &&
                      std::isfinite(r.euler.yaw_rad) && r.euler_rate.allFinite() &&
                      r.w_NB_B.allFinite();
  const bool stale = have_valid_imu_ && r.t_s <= last_valid_imu_.t_s && x.t_s > last_valid_imu_.t_s;
  if (!finite || stale) {
    ++imu_fault_steps_;
    if (have_valid_imu_) return last_valid_imu_;
    r = ImuReading{};  // no valid sample yet: level, at rest
    r.t_s = x.t_s;
    return r;
  }
  last_valid_imu_ = r;
  have_valid_imu_ = true;
  return r;
}

double ClosedLoop::StepTime(long physics_steps) const {
  // n / rate is correctly rounded when the rate 1/dt is an integer (5520 / 1000 = 5.52), where
  // n · dt is not (5520 · 0.001 = 5.5200000000000005).
  const double rate = std::round(1.0 / sc_.physics_dt_s);
  if (std::fabs(rate * sc_.physics_dt_s - 1.0) < 1e-12)
    return static_cast<double>(physics_steps) / rate;
  return static_cast<double>(physics_steps) * sc_.physics_dt_s;
}

std::vector<double> ClosedLoop::gust_end_times_s() const {
  std::vector<double> t;
  if (wind_) {
    for (const ResolvedGust& g : wind_->gusts()) t.push_back(g.end_s());
  }
  return t;
}

void ClosedLoop::PhysicsStep(const RotorCommand& rotors) {
  // Aerodynamic drag from the velocity relative to the air, through xfrc_applied (the plant's
  // external wrench): MuJoCo 2.2.2's own wind/fluid model has one global wind and no
  // per-axis quadratic drag.
  if (sc_.drag_enabled) {
    const Vec3 wind_N = wind_ ? wind_->current_N() : Vec3::Zero();
    const PlantState x = plant_->state();
    const AeroWrench w = ComputeAeroDrag(sc_.drag, x.R_NB, x.v_NB_N, wind_N);
    plant_->SetExternalWrench(w.force_N, w.torque_B);
  }
  plant_->Step(rotors);
  if (wind_) wind_->Step();
  if (blur_data_) {  // poses of the last exposure window, for motion-blur sub-frames
    const mjData* d = plant_->data();
    qpos_history_.emplace_back(d->qpos, d->qpos + plant_->model()->nq);
    const size_t keep =
        static_cast<size_t>(std::ceil(sc_.camera_effects.exposure_time_s / sc_.physics_dt_s)) + 2;
    while (qpos_history_.size() > keep) qpos_history_.pop_front();
  }
}

ImageMoments ClosedLoop::IdealMoments() const {
  const PlantState x = plant_->state();
  return MomentsFromPose(x.p_NB_N + x.R_NB * sc_.camera_offset_body_m, x.R_NB, features_.target_N,
                         features_);
}

void ClosedLoop::Perceive(StepRecord& r) {
  // True camera pose (for the ideal mode and the FOV metric): O_c = COG + R_NB d, R_NC = R_NB.
  const Mat3& R_NC = r.truth.R_NB;
  const Vec3 p_NC_N = r.truth.p_NB_N + r.truth.R_NB * sc_.camera_offset_body_m;
  for (int k = 0; k < kNumTargetPoints; ++k) {
    const Vec3 p_C = R_NC.transpose() * (features_.target_N[k] - p_NC_N);
    r.true_points_px[k] = p_C.z() > 0 ? ProjectToPixel(sc_.camera, p_C) : Vec2(kNaN, kNaN);
  }
  if (sc_.perception_mode == "ideal") {
    r.features.s = IdealMoments();
    r.features.valid = r.features.s.finite();
  } else if (r.frame) {
    r.points = tracker_->Update(r.frame->gray);
    const FeatureResult fr = ComputeFeaturesDetailed(r.points, r.imu.euler, features_);
    r.features = fr.measurement;
    r.feature_detail = fr.intermediates;
  }
  r.features.t_s = r.t_s;
}

RunSummary ClosedLoop::Run(StepObserver* observer) {
  const auto wall0 = Clock::now();
  const long physics_per_outer = physics_per_inner_ * inner_per_outer_;
  const long outer_steps = std::lround(sc_.duration_s / sc_.physics_dt_s) / physics_per_outer;

  for (long k = 0; k < outer_steps; ++k) {
    // Camera instant: truth, IMU, render, perception, observer.
    StepRecord r = Sense(k, StepTime(k * physics_per_outer));
    // Outer loop (possibly delayed or at a slower rate), then what is applied from now on.
    ComputeOuterCommand(r);
    const long inner0 = k * inner_per_outer_;
    ActivateDueCommands(inner0);
    setpoint_ = SetpointNow(r.imu.euler.yaw_rad, r.t_s);
    if (InjectNow("setpoint", r.t_s)) setpoint_.euler_d.pitch_rad = kNaN;
    Check(std::isfinite(setpoint_.thrust_N) && setpoint_.euler_d.vec().allFinite(),
          "attitude set-point", r.t_s);
    r.command = active_;
    r.setpoint = setpoint_;
    if (phase_ == Phase::kLanded) r.outer.mode = "landed";
    if (sc_.controller_type == "attitude_square_wave") r.outer.mode = "attitude_square_wave";
    if (observer) {
      ScopedWallTime timer(stage_times_.logging_s);
      observer->OnStep(r);
    }

    // Inner loop at Ts/10 with the physics in between; a delayed command takes effect at the
    // first inner step at or after its due time.
    ScopedWallTime timer(stage_times_.inner_s);
    for (long i = 0; i < inner_per_outer_; ++i) {
      const ImuReading imu = i == 0 ? r.imu : MeasureImu(plant_->state());
      if (i > 0 && ActivateDueCommands(inner0 + i)) {
        setpoint_ = SetpointNow(imu.euler.yaw_rad, r.t_s);
      }
      BodyWrenchCommand w;
      w.thrust_N = setpoint_.thrust_N;
      w.tau_B = AttitudePdTorque(pd_, setpoint_, imu);
      RotorCommand rotors = MixWithSaturation(mixer_, w);
      if (InjectNow("rotors", r.t_s)) rotors.thrust_N[2] = kNaN;
      Check(std::all_of(rotors.thrust_N.begin(), rotors.thrust_N.end(),
                        [](double f) { return std::isfinite(f); }),
            "rotor command", r.t_s);
      for (long p = 0; p < physics_per_inner_; ++p) PhysicsStep(rotors);
      // Ideal measurements (thesis simulation assumption): the observer runs at the inner rate.
      if (sc_.perception_mode == "ideal") {
        const ImageMoments s = IdealMoments();
        observer_->Update(sc_.inner_period_s, Vec3(s.s1, s.s2, s.s3), active_);
      }
    }
  }
  RunSummary summary;
  summary.outer_steps = outer_steps;
  summary.sim_time_s = StepTime(outer_steps * physics_per_outer);
  summary.wall_time_s = std::chrono::duration<double>(Clock::now() - wall0).count();
  summary.stages = stage_times_;
  return summary;
}

const CameraFrame* ClosedLoop::SensorFrame(const CameraFrame* rendered, long k, double t_s) {
  if (!effects_ && !delay_line_) return rendered;
  effect_frame_ = *rendered;  // pose and time; the image is replaced below
  if (effects_ && sc_.camera_effects.has_blur()) {
    // Motion blur: average renders at the sub-frame times of the exposure window, from the
    // recorded past poses (physics-step resolution).
    if (qpos_history_.empty()) {  // first frame: no past poses yet
      const mjData* d = plant_->data();
      qpos_history_.emplace_back(d->qpos, d->qpos + plant_->model()->nq);
    }
    std::vector<cv::Mat> subframes;
    for (double ts : effects_->SubframeTimesFor(t_s)) {
      const long back = std::lround((t_s - ts) / sc_.physics_dt_s);
      const long idx = static_cast<long>(qpos_history_.size()) - 1 - back;
      const std::vector<double>& q =
          qpos_history_[std::clamp(idx, 0L, static_cast<long>(qpos_history_.size()) - 1)];
      mju_copy(blur_data_->qpos, q.data(), plant_->model()->nq);
      subframes.push_back(renderer_->Render(blur_data_.get()).gray.clone());
    }
    effect_frame_.gray = cv::Mat();  // Compose allocates its own output
    effects_->Compose(subframes, k, t_s, effect_frame_.gray);
  } else if (effects_) {
    effect_frame_.gray = rendered->gray.clone();  // the renderer owns its buffer
    effects_->Apply(effect_frame_.gray, k, t_s);
  }
  if (!delay_line_) return &effect_frame_;
  // Latency and drops: the frame delivered now was captured latency_frames periods ago. Push
  // copies its input; the delivered image stays valid until the next Push (next camera step).
  const DelayedFrame d = delay_line_->Push(effects_ ? effect_frame_.gray : rendered->gray, t_s);
  if (!d.delivered()) return nullptr;
  effect_frame_.gray = d.gray;
  effect_frame_.t_s = d.t_capture_s;
  return &effect_frame_;
}

StepRecord ClosedLoop::Sense(long k, double t_s) {
  StepRecord r;
  r.step = k;
  r.t_s = t_s;
  r.truth = plant_->state();
  r.truth.t_s = t_s;
  if (InjectNow("state", t_s)) r.truth.v_NB_N.x() = kNaN;
  Check(r.truth.p_NB_N.allFinite() && r.truth.R_NB.allFinite() && r.truth.v_NB_N.allFinite() &&
            r.truth.w_NB_B.allFinite(),
        "plant state", t_s);
  r.v_V_true = Rz(EulerFromRotation(r.truth.R_NB).yaw_rad).transpose() * r.truth.v_NB_N;
  r.imu = MeasureImu(r.truth);
  if (wind_) r.wind_N = wind_->current_N();

  // Render the true pose (with a camera fault, if configured), extract, compute the features.
  if (renderer_) {
    ScopedWallTime timer(stage_times_.render_s);
    r.frame = SensorFrame(&renderer_->Render(plant_->data()), k, t_s);
  }
  if (r.frame) {
    if (sc_.fault_camera != "none" &&
        InFaultWindow(t_s, sc_.fault_camera_start_s, sc_.fault_camera_duration_s)) {
      faulty_frame_ = *r.frame;
      faulty_frame_.gray = r.frame->gray.clone();
      if (sc_.fault_camera == "black") faulty_frame_.gray.setTo(0);
      if (sc_.fault_camera == "saturated") faulty_frame_.gray.setTo(255);
      if (sc_.fault_camera == "garbage") {
        for (int row = 0; row < faulty_frame_.gray.rows; ++row) {
          uchar* px = faulty_frame_.gray.ptr<uchar>(row);
          for (int c = 0; c < faulty_frame_.gray.cols; ++c)
            px[c] = static_cast<uchar>(fault_rng_() & 0xff);
        }
      }
      r.frame = &faulty_frame_;
    }
  }
  {
    ScopedWallTime timer(stage_times_.perception_s);
    Perceive(r);
  }
  if (InjectNow("features", t_s)) r.features.s.s1 = kNaN;
  Check(!r.features.valid || r.features.s.finite(), "features s", t_s);

  // Observer: rendered frames update it once per camera period (dt = Ts, with the command
  // applied over that period); in ideal mode it runs at the inner rate (Run).
  const Vec3 y = r.features.valid ? Vec3(r.features.s.s1, r.features.s.s2, r.features.s.s3)
                                  : Vec3::Constant(kNaN);
  if (k == 0 || sc_.perception_mode != "ideal") {
    ScopedWallTime timer(stage_times_.observer_s);
    observer_->Update(sc_.outer_period_s, y, active_);
  }
  r.velocity = observer_->estimate();
  if (sc_.velocity_source == "true") r.velocity.v_V = r.v_V_true;
  if (InjectNow("estimate", t_s)) r.velocity.v_V.y() = kNaN;
  Check(r.velocity.v_V.allFinite(), "velocity estimate", t_s);
  return r;
}

void ClosedLoop::ComputeOuterCommand(StepRecord& r) {
  // At a fixed loop rate the controller only runs every `every` camera periods.
  const long every = sc_.delay_mode == "rate"
                         ? std::max(1L, std::lround(1.0 / (sc_.loop_rate_hz * sc_.outer_period_s)))
                         : 1;
  if (r.step % every != 0) {  // between loop instants: the last command stays queued/active
    r.outer = last_diag_;
    r.outer.solver_failed = false;
    return;
  }
  OuterLoopInput in;
  in.t_s = r.t_s;
  in.features = r.features;
  in.velocity = r.velocity;
  in.imu = r.imu;
  in.points = r.points;
  OuterCommand u;
  const auto c0 = Clock::now();
  if (phase_ == Phase::kServoing) {
    u = outer_->Compute(in);
    r.outer = outer_->diagnostics();
    // §4.4.1 termination: the weighted error of (3.19) below the threshold → land.
    if (sc_.termination_weighted_error > 0 && r.features.valid &&
        WeightedStateError(r.features.s, r.velocity.v_V, sc_.nmpc.q_diag, sc_.nmpc.x_ref) <
            sc_.termination_weighted_error) {
      phase_ = Phase::kLanding;
      terminated_at_s_ = r.t_s;
    }
  } else {
    u = LandingCommand(sc_.landing, r.velocity.v_V);
    const double height_m = -r.truth.p_NB_N.z() - kGroundDepthM;
    if (height_m < sc_.landing.touchdown_height_m) phase_ = Phase::kLanded;
    r.outer.mode = phase_ == Phase::kLanded ? "landed" : "landing";
  }
  r.controller_solve_ms = std::chrono::duration<double, std::milli>(Clock::now() - c0).count();
  stage_times_.controller_s += 1e-3 * r.controller_solve_ms;
  last_diag_ = r.outer;

  // Computation delay: the command takes effect after the measured solve time, a fixed delay,
  // or one loop period (rate mode: the frame is processed for the whole period); rounded up to
  // inner periods.
  double delay_s = 0.0;
  if (sc_.delay_mode == "measured") delay_s = 1e-3 * r.controller_solve_ms;
  if (sc_.delay_mode == "fixed") delay_s = sc_.fixed_delay_s;
  if (sc_.delay_mode == "rate") delay_s = every * sc_.outer_period_s;
  const long due =
      r.step * inner_per_outer_ + static_cast<long>(std::ceil(delay_s / sc_.inner_period_s - 1e-9));
  if (InjectNow("command", r.t_s)) u.f_V.z() = kNaN;
  Check(std::isfinite(u.psi_rate_d) && u.f_V.allFinite(), "outer-loop command", r.t_s);
  pending_.push_back({due, u});
}

bool ClosedLoop::ActivateDueCommands(long inner_index) {
  bool changed = false;
  while (!pending_.empty() && pending_.front().due_inner_index <= inner_index) {
    active_ = pending_.front().command;
    pending_.pop_front();
    changed = true;
  }
  return changed;
}

AttitudeSetpoint ClosedLoop::SetpointNow(double yaw_m, double t_s) const {
  // (3.23)–(3.24) from the active command; motors off after touchdown; the §3.8.5 study uses
  // its square wave with the thrust m g / (cos φ_d cos θ_d) that holds the altitude.
  if (phase_ == Phase::kLanded) return AttitudeSetpoint{};
  if (sc_.controller_type == "attitude_square_wave") {
    AttitudeSetpoint sp = SquareWaveSetpoint(sc_.square_wave, t_s);
    sp.thrust_N = sc_.mass_kg * sc_.gravity_mps2 /
                  (std::cos(sp.euler_d.roll_rad) * std::cos(sp.euler_d.pitch_rad));
    return sp;
  }
  return SetpointFromOuterCommand(active_, sc_.mass_kg, sc_.gravity_mps2, yaw_m,
                                  sc_.outer_period_s);
}

}  // namespace ibvs
