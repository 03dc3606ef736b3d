#include "sim/scenario.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include "plant/plant.hpp"
#include "plugin/registry.hpp"

namespace ibvs {
namespace {

// ---- Checks: return nullptr when the value is acceptable, else what was expected ----------
using CheckD = std::function<const char*(double)>;
const char* AnyFinite(double) { return nullptr; }
const char* Positive(double v) { return v > 0 ? nullptr : "a number > 0"; }
const char* NonNegative(double v) { return v >= 0 ? nullptr : "a number >= 0"; }
const char* PositiveInt(double v) { return v >= 1 ? nullptr : "an integer >= 1"; }
const char* NonNegativeInt(double v) { return v >= 0 ? nullptr : "an integer >= 0"; }
const char* NonNegativeOrAuto(double v) {
  return v >= 0 || v == -1 ? nullptr : "a number >= 0, or -1 for the default rule";
}
const char* AutoOrNonNegativeInt(double v) {
  return v >= -1 ? nullptr : "an integer >= 0, or -1 for auto";
}
using Choices = std::vector<std::string>;
const Choices kAnyString{};

/// Shortest decimal text that reads back as exactly `v`.
std::string FormatDouble(double v) {
  char buf[40];
  if (std::isinf(v)) return v > 0 ? ".inf" : "-.inf";
  if (v == std::floor(v) && std::fabs(v) < 1e15) {  // integral values without an exponent
    std::snprintf(buf, sizeof buf, "%.0f", v == 0.0 ? 0.0 : v);
    return buf;
  }
  for (int p = 1; p <= 17; ++p) {
    std::snprintf(buf, sizeof buf, "%.*g", p, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

// ---- The key table: every scenario key, once --------------------------------------------
// V provides: Num(path, double&, check), Int(path, int&, check), U64(path, uint64&),
// Bool(path, bool&), Str(path, std::string&, allowed-or-empty), Enum(path, E&) (names from
// Names(E)), Vec<N>(path, vector&, check), Points(path, array<Vec2,4>&), ...
template <class V>
void VisitRun(Scenario& s, V& v) {
  v.Str("name", s.name, kAnyString);
  v.Num("duration_s", s.duration_s, Positive);
  v.U64("seed", s.seed);
  v.Str("model", s.model, kAnyString);
}

template <class V>
void VisitRates(Scenario& s, V& v) {
  v.Num("rates.physics_dt_s", s.physics_dt_s, Positive);
  v.Num("rates.inner_period_s", s.inner_period_s, Positive);
  v.Num("rates.outer_period_s", s.outer_period_s, Positive);
}

template <class V>
void VisitVehicle(Scenario& s, V& v) {
  v.Num("vehicle.mass_kg", s.mass_kg, Positive);
  v.Vec("vehicle.inertia_diag_kgm2", s.inertia_diag_kgm2, Positive);
  v.Num("vehicle.gravity_mps2", s.gravity_mps2, Positive);
  v.Num("vehicle.arm_length_m", s.arm_length_m, Positive);
  v.Num("vehicle.yaw_moment_per_thrust_m", s.yaw_moment_per_thrust_m, Positive);
  v.Num("vehicle.rotor_thrust_min_N", s.rotor_thrust_min_N, AnyFinite);  // < 0: reversible
  v.Num("vehicle.rotor_thrust_max_N", s.rotor_thrust_max_N, Positive);
  v.Num("vehicle.motor_time_constant_s", s.motor_time_constant_s, NonNegative);
}

template <class V>
void VisitInitialState(Scenario& s, V& v) {
  v.Vec("initial.position_ned", s.initial_position_ned, AnyFinite);
  v.Vec("initial.euler_rpy", s.initial_euler_rpy, AnyFinite);
  v.Vec("initial.velocity_ned", s.initial_velocity_ned, AnyFinite);
  v.Vec("initial.body_rates", s.initial_body_rates, AnyFinite);
}

template <class V>
void VisitTarget(Scenario& s, V& v) {
  v.Pair("target.board_size_m", s.target.board_length_m, s.target.board_width_m, Positive);
  v.Num("target.disc_radius_m", s.target.disc_radius_m, Positive);
  v.Points("target.disc_centres_ned", s.target.disc_centres_N);
  // Motion of the board (target/target_motion.hpp); checked as a whole by ValidateTarget
  TargetMotionParams& m = s.target_motion;
  v.Enum("target.motion.type", m.type);
  v.Vec("target.motion.velocity_ned_mps", m.velocity_ned_mps, AnyFinite);
  std::vector<std::array<double, 2>> wp;
  for (const Vec2& w : m.waypoints_ne_m) wp.push_back({w.x(), w.y()});
  v.Rows("target.motion.waypoints_ne_m", wp, "a list of [n, e] pairs (m)");
  m.waypoints_ne_m.clear();
  for (const auto& w : wp) m.waypoints_ne_m.emplace_back(w[0], w[1]);
  v.Num("target.motion.speed_mps", m.speed_mps, AnyFinite);
  v.Num("target.motion.accel_mps2", m.accel_mps2, Positive);
  v.Vec("target.motion.circle_centre_ne_m", m.circle_centre_ne_m, AnyFinite);
  v.Num("target.motion.speed_std_mps", m.speed_std_mps, NonNegative);
  v.Num("target.motion.correlation_time_s", m.correlation_time_s, Positive);
  v.Num("target.motion.height_m", m.height_m, NonNegative);
  for (auto [key, sines] : {std::pair{"target.motion.heave_m", &m.heave_m},
                            std::pair{"target.motion.roll_rad", &m.roll_rad},
                            std::pair{"target.motion.pitch_rad", &m.pitch_rad}}) {
    std::vector<std::array<double, 3>> rows;
    for (const Sinusoid& q : *sines) rows.push_back({q.amplitude, q.frequency_hz, q.phase_rad});
    v.Rows(key, rows, "a list of [amplitude, frequency_hz, phase_rad] triples");
    sines->clear();
    for (const auto& r : rows) sines->push_back({r[0], r[1], r[2]});
  }
}

template <class V>
void VisitCamera(Scenario& s, V& v) {
  CameraIntrinsics& K = s.camera;
  v.Bool("camera.enabled", s.camera_enabled);
  v.Int("camera.width", K.width_px, PositiveInt);
  v.Int("camera.height", K.height_px, PositiveInt);
  v.Num("camera.focal_length_m", K.focal_length_m, Positive);
  v.Num("camera.pixel_size_m", K.pixel_size_m, Positive);
  v.Num("camera.pixel_height_m", K.pixel_height_m, NonNegative);
  v.Num("camera.principal_offset_col_px", K.principal_offset_col_px, AnyFinite);
  v.Num("camera.principal_offset_row_px", K.principal_offset_row_px, AnyFinite);
  v.Num("camera.distortion.k1", K.k1, AnyFinite);
  v.Num("camera.distortion.k2", K.k2, AnyFinite);
  v.Num("camera.distortion.p1", K.p1, AnyFinite);
  v.Num("camera.distortion.p2", K.p2, AnyFinite);
  v.Num("camera.distortion.k3", K.k3, AnyFinite);
  v.Vec("camera.offset_body_m", s.camera_offset_body_m, AnyFinite);
  v.Int("camera.multisamples", s.render.multisamples, NonNegativeInt);
  v.Bool("camera.shadows", s.render.shadows);
  v.Enum("camera.shadow_method", s.render.shadow_method);
  v.Bool("camera.smooth_textures", s.render.smooth_textures);
  v.Int("camera.render_threads", s.render.threads, AutoOrNonNegativeInt);
  v.Bool("camera.reflections", s.render.reflections);
  v.Num("camera.light_scale", s.render.light_scale, NonNegative);
  v.Num("camera.rolling_shutter.readout_s", s.rolling_shutter_readout_s, NonNegative);
  v.Num("camera.rolling_shutter.max_row_error_px", s.rolling_shutter_max_row_error_px, Positive);
  v.Enum("scene.preset", s.scene_preset);
  v.Int("scene.distractors", s.scene_distractors, NonNegativeInt);
  v.Num("scene.distractor_distance_m", s.scene_distractor_distance_m, AnyFinite);
  v.Bool("scene.glossy_board", s.scene_glossy_board);
  v.Num("scene.light.scale", s.render.model_light_scale, NonNegative);
  v.Num("scene.light.ambient", s.render.ambient, NonNegative);
  v.Num("scene.light.change_amplitude", s.render.light_change_amplitude, NonNegative);
  v.Num("scene.light.change_period_s", s.render.light_change_period_s, Positive);
  v.Num("scene.sun.elevation_deg", s.render.sun_elevation_deg, AnyFinite);
  v.Num("scene.sun.azimuth_deg", s.render.sun_azimuth_deg, AnyFinite);
  v.Bool("scene.occluder.enabled", s.scene_occluder);
  v.Num("scene.occluder.height_m", s.scene_occluder_height_m, Positive);
  v.Num("scene.occluder.speed_mps", s.scene_occluder_speed_mps, Positive);
  v.Num("scene.occluder.pass_s", s.scene_occluder_pass_s, AnyFinite);
  v.Num("scene.occluder.direction_deg", s.scene_occluder_direction_deg, AnyFinite);
  CameraEffectsParams& fx = s.camera_effects;
  v.Num("camera.noise.read_std", fx.read_noise_std, NonNegative);
  v.Num("camera.noise.shot_gain", fx.shot_noise_gain, NonNegative);
  v.Num("camera.exposure.gain", fx.exposure.gain.base, NonNegative);
  v.Num("camera.exposure.gain_sine_amplitude", fx.exposure.gain.sine_amplitude, AnyFinite);
  v.Num("camera.exposure.gain_sine_frequency_hz", fx.exposure.gain.sine_frequency_hz, NonNegative);
  v.Num("camera.exposure.offset", fx.exposure.offset.base, AnyFinite);
  v.Num("camera.exposure.offset_ramp_per_s", fx.exposure.offset.ramp_rate_per_s, AnyFinite);
  v.Num("camera.blur.exposure_time_s", fx.exposure_time_s, NonNegative);
  v.Int("camera.blur.subframes", fx.blur_subframes, PositiveInt);
  v.Int("camera.latency_frames", fx.latency_frames, NonNegativeInt);
  v.Num("camera.drop_probability", fx.drop_probability, NonNegative);
  v.Bursts("camera.drop_bursts", fx.bursts);
}

template <class V>
void VisitPerception(Scenario& s, V& v) {
  v.Enum("perception.mode", s.perception_mode);
  v.Enum("perception.offset_compensation", s.offset_compensation);
  v.Num("perception.a_star_m2", s.a_star_m2, NonNegative);
}

template <class V>
void VisitObserver(Scenario& s, V& v) {
  v.Num("observer.epsilon", s.observer.epsilon, Positive);
  v.Vec("observer.alpha1", s.observer.alpha1, Positive);
  v.Vec("observer.alpha2", s.observer.alpha2, Positive);
  v.Enum("observer.init", s.observer.init);
  v.Enum("observer.velocity_source", s.velocity_source);
  v.Num("observer.gap_reset_s", s.observer.gap_reset_s, NonNegative);
  v.Kind("observer.type", s.observer_type, s.observer_plugin.name);
  v.Str("observer.plugin", s.observer_plugin.library, kAnyString);
  v.Params("observer.params", s.observer_plugin.params);
  v.Num("observer.ekf.accel_noise_std_mps2", s.ekf.accel_noise_std_mps2, Positive);
  v.Num("observer.ekf.accel_bias_walk_std", s.ekf.accel_bias_walk_std, Positive);
  v.Num("observer.ekf.feature_noise_std", s.ekf.feature_noise_std, Positive);
  v.Num("observer.ekf.initial_velocity_std_mps", s.ekf.initial_velocity_std_mps, Positive);
  v.Num("observer.ekf.initial_bias_std_mps2", s.ekf.initial_bias_std_mps2, Positive);
  v.Num("observer.ekf.history_s", s.ekf.history_s, Positive);
}

template <class V>
void VisitAir(Scenario& s, V& v) {
  v.Bool("drag.enabled", s.drag_enabled);
  v.Num("drag.air_density_kgpm3", s.drag.air_density_kgpm3, Positive);
  v.Vec("drag.cd_area_body_m2", s.drag.cd_area_B_m2, NonNegative);
  v.Vec("drag.linear_body_Nspm", s.drag.linear_drag_B_Nspm, NonNegative);
  v.Vec("drag.center_of_pressure_body_m", s.drag.center_of_pressure_B_m, AnyFinite);
  v.Vec("wind.constant_ned_mps", s.wind_constant_ned_mps, AnyFinite);
  v.Gusts("wind.gusts", s.wind_gusts);
  v.Bool("wind.dryden.enabled", s.dryden_enabled);
  v.Num("wind.dryden.altitude_m", s.dryden.altitude_m, Positive);
  v.Num("wind.dryden.wind_speed_20ft_mps", s.dryden.wind_speed_20ft_mps, NonNegative);
  v.Num("wind.dryden.airspeed_mps", s.dryden.airspeed_mps, NonNegative);
}

template <class V>
void VisitImu(Scenario& s, V& v) {
  v.Num("imu.attitude_noise_std_rad", s.imu.attitude_noise_std_rad, NonNegative);
  v.Num("imu.rate_noise_std_radps", s.imu.rate_noise_std_radps, NonNegative);
  v.Vec("imu.attitude_bias_rad", s.imu.attitude_bias_rad, AnyFinite);
  v.Vec("imu.gyro_bias_radps", s.imu.gyro_bias_radps, AnyFinite);
  v.Num("imu.accel_noise_std_mps2", s.imu.accel_noise_std_mps2, NonNegative);
  v.Vec("imu.accel_bias_mps2", s.imu.accel_bias_mps2, AnyFinite);
  v.Bool("velocity_sensor.enabled", s.velocity_sensor.enabled);
  v.Num("velocity_sensor.noise_std_mps", s.velocity_sensor.noise_std_mps, NonNegative);
  v.Vec("velocity_sensor.bias_mps", s.velocity_sensor.bias_mps, AnyFinite);
  v.Num("velocity_sensor.rate_hz", s.velocity_sensor.rate_hz, NonNegative);
}

template <class V>
void VisitController(Scenario& s, V& v) {
  v.Kind("controller.type", s.controller_type, s.controller_plugin.name);
  v.Str("controller.plugin", s.controller_plugin.library, kAnyString);
  v.Params("controller.params", s.controller_plugin.params);
  v.Num("controller.square_wave.amplitude_rad", s.square_wave.amplitude_rad, NonNegative);
  v.Num("controller.square_wave.period_s", s.square_wave.period_s, Positive);
  v.Num("controller.termination_weighted_error", s.termination_weighted_error, NonNegative);
  v.Num("controller.landing.descent_rate_mps", s.landing.descent_rate_mps, Positive);
  v.Num("controller.landing.velocity_gain_per_s", s.landing.velocity_gain_per_s, Positive);
  v.Num("controller.landing.touchdown_height_m", s.landing.touchdown_height_m, Positive);
  v.Num("controller.landing.position_gain_per_s2", s.landing.position_gain_per_s2, NonNegative);
  v.Bool("controller.disturbance_feedforward.enabled", s.disturbance_ff.enabled);
  v.Num("controller.disturbance_feedforward.time_constant_s", s.disturbance_ff.time_constant_s,
        Positive);
  v.Num("controller.disturbance_feedforward.max_mps2", s.disturbance_ff.max_mps2, Positive);
  v.Bool("controller.disturbance_feedforward.during_landing", s.disturbance_ff.during_landing);
  v.Num("controller.z_star_m", s.z_star_m, Positive);
  v.Num("controller.lost_hold_s", s.lost_hold_s, NonNegative);
  LostTargetParams& l = s.lost_target;
  v.Enum("controller.lost_target.policy", l.policy);
  v.Num("controller.lost_target.hold_s", l.hold_s, NonNegative);
  v.Num("controller.lost_target.velocity_gain_per_s", l.velocity_gain_per_s, Positive);
  v.Num("controller.lost_target.max_horizontal_accel_mps2", l.max_horizontal_accel_mps2, Positive);
  v.Num("controller.lost_target.brake_speed_mps", l.brake_speed_mps, Positive);
  v.Num("controller.lost_target.search_climb_rate_mps", l.search_climb_rate_mps, NonNegative);
  v.Num("controller.lost_target.search_ceiling_m", l.search_ceiling_m, Positive);
  v.Num("controller.lost_target.backtrack_speed_mps", l.backtrack_speed_mps, NonNegative);
  v.Num("controller.lost_target.centre_speed_mps", l.centre_speed_mps, Positive);
  v.Num("controller.lost_target.handover_margin", l.handover_margin, NonNegativeOrAuto);
  v.Num("controller.lost_target.handover_confirm_s", l.handover_confirm_s, NonNegative);
  v.Num("controller.lost_target.reacquire_hold_s", l.reacquire_hold_s, NonNegative);
  v.Enum("controller.delay.mode", s.delay_mode);
  v.Num("controller.delay.fixed_s", s.fixed_delay_s, NonNegative);
  v.Num("controller.delay.loop_rate_hz", s.loop_rate_hz, Positive);
}
template <class V>
void VisitNmpc(Scenario& s, V& v) {
  NmpcParams& n = s.nmpc;
  v.Int("controller.nmpc.Np", n.Np, PositiveInt);
  v.Int("controller.nmpc.Nc", n.Nc, PositiveInt);
  v.Int("controller.nmpc.move_block_stages", n.move_block_stages, PositiveInt);
  v.Num("controller.nmpc.prediction_step_s", s.nmpc_prediction_step_s, NonNegative);
  v.Vec("controller.nmpc.q_diag", n.q_diag, NonNegative);
  v.Vec("controller.nmpc.r_diag", n.r_diag, NonNegative);
  v.Vec("controller.nmpc.x_ref", n.x_ref, AnyFinite);
  v.Bool("controller.nmpc.tilt_constraints", n.tilt_constraints);
  v.Num("controller.nmpc.roll_max_rad", n.roll_max_rad, Positive);
  v.Num("controller.nmpc.pitch_max_rad", n.pitch_max_rad, Positive);
  v.Num("controller.nmpc.yaw_rate_max_radps", n.yaw_rate_max_radps, Positive);
  v.Bool("controller.nmpc.thrust_constraints", n.thrust_constraints);
  v.Num("controller.nmpc.thrust_min_mg", s.nmpc_thrust_min_mg, Positive);
  v.Num("controller.nmpc.thrust_max_mg", s.nmpc_thrust_max_mg, Positive);
  v.Bounds("controller.nmpc.state_min", n.x_min);
  v.Bounds("controller.nmpc.state_max", n.x_max);
  v.Bounds("controller.nmpc.input_min", n.u_min);
  v.Bounds("controller.nmpc.input_max", n.u_max);
  v.Int("controller.nmpc.warm_start_shift", n.warm_start_shift, NonNegativeInt);
  v.Int("controller.nmpc.max_iter", n.max_iter, PositiveInt);
  v.Num("controller.nmpc.max_solve_time_s", n.max_solve_time_s, NonNegative);
  v.Num("controller.nmpc.tol", n.tol, Positive);
  v.Bool("controller.nmpc.visibility.enabled", n.visibility.enabled);
  v.Num("controller.nmpc.visibility.margin", n.visibility.margin, NonNegative);
  v.Num("controller.nmpc.visibility.softness", n.visibility.softness, Positive);
  v.Bool("controller.nmpc.visibility.relax_to_measured", n.visibility.relax_to_measured);
  v.Bool("controller.nmpc.visibility.terminal_level_view", n.visibility.terminal_level_view);
  v.Num("controller.nmpc.visibility.terminal_margin", n.visibility.terminal_margin, AnyFinite);
  v.Num("controller.nmpc.visibility.penalty", n.visibility.penalty, Positive);
  v.Num("controller.nmpc.visibility.penalty_sq", n.visibility.penalty_sq, NonNegative);
  v.Num("controller.nmpc.visibility.terminal_penalty_scale", n.visibility.terminal_penalty_scale,
        Positive);
  v.Num("controller.nmpc.visibility.tilt_overshoot", n.visibility.tilt_overshoot, NonNegative);
  v.Num("controller.nmpc.visibility.tilt_overshoot_s", n.visibility.tilt_overshoot_s, NonNegative);
  v.Bool("controller.nmpc.disturbance.enabled", n.disturbance.enabled);
  v.Num("controller.nmpc.disturbance.time_constant_s", n.disturbance.time_constant_s, Positive);
  v.Num("controller.nmpc.disturbance.max_mps2", n.disturbance.max_mps2, Positive);
}
template <class V>
void VisitEmpc(Scenario& s, V& v) {
  empc::EmpcSettings& e = s.empc;
  v.Num("controller.empc.prediction_step_s", e.T_s, Positive);
  v.Int("controller.empc.horizon_steps", e.N, PositiveInt);
  v.Vec("controller.empc.q_diag", e.q_diag, NonNegative);
  v.Vec("controller.empc.r_diag", e.r_diag, Positive);
  v.Vec("controller.empc.state_min", e.x_min, AnyFinite);
  v.Vec("controller.empc.state_max", e.x_max, AnyFinite);
  v.Vec("controller.empc.input_min", e.u_min, AnyFinite);
  v.Vec("controller.empc.input_max", e.u_max, AnyFinite);
  v.Bool("controller.empc.penalize_terminal_state", e.penalize_terminal_state);
  v.Enum("controller.empc.form", s.empc_form);
  v.Str("controller.empc.file", s.empc_file, kAnyString);
  v.Bool("controller.empc.build_if_missing", s.empc_build_if_missing);
  v.Num("controller.empc.yaw_gain", s.empc_loop.yaw_gain, Positive);
  empc::YawSwitchParams& w = s.empc_loop.switching;
  v.Enum("controller.empc.switch_rule", w.rule);
  v.Num("controller.empc.switch_filter_time_constant_s", w.filter_time_constant_s, NonNegative);
  v.Num("controller.empc.switch_to_yaw_below", w.switch_to_yaw_below, Positive);
  v.Num("controller.empc.switch_back_above", w.switch_back_above, Positive);
  v.Num("controller.empc.yaw_tolerance_rad", w.yaw_tolerance_rad, Positive);
  v.Num("controller.empc.yaw_retrigger_rad", w.yaw_retrigger_rad, Positive);
}
template <class V>
void VisitFovAdjustment(Scenario& s, V& v) {
  v.Bool("controller.fov_adjustment.enabled", s.fov_adjustment);
  v.Num("controller.fov_adjustment.p", s.fov.p, Positive);
  v.Num("controller.fov_adjustment.q", s.fov.q, Positive);
  v.Num("controller.fov_adjustment.boundary", s.fov.boundary, NonNegative);
  v.Num("controller.fov_adjustment.roll_max_initial_rad", s.fov.roll_max_initial_rad, Positive);
  v.Num("controller.fov_adjustment.pitch_max_initial_rad", s.fov.pitch_max_initial_rad, Positive);
  v.Num("controller.fov_adjustment.max_scaling_factor", s.fov.max_scaling_factor, Positive);
  v.Bool("controller.fov_adjustment.average_with_previous", s.fov.average_with_previous);
}
template <class V>
void VisitInnerLoop(Scenario& s, V& v) {
  v.Vec("inner_loop.kp", s.inner_loop.kp, Positive);
  v.Vec("inner_loop.kd", s.inner_loop.kd, Positive);
  v.Bool("inner_loop.feedforward", s.inner_loop.use_feedforward);
}

template <class V>
void VisitFaults(Scenario& s, V& v) {
  v.Enum("faults.camera.mode", s.camera_fault.mode);
  v.Num("faults.camera.start_s", s.camera_fault.window.start_s, NonNegative);
  v.Num("faults.camera.duration_s", s.camera_fault.window.duration_s, NonNegative);
  v.Enum("faults.imu.mode", s.imu_fault.mode);
  v.Num("faults.imu.start_s", s.imu_fault.window.start_s, NonNegative);
  v.Num("faults.imu.duration_s", s.imu_fault.window.duration_s, NonNegative);
  v.Enum("faults.inject_nan.stage", s.inject_nan.stage);
  v.Num("faults.inject_nan.at_s", s.inject_nan.at_s, NonNegative);
}

template <class V>
void VisitSafety(Scenario& s, V& v) {
  SafetyParams& p = s.safety;
  v.Enum("safety.on_crash", p.on_crash);
  v.Num("safety.altitude_floor_m", p.altitude_floor_m, NonNegative);
  v.Num("safety.flyaway_distance_m", p.flyaway_distance_m, NonNegative);
  v.Num("safety.altitude_ceiling_m", p.altitude_ceiling_m, NonNegative);
  v.Num("safety.touchdown_max_normal_speed_mps", p.touchdown_max_normal_speed_mps, Positive);
  v.Num("safety.touchdown_max_tangential_speed_mps", p.touchdown_max_tangential_speed_mps,
        Positive);
  v.Num("safety.touchdown_max_tilt_rad", p.touchdown_max_tilt_rad, Positive);
  v.Num("safety.touchdown_max_lateral_error_m", p.touchdown_max_lateral_error_m, NonNegative);
}

template <class V>
void VisitOutputs(Scenario& s, V& v) {
  v.Int("output.frames_every", s.frames_every, PositiveInt);
  v.Num("metrics.convergence_tolerance", s.convergence_tolerance, Positive);
  v.Num("metrics.success_radius_m", s.success_radius_m, Positive);
  v.Num("metrics.success_yaw_rad", s.success_yaw_rad, Positive);
  v.Num("metrics.settle_window_s", s.settle_window_s, Positive);
  v.Num("metrics.wrong_point_px", s.wrong_point_px, Positive);
  v.Num("metrics.small_disc_radius_px", s.small_disc_radius_px, Positive);
}

/// Every key, in the order of the resolved YAML.
template <class V>
void VisitScenario(Scenario& s, V& v) {
  VisitRun(s, v);
  VisitRates(s, v);
  VisitVehicle(s, v);
  VisitInitialState(s, v);
  VisitTarget(s, v);
  VisitCamera(s, v);
  VisitPerception(s, v);
  VisitObserver(s, v);
  VisitAir(s, v);
  VisitImu(s, v);
  VisitController(s, v);
  VisitNmpc(s, v);
  VisitEmpc(s, v);
  VisitFovAdjustment(s, v);
  VisitInnerLoop(s, v);
  VisitFaults(s, v);
  VisitSafety(s, v);
  VisitOutputs(s, v);
}

// ---- Loading ------------------------------------------------------------------------------
std::vector<std::string> SplitPath(const std::string& path) {
  std::vector<std::string> parts;
  std::stringstream ss(path);
  for (std::string p; std::getline(ss, p, '.');) parts.push_back(p);
  return parts;
}

/// Keys of earlier versions whose value no longer means the same: setting one is an error that
/// says what replaced it (a silent reinterpretation would change a user's flight).
struct RenamedKey {
  const char* old_key;
  const char* new_key;
  const char* hint;
};
constexpr const char* kPxToNormalised =
    "image lengths are in normalised image units, pixels / fx (fx = camera.focal_length_m / "
    "camera.pixel_size_m), so that they mean the same at any resolution (scenarios/README.md)";
constexpr const char* kPerPxToNormalised =
    "the slack is in normalised image units (pixels / fx): the cost per unit is the old value x "
    "fx (per px) or x fx^2 (per px^2) (scenarios/README.md)";
const std::vector<RenamedKey> kRenamedKeys = {
    {"controller.nmpc.visibility.margin_px", "controller.nmpc.visibility.margin", kPxToNormalised},
    {"controller.nmpc.visibility.softness_px", "controller.nmpc.visibility.softness",
     kPxToNormalised},
    {"controller.nmpc.visibility.terminal_margin_px", "controller.nmpc.visibility.terminal_margin",
     kPxToNormalised},
    {"controller.nmpc.visibility.penalty_px", "controller.nmpc.visibility.penalty",
     kPerPxToNormalised},
    {"controller.nmpc.visibility.penalty_sq_px2", "controller.nmpc.visibility.penalty_sq",
     kPerPxToNormalised},
    {"controller.fov_adjustment.boundary_px", "controller.fov_adjustment.boundary",
     kPxToNormalised},
};

class Loader {
 public:
  Loader(const YAML::Node& root, std::string source, std::map<std::string, std::string> set_by)
      : root_(root), source_(std::move(source)), set_by_(std::move(set_by)) {}

  /// Where the value of `path` comes from: the file and line, or the --set that gave it.
  std::string Where(const std::string& path, const YAML::Node& n) const {
    std::string where = source_;
    bool from_set = false;
    for (const auto& [key, tag] : set_by_) {  // the value came from --set key (or key.sub...)
      if (key == path || key.rfind(path + ".", 0) == 0) where = tag, from_set = true;
    }
    if (!from_set && n.Mark().line >= 0) where += ":" + std::to_string(n.Mark().line + 1);
    return where;
  }
  std::string Where(const std::string& path) { return Where(path, Find(path)); }

  [[noreturn]] void Fail(const std::string& path, const std::string& expected,
                         const YAML::Node& n) const {
    const std::string where = Where(path, n);
    std::string got;
    if (n.IsScalar())
      got = ", got '" + n.Scalar() + "'";
    else if (n.IsSequence())
      got = ", got a list";
    else if (n.IsMap())
      got = ", got a mapping";
    throw ScenarioError(where + ": key '" + path + "': expected " + expected + got);
  }

  void Num(const std::string& path, double& out, const CheckD& check) {
    if (YAML::Node n = Find(path)) out = ToDouble(path, n, check);
  }
  void Int(const std::string& path, int& out, const CheckD& check) {
    if (YAML::Node n = Find(path)) {
      const double d = ToDouble(path, n, check, "an integer");
      if (d != std::floor(d) || std::fabs(d) > 1e9) Fail(path, "an integer", n);
      out = static_cast<int>(d);
    }
  }
  void U64(const std::string& path, std::uint64_t& out) {
    if (YAML::Node n = Find(path)) {
      std::uint64_t v = 0;
      if (!n.IsScalar() || !YAML::convert<std::uint64_t>::decode(n, v) || n.Scalar()[0] == '-') {
        Fail(path, "a non-negative integer", n);
      }
      out = v;
    }
  }
  void Bool(const std::string& path, bool& out) {
    if (YAML::Node n = Find(path)) {
      bool b = false;
      if (!n.IsScalar() || !YAML::convert<bool>::decode(n, b)) Fail(path, "true or false", n);
      out = b;
    }
  }
  void Str(const std::string& path, std::string& out, const std::vector<std::string>& allowed) {
    if (YAML::Node n = Find(path)) {
      if (!n.IsScalar()) Fail(path, "a string", n);
      if (!allowed.empty()) {
        bool ok = false;
        std::string list;
        for (const auto& a : allowed) {
          ok = ok || a == n.Scalar();
          list += (list.empty() ? "" : ", ") + a;
        }
        if (!ok) Fail(path, "one of: " + list, n);
      }
      out = n.Scalar();
    }
  }
  template <class E>
  void Enum(const std::string& path, E& out) {
    if (YAML::Node n = Find(path)) {
      if (!n.IsScalar()) Fail(path, "a string", n);
      std::string list;
      for (const EnumName<E>& e : Names(out)) {
        if (n.Scalar() == e.name) {
          out = e.value;
          return;
        }
        list += (list.empty() ? "" : ", ") + std::string(e.name);
      }
      Fail(path, "one of: " + list, n);
    }
  }
  /// A built-in name of E, or any other name: a plug-in (E::kPlugin; ValidatePlugins checks it
  /// against the registry once the plug-in libraries are loaded).
  template <class E>
  void Kind(const std::string& path, E& out, std::string& plugin) {
    if (YAML::Node n = Find(path)) {
      if (!n.IsScalar() || n.Scalar().empty()) Fail(path, "a name", n);
      plugin.clear();
      for (const EnumName<E>& e : Names(out)) {
        if (n.Scalar() == e.name) {
          out = e.value;
          return;
        }
      }
      out = E::kPlugin;
      plugin = n.Scalar();
    }
  }
  /// A plug-in's block: names to numbers, lists of numbers or texts (one level).
  void Params(const std::string& path, std::map<std::string, plugin::ParamValue>& out) {
    if (YAML::Node n = Find(path)) {
      const char* what = "a number, a list of numbers or a text";
      if (!n.IsMap()) Fail(path, "a mapping of parameter names to values", n);
      out.clear();
      for (const auto& kv : n) {
        const std::string k = KeyName(kv.first, path);
        const std::string kp = path + "." + k;
        plugin::ParamValue v;
        double d = 0;
        if (kv.second.IsScalar() && YAML::convert<double>::decode(kv.second, d)) {
          v.number = ToDouble(kp, kv.second, AnyFinite, "a finite number");
        } else if (kv.second.IsScalar()) {
          v.kind = plugin::ParamValue::Kind::kText;
          v.text = kv.second.Scalar();
        } else if (kv.second.IsSequence()) {
          v.kind = plugin::ParamValue::Kind::kNumbers;
          for (const YAML::Node& x : kv.second) {
            v.numbers.push_back(ToDouble(kp, x, AnyFinite, "a list of finite numbers"));
          }
        } else {
          Fail(kp, what, kv.second);
        }
        out[k] = v;
      }
    }
  }
  template <int N>
  void Vec(const std::string& path, Eigen::Matrix<double, N, 1>& out, const CheckD& check) {
    if (YAML::Node n = Find(path)) {
      const std::string what = "a list of " + std::to_string(N) + " numbers";
      if (!n.IsSequence() || n.size() != N) Fail(path, what, n);
      for (int i = 0; i < N; ++i) out[i] = ToDouble(path, n[i], check, what.c_str());
    }
  }
  void Pair(const std::string& path, double& a, double& b, const CheckD& check) {
    Vec2 v(a, b);
    Vec(path, v, check);
    a = v.x();
    b = v.y();
  }
  template <int N>
  void Bounds(const std::string& path, Eigen::Matrix<double, N, 1>& out) {
    if (YAML::Node n = Find(path)) {
      const std::string what = "a list of " + std::to_string(N) + " numbers (.inf / -.inf = none)";
      if (!n.IsSequence() || n.size() != N) Fail(path, what, n);
      for (int i = 0; i < N; ++i) {
        double v = 0;
        if (!n[i].IsScalar() || !YAML::convert<double>::decode(n[i], v) || std::isnan(v)) {
          Fail(path, what, n[i]);
        }
        out[i] = v;
      }
    }
  }
  void Gusts(const std::string& path, std::vector<GustParams>& out) {
    if (YAML::Node n = Find(path)) {
      const char* what =
          "a list of gusts {amplitude_mps, direction_ned, start_s, duration_s | length_m, hold_s}";
      if (!n.IsSequence()) Fail(path, what, n);
      out.clear();
      for (size_t i = 0; i < n.size(); ++i) {
        const std::string item = path + "[" + std::to_string(i) + "]";
        if (!n[i].IsMap()) Fail(item, what, n[i]);
        GustParams g;
        for (const auto& kv : n[i]) {
          const std::string k = KeyName(kv.first, item);
          const std::string kp = item + "." + k;
          if (k == "amplitude_mps")
            g.amplitude_mps = ToDouble(kp, kv.second, NonNegative);
          else if (k == "start_s")
            g.start_s = ToDouble(kp, kv.second, NonNegative);
          else if (k == "duration_s")
            g.duration_s = ToDouble(kp, kv.second, Positive);
          else if (k == "length_m")
            g.length_m = ToDouble(kp, kv.second, Positive);
          else if (k == "hold_s")
            g.hold_s = ToDouble(kp, kv.second, NonNegative);
          else if (k == "direction_ned") {
            if (!kv.second.IsSequence() || kv.second.size() != 3)
              Fail(kp, "a list of 3 numbers", kv.second);
            for (int a = 0; a < 3; ++a) g.direction_N[a] = ToDouble(kp, kv.second[a], AnyFinite);
            if (g.direction_N.norm() < 1e-9) Fail(kp, "a non-zero direction", kv.second);
          } else {
            throw ScenarioError(source_ + ": unknown key '" + kp + "'");
          }
        }
        out.push_back(g);
      }
    }
  }
  void Bursts(const std::string& path, std::vector<DropBurst>& out) {
    if (YAML::Node n = Find(path)) {
      const char* what = "a list of {start_s, duration_s}";
      if (!n.IsSequence()) Fail(path, what, n);
      out.clear();
      for (size_t i = 0; i < n.size(); ++i) {
        const std::string item = path + "[" + std::to_string(i) + "]";
        if (!n[i].IsMap()) Fail(item, what, n[i]);
        DropBurst b;
        for (const auto& kv : n[i]) {
          const std::string k = KeyName(kv.first, item);
          if (k == "start_s")
            b.start_s = ToDouble(item + ".start_s", kv.second, NonNegative);
          else if (k == "duration_s")
            b.duration_s = ToDouble(item + ".duration_s", kv.second, NonNegative);
          else
            throw ScenarioError(source_ + ": unknown key '" + item + "." + k + "'");
        }
        out.push_back(b);
      }
    }
  }
  template <size_t K>
  void Rows(const std::string& path, std::vector<std::array<double, K>>& out, const char* what) {
    if (YAML::Node n = Find(path)) {
      if (!n.IsSequence()) Fail(path, what, n);
      out.assign(n.size(), {});
      for (size_t k = 0; k < n.size(); ++k) {
        if (!n[k].IsSequence() || n[k].size() != K) Fail(path, what, n[k]);
        for (size_t i = 0; i < K; ++i) out[k][i] = ToDouble(path, n[k][i], AnyFinite, what);
      }
    }
  }
  void Points(const std::string& path, std::array<Vec2, kNumTargetPoints>& out) {
    if (YAML::Node n = Find(path)) {
      const char* what = "a list of 4 [x, y] pairs (m)";
      if (!n.IsSequence() || n.size() != kNumTargetPoints) Fail(path, what, n);
      for (int k = 0; k < kNumTargetPoints; ++k) {
        if (!n[k].IsSequence() || n[k].size() != 2) Fail(path, what, n[k]);
        for (int i = 0; i < 2; ++i) out[k][i] = ToDouble(path, n[k][i], AnyFinite, what);
      }
    }
  }

  /// A mapping key as a name; a list or mapping used as a key (`{[1, 2]: 3}`) is rejected here
  /// (YAML::Node::as<std::string> would throw a YAML exception instead of a ScenarioError).
  std::string KeyName(const YAML::Node& key, const std::string& where) const {
    if (!key.IsScalar() && !key.IsNull()) Fail(where, "plain key names", key);
    return key.as<std::string>();
  }

  /// A key of an earlier version that is set: an error naming its replacement.
  void RejectRenamed(const std::vector<RenamedKey>& renamed) {
    for (const RenamedKey& r : renamed) {
      if (YAML::Node n = Find(r.old_key)) {
        throw ScenarioError(Where(r.old_key, n) + ": key '" + r.old_key + "' was replaced by '" +
                            r.new_key + "': " + r.hint);
      }
    }
  }

  /// Every leaf of the document must be a known key; `blocks` (plug-in params) are read whole.
  void RejectUnknown(const std::set<std::string>& known, const std::set<std::string>& blocks) {
    blocks_ = blocks;
    Walk(root_, "", known);
  }

 private:
  YAML::Node Find(const std::string& path) {
    YAML::Node cur = root_;
    for (const std::string& part : SplitPath(path)) {
      if (!cur.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
      YAML::Node next = cur[part];
      if (!next) return next;
      cur.reset(next);
    }
    return cur;
  }

  double ToDouble(const std::string& path, const YAML::Node& n, const CheckD& check,
                  const char* what = "a number") const {
    double v = 0;
    if (!n.IsScalar() || !YAML::convert<double>::decode(n, v) || !std::isfinite(v)) {
      Fail(path, what, n);
    }
    if (const char* expected = check(v)) Fail(path, expected, n);
    return v;
  }

  void Walk(const YAML::Node& n, const std::string& prefix,
            const std::set<std::string>& known) const {
    if (blocks_.count(prefix)) return;
    if (!n.IsMap()) {
      if (!prefix.empty() && !known.count(prefix)) {
        std::string where = set_by_.count(prefix) ? set_by_.at(prefix) : source_;
        throw ScenarioError(where + ": unknown key '" + prefix +
                            "' (see scenarios/README.md for the keys)");
      }
      return;
    }
    if (!prefix.empty() && known.count(prefix)) {
      Loader(root_, source_, set_by_).Fail(prefix, "a value, not a mapping", n);
    }
    for (const auto& kv : n) {
      const std::string key = KeyName(kv.first, prefix.empty() ? "<top level>" : prefix);
      Walk(kv.second, prefix.empty() ? key : prefix + "." + key, known);
    }
  }

  YAML::Node root_;
  std::string source_;
  std::map<std::string, std::string> set_by_;
  std::set<std::string> blocks_;
};

/// Collects the key names (for the unknown-key check).
struct KeyCollector {
  std::set<std::string> keys;
  std::set<std::string> blocks;  ///< keys whose value is a mapping read as a whole
  template <class... A>
  void Kind(const std::string& p, A&&...) {
    keys.insert(p);
  }
  template <class... A>
  void Params(const std::string& p, A&&...) {
    keys.insert(p);
    blocks.insert(p);
  }
  template <class... A>
  void Num(const std::string& p, A&&...) {
    keys.insert(p);
  }
  template <class... A>
  void Int(const std::string& p, A&&...) {
    keys.insert(p);
  }
  template <class... A>
  void U64(const std::string& p, A&&...) {
    keys.insert(p);
  }
  template <class... A>
  void Bool(const std::string& p, A&&...) {
    keys.insert(p);
  }
  template <class... A>
  void Str(const std::string& p, A&&...) {
    keys.insert(p);
  }
  template <class... A>
  void Vec(const std::string& p, A&&...) {
    keys.insert(p);
  }
  template <class... A>
  void Enum(const std::string& p, A&&...) {
    keys.insert(p);
  }
  template <class... A>
  void Pair(const std::string& p, A&&...) {
    keys.insert(p);
  }
  template <class... A>
  void Points(const std::string& p, A&&...) {
    keys.insert(p);
  }
  template <class... A>
  void Rows(const std::string& p, A&&...) {
    keys.insert(p);
  }
  template <class... A>
  void Bounds(const std::string& p, A&&...) {
    keys.insert(p);
  }
  template <class... A>
  void Gusts(const std::string& p, A&&...) {
    keys.insert(p);
  }
  template <class... A>
  void Bursts(const std::string& p, A&&...) {
    keys.insert(p);
  }
};

/// Collects `key: value` leaves into one tree that mirrors the dotted paths (a section is
/// opened once, where its first key is visited, whatever order the keys come in), then writes
/// it: every key once, so the output is valid YAML.
struct YamlWriter {
  struct Node {
    std::string name;
    std::string value;  ///< a leaf's YAML text; empty for a section
    std::vector<Node> children;
  };
  Node root;

  void Key(const std::string& path, const std::string& value) {
    const std::vector<std::string> parts = SplitPath(path);
    Node* n = &root;
    for (size_t i = 0; i + 1 < parts.size(); ++i) {
      auto it = std::find_if(n->children.begin(), n->children.end(),
                             [&](const Node& c) { return c.name == parts[i] && c.value.empty(); });
      if (it == n->children.end()) {
        n->children.push_back({parts[i], "", {}});
        it = std::prev(n->children.end());
      }
      n = &*it;
    }
    for (const Node& c : n->children) {
      if (c.name == parts.back()) throw std::logic_error("scenario key written twice: " + path);
    }
    n->children.push_back({parts.back(), value, {}});
  }
  void Write(const Node& n, int depth, std::ostream& out) const {
    for (const Node& c : n.children) {
      out << std::string(2 * depth, ' ') << c.name << ":";
      if (c.value.empty()) {
        out << "\n";
        Write(c, depth + 1, out);
      } else {
        out << " " << c.value << "\n";
      }
    }
  }
  void Num(const std::string& p, double& v, const CheckD&) {
    if (!std::isnan(v)) Key(p, FormatDouble(v));  // NaN = unset (scene.sun.*): left out
  }
  void Int(const std::string& p, int& v, const CheckD&) { Key(p, std::to_string(v)); }
  void U64(const std::string& p, std::uint64_t& v) { Key(p, std::to_string(v)); }
  void Bool(const std::string& p, bool& v) { Key(p, v ? "true" : "false"); }
  void Str(const std::string& p, std::string& v, const std::vector<std::string>&) {
    YAML::Emitter e;
    e << v;
    Key(p, e.c_str()[0] ? e.c_str() : "\"\"");
  }
  template <class E>
  void Enum(const std::string& p, E& v) {
    std::string name = NameOf(v);
    Str(p, name, {});
  }
  template <class E>
  void Kind(const std::string& p, E& v, std::string& plugin) {
    std::string name = v == E::kPlugin ? plugin : NameOf(v);
    Str(p, name, {});
  }
  void Params(const std::string& p, std::map<std::string, plugin::ParamValue>& params) {
    std::string s = "{";
    for (const auto& [k, v] : params) {
      s += (s.size() > 1 ? ", " : "") + k + ": ";
      if (v.kind == plugin::ParamValue::Kind::kNumber) {
        s += FormatDouble(v.number);
      } else if (v.kind == plugin::ParamValue::Kind::kNumbers) {
        s += "[";
        for (size_t i = 0; i < v.numbers.size(); ++i)
          s += (i ? ", " : "") + FormatDouble(v.numbers[i]);
        s += "]";
      } else {
        YAML::Emitter e;
        e << YAML::DoubleQuoted << v.text;
        s += e.c_str();
      }
    }
    Key(p, s + "}");
  }
  template <int N>
  void Vec(const std::string& p, Eigen::Matrix<double, N, 1>& v, const CheckD&) {
    std::string s = "[";
    for (int i = 0; i < N; ++i) s += (i ? ", " : "") + FormatDouble(v[i]);
    Key(p, s + "]");
  }
  template <int N>
  void Bounds(const std::string& p, Eigen::Matrix<double, N, 1>& v) {
    Vec(p, v, AnyFinite);
  }
  void Pair(const std::string& p, double& a, double& b, const CheckD& check) {
    Vec2 v(a, b);
    Vec(p, v, check);
  }
  void Gusts(const std::string& p, std::vector<GustParams>& gusts) {
    std::string s = "[";
    for (size_t i = 0; i < gusts.size(); ++i) {
      const GustParams& g = gusts[i];
      s += std::string(i ? ", " : "") + "{amplitude_mps: " + FormatDouble(g.amplitude_mps) +
           ", direction_ned: [" + FormatDouble(g.direction_N.x()) + ", " +
           FormatDouble(g.direction_N.y()) + ", " + FormatDouble(g.direction_N.z()) +
           "], start_s: " + FormatDouble(g.start_s) +
           ", duration_s: " + FormatDouble(g.duration_s) +
           // length_m = 0 means "use duration_s" and is not a valid value to load: omit it.
           (g.length_m > 0 ? ", length_m: " + FormatDouble(g.length_m) : std::string()) +
           ", hold_s: " + FormatDouble(g.hold_s) + "}";
    }
    Key(p, s + "]");
  }
  void Bursts(const std::string& p, std::vector<DropBurst>& bursts) {
    std::string s = "[";
    for (size_t i = 0; i < bursts.size(); ++i) {
      s += std::string(i ? ", " : "") + "{start_s: " + FormatDouble(bursts[i].start_s) +
           ", duration_s: " + FormatDouble(bursts[i].duration_s) + "}";
    }
    Key(p, s + "]");
  }
  template <size_t K>
  void Rows(const std::string& p, std::vector<std::array<double, K>>& rows, const char*) {
    std::string s = "[";
    for (size_t k = 0; k < rows.size(); ++k) {
      s += std::string(k ? ", " : "") + "[";
      for (size_t i = 0; i < K; ++i) s += (i ? ", " : "") + FormatDouble(rows[k][i]);
      s += "]";
    }
    Key(p, s + "]");
  }
  void Points(const std::string& p, std::array<Vec2, kNumTargetPoints>& pts) {
    std::string s = "[";
    for (int k = 0; k < kNumTargetPoints; ++k) {
      s += std::string(k ? ", " : "") + "[" + FormatDouble(pts[k].x()) + ", " +
           FormatDouble(pts[k].y()) + "]";
    }
    Key(p, s + "]");
  }
};

bool IsMultiple(double period, double base) {
  const double r = period / base;
  return std::fabs(r - std::round(r)) < 1e-9 * std::max(1.0, r) && std::round(r) >= 1;
}

/// Throws the ScenarioError of a check that involves several keys.
[[noreturn]] void FailKey(const std::string& source, const std::string& key,
                          const std::string& msg) {
  throw ScenarioError(source + ": key '" + key + "': " + msg);
}

/// Cross-key checks: rates, vehicle, target, initial state, camera geometry.
void ValidateRatesVehicleAndStart(const Scenario& s, const std::string& source) {
  auto fail = [&](const std::string& key, const std::string& msg) { FailKey(source, key, msg); };
  if (!IsMultiple(s.inner_period_s, s.physics_dt_s)) {
    fail("rates.inner_period_s", "expected a multiple of rates.physics_dt_s (" +
                                     FormatDouble(s.physics_dt_s) + " s), got " +
                                     FormatDouble(s.inner_period_s));
  }
  if (!IsMultiple(s.outer_period_s, s.inner_period_s)) {
    fail("rates.outer_period_s", "expected a multiple of rates.inner_period_s (" +
                                     FormatDouble(s.inner_period_s) + " s), got " +
                                     FormatDouble(s.outer_period_s));
  }
  if (s.duration_s < s.outer_period_s) {
    fail("duration_s",
         "expected at least one outer period (" + FormatDouble(s.outer_period_s) + " s)");
  }
  if (!(s.rotor_thrust_max_N > s.rotor_thrust_min_N)) {
    fail("vehicle.rotor_thrust_max_N", "expected > vehicle.rotor_thrust_min_N");
  }
  if (4 * s.rotor_thrust_max_N <= s.mass_kg * s.gravity_mps2) {
    fail("vehicle.rotor_thrust_max_N", "expected 4 x max thrust > m g (the vehicle cannot hover)");
  }
  for (int k = 0; k < kNumTargetPoints; ++k) {
    const TargetGeometry& t = s.target;
    const Vec2& c = t.disc_centres_N[k];
    if (std::fabs(c.x()) + t.disc_radius_m > 0.5 * t.board_length_m ||
        std::fabs(c.y()) + t.disc_radius_m > 0.5 * t.board_width_m) {
      fail("target.disc_centres_ned", "expected every disc (radius " +
                                          FormatDouble(t.disc_radius_m) +
                                          " m) inside the board (target.board_size_m)");
    }
  }
  if (!(s.initial_position_ned.z() < 0)) {
    fail("initial.position_ned", "expected the vehicle above the ground (z_N < 0, NED)");
  }
  if (std::fabs(s.initial_euler_rpy.y()) >= 0.5 * M_PI - 1e-3) {
    fail("initial.euler_rpy", "expected |pitch| < pi/2 (ZYX Euler singularity)");
  }
  if (s.camera.fovy_rad() >= M_PI - 1e-6) {
    fail("camera.focal_length_m", "expected a field of view below 180 degrees");
  }
}

/// "expected a normalised image length <relation> half the shorter image side, ..., got ".
std::string ImageLengthExpected(const CameraIntrinsics& K, const char* relation) {
  return std::string("expected a normalised image length (pixels / fx) ") + relation +
         " half the shorter image side, 0.5 min(camera.width, camera.height) / fx = " +
         FormatDouble(0.5 * std::min(K.width_px, K.height_px)) + " / " + FormatDouble(K.fx_px()) +
         " = " + FormatDouble(ImageHalfSideNormalised(K)) + ", got ";
}

/// Image lengths the image cannot hold: a margin of half the image side or more leaves no
/// image; a boundary of the adjustment law beyond the border is never reached.
void ValidateImageLengths(const Scenario& s, const std::string& source) {
  auto fail = [&](const std::string& key, const std::string& msg) { FailKey(source, key, msg); };
  const double half = ImageHalfSideNormalised(s.camera);
  const NmpcParams::Visibility& vis = s.nmpc.visibility;
  if (vis.enabled && vis.margin >= half) {
    fail("controller.nmpc.visibility.margin",
         ImageLengthExpected(s.camera, "below") + FormatDouble(vis.margin));
  }
  if (vis.enabled && vis.terminal_level_view && vis.terminal_margin >= half) {
    fail("controller.nmpc.visibility.terminal_margin",
         ImageLengthExpected(s.camera, "below") + FormatDouble(vis.terminal_margin));
  }
  if (s.fov_adjustment && s.fov.boundary > half * (1 + 1e-12)) {
    fail("controller.fov_adjustment.boundary",
         ImageLengthExpected(s.camera, "at most (the border; 0 = the border)") +
             FormatDouble(s.fov.boundary));
  }
}

/// Cross-key checks: NMPC, EMPC, delay.
void ValidateControllers(const Scenario& s, const std::string& source) {
  auto fail = [&](const std::string& key, const std::string& msg) { FailKey(source, key, msg); };
  ValidateImageLengths(s, source);
  if (s.nmpc.Nc > s.nmpc.Np) fail("controller.nmpc.Nc", "expected <= controller.nmpc.Np");
  if ((s.nmpc.Nc - 1) * s.nmpc.move_block_stages >= s.nmpc.Np) {
    fail("controller.nmpc.move_block_stages",
         "expected (controller.nmpc.Nc - 1) * move_block_stages < controller.nmpc.Np (every "
         "input acts on a stage)");
  }
  if (s.nmpc.move_block_stages > 1 && s.nmpc.warm_start_shift != 0) {
    fail("controller.nmpc.move_block_stages",
         "expected controller.nmpc.warm_start_shift: 0 with move blocking (a plan shifted by "
         "one stage is not one block)");
  }
  if (s.delay_mode == DelayMode::kRate && s.loop_rate_hz * s.outer_period_s > 1.0 + 1e-9) {
    fail("controller.delay.loop_rate_hz",
         "expected at most the camera rate 1 / rates.outer_period_s");
  }
  if ((s.empc.x_min.array() >= s.empc.x_max.array()).any()) {
    fail("controller.empc.state_min", "expected state_min < state_max");
  }
  if ((s.empc.u_min.array() >= s.empc.u_max.array()).any()) {
    fail("controller.empc.input_min", "expected input_min < input_max");
  }
  if (((s.empc.x_ref.array() < s.empc.x_min.array()) ||
       (s.empc.x_ref.array() > s.empc.x_max.array()))
          .any()) {
    fail("controller.empc.state_min",
         "expected the reference (0, 0, 1, 0, 0, 0) inside the state box");
  }
  if (s.empc_loop.switching.yaw_retrigger_rad < s.empc_loop.switching.yaw_tolerance_rad) {
    fail("controller.empc.yaw_retrigger_rad", "expected >= controller.empc.yaw_tolerance_rad");
  }
  if (s.empc_loop.switching.switch_back_above <= s.empc_loop.switching.switch_to_yaw_below) {
    fail("controller.empc.switch_back_above", "expected > controller.empc.switch_to_yaw_below");
  }
  if (s.controller_type == ControllerType::kEmpc && !s.empc_file.empty() &&
      !s.empc_build_if_missing && !std::filesystem::is_regular_file(s.empc_file)) {
    fail("controller.empc.file",
         "expected an existing controller file (or build_if_missing: true), got '" + s.empc_file +
             "'");
  }
  if (!(s.nmpc_thrust_max_mg > s.nmpc_thrust_min_mg)) {
    fail("controller.nmpc.thrust_max_mg", "expected > controller.nmpc.thrust_min_mg");
  }
  if (s.nmpc.roll_max_rad >= 0.5 * M_PI || s.nmpc.pitch_max_rad >= 0.5 * M_PI) {
    fail("controller.nmpc.roll_max_rad", "expected roll and pitch bounds below pi/2");
  }
  if ((s.nmpc.x_min.array() > s.nmpc.x_max.array()).any()) {
    fail("controller.nmpc.state_min", "expected state_min <= state_max");
  }
  if ((s.nmpc.u_min.array() > s.nmpc.u_max.array()).any()) {
    fail("controller.nmpc.input_min", "expected input_min <= input_max");
  }
}

/// Cross-key checks: wind, camera effects, perception, files.
void ValidateSensorsAndFiles(const Scenario& s, const std::string& source) {
  auto fail = [&](const std::string& key, const std::string& msg) { FailKey(source, key, msg); };
  if (s.wind_configured() && !s.drag_enabled) {
    fail("drag.enabled", "expected true when a wind is configured (wind acts through drag)");
  }
  if (s.camera_effects.drop_probability > 1) {
    fail("camera.drop_probability", "expected a probability in [0, 1]");
  }
  if (s.scene_distractors > 4) fail("scene.distractors", "expected at most 4");
  if (s.scene_distractor_distance_m < -0.5 * s.target.board_width_m) {
    fail("scene.distractor_distance_m",
         "expected at least minus half the board's width (target.board_size_m): a negative "
         "distance puts the distractors on the board, their centres no further in than that");
  }
  if (s.rolling_shutter_readout_s > 0 && s.camera_effects.exposure_time_s > 0) {
    fail("camera.rolling_shutter.readout_s",
         "expected 0 with camera.blur.exposure_time_s > 0 "
         "(a rolling shutter with motion blur is not built)");
  }
  if (s.rolling_shutter_readout_s >= s.outer_period_s) {
    fail("camera.rolling_shutter.readout_s", "expected less than rates.outer_period_s");
  }
  if (s.render.shadows && s.render.shadow_method == ShadowMethod::kPlanar &&
      s.render.multisamples > 0) {
    fail("camera.shadow_method",
         "expected shadow_map with camera.multisamples > 0 (planar shadows need the "
         "single-sample frame)");
  }
  const bool light_keys = s.render.model_light_scale != 1.0 || s.render.light_change_amplitude > 0;
  if (light_keys && s.scene_preset == ScenePreset::kPlain) {
    fail(s.render.model_light_scale != 1.0 ? "scene.light.scale" : "scene.light.change_amplitude",
         "expected scene.preset lab or outdoor (the plain model has no light of its own; "
         "camera.light_scale scales its headlight)");
  }
  if (s.render.light_change_amplitude >= 1.0) {
    fail("scene.light.change_amplitude", "expected a value in [0, 1)");
  }
  for (const auto& [key, deg] :
       {std::pair<const char*, double>{"scene.sun.elevation_deg", s.render.sun_elevation_deg},
        {"scene.sun.azimuth_deg", s.render.sun_azimuth_deg}}) {
    if (!std::isnan(deg) && s.scene_preset != ScenePreset::kOutdoor) {
      fail(key, "expected scene.preset outdoor (the only preset with a sun)");
    }
  }
  if (!std::isnan(s.render.sun_elevation_deg) &&
      !(s.render.sun_elevation_deg > 0 && s.render.sun_elevation_deg <= 90)) {
    fail("scene.sun.elevation_deg", "expected an elevation in (0, 90] degrees");
  }
  if (s.scene_occluder && s.scene_preset == ScenePreset::kPlain) {
    fail("scene.occluder.enabled",
         "expected scene.preset lab or outdoor (the plain model has none)");
  }
  if (s.scene_distractors > 0 && s.scene_preset == ScenePreset::kPlain) {
    fail("scene.distractors", "expected scene.preset lab or outdoor (the plain model has none)");
  }
  if (s.camera_effects.exposure_time_s > s.outer_period_s) {
    fail("camera.blur.exposure_time_s", "expected at most the camera period rates.outer_period_s");
  }
  for (const auto& [key, px] : {std::pair<const char*, int>{"camera.width", s.camera.width_px},
                                {"camera.height", s.camera.height_px}}) {
    if (s.camera_enabled && px > kMaxRenderSidePx) {
      fail(key, "expected at most " + std::to_string(kMaxRenderSidePx) +
                    " px (the largest image OSMesa renders), got " + std::to_string(px));
    }
  }
  if (s.perception_mode == PerceptionMode::kRendered && !s.camera_enabled) {
    fail("perception.mode", "expected 'ideal' when camera.enabled is false");
  }
  // The Kalman filter rejects measurements older than its history: every frame would be.
  const double oldest_measurement_s =
      s.camera_effects.latency_frames * s.outer_period_s + 0.5 * s.camera_effects.exposure_time_s;
  if (s.observer_type == ObserverType::kEkf && s.ekf.history_s <= oldest_measurement_s) {
    fail("observer.ekf.history_s",
         "expected more than the age of a delivered measurement, camera.latency_frames x "
         "rates.outer_period_s + half the exposure = " +
             FormatDouble(oldest_measurement_s) + " s");
  }
  if (!std::filesystem::is_regular_file(s.model)) {
    fail("model", "expected an existing MJCF file, got '" + s.model + "'");
  }
  if (s.lost_target.policy == LostTargetPolicyKind::kRecover && !s.velocity_sensor.enabled) {
    fail("controller.lost_target.policy",
         "expected 'thesis' when velocity_sensor.enabled is false (the recover law brakes with "
         "the velocity sensor)");
  }
  if (s.lost_target.handover_margin >= ImageHalfSideNormalised(s.camera)) {
    fail("controller.lost_target.handover_margin",
         ImageLengthExpected(s.camera, "below") + FormatDouble(s.lost_target.handover_margin));
  }
  if (s.safety.altitude_ceiling_m > 0 &&
      s.lost_target.search_ceiling_m >= s.safety.altitude_ceiling_m) {
    fail("controller.lost_target.search_ceiling_m",
         "expected below safety.altitude_ceiling_m (" + FormatDouble(s.safety.altitude_ceiling_m) +
             " m), got " + FormatDouble(s.lost_target.search_ceiling_m));
  }
}

/// Checks that involve several keys or the file system.
/// The target motion as a whole (target/target_motion.hpp names the parameter at fault).
void ValidateTarget(const Scenario& s, const std::string& source) {
  const std::string e = s.target_motion.Invalid();
  if (!e.empty()) {
    const size_t colon = e.find(':');
    FailKey(source, "target.motion." + e.substr(0, colon),
            e.substr(colon + 2) + " (target.motion.type: " + NameOf(s.target_motion.type) + ")");
  }
}

/// "a, b, c" of an enum's scenario names.
template <class E>
std::string NameList(const EnumNames<E>& names) {
  std::string list;
  for (const EnumName<E>& n : names) list += (list.empty() ? "" : ", ") + std::string(n.name);
  return list;
}

/// Plug-ins: their libraries load, their names are registered, and their params blocks hold
/// only keys they read, with values they accept (the plug-in is built once to know).
void ValidatePlugins(const Scenario& s,
                     const std::function<std::string(const std::string&)>& where) {
  auto fail = [&](const std::string& key, const std::string& msg) {
    throw ScenarioError(where(key) + ": key '" + key + "': " + msg);
  };
  plugin::Registry& registry = plugin::Registry::Global();
  for (const char* section : {"controller", "observer"}) {
    const bool is_controller = section == std::string("controller");
    const PluginSelection& sel = is_controller ? s.controller_plugin : s.observer_plugin;
    const bool chosen = is_controller ? s.controller_type == ControllerType::kPlugin
                                      : s.observer_type == ObserverType::kPlugin;
    const std::string prefix = section;
    if (!sel.library.empty()) {
      try {
        registry.LoadLibrary(sel.library);
      } catch (const plugin::PluginError& e) {
        fail(prefix + ".plugin", e.what());
      }
    }
    if (!chosen) {
      if (!sel.params.empty()) {
        fail(prefix + ".params", "only for a plug-in (" + prefix + ".type names a built-in one)");
      }
      continue;
    }
    const std::vector<std::string> names =
        is_controller ? registry.ControllerNames() : registry.EstimatorNames();
    if (std::find(names.begin(), names.end(), sel.name) == names.end()) {
      const std::string builtin =
          is_controller ? NameList(Names(ControllerType{})) : NameList(Names(ObserverType{}));
      std::string registered;
      for (const auto& n : names) registered += (registered.empty() ? "" : ", ") + n;
      fail(prefix + ".type",
           "expected one of: " + builtin + ", or a registered plug-in (" +
               (registered.empty() ? std::string("none") : registered) + "), got '" + sel.name +
               "'" + (sel.library.empty() ? " (" + prefix + ".plugin names no library)" : ""));
    }
    try {
      if (is_controller) {
        plugin::MakeController(sel.name, ControllerContextOf(s));
      } else {
        plugin::MakeEstimator(sel.name, EstimatorContextOf(s));
      }
    } catch (const std::exception& e) {  // PluginError names the key
      throw ScenarioError(where(prefix + ".params") + ": " + e.what());
    }
  }
}

void ValidateScenario(const Scenario& s, const std::string& source) {
  ValidateTarget(s, source);
  ValidateRatesVehicleAndStart(s, source);
  ValidateControllers(s, source);
  ValidateSensorsAndFiles(s, source);
}

YAML::Node ParseYaml(const std::string& text, const std::string& what) {
  try {
    YAML::Node n = YAML::Load(text);
    return n;
  } catch (const YAML::Exception& e) {
    throw ScenarioError(what + ": invalid YAML: " + e.what());
  }
}

/// Applies `a.b.c=value` (value parsed as YAML) onto the document.
void ApplyOverride(YAML::Node& root, const std::string& assignment,
                   std::map<std::string, std::string>& set_by) {
  const std::string tag = "--set " + assignment;
  const size_t eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw ScenarioError(tag + ": expected key=value (e.g. --set camera.width=640)");
  }
  const std::string key = assignment.substr(0, eq);
  const YAML::Node value = ParseYaml(assignment.substr(eq + 1), tag);
  YAML::Node cur = root;
  const std::vector<std::string> parts = SplitPath(key);
  for (size_t i = 0; i + 1 < parts.size(); ++i) {
    if (cur[parts[i]] && !cur[parts[i]].IsMap()) {
      throw ScenarioError(tag + ": key '" + key + "': '" + parts[i] + "' is not a section");
    }
    if (!cur[parts[i]]) cur[parts[i]] = YAML::Node(YAML::NodeType::Map);
    YAML::Node next = cur[parts[i]];
    cur.reset(next);
  }
  cur[parts.back()] = value;
  set_by[key] = tag;
}

}  // namespace

// ---- Enum names (the scenario spelling) -----------------------------------------------------
plugin::ControllerContext ControllerContextOf(const Scenario& s) {
  plugin::ControllerContext c;
  c.mass_kg = s.mass_kg;
  c.gravity_mps2 = s.gravity_mps2;
  c.z_star_m = s.z_star_m;
  c.outer_period_s = s.outer_period_s;
  c.thrust_min_N = 4 * std::max(0.0, s.rotor_thrust_min_N);
  c.thrust_max_N = 4 * s.rotor_thrust_max_N;
  c.camera = s.camera;
  const TargetPointsN points = s.target.points_N();
  for (int k = 0; k < kNumTargetPoints; ++k) c.target_points_N[k] = points[k];
  c.lost_hold_s = s.lost_hold_s;
  c.params = plugin::ParamBlock("controller.params", s.controller_plugin.params);
  return c;
}

plugin::EstimatorContext EstimatorContextOf(const Scenario& s) {
  plugin::EstimatorContext c;
  c.z_star_m = s.z_star_m;
  c.gravity_mps2 = s.gravity_mps2;
  c.outer_period_s = s.outer_period_s;
  c.inner_period_s = s.inner_period_s;
  c.params = plugin::ParamBlock("observer.params", s.observer_plugin.params);
  return c;
}

std::string ControllerName(const Scenario& s) {
  return s.controller_type == ControllerType::kPlugin ? s.controller_plugin.name
                                                      : NameOf(s.controller_type);
}
std::string ObserverName(const Scenario& s) {
  return s.observer_type == ObserverType::kPlugin ? s.observer_plugin.name
                                                  : NameOf(s.observer_type);
}

const EnumNames<ScenePreset>& Names(ScenePreset) {
  static const EnumNames<ScenePreset> n{{"plain", ScenePreset::kPlain},
                                        {"lab", ScenePreset::kLab},
                                        {"outdoor", ScenePreset::kOutdoor}};
  return n;
}

const EnumNames<ShadowMethod>& Names(ShadowMethod) {
  static const EnumNames<ShadowMethod> n{{"planar", ShadowMethod::kPlanar},
                                         {"shadow_map", ShadowMethod::kShadowMap}};
  return n;
}

const EnumNames<ControllerType>& Names(ControllerType) {
  static const EnumNames<ControllerType> n{
      {"nmpc", ControllerType::kNmpc},
      {"empc", ControllerType::kEmpc},
      {"hover", ControllerType::kHover},
      {"attitude_square_wave", ControllerType::kAttitudeSquareWave}};
  return n;
}
const EnumNames<TargetMotionType>& Names(TargetMotionType) {
  static const EnumNames<TargetMotionType> n{
      {"static", TargetMotionType::kStatic},
      {"constant_velocity", TargetMotionType::kConstantVelocity},
      {"waypoints", TargetMotionType::kWaypoints},
      {"circle", TargetMotionType::kCircle},
      {"random_walk", TargetMotionType::kRandomWalk},
      {"ship_deck", TargetMotionType::kShipDeck}};
  return n;
}
const EnumNames<PerceptionMode>& Names(PerceptionMode) {
  static const EnumNames<PerceptionMode> n{{"rendered", PerceptionMode::kRendered},
                                           {"ideal", PerceptionMode::kIdeal}};
  return n;
}
const EnumNames<VelocitySource>& Names(VelocitySource) {
  static const EnumNames<VelocitySource> n{{"high_gain", VelocitySource::kHighGain},
                                           {"true", VelocitySource::kTrue}};
  return n;
}
const EnumNames<ObserverType>& Names(ObserverType) {
  static const EnumNames<ObserverType> n{
      {"high_gain", ObserverType::kHighGain},
      {"high_gain_delay_compensated", ObserverType::kHighGainDelayCompensated},
      {"ekf", ObserverType::kEkf}};
  return n;
}
const EnumNames<OffsetCompensation>& Names(OffsetCompensation) {
  static const EnumNames<OffsetCompensation> n{{"none", OffsetCompensation::kNone},
                                               {"exact", OffsetCompensation::kExact},
                                               {"approx", OffsetCompensation::kApprox}};
  return n;
}
const EnumNames<HighGainObserverParams::Init>& Names(HighGainObserverParams::Init) {
  using I = HighGainObserverParams::Init;
  static const EnumNames<I> n{{"zero", I::kZero}, {"first_measurement", I::kFirstMeasurement}};
  return n;
}
const EnumNames<DelayMode>& Names(DelayMode) {
  static const EnumNames<DelayMode> n{{"none", DelayMode::kNone},
                                      {"measured", DelayMode::kMeasured},
                                      {"fixed", DelayMode::kFixed},
                                      {"rate", DelayMode::kRate}};
  return n;
}
const EnumNames<empc::EmpcForm>& Names(empc::EmpcForm) {
  static const EnumNames<empc::EmpcForm> n{{"separated", empc::EmpcForm::kSeparated},
                                           {"joint", empc::EmpcForm::kJoint}};
  return n;
}
const EnumNames<CameraFaultMode>& Names(CameraFaultMode) {
  static const EnumNames<CameraFaultMode> n{{"none", CameraFaultMode::kNone},
                                            {"black", CameraFaultMode::kBlack},
                                            {"saturated", CameraFaultMode::kSaturated},
                                            {"garbage", CameraFaultMode::kGarbage}};
  return n;
}
const EnumNames<ImuFaultMode>& Names(ImuFaultMode) {
  static const EnumNames<ImuFaultMode> n{
      {"none", ImuFaultMode::kNone}, {"nan", ImuFaultMode::kNan}, {"stale", ImuFaultMode::kStale}};
  return n;
}
const EnumNames<NanInjectionStage>& Names(NanInjectionStage) {
  using S = NanInjectionStage;
  static const EnumNames<S> n{{"none", S::kNone},         {"state", S::kState},
                              {"features", S::kFeatures}, {"estimate", S::kEstimate},
                              {"command", S::kCommand},   {"setpoint", S::kSetpoint},
                              {"rotors", S::kRotors}};
  return n;
}

const EnumNames<OnCrash>& Names(OnCrash) {
  static const EnumNames<OnCrash> n{{"stop", OnCrash::kStop}, {"continue", OnCrash::kContinue}};
  return n;
}
const EnumNames<empc::YawSwitchRule>& Names(empc::YawSwitchRule) {
  static const EnumNames<empc::YawSwitchRule> n{
      {"position", empc::YawSwitchRule::kPosition},
      {"weighted_state", empc::YawSwitchRule::kWeightedState}};
  return n;
}
const EnumNames<LostTargetPolicyKind>& Names(LostTargetPolicyKind) {
  static const EnumNames<LostTargetPolicyKind> n{{"recover", LostTargetPolicyKind::kRecover},
                                                 {"thesis", LostTargetPolicyKind::kThesis}};
  return n;
}

std::string DefaultModelPath() { return PlantParams{}.model_path; }

Scenario ParseScenario(const std::string& yaml_text, const std::string& source,
                       const std::vector<std::string>& overrides, const std::string& base_dir) {
  YAML::Node root = ParseYaml(yaml_text, source);
  if (root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
  if (!root.IsMap())
    throw ScenarioError(source + ": expected a mapping of scenario keys at the top");
  std::map<std::string, std::string> set_by;
  for (const std::string& o : overrides) ApplyOverride(root, o, set_by);

  Scenario s;
  s.ekf.accel_noise_std_mps2 = kNaN;  // unless set: derived from the IMU keys below
  Loader loader(root, source, set_by);
  KeyCollector keys;
  VisitScenario(s, keys);
  loader.RejectRenamed(kRenamedKeys);
  loader.RejectUnknown(keys.keys, keys.blocks);
  VisitScenario(s, loader);

  // Relative model paths are relative to the scenario file's folder; empty = the default model,
  // or the scene preset's, which includes it (models/scene_<preset>.xml).
  if (s.scene_preset != ScenePreset::kPlain) {
    if (!s.model.empty()) {
      FailKey(loader.Where("scene.preset"), "scene.preset",
              "a scene preset needs the default model (model: names '" + s.model + "')");
    }
    s.model = (std::filesystem::path(DefaultModelPath()).parent_path() /
               (std::string("scene_") + NameOf(s.scene_preset) + ".xml"))
                  .string();
    s.render.draw_airframe = true;  // the vehicle casts its shadow
  }
  if (s.model.empty()) {
    s.model = DefaultModelPath();
  } else if (std::filesystem::path(s.model).is_relative()) {
    s.model =
        (std::filesystem::path(base_dir.empty() ? "." : base_dir) / s.model).lexically_normal();
  }
  for (std::string* file :
       {&s.empc_file, &s.controller_plugin.library, &s.observer_plugin.library}) {
    if (!file->empty() && std::filesystem::path(*file).is_relative()) {
      *file = (std::filesystem::path(base_dir.empty() ? "." : base_dir) / *file).lexically_normal();
    }
  }
  // Values that several modules' params share are declared once and copied in here.
  s.empc.z_star_m = s.z_star_m;
  s.empc_loop.lost_hold_s = s.lost_hold_s;
  s.observer.z_star_m = s.z_star_m;
  s.ekf.z_star_m = s.z_star_m;
  s.ekf.gravity_mps2 = s.gravity_mps2;
  s.ekf.gap_reset_s = s.observer.gap_reset_s;
  // The accelerometer's per-sample noise and the attitude noise that rotates f_B (g σ_η per
  // axis), both white at the inner rate, as a density, plus 0.2 m/s²/√Hz for what the model
  // leaves out (the ZOH of the IMU over the inner step, vibration).
  if (std::isnan(s.ekf.accel_noise_std_mps2)) {
    const double white =
        std::hypot(s.imu.accel_noise_std_mps2, s.gravity_mps2 * s.imu.attitude_noise_std_rad);
    s.ekf.accel_noise_std_mps2 = std::sqrt(white * white * s.inner_period_s + 0.04);
  }
  s.imu.gravity_mps2 = s.gravity_mps2;
  s.safety.target_centre_N = s.target.centroid_N();
  s.target_motion.dt_s = s.physics_dt_s;
  s.target_motion.seed = MixSeed(s.seed, 0x74617267ULL);  // "targ"
  s.inner_loop.inertia_B = s.inertia_diag_kgm2.asDiagonal();
  ValidatePlugins(s, [&](const std::string& key) { return loader.Where(key); });
  ValidateScenario(s, source);
  return s;
}

Scenario LoadScenarioFile(const std::string& path, const std::vector<std::string>& overrides) {
  std::ifstream in(path);
  if (!in) throw ScenarioError(path + ": cannot read the scenario file");
  std::stringstream text;
  text << in.rdbuf();
  const std::string dir = std::filesystem::absolute(path).parent_path().string();
  return ParseScenario(text.str(), path, overrides, dir);
}

Scenario DefaultScenario(const std::vector<std::string>& overrides) {
  return ParseScenario("", "<default scenario>", overrides, "");
}

namespace {
/// A path as the resolved YAML spells it: relative to the folder the YAML is written for (as
/// the loader reads it back), absolute when no folder is given.
std::string PortablePath(const std::string& path, const std::string& yaml_dir) {
  if (path.empty() || yaml_dir.empty()) return path;
  const std::filesystem::path base = std::filesystem::absolute(yaml_dir).lexically_normal();
  const std::filesystem::path rel =
      std::filesystem::absolute(path).lexically_normal().lexically_relative(base);
  return rel.empty() ? path : rel.string();
}
}  // namespace

std::string ScenarioToYaml(const Scenario& s, const std::string& yaml_dir) {
  Scenario copy = s;
  // The default model is written as "" (whatever machine reads the file back finds its own);
  // other files relative to yaml_dir, so a resolved scenario is not tied to one machine.
  copy.model = std::filesystem::path(s.model).lexically_normal() ==
                           std::filesystem::path(DefaultModelPath()).lexically_normal() ||
                       s.scene_preset != ScenePreset::kPlain  // the preset names its model
                   ? std::string()
                   : PortablePath(s.model, yaml_dir);
  copy.empc_file = PortablePath(s.empc_file, yaml_dir);
  copy.controller_plugin.library = PortablePath(s.controller_plugin.library, yaml_dir);
  copy.observer_plugin.library = PortablePath(s.observer_plugin.library, yaml_dir);
  YamlWriter w;
  VisitScenario(copy, w);
  std::ostringstream out;
  out << "# Fully resolved scenario (defaults and overrides applied); re-run with\n"
         "#   build/ibvs run scenario.yaml\n";
  w.Write(w.root, 0, out);
  return out.str();
}

}  // namespace ibvs
