// Two writers on one output folder, through real build/ibvs processes (batch/batch.hpp,
// "Concurrent batches"; io/folder_lock.hpp):
// - `ibvs run --out DIR` while another process holds DIR exits 2 at once, naming the folder and
//   the holder's pid and host, and writes nothing; once the holder is gone it runs, and a
//   finished folder runs again;
// - a batch leaves a run that another writer holds to that writer (this test, which claims the
//   run and writes it with `ibvs run` under its claim) and ends complete, exit 0;
// - two batches started together on one folder write each run once, both exit 0, and the
//   folder ends identical to a lone batch's (summary.csv and every log.csv).
// Deterministic: the holder is made to hold before the second writer starts; whatever the
// interleaving of the two batches, the asserted counts are the same.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <filesystem>
#include <fstream>
#include <optional>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "batch/sweep.hpp"
#include "io/folder_lock.hpp"
#include "support/lock_holder.hpp"

namespace ibvs {
namespace {
namespace fs = std::filesystem;

const std::vector<std::string> kSmall = {"--set", "camera.width=240",
                                         "--set", "camera.height=240",
                                         "--set", "camera.pixel_size_m=1.63333e-5",
                                         "--set", "duration_s=1"};

fs::path TestDir() {
  const fs::path d = fs::path(IBVS_TEST_WORK_DIR) /
                     ::testing::UnitTest::GetInstance()->current_test_info()->name();
  fs::remove_all(d);
  fs::create_directories(d);
  return fs::absolute(d);
}

std::string Text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// build/ibvs with `args`, stdout and stderr into `log`; Start() returns at once, Wait() gives
/// the exit code (-1 when it did not exit normally).
class Ibvs {
 public:
  Ibvs(std::vector<std::string> args, fs::path log) : args_(std::move(args)), log_(std::move(log)) {
    args_.insert(args_.begin(), IBVS_EXE);
  }
  Ibvs& Start() {
    pid_ = ::fork();
    if (pid_ == 0) {
      const int fd = ::open(log_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      ::dup2(fd, STDOUT_FILENO);
      ::dup2(fd, STDERR_FILENO);
      std::vector<char*> argv;
      for (std::string& a : args_) argv.push_back(a.data());
      argv.push_back(nullptr);
      ::execv(argv[0], argv.data());
      ::_exit(127);
    }
    return *this;
  }
  int Wait() {
    int status = 0;
    while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
    }
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  int Run() { return Start().Wait(); }
  std::string Output() const { return Text(log_); }

 private:
  std::vector<std::string> args_;
  fs::path log_;
  pid_t pid_ = -1;
};

std::vector<std::string> RunArgs(const fs::path& out) {
  std::vector<std::string> a = {"run"};
  a.insert(a.end(), kSmall.begin(), kSmall.end());
  a.insert(a.end(), {"--out", out.string()});
  return a;
}

/// A 4-run sweep of 1-s runs at 240 px (the smoke sweep's starts), written into `dir`.
fs::path WriteSweep(const fs::path& dir) {
  const fs::path p = dir / "four.yaml";
  std::ofstream(p) << "base: " << IBVS_SOURCE_DIR << "/scenarios/thesis/nmpc.yaml\n"
                   << "set:\n  duration_s: 1\n"
                      "  camera: {width: 240, height: 240, pixel_size_m: 1.633e-5}\n"
                      "random:\n  initial.position_ned:\n    - {uniform: [-1.0, 0.6]}\n"
                      "    - {uniform: [-0.6, 0.6]}\n    - {uniform: [-3.0, -2.2]}\n"
                      "count: 4\nseed: 7\n";
  return p;
}

/// "N runs (R ran, ..." of a batch's last lines: R, or -1.
int RanCount(const std::string& output) {
  std::smatch m;
  if (!std::regex_search(output, m, std::regex("ibvs batch: \\d+ runs \\((\\d+) ran, "))) return -1;
  return std::stoi(m[1]);
}

/// Files left in `dir` whose name contains `part` (lock files, temporary files).
std::vector<std::string> Leftovers(const fs::path& dir, const std::string& part) {
  std::vector<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.path().filename().string().find(part) != std::string::npos) {
      out.push_back(e.path().string());
    }
  }
  return out;
}

TEST(ConcurrentWriters, RunOnAHeldFolderExitsTwoNamingTheHolder) {
  const fs::path dir = TestDir();
  const fs::path out = dir / "run";
  fs::create_directories(out);
  {
    test::LockHolderProcess other(out);
    ASSERT_TRUE(other.locked());
    Ibvs second(RunArgs(out), dir / "second.log");
    EXPECT_EQ(second.Run(), 2);
    const std::string msg = second.Output();
    EXPECT_NE(
        msg.find("output folder '" + out.string() + "' is being written by another process (pid " +
                 std::to_string(other.pid()) + " on host " + ThisProcess().host + ")"),
        std::string::npos)
        << msg;
    EXPECT_FALSE(fs::exists(out / "scenario.yaml")) << "the refused writer wrote";
    EXPECT_FALSE(fs::exists(out / "scenario.partial.yaml")) << "the refused writer wrote";
  }
  // The holder is gone: the folder runs; a finished folder runs again.
  for (int k = 0; k < 2; ++k) {
    Ibvs later(RunArgs(out), dir / ("later" + std::to_string(k) + ".log"));
    EXPECT_EQ(later.Run(), 0) << later.Output();
    EXPECT_TRUE(fs::exists(out / "metrics.json"));
    EXPECT_EQ(Leftovers(out, ".ibvs.lock"), std::vector<std::string>{});
  }
}

TEST(ConcurrentWriters, ABatchLeavesAClaimedRunToItsWriter) {
  const fs::path dir = TestDir();
  const fs::path sweep_path = WriteSweep(dir);
  const batch::Sweep sweep = batch::LoadSweepFile(sweep_path.string());
  ASSERT_EQ(sweep.runs.size(), 4u);
  const fs::path out = dir / "batch";
  const fs::path held = out / "runs" / sweep.runs[2].id;
  fs::create_directories(held);
  // This process claims run 2, as another batch would, before the batch starts.
  std::optional<FolderLock> claim = FolderLock::TryAcquire(held);
  ASSERT_TRUE(claim);
  Ibvs batch({"batch", sweep_path.string(), "--out", out.string(), "--jobs", "2"},
             dir / "batch.log");
  batch.Start();
  // ... and writes it under its claim, as that batch's `ibvs run` child would.
  std::vector<std::string> args = {"run", sweep.base_scenario};
  for (const std::string& o : sweep.runs[2].overrides) args.insert(args.end(), {"--set", o});
  args.insert(args.end(), {"--out", held.string()});
  Ibvs writer(args, dir / "writer.log");
  ASSERT_EQ(writer.Run(), 0) << writer.Output();
  const std::string metrics = Text(held / "metrics.json");
  const auto written = fs::last_write_time(held / "metrics.json");
  claim.reset();  // released: the batch, whenever it looks, finds the run complete

  const int rc = batch.Wait();
  const std::string log = batch.Output();
  EXPECT_EQ(rc, 0) << log;
  EXPECT_EQ(RanCount(log), 3) << log;  // never run 2
  EXPECT_FALSE(fs::exists(held / "ibvs.log")) << "the batch started run 2";
  EXPECT_EQ(Text(held / "metrics.json"), metrics);
  EXPECT_EQ(fs::last_write_time(held / "metrics.json"), written);
  const std::string summary = Text(out / "summary.csv");
  EXPECT_EQ(std::count(summary.begin(), summary.end(), '\n'), 5) << summary;
  EXPECT_FALSE(std::regex_search(summary, std::regex(",failed,"))) << summary;
  EXPECT_EQ(Leftovers(out, ".ibvs.lock"), std::vector<std::string>{});
  EXPECT_EQ(Leftovers(out, ".partial"), std::vector<std::string>{});
}

TEST(ConcurrentWriters, TwoBatchesOnOneFolderWriteEachRunOnce) {
  const fs::path dir = TestDir();
  const fs::path sweep_path = WriteSweep(dir);
  const fs::path alone = dir / "alone", shared = dir / "shared";
  auto batch_into = [&](const fs::path& out, const std::string& name) {
    return Ibvs({"batch", sweep_path.string(), "--out", out.string(), "--jobs", "1"},
                dir / (name + ".log"));
  };
  Ibvs reference = batch_into(alone, "alone");
  ASSERT_EQ(reference.Run(), 0) << reference.Output();

  Ibvs a = batch_into(shared, "a"), b = batch_into(shared, "b");
  a.Start();
  b.Start();
  const int rc_a = a.Wait(), rc_b = b.Wait();
  EXPECT_EQ(rc_a, 0) << a.Output();
  EXPECT_EQ(rc_b, 0) << b.Output();
  // Each run written by one of them: the runs they ran add up to the sweep.
  EXPECT_EQ(RanCount(a.Output()) + RanCount(b.Output()), 4) << a.Output() << b.Output();
  // The folder is the lone batch's: summary and every log byte for byte.
  EXPECT_EQ(Text(shared / "summary.csv"), Text(alone / "summary.csv"));
  EXPECT_EQ(Text(shared / "batch.json"), Text(alone / "batch.json"));
  for (const auto& e : fs::directory_iterator(alone / "runs")) {
    const fs::path id = e.path().filename();
    SCOPED_TRACE(id.string());
    EXPECT_EQ(Text(shared / "runs" / id / "log.csv"), Text(e.path() / "log.csv"));
    EXPECT_EQ(Text(shared / "runs" / id / "scenario.yaml"), Text(e.path() / "scenario.yaml"));
  }
  EXPECT_EQ(Leftovers(shared, ".ibvs.lock"), std::vector<std::string>{});
  EXPECT_EQ(Leftovers(shared, ".partial"), std::vector<std::string>{});
}

}  // namespace
}  // namespace ibvs
