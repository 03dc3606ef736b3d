// Summary rows and CSV, merge of shard folders (byte-identical to the unsharded summary), and
// the batch runner itself with a stand-in `ibvs` (a shell script that writes metrics.json):
// failures, resume, shards, manifest mismatch.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>

#include "batch/batch.hpp"
#include "batch/summary.hpp"
#include "batch/sweep.hpp"

namespace ibvs::batch {
namespace {
namespace fs = std::filesystem;

const std::string kBase = std::string(IBVS_SOURCE_DIR) + "/scenarios/thesis/nmpc.yaml";

const char* const kMetrics = R"({
  "converged": true, "convergence_time_s": 1.53, "final_feature_error": [0.001, 0, 0, 0],
  "final_position_error_m": 0.012345678901234567, "final_yaw_error_rad": -0.0021,
  "min_fov_margin_px": null, "frames_target_lost": 3, "solver_failures": 0,
  "wall_time_s": 0.25, "realtime_factor": 8.0
})";

const char* const kOutcomeMetrics = R"({
  "status": "completed", "converged": false, "convergence_time_s": null,
  "final_position_error_m": 1.9, "final_yaw_error_rad": 0.1, "min_fov_margin_px": -20.5,
  "frames_target_lost": 12, "solver_failures": 0, "outcome": "crashed", "success": false,
  "impacts": 2, "min_altitude_m": 0.002, "max_speed_mps": 3.25, "time_target_lost_s": 1.5,
  "reacquisitions": 1, "settle_time_s": null, "frames_target_lost_outside_image": 9,
  "frames_target_lost_small_discs": 0, "frames_target_lost_in_image": 3,
  "loss_events": 2, "max_reacquisitions_per_loss_event": 1,
  "stop_reason": "crash: ground contact at t=1.23 s"
})";

Sweep TwoKeySweep() {
  return ParseSweep("base: " + kBase +
                        "\ngrid:\n  controller.type: [nmpc, empc]\n"
                        "  initial.position_ned: [[-1, -0.6, -3], [0.5, 0.4, -2.5]]\n",
                    "t.yaml", "");
}

fs::path Work(const std::string& name) {
  const fs::path p = fs::path(IBVS_TEST_BATCH_DIR) / name;
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

void Write(const fs::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary) << text;
}

TEST(Summary, HeaderAndRowFromMetrics) {
  const Sweep s = TwoKeySweep();
  EXPECT_EQ(SummaryHeader(s), (CsvRow{"id",
                                      "controller.type",
                                      "initial.position_ned",
                                      "status",
                                      "converged",
                                      "convergence_time_s",
                                      "final_position_error_m",
                                      "final_yaw_error_rad",
                                      "min_fov_margin_px",
                                      "frames_target_lost",
                                      "solver_failures",
                                      "outcome",
                                      "success",
                                      "impacts",
                                      "min_altitude_m",
                                      "max_speed_mps",
                                      "time_target_lost_s",
                                      "reacquisitions",
                                      "settle_time_s",
                                      "frames_target_lost_outside_image",
                                      "frames_target_lost_small_discs",
                                      "frames_target_lost_in_image",
                                      "loss_events",
                                      "max_reacquisitions_per_loss_event"}));
  // metrics.json without the outcome keys (written before the taxonomy): empty fields.
  const CsvRow row = SummaryRow(s.runs[1], kMetrics);
  EXPECT_EQ(row, (CsvRow{"r0001",
                         "nmpc",
                         "[0.5, 0.4, -2.5]",
                         "completed",
                         "true",
                         "1.53",
                         "0.012345678901234567",
                         "-0.0021",
                         "",
                         "3",
                         "0",
                         "",
                         "",
                         "",
                         "",
                         "",
                         "",
                         "",
                         "",
                         "",
                         "",
                         "",
                         "",
                         ""}));
  // With the outcome keys: strings bare, bools true/false, numbers round-trip, null empty.
  const CsvRow outcome = SummaryRow(s.runs[1], kOutcomeMetrics);
  EXPECT_EQ(
      CsvRow(outcome.begin() + 11, outcome.end()),
      (CsvRow{"crashed", "false", "2", "0.002", "3.25", "1.5", "1", "", "9", "0", "3", "2", "1"}));
  // A failed run: its overrides, status failed, no metrics.
  const CsvRow failed = SummaryRow(s.runs[2], "");
  EXPECT_EQ(failed, (CsvRow{"r0002",  "empc", "[-1, -0.6, -3]",
                            "failed", "",     "",
                            "",       "",     "",
                            "",       "",     "",
                            "",       "",     "",
                            "",       "",     "",
                            "",       "",     "",
                            "",       "",     ""}));
  EXPECT_EQ(TimingHeader(), (CsvRow{"id", "wall_time_s", "realtime_factor"}));
  EXPECT_EQ(TimingRow(s.runs[1], kMetrics), (CsvRow{"r0001", "0.25", "8.0"}));
  EXPECT_THROW(SummaryRow(s.runs[0], "{not json"), std::runtime_error);
  // A run stopped by a numerical health check has metrics.json with its status.
  EXPECT_EQ(SummaryRow(s.runs[0], R"({"status": "numerical_error", "converged": false})")[3],
            "numerical_error");
}

