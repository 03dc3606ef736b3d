#include "sim/run.hpp"

#include "io/output_dir.hpp"
#include "sim/closed_loop.hpp"
#include "sim/metrics.hpp"
#include "sim/run_log.hpp"

namespace ibvs {
namespace {

/// Fans one record out to several observers.
struct Tee final : StepObserver {
  std::vector<StepObserver*> sinks;
  void OnStep(const StepRecord& r) override {
    for (StepObserver* s : sinks) s->OnStep(r);
  }
};

void WriteFile(OutputDir& dir, const std::string& name, const std::string& text) {
  std::ofstream f = dir.Open(name);
  f << text;
  f.close();
  dir.Check(f, name);
}

MetricsParams MetricsParamsOf(const Scenario& s, std::vector<double> gust_ends) {
  MetricsParams m;
  m.convergence_tolerance = s.convergence_tolerance;
  m.target_centre_N = s.target.centroid_N();
  m.z_star_m = s.z_star_m;
  m.image_width_px = s.camera.width_px;
  m.image_height_px = s.camera.height_px;
  m.count_dropped_frames = s.camera_enabled && s.perception_mode == PerceptionMode::kRendered;
  m.gust_end_times_s = std::move(gust_ends);
  m.success_radius_m = s.success_radius_m;
  m.success_yaw_rad = s.success_yaw_rad;
  m.settle_window_s = s.settle_window_s;
  m.outer_period_s = s.outer_period_s;
  m.ground_depth_m = s.safety.ground_depth_m;
  m.servoing_task = s.controller_type != ControllerType::kAttitudeSquareWave;
  m.target_moving = s.target_motion.moving();
  m.tracking_from_s = 0.5 * s.duration_s;
  return m;
}

}  // namespace

RunResult RunScenario(const Scenario& scenario, const RunOptions& options) {
  // Outputs first: a read-only or missing location fails before anything is simulated.
  OutputDir dir(options.out_dir);
  WriteFile(dir, "scenario.yaml", ScenarioToYaml(scenario, dir.path().string()));

  ClosedLoop loop(scenario);
  LogOptions lo;
  lo.frames = options.write_frames;
  lo.video = options.write_video;
  lo.overlay = options.overlay;
  lo.frames_every = scenario.frames_every;
  lo.outer_period_s = scenario.outer_period_s;
  lo.camera = scenario.camera;
  lo.target_columns = scenario.target_motion.moving();
  LogWriter log(dir, lo);
  MetricsAccumulator metrics(MetricsParamsOf(scenario, loop.gust_end_times_s()));
  Tee tee;
  tee.sinks = {&log, &metrics};
  RunResult result;
  std::string numerical_error;
  try {
    result.summary = loop.Run(&tee);
  } catch (const NumericalHealthError& e) {
    // Stop at the first non-finite signal: keep the log up to there and record where.
    numerical_error = e.what();
    result.summary.wall_time_s = 0;
    result.summary.numerical_error = numerical_error;
    result.summary.safety = loop.safety_report();
    result.summary.landed = loop.landed();
  }
  log.Close();

  nlohmann::ordered_json mj = metrics.Json(result.summary);
  mj["status"] = numerical_error.empty() ? "completed" : "numerical_error";
  if (!numerical_error.empty()) mj["numerical_error"] = numerical_error;
  mj["imu_fault_steps"] = loop.imu_fault_steps();
  mj["terminated_at_s"] = loop.terminated_at_s() >= 0
                              ? nlohmann::ordered_json(loop.terminated_at_s())
                              : nlohmann::ordered_json(nullptr);
  mj["landed"] = loop.landed();
  if (scenario.controller_type == ControllerType::kEmpc) mj["empc_regions"] = loop.empc_regions();
  result.metrics_json = mj.dump(2) + "\n";
  WriteFile(dir, "metrics.json", result.metrics_json);
  dir.Commit("metrics.json");
  result.out_dir = dir.path().string();
  if (!numerical_error.empty())
    throw SimulationStopped(numerical_error + " (outputs in " + result.out_dir + ")");
  return result;
}

}  // namespace ibvs
