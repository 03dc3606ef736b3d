#include "io/folder_lock.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <utility>

namespace ibvs {
namespace fs = std::filesystem;
namespace {

std::string HostName() {
  char buf[256] = {};
  if (::gethostname(buf, sizeof buf - 1) != 0) return "unknown";
  return buf;
}

/// `fd` is the file that `path` names now (not one unlinked or replaced since it was opened).
bool SameFile(int fd, const fs::path& path) {
  struct stat a {};
  struct stat b {};
  return ::fstat(fd, &a) == 0 && ::stat(path.c_str(), &b) == 0 && a.st_dev == b.st_dev &&
         a.st_ino == b.st_ino;
}

LockHolder ReadHolder(int fd) {
  char buf[512] = {};
  const ssize_t n = ::pread(fd, buf, sizeof buf - 1, 0);
  LockHolder h;
  if (n <= 0) return h;
  char host[256] = {};
  if (std::sscanf(buf, "pid=%ld host=%255s", &h.pid, host) == 2) {
    h.host = host;
  } else {
    h.pid = 0;
  }
  return h;
}

/// Records `h` in the lock file (a stale holder's longer text is cut off).
void WriteHolder(int fd, const LockHolder& h) {
  const std::string text = "pid=" + std::to_string(h.pid) + " host=" + h.host + "\n";
  if (::pwrite(fd, text.data(), text.size(), 0) == static_cast<ssize_t>(text.size())) {
    (void)!::ftruncate(fd, static_cast<off_t>(text.size()));
  }
}

std::string LockErrorText(const fs::path& path, int err) {
  std::string text = "cannot lock '" + path.string() + "': " + std::strerror(err);
  if (err == ENOLCK || err == EOPNOTSUPP) {
    text += " (the file system does not support flock; on NFS, mount without 'nolock')";
  }
  return text;
}

}  // namespace

std::string LockHolder::Describe() const {
  if (pid <= 0) return "a process that has not recorded itself yet";
  return "pid " + std::to_string(pid) + " on host " + host;
}

LockHolder ThisProcess() {
  LockHolder h;
  h.pid = static_cast<long>(::getpid());
  h.host = HostName();
  return h;
}

FolderLock::FolderLock(FolderLock&& other) noexcept
    : fd_(std::exchange(other.fd_, -1)), path_(std::move(other.path_)) {}

FolderLock& FolderLock::operator=(FolderLock&& other) noexcept {
  if (this != &other) {
    Release();
    fd_ = std::exchange(other.fd_, -1);
    path_ = std::move(other.path_);
  }
  return *this;
}

void FolderLock::Release() {
  if (fd_ < 0) return;
  // Unlink while holding: a waiter that then gets this file sees it is gone (Lock).
  ::unlink(path_.c_str());
  ::close(fd_);
  fd_ = -1;
}

std::optional<FolderLock> FolderLock::Lock(const fs::path& dir, bool wait, LockHolder* holder) {
  const fs::path path = dir / kFileName;
  for (;;) {
    const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW, 0644);
    if (fd < 0) {
      throw FolderLockError("output folder '" + dir.string() +
                            "' is not writable: cannot create its lock file " + kFileName + ": " +
                            std::strerror(errno));
    }
    if (::flock(fd, wait ? LOCK_EX : LOCK_EX | LOCK_NB) != 0) {
      const int err = errno;
      const bool current = SameFile(fd, path);
      if (holder != nullptr) *holder = ReadHolder(fd);
      ::close(fd);
      if (err == EWOULDBLOCK && !wait) {
        if (!current) continue;  // released and removed meanwhile: try the new file
        return std::nullopt;
      }
      if (err == EINTR && wait) return std::nullopt;
      throw FolderLockError(LockErrorText(path, err));
    }
    // Locked — but maybe a file that its last holder removed while we waited: start over.
    if (!SameFile(fd, path)) {
      ::close(fd);
      continue;
    }
    WriteHolder(fd, ThisProcess());
    return FolderLock(fd, path);
  }
}

std::optional<FolderLock> FolderLock::TryAcquire(const fs::path& dir, LockHolder* holder) {
  return Lock(dir, false, holder);
}

std::optional<FolderLock> FolderLock::Acquire(const fs::path& dir) {
  return Lock(dir, true, nullptr);
}

FolderLock FolderLock::ForWriter(const fs::path& dir) {
  LockHolder holder;
  std::optional<FolderLock> lock = TryAcquire(dir, &holder);
  if (lock) return std::move(*lock);
  if (holder.pid == static_cast<long>(::getppid()) && holder.host == HostName()) {
    return FolderLock();  // our parent (a batch) claimed this folder for us
  }
  throw FolderLockError("output folder '" + dir.string() +
                        "' is being written by another process (" + holder.Describe() +
                        "); wait for it to finish or choose another folder");
}

}  // namespace ibvs
