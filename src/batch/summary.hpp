// Batch summaries: summary.csv (deterministic, one row per run), timing.csv (wall-clock
// columns, kept apart so that summary.csv is byte-identical however the batch was run:
// uninterrupted, resumed, sharded and merged) and the batch manifest batch.json.
//
// summary.csv columns: id, the swept keys (grid then random, values as YAML flow text),
// status (metrics.json's "status": completed | numerical_error; `failed` when the run left no
// metrics.json: the process failed, see runs/<id>/ibvs.log), then from metrics.json: converged,
// convergence_time_s, final_position_error_m, final_yaw_error_rad, min_fov_margin_px,
// frames_target_lost, solver_failures, then the outcome taxonomy: outcome, success, impacts,
// min_altitude_m, max_speed_mps, time_target_lost_s, reacquisitions, settle_time_s, then the
// lost frames by cause: frames_target_lost_outside_image, _small_discs, _in_image, then the loss
// events: loss_events, max_reacquisitions_per_loss_event (numbers in
// the shortest form that round-trips; empty for null, for a key metrics.json lacks and for a
// failed run). timing.csv: id, wall_time_s, realtime_factor.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "batch/sweep.hpp"

namespace ibvs::batch {

using CsvRow = std::vector<std::string>;

/// Metric columns of summary.csv, in order (keys of metrics.json).
const std::vector<std::string>& SummaryMetricKeys();
/// Metric columns of timing.csv, in order.
const std::vector<std::string>& TimingMetricKeys();

CsvRow SummaryHeader(const Sweep& sweep);
CsvRow TimingHeader();
/// A run's summary row from the text of its metrics.json; `metrics_json` empty = failed run.
/// Throws std::runtime_error when the text is not JSON.
CsvRow SummaryRow(const SweepRun& run, const std::string& metrics_json);
CsvRow TimingRow(const SweepRun& run, const std::string& metrics_json);

/// One CSV line (RFC 4180 quoting: fields with , " or a newline are quoted), "\n"-terminated.
std::string CsvLine(const CsvRow& row);
std::string CsvText(const CsvRow& header, const std::vector<CsvRow>& rows);
/// Parses RFC 4180 CSV text (as written by CsvText) into rows, header first.
std::vector<CsvRow> ParseCsv(const std::string& text);

/// The manifest written to DIR/batch.json: the base scenario, the shard and every run of the
/// sweep (id and overrides). A rerun into DIR must match it; merge checks that shards agree.
std::string ManifestJson(const Sweep& sweep, int shard_index, int shard_count);

/// The whole file, or throws std::runtime_error naming the path.
std::string ReadFile(const std::filesystem::path& path);
/// Writes `path` through a temporary file in the same folder and a rename.
void WriteFileAtomically(const std::filesystem::path& path, const std::string& text);

}  // namespace ibvs::batch
