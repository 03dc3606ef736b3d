#include "regress/regression.hpp"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "batch/batch.hpp"
#include "batch/summary.hpp"
#include "sim/run.hpp"

namespace ibvs::regress {
namespace {

std::string Fmt(const Json& v) { return v.dump(); }

Json ReadJson(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw GoldenError(path + ": cannot read");
  try {
    return Json::parse(in);
  } catch (const Json::exception& e) {
    throw GoldenError(path + ": invalid JSON: " + e.what());
  }
}

std::string RequireString(const Json& g, const char* key, const std::string& file) {
  if (!g[key].is_string()) throw GoldenError(file + ": '" + key + "' must be a string");
  return g[key].get<std::string>();
}

/// A recorded value that `near` can compare with: a number, null, or a list of them.
bool NearComparable(const Json& v) {
  if (v.is_array()) {
    return std::all_of(v.begin(), v.end(),
                       [](const Json& e) { return e.is_number() || e.is_null(); });
  }
  return v.is_number() || v.is_null();
}

/// A recorded value (`label`: metric, or run id.column) must suit its rule.
void CheckGoldenValue(const std::string& file, const std::string& label, const Rule& rule,
                      const Json& value) {
  if (rule.kind == Rule::Kind::kNear && !NearComparable(value)) {
    throw GoldenError(file + ": golden '" + label + "' = " + Fmt(value) +
                      ": a 'near' check needs a number, null or a list of numbers");
  }
}

}  // namespace

std::string RepositoryPath(const std::string& path) {
  const std::filesystem::path p(path);
  return p.is_absolute() ? path : (std::filesystem::path(IBVS_SOURCE_DIR) / p).string();
}

GoldenFile LoadGoldenFile(const std::string& path) {
  GoldenFile f;
  f.path = path;
  f.raw = ReadJson(path);
  const Json& g = f.raw;
  if (!g.is_object()) throw GoldenError(path + ": expected a JSON object");
  for (const auto& [k, v] : g.items()) {
    (void)v;
    static const char* const kKeys[] = {"description", "scenario", "sweep", "overrides",
                                        "tolerances",  "checks",   "golden"};
    if (std::none_of(std::begin(kKeys), std::end(kKeys), [&](const char* a) { return k == a; })) {
      throw GoldenError(path + ": unknown key '" + k +
                        "' (expected description, scenario or sweep, overrides, tolerances, "
                        "checks, golden)");
    }
  }
  if (g.contains("scenario") == g.contains("sweep")) {
    throw GoldenError(path + ": expected exactly one of 'scenario' and 'sweep'");
  }
  if (g.contains("scenario")) f.scenario = RequireString(g, "scenario", path);
  if (g.contains("sweep")) f.sweep = RequireString(g, "sweep", path);
  if (g.contains("overrides")) {
    if (!f.sweep.empty()) {
      throw GoldenError(path + ": 'overrides' apply to a scenario; a sweep sets its own");
    }
    if (!g["overrides"].is_array()) {
      throw GoldenError(path + ": 'overrides' must be a list of \"key=value\" strings");
    }
    for (const Json& o : g["overrides"]) {
      if (!o.is_string()) {
        throw GoldenError(path + ": 'overrides' must be a list of \"key=value\" strings, got " +
                          Fmt(o));
      }
      f.overrides.push_back(o.get<std::string>());
    }
  }

  // The shared tolerance file, relative to the golden file.
  if (g.contains("tolerances")) {
    if (!g["tolerances"].is_string()) {
      throw GoldenError(path +
                        ": 'tolerances' must be the path of the shared tolerance file, relative "
                        "to this file (\"../tolerances.json\"); tolerances are not repeated per "
                        "golden file");
    }
    f.tolerance_file =
        (std::filesystem::path(path).parent_path() / g["tolerances"].get<std::string>()).string();
    try {
      f.tolerances = LoadTolerances(f.tolerance_file);
    } catch (const GoldenError& e) {
      throw GoldenError(path + ": 'tolerances': " + e.what());
    }
  }

  // The checks.
  if (!g.contains("checks") || !g["checks"].is_object() || g["checks"].empty()) {
    throw GoldenError(path + ": 'checks' must be a non-empty object {metric: rule}");
  }
  for (const auto& [key, rule] : g["checks"].items()) {
    if (rule.is_object() && rule.contains("near") && f.tolerance_file.empty()) {
      throw GoldenError(path + ": check '" + key +
                        "' uses a tolerance but the file names no 'tolerances' file "
                        "(\"tolerances\": \"../tolerances.json\")");
    }
    f.checks.emplace_back(key, ParseRule(key, rule, f.tolerances, path));
  }

  // Recorded values, where present, must suit their checks.
  f.golden = g.value("golden", Json::object());
  if (!f.golden.is_object()) throw GoldenError(path + ": 'golden' must be an object");
  for (const auto& [key, rule] : f.checks) {
    if (f.sweep.empty()) {
      if (f.golden.contains(key)) CheckGoldenValue(path, key, rule, f.golden[key]);
      continue;
    }
    for (const auto& [id, row] : f.golden.items()) {
      if (!row.is_object()) {
        throw GoldenError(path + ": golden run '" + id + "' must be an object {column: value}");
      }
      if (row.contains(key)) CheckGoldenValue(path, id + "." + key, rule, row[key]);
    }
  }
  return f;
}

namespace {

/// Sweep goldens: run the batch, then check every run's summary.csv columns.
RegressionOutcome RunSweepRegression(GoldenFile& f, const std::string& out_dir, bool update) {
  batch::BatchOptions bo;
  bo.sweep_path = RepositoryPath(f.sweep);
  bo.out_dir = out_dir;
  std::filesystem::remove_all(out_dir);  // a fresh batch, not a resumed one
  if (batch::RunBatchCommand(bo) != 0) {
    throw std::runtime_error(f.path + ": the batch of '" + bo.sweep_path + "' had failed runs");
  }
  const std::vector<batch::CsvRow> rows =
      batch::ParseCsv(batch::ReadFile(std::filesystem::path(out_dir) / "summary.csv"));
  const batch::CsvRow& header = rows.at(0);
  // The summary as JSON: id → {column → value}; numbers where the cell parses as one.
  Json runs = Json::object();
  for (size_t r = 1; r < rows.size(); ++r) {
    Json row = Json::object();
    for (size_t c = 1; c < header.size() && c < rows[r].size(); ++c) {
      const std::string& cell = rows[r][c];
      char* end = nullptr;
      const double v = std::strtod(cell.c_str(), &end);
      if (cell.empty())
        row[header[c]] = nullptr;
      else if (cell == "true" || cell == "false")
        row[header[c]] = cell == "true";
      else if (end && *end == '\0')
        row[header[c]] = v;
      else
        row[header[c]] = cell;
    }
    runs[rows[r][0]] = row;
  }
  RegressionOutcome out;
  std::ostringstream rep;
  if (update) {
    for (const auto& [id, row] : runs.items()) {
      for (const auto& [col, rule] : f.checks) {
        (void)rule;
        const Json before = f.golden.contains(id) ? f.golden[id].value(col, Json()) : Json();
        if (before != row.value(col, Json())) {
          rep << "  CHANGED  " << id << "." << col << ": " << Fmt(before) << " -> "
              << Fmt(row.value(col, Json())) << "\n";
        }
      }
    }
    f.raw["golden"] = runs;
    std::ofstream o(f.path);
    o << f.raw.dump(2) << "\n";
    if (!o) throw std::runtime_error(f.path + ": cannot write");
    out.passed = true;
    out.report = rep.str().empty() ? "  (no changes)\n" : rep.str();
    return out;
  }
  out.passed = true;
  if (f.golden.size() != runs.size()) {
    out.passed = false;
    rep << "  FAIL  " << runs.size() << " runs, golden has " << f.golden.size() << "\n";
  }
  for (const auto& [id, row] : runs.items()) {
    for (const auto& [col, rule] : f.checks) {
      const Json gold = f.golden.contains(id) ? f.golden[id].value(col, Json()) : Json();
      const std::string why = CheckMetric(rule, row.value(col, Json()), gold);
      if (!why.empty()) {
        rep << "  FAIL  " << id << "." << col << " = " << Fmt(row.value(col, Json())) << "  ("
            << why << ")\n";
        out.passed = false;
      }
    }
  }
  rep << "  " << runs.size() << " runs x " << f.checks.size() << " checks"
      << (out.passed ? ", all ok" : "") << "\n";
  out.report = rep.str();
  return out;
}

}  // namespace

RegressionOutcome RunRegression(const std::string& golden_path, const std::string& out_dir,
                                bool update) {
  GoldenFile f = LoadGoldenFile(golden_path);
  if (!update) {  // checking needs every value the checks compare with
    for (const auto& [key, rule] : f.checks) {
      if (f.sweep.empty() && rule.UsesGolden() && !f.golden.contains(key)) {
        throw GoldenError(golden_path + ": check '" + key +
                          "' compares with a golden value, but 'golden' has no '" + key +
                          "' (record it with --update)");
      }
    }
  }
  if (!f.sweep.empty()) return RunSweepRegression(f, out_dir, update);

  // Run the scenario.
  RunOptions opt;
  opt.out_dir = out_dir;
  const RunResult run = RunScenario(LoadScenarioFile(RepositoryPath(f.scenario), f.overrides), opt);
  const Json metrics = Json::parse(run.metrics_json);
  for (const auto& [key, rule] : f.checks) {
    (void)rule;
    if (!metrics.contains(key)) {
      throw GoldenError(golden_path + ": check '" + key + "': metrics.json has no '" + key +
                        "' (expected a metric name, src/sim/metrics.hpp)");
    }
  }

  RegressionOutcome out;
  std::ostringstream rep;
  if (update) {
    // Record the checked metrics; report what changed.
    Json fresh = Json::object();
    for (const auto& [key, rule] : f.checks) {
      (void)rule;
      fresh[key] = metrics[key];
      const Json old = f.golden.value(key, Json());
      rep << (old == fresh[key] ? "  same     " : "  CHANGED  ") << key << ": " << Fmt(old)
          << " -> " << Fmt(fresh[key]) << "\n";
    }
    f.raw["golden"] = fresh;
    std::ofstream o(golden_path);
    o << f.raw.dump(2) << "\n";
    if (!o) throw std::runtime_error(golden_path + ": cannot write");
    out.passed = true;
    out.report = rep.str();
    return out;
  }
  out.passed = true;
  for (const auto& [key, rule] : f.checks) {
    const std::string why = CheckMetric(rule, metrics[key], f.golden.value(key, Json()));
    rep << (why.empty() ? "  ok    " : "  FAIL  ") << key << " = " << Fmt(metrics[key])
        << (why.empty() ? "" : "  (" + why + ")") << "\n";
    out.passed = out.passed && why.empty();
  }
  out.report = rep.str();
  return out;
}

}  // namespace ibvs::regress
