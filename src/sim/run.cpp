#include "sim/run.hpp"

#include "io/output_dir.hpp"
#include "sim/closed_loop.hpp"
#include "sim/metrics.hpp"
#include "sim/run_log.hpp"

namespace ibvs {
namespace {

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
  m.wrong_point_px = s.wrong_point_px;
  m.target = s.target;
  m.small_disc_radius_px = s.small_disc_radius_px;
  return m;
}

}  // namespace

RunSession::RunSession(const Scenario& scenario, const RunOptions& options,
                       std::unique_ptr<OuterLoopController> servo)
    : scenario_(scenario) {
  // Outputs first: a read-only or missing location fails before anything is simulated.
  if (!options.out_dir.empty()) {
    dir_ = std::make_unique<OutputDir>(options.out_dir);
    WriteFile(*dir_, "scenario.yaml", ScenarioToYaml(scenario, dir_->path().string()));
  }
  loop_ = std::make_unique<ClosedLoop>(scenario, std::move(servo));
  if (dir_) {
    LogOptions lo;
    lo.frames = options.write_frames;
    lo.video = options.write_video;
    lo.overlay = options.overlay;
    lo.frames_every = scenario.frames_every;
    lo.outer_period_s = scenario.outer_period_s;
    lo.camera = scenario.camera;
    lo.target_columns = scenario.target_motion.moving();
    log_ = std::make_unique<LogWriter>(*dir_, lo);
    tee_.sinks.push_back(log_.get());
  }
  metrics_ =
      std::make_unique<MetricsAccumulator>(MetricsParamsOf(scenario, loop_->gust_end_times_s()));
  tee_.sinks.push_back(metrics_.get());
  Guarded([&] { loop_->Start(); });
}

RunSession::~RunSession() = default;

template <class F>
void RunSession::Guarded(F&& f) {
  try {
    f();
  } catch (const NumericalHealthError& e) {
    // Stop at the first non-finite signal: keep the log up to there and record where.
    numerical_error_ = e.what();
  }
}

bool RunSession::done() const {
  return finished_ || !numerical_error_.empty() || loop_->finished();
}

const StepRecord& RunSession::observation() const { return loop_->pending(); }
const ClosedLoop& RunSession::loop() const { return *loop_; }
Vec3 RunSession::GoalPosition(const StepRecord& r) const { return metrics_->GoalPosition(r); }

void RunSession::Advance() {
  if (done()) return;
  Guarded([&] { loop_->Advance(&tee_); });
}

nlohmann::ordered_json RunSession::MetricsJson(const RunSummary& summary) const {
  nlohmann::ordered_json mj = metrics_->Json(summary);
  mj["status"] = numerical_error_.empty() ? "completed" : "numerical_error";
  if (!numerical_error_.empty()) mj["numerical_error"] = numerical_error_;
  mj["imu_fault_steps"] = loop_->imu_fault_steps();
  mj["terminated_at_s"] = loop_->terminated_at_s() >= 0
                              ? nlohmann::ordered_json(loop_->terminated_at_s())
                              : nlohmann::ordered_json(nullptr);
  mj["landed"] = loop_->landed();
  if (scenario_.controller_type == ControllerType::kEmpc)
    mj["empc_regions"] = loop_->empc_regions();
  return mj;
}

RunSummary RunSession::SummarySoFar() const {
  RunSummary summary = loop_->Summary();
  if (!numerical_error_.empty()) {
    summary.wall_time_s = 0;
    summary.numerical_error = numerical_error_;
  }
  return summary;
}

std::string RunSession::MetricsSoFar() const { return MetricsJson(SummarySoFar()).dump(2) + "\n"; }

const RunResult& RunSession::Finish() {
  if (finished_) return result_;
  finished_ = true;
  result_.summary = SummarySoFar();
  result_.metrics_json = MetricsJson(result_.summary).dump(2) + "\n";
  if (dir_) {
    log_->Close();
    WriteFile(*dir_, "metrics.json", result_.metrics_json);
    dir_->Commit("metrics.json");
    result_.out_dir = dir_->path().string();
  }
  return result_;
}

RunResult RunScenario(const Scenario& scenario, const RunOptions& options) {
  RunSession session(scenario, options);
  while (!session.done()) session.Advance();
  RunResult result = session.Finish();
  if (!session.numerical_error().empty()) {
    throw SimulationStopped(session.numerical_error() + " (outputs in " + result.out_dir + ")");
  }
  return result;
}

}  // namespace ibvs
