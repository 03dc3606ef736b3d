#include "batch/batch.hpp"

#include <fcntl.h>
#include <poll.h>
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
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <stdexcept>
#include <thread>

#include "batch/summary.hpp"
#include "batch/sweep.hpp"
#include "batch/worker.hpp"
#include "io/folder_lock.hpp"

namespace ibvs::batch {
namespace {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

constexpr int kExitRunsFailed = 1;
constexpr int kExitInvalidInput = 2;
constexpr int kExitInterrupted = 130;

volatile sig_atomic_t g_stop_signal = 0;
void OnStopSignal(int sig) { g_stop_signal = sig; }

/// Installs SIGINT/SIGTERM handlers (no SA_RESTART, so waitpid and poll return EINTR), ignores
/// SIGPIPE, and restores the previous actions on destruction.
class StopSignals {
 public:
  StopSignals() {
    g_stop_signal = 0;
    struct sigaction sa {};
    sa.sa_handler = OnStopSignal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &old_int_);
    sigaction(SIGTERM, &sa, &old_term_);
    // A worker that died leaves a closed pipe: writing to it must fail (EPIPE), not kill us.
    struct sigaction ign {};
    ign.sa_handler = SIG_IGN;
    sigaction(SIGPIPE, &ign, &old_pipe_);
  }
  ~StopSignals() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
    sigaction(SIGPIPE, &old_pipe_, nullptr);
  }
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

 private:
  struct sigaction old_int_ {};
  struct sigaction old_term_ {};
  struct sigaction old_pipe_ {};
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
  /// A line of its own between progress lines.
  void Note(const std::string& text) {
    std::fprintf(stderr, "%sibvs batch: %s\n", tty_ ? "\r\033[K" : "", text.c_str());
    std::fflush(stderr);
  }

 private:
  int total_;
  bool tty_;
};

/// Child-process set-up after fork, before exec: only async-signal-safe calls. The child dies
/// with the batch (PR_SET_PDEATHSIG) and gets the default SIGINT/SIGTERM/SIGPIPE actions (an
/// ignored signal would stay ignored across exec).
void PrepareChild(pid_t parent) {
  ::prctl(PR_SET_PDEATHSIG, SIGKILL);
  if (::getppid() != parent) ::_exit(126);  // the batch died before prctl
  struct sigaction dfl {};
  dfl.sa_handler = SIG_DFL;
  ::sigaction(SIGINT, &dfl, nullptr);
  ::sigaction(SIGTERM, &dfl, nullptr);
  ::sigaction(SIGPIPE, &dfl, nullptr);
}

