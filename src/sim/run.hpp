// Running one scenario end to end (what `ibvs run` does): the output folder is checked first,
// then scenario.yaml is written, the closed loop runs with the log (sim/run_log.hpp) and the
// metrics (sim/metrics.hpp) as its step observers, and metrics.json is written last — every
// file under a temporary name until the run ends (io/output_dir.hpp).
//
// metrics.json = the accumulated metrics + status ("completed" | "numerical_error", with
// `numerical_error` naming the signal and the time: the run stopped there), imu_fault_steps,
// terminated_at_s, landed, and empc_regions (EMPC runs).
#pragma once

#include <stdexcept>
#include <string>

#include "sim/scenario.hpp"
#include "sim/step_record.hpp"

namespace ibvs {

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

}  // namespace ibvs
