// The C ABI between io/media.cpp and the module libibvs_media.so (media_module.cpp): one table
// of functions, versioned. Both sides are built from this tree against the same OpenCV, so a
// cv::Mat may cross it by pointer; a module of another version is refused.
#pragma once

#include <opencv2/core.hpp>

extern "C" {

constexpr int kIbvsMediaApiVersion = 1;

struct IbvsMediaApi {
  int version;  ///< kIbvsMediaApiVersion of the module
  /// cv::imwrite(path, image, params[0..n)); false on failure.
  bool (*write_image)(const char* path, const cv::Mat* image, const int* params, int n);
  /// A cv::VideoWriter opened on path (colour), or null when it cannot be opened.
  void* (*video_open)(const char* path, int fourcc, double fps, int width, int height);
  void (*video_write)(void* writer, const cv::Mat* bgr);
  void (*video_close)(void* writer);  ///< releases and deletes the writer
};

/// The module's one exported symbol.
const IbvsMediaApi* ibvs_media_api();
}
