// A scenario: one typed struct with defaults and its seed, loaded from YAML (src/README.md).
//
// Every key is declared once, in VisitScenario() (scenario.cpp), with its type, unit and
// check; loading, validation, `--set` overrides and saving the resolved scenario all go
// through that single table. Unknown keys, wrong types and impossible values are rejected with
// the file, the key and the expectation in the message (ScenarioError).
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "camera_effects/camera_effects.hpp"
#include "common/camera_model.hpp"
#include "common/signals.hpp"
#include "common/target.hpp"
#include "control/attitude_pd.hpp"
#include "control/attitude_reference.hpp"
#include "control/empc/empc_outer_loop.hpp"
#include "control/landing.hpp"
#include "control/lost_target.hpp"
#include "control/nmpc/nmpc_outer_loop.hpp"
#include "disturbance/drag.hpp"
#include "disturbance/wind.hpp"
#include "estimation/acceleration_disturbance.hpp"
#include "estimation/feature_ekf.hpp"
#include "estimation/high_gain_observer.hpp"
#include "features/feature_params.hpp"
#include "plugin/plugin.hpp"
#include "safety/safety_monitor.hpp"
#include "sensing/camera_sensor.hpp"
#include "sensing/imu.hpp"
#include "sensing/velocity_sensor.hpp"
#include "sim/command_queue.hpp"
#include "sim/fault_injection.hpp"
#include "target/target_motion.hpp"

namespace ibvs {

struct ScenarioError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Outer loop: the NMPC, the EMPC + yaw law, hover (u = 0), or the §3.8.5 inner-loop study
/// (square-wave η_d, no servoing).
/// kPlugin: a controller registered by name (src/plugin/plugin.hpp); controller.type is its name.
enum class ControllerType { kNmpc, kEmpc, kHover, kAttitudeSquareWave, kPlugin };
/// rendered: features from the extracted points of each rendered frame; ideal: features from
/// the true camera pose (the thesis's simulation assumption), no image processing.
enum class PerceptionMode { kRendered, kIdeal };
/// Velocity the controller uses: the high-gain observer's, or the true v in V (the Bebop
/// experiment of §4.4, where the observer was not deployed, used the drone's own).
enum class VelocitySource { kHighGain, kTrue };
/// observer.type: the velocity estimator (src/estimation/velocity_estimator.hpp): the thesis's
/// high-gain observer, the same run at the measurement time with a predictor over the delay,
/// or the IMU-aided Kalman filter.
/// kPlugin: an estimator registered by name (src/plugin/plugin.hpp); observer.type is its name.
/// scene.preset: the world around the board (issue 19): plain (models/quadrotor_scene.xml: a
/// uniform ground under a headlight), lab (models/scene_lab.xml), outdoor (scene_outdoor.xml).
enum class ScenePreset { kPlain, kLab, kOutdoor };
enum class ObserverType { kHighGain, kHighGainDelayCompensated, kEkf, kPlugin };

/// The scenario spelling of every enum value (the YAML names; one table per enum).
template <class E>
struct EnumName {
  const char* name;
  E value;
};
template <class E>
using EnumNames = std::vector<EnumName<E>>;
const EnumNames<ControllerType>& Names(ControllerType);
const EnumNames<PerceptionMode>& Names(PerceptionMode);
const EnumNames<TargetMotionType>& Names(TargetMotionType);
const EnumNames<VelocitySource>& Names(VelocitySource);
const EnumNames<ObserverType>& Names(ObserverType);
const EnumNames<ScenePreset>& Names(ScenePreset);
const EnumNames<ShadowMethod>& Names(ShadowMethod);
const EnumNames<OffsetCompensation>& Names(OffsetCompensation);
const EnumNames<HighGainObserverParams::Init>& Names(HighGainObserverParams::Init);
const EnumNames<DelayMode>& Names(DelayMode);
const EnumNames<empc::EmpcForm>& Names(empc::EmpcForm);
const EnumNames<CameraFaultMode>& Names(CameraFaultMode);
const EnumNames<ImuFaultMode>& Names(ImuFaultMode);
const EnumNames<NanInjectionStage>& Names(NanInjectionStage);
const EnumNames<OnCrash>& Names(OnCrash);
const EnumNames<empc::YawSwitchRule>& Names(empc::YawSwitchRule);
const EnumNames<LostTargetPolicyKind>& Names(LostTargetPolicyKind);
/// The scenario name of an enum value (e.g. "nmpc").
template <class E>
const char* NameOf(E value) {
  for (const EnumName<E>& n : Names(value)) {
    if (n.value == value) return n.name;
  }
  return "?";
}

/// A plug-in chosen by a scenario (controller.* or observer.*).
struct PluginSelection {
  std::string name;     ///< the registered name (the `type` key)
  std::string library;  ///< `plugin`: path of the shared library (relative: to the scenario file)
  std::map<std::string, plugin::ParamValue> params;  ///< `params`
};

struct Scenario;
/// controller.type as written: a built-in name or the plug-in's.
std::string ControllerName(const Scenario& s);
std::string ObserverName(const Scenario& s);
/// What a plug-in's factory gets from the scenario (plugin.hpp).
plugin::ControllerContext ControllerContextOf(const Scenario& s);
plugin::EstimatorContext EstimatorContextOf(const Scenario& s);

struct Scenario {
  // ---- Run ----
  std::string name = "thesis_nmpc";  ///< label used in summaries
  double duration_s = 20.0;          ///< simulated time
  std::uint64_t seed = 1;            ///< every random stream derives from it
  std::string model = "";            ///< MJCF path; empty = models/quadrotor_scene.xml

