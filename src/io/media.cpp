#include "io/media.hpp"

#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>
#include <mutex>

#include "io/media_module.hpp"
#include "io/output_dir.hpp"

#ifndef IBVS_MEDIA_MODULE_BUILD_PATH
#error "IBVS_MEDIA_MODULE_BUILD_PATH (the module's path in the build folder) must be defined"
#endif

namespace ibvs::media {
namespace {

constexpr const char* kModuleName = "libibvs_media.so";

/// The table of the module, loaded once per process; throws OutputError when it cannot be.
const IbvsMediaApi& Api() {
  static std::once_flag once;
  static const IbvsMediaApi* api = nullptr;
  static std::string error;
  std::call_once(once, [] {
    const std::string path = ModulePath();
    void* lib = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (lib == nullptr) {
      error = "cannot load the media module '" + path +
              "' (needed to write images or video): " + ::dlerror();
      return;
    }
    using Entry = const IbvsMediaApi* (*)();
    auto entry = reinterpret_cast<Entry>(::dlsym(lib, "ibvs_media_api"));
    const IbvsMediaApi* table = entry != nullptr ? entry() : nullptr;
    if (table == nullptr || table->version != kIbvsMediaApiVersion) {
      error = "the media module '" + path + "' is not compatible with this ibvs (interface " +
              std::to_string(table != nullptr ? table->version : -1) + ", expected " +
              std::to_string(kIbvsMediaApiVersion) + "); rebuild the project";
      return;
    }
    api = table;
  });
  if (api == nullptr) throw OutputError(error);
  return *api;
}

}  // namespace

void Load() { (void)Api(); }

std::string ModulePath() {
  if (const char* env = std::getenv("IBVS_MEDIA_MODULE"); env != nullptr && *env != '\0') {
    return env;
  }
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const std::filesystem::path beside = exe.parent_path() / kModuleName;
    if (std::filesystem::is_regular_file(beside, ec)) return beside.string();
  }
  return IBVS_MEDIA_MODULE_BUILD_PATH;
}

void WriteImage(const std::string& path, const cv::Mat& image, const std::vector<int>& params) {
  if (!Api().write_image(path.c_str(), &image, params.data(), static_cast<int>(params.size()))) {
    throw OutputError("cannot write image '" + path + "'");
  }
}

VideoWriter::VideoWriter(const std::string& path, int fourcc, double fps, cv::Size size)
    : handle_(Api().video_open(path.c_str(), fourcc, fps, size.width, size.height)) {
  if (handle_ == nullptr) throw OutputError("cannot open a video writer for '" + path + "'");
}

VideoWriter::~VideoWriter() { Close(); }

void VideoWriter::Write(const cv::Mat& bgr) {
  if (handle_ != nullptr) Api().video_write(handle_, &bgr);
}

void VideoWriter::Close() {
  if (handle_ != nullptr) Api().video_close(handle_);
  handle_ = nullptr;
}

}  // namespace ibvs::media
