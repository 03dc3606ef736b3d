// Batch runner: the runs of a sweep, at most `jobs` at a time, in `jobs` long-lived worker
// processes that run many runs each (batch/worker.hpp; OSMesa contexts belong to a process, so
// parallel runs are separate processes), or one `ibvs run` process per run with
// --process-per-run; resumable, shardable; and the merge of shard outputs.
//
//   ibvs batch SWEEP.yaml --out DIR [--jobs N] [--shard i/n] [--process-per-run]
//   ibvs merge DIR... --out DIR
//
// Layout of DIR: batch.json (manifest: base scenario, shard, every run's id and overrides),
// runs/<id>/ (the run's outputs, as `ibvs run`, plus ibvs.log with its stdout and stderr),
// summary.csv (deterministic, byte-identical for the same sweep however it was run) and
// timing.csv (wall-clock columns); both written atomically (temporary file + rename) when the
// batch ends. Columns: batch/summary.hpp.
//
// Resume: a run whose runs/<id>/metrics.json exists is complete (the run writer renames
// metrics.json last) and is skipped — also one that stopped on a numerical error (status
// numerical_error: deterministic, a rerun would stop there again); any other run is
// (re)started, which clears its folder.
// A rerun must use the same sweep and shard as the manifest in DIR (else exit 2).
// Shards: --shard i/n runs the runs with index % n == i; merge combines shard folders.
//
// Concurrent batches (one writer per run folder, io/folder_lock.hpp): before a run starts, the
// batch claims its folder by taking the flock of runs/<id>/.ibvs.lock, and holds it until the
// run's process is done; the process it starts (`ibvs worker`, `ibvs run`) writes under its
// parent's claim. A run whose folder another process holds is left to it; once this batch has
// nothing else to do it waits for that lock, then finds the run complete (counted "written by
// another process") or, when its writer failed or died, runs it itself. So two batches started
// on one folder share its runs — each run written once — and both end with the same complete
// summary.csv and exit code; a third joining later only skips. Why a claim per run and not one
// lock per folder: a folder-wide lock would turn the second batch away (or make it wait for the
// whole first batch) although it could take half of the work; the run folder is also what
// `ibvs run --out` locks, so a hand-started run and a batch never write one run together. The
// batch folder's own lock (DIR/.ibvs.lock) is only held while batch.json is checked or
// written. Shards are unaffected: each shard has its own folder (the manifest pins the shard;
// scripts/slurm/README.md), and runs of different shards are different folders anyway. The
// lock files are removed when their holder is done; a killed batch leaves its lock files
// behind, unlocked, and the next writer takes them over (flock dies with its holder).
// The children get PR_SET_PDEATHSIG = SIGKILL, so killing the batch kills its runs; SIGINT or
// SIGTERM stop the runs, leave the summary unwritten and exit 130. A worker that dies during a
// run fails that run only (reported with the signal; resumable like any failed run).
//
// Exit codes: 0 every run completed; 1 some runs did not (listed on stderr; summary status
// `failed` or `numerical_error`) or, for merge, runs are missing; 2 invalid input (sweep file,
// output folder, manifest mismatch); 130 interrupted.
#pragma once

#include <string>
#include <vector>

namespace ibvs::batch {

struct BatchOptions {
  std::string sweep_path;  ///< sweep YAML file
  std::string out_dir;     ///< batch folder DIR
  int jobs = 0;            ///< parallel runs; 0 = DefaultJobs()
  int shard_index = 0;     ///< --shard i/n: runs with index % shard_count == shard_index
  int shard_count = 1;
  std::string ibvs_executable;  ///< binary spawned as `EXE worker` / `EXE run ...`; empty = self
  /// One `EXE run` process per run (the behaviour before worker processes; for an ibvs binary
  /// without the `worker` subcommand, or to rule the reuse out when debugging).
  bool process_per_run = false;
};

/// Parallel runs by default (measured on the 2-core machines: scenarios/sweeps/README.md).
int DefaultJobs();

/// Parses "i/n" (0 <= i < n); returns false and sets `error` otherwise.
bool ParseShard(const std::string& text, int* index, int* count, std::string* error);

/// `ibvs batch`: runs the sweep; prints progress on stderr. Returns the exit code.
int RunBatchCommand(const BatchOptions& options);

/// `ibvs merge`: combines shard folders into `out` (summary.csv identical to an unsharded
/// batch's, ordered by run id; timing.csv; batch.json). Returns the exit code.
int MergeCommand(const std::vector<std::string>& dirs, const std::string& out);

}  // namespace ibvs::batch
