#include "io/output_dir.hpp"

#include <algorithm>
#include <cstring>
#include <system_error>

namespace ibvs {
namespace fs = std::filesystem;

const std::vector<std::string>& OutputDir::OutputNames() {
  static const std::vector<std::string> names{"metrics.json", "log.csv", "scenario.yaml", "frames",
                                              "video.mp4"};
  return names;
}

OutputDir::OutputDir(const std::string& dir) : dir_(dir) {
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec || !fs::is_directory(dir_)) {
    throw OutputError("cannot create output folder '" + dir +
                      "': " + (ec ? ec.message() : "not a directory"));
  }
  // One writer per folder: before anything in it is touched.
  try {
    lock_ = FolderLock::ForWriter(dir_);
  } catch (const FolderLockError& e) {
    throw OutputError(e.what());
  }
  // Remove an earlier run's outputs (metrics.json first: the folder stops looking complete).
  for (const std::string& name : OutputNames()) {
    fs::remove_all(dir_ / name, ec);
    fs::remove_all(Partial(name), ec);
    if (ec)
      throw OutputError("cannot remove old output '" + (dir_ / name).string() +
                        "': " + ec.message());
  }
  // Writability probe, so a read-only or full location fails before simulating.
  const fs::path probe = dir_ / ".write_probe.partial";
  {
    std::ofstream p(probe);
    p << "probe\n";
    p.flush();
    if (!p) {
      throw OutputError("output folder '" + dir + "' is not writable: " + std::strerror(errno));
    }
  }
  fs::remove(probe, ec);
}

fs::path OutputDir::Partial(const std::string& name) const {
  // "log.csv" → "log.partial.csv": the extension stays last (OpenCV picks a video container
  // by it).
  const fs::path n(name);
  return dir_ / (n.stem().string() + ".partial" + n.extension().string());
}

fs::path OutputDir::PartialFile(const std::string& name) {
  if (std::find(pending_.begin(), pending_.end(), name) == pending_.end()) pending_.push_back(name);
  return Partial(name);
}

std::ofstream OutputDir::Open(const std::string& name) {
  std::ofstream out(Partial(name), std::ios::binary);
  if (!out) {
    throw OutputError("cannot write '" + Partial(name).string() + "': " + std::strerror(errno));
  }
  if (std::find(pending_.begin(), pending_.end(), name) == pending_.end()) pending_.push_back(name);
  return out;
}

fs::path OutputDir::Folder(const std::string& name) {
  const fs::path p = Partial(name);
  std::error_code ec;
  fs::create_directories(p, ec);
  if (ec) throw OutputError("cannot create '" + p.string() + "': " + ec.message());
  if (std::find(pending_.begin(), pending_.end(), name) == pending_.end()) pending_.push_back(name);
  return p;
}

void OutputDir::Check(const std::ostream& s, const std::string& name) const {
  if (!s) throw OutputError("write failed for '" + Partial(name).string() + "' (disk full?)");
}

void OutputDir::Commit(const std::string& last) {
  std::stable_partition(pending_.begin(), pending_.end(),
                        [&](const std::string& n) { return n != last; });
  for (const std::string& name : pending_) {
    std::error_code ec;
    fs::rename(Partial(name), dir_ / name, ec);
    if (ec) throw OutputError("cannot rename '" + Partial(name).string() + "': " + ec.message());
  }
  pending_.clear();
}

}  // namespace ibvs
