#include "io/frame_sink.hpp"

#include <cstdio>
#include <opencv2/imgproc.hpp>

namespace ibvs {

FrameSink::FrameSink(OutputDir& dir, const FrameSinkOptions& o) {
  if (o.png || o.video) media::Load();
  if (o.png) frames_dir_ = dir.Folder("frames");
  if (o.video) {
    const std::string path = dir.PartialFile("video.mp4").string();
    const int mp4v = 'm' | ('p' << 8) | ('4' << 16) | ('v' << 24);  // cv::VideoWriter::fourcc
    video_ = std::make_unique<media::VideoWriter>(path, mp4v, o.video_fps, o.size);
  }
}

void FrameSink::Write(long n, const cv::Mat& image) {
  if (!frames_dir_.empty()) {
    char name[32];
    std::snprintf(name, sizeof name, "%06ld.png", n);
    const std::string path = (frames_dir_ / name).string();
    // PNG compression level 1: faster to write than the default 3, files a little larger.
    constexpr int kPngCompression = 16;  // cv::IMWRITE_PNG_COMPRESSION
    media::WriteImage(path, image, {kPngCompression, 1});
  }
  if (video_ != nullptr) {
    cv::Mat bgr;
    if (image.channels() == 1) cv::cvtColor(image, bgr, cv::COLOR_GRAY2BGR);
    video_->Write(image.channels() == 1 ? bgr : image);
  }
}

void FrameSink::Close() {
  if (video_ != nullptr) video_->Close();
}

}  // namespace ibvs
