#include "batch/summary.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

namespace ibvs::batch {
namespace fs = std::filesystem;

const std::vector<std::string>& SummaryMetricKeys() {
  static const std::vector<std::string> keys{
      "converged", "convergence_time_s", "final_position_error_m", "final_yaw_error_rad",
      "min_fov_margin_px", "frames_target_lost", "solver_failures",
      // The outcome taxonomy (empty for a run whose metrics.json predates it).
      "outcome", "success", "impacts", "min_altitude_m", "max_speed_mps", "time_target_lost_s",
      "reacquisitions", "settle_time_s",
      // Lost frames by cause (empty for a run whose metrics.json predates them).
      "frames_target_lost_outside_image", "frames_target_lost_small_discs",
      "frames_target_lost_in_image",
      // Loss events (empty for a run whose metrics.json predates them).
      "loss_events", "max_reacquisitions_per_loss_event"};
  return keys;
}

const std::vector<std::string>& TimingMetricKeys() {
  static const std::vector<std::string> keys{"wall_time_s", "realtime_factor"};
  return keys;
}

CsvRow SummaryHeader(const Sweep& sweep) {
  CsvRow h{"id"};
  h.insert(h.end(), sweep.varying_keys.begin(), sweep.varying_keys.end());
  h.push_back("status");
  h.insert(h.end(), SummaryMetricKeys().begin(), SummaryMetricKeys().end());
  return h;
}

CsvRow TimingHeader() {
  CsvRow h{"id"};
  h.insert(h.end(), TimingMetricKeys().begin(), TimingMetricKeys().end());
  return h;
}

namespace {

std::string ValueText(const nlohmann::json& j, const std::string& key) {
  const auto it = j.find(key);
  if (it == j.end() || it->is_null()) return "";
  if (it->is_string()) return it->get<std::string>();
  return it->dump();  // bools as true/false, numbers in their shortest round-trip form
}

nlohmann::json ParseMetrics(const std::string& text) {
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(std::string("metrics.json is not valid JSON: ") + e.what());
  }
}

CsvRow MetricRow(const SweepRun& run, const std::string& metrics_json,
                 const std::vector<std::string>& keys, bool with_varying) {
  CsvRow row{run.id};
  if (with_varying) {
    for (const auto& kv : run.varying) row.push_back(kv.second);
  }
  if (metrics_json.empty()) {
    if (with_varying) row.push_back("failed");
    row.insert(row.end(), keys.size(), "");
    return row;
  }
  const nlohmann::json j = ParseMetrics(metrics_json);
  if (with_varying) {
    const std::string status = ValueText(j, "status");
    row.push_back(status.empty() ? "completed" : status);
  }
  for (const std::string& k : keys) row.push_back(ValueText(j, k));
  return row;
}

}  // namespace

CsvRow SummaryRow(const SweepRun& run, const std::string& metrics_json) {
  return MetricRow(run, metrics_json, SummaryMetricKeys(), true);
}

CsvRow TimingRow(const SweepRun& run, const std::string& metrics_json) {
  return MetricRow(run, metrics_json, TimingMetricKeys(), false);
}

std::string CsvLine(const CsvRow& row) {
  std::string out;
  for (size_t i = 0; i < row.size(); ++i) {
    if (i) out += ',';
    const std::string& f = row[i];
    if (f.find_first_of(",\"\n\r") == std::string::npos) {
      out += f;
      continue;
    }
    out += '"';
    for (char c : f) {
      if (c == '"') out += '"';
      out += c;
    }
    out += '"';
  }
  return out + "\n";
}

std::string CsvText(const CsvRow& header, const std::vector<CsvRow>& rows) {
  std::string out = CsvLine(header);
  for (const CsvRow& r : rows) out += CsvLine(r);
  return out;
}

std::vector<CsvRow> ParseCsv(const std::string& text) {
  std::vector<CsvRow> rows;
  CsvRow row;
  std::string field;
  bool quoted = false, any = false;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"') {
        field += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        field += c;
      }
      continue;
    }
    any = true;
    if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      row.push_back(field);
      field.clear();
    } else if (c == '\n') {
      row.push_back(field);
      rows.push_back(row);
      row.clear();
      field.clear();
      any = false;
    } else if (c != '\r') {
      field += c;
    }
  }
  if (any || !field.empty() || !row.empty()) {
    row.push_back(field);
    rows.push_back(row);
  }
  return rows;
}

std::string ManifestJson(const Sweep& sweep, int shard_index, int shard_count) {
  nlohmann::ordered_json j;
  j["format"] = 1;
  j["base"] = sweep.base_scenario;
  j["shard"] = std::to_string(shard_index) + "/" + std::to_string(shard_count);
  j["varying_keys"] = sweep.varying_keys;
  nlohmann::ordered_json runs = nlohmann::ordered_json::array();
  for (const SweepRun& r : sweep.runs) {
    runs.push_back({{"id", r.id}, {"overrides", r.overrides}});
  }
  j["runs"] = runs;
  return j.dump(2) + "\n";
}

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read '" + path.string() + "'");
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void WriteFileAtomically(const fs::path& path, const std::string& text) {
  const fs::path tmp = path.string() + ".partial." + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << text;
    out.flush();
    if (!out) {
      throw std::runtime_error("cannot write '" + tmp.string() + "': " + std::strerror(errno));
    }
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp);
    throw std::runtime_error("cannot rename '" + tmp.string() + "' to '" + path.string() +
                             "': " + ec.message());
  }
}

}  // namespace ibvs::batch
