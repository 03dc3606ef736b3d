// The Python module `ibvs` (issue 18): the rendered closed loop from Python.
//
//   import ibvs                                   # PYTHONPATH=build/python
//   ibvs.run("scenarios/thesis/nmpc.yaml", "out/x", overrides=["duration_s=5"])  # = ibvs run
//   env = ibvs.Env("scenarios/thesis/nmpc.yaml", overrides=[...])
//   obs, info = env.reset(seed=3)
//   obs, reward, terminated, truncated, info = env.step([psi_rate, f1, f2, f3])
//   ibvs.register_controller("my_law", factory)  # then controller.type: my_law
//   ibvs.run_sweep("scenarios/sweeps/x.yaml", "out/sweep")  # in-process batch
//
// The observation is a dict of numpy arrays (frames and units in README "Your own controller");
// `image` is a read-only view of the frame the perception used (no copy; valid until the next
// step — np.copy it to keep it). Every run-level error is a Python exception whose message is the
// testbed's (the file, the key, the expectation); a bad command raises ValueError naming the
// field. The GIL is held throughout: Python controllers are called from the loop directly.
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <filesystem>
#include <memory>

#include "batch/summary.hpp"
#include "batch/sweep.hpp"
#include "control/landing.hpp"
#include "plugin/registry.hpp"
#include "sim/closed_loop.hpp"
#include "sim/run.hpp"
#include "sim/scenario.hpp"

namespace py = pybind11;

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

/// u = (ψ̇_d, f1, f2, f3) from a Python sequence; ValueError naming the field otherwise.
OuterCommand CommandFrom(const py::handle& command, const std::string& who) {
  static const char* kFields[4] = {"psi_rate_radps", "f1_mps2", "f2_mps2", "f3_mps2"};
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
      throw py::value_error(who + ": command[" + std::to_string(i) + "] (" + kFields[i] + ") is " +
                            std::to_string(u[i]) + ", expected a finite number");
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

/// A controller written in Python: an object with compute(input: dict) -> 4 numbers.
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

// ---- Env ----------------------------------------------------------------------------------

/// Gymnasium-style stepping of one scenario (no dependency on gymnasium).
class Env {
 public:
  Env(std::string scenario, std::vector<std::string> overrides, std::string out_dir, bool external)
      : path_(std::move(scenario)),
        overrides_(std::move(overrides)),
        out_dir_(std::move(out_dir)),
        external_(external) {
    scenario_ = LoadScenarioFile(path_, overrides_);  // errors now, not at reset
  }

  py::tuple Reset(py::object seed) {
    Close();
    Scenario s = scenario_;
    if (!seed.is_none()) s.seed = py::cast<std::uint64_t>(seed);
    RunOptions o;
    o.out_dir = out_dir_;
    std::unique_ptr<StepCommand> servo;
    if (external_) servo = std::make_unique<StepCommand>();
    command_ = servo.get();
    session_ = std::make_unique<RunSession>(s, o, std::move(servo));
    py::dict info;
    info["seed"] = s.seed;
    return py::make_tuple(Observation(session_->observation(), session_->loop()), info);
  }

  py::tuple Step(py::object action) {
    if (!session_) throw std::runtime_error("Env.step: call reset() first");
    if (session_->done()) throw std::runtime_error("Env.step: the episode has ended; reset()");
    if (external_) {
      command_->command = CommandFrom(action, "Env.step");
    } else if (!action.is_none()) {
      throw py::value_error(
          "Env.step: this Env runs the scenario's controller (external=False); pass None");
    }
    session_->Advance();
    const StepRecord& r = session_->observation();
    const bool terminated = session_->done();
    py::dict info;
    info["position_error_m"] = (r.truth.p_NB_N - session_->GoalPosition(r)).norm();
    if (terminated) {
      const RunResult& result = session_->Finish();
      info["metrics"] = py::module_::import("json").attr("loads")(result.metrics_json);
      if (!result.out_dir.empty()) info["out_dir"] = result.out_dir;
    }
    const double reward = -py::cast<double>(info["position_error_m"]);
    return py::make_tuple(Observation(r, session_->loop()), reward, terminated, false, info);
  }

  /// Ends the episode: its outputs (with out_dir) are written as `ibvs run` writes them.
  void Close() {
    if (session_) session_->Finish();
    session_.reset();
    command_ = nullptr;
  }

 private:
  std::string path_;
  std::vector<std::string> overrides_;
  std::string out_dir_;
  bool external_;
  Scenario scenario_;
  std::unique_ptr<RunSession> session_;
  StepCommand* command_ = nullptr;
};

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

PYBIND11_MODULE(ibvs, m) {
  using namespace ibvs;
  m.doc() =
      "The IBVS quadrotor MPC testbed: run scenarios, step the rendered closed loop, "
      "plug in controllers (README 'Your own controller').";
  m.attr("PLUGIN_ABI_VERSION") = plugin::kAbiVersion;
  py::register_exception<ScenarioError>(m, "ScenarioError", PyExc_ValueError);
  py::register_exception<plugin::PluginError>(m, "PluginError", PyExc_ValueError);

  py::class_<plugin::ParamBlock>(m, "Params",
                                 "A controller's params block (controller.params), typed reads")
      .def("number", &plugin::ParamBlock::Number, py::arg("key"), py::arg("default"),
           py::arg("lo") = -HUGE_VAL, py::arg("hi") = HUGE_VAL)
      .def("numbers", &plugin::ParamBlock::Numbers, py::arg("key"), py::arg("default"),
           py::arg("n") = 0, py::arg("lo") = -HUGE_VAL, py::arg("hi") = HUGE_VAL)
      .def("flag", &plugin::ParamBlock::Flag, py::arg("key"), py::arg("default"))
      .def("text", &plugin::ParamBlock::Text, py::arg("key"), py::arg("default"));

  m.def("run", &RunOne, py::arg("scenario"), py::arg("out_dir"),
        py::arg("overrides") = std::vector<std::string>{}, py::arg("frames") = false,
        "Runs a scenario to the end with the outputs of `ibvs run`; returns metrics.json.");
  m.def("run_sweep", &RunSweep, py::arg("sweep"), py::arg("out_dir"),
        "Runs a sweep's runs in this process, one after the other; returns summary.csv's path.");
  m.def("register_controller", &RegisterController, py::arg("name"), py::arg("factory"),
        "factory(params: Params, context: dict) -> object with compute(input: dict) -> "
        "[psi_rate_radps, f1_mps2, f2_mps2, f3_mps2]; then controller.type: NAME.");
  m.def(
      "controllers", [] { return plugin::Registry::Global().ControllerNames(); },
      "Registered plug-in controller names.");

  py::class_<Env>(m, "Env", "Step the closed loop one outer period at a time.")
      .def(py::init<std::string, std::vector<std::string>, std::string, bool>(),
           py::arg("scenario"), py::arg("overrides") = std::vector<std::string>{},
           py::arg("out_dir") = "", py::arg("external") = true)
      .def("reset", &Env::Reset, py::arg("seed") = py::none())
      .def("step", &Env::Step, py::arg("action"))
      .def("close", &Env::Close);
}
