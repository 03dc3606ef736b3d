// Batch workers: one long-lived `ibvs worker` process runs many runs of a batch, one after
// another, so that a run does not pay the process start-up (loading ≈ 260 shared libraries,
// OpenCV's and LLVM's initialisers) nor the set-up that the process keeps between runs (the
// OSMesa context and the render model, sensing/renderer.hpp; the explicit MPC controller,
// sim/outer_loop_factory.hpp). Each run still builds its own closed loop from its scenario —
// the outputs are byte-identical to a stand-alone `ibvs run` (tests/integration/batch).
//
// Protocol (pipes, one line per message):
//   batch → worker stdin:   {"scenario": PATH, "sets": ["key=value", ...], "out": DIR,
//                            "log": DIR/ibvs.log}            one JSON object per line
//   worker → batch stdout:  "done RC\n" after the run; RC = the exit code `ibvs run` would
//                            have returned (0 completed, 2 invalid input, 3 simulation error)
//                           "respawn\n" when this process cannot run the request as a fresh
//                            `ibvs run` would (its camera needs another LP_NUM_THREADS than
//                            the process already renders with, sensing/renderer.hpp); the
//                            worker then exits and the batch gives the request to a new one
// While a run executes, the worker's stdout and stderr are its log file (what `ibvs run`
// prints); between runs its stderr is the batch's. The worker exits 0 when its stdin closes.
// A worker that dies during a run (a signal, an abort) loses that run only: the batch reports
// it failed, with the signal, and starts a new worker for the remaining runs.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace ibvs::batch {

/// One run handed to a worker.
struct RunRequest {
  std::string scenario;           ///< base scenario file
  std::vector<std::string> sets;  ///< --set overrides, "key=value"
  std::string out_dir;            ///< the run's output folder
  std::string log_path;           ///< where the run's stdout and stderr go
};

std::string ToRequestLine(const RunRequest& r);  ///< one JSON line, "\n"-terminated
/// Parses a request line; throws std::invalid_argument naming what is wrong.
RunRequest ParseRequestLine(const std::string& line);

/// What `run_one` returns for a request this process must hand back ("respawn").
constexpr int kRespawnWorker = -1;

/// `ibvs worker`: serves requests from stdin until it closes, calling `run_one` for each with
/// stdout/stderr redirected to the request's log. Returns the process exit code (0; 2 when a
/// request line is malformed — a bug in the batch, reported on stderr).
int ServeRuns(const std::function<int(const RunRequest&)>& run_one);

}  // namespace ibvs::batch
