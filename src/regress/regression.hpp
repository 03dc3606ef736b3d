// Regression gate: a golden file names a scenario (plus overrides, e.g. a reduced-resolution
// camera with the same field of view), the metrics recorded from it, and the checks that
// define "the controller still works"; `near` checks use named tolerances kept in one shared
// file (tests/regression/tolerances.json; rules and tolerance form in regress/check.hpp).
//
// Golden file (JSON):
//   { "description": "...",
//     "scenario": "scenarios/thesis/nmpc.yaml",          // relative to the repository root,
//                                                         // or an absolute path
//     "overrides": ["camera.width=700", ...],
//     "tolerances": "../tolerances.json",                 // relative to this file
//     "checks": {                                          // metric → rule
//       "converged":              {"equals": "golden"},
//       "convergence_time_s":     {"near": "golden", "tol": "time_s"},
//       "max_abs_roll_cmd_rad":   {"max": 0.100001},       // an absolute bound
//       "min_fov_margin_px":      {"min": 0},
//       "final_feature_error":    {"abs_max": 0.02} },     // every element of a list
//     "golden": { <metrics.json values recorded by --update> } }
// `ibvs regress FILE` runs and checks (exit 1 on any failure); `--update` rewrites "golden"
// from a fresh run and prints what changed. A malformed file throws GoldenError (exit 2)
// before anything runs.
// Sweep goldens name a sweep instead ("sweep": "scenarios/sweeps/smoke.yaml"): the batch runs
// (one process per run) and each "checks" rule applies to that column of summary.csv for every
// run, against "golden": {run id → {column → value}}.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "regress/check.hpp"

namespace ibvs::regress {

/// A golden file, parsed and validated.
struct GoldenFile {
  std::string path;
  std::string scenario;  ///< scenario as written (RepositoryPath), or "" for a sweep golden
  std::string sweep;     ///< sweep file as written (RepositoryPath), or ""
  std::vector<std::string> overrides;
  std::string tolerance_file;  ///< resolved path ("" when no check uses a tolerance)
  ToleranceTable tolerances;
  std::vector<std::pair<std::string, Rule>> checks;  ///< in file order
  Json golden;  ///< scenario: {metric → value}; sweep: {run id → {column → value}}
  Json raw;     ///< the file as read (rewritten with new goldens by --update)
};

/// A golden file's "scenario" or "sweep" path as a file name: an absolute path as it is, a
/// relative one from the repository root (IBVS_SOURCE_DIR).
std::string RepositoryPath(const std::string& path);

/// Reads and validates a golden file and the tolerance file it names (GoldenError naming the
/// file, the key and the expectation). Recorded golden values are type-checked where present.
GoldenFile LoadGoldenFile(const std::string& path);

struct RegressionOutcome {
  bool passed = false;
  std::string report;  ///< one line per check
};

/// Runs the golden file's scenario into out_dir and checks it (update: record new goldens).
RegressionOutcome RunRegression(const std::string& golden_path, const std::string& out_dir,
                                bool update);

}  // namespace ibvs::regress
