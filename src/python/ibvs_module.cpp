// The compiled core `ibvs._core` of the Python package `ibvs` (src/python/ibvs/): the rendered
// closed loop from Python. The package re-exports it and adds the spaces (ibvs/spaces.py) and
// the batching of VectorEnv (ibvs/vector.py); src/python/README.md is the user guide.
//
//   import ibvs
//   ibvs.run("scenarios/thesis/nmpc.yaml", "out/x", overrides=["duration_s=5"])  # = ibvs run
//   env = ibvs.Env("scenarios/thesis/nmpc.yaml", overrides=[...])
//   obs, info = env.reset(seed=3)
//   obs, reward, terminated, truncated, info = env.step([psi_rate, f1, f2, f3])
//   venv = ibvs.VectorEnv("scenarios/thesis/nmpc.yaml", 4)    # 4 loops in worker threads
//   ibvs.register_controller("my_law", factory)  # then controller.type: my_law
//   ibvs.run_sweep("scenarios/sweeps/x.yaml", "out/sweep")  # in-process batch
//
// The observation is a dict of numpy arrays (frames and units in ibvs/spaces.py); `image` is a
// read-only view of the frame the perception used (no copy; valid until the next step — np.copy
// it to keep it). Every run-level error is a Python exception whose message is the testbed's
// (the file, the key, the expectation); a bad command raises ValueError naming the field.
//
// Threads: the loops run with the GIL released (a Python controller takes it for each call).
// VectorEnv serves each env from one long-lived worker thread, so each env's OSMesa context is
// created and made current only in that thread (one context per thread, never shared; the
// renderer caches contexts per thread). Every env's stages are its own objects, so its
// trajectory does not depend on the number of envs or threads (tests/python/test_vector_env.py).
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <opencv2/core.hpp>
#include <thread>
#include <vector>

#include "batch/summary.hpp"
#include "batch/sweep.hpp"
#include "control/landing.hpp"
#include "plugin/registry.hpp"
#include "sensing/renderer.hpp"
#include "sim/closed_loop.hpp"
#include "sim/run.hpp"
#include "sim/scenario.hpp"

namespace py = pybind11;
using namespace pybind11::literals;