  // ---- Rates (multi-rate loop; each a multiple of the one below) ----
  double physics_dt_s = 0.001;    ///< MuJoCo step
  double inner_period_s = 0.003;  ///< attitude PD + mixer (thesis: Ts/10)
  double outer_period_s = 0.03;   ///< camera + outer loop, Ts (§3.8.2)

  // ---- Vehicle (§3.8.1) ----
  double mass_kg = 1.2;
  Vec3 inertia_diag_kgm2{0.013, 0.013, 0.023};
  double gravity_mps2 = 9.8;
  double arm_length_m = 0.225;
  double yaw_moment_per_thrust_m = 0.016;
  double rotor_thrust_min_N = 0.0;
  double rotor_thrust_max_N = 5.88;
  double motor_time_constant_s = 0.0;

  // ---- Initial state (§3.8.1) ----
  Vec3 initial_position_ned{-1.0, -0.6, -3.0};
  Vec3 initial_euler_rpy{0.0, 0.0, -0.174};
  Vec3 initial_velocity_ned = Vec3::Zero();
  Vec3 initial_body_rates = Vec3::Zero();

  // ---- Target (§3.8.1) ----
  TargetGeometry target;  ///< board size, disc radius, disc centres
  /// Scripted motion of the board (issue 17); static by default. dt_s and seed are set by the
  /// loader (the physics step; a stream of `seed`).
  TargetMotionParams target_motion;
  /// Feed-forward of the estimated unmodelled acceleration (estimation/acceleration_disturbance)
  AccelerationDisturbanceParams disturbance_ff;

  // ---- Camera (§3.8.1) ----
  bool camera_enabled = true;                ///< false: no rendering at all
  CameraIntrinsics camera;                   ///< width, height, focal_length_m, pixel_size_m, ...
  Vec3 camera_offset_body_m = Vec3::Zero();  ///< d of §4.3.3, in B
  RenderOptions render;  ///< multisamples, shadows, reflections, light scale, llvmpipe threads
  /// scene.*: the preset (it selects the model file) and its elements.
  ScenePreset scene_preset = ScenePreset::kPlain;
  int scene_distractors = 0;                 ///< dark disc-sized distractors, 0–4
  double scene_distractor_distance_m = 0.3;  ///< from the board's edge to theirs, m
  bool scene_glossy_board = false;
  /// scene.occluder.*: the presets' dark bar (0.8 m × 6 cm), height_m above the ground, crossing
  /// over the board's centre at speed_mps, there at pass_s, travelling direction_deg from n1
  /// towards n2 with its long axis across its travel (90: along +n2, long axis along n1).
  bool scene_occluder = false;
  double scene_occluder_height_m = 0.5;
  double scene_occluder_speed_mps = 0.5;
  double scene_occluder_pass_s = 10.0;
  double scene_occluder_direction_deg = 90.0;
  /// camera.rolling_shutter.* (CameraSensorParams): read-out time (0: global shutter), s, and
  /// the bound on a row's pose error that sets the band count, px.
  double rolling_shutter_readout_s = 0.0;
  double rolling_shutter_max_row_error_px = 0.5;
  /// Sensor realism, each off by default: read/shot noise, exposure gain and offset over time,
  /// motion blur (exposure time, sub-frames), latency in frames, random and burst drops.
  CameraEffectsParams camera_effects;

