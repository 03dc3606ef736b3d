// CLI11 wiring of `batch` and `merge` (shared by build/ibvs and ibvs_batch_driver):
//
//   CLI::App* b = ibvs::batch::AddBatchSubcommand(app, batch_options);
//   CLI::App* m = ibvs::batch::AddMergeSubcommand(app, merge_options);
//   ...CLI11_PARSE...
//   if (*b) return ibvs::batch::RunBatchCommand(batch_options);
//   if (*m) return ibvs::batch::MergeCommand(merge_options.dirs, merge_options.out);
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "batch/batch.hpp"

namespace ibvs::batch {

struct MergeOptions {
  std::vector<std::string> dirs;
  std::string out;
};

inline CLI::App* AddBatchSubcommand(CLI::App& app, BatchOptions& o) {
  CLI::App* b = app.add_subcommand(
      "batch",
      "Run every run of a sweep file in worker processes (outputs as `ibvs run`'s); resumable "
      "(runs with metrics.json are skipped); writes DIR/runs/<id>/, DIR/summary.csv, "
      "DIR/timing.csv. Exit 1 when a run failed");
  b->add_option("sweep", o.sweep_path, "Sweep YAML file (scenarios/sweeps/README.md)")->required();
  b->add_option("--out", o.out_dir, "Batch folder")->required();
  b->add_option(
       "--jobs", o.jobs,
       "Runs at a time (default " + std::to_string(DefaultJobs()) + ", from the core count)")
      ->check(CLI::Range(1, 1024));
  b->add_flag("--process-per-run", o.process_per_run,
              "Start one `ibvs run` process per run instead of reusing worker processes "
              "(slower start-up; for an ibvs binary without the worker subcommand)");
  b->add_option("--shard", "i/n: run only the runs with index % n == i (0 <= i < n)")
      ->each([&o](const std::string& text) {
        std::string error;
        if (!ParseShard(text, &o.shard_index, &o.shard_count, &error)) {
          throw CLI::ValidationError("--shard", error);
        }
      });
  return b;
}

inline CLI::App* AddMergeSubcommand(CLI::App& app, MergeOptions& o) {
  CLI::App* m = app.add_subcommand(
      "merge",
      "Combine the folders of `batch --shard` runs into one summary.csv (identical to an "
      "unsharded batch's); exit 1 when runs are missing or failed");
  m->add_option("dirs", o.dirs, "Shard folders")->required();
  m->add_option("--out", o.out, "Folder for the merged summary.csv, timing.csv, batch.json")
      ->required();
  return m;
}

}  // namespace ibvs::batch