namespace ibvs {
namespace {

// ---- Observations -------------------------------------------------------------------------

py::array_t<double> Array(const double* data, std::vector<py::ssize_t> shape) {
  py::array_t<double> a(shape);
  std::copy(data, data + a.size(), a.mutable_data());
  return a;
}
py::array_t<double> Array(const Vec3& v) { return Array(v.data(), {3}); }

py::array_t<double> PointsArray(const std::array<Vec2, kNumTargetPoints>& pts) {
  py::array_t<double> a({kNumTargetPoints, 2});
  auto m = a.mutable_unchecked<2>();
  for (int k = 0; k < kNumTargetPoints; ++k) m(k, 0) = pts[k].x(), m(k, 1) = pts[k].y();
  return a;
}

const char* PhaseName(Supervisor::Phase p) {
  switch (p) {
    case Supervisor::Phase::kServoing:
      return "servoing";
    case Supervisor::Phase::kLanding:
      return "landing";
    case Supervisor::Phase::kLanded:
      break;
  }
  return "landed";
}

/// The camera frame as a read-only uint8 array (H, W) over the frame's own buffer, kept alive by
/// a capsule holding a reference of its cv::Mat; None without a frame.
py::object ImageView(const CameraFrame* frame) {
  if (!frame || frame->gray.empty()) return py::none();
  auto* keep = new cv::Mat(frame->gray);  // shares the buffer (reference-counted)
  py::capsule owner(keep, [](void* p) { delete static_cast<cv::Mat*>(p); });
  py::array_t<uint8_t> a({keep->rows, keep->cols},
                         {static_cast<py::ssize_t>(keep->step[0]), py::ssize_t{1}}, keep->data,
                         owner);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return std::move(a);
}

/// Everything the loop knows at a sensed instant (what a controller may use, and the truth).
py::dict Observation(const StepRecord& r, const ClosedLoop& loop) {
  py::dict o;
  o["t_s"] = r.t_s;
  o["image"] = ImageView(r.frame);
  o["image_t_s"] = r.frame ? py::object(py::float_(r.frame->measurement_time_s())) : py::none();
  std::array<Vec2, kNumTargetPoints> pts = r.points.point_px;
  if (!r.points.valid()) pts.fill(Vec2::Constant(kNaN));
  o["points_px"] = PointsArray(pts);
  o["points_status"] = ToString(r.points.status);
  const FeatureMeasurement& f = r.features_used;
  const double s[4] = {f.s.s1, f.s.s2, f.s.s3, f.s.s4};
  o["features"] = Array(s, {4});
  o["features_valid"] = f.valid;
  o["features_t_s"] = f.t_s;
  o["features_predicted"] = f.predicted;
  o["velocity_estimate_V"] = Array(r.velocity.v_V);
  py::dict imu;
  imu["euler_rpy_rad"] = Array(r.imu.euler.vec());
  imu["euler_rate_radps"] = Array(r.imu.euler_rate);
  imu["gyro_B_radps"] = Array(r.imu.w_NB_B);
  imu["specific_force_B_mps2"] = Array(r.imu.specific_force_B);
  o["imu"] = imu;
  o["velocity_sensor_V"] =
      r.velocity_sensor.valid ? py::object(Array(r.velocity_sensor.v_V)) : py::none();
  py::dict truth;
  truth["position_N_m"] = Array(r.truth.p_NB_N);
  truth["velocity_N_mps"] = Array(r.truth.v_NB_N);
  truth["euler_rpy_rad"] = Array(EulerFromRotation(r.truth.R_NB).vec());
  truth["body_rates_B_radps"] = Array(r.truth.w_NB_B);
  truth["velocity_V_relative_mps"] = Array(r.v_V_true);
  truth["points_px"] = PointsArray(r.true_points_px);
  truth["target_position_N_m"] = Array(r.target.p_NT_N);
  o["truth"] = truth;
  o["phase"] = PhaseName(loop.phase());
  return o;
}

/// The OuterLoopInput of a Python controller as a dict (the fields of outer_loop.hpp).
py::dict InputDict(const OuterLoopInput& in) {
  py::dict d;
  d["t_s"] = in.t_s;
  const double s[4] = {in.features.s.s1, in.features.s.s2, in.features.s.s3, in.features.s.s4};
  d["features"] = Array(s, {4});
  d["features_valid"] = in.features.valid;
  d["features_t_s"] = in.features.t_s;
  d["velocity_estimate_V"] = Array(in.velocity.v_V);
  d["euler_rpy_rad"] = Array(in.imu.euler.vec());
  d["euler_rate_radps"] = Array(in.imu.euler_rate);
  d["gyro_B_radps"] = Array(in.imu.w_NB_B);
  std::array<Vec2, kNumTargetPoints> pts = in.points.point_px;
  if (!in.points.valid()) pts.fill(Vec2::Constant(kNaN));
  d["points_px"] = PointsArray(pts);
  d["height_above_ground_m"] = in.height_above_ground_m;
  d["velocity_sensor_V"] =
      in.velocity_sensor.valid ? py::object(Array(in.velocity_sensor.v_V)) : py::none();
  return d;
}

// ---- Commands -----------------------------------------------------------------------------

const char* const kCommandFields[4] = {"psi_rate_radps", "f1_mps2", "f2_mps2", "f3_mps2"};

/// The action box of a scenario (Env.action_space): each component of u = (ψ̇_d, f1, f2, f3)
/// within what the loop can turn into a set-point. ψ̇_d: |ψ̇_d| Ts ≤ π (beyond it the yaw
/// reference (3.24) wraps); f1, f2: at most the largest collective thrust per unit mass
/// T_max/m; f3 = g − (T/m) cθ cφ (3.23) between g − T_max/m and g − T_min/m. A combination
/// beyond the thrust limit is saturated by the mixer (2.14), as any controller's command is.
struct ActionBounds {
  std::array<double, 4> low{}, high{};
};

ActionBounds ActionBoundsOf(const Scenario& s) {
  const double t_max = 4.0 * s.rotor_thrust_max_N / s.mass_kg;
  const double t_min = 4.0 * std::max(0.0, s.rotor_thrust_min_N) / s.mass_kg;
  const double yaw = M_PI / s.outer_period_s;
  ActionBounds b;
  b.low = {-yaw, -t_max, -t_max, s.gravity_mps2 - t_max};
  b.high = {yaw, t_max, t_max, s.gravity_mps2 - t_min};
  return b;
}

/// u = (ψ̇_d, f1, f2, f3) from a Python sequence; ValueError naming the field otherwise. With
/// `bounds`, a component outside them is clipped (`clip`) or a ValueError naming the bounds.
OuterCommand CommandFrom(const py::handle& command, const std::string& who,
                         const ActionBounds* bounds = nullptr, bool clip = false) {
  std::vector<double> u;
  try {
    u = py::cast<std::vector<double>>(command);
  } catch (const py::cast_error&) {
    throw py::value_error(who +
                          ": expected a command of 4 numbers [psi_rate_radps, f1_mps2, "
                          "f2_mps2, f3_mps2], got " +
                          std::string(py::str(command)));
  }
  if (u.size() != 4) {
    throw py::value_error(who +
                          ": expected a command of 4 numbers [psi_rate_radps, f1_mps2, "
                          "f2_mps2, f3_mps2], got " +
                          std::to_string(u.size()));
  }
  for (int i = 0; i < 4; ++i) {
    if (!std::isfinite(u[i])) {
      throw py::value_error(who + ": command[" + std::to_string(i) + "] (" + kCommandFields[i] +
                            ") is " + std::to_string(u[i]) + ", expected a finite number");
    }
    if (bounds && (u[i] < bounds->low[i] || u[i] > bounds->high[i])) {
      if (clip) {
        u[i] = std::clamp(u[i], bounds->low[i], bounds->high[i]);
        continue;
      }
      char text[256];
      std::snprintf(text, sizeof text,
                    ": command[%d] (%s) is %g, outside the action space [%g, %g] "
                    "(action_space; clip_actions=True clips instead)",
                    i, kCommandFields[i], u[i], bounds->low[i], bounds->high[i]);
      throw py::value_error(who + text);
    }
  }
  OuterCommand c;
  c.psi_rate_d = u[0];
  c.f_V = Vec3(u[1], u[2], u[3]);
  return c;
}

/// The servoing law of Env.step: the command the last step was given.
class StepCommand final : public OuterLoopController {
 public:
  const char* name() const override { return "python_step"; }
  OuterCommand Compute(const OuterLoopInput&) override { return command; }
  OuterLoopDiagnostics diagnostics() const override {
    OuterLoopDiagnostics d;
    d.mode = "python_step";
    return d;
  }
  OuterCommand command;
};

/// A controller written in Python: an object with compute(input: dict) -> 4 numbers. It takes
/// the GIL for each call (the loop itself runs without it).
class PythonController final : public OuterLoopController {
 public:
  PythonController(py::object impl, std::string name)
      : impl_(std::move(impl)), name_(std::move(name)) {}
  ~PythonController() override {
    py::gil_scoped_acquire gil;
    impl_ = py::object();
  }
  const char* name() const override { return name_.c_str(); }
  OuterCommand Compute(const OuterLoopInput& in) override {
    py::gil_scoped_acquire gil;
    const py::object u = impl_.attr("compute")(InputDict(in));
    char at[64];
    std::snprintf(at, sizeof at, " at t=%.3f s", in.t_s);
    return CommandFrom(u, "controller '" + name_ + "' returned a bad command" + at);
  }
  OuterLoopDiagnostics diagnostics() const override {
    OuterLoopDiagnostics d;
    d.mode = name_.c_str();
    return d;
  }

