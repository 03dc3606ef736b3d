#include "batch/batch.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>
#include <thread>

#include "batch/summary.hpp"
#include "batch/sweep.hpp"

namespace ibvs::batch {
namespace {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

constexpr int kExitRunsFailed = 1;
constexpr int kExitInvalidInput = 2;
constexpr int kExitInterrupted = 130;

volatile sig_atomic_t g_stop_signal = 0;
void OnStopSignal(int sig) { g_stop_signal = sig; }

/// Installs SIGINT/SIGTERM handlers (no SA_RESTART, so waitpid returns EINTR) and restores
/// the previous ones on destruction.
class StopSignals {
 public:
  StopSignals() {
    g_stop_signal = 0;
    struct sigaction sa {};
    sa.sa_handler = OnStopSignal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &old_int_);
    sigaction(SIGTERM, &sa, &old_term_);
  }
  ~StopSignals() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
  }
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

 private:
  struct sigaction old_int_ {};
  struct sigaction old_term_ {};
};

std::string SelfExecutable() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("/proc/self/exe") : p.string();
}

std::string Duration(double s) {
  char buf[32];
  if (s < 90) {
    std::snprintf(buf, sizeof buf, "%.0f s", s);
  } else if (s < 5400) {
    std::snprintf(buf, sizeof buf, "%.1f min", s / 60);
  } else {
    std::snprintf(buf, sizeof buf, "%.1f h", s / 3600);
  }
  return buf;
}

/// Progress on stderr: one rewritten line on a terminal, one line per event otherwise.
class Progress {
 public:
  explicit Progress(int total) : total_(total), tty_(::isatty(STDERR_FILENO) == 1) {}
  void Update(int done, int failed, int running, int started_done, double elapsed_s) {
    const int remaining = total_ - done;
    std::string eta = "-";
    if (started_done > 0 && remaining > 0) {
      eta = Duration(elapsed_s / started_done * remaining);
    } else if (remaining == 0) {
      eta = "0 s";
    }
    std::fprintf(stderr, "%sibvs batch: %d/%d done, %d failed, %d running, elapsed %s, ETA %s%s",
                 tty_ ? "\r\033[K" : "", done, total_, failed, running, Duration(elapsed_s).c_str(),
                 eta.c_str(), tty_ ? "" : "\n");
    std::fflush(stderr);
  }
  void End() {
    if (tty_) std::fputc('\n', stderr);
  }

 private:
  int total_;
  bool tty_;
};

struct Child {
  size_t run = 0;  ///< index into the selected runs
};

/// Starts `exe run BASE --set ... --out RUN_DIR` with stdout/stderr into RUN_DIR/ibvs.log.
pid_t Spawn(const std::string& exe, const Sweep& sweep, const SweepRun& run,
            const fs::path& run_dir) {
  std::vector<std::string> args{exe, "run", sweep.base_scenario};
  for (const std::string& o : run.overrides) {
    args.push_back("--set");
    args.push_back(o);
  }
  args.push_back("--out");
  args.push_back(run_dir.string());
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const std::string log = (run_dir / "ibvs.log").string();

  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid != 0) return pid;  // parent (or -1)
  // Child: only async-signal-safe calls until exec.
  ::prctl(PR_SET_PDEATHSIG, SIGKILL);
  if (::getppid() != parent) ::_exit(126);  // the batch died before prctl
  struct sigaction dfl {};
  dfl.sa_handler = SIG_DFL;
  ::sigaction(SIGINT, &dfl, nullptr);
  ::sigaction(SIGTERM, &dfl, nullptr);
  const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd >= 0) {
    ::dup2(fd, STDOUT_FILENO);
    ::dup2(fd, STDERR_FILENO);
  }
  ::execv(exe.c_str(), argv.data());
  const char msg[] = "ibvs batch: cannot execute the ibvs binary\n";
  (void)!::write(STDERR_FILENO, msg, sizeof msg - 1);
  ::_exit(127);
}

std::string ExitText(int status) {
  if (WIFEXITED(status)) return "exit " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return std::string("signal ") + ::strsignal(WTERMSIG(status));
  return "status " + std::to_string(status);
}