TEST(Summary, CsvQuotingRoundTrips) {
  const CsvRow row{"r0000", "[-1, -0.6, -3]", "say \"hi\"", "", "plain"};
  EXPECT_EQ(CsvLine(row), "r0000,\"[-1, -0.6, -3]\",\"say \"\"hi\"\"\",,plain\n");
  const std::string text = CsvText({"a", "b", "c", "d", "e"}, {row, row});
  const std::vector<CsvRow> back = ParseCsv(text);
  ASSERT_EQ(back.size(), 3u);
  EXPECT_EQ(back[1], row);
  EXPECT_EQ(back[2], row);
  EXPECT_EQ(CsvText(back[0], {back[1], back[2]}), text);
}

/// A batch folder as RunBatchCommand leaves it, for the rows of shard i/n.
void FakeShard(const fs::path& dir, const Sweep& s, int i, int n, int failed_index = -1) {
  fs::create_directories(dir);
  Write(dir / "batch.json", ManifestJson(s, i, n));
  std::vector<CsvRow> rows, timing;
  for (const SweepRun& r : s.runs) {
    if (r.index % n != i) continue;
    rows.push_back(SummaryRow(r, r.index == failed_index ? "" : kMetrics));
    timing.push_back(TimingRow(r, kMetrics));
  }
  Write(dir / "summary.csv", CsvText(SummaryHeader(s), rows));
  Write(dir / "timing.csv", CsvText(TimingHeader(), timing));
}

TEST(Merge, ShardsGiveTheUnshardedSummaryByteForByte) {
  const Sweep s = TwoKeySweep();
  const fs::path w = Work("merge_ok");
  FakeShard(w / "all", s, 0, 1);
  FakeShard(w / "shard_0", s, 0, 3);
  FakeShard(w / "shard_1", s, 1, 3);
  FakeShard(w / "shard_2", s, 2, 3);
  // Folder order does not matter: rows are ordered by run id.
  ASSERT_EQ(
      MergeCommand({(w / "shard_2").string(), (w / "shard_0").string(), (w / "shard_1").string()},
                   (w / "merged").string()),
      0);
  EXPECT_EQ(ReadFile(w / "merged" / "summary.csv"), ReadFile(w / "all" / "summary.csv"));
  EXPECT_EQ(ReadFile(w / "merged" / "timing.csv"), ReadFile(w / "all" / "timing.csv"));
  // Merging a shard twice (identical rows) is harmless.
  EXPECT_EQ(MergeCommand({(w / "shard_0").string(), (w / "shard_0").string(),
                          (w / "shard_1").string(), (w / "shard_2").string()},
                         (w / "merged2").string()),
            0);
  EXPECT_EQ(ReadFile(w / "merged2" / "summary.csv"), ReadFile(w / "all" / "summary.csv"));
}