 private:
  py::object impl_;
  std::string name_;
};

// ---- One loop, without Python --------------------------------------------------------------

/// The command the decided step applied (the first record of an Advance: a safety stop logs a
/// second, "stopped" row) and the law that was active.
struct CommandTap final : StepObserver {
  void OnStep(const StepRecord& r) override {
    if (have) return;
    have = true;
    command = r.command;
    mode = r.outer.mode ? r.outer.mode : "";
  }
  bool have = false;
  OuterCommand command;
  std::string mode;
};

/// One episode after another of a scenario: what Env and each VectorEnv slot step. Touches no
/// Python object, so it runs with the GIL released (a Python controller takes it itself).
class Loop {
 public:
  Loop(Scenario scenario, std::string out_dir, bool external)
      : scenario_(std::move(scenario)), out_dir_(std::move(out_dir)), external_(external) {}
  ~Loop() { Close(); }

  /// A new episode (the last one ends first, with its outputs); seed < 0: the scenario's.
  void Reset(long long seed) {
    Close();
    Scenario s = scenario_;
    if (seed >= 0) s.seed = static_cast<std::uint64_t>(seed);
    seed_ = s.seed;
    RunOptions o;
    o.out_dir = out_dir_;
    std::unique_ptr<StepCommand> servo;
    if (external_) servo = std::make_unique<StepCommand>();
    command_ = servo.get();
    tap_ = CommandTap{};
    session_ = std::make_unique<RunSession>(s, o, std::move(servo));
    session_->AddObserver(&tap_);
  }

  /// One outer period under `u` (external) or the scenario's controller (null). At the end of
  /// the episode, its metrics are kept (metrics_json) and its outputs written.
  void Advance(const OuterCommand* u) {
    if (external_) command_->command = *u;
    tap_.have = false;
    session_->Advance();
    if (session_->done()) result_ = &session_->Finish();
  }

  /// Ends the episode: its outputs (with out_dir) are written as `ibvs run` writes them.
  void Close() {
    if (session_) session_->Finish();
    session_.reset();  // before tap_ and command_ go (the session holds both)
    command_ = nullptr;
    result_ = nullptr;
  }

  bool started() const { return session_ != nullptr; }
  bool done() const { return session_ && session_->done(); }
  bool external() const { return external_; }
  std::uint64_t seed() const { return seed_; }
  const Scenario& scenario() const { return scenario_; }
  const RunSession& session() const { return *session_; }
  const CommandTap& tap() const { return tap_; }
  /// The finished episode's result (null before the end).
  const RunResult* result() const { return result_; }

 private:
  Scenario scenario_;
  std::string out_dir_;
  bool external_;
  CommandTap tap_;
  std::unique_ptr<RunSession> session_;
  StepCommand* command_ = nullptr;
  const RunResult* result_ = nullptr;
  std::uint64_t seed_ = 0;
};

/// The first observation of an episode and its info.
py::tuple ResetResult(const Loop& loop) {
  py::dict info;
  info["seed"] = loop.seed();
  return py::make_tuple(Observation(loop.session().observation(), loop.session().loop()), info);
}

/// (obs, reward, terminated, truncated, info) after an Advance. reward = −‖p − p*‖ (m);
/// terminated once the run has ended (its duration, a safety stop or a numerical failure: the
/// outcome is decided at the end); truncated is never set (the duration is part of the task).
py::tuple StepResult(const Loop& loop) {
  const RunSession& session = loop.session();
  const StepRecord& r = session.observation();
  py::dict info;
  const double error_m = (r.truth.p_NB_N - session.GoalPosition(r)).norm();
  info["position_error_m"] = error_m;
  const OuterCommand& u = loop.tap().command;
  const double command[4] = {u.psi_rate_d, u.f_V.x(), u.f_V.y(), u.f_V.z()};
  info["command"] = Array(command, {4});
  info["command_mode"] = loop.tap().mode;
  const bool terminated = loop.result() != nullptr;
  if (terminated) {
    info["metrics"] = py::module_::import("json").attr("loads")(loop.result()->metrics_json);
    if (!loop.result()->out_dir.empty()) info["out_dir"] = loop.result()->out_dir;
  }
  return py::make_tuple(Observation(r, session.loop()), -error_m, terminated, false, info);
}

/// What the Python side builds the spaces from (ibvs/spaces.py).
py::dict Facts(const Scenario& s) {
  py::dict f;
  f["camera_enabled"] = s.camera_enabled;
  f["width_px"] = s.camera.width_px;
  f["height_px"] = s.camera.height_px;
  f["duration_s"] = s.duration_s;
  f["outer_period_s"] = s.outer_period_s;
  f["mass_kg"] = s.mass_kg;
  f["gravity_mps2"] = s.gravity_mps2;
  f["z_star_m"] = s.z_star_m;
  f["seed"] = s.seed;
  const ActionBounds b = ActionBoundsOf(s);
  f["action_low"] = std::vector<double>(b.low.begin(), b.low.end());
  f["action_high"] = std::vector<double>(b.high.begin(), b.high.end());
  return f;
}

long long SeedArg(const py::object& seed, const char* who) {
  if (seed.is_none()) return -1;
  const long long v = py::cast<long long>(seed);
  if (v < 0)
    throw py::value_error(std::string(who) + ": seed must be >= 0, got " + std::to_string(v));
  return v;
}

// ---- Env ----------------------------------------------------------------------------------

/// Gymnasium-style stepping of one scenario (no dependency on gymnasium).
class Env {
 public:
  Env(const std::string& scenario, const std::vector<std::string>& overrides,
      const std::string& out_dir, bool external, bool clip_actions)
      : loop_(LoadScenarioFile(scenario, overrides), out_dir, external),  // errors now
        bounds_(ActionBoundsOf(loop_.scenario())),
        clip_(clip_actions) {}

