// libibvs_media.so: OpenCV's image and video writers behind the table of media_module.hpp.
#include "io/media_module.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <vector>

namespace {

bool WriteImage(const char* path, const cv::Mat* image, const int* params, int n) {
  return cv::imwrite(path, *image, std::vector<int>(params, params + n));
}

void* VideoOpen(const char* path, int fourcc, double fps, int width, int height) {
  auto* w = new cv::VideoWriter(path, fourcc, fps, cv::Size(width, height), true);
  if (w->isOpened()) return w;
  delete w;
  return nullptr;
}

void VideoWrite(void* writer, const cv::Mat* bgr) {
  static_cast<cv::VideoWriter*>(writer)->write(*bgr);
}

void VideoClose(void* writer) {
  auto* w = static_cast<cv::VideoWriter*>(writer);
  w->release();
  delete w;
}

const IbvsMediaApi kApi{kIbvsMediaApiVersion, WriteImage, VideoOpen, VideoWrite, VideoClose};

}  // namespace

extern "C" __attribute__((visibility("default"))) const IbvsMediaApi* ibvs_media_api() {
  return &kApi;
}
