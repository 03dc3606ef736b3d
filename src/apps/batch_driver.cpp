// ibvs_batch_driver — `batch` and `merge` with the flags of build/ibvs, plus --ibvs PATH for the
// binary whose `run` subcommand executes each run (build/ibvs spawns itself instead).
//
//   ibvs_batch_driver --ibvs build/ibvs batch SWEEP.yaml --out DIR [--jobs N] [--shard i/n]
//   ibvs_batch_driver merge DIR... --out DIR
#include <CLI/CLI.hpp>

#include "batch/batch.hpp"
#include "batch/batch_cli.hpp"

int main(int argc, char** argv) {
  CLI::App app{"ibvs_batch_driver: the batch and merge subcommands of ibvs, stand-alone"};
  app.require_subcommand(1);
  ibvs::batch::BatchOptions batch;
  ibvs::batch::MergeOptions merge;
  app.add_option("--ibvs", batch.ibvs_executable, "The ibvs binary that executes the runs")
      ->check(CLI::ExistingFile);
  CLI::App* b = ibvs::batch::AddBatchSubcommand(app, batch);
  CLI::App* m = ibvs::batch::AddMergeSubcommand(app, merge);
  CLI11_PARSE(app, argc, argv);
  if (*b) {
    if (batch.ibvs_executable.empty()) {
      std::fprintf(stderr, "ibvs_batch_driver: --ibvs PATH is required for batch\n");
      return 2;
    }
    return ibvs::batch::RunBatchCommand(batch);
  }
  if (*m) return ibvs::batch::MergeCommand(merge.dirs, merge.out);
  return 0;
}