  py::tuple Reset(const py::object& seed, const py::object& /*options*/) {
    const long long s = SeedArg(seed, "Env.reset");
    {
      py::gil_scoped_release nogil;
      loop_.Reset(s);
    }
    return ResetResult(loop_);
  }

  py::tuple Step(const py::object& action) {
    if (!loop_.started()) throw std::runtime_error("Env.step: call reset() first");
    if (loop_.done()) throw std::runtime_error("Env.step: the episode has ended; reset()");
    OuterCommand u;
    if (loop_.external()) {
      u = CommandFrom(action, "Env.step", &bounds_, clip_);
    } else if (!action.is_none()) {
      throw py::value_error(
          "Env.step: this Env runs the scenario's controller (external=False); pass None");
    }
    {
      py::gil_scoped_release nogil;
      loop_.Advance(&u);
    }
    return StepResult(loop_);
  }

  void Close() {
    py::gil_scoped_release nogil;
    loop_.Close();
  }

  py::dict FactsDict() const { return Facts(loop_.scenario()); }

 private:
  Loop loop_;
  ActionBounds bounds_;
  bool clip_;
};

// ---- Stacked observations (VectorEnv) ------------------------------------------------------

/// The observations of n envs stacked along a first axis, in the layout of Observation(): the
/// arrays are allocated with the GIL, then each worker writes its env's row through raw
/// pointers (no Python call), and Finish adds the strings. An absent image is zeros, an absent
/// number or vector NaN.
class BatchObservation {
 public:
  BatchObservation(int n, int height, int width) : h_(height), w_(width) {
    auto f = [&](std::vector<py::ssize_t> tail) {
      tail.insert(tail.begin(), n);
      arrays_.emplace_back(tail);
      return static_cast<double*>(arrays_.back().mutable_data());
    };
    t_s_ = f({});
    image_t_s_ = f({});
    points_px_ = f({kNumTargetPoints, 2});
    features_ = f({4});
    features_t_s_ = f({});
    velocity_ = f({3});
    euler_ = f({3});
    euler_rate_ = f({3});
    gyro_ = f({3});
    specific_force_ = f({3});
    velocity_sensor_ = f({3});
    p_ = f({3});
    v_ = f({3});
    truth_euler_ = f({3});
    rates_ = f({3});
    v_rel_ = f({3});
    true_points_ = f({kNumTargetPoints, 2});
    target_ = f({3});
    image_ = py::array_t<uint8_t>({n, h_, w_});
    image_data_ = image_.mutable_data();
    valid_ = py::array_t<bool>(n);
    valid_data_ = valid_.mutable_data();
    predicted_ = py::array_t<bool>(n);
    predicted_data_ = predicted_.mutable_data();
    status_.resize(n);
    phase_.resize(n);
  }

  /// Env i's row (called from its worker thread).
  void Fill(int i, const StepRecord& r, const ClosedLoop& loop) {
    const double nan = kNaN;
    t_s_[i] = r.t_s;
    uint8_t* image = image_data_ + static_cast<size_t>(i) * h_ * w_;
    if (r.frame && !r.frame->gray.empty() && r.frame->gray.rows == h_ && r.frame->gray.cols == w_) {
      for (int row = 0; row < h_; ++row) std::memcpy(image + row * w_, r.frame->gray.ptr(row), w_);
      image_t_s_[i] = r.frame->measurement_time_s();
    } else {
      std::memset(image, 0, static_cast<size_t>(h_) * w_);
      image_t_s_[i] = nan;
    }
    for (int k = 0; k < kNumTargetPoints; ++k) {
      const bool ok = r.points.valid();
      points_px_[i * 8 + 2 * k] = ok ? r.points.point_px[k].x() : nan;
      points_px_[i * 8 + 2 * k + 1] = ok ? r.points.point_px[k].y() : nan;
      true_points_[i * 8 + 2 * k] = r.true_points_px[k].x();
      true_points_[i * 8 + 2 * k + 1] = r.true_points_px[k].y();
    }
    status_[i] = ToString(r.points.status);
    const FeatureMeasurement& f = r.features_used;
    const double s[4] = {f.s.s1, f.s.s2, f.s.s3, f.s.s4};
    std::copy(s, s + 4, features_ + 4 * i);
    valid_data_[i] = f.valid;
    features_t_s_[i] = f.t_s;
    predicted_data_[i] = f.predicted;
    Put(velocity_, i, r.velocity.v_V);
    Put(euler_, i, r.imu.euler.vec());
    Put(euler_rate_, i, r.imu.euler_rate);
    Put(gyro_, i, r.imu.w_NB_B);
    Put(specific_force_, i, r.imu.specific_force_B);
    Put(velocity_sensor_, i, r.velocity_sensor.valid ? r.velocity_sensor.v_V : Vec3::Constant(nan));
    Put(p_, i, r.truth.p_NB_N);
    Put(v_, i, r.truth.v_NB_N);
    Put(truth_euler_, i, EulerFromRotation(r.truth.R_NB).vec());
    Put(rates_, i, r.truth.w_NB_B);
    Put(v_rel_, i, r.v_V_true);
    Put(target_, i, r.target.p_NT_N);
    phase_[i] = PhaseName(loop.phase());
  }