[[noreturn]] void Exec(const std::string& exe, std::vector<std::string> args) {
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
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

/// A run that ended: its index into the selected runs and, when its process did not exit 0,
/// why ("exit 3", "signal Segmentation fault (worker)").
struct Ended {
  size_t run = 0;
  std::string failure;
};

/// Runs the runs, at most `jobs` at a time. Two ways: a new `ibvs run` process per run, or a
/// pool of `ibvs worker` processes that run many each (batch/worker.hpp).
class Executor {
 public:
  virtual ~Executor() = default;
  /// Starts run `i` of the selected runs; false (with `error`) when it cannot be started.
  virtual bool Start(size_t i, const RunRequest& request, std::string* error) = 0;
  virtual int busy() const = 0;
  /// Waits for the next run to end; false when interrupted by a signal (EINTR) or on an error
  /// (then `error` is set).
  virtual bool WaitOne(Ended* ended, std::string* error) = 0;
  /// Stops every process (SIGTERM) and reaps it.
  virtual void StopAll() = 0;
};

/// The previous behaviour: `EXE run BASE --set ... --out RUN_DIR`, stdout/stderr into the log.
class ProcessPerRun final : public Executor {
 public:
  explicit ProcessPerRun(std::string exe) : exe_(std::move(exe)) {}
  bool Start(size_t i, const RunRequest& r, std::string* error) override {
    std::vector<std::string> args{exe_, "run", r.scenario};
    for (const std::string& o : r.sets) {
      args.push_back("--set");
      args.push_back(o);
    }
    args.push_back("--out");
    args.push_back(r.out_dir);
    const pid_t parent = ::getpid();
    const pid_t pid = ::fork();
    if (pid < 0) {
      *error = std::string("fork failed: ") + std::strerror(errno);
      return false;
    }
    if (pid == 0) {
      PrepareChild(parent);
      const int fd = ::open(r.log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
      if (fd >= 0) {
        ::dup2(fd, STDOUT_FILENO);
        ::dup2(fd, STDERR_FILENO);
      }
      Exec(exe_, std::move(args));
    }
    running_[pid] = i;
    return true;
  }
  int busy() const override { return static_cast<int>(running_.size()); }
  bool WaitOne(Ended* ended, std::string* error) override {
    int status = 0;
    const pid_t pid = ::waitpid(-1, &status, 0);
    if (pid < 0) {
      if (errno != EINTR) *error = std::string("waitpid: ") + std::strerror(errno);
      return false;
    }
    const auto it = running_.find(pid);
    if (it == running_.end()) return WaitOne(ended, error);
    ended->run = it->second;
    ended->failure =
        WIFEXITED(status) && WEXITSTATUS(status) == 0 ? std::string() : ExitText(status);
    running_.erase(it);
    return true;
  }
  void StopAll() override {
    for (const auto& kv : running_) ::kill(kv.first, SIGTERM);
    for (const auto& kv : running_) {
      int status = 0;
      while (::waitpid(kv.first, &status, 0) < 0 && errno == EINTR) {
      }
    }
    running_.clear();
  }

 private:
  std::string exe_;
  std::map<pid_t, size_t> running_;
};

/// `jobs` long-lived `EXE worker` processes; each gets one run at a time on its stdin and
/// answers "done RC" on its stdout. A worker that dies fails its current run only; the next
/// run starts a new worker.
class WorkerPool final : public Executor {
 public:
  WorkerPool(std::string exe, int jobs) : exe_(std::move(exe)), jobs_(jobs) {}
  ~WorkerPool() override {
    for (Worker& w : workers_) Retire(w);
  }
  bool Start(size_t i, const RunRequest& r, std::string* error) override {
    Worker* w = Idle();
    if (w == nullptr && !Spawn(error)) return false;
    if (w == nullptr) w = &workers_.back();
    const std::string line = ToRequestLine(r);
    if (!Send(*w, line)) {
      // The worker is gone (it died between runs): reap it and try a fresh one once.
      Retire(*w);
      Sweep();
      return SendToNewWorker(static_cast<long>(i), line, error);
    }
    w->run = static_cast<long>(i);
    w->request = line;
    return true;
  }
  int busy() const override {
    int n = 0;
    for (const Worker& w : workers_) n += w.run >= 0 ? 1 : 0;
    return n;
  }
  bool WaitOne(Ended* ended, std::string* error) override {
    for (;;) {
      // A complete reply already read?
      bool respawned = false;
      for (Worker& w : workers_) {
        const size_t nl = w.pending.find('\n');
        if (nl == std::string::npos || w.run < 0) continue;
        const std::string reply = w.pending.substr(0, nl);
        w.pending.erase(0, nl + 1);
        if (reply == "respawn") {
          if (!Respawn(w, error)) return false;
          respawned = true;  // workers_ changed: look again
          break;
        }
        ended->run = static_cast<size_t>(w.run);
        w.run = -1;
        ended->failure = reply == "done 0"              ? std::string()
                         : reply.rfind("done ", 0) == 0 ? "exit " + reply.substr(5)
                                                        : "worker replied '" + reply + "'";
        return true;
      }
      if (respawned) continue;
      std::vector<pollfd> fds;
      for (const Worker& w : workers_) {
        if (w.run >= 0) fds.push_back({w.from, POLLIN, 0});
      }
      if (fds.empty()) {
        *error = "no run is in progress";
        return false;
      }
      if (::poll(fds.data(), fds.size(), -1) < 0) {
        if (errno != EINTR) *error = std::string("poll: ") + std::strerror(errno);
        return false;
      }
      for (const pollfd& p : fds) {
        if (p.revents == 0) continue;
        Worker& w = *std::find_if(workers_.begin(), workers_.end(),
                                  [&](const Worker& x) { return x.from == p.fd; });
        char buf[256];
        const ssize_t n = ::read(w.from, buf, sizeof buf);
        if (n > 0) {
          w.pending.append(buf, static_cast<size_t>(n));
          continue;
        }
        if (n < 0 && errno == EINTR) return false;
        // End of file: the worker died during its run.
        ended->run = static_cast<size_t>(w.run);
        w.run = -1;
        ended->failure = Retire(w) + " (the worker process died during this run)";
        Sweep();
        return true;
      }
    }
  }
  void StopAll() override {
    for (const Worker& w : workers_) ::kill(w.pid, SIGTERM);
    for (Worker& w : workers_) Retire(w);
    workers_.clear();
  }

 private:
  struct Worker {
    pid_t pid = -1;
    int to = -1, from = -1;  // its stdin, its stdout
    long run = -1;           // the run it is executing, −1 idle
    std::string request;     // the request line of that run
    std::string pending;     // reply bytes read so far
  };

  /// The worker handed its run back (worker.hpp, "respawn"): it exits; a new worker in its
  /// place gets the same request. A new worker never hands a run back, so this ends.
  bool Respawn(Worker& w, std::string* error) {
    const long run = w.run;
    const std::string line = w.request;
    std::fprintf(stderr,
                 "ibvs batch: a worker handed a run back (its camera renders with another "
                 "LP_NUM_THREADS than the worker's); a new worker runs it\n");
    Retire(w);
    Sweep();
    return SendToNewWorker(run, line, error);
  }
  static bool Send(const Worker& w, const std::string& line) {
    return ::write(w.to, line.data(), line.size()) == static_cast<ssize_t>(line.size());
  }
  /// Starts a worker and gives it request `line` of run `run`.
  bool SendToNewWorker(long run, const std::string& line, std::string* error) {
    if (!Spawn(error)) return false;
    Worker& w = workers_.back();
    if (!Send(w, line)) {
      *error = std::string("cannot write to a new worker: ") + std::strerror(errno);
      return false;
    }
    w.run = run;
    w.request = line;
    return true;
  }

  Worker* Idle() {
    for (Worker& w : workers_) {
      if (w.run < 0 && w.pid > 0) return &w;
    }
    return nullptr;
  }
  bool Spawn(std::string* error) {
    if (static_cast<int>(workers_.size()) >= jobs_) {
      *error = "every worker is busy";
      return false;
    }
    int in[2], out[2];
    if (::pipe2(in, O_CLOEXEC) != 0 || ::pipe2(out, O_CLOEXEC) != 0) {
      *error = std::string("pipe: ") + std::strerror(errno);
      return false;
    }
    const pid_t parent = ::getpid();
    const pid_t pid = ::fork();
    if (pid < 0) {
      *error = std::string("fork failed: ") + std::strerror(errno);
      for (int fd : {in[0], in[1], out[0], out[1]}) ::close(fd);
      return false;
    }
    if (pid == 0) {
      PrepareChild(parent);
      ::dup2(in[0], STDIN_FILENO);
      ::dup2(out[1], STDOUT_FILENO);
      Exec(exe_, {exe_, "worker"});
    }
    ::close(in[0]);
    ::close(out[1]);
    Worker w;
    w.pid = pid;
    w.to = in[1];
    w.from = out[0];
    workers_.push_back(w);
    return true;
  }
  /// Closes a worker's pipes (it exits at the end of its stdin) and reaps it; returns how it
  /// ended.
  static std::string Retire(Worker& w) {
    if (w.pid <= 0) return "";
    ::close(w.to);
    ::close(w.from);
    int status = 0;
    while (::waitpid(w.pid, &status, 0) < 0 && errno == EINTR) {
    }
    w.pid = -1;
    return ExitText(status);
  }
  void Sweep() {
    workers_.erase(std::remove_if(workers_.begin(), workers_.end(),
                                  [](const Worker& w) { return w.pid <= 0; }),
                   workers_.end());
  }

  std::string exe_;
  int jobs_;
  std::vector<Worker> workers_;
};

/// The text of DIR/runs/<id>/metrics.json, or "" when the run is not complete.
std::string CompletedMetrics(const fs::path& run_dir) {
  const fs::path m = run_dir / "metrics.json";
  std::error_code ec;
  if (!fs::is_regular_file(m, ec)) return "";
  return ReadFile(m);
}

/// Writes DIR/batch.json, or checks that an existing one describes the same sweep and shard —
/// under DIR's lock, so that of two batches starting together on one folder the second sees the
/// first one's manifest (batch.hpp, "Concurrent batches").
void CheckOrWriteManifest(const fs::path& dir, const std::string& manifest) {
  LockHolder holder;
  std::optional<FolderLock> lock = FolderLock::TryAcquire(dir, &holder);
  if (!lock) {
    std::fprintf(stderr, "ibvs batch: waiting for the lock of '%s' (held by %s)\n",
                 dir.string().c_str(), holder.Describe().c_str());
    lock = FolderLock::Acquire(dir);
    if (!lock) throw std::runtime_error("interrupted while waiting for '" + dir.string() + "'");
  }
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

/// What claiming a run's folder found.
enum class Claim {
  kClaimed,   ///< this batch holds the run's lock: it writes the run
  kComplete,  ///< the run is complete (another process finished it): nothing to do
  kHeld,      ///< another process writes it (or a signal interrupted the wait)
};

/// Claims `run_dir` for this batch — waiting for its lock when `wait` — and checks that it is
/// still to run; the lock goes to `*lock` (kClaimed), the holder to `*holder` (kHeld, no wait).
/// Throws when the folder or its lock file cannot be created.
Claim ClaimRun(const fs::path& run_dir, bool wait, FolderLock* lock, LockHolder* holder) {
  fs::create_directories(run_dir);
  std::optional<FolderLock> l =
      wait ? FolderLock::Acquire(run_dir) : FolderLock::TryAcquire(run_dir, holder);
  if (!l) return Claim::kHeld;
  if (!CompletedMetrics(run_dir).empty()) return Claim::kComplete;
  *lock = std::move(*l);
  return Claim::kClaimed;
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

  // ---- Run them, at most `jobs` at a time, each under its claim (batch.hpp) ----
  StopSignals stop_signals;
  Progress progress(static_cast<int>(selected.size()));
  // The claims of the runs being written here (released when they end; declared before the
  // executor, so that they outlive its processes), and the runs another process was writing
  // when this batch came to them (taken over when their writer lets go).
  std::map<size_t, FolderLock> claims;
  std::vector<std::pair<size_t, LockHolder>> deferred;
  int by_others = 0;  // runs found complete after another process wrote them
  std::unique_ptr<Executor> executor;
  if (options.process_per_run) {
    executor = std::make_unique<ProcessPerRun>(exe);
  } else {
    executor = std::make_unique<WorkerPool>(exe, jobs);
  }
  std::map<size_t, std::string> failures;  // selected index -> reason
  size_t next = 0;
  int finished_here = 0;
  const double cpu0 = ChildrenCpuSeconds();
  const auto tr = Clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - tr).count(); };
  auto log_of = [&](size_t i) { return (runs_dir / selected[i]->id / "ibvs.log").string(); };
  bool report = !queue.empty();
  // Claims run i and starts it; false when another process holds it (`holder`, no wait).
  auto claim_and_start = [&](size_t i, bool wait, LockHolder* holder) {
    const fs::path run_dir = runs_dir / selected[i]->id;
    FolderLock lock;
    std::string error;
    try {
      const Claim c = ClaimRun(run_dir, wait, &lock, holder);
      if (c == Claim::kHeld) return false;
      if (c == Claim::kComplete) ++by_others;
      if (c == Claim::kClaimed &&
          executor->Start(
              i, {sweep.base_scenario, selected[i]->overrides, run_dir.string(), log_of(i)},
              &error)) {
        claims.emplace(i, std::move(lock));
        return true;
      }
    } catch (const std::exception& e) {
      error = "cannot claim " + run_dir.string() + ": " + e.what();
    }
    if (!error.empty()) failures[i] = error;
    ++done;
    report = true;
    return true;
  };
  // A deferred run whose writer let go is claimed (or found complete); with `wait`, when none
  // is free, waits for the first. False when none was taken (or a signal ended the wait).
  auto take_over_deferred = [&](bool wait) {
    for (auto it = deferred.begin(); it != deferred.end(); ++it) {
      if (claim_and_start(it->first, false, &it->second)) {
        deferred.erase(it);
        return true;
      }
    }
    if (!wait || deferred.empty()) return false;
    progress.Note("waiting for run " + selected[deferred.front().first]->id +
                  ", being written by another process (" + deferred.front().second.Describe() +
                  ")");
    if (!claim_and_start(deferred.front().first, true, nullptr)) return false;
    deferred.erase(deferred.begin());
    return true;
  };
  while ((next < queue.size() || !deferred.empty() || executor->busy() > 0) && g_stop_signal == 0) {
    while (executor->busy() < jobs && g_stop_signal == 0) {
      if (next < queue.size()) {
        const size_t i = queue[next++];
        LockHolder holder;
        if (!claim_and_start(i, false, &holder)) {
          progress.Note("run " + selected[i]->id + " is being written by another process (" +
                        holder.Describe() + "); this batch leaves it to it");
          deferred.emplace_back(i, holder);
        }
        continue;
      }
      if (!take_over_deferred(executor->busy() == 0)) break;
    }
    if (report) {
      progress.Update(done, static_cast<int>(failures.size()), executor->busy(), finished_here,
                      elapsed());
      report = false;
    }
    if (executor->busy() == 0) continue;
    Ended ended;
    std::string error;
    if (!executor->WaitOne(&ended, &error)) {
      if (error.empty()) continue;  // a signal: the loop condition decides
      std::fprintf(stderr, "ibvs batch: %s\n", error.c_str());
      break;
    }
    ++done;
    ++finished_here;
    const size_t i = ended.run;
    claims.erase(i);  // its process is done with the folder
    if (!ended.failure.empty()) {
      failures[i] = ended.failure + ", see " + log_of(i);
    } else if (CompletedMetrics(runs_dir / selected[i]->id).empty()) {
      failures[i] = "exit 0 but no metrics.json, see " + log_of(i);
    }
    report = true;
  }
  if (report && g_stop_signal == 0) {
    progress.Update(done, static_cast<int>(failures.size()), 0, finished_here, elapsed());
  }

  // ---- Interrupted: stop the runs, leave the summary unwritten ----
  if (g_stop_signal != 0) {
    executor->StopAll();
    progress.End();
    std::fprintf(stderr,
                 "ibvs batch: interrupted (%s); %d of %zu runs finished; rerun the same command "
                 "to resume\n",
                 ::strsignal(g_stop_signal), done, selected.size());
    return kExitInterrupted;
  }
  executor.reset();  // the workers exit at the end of their input; reaped here (CPU below)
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
  const std::string others =
      by_others > 0 ? ", " + std::to_string(by_others) + " written by another process" : "";
  std::fprintf(stderr,
               "ibvs batch: %zu runs (%d ran, %d skipped%s), %zu failed; %.2f s wall, %.1f "
               "runs/min, runs' CPU %.2f s (%.0f %% of %u cores)\n",
               selected.size(), finished_here, skipped, others.c_str(), failures.size(), wall,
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