TEST(Merge, MissingShardOrFailedRunExitsOneDifferentSweepTwo) {
  const Sweep s = TwoKeySweep();
  const fs::path w = Work("merge_bad");
  FakeShard(w / "shard_0", s, 0, 2);
  FakeShard(w / "shard_1", s, 1, 2);
  EXPECT_EQ(MergeCommand({(w / "shard_0").string()}, (w / "m1").string()), 1);
  EXPECT_EQ(ParseCsv(ReadFile(w / "m1" / "summary.csv")).size(), 1u + 2u);  // rows it has
  FakeShard(w / "shard_1_failed", s, 1, 2, 3);
  EXPECT_EQ(MergeCommand({(w / "shard_0").string(), (w / "shard_1_failed").string()},
                         (w / "m4").string()),
            1);
  const Sweep other =
      ParseSweep("base: " + kBase + "\ngrid: {duration_s: [1, 2, 3, 4]}\n", "o.yaml", "");
  FakeShard(w / "other", other, 1, 2);
  EXPECT_EQ(MergeCommand({(w / "shard_0").string(), (w / "other").string()}, (w / "m2").string()),
            2);
  EXPECT_EQ(MergeCommand({(w / "shard_0").string(), (w / "nope").string()}, (w / "m3").string()),
            2);
}

/// A stand-in for `ibvs run`: writes metrics.json into --out (all that the runner reads) and
/// appends the run folder to calls.txt. controller.type=empc fails (exit 3, no metrics.json)
/// while the file fail_empc exists; controller.type=nmpc with duration_s=3 stops with a
/// numerical error (metrics.json with that status, exit 3), as build/ibvs does.
fs::path FakeIbvs(const fs::path& w) {
  const fs::path exe = w / "fake_ibvs.sh";
  Write(exe,
        "#!/bin/sh\n"
        "out=''; empc=0; d3=0\n"
        "while [ $# -gt 0 ]; do\n"
        "  case \"$1\" in\n"
        "    --out) out=\"$2\"; shift ;;\n"
        "    --set) [ \"$2\" = controller.type=empc ] && empc=1;"
        " [ \"$2\" = duration_s=3 ] && d3=1; shift ;;\n"
        "  esac; shift\n"
        "done\n"
        "echo \"$out\" >> \"" +
            (w / "calls.txt").string() +
            "\"\n"
            "if [ $empc = 1 ] && [ -e \"" +
            (w / "fail_empc").string() +
            "\" ]; then echo 'simulated failure' >&2; exit 3; fi\n"
            "status=completed; [ $empc = 0 ] && [ $d3 = 1 ] && status=numerical_error\n"
            "printf '{\"status\": \"%s\", \"converged\": false, \"convergence_time_s\": null,"
            " \"frames_target_lost\": 0, \"solver_failures\": 0, \"wall_time_s\": 0.01}' "
            "$status > \"$out/metrics.json\"\n"
            "[ $status = completed ] || exit 3\n");
  ::chmod(exe.c_str(), 0755);
  return exe;
}

int Lines(const fs::path& p) {
  if (!fs::exists(p)) return 0;
  std::ifstream in(p);
  int n = 0;
  for (std::string line; std::getline(in, line);) ++n;
  return n;
}