/// The text of DIR/runs/<id>/metrics.json, or "" when the run is not complete.
std::string CompletedMetrics(const fs::path& run_dir) {
  const fs::path m = run_dir / "metrics.json";
  std::error_code ec;
  if (!fs::is_regular_file(m, ec)) return "";
  return ReadFile(m);
}

/// Writes DIR/batch.json, or checks that an existing one describes the same sweep and shard.
void CheckOrWriteManifest(const fs::path& dir, const std::string& manifest) {
  const fs::path path = dir / "batch.json";
  std::error_code ec;
  if (fs::exists(path, ec)) {
    const std::string old = ReadFile(path);
    if (old != manifest) {
      throw std::invalid_argument(
          "'" + dir.string() +
          "' holds a batch of a different sweep, base scenario or shard (batch.json differs); "
          "use another --out folder or remove it");
    }
    return;
  }
  WriteFileAtomically(path, manifest);
}

double ChildrenCpuSeconds() {
  rusage u{};
  ::getrusage(RUSAGE_CHILDREN, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

}  // namespace

int DefaultJobs() {
  // Measured on the 2-core machines (scenarios/sweeps/README.md): the renderer (llvmpipe) already
  // spreads one run over both cores, yet two runs at a time still gave more runs per minute,
  // because each run also has serial phases (start-up, controller, physics). One job per core.
  const unsigned cores = std::thread::hardware_concurrency();
  return cores == 0 ? 1 : static_cast<int>(cores);
}

bool ParseShard(const std::string& text, int* index, int* count, std::string* error) {
  const size_t slash = text.find('/');
  try {
    if (slash == std::string::npos) throw std::invalid_argument("no slash");
    size_t a = 0, b = 0;
    const int i = std::stoi(text.substr(0, slash), &a);
    const int n = std::stoi(text.substr(slash + 1), &b);
    if (a != slash || b != text.size() - slash - 1 || n < 1 || i < 0 || i >= n) {
      throw std::invalid_argument("range");
    }
    *index = i;
    *count = n;
    return true;
  } catch (const std::exception&) {
    *error = "expected i/n with integers 0 <= i < n (e.g. 0/4), got '" + text + "'";
    return false;
  }
}

int RunBatchCommand(const BatchOptions& options) {
  const auto t0 = Clock::now();
  // ---- The sweep, the selected runs and the folder ----
  Sweep sweep;
  try {
    sweep = LoadSweepFile(options.sweep_path);
  } catch (const SweepError& e) {
    std::fprintf(stderr, "ibvs batch: invalid sweep: %s\n", e.what());
    return kExitInvalidInput;
  }
  if (options.shard_count < 1 || options.shard_index < 0 ||
      options.shard_index >= options.shard_count) {
    std::fprintf(stderr, "ibvs batch: invalid shard %d/%d (expected 0 <= i < n)\n",
                 options.shard_index, options.shard_count);
    return kExitInvalidInput;
  }
  if (options.out_dir.empty()) {
    std::fprintf(stderr, "ibvs batch: --out is required\n");
    return kExitInvalidInput;
  }
  std::vector<const SweepRun*> selected;
  for (const SweepRun& r : sweep.runs) {
    if (r.index % options.shard_count == options.shard_index) selected.push_back(&r);
  }
  const fs::path dir = options.out_dir;
  const fs::path runs_dir = dir / "runs";
  try {
    fs::create_directories(runs_dir);
    CheckOrWriteManifest(dir, ManifestJson(sweep, options.shard_index, options.shard_count));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ibvs batch: %s\n", e.what());
    return kExitInvalidInput;
  }
  const std::string exe =
      options.ibvs_executable.empty() ? SelfExecutable() : options.ibvs_executable;
  const int jobs = std::max(1, options.jobs > 0 ? options.jobs : DefaultJobs());

  // ---- Which runs are already complete ----
  std::vector<size_t> queue;
  int done = 0;
  for (size_t i = 0; i < selected.size(); ++i) {
    if (CompletedMetrics(runs_dir / selected[i]->id).empty()) {
      queue.push_back(i);
    } else {
      ++done;
    }
  }
  const int skipped = done;
  std::fprintf(
      stderr, "ibvs batch: %s: %zu runs%s, %d already complete, %zu to run, %d at a time\n",
      options.sweep_path.c_str(), selected.size(),
      options.shard_count > 1
          ? (" (shard " + std::to_string(options.shard_index) + "/" +
             std::to_string(options.shard_count) + " of " + std::to_string(sweep.runs.size()) + ")")
                .c_str()
          : "",
      skipped, queue.size(), jobs);

  // ---- Run them, at most `jobs` at a time ----
  StopSignals stop_signals;
  Progress progress(static_cast<int>(selected.size()));
  std::map<pid_t, Child> running;
  std::map<size_t, std::string> failures;  // selected index -> reason
  size_t next = 0;
  int finished_here = 0;
  const double cpu0 = ChildrenCpuSeconds();
  const auto tr = Clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - tr).count(); };
  bool report = !queue.empty();
  while ((next < queue.size() || !running.empty()) && g_stop_signal == 0) {
    while (next < queue.size() && static_cast<int>(running.size()) < jobs && g_stop_signal == 0) {
      const size_t i = queue[next++];
      const fs::path run_dir = runs_dir / selected[i]->id;
      std::error_code ec;
      fs::create_directories(run_dir, ec);
      const pid_t pid = ec ? -1 : Spawn(exe, sweep, *selected[i], run_dir);
      if (pid < 0) {
        failures[i] = ec ? "cannot create " + run_dir.string() + ": " + ec.message()
                         : std::string("fork failed: ") + std::strerror(errno);
        ++done;
        continue;
      }
      running[pid] = Child{i};
    }
    if (report) {
      progress.Update(done, static_cast<int>(failures.size()), static_cast<int>(running.size()),
                      finished_here, elapsed());
      report = false;
    }
    if (running.empty()) continue;
    int status = 0;
    const pid_t pid = ::waitpid(-1, &status, 0);
    if (pid < 0) {
      if (errno == EINTR) continue;
      std::fprintf(stderr, "ibvs batch: waitpid: %s\n", std::strerror(errno));
      break;
    }
    const auto it = running.find(pid);
    if (it == running.end()) continue;
    const size_t i = it->second.run;
    running.erase(it);
    ++done;
    ++finished_here;
    const fs::path run_dir = runs_dir / selected[i]->id;
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
      failures[i] = ExitText(status) + ", see " + (run_dir / "ibvs.log").string();
    } else if (CompletedMetrics(run_dir).empty()) {
      failures[i] = "exit 0 but no metrics.json, see " + (run_dir / "ibvs.log").string();
    }
    report = true;
  }
  if (report && g_stop_signal == 0) {
    progress.Update(done, static_cast<int>(failures.size()), 0, finished_here, elapsed());
  }

  // ---- Interrupted: stop the runs, leave the summary unwritten ----
  if (g_stop_signal != 0) {
    for (const auto& kv : running) ::kill(kv.first, SIGTERM);
    for (const auto& kv : running) {
      int status = 0;
      while (::waitpid(kv.first, &status, 0) < 0 && errno == EINTR) {
      }
    }
    progress.End();
    std::fprintf(stderr,
                 "ibvs batch: interrupted (%s); %d of %zu runs finished; rerun the same command "
                 "to resume\n",
                 ::strsignal(g_stop_signal), done, selected.size());
    return kExitInterrupted;
  }
  if (!queue.empty()) progress.End();

  // ---- summary.csv and timing.csv, from the files alone (so a resumed batch writes the same):
  // a run with metrics.json has its status from it, a run without is `failed` ----
  std::vector<CsvRow> rows, timing;
  const size_t status_col = sweep.varying_keys.size() + 1;
  for (size_t i = 0; i < selected.size(); ++i) {
    std::string metrics;
    try {
      metrics = CompletedMetrics(runs_dir / selected[i]->id);
      rows.push_back(SummaryRow(*selected[i], metrics));
      timing.push_back(TimingRow(*selected[i], metrics));
    } catch (const std::exception& e) {
      failures[i] = e.what();
      rows.push_back(SummaryRow(*selected[i], ""));
      timing.push_back(TimingRow(*selected[i], ""));
    }
    const std::string& status = rows.back()[status_col];
    if (status != "completed" && failures.count(i) == 0) {
      failures[i] = status + (metrics.empty() ? "" : " (metrics.json)") + ", see " +
                    (runs_dir / selected[i]->id / "ibvs.log").string();
    } else if (status == "completed") {
      failures.erase(i);  // metrics.json says completed (e.g. an older run's exit code differed)
    }
  }
  try {
    WriteFileAtomically(dir / "timing.csv", CsvText(TimingHeader(), timing));
    WriteFileAtomically(dir / "summary.csv", CsvText(SummaryHeader(sweep), rows));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ibvs batch: %s\n", e.what());
    return kExitInvalidInput;
  }

  const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
  const double cpu = ChildrenCpuSeconds() - cpu0;
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  std::fprintf(stderr,
               "ibvs batch: %zu runs (%d ran, %d skipped), %zu failed; %.2f s wall, %.1f runs/min, "
               "runs' CPU %.2f s (%.0f %% of %u cores)\n",
               selected.size(), finished_here, skipped, failures.size(), wall,
               finished_here > 0 ? 60.0 * finished_here / elapsed() : 0.0, cpu,
               100.0 * cpu / std::max(elapsed(), 1e-9) / cores, cores);
  // Outcomes of the runs (metrics.json `outcome`; empty: none recorded), in summary.csv order.
  const std::vector<std::string> header = SummaryHeader(sweep);
  const auto outcome_col = std::find(header.begin(), header.end(), "outcome") - header.begin();
  std::map<std::string, int> outcomes;
  for (const CsvRow& r : rows) ++outcomes[r[outcome_col].empty() ? "none" : r[outcome_col]];
  std::string tally;
  for (const auto& [name, n] : outcomes)
    tally += (tally.empty() ? "" : ", ") + name + " " + std::to_string(n);
  std::fprintf(stderr, "ibvs batch: outcomes: %s\n", tally.c_str());
  std::printf("ibvs batch: results in %s (summary.csv, timing.csv, runs/)\n",
              fs::absolute(dir).string().c_str());
  if (!failures.empty()) {
    std::fprintf(stderr, "ibvs batch: %zu runs failed:\n", failures.size());
    for (const auto& kv : failures) {
      std::fprintf(stderr, "  %s: %s\n", selected[kv.first]->id.c_str(), kv.second.c_str());
    }
    return kExitRunsFailed;
  }
  return 0;
}

