#include "regress/regression.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "batch/batch.hpp"
#include "batch/summary.hpp"
#include "io/run_log.hpp"

namespace ibvs {
namespace {

using Json = nlohmann::ordered_json;

Json ReadJson(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot read");
  try {
    return Json::parse(in);
  } catch (const Json::exception& e) {
    throw std::runtime_error(path + ": invalid JSON: " + e.what());
  }
}

std::string Fmt(const Json& v) { return v.dump(); }

/// One check: returns "" when it passes, else why not.
std::string Check(const std::string& key, const Json& rule, const Json& actual, const Json& golden,
                  const Json& tolerances, const std::string& file) {
  auto number = [&](const Json& v, const char* what) {
    if (!v.is_number())
      throw std::runtime_error(file + ": check '" + key + "': " + what + " is not a number");
    return v.get<double>();
  };
  if (rule.contains("equals")) {
    const Json want = rule["equals"] == "golden" ? golden : rule["equals"];
    return actual == want ? "" : "expected " + Fmt(want);
  }
  if (rule.contains("near")) {
    const std::string tname = rule.value("tol", "");
    if (!tolerances.contains(tname))
      throw std::runtime_error(file + ": check '" + key + "': unknown tolerance '" + tname + "'");
    const double tol = number(tolerances[tname], "tolerance");
    if (actual.is_null() || golden.is_null())
      return actual == golden ? "" : "expected " + Fmt(golden);
    if (actual.is_array() || golden.is_array()) {  // element by element, same length
      if (!actual.is_array() || !golden.is_array() || actual.size() != golden.size()) {
        return "expected " + std::to_string(golden.size()) + " elements like " + Fmt(golden);
      }
      for (size_t i = 0; i < actual.size(); ++i) {
        const std::string why = Check(key, rule, actual[i], golden[i], tolerances, file);
        if (!why.empty()) return "element " + std::to_string(i) + ": " + why;
      }
      return "";
    }
    const double d = std::fabs(number(actual, "metric") - number(golden, "golden"));
    char buf[160];
    std::snprintf(buf, sizeof buf, "|%s - golden %s| = %.4g > %s = %.4g", Fmt(actual).c_str(),
                  Fmt(golden).c_str(), d, tname.c_str(), tol);
    return d <= tol ? "" : buf;
  }
  if (rule.contains("max") || rule.contains("min")) {
    if (actual.is_null()) return "is null";
    const double a = number(actual, "metric");
    if (rule.contains("max") && a > number(rule["max"], "max"))
      return "exceeds " + Fmt(rule["max"]);
    if (rule.contains("min") && a < number(rule["min"], "min")) return "below " + Fmt(rule["min"]);
    return "";
  }
  if (rule.contains("abs_max")) {
    const double bound = number(rule["abs_max"], "abs_max");
    const Json list = actual.is_array() ? actual : Json::array({actual});
    for (const Json& v : list) {
      if (v.is_null() || std::fabs(number(v, "metric")) > bound)
        return "an element exceeds " + Fmt(rule["abs_max"]);
    }
    return "";
  }
  throw std::runtime_error(file + ": check '" + key +
                           "': expected equals, near, max, min or abs_max");
}

}  // namespace

namespace {

/// Sweep goldens: run the batch, then check every run's summary.csv columns.
RegressionOutcome RunSweepRegression(Json g, const std::string& golden_path,
                                     const std::string& out_dir, bool update) {
  batch::BatchOptions bo;
  bo.sweep_path = std::string(IBVS_SOURCE_DIR) + "/" + g["sweep"].get<std::string>();
  bo.out_dir = out_dir;
  std::filesystem::remove_all(out_dir);  // a fresh batch, not a resumed one
  if (batch::RunBatchCommand(bo) != 0) {
    throw std::runtime_error(golden_path + ": the batch of '" + bo.sweep_path +
                             "' had failed runs");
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
    const Json old = g.value("golden", Json::object());
    for (const auto& [id, row] : runs.items()) {
      for (const auto& [col, rule] : g["checks"].items()) {
        (void)rule;
        const Json before = old.contains(id) ? old[id].value(col, Json()) : Json();
        if (before != row.value(col, Json())) {
          rep << "  CHANGED  " << id << "." << col << ": " << Fmt(before) << " -> "
              << Fmt(row.value(col, Json())) << "\n";
        }
      }
    }
    g["golden"] = runs;
    std::ofstream o(golden_path);
    o << g.dump(2) << "\n";
    if (!o) throw std::runtime_error(golden_path + ": cannot write");
    out.passed = true;
    out.report = rep.str().empty() ? "  (no changes)\n" : rep.str();
    return out;
  }
  out.passed = true;
  const Json golden = g.value("golden", Json::object());
  const Json tolerances = g.value("tolerances", Json::object());
  if (golden.size() != runs.size()) {
    out.passed = false;
    rep << "  FAIL  " << runs.size() << " runs, golden has " << golden.size() << "\n";
  }
  for (const auto& [id, row] : runs.items()) {
    for (const auto& [col, rule] : g["checks"].items()) {
      const Json gold = golden.contains(id) ? golden[id].value(col, Json()) : Json();
      const std::string why =
          Check(col, rule, row.value(col, Json()), gold, tolerances, golden_path);
      if (!why.empty()) {
        rep << "  FAIL  " << id << "." << col << " = " << Fmt(row.value(col, Json())) << "  ("
            << why << ")\n";
        out.passed = false;
      }
    }
  }
  rep << "  " << runs.size() << " runs x " << g["checks"].size() << " checks"
      << (out.passed ? ", all ok" : "") << "\n";
  out.report = rep.str();
  return out;
}

}  // namespace

RegressionOutcome RunRegression(const std::string& golden_path, const std::string& out_dir,
                                bool update) {
  Json g = ReadJson(golden_path);
  if (g.contains("sweep")) return RunSweepRegression(g, golden_path, out_dir, update);
  for (const char* k : {"scenario", "checks"}) {
    if (!g.contains(k)) throw std::runtime_error(golden_path + ": missing key '" + k + "'");
  }
  std::vector<std::string> overrides;
  for (const Json& o : g.value("overrides", Json::array()))
    overrides.push_back(o.get<std::string>());
  const std::string scenario_path =
      std::string(IBVS_SOURCE_DIR) + "/" + g["scenario"].get<std::string>();

  // Run the scenario.
  RunOptions opt;
  opt.out_dir = out_dir;
  const RunResult run = RunScenario(LoadScenarioFile(scenario_path, overrides), opt);
  const Json metrics = Json::parse(run.metrics_json);

  RegressionOutcome out;
  std::ostringstream rep;
  const Json golden = g.value("golden", Json::object());
  if (update) {
    // Record the checked metrics; report what changed.
    Json fresh = Json::object();
    for (const auto& [key, rule] : g["checks"].items()) {
      (void)rule;
      fresh[key] = metrics.value(key, Json());
      const Json old = golden.value(key, Json());
      rep << (old == fresh[key] ? "  same     " : "  CHANGED  ") << key << ": " << Fmt(old)
          << " -> " << Fmt(fresh[key]) << "\n";
    }
    g["golden"] = fresh;
    std::ofstream o(golden_path);
    o << g.dump(2) << "\n";
    if (!o) throw std::runtime_error(golden_path + ": cannot write");
    out.passed = true;
    out.report = rep.str();
    return out;
  }
  out.passed = true;
  const Json tolerances = g.value("tolerances", Json::object());
  for (const auto& [key, rule] : g["checks"].items()) {
    if (!metrics.contains(key))
      throw std::runtime_error(golden_path + ": metrics.json has no '" + key + "'");
    const std::string why =
        Check(key, rule, metrics[key], golden.value(key, Json()), tolerances, golden_path);
    rep << (why.empty() ? "  ok    " : "  FAIL  ") << key << " = " << Fmt(metrics[key])
        << (why.empty() ? "" : "  (" + why + ")") << "\n";
    out.passed = out.passed && why.empty();
  }
  out.report = rep.str();
  return out;
}

}  // namespace ibvs