  // ---- Perception (§2.4, §4.3) ----
  PerceptionMode perception_mode = PerceptionMode::kRendered;
  /// §4.3.3 camera-offset compensation: none | exact (4.4) | approx (4.9).
  OffsetCompensation offset_compensation = OffsetCompensation::kNone;
  double a_star_m2 = 0.0;  ///< a* of (2.27c); 0 = computed from the target geometry and Z*

  // ---- High-gain observer (3.8)–(3.11), §3.8.2 ----
  /// ε, α1, α2 and the initialisation (zero, Fig. 3.6 | first_measurement, (3.7)); Z* is
  /// controller.z_star_m (copied in by the loader).
  HighGainObserverParams observer;
  VelocitySource velocity_source = VelocitySource::kHighGain;
  ObserverType observer_type = ObserverType::kHighGain;
  /// A plug-in estimator (observer_type kPlugin): observer.type (its name), observer.plugin
  /// (the shared library providing it; empty: in-tree or registered in-process) and
  /// observer.params (its block).
  PluginSelection observer_plugin;
  /// observer.ekf.*; Z*, g and the gap limit are copied in by the loader, and the
  /// accelerometer noise, unless set, is derived from the IMU keys.
  FeatureEkfParams ekf;

  // ---- Wind and aerodynamic drag (§3.6, §4.4: wind gusts) ----
  /// Drag acts on the velocity relative to the air; off by default (the thesis model has none),
  /// required whenever a wind is configured.
  bool drag_enabled = false;
  DragParams drag;
  Vec3 wind_constant_ned_mps = Vec3::Zero();
  std::vector<GustParams> wind_gusts;  ///< 1-cosine gusts
  bool dryden_enabled = false;         ///< Dryden turbulence (MIL-HDBK-1797 low altitude)
  DrydenParams dryden;
  bool wind_configured() const {
    return !wind_constant_ned_mps.isZero() || !wind_gusts.empty() || dryden_enabled;
  }

  // ---- IMU and the onboard velocity sensor ----
  ImuParams imu;  ///< white noise and constant biases (gyro, attitude, accelerometer)
  /// Optical-flow / odometry velocity in V (noise, bias, rate): what the lost-target law brakes
  /// with and what re-initialises the observer after a gap.
  VelocitySensorParams velocity_sensor;