  /// The stacked dict (with the GIL).
  py::dict Finish() const {
    auto strings = [](const std::vector<const char*>& v) {
      py::list l;
      for (const char* s : v) l.append(s);
      return py::module_::import("numpy").attr("array")(l);
    };
    const auto& a = arrays_;
    py::dict o;
    o["t_s"] = a[0];
    o["image"] = image_;
    o["image_t_s"] = a[1];
    o["points_px"] = a[2];
    o["points_status"] = strings(status_);
    o["features"] = a[3];
    o["features_valid"] = valid_;
    o["features_t_s"] = a[4];
    o["features_predicted"] = predicted_;
    o["velocity_estimate_V"] = a[5];
    py::dict imu;
    imu["euler_rpy_rad"] = a[6];
    imu["euler_rate_radps"] = a[7];
    imu["gyro_B_radps"] = a[8];
    imu["specific_force_B_mps2"] = a[9];
    o["imu"] = imu;
    o["velocity_sensor_V"] = a[10];
    py::dict truth;
    truth["position_N_m"] = a[11];
    truth["velocity_N_mps"] = a[12];
    truth["euler_rpy_rad"] = a[13];
    truth["body_rates_B_radps"] = a[14];
    truth["velocity_V_relative_mps"] = a[15];
    truth["points_px"] = a[16];
    truth["target_position_N_m"] = a[17];
    o["truth"] = truth;
    o["phase"] = strings(phase_);
    return o;
  }

 private:
  static void Put(double* a, int i, const Vec3& v) {
    a[3 * i] = v.x(), a[3 * i + 1] = v.y(), a[3 * i + 2] = v.z();
  }

  int h_, w_;
  std::vector<py::array_t<double>> arrays_;  // in the order of the pointers below
  double *t_s_, *image_t_s_, *points_px_, *features_, *features_t_s_, *velocity_, *euler_,
      *euler_rate_, *gyro_, *specific_force_, *velocity_sensor_, *p_, *v_, *truth_euler_, *rates_,
      *v_rel_, *true_points_, *target_;
  py::array_t<uint8_t> image_;
  uint8_t* image_data_;
  py::array_t<bool> valid_, predicted_;
  bool *valid_data_, *predicted_data_;
  std::vector<const char*> status_, phase_;
};

// ---- VectorEnv ----------------------------------------------------------------------------

/// `threads` long-lived worker threads; Run(n, job) calls job(i) for every i < n, worker w
/// taking the i with i % threads == w in increasing order, and returns when all are done. A
/// slot is always served by the same thread, so its OSMesa context is only ever current there
/// (renderer.hpp: a context is cached per thread). The first exception (lowest i) is rethrown.
class WorkerPool {
 public:
  explicit WorkerPool(int threads) {
    for (int w = 0; w < threads; ++w) workers_.emplace_back([this, w] { Work(w); });
  }
  ~WorkerPool() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      quit_ = true;
    }
    wake_.notify_all();
    for (std::thread& t : workers_) t.join();
  }
  int size() const { return static_cast<int>(workers_.size()); }

  void Run(int n, std::function<void(int)> job) {
    std::vector<std::exception_ptr> errors(n);
    {
      std::unique_lock<std::mutex> lock(mutex_);
      job_ = [&](int i) {
        try {
          job(i);
        } catch (...) {
          errors[i] = std::current_exception();
        }
      };
      n_ = n;
      running_ = size();
      ++generation_;
      wake_.notify_all();
      finished_.wait(lock, [&] { return running_ == 0; });
      job_ = nullptr;
    }
    for (const std::exception_ptr& e : errors) {
      if (e) std::rethrow_exception(e);
    }
  }

 private:
  void Work(int w) {
    long seen = 0;
    for (;;) {
      std::function<void(int)> job;
      int n = 0;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        wake_.wait(lock, [&] { return quit_ || generation_ != seen; });
        if (quit_) return;
        seen = generation_;
        job = job_;
        n = n_;
      }
      for (int i = w; i < n; i += size()) job(i);
      {
        std::lock_guard<std::mutex> lock(mutex_);
        if (--running_ == 0) finished_.notify_all();
      }
    }
  }

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable wake_, finished_;
  std::function<void(int)> job_;
  int n_ = 0, running_ = 0;
  long generation_ = 0;
  bool quit_ = false;
};

/// n loops stepped together in worker threads with the GIL released (Gymnasium's vector API,
/// autoreset mode NextStep: the step after an episode's last one resets that env, ignores its
/// action and returns the new episode's first observation; the last step's own observation and
/// info — with metrics — are the final ones). Each worker writes its env's row of the stacked
/// observation (BatchObservation), so only the infos are assembled with the GIL. The Python
/// class ibvs.VectorEnv adds the spaces.
class VectorEnv {
 public:
  VectorEnv(const std::string& scenario, int n, const std::vector<std::string>& overrides,
            const py::object& per_env_overrides, bool external, bool clip_actions,
            const py::object& num_threads)
      : clip_(clip_actions) {
    if (n < 1) throw py::value_error("VectorEnv: n must be >= 1, got " + std::to_string(n));
    std::vector<std::vector<std::string>> per_env(n);
    if (!per_env_overrides.is_none()) {
      per_env = py::cast<std::vector<std::vector<std::string>>>(per_env_overrides);
      if (static_cast<int>(per_env.size()) != n) {
        throw py::value_error(
            "VectorEnv: per_env_overrides has " + std::to_string(per_env.size()) +
            " lists of overrides, expected one per env (n = " + std::to_string(n) + ")");
      }
    }
    for (int i = 0; i < n; ++i) {
      std::vector<std::string> sets = overrides;
      sets.insert(sets.end(), per_env[i].begin(), per_env[i].end());
      Scenario s;
      try {
        s = LoadScenarioFile(scenario, sets);
      } catch (const ScenarioError& e) {
        throw ScenarioError("VectorEnv env " + std::to_string(i) + ": " + e.what());
      }
      if (i > 0 && (s.camera.width_px != loops_[0]->scenario().camera.width_px ||
                    s.camera.height_px != loops_[0]->scenario().camera.height_px ||
                    s.camera_enabled != loops_[0]->scenario().camera_enabled)) {
        throw py::value_error("VectorEnv env " + std::to_string(i) +
                              ": every env must have env 0's camera size (the images are "
                              "stacked); per_env_overrides changes it");
      }
      bounds_.push_back(ActionBoundsOf(s));
      loops_.push_back(std::make_unique<Loop>(std::move(s), "", external));
    }
    int threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    if (!num_threads.is_none()) {
      threads = py::cast<int>(num_threads);
      if (threads < 1) {
        throw py::value_error("VectorEnv: num_threads must be >= 1, got " +
                              std::to_string(threads));
      }
    }
    pool_ = std::make_unique<WorkerPool>(std::min(threads, n));
    seeds_.assign(n, -1);
  }
  ~VectorEnv() {
    py::gil_scoped_release nogil;
    Shutdown();
  }

