// One writer per folder (io/folder_lock.hpp): a second locker is told the holder's pid and host;
// releasing removes the lock file; a dead holder's file is taken over; a waiter gets the lock
// once its holder lets go; a child writes under its parent's claim; OutputDir refuses a folder
// that another process writes before touching anything in it. The other process is a forked
// child that holds the lock until told (support/lock_holder.hpp): no timing involved.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "io/folder_lock.hpp"
#include "io/output_dir.hpp"
#include "support/lock_holder.hpp"

namespace ibvs {
namespace {
namespace fs = std::filesystem;

/// A fresh folder per test (ctest runs the tests in parallel processes).
fs::path TestDir() {
  const fs::path d =
      fs::path(IBVS_TEST_IO_DIR) / ::testing::UnitTest::GetInstance()->current_test_info()->name();
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string Text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string Recorded(long pid) {
  return "pid=" + std::to_string(pid) + " host=" + ThisProcess().host + "\n";
}

TEST(FolderLock, ASecondLockerIsToldTheHolder) {
  const fs::path dir = TestDir();
  std::optional<FolderLock> first = FolderLock::TryAcquire(dir);
  ASSERT_TRUE(first && first->held());
  EXPECT_EQ(Text(dir / FolderLock::kFileName), Recorded(::getpid()));
  // flock belongs to the open file: a second lock in this process is refused too.
  LockHolder holder;
  EXPECT_FALSE(FolderLock::TryAcquire(dir, &holder));
  EXPECT_EQ(holder.pid, ::getpid());
  EXPECT_EQ(holder.host, ThisProcess().host);
  EXPECT_EQ(holder.Describe(),
            "pid " + std::to_string(::getpid()) + " on host " + ThisProcess().host);
}

TEST(FolderLock, ReleaseRemovesTheFileAndFreesTheFolder) {
  const fs::path dir = TestDir();
  {
    std::optional<FolderLock> lock = FolderLock::TryAcquire(dir);
    ASSERT_TRUE(lock);
    FolderLock moved = std::move(*lock);  // the holder is the moved-to object
    EXPECT_FALSE(lock->held());
    EXPECT_TRUE(moved.held());
  }
  EXPECT_FALSE(fs::exists(dir / FolderLock::kFileName));
  std::optional<FolderLock> again = FolderLock::TryAcquire(dir);
  ASSERT_TRUE(again);
  again->Release();
  EXPECT_FALSE(again->held());
  EXPECT_FALSE(fs::exists(dir / FolderLock::kFileName));
}

TEST(FolderLock, AnotherProcessHoldsItUntilItLetsGo) {
  const fs::path dir = TestDir();
  test::LockHolderProcess other(dir);
  ASSERT_TRUE(other.locked());
  const long pid = other.pid();
  LockHolder holder;
  EXPECT_FALSE(FolderLock::TryAcquire(dir, &holder));
  EXPECT_EQ(holder.pid, pid);
  other.LetGo();
  EXPECT_FALSE(fs::exists(dir / FolderLock::kFileName));
  EXPECT_TRUE(FolderLock::TryAcquire(dir));
}

TEST(FolderLock, ADeadHoldersFileIsTakenOver) {
  const fs::path dir = TestDir();
  test::LockHolderProcess other(dir);
  ASSERT_TRUE(other.locked());
  const long pid = other.pid();
  other.Kill();  // no clean-up: its file stays, naming it; the kernel dropped its flock
  ASSERT_EQ(Text(dir / FolderLock::kFileName), Recorded(pid));
  std::optional<FolderLock> lock = FolderLock::TryAcquire(dir);
  ASSERT_TRUE(lock);
  EXPECT_EQ(Text(dir / FolderLock::kFileName), Recorded(::getpid()));
}

TEST(FolderLock, AcquireWaitsForTheHolder) {
  const fs::path dir = TestDir();
  test::LockHolderProcess other(dir);
  ASSERT_TRUE(other.locked());
  other.Signal();  // it lets go whenever it runs: before or during the wait below
  std::optional<FolderLock> lock = FolderLock::Acquire(dir);
  ASSERT_TRUE(lock && lock->held());
  EXPECT_EQ(Text(dir / FolderLock::kFileName), Recorded(::getpid()));
  other.LetGo();
  // Still ours, and only ours, after the other one removed its (unlinked) file.
  EXPECT_TRUE(fs::exists(dir / FolderLock::kFileName));
  EXPECT_FALSE(FolderLock::TryAcquire(dir));
}

TEST(FolderLock, ForWriterNamesTheFolderAndTheHolder) {
  const fs::path dir = TestDir();
  test::LockHolderProcess other(dir);
  ASSERT_TRUE(other.locked());
  try {
    (void)FolderLock::ForWriter(dir);
    FAIL() << "expected FolderLockError";
  } catch (const FolderLockError& e) {
    EXPECT_EQ(std::string(e.what()),
              "output folder '" + dir.string() + "' is being written by another process (pid " +
                  std::to_string(other.pid()) + " on host " + ThisProcess().host +
                  "); wait for it to finish or choose another folder");
  }
}

// A batch claims a run's folder, then starts the process that writes it: that child writes
// under its parent's claim, and leaves the claim (and its file) to the parent.
TEST(FolderLock, AChildWritesUnderItsParentsClaim) {
  const fs::path dir = TestDir();
  std::optional<FolderLock> claim = FolderLock::TryAcquire(dir);
  ASSERT_TRUE(claim);
  const pid_t child = ::fork();
  if (child == 0) {
    int code = 1;
    try {
      code = FolderLock::ForWriter(dir).held() ? 2 : 0;
    } catch (const FolderLockError&) {
      code = 3;
    }
    ::_exit(code);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);  // 3: refused, 2: it took a lock of its own
  EXPECT_EQ(Text(dir / FolderLock::kFileName), Recorded(::getpid()));
  EXPECT_FALSE(FolderLock::TryAcquire(dir));
}

TEST(OutputDir, ASecondWriterFailsBeforeTouchingTheFolder) {
  const fs::path dir = TestDir();
  std::ofstream(dir / "metrics.json") << "{}\n";  // an earlier run's outputs
  test::LockHolderProcess other(dir);
  ASSERT_TRUE(other.locked());
  try {
    OutputDir out(dir.string());
    FAIL() << "expected OutputError";
  } catch (const OutputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("'" + dir.string() + "' is being written by another process (pid " +
                        std::to_string(other.pid()) + " on host " + ThisProcess().host + ")"),
              std::string::npos)
        << what;
  }
  EXPECT_TRUE(fs::exists(dir / "metrics.json"));  // nothing was removed
  other.LetGo();
  {
    OutputDir out(dir.string());  // the folder is free: opened, the old outputs removed
    EXPECT_FALSE(fs::exists(dir / "metrics.json"));
    EXPECT_TRUE(fs::exists(dir / FolderLock::kFileName));
    std::ofstream f = out.Open("metrics.json");
    f << "{}\n";
    f.close();
    out.Commit();
  }
  EXPECT_TRUE(fs::exists(dir / "metrics.json"));
  EXPECT_FALSE(fs::exists(dir / FolderLock::kFileName));  // removed with the OutputDir
}

}  // namespace
}  // namespace ibvs