  // ---- Control ----
  ControllerType controller_type = ControllerType::kNmpc;
  /// A plug-in controller (controller_type kPlugin): controller.type (its name),
  /// controller.plugin (the library) and controller.params (its block).
  PluginSelection controller_plugin;
  SquareWaveReferenceParams square_wave;
  /// §4.4.1: stop servoing when (x − x_ref)ᵀQ(x − x_ref) of (3.19) falls below this (0 = never),
  /// then land with `landing`.
  double termination_weighted_error = 0.0;
  LandingParams landing;
  double z_star_m = 1.0;     ///< desired height Z* (§3.8.1)
  double lost_hold_s = 0.5;  ///< policy thesis: hold the last command this long, then hover
  /// What happens while the target is lost (control/lost_target.hpp): recover (hold, brake,
  /// search) or thesis (hold lost_hold_s, then hover open loop).
  /// handover_margin −1 (the default) = 0.3 of the half shorter image side (outer_loop_factory;
  /// 0.21 on the thesis camera)
  LostTargetParams lost_target = [] {
    LostTargetParams p;
    p.handover_margin = -1.0;
    return p;
  }();
  /// Computation delay: none | measured (the controller's wall-clock solve time; breaks
  /// byte-identical reruns) | fixed (fixed_delay_s) | rate (the controller runs at
  /// loop_rate_hz and its command takes effect one loop period later, e.g. the thesis's
  /// 1.8 Hz NMPC and 5.4 Hz EMPC experiments). The command is held in between.
  DelayMode delay_mode = DelayMode::kNone;
  double fixed_delay_s = 0.0;
  double loop_rate_hz = 1.8;
  /// NMPC (3.18)–(3.26); mass, g and Z* come from the vehicle and controller keys.
  NmpcParams nmpc = NmpcParams::ThesisSimulation();
  double nmpc_prediction_step_s = 0.0;  ///< 0 = the outer period Ts
  double nmpc_thrust_min_mg = 0.5;      ///< Tmin / (m g), (3.26)
  double nmpc_thrust_max_mg = 1.5;      ///< Tmax / (m g)
  /// Explicit MPC (3.30) + yaw law (3.31) + switching (§3.6); Z* comes from controller.z_star_m.
  empc::EmpcSettings empc = empc::EmpcSettings{};
  /// separated (three 2-D partitions) | joint (6-D)
  empc::EmpcForm empc_form = empc::EmpcForm::kSeparated;
  /// Controller file: empty = build at start; else load it (settings must match) — or, with
  /// empc_build_if_missing, build and write it when it does not exist (a cache).
  std::string empc_file;
  bool empc_build_if_missing = false;
  EmpcOuterLoopParams empc_loop;
  /// Roll/pitch limit adjustment law (3.27)–(3.29); boundary 0 = half the smaller image side.
  bool fov_adjustment = false;
  /// boundary 0 (the default) = the image border, half the shorter side (outer_loop_factory)
  FovAdjustmentParams fov = [] {
    FovAdjustmentParams p;
    p.boundary = 0.0;
    return p;
  }();
  /// Attitude PD (3.41): kp, kd, feed-forward; the inertia is vehicle.inertia_diag_kgm2 (copied
  /// in by the loader).
  AttitudePdParams inner_loop;

  // ---- Fault injection (each off by default) ----
  CameraFaultParams camera_fault;  ///< black | saturated | garbage frames over a window
  ImuFaultParams imu_fault;        ///< nan | stale (frozen) readings over a window
  /// One NaN injected into a signal at the first step at or after its time: the numerical
  /// health check must stop the run there with a located error.
  NanInjectionParams inject_nan;

  // ---- Safety (safety/safety_monitor.hpp): crash, touchdown and fly-away decisions ----
  SafetyParams safety;

  // ---- Outputs ----
  int frames_every = 1;                 ///< with --frames: write every n-th camera frame
  double convergence_tolerance = 0.02;  ///< |s − s_ref|∞ below which a step counts as converged
  double success_radius_m = 0.1;        ///< outcome settled: within this of the goal position
  double success_yaw_rad = 0.1;         ///< … and this of the goal yaw
  double settle_window_s = 3.0;         ///< … for (at least) the last this long of the run
  /// frames_wrong_points: a detected point farther than this from every true projection, px
  double wrong_point_px = 5.0;
  /// frames_target_lost_small_discs: discs of a smaller image radius than this, px
  double small_disc_radius_px = 3.0;
};

/// Load a scenario file and apply `key=value` overrides (values are YAML). Throws ScenarioError.
Scenario LoadScenarioFile(const std::string& path, const std::vector<std::string>& overrides = {});
/// The embedded default (thesis §3.8.2 set-up) with overrides.
Scenario DefaultScenario(const std::vector<std::string>& overrides = {});
/// Parse scenario YAML text; `source` names it in error messages.
Scenario ParseScenario(const std::string& yaml_text, const std::string& source,
                       const std::vector<std::string>& overrides = {},
                       const std::string& base_dir = "");
/// The fully resolved scenario as YAML (every key, defaults applied); re-loadable from a file
/// in `yaml_dir`: the default model is written as "" and other paths relative to `yaml_dir`
/// (absolute when it is empty).
std::string ScenarioToYaml(const Scenario& s, const std::string& yaml_dir = "");

/// Resolved model path (absolute).
std::string DefaultModelPath();

}  // namespace ibvs