  int size() const { return static_cast<int>(loops_.size()); }
  int threads() const { return pool_ ? pool_->size() : 0; }

  /// (stacked obs, infos). seed: None (each env's scenario seed), an int s (env i: s + i) or
  /// one per env.
  py::tuple Reset(const py::object& seed, const py::object& /*options*/) {
    Require("reset");
    const int n = size();
    if (seed.is_none()) {
      seeds_.assign(n, -1);
    } else if (py::isinstance<py::int_>(seed)) {
      const long long s = SeedArg(seed, "VectorEnv.reset");
      for (int i = 0; i < n; ++i) seeds_[i] = s + i;
    } else {
      const auto list = py::cast<std::vector<py::object>>(seed);
      if (static_cast<int>(list.size()) != n) {
        throw py::value_error("VectorEnv.reset: " + std::to_string(list.size()) +
                              " seeds, expected an int or one per env (n = " + std::to_string(n) +
                              ")");
      }
      for (int i = 0; i < n; ++i) seeds_[i] = SeedArg(list[i], "VectorEnv.reset");
    }
    BatchObservation obs = NewBatch();
    {
      py::gil_scoped_release nogil;
      pool_->Run(n, [&](int i) {
        loops_[i]->Reset(seeds_[i]);
        obs.Fill(i, loops_[i]->session().observation(), loops_[i]->session().loop());
      });
    }
    std::vector<char> all(n, 1);
    py::dict infos;
    AddSeeds(infos, all);
    return py::make_tuple(obs.Finish(), infos);
  }

  /// (stacked obs, rewards, terminated, truncated, infos in Gymnasium's vector layout).
  /// actions: (n, 4) (None for external=False). NextStep: an env whose last step ended its
  /// episode is reset instead (its seed: the last one + n, or the scenario's when reset without
  /// seeds), its action ignored, infos["autoreset"] set.
  py::tuple Step(const py::object& actions) {
    Require("step");
    const int n = size();
    if (!loops_[0]->started()) throw std::runtime_error("VectorEnv.step: call reset() first");
    std::vector<char> reset(n);
    for (int i = 0; i < n; ++i) reset[i] = loops_[i]->done();
    std::vector<OuterCommand> u(n);
    if (loops_[0]->external()) {
      std::vector<py::object> rows;
      try {
        rows = py::cast<std::vector<py::object>>(actions);
      } catch (const py::cast_error&) {
        throw py::value_error("VectorEnv.step: expected actions of shape (n, 4) = (" +
                              std::to_string(n) + ", 4), got " + std::string(py::str(actions)));
      }
      if (static_cast<int>(rows.size()) != n) {
        throw py::value_error("VectorEnv.step: expected actions of shape (n, 4) = (" +
                              std::to_string(n) + ", 4), got " + std::to_string(rows.size()) +
                              " rows");
      }
      for (int i = 0; i < n; ++i) {
        if (reset[i]) continue;
        u[i] = CommandFrom(rows[i], "VectorEnv.step: env " + std::to_string(i), &bounds_[i], clip_);
      }
    } else if (!actions.is_none()) {
      throw py::value_error(
          "VectorEnv.step: these envs run the scenario's controller (external=False); pass None");
    }
    for (int i = 0; i < n; ++i) {
      if (reset[i] && seeds_[i] >= 0) seeds_[i] += n;
    }
    BatchObservation obs = NewBatch();
    py::array_t<double> rewards(n), error(n), command({n, 4});
    py::array_t<bool> terminated(n), truncated(n), stepped(n), autoreset(n);
    double* reward_data = rewards.mutable_data();
    double* error_data = error.mutable_data();
    double* command_data = command.mutable_data();
    bool* terminated_data = terminated.mutable_data();
    {
      py::gil_scoped_release nogil;
      pool_->Run(n, [&](int i) {
        Loop& loop = *loops_[i];
        if (reset[i]) {
          loop.Reset(seeds_[i]);
        } else {
          loop.Advance(&u[i]);
        }
        const RunSession& session = loop.session();
        const StepRecord& r = session.observation();
        obs.Fill(i, r, session.loop());
        const double e = reset[i] ? 0.0 : (r.truth.p_NB_N - session.GoalPosition(r)).norm();
        error_data[i] = e;
        reward_data[i] = -e;
        terminated_data[i] = !reset[i] && loop.result() != nullptr;
        const OuterCommand& c = loop.tap().command;
        const double row[4] = {c.psi_rate_d, c.f_V.x(), c.f_V.y(), c.f_V.z()};
        for (int k = 0; k < 4; ++k) command_data[4 * i + k] = reset[i] ? 0.0 : row[k];
      });
    }
    py::dict infos;
    py::list modes;
    py::object metrics = py::module_::import("numpy").attr("empty")(n, "dtype"_a = "object");
    py::array_t<bool> has_metrics(n);
    py::object loads = py::module_::import("json").attr("loads");
    for (int i = 0; i < n; ++i) {
      truncated.mutable_data()[i] = false;
      stepped.mutable_data()[i] = !reset[i];
      autoreset.mutable_data()[i] = reset[i];
      modes.append(reset[i] ? std::string() : loops_[i]->tap().mode);
      has_metrics.mutable_data()[i] = terminated_data[i];
      metrics[py::int_(i)] =
          terminated_data[i] ? loads(loops_[i]->result()->metrics_json) : py::object(py::none());
    }
    infos["position_error_m"] = error;
    infos["_position_error_m"] = stepped;
    infos["command"] = command;
    infos["_command"] = stepped;
    infos["command_mode"] = py::module_::import("numpy").attr("array")(modes);
    infos["_command_mode"] = stepped;
    infos["metrics"] = metrics;
    infos["_metrics"] = has_metrics;
    AddSeeds(infos, reset);
    infos["autoreset"] = autoreset;
    return py::make_tuple(obs.Finish(), rewards, terminated, truncated, infos);
  }

