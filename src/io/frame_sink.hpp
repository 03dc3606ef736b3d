// Camera images to files: a PNG sequence (frames/NNNNNN.png) and/or an MP4 video (OpenCV
// VideoWriter, mp4v), both under the output folder's temporary names until it commits. Both go
// through the media module (io/media.hpp), loaded only when a sink is enabled.
#pragma once

#include <filesystem>
#include <memory>
#include <opencv2/core.hpp>

#include "io/media.hpp"
#include "io/output_dir.hpp"

namespace ibvs {

struct FrameSinkOptions {
  bool png = false;    ///< DIR/frames/NNNNNN.png
  bool video = false;  ///< DIR/video.mp4
  double video_fps = 33.3;
  cv::Size size;  ///< image size (for the video)
};

class FrameSink {
 public:
  /// Throws OutputError when the video writer cannot be opened.
  FrameSink(OutputDir& dir, const FrameSinkOptions& options);
  bool enabled() const { return !frames_dir_.empty() || video_ != nullptr; }
  /// Writes image number `n` (grey or BGR); throws OutputError naming the file on failure.
  void Write(long n, const cv::Mat& image);
  void Close();

 private:
  std::filesystem::path frames_dir_;
  std::unique_ptr<media::VideoWriter> video_;
};

}  // namespace ibvs
