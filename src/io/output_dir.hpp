// A run's output folder, written so that an interrupted run never leaves files that look
// complete: every file is first written under a temporary name ("x.partial.ext") and renamed
// into place by Commit(); metrics.json is renamed last, so its presence marks a finished run.
// Opening the folder takes its lock (io/folder_lock.hpp: one writer per folder; a second
// concurrent writer gets an OutputError naming the holder's pid and host), removes the outputs
// of an earlier run and checks that it is writable, before anything is simulated. The lock is
// held until the OutputDir is destroyed; its file, DIR/.ibvs.lock, is then removed.
#pragma once

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "io/folder_lock.hpp"

namespace ibvs {

struct OutputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class OutputDir {
 public:
  /// Creates `dir` (and parents) and locks it; throws OutputError with the path and the reason
  /// (for a folder that another process writes: its pid and host).
  explicit OutputDir(const std::string& dir);
  /// Opens `name` for writing under its temporary name.
  std::ofstream Open(const std::string& name);
  /// Temporary path of `name` for writers that open files themselves (e.g. a video).
  std::filesystem::path PartialFile(const std::string& name);
  /// Temporary folder for `name` (e.g. frames/), created on first call.
  std::filesystem::path Folder(const std::string& name);
  /// Throws OutputError if `s` failed (disk full, I/O error).
  void Check(const std::ostream& s, const std::string& name) const;
  /// Renames every temporary file and folder into place; `last` (if opened) goes last.
  void Commit(const std::string& last = "metrics.json");
  const std::filesystem::path& path() const { return dir_; }

  /// The names a run may produce; removed when a folder is opened for a new run.
  static const std::vector<std::string>& OutputNames();

 private:
  std::filesystem::path Partial(const std::string& name) const;
  std::filesystem::path dir_;
  FolderLock lock_;
  std::vector<std::string> pending_;
};

}  // namespace ibvs
