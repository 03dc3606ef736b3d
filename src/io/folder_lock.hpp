// One writer per output folder: an exclusive flock(2) on DIR/.ibvs.lock, held while a process
// writes DIR and removed when it is done. The file records its holder ("pid=1234 host=node7"),
// so that a second writer can say who is in the way.
//
// Why flock(2): the kernel releases the lock when its holder dies, however it dies (SIGKILL, a
// crash, a killed Slurm job), so a lock file left behind by a dead process is never "stale": the
// next writer simply takes it and rewrites the holder. No pid-liveness guessing, which would not
// work across hosts anyway. On NFS, Linux emulates flock with whole-file byte-range locks on the
// server, which other clients see (NFSv4, or NFSv3 with lockd) — but not with the `nolock` or
// `local_lock=flock` mount options (the lock is then local to one node), and a node that
// crashes keeps its locks until the server's lease ends (NFSv4: about 90 s). Lustre needs the
// `flock` mount option (`localflock` is node-local).
//
// Removing the file: the holder unlinks it while still holding the lock, then closes it. A
// process that opened the old file and was waiting gets the lock on an unlinked file; it notices
// (its descriptor and the path name different files) and starts over on the path, so two
// processes never both believe they hold the folder.
//
// Delegation: a batch claims a run's folder before it starts the process that writes it
// (`ibvs worker` or `ibvs run`, batch/batch.hpp). That child finds the lock held by its own
// parent on its own host and writes under its parent's claim (ForWriter); any other holder
// makes ForWriter throw.
//
// The descriptors are close-on-exec: a child started by the holder never keeps a lock alive.
#pragma once

#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>

namespace ibvs {

/// The lock cannot be taken: the folder is being written by someone else, or the lock file
/// cannot be created or locked (the message names the folder and the reason).
struct FolderLockError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Who holds a folder's lock, as its lock file records it.
struct LockHolder {
  long pid = 0;      ///< 0: not recorded (the holder is writing the file at this instant)
  std::string host;  ///< gethostname(2)
  /// "pid 1234 on host node7" (or "a process that has not recorded itself yet").
  std::string Describe() const;
};

/// This process as a holder.
LockHolder ThisProcess();

class FolderLock {
 public:
  /// The lock file's name inside the folder.
  static constexpr const char* kFileName = ".ibvs.lock";

  /// Holds nothing (also what ForWriter returns under a parent's claim).
  FolderLock() = default;
  FolderLock(FolderLock&& other) noexcept;
  FolderLock& operator=(FolderLock&& other) noexcept;
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;
  ~FolderLock() { Release(); }

  /// Takes the lock of the existing folder `dir` without waiting; std::nullopt when another
  /// process (or another FolderLock of this one) holds it, with the holder in `*holder`.
  /// Throws FolderLockError when the lock file cannot be created or locked.
  static std::optional<FolderLock> TryAcquire(const std::filesystem::path& dir,
                                              LockHolder* holder = nullptr);
  /// Waits for the lock of `dir`; std::nullopt when a signal interrupted the wait (EINTR; the
  /// signal handler must be installed without SA_RESTART).
  static std::optional<FolderLock> Acquire(const std::filesystem::path& dir);
  /// For a process about to write `dir`: the lock, or nothing held when the holder is this
  /// process's parent on this host (a batch that claimed the folder for it). Throws
  /// FolderLockError naming the folder and the holder otherwise.
  static FolderLock ForWriter(const std::filesystem::path& dir);

  bool held() const { return fd_ >= 0; }
  /// Removes the lock file and releases the lock (no-op when nothing is held).
  void Release();

 private:
  FolderLock(int fd, std::filesystem::path path) : fd_(fd), path_(std::move(path)) {}
  static std::optional<FolderLock> Lock(const std::filesystem::path& dir, bool wait,
                                        LockHolder* holder);
  int fd_ = -1;
  std::filesystem::path path_;
};

}  // namespace ibvs
