// Test helper: a child process that holds a folder's lock (io/folder_lock.hpp) until the test
// lets it go — the "other writer" of the lock tests, with no timing involved: the constructor
// returns once the child holds the lock (or failed to take it).
//
//   ibvs::test::LockHolderProcess holder(dir);
//   ASSERT_TRUE(holder.locked());
//   ... a second writer on `dir` must fail, naming holder.pid() ...
//   holder.LetGo();      // the child releases the lock (removing its file) and exits
//   holder.Kill();       // or: SIGKILL, the lock file stays behind (a dead holder's)
#pragma once

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <filesystem>
#include <optional>

#include "io/folder_lock.hpp"

namespace ibvs::test {

class LockHolderProcess {
 public:
  explicit LockHolderProcess(const std::filesystem::path& dir) {
    int ready[2], go[2];
    if (::pipe(ready) != 0 || ::pipe(go) != 0) return;
    pid_ = ::fork();
    if (pid_ == 0) {
      ::close(ready[0]);
      ::close(go[1]);
      std::optional<FolderLock> lock = FolderLock::TryAcquire(dir);
      char c = lock ? 'y' : 'n';
      (void)!::write(ready[1], &c, 1);
      (void)!::read(go[0], &c, 1);  // a byte or end of file: let go
      if (lock) lock->Release();
      ::_exit(0);
    }
    ::close(ready[1]);
    ::close(go[0]);
    go_ = go[1];
    char c = 'n';
    locked_ = pid_ > 0 && ::read(ready[0], &c, 1) == 1 && c == 'y';
    ::close(ready[0]);
  }
  ~LockHolderProcess() { Wait(); }
  LockHolderProcess(const LockHolderProcess&) = delete;
  LockHolderProcess& operator=(const LockHolderProcess&) = delete;

  bool locked() const { return locked_; }
  long pid() const { return static_cast<long>(pid_); }

  /// Tells the child to release the lock and exit, without waiting for it.
  void Signal() {
    if (go_ >= 0) ::close(go_);
    go_ = -1;
  }
  /// Releases the lock (the child removes the file) and reaps the child.
  void LetGo() { Wait(); }
  /// Kills the child (SIGKILL: no clean-up; the kernel drops its flock) and reaps it.
  void Kill() {
    if (pid_ > 0) ::kill(pid_, SIGKILL);
    Wait();
  }

 private:
  void Wait() {
    Signal();
    if (pid_ <= 0) return;
    int status = 0;
    while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
    }
    pid_ = -1;
  }
  pid_t pid_ = -1;
  int go_ = -1;
  bool locked_ = false;
};

}  // namespace ibvs::test
