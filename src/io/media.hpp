// Image and video files, through a module loaded on first use (libibvs_media.so): OpenCV's
// imgcodecs and videoio pull in ≈ 200 shared libraries (GDAL, GDCM, FFmpeg, GStreamer …) that a
// run writing no frames never needs, and loading them cost most of every process's start-up
// (`ibvs --help`: 0.28 s with them, 0.08 s without; 264 → 50 libraries). The module is found, in
// order, at $IBVS_MEDIA_MODULE, next to the running executable, and in the build folder it was
// built in; a missing or incompatible module is an OutputError naming the path and the reason.
#pragma once

#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace ibvs::media {

/// Loads the module now (a run that will write frames fails before it simulates anything);
/// throws OutputError naming the module and the reason.
void Load();

/// cv::imwrite through the module; throws OutputError naming the file when it fails.
void WriteImage(const std::string& path, const cv::Mat& image, const std::vector<int>& params = {});

/// cv::VideoWriter through the module (BGR frames of the opened size).
class VideoWriter {
 public:
  /// Throws OutputError naming the file when the writer cannot be opened.
  VideoWriter(const std::string& path, int fourcc, double fps, cv::Size size);
  ~VideoWriter();
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;
  void Write(const cv::Mat& bgr);
  void Close();

 private:
  void* handle_ = nullptr;
};

/// The module's path as it would be loaded now (for messages and tests).
std::string ModulePath();

}  // namespace ibvs::media
