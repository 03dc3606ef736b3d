// The checks of the regression gate: named tolerances and the rules a golden file applies to a
// metric (the golden file format and the runner are in regress/regression.hpp).
//
// Inputs are JSON values as they appear in metrics.json (or a summary.csv cell parsed as JSON);
// the output of a check is "" when it passes, else why not. Parsing validates up front, so a
// bad golden file is reported (GoldenError, exit 2) before anything is simulated.
//
// Rules (one kind per metric):
//   {"equals": V}                  actual == V; V = "golden" means the recorded golden value
//   {"near": "golden", "tol": T}   |actual − golden| ≤ bound_T(golden), element-wise for lists,
//                                  null only equals null
//   {"max": B} / {"min": B}        absolute bounds (both may be given)
//   {"abs_max": B}                 |x| ≤ B for x, or for every element of a list
//
// Named tolerance T = {"abs": a, "rel": r} (either may be left out, = 0):
//   bound_T(g) = max(a, r·|g|)
// The relative part keeps a tolerance meaningful across metrics of different size; the
// absolute part is the floor for goldens at or near zero. The gate's rule (tests/regression/
// README.md, enforced by tests/unit/regress): for every recorded golden g ≠ 0 under `near`,
// 2g and g/2 fail, i.e. a < |g|/2 and r < 1/2; for g = 0 one unit off fails (a < 1).
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>

namespace ibvs::regress {

using Json = nlohmann::ordered_json;

/// An invalid golden or tolerance file; the message names the file, the key and what was
/// expected (`ibvs regress` exits 2).
struct GoldenError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// A named tolerance of `near`: |actual − golden| ≤ max(abs, rel·|golden|).
struct Tolerance {
  std::string name;
  double abs = 0.0;  ///< floor, in the metric's unit
  double rel = 0.0;  ///< fraction of |golden|
  std::string what;  ///< which metrics it is for (documentation)

  /// The allowed |actual − golden| for this golden value.
  double Bound(double golden) const;
};

using ToleranceTable = std::map<std::string, Tolerance>;

/// Parses a tolerance table {"name": {"abs": a, "rel": r, "what": "..."}, ...}; `file` names
/// the source in errors.
ToleranceTable ParseTolerances(const Json& table, const std::string& file);

/// Reads and parses a tolerance file (tests/regression/tolerances.json).
ToleranceTable LoadTolerances(const std::string& path);

/// One parsed check rule.
struct Rule {
  enum class Kind { kEquals, kNear, kBounds, kAbsMax };
  Kind kind = Kind::kEquals;
  Json equals;                 ///< kEquals: the wanted value (unless equals_golden)
  bool equals_golden = false;  ///< kEquals: compare with the golden value
  Tolerance tol;               ///< kNear
  std::optional<double> min;   ///< kBounds
  std::optional<double> max;   ///< kBounds
  double abs_max = 0.0;        ///< kAbsMax

  /// True when the rule compares with a recorded golden value.
  bool UsesGolden() const { return kind == Kind::kNear || equals_golden; }
};

/// Parses the rule of metric `key`; tolerance names are looked up in `tolerances`. Throws
/// GoldenError naming `file`, the key and the expected form.
Rule ParseRule(const std::string& key, const Json& rule, const ToleranceTable& tolerances,
               const std::string& file);

/// Applies a rule: "" when `actual` passes, else why not (`golden` is used by equals "golden"
/// and near).
std::string CheckMetric(const Rule& rule, const Json& actual, const Json& golden);

}  // namespace ibvs::regress