int MergeCommand(const std::vector<std::string>& dirs, const std::string& out) {
  if (dirs.empty() || out.empty()) {
    std::fprintf(stderr, "ibvs merge: expected shard folders and --out\n");
    return kExitInvalidInput;
  }
  // ---- Read every shard's manifest, summary and timing ----
  nlohmann::json manifest;
  CsvRow header;
  std::map<std::string, CsvRow> rows, timing;
  std::map<std::string, std::string> row_source;
  try {
    for (const std::string& d : dirs) {
      const fs::path dir = d;
      nlohmann::json m;
      try {
        m = nlohmann::json::parse(ReadFile(dir / "batch.json"));
      } catch (const nlohmann::json::exception& e) {
        throw std::invalid_argument((dir / "batch.json").string() +
                                    ": not valid JSON: " + e.what());
      }
      if (manifest.is_null()) {
        manifest = m;
      } else if (m["runs"] != manifest["runs"] || m["base"] != manifest["base"] ||
                 m["varying_keys"] != manifest["varying_keys"]) {
        throw std::invalid_argument("'" + d + "' is a batch of a different sweep than '" +
                                    dirs.front() + "' (batch.json differs)");
      }
      const std::vector<CsvRow> table = ParseCsv(ReadFile(dir / "summary.csv"));
      if (table.empty()) throw std::invalid_argument((dir / "summary.csv").string() + ": empty");
      if (header.empty()) {
        header = table.front();
      } else if (table.front() != header) {
        throw std::invalid_argument((dir / "summary.csv").string() +
                                    ": header differs from the other shards'");
      }
      for (size_t r = 1; r < table.size(); ++r) {
        const CsvRow& row = table[r];
        if (row.size() != header.size() || row.empty()) {
          throw std::invalid_argument((dir / "summary.csv").string() + ": row " +
                                      std::to_string(r + 1) + " has the wrong number of fields");
        }
        const auto [it, inserted] = rows.emplace(row.front(), row);
        if (!inserted && it->second != row) {
          throw std::invalid_argument("run " + row.front() + " differs between '" +
                                      row_source[row.front()] + "' and '" + d + "'");
        }
        row_source.emplace(row.front(), d);
      }
      std::error_code ec;
      if (fs::exists(dir / "timing.csv", ec)) {
        const std::vector<CsvRow> t = ParseCsv(ReadFile(dir / "timing.csv"));
        for (size_t r = 1; r < t.size(); ++r) {
          if (!t[r].empty()) timing.emplace(t[r].front(), t[r]);
        }
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ibvs merge: %s\n", e.what());
    return kExitInvalidInput;
  }

  // ---- Order by the sweep's runs; note missing and failed runs ----
  std::vector<CsvRow> merged, merged_timing;
  std::vector<std::string> missing, failed;
  std::set<std::string> known;
  const auto status_col = std::find(header.begin(), header.end(), "status") - header.begin();
  for (const auto& r : manifest["runs"]) {
    const std::string id = r["id"].get<std::string>();
    known.insert(id);
    const auto it = rows.find(id);
    if (it == rows.end()) {
      missing.push_back(id);
      continue;
    }
    merged.push_back(it->second);
    if (static_cast<size_t>(status_col) < it->second.size() &&
        it->second[status_col] != "completed") {
      failed.push_back(id);
    }
    const auto t = timing.find(id);
    merged_timing.push_back(t != timing.end() ? t->second : CsvRow{id, "", ""});
  }
  for (const auto& kv : rows) {
    if (known.count(kv.first) == 0) {
      std::fprintf(stderr, "ibvs merge: run '%s' (from %s) is not in the sweep\n", kv.first.c_str(),
                   row_source[kv.first].c_str());
      return kExitInvalidInput;
    }
  }
  nlohmann::ordered_json out_manifest;
  out_manifest["format"] = manifest["format"];
  out_manifest["base"] = manifest["base"];
  out_manifest["shard"] = "merged";
  out_manifest["merged_from"] = dirs;
  out_manifest["varying_keys"] = manifest["varying_keys"];
  out_manifest["runs"] = manifest["runs"];
  try {
    fs::create_directories(out);
    WriteFileAtomically(fs::path(out) / "timing.csv", CsvText(TimingHeader(), merged_timing));
    WriteFileAtomically(fs::path(out) / "summary.csv", CsvText(header, merged));
    WriteFileAtomically(fs::path(out) / "batch.json", out_manifest.dump(2) + "\n");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ibvs merge: %s\n", e.what());
    return kExitInvalidInput;
  }
  std::printf("ibvs merge: %zu of %zu runs from %zu folders into %s/summary.csv\n", merged.size(),
              known.size(), dirs.size(), out.c_str());
  auto list = [](const std::vector<std::string>& ids) {
    std::string s;
    for (const std::string& id : ids) s += " " + id;
    return s;
  };
  if (!missing.empty()) {
    std::fprintf(stderr, "ibvs merge: %zu runs missing:%s\n", missing.size(),
                 list(missing).c_str());
  }
  if (!failed.empty()) {
    std::fprintf(stderr, "ibvs merge: %zu runs failed:%s\n", failed.size(), list(failed).c_str());
  }
  return missing.empty() && failed.empty() ? 0 : kExitRunsFailed;
}

}  // namespace ibvs::batch
