// Regression gate: a golden file names a scenario (plus overrides, e.g. a reduced-resolution
// camera with the same field of view), the metrics recorded from it, and the checks that
// define "the controller still works", each with a named tolerance.
//
// Golden file (JSON):
//   { "scenario": "scenarios/thesis/nmpc.yaml",          // relative to the repository root
//     "overrides": ["camera.width=700", ...],
//     "tolerances": {"time_s": 0.3, ...},                 // named, documented tolerances
//     "checks": {                                          // metric → rule
//       "converged":              {"equals": "golden"},
//       "convergence_time_s":     {"near": "golden", "tol": "time_s"},
//       "max_abs_roll_cmd_rad":   {"max": 0.100001},       // an absolute bound
//       "min_fov_margin_px":      {"min": 0},
//       "final_feature_error":    {"abs_max": 0.02} },     // every element of a list
//     "golden": { <metrics.json values recorded by --update> } }
// `ibvs regress FILE` runs and checks (exit 1 on any failure); `--update` rewrites "golden"
// from a fresh run and prints what changed.
// Sweep goldens name a sweep instead ("sweep": "scenarios/sweeps/smoke.yaml"): the batch runs
// (one process per run) and each "checks" rule applies to that column of summary.csv for every
// run, against "golden": {run id → {column → value}}.
#pragma once

#include <string>

namespace ibvs {

struct RegressionOutcome {
  bool passed = false;
  std::string report;  ///< one line per check
};

/// Runs the golden file's scenario into out_dir and checks it (update: record new goldens).
RegressionOutcome RunRegression(const std::string& golden_path, const std::string& out_dir,
                                bool update);

}  // namespace ibvs