  /// Ends every episode and stops the workers; later calls do nothing.
  void Close() {
    py::gil_scoped_release nogil;
    Shutdown();
  }

  py::dict FactsDict() const {
    if (loops_.empty()) throw std::runtime_error("VectorEnv: closed");
    return Facts(loops_[0]->scenario());
  }
  py::list EnvFacts() const {
    py::list out;
    for (const auto& l : loops_) out.append(Facts(l->scenario()));
    return out;
  }

 private:
  /// Stacked observation arrays for the envs (the camera size of env 0; none without a camera).
  BatchObservation NewBatch() const {
    const Scenario& s = loops_[0]->scenario();
    return BatchObservation(size(), s.camera_enabled ? s.camera.height_px : 0,
                            s.camera_enabled ? s.camera.width_px : 0);
  }
  /// infos["seed"] and its mask: the seed of each env that began an episode (`began`).
  void AddSeeds(py::dict& infos, const std::vector<char>& began) const {
    const int n = size();
    py::array_t<long long> seed(n);
    py::array_t<bool> mask(n);
    for (int i = 0; i < n; ++i) {
      seed.mutable_data()[i] = began[i] ? static_cast<long long>(loops_[i]->seed()) : 0;
      mask.mutable_data()[i] = began[i];
    }
    infos["seed"] = seed;
    infos["_seed"] = mask;
  }
  void Require(const char* what) const {
    if (!pool_) throw std::runtime_error(std::string("VectorEnv.") + what + ": closed");
  }
  /// Each loop ends and is destroyed in its own thread, then each thread frees the render
  /// contexts its renderers left in the cache (a thread that ends keeps them otherwise).
  void Shutdown() {
    if (!pool_) return;
    const int n = size();
    try {
      pool_->Run(n, [&](int i) { loops_[i].reset(); });
    } catch (...) {  // an episode's outputs failed: the contexts still go
    }
    pool_->Run(pool_->size(), [](int) { OffscreenRenderer::ReleaseCachedContexts(); });
    pool_.reset();
    loops_.clear();
  }

  std::vector<std::unique_ptr<Loop>> loops_;
  std::vector<ActionBounds> bounds_;
  std::vector<long long> seeds_;
  std::unique_ptr<WorkerPool> pool_;
  bool clip_;
};

// ---- Sweeps -------------------------------------------------------------------------------

/// The runs of a sweep file (its grid, cases and random samples, with require:), without
/// running them: [{"id": ..., "overrides": [...], "varying": {...}}], and the base scenario.
py::dict SweepRuns(const std::string& sweep_path) {
  const batch::Sweep sweep = batch::LoadSweepFile(sweep_path);
  py::list runs;
  for (const batch::SweepRun& run : sweep.runs) {
    py::dict d;
    d["id"] = run.id;
    d["overrides"] = run.overrides;
    py::dict varying;
    for (const auto& [key, value] : run.varying) varying[py::str(key)] = value;
    d["varying"] = varying;
    runs.append(d);
  }
  py::dict out;
  out["base"] = sweep.base_scenario;
  out["runs"] = runs;
  return out;
}

// ---- Runs ---------------------------------------------------------------------------------

py::object RunOne(const std::string& scenario, const std::string& out_dir,
                  const std::vector<std::string>& overrides, bool frames) {
  RunOptions o;
  o.out_dir = out_dir;
  o.write_frames = frames;
  const RunResult r = RunScenario(LoadScenarioFile(scenario, overrides), o);
  return py::module_::import("json").attr("loads")(r.metrics_json);
}

/// The runs of a sweep, one after the other in this process (a Python controller lives here),
/// into out_dir/runs/<id>/, and out_dir/summary.csv with the columns of `ibvs batch`.
std::string RunSweep(const std::string& sweep_path, const std::string& out_dir) {
  const batch::Sweep sweep = batch::LoadSweepFile(sweep_path);
  std::vector<batch::CsvRow> rows;
  for (const batch::SweepRun& run : sweep.runs) {
    RunOptions o;
    o.out_dir = (std::filesystem::path(out_dir) / "runs" / run.id).string();
    std::string metrics;
    try {
      metrics = RunScenario(LoadScenarioFile(sweep.base_scenario, run.overrides), o).metrics_json;
    } catch (const SimulationStopped&) {  // its metrics.json says numerical_error
      metrics = batch::ReadFile(std::filesystem::path(o.out_dir) / "metrics.json");
    }
    rows.push_back(batch::SummaryRow(run, metrics));
  }
  const std::filesystem::path summary = std::filesystem::path(out_dir) / "summary.csv";
  batch::WriteFileAtomically(summary, batch::CsvText(batch::SummaryHeader(sweep), rows));
  return summary.string();
}

/// A Python controller under `name`: factory(params, context) builds it for each run; params is
/// the run's controller.params as a plugin::ParamBlock (the same typed reads and checks; keys
/// the factory does not read are rejected after it returns), context the scenario's facts.
void RegisterController(const std::string& name, py::object factory) {
  plugin::Registry::Global().AddController(
      name, [factory, name](const plugin::ControllerContext& c) {
        py::gil_scoped_acquire gil;
        py::dict context;
        context["mass_kg"] = c.mass_kg;
        context["gravity_mps2"] = c.gravity_mps2;
        context["z_star_m"] = c.z_star_m;
        context["outer_period_s"] = c.outer_period_s;
        context["thrust_min_N"] = c.thrust_min_N;
        context["thrust_max_N"] = c.thrust_max_N;
        context["lost_hold_s"] = c.lost_hold_s;
        py::object impl = factory(py::cast(&c.params, py::return_value_policy::reference), context);
        if (!py::hasattr(impl, "compute")) {
          throw plugin::PluginError("controller '" + name +
                                    "': the factory must return an object with compute(input)");
        }
        return std::make_unique<PythonController>(impl, name);
      });
}

}  // namespace
}  // namespace ibvs

