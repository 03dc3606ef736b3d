#include "io/frame_sink.hpp"

#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace ibvs {

FrameSink::FrameSink(OutputDir& dir, const FrameSinkOptions& o) {
  if (o.png) frames_dir_ = dir.Folder("frames");
  if (o.video) {
    const std::string path = dir.PartialFile("video.mp4").string();
    video_.open(path, cv::VideoWriter::fourcc('m', 'p', '4', 'v'), o.video_fps, o.size, true);
    if (!video_.isOpened()) throw OutputError("cannot open a video writer for '" + path + "'");
  }
}

void FrameSink::Write(long n, const cv::Mat& image) {
  if (!frames_dir_.empty()) {
    char name[32];
    std::snprintf(name, sizeof name, "%06ld.png", n);
    const std::string path = (frames_dir_ / name).string();
    // PNG compression level 1: faster to write than the default 3, files a little larger.
    if (!cv::imwrite(path, image, {cv::IMWRITE_PNG_COMPRESSION, 1})) {
      throw OutputError("cannot write frame '" + path + "'");
    }
  }
  if (video_.isOpened()) {
    cv::Mat bgr;
    if (image.channels() == 1) cv::cvtColor(image, bgr, cv::COLOR_GRAY2BGR);
    video_.write(image.channels() == 1 ? bgr : image);
  }
}

void FrameSink::Close() {
  if (video_.isOpened()) video_.release();
}

}  // namespace ibvs
