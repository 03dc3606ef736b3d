// Running one scenario end to end (what `ibvs run` does): the output folder is checked first,
// then scenario.yaml is written, the closed loop runs with the log (sim/run_log.hpp) and the
// metrics (sim/metrics.hpp) as its step observers, and metrics.json is written last — every
// file under a temporary name until the run ends (io/output_dir.hpp).
//
// metrics.json = the accumulated metrics + status ("completed" | "numerical_error", with
// `numerical_error` naming the signal and the time: the run stopped there), imu_fault_steps,
// terminated_at_s, landed, and empc_regions (EMPC runs).
#pragma once

#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "control/outer_loop.hpp"
#include "sim/scenario.hpp"
#include "sim/step_record.hpp"

namespace ibvs {

class ClosedLoop;
class LogWriter;
class MetricsAccumulator;
class OutputDir;

/// The run stopped on a numerical health-check failure; its outputs (log up to the failure,
/// metrics.json with "status": "numerical_error") were written.
struct SimulationStopped : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct RunOptions {
  std::string out_dir = "out/run";
  bool write_frames = false;
  bool write_video = false;  ///< DIR/video.mp4 (OpenCV VideoWriter, mp4v), frames_every decimates
  bool overlay = false;      ///< draw points, virtual-plane points, status and FOV margin
};

struct RunResult {
  std::string out_dir;
  RunSummary summary;
  std::string metrics_json;  ///< the text written to metrics.json
};

/// Runs a scenario end to end and writes its outputs; throws OutputError / ScenarioError /
/// MujocoError with a located message, SimulationStopped after a numerical health failure.
RunResult RunScenario(const Scenario& scenario, const RunOptions& options);

/// One run, one outer period at a time (RunScenario drives it to the end; the Python module
/// steps it). With options.out_dir set it writes what RunScenario writes — scenario.yaml at
/// construction, log.csv rows as it goes, metrics.json at Finish — and nothing when it is "".
class RunSession {
 public:
  /// `servo` replaces the scenario's servoing law (ClosedLoop). Senses the first instant.
  RunSession(const Scenario& scenario, const RunOptions& options,
             std::unique_ptr<OuterLoopController> servo = nullptr);
  ~RunSession();
  /// The instant sensed and not yet decided.
  const StepRecord& observation() const;
  /// The run has ended: its duration, a safety stop, a numerical health failure or Finish.
  bool done() const;
  /// One outer period (no-op once done). A numerical health failure ends the run.
  void Advance();
  /// Ends the run and writes metrics.json (once; later calls return the same result).
  const RunResult& Finish();
  /// metrics.json's text of the run so far (without ending it).
  std::string MetricsSoFar() const;
  /// The health check's message when one stopped the run ("" otherwise).
  const std::string& numerical_error() const { return numerical_error_; }
  const ClosedLoop& loop() const;
  /// The goal position (N, m) at an instant: Z* above the board's disc-centre centroid.
  Vec3 GoalPosition(const StepRecord& r) const;
  /// Adds a step observer after the log and the metrics (not owned; it must outlive the
  /// session). The Python module reads the command each decided step applied through one.
  void AddObserver(StepObserver* observer) { tee_.sinks.push_back(observer); }

 private:
  struct Tee final : StepObserver {
    std::vector<StepObserver*> sinks;
    void OnStep(const StepRecord& r) override {
      for (StepObserver* s : sinks) s->OnStep(r);
    }
  };
  template <class F>
  void Guarded(F&& f);
  RunSummary SummarySoFar() const;
  nlohmann::ordered_json MetricsJson(const RunSummary& summary) const;

  Scenario scenario_;
  std::unique_ptr<OutputDir> dir_;
  std::unique_ptr<ClosedLoop> loop_;
  std::unique_ptr<LogWriter> log_;
  std::unique_ptr<MetricsAccumulator> metrics_;
  Tee tee_;
  std::string numerical_error_;
  bool finished_ = false;
  RunResult result_;
};

}  // namespace ibvs