TEST(Runner, RunsResumesReportsFailuresAndShards) {
  const fs::path w = Work("runner");
  const fs::path exe = FakeIbvs(w);
  const fs::path sweep = w / "sweep.yaml";
  Write(sweep,
        "base: " + kBase + "\ngrid:\n  controller.type: [nmpc, empc]\n  duration_s: [1, 2, 3]\n");
  BatchOptions o;
  o.sweep_path = sweep.string();
  o.out_dir = (w / "out").string();
  o.jobs = 2;
  o.ibvs_executable = exe.string();
  o.process_per_run = true;  // the stand-in speaks `run`, not the worker protocol

  // Failing runs: exit 1; status failed (no metrics.json) or numerical_error in their rows.
  Write(w / "fail_empc", "");
  EXPECT_EQ(RunBatchCommand(o), 1);
  EXPECT_EQ(Lines(w / "calls.txt"), 6);
  std::vector<CsvRow> t = ParseCsv(ReadFile(w / "out" / "summary.csv"));
  ASSERT_EQ(t.size(), 7u);
  EXPECT_EQ(t[1][3], "completed");
  EXPECT_EQ(t[3][3], "numerical_error");
  EXPECT_EQ(t[4][3], "failed");
  EXPECT_EQ(t[4][4], "");
  EXPECT_TRUE(fs::exists(w / "out" / "runs" / "r0003" / "ibvs.log"));
  EXPECT_NE(ReadFile(w / "out" / "runs" / "r0003" / "ibvs.log").find("simulated failure"),
            std::string::npos);

  // Resume: only the three runs without metrics.json run again (the numerical error is
  // deterministic and stays); still exit 1 for it.
  fs::remove(w / "fail_empc");
  EXPECT_EQ(RunBatchCommand(o), 1);
  EXPECT_EQ(Lines(w / "calls.txt"), 9);
  const std::string full = ReadFile(w / "out" / "summary.csv");
  EXPECT_EQ(full.find("failed"), std::string::npos);
  EXPECT_NE(full.find("numerical_error"), std::string::npos);
  // Nothing left to run: identical summary.
  EXPECT_EQ(RunBatchCommand(o), 1);
  EXPECT_EQ(Lines(w / "calls.txt"), 9);
  EXPECT_EQ(ReadFile(w / "out" / "summary.csv"), full);

  // Shards 0/2 and 1/2 into their own folders, merged: the same summary.
  for (int i = 0; i < 2; ++i) {
    BatchOptions so = o;
    so.out_dir = (w / ("shard_" + std::to_string(i))).string();
    so.shard_index = i;
    so.shard_count = 2;
    EXPECT_EQ(RunBatchCommand(so), i == 0 ? 1 : 0);  // r0002 (numerical error) is in shard 0
    EXPECT_EQ(ParseCsv(ReadFile(fs::path(so.out_dir) / "summary.csv")).size(), 4u);
  }
  EXPECT_EQ(Lines(w / "calls.txt"), 15);
  EXPECT_EQ(
      MergeCommand({(w / "shard_0").string(), (w / "shard_1").string()}, (w / "merged").string()),
      1);  // complete, but a run has a numerical error
  EXPECT_EQ(ReadFile(w / "merged" / "summary.csv"), full);

  // The folder belongs to one sweep and shard: another one is refused before running.
  BatchOptions wrong = o;
  wrong.shard_index = 1;
  wrong.shard_count = 2;
  EXPECT_EQ(RunBatchCommand(wrong), 2);
  Write(sweep, "base: " + kBase + "\ngrid:\n  controller.type: [nmpc]\n");
  EXPECT_EQ(RunBatchCommand(o), 2);
  EXPECT_EQ(Lines(w / "calls.txt"), 15);
  // An invalid sweep is exit 2.
  Write(sweep, "base: " + kBase + "\ngird: {}\n");
  EXPECT_EQ(RunBatchCommand(o), 2);
}

TEST(Runner, ShardTextIsParsed) {
  int i = -1, n = -1;
  std::string err;
  EXPECT_TRUE(ParseShard("2/4", &i, &n, &err));
  EXPECT_EQ(i, 2);
  EXPECT_EQ(n, 4);
  for (const char* bad : {"4/4", "-1/2", "1", "a/b", "1/0", "1/2x", ""}) {
    EXPECT_FALSE(ParseShard(bad, &i, &n, &err)) << bad;
    EXPECT_NE(err.find("0 <= i < n"), std::string::npos);
  }
  EXPECT_GE(DefaultJobs(), 1);
}

}  // namespace
}  // namespace ibvs::batch