PYBIND11_MODULE(_core, m) {
  using namespace ibvs;
  m.doc() =
      "The compiled core of the `ibvs` package (import `ibvs`, not this module): runs, the "
      "stepped closed loop (Env, VectorEnv), plug-in controllers and sweeps.";
  // The loop's image processing runs in the thread that steps it, as in `ibvs run`: OpenCV's
  // worker threads would only take CPU from the other loops of a VectorEnv.
  cv::setNumThreads(1);
  m.attr("PLUGIN_ABI_VERSION") = plugin::kAbiVersion;
  py::register_exception<ScenarioError>(m, "ScenarioError", PyExc_ValueError);
  py::register_exception<plugin::PluginError>(m, "PluginError", PyExc_ValueError);

  py::class_<plugin::ParamBlock>(m, "Params",
                                 "A controller's params block (controller.params): typed reads "
                                 "with ranges; a key the factory does not read is an error.")
      .def("number", &plugin::ParamBlock::Number, py::arg("key"), py::arg("default"),
           py::arg("lo") = -HUGE_VAL, py::arg("hi") = HUGE_VAL,
           "A number in [lo, hi] (default when the key is absent); ScenarioError otherwise.")
      .def("numbers", &plugin::ParamBlock::Numbers, py::arg("key"), py::arg("default"),
           py::arg("n") = 0, py::arg("lo") = -HUGE_VAL, py::arg("hi") = HUGE_VAL,
           "A list of numbers in [lo, hi], of length n when n > 0.")
      .def("flag", &plugin::ParamBlock::Flag, py::arg("key"), py::arg("default"), "A boolean.")
      .def("text", &plugin::ParamBlock::Text, py::arg("key"), py::arg("default"), "A string.");

  m.def("run", &RunOne, py::arg("scenario"), py::arg("out_dir"),
        py::arg("overrides") = std::vector<std::string>{}, py::arg("frames") = false,
        "Runs a scenario to the end with the outputs of `ibvs run`; returns metrics.json.");
  m.def("run_sweep", &RunSweep, py::arg("sweep"), py::arg("out_dir"),
        "Runs a sweep's runs in this process, one after the other; returns summary.csv's path.");
  m.def("sweep_runs", &SweepRuns, py::arg("sweep"),
        "The runs of a sweep file without running them: {'base': scenario path, 'runs': "
        "[{'id', 'overrides', 'varying'}]} (random samples drawn and require: applied as "
        "`ibvs batch` does).");
  m.def("register_controller", &RegisterController, py::arg("name"), py::arg("factory"),
        "Registers a Python law as controller.type NAME: factory(params: Params, context: dict) "
        "returns an object with compute(input: dict) -> [psi_rate_radps, f1_mps2, f2_mps2, "
        "f3_mps2].");
  m.def(
      "controllers", [] { return plugin::Registry::Global().ControllerNames(); },
      "Registered plug-in controller names.");

  py::class_<Env>(m, "Env",
                  "One rendered closed loop stepped one outer period at a time (the Python "
                  "class ibvs.Env adds the spaces).")
      .def(py::init<std::string, std::vector<std::string>, std::string, bool, bool>(),
           py::arg("scenario"), py::arg("overrides") = std::vector<std::string>{},
           py::arg("out_dir") = "", py::arg("external") = true, py::arg("clip_actions") = false,
           "Loads the scenario with the overrides (ScenarioError now, not at reset).")
      .def("reset", &Env::Reset, py::arg("seed") = py::none(), py::arg("options") = py::none(),
           "A new episode: (obs, info); seed None keeps the scenario's.")
      .def("step", &Env::Step, py::arg("action"),
           "One outer period under action = [psi_rate_radps, f1_mps2, f2_mps2, f3_mps2] (None "
           "with external=False): (obs, reward, terminated, truncated, info).")
      .def("close", &Env::Close, "Ends the episode (writes its outputs with out_dir); idempotent.")
      .def("_facts", &Env::FactsDict, "The scenario facts the spaces are built from.");

  py::class_<VectorEnv>(m, "VectorEnv",
                        "n closed loops stepped together in worker threads (the Python class "
                        "ibvs.VectorEnv adds the spaces).")
      .def(py::init<std::string, int, std::vector<std::string>, py::object, bool, bool,
                    py::object>(),
           py::arg("scenario"), py::arg("n"), py::arg("overrides") = std::vector<std::string>{},
           py::arg("per_env_overrides") = py::none(), py::arg("external") = true,
           py::arg("clip_actions") = false, py::arg("num_threads") = py::none(),
           "Loads n scenarios (overrides, then per_env_overrides[i]) and starts the workers.")
      .def("reset", &VectorEnv::Reset, py::arg("seed") = py::none(),
           py::arg("options") = py::none(), "Resets every env: (stacked obs, infos).")
      .def("step", &VectorEnv::Step, py::arg("actions"),
           "One period of every env: (stacked obs, rewards, terminated, truncated, infos).")
      .def("close", &VectorEnv::Close, "Ends every episode and stops the workers; idempotent.")
      .def_property_readonly("num_envs", &VectorEnv::size, "The number of envs n.")
      .def_property_readonly("num_threads", &VectorEnv::threads,
                             "Worker threads (min(n, num_threads or the cores)).")
      .def("_facts", &VectorEnv::FactsDict, "Env 0's scenario facts (the spaces).")
      .def("_env_facts", &VectorEnv::EnvFacts, "Each env's scenario facts.");
}
