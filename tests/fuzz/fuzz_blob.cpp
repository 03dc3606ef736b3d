// Harness (d): the blob extractor on arbitrary images; see fuzz_entries.hpp.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <opencv2/core.hpp>
#include <typeinfo>

#include "fuzz_entries.hpp"
#include "vision/blob_extractor.hpp"

namespace ibvs::fuzz {
namespace {

std::string Describe(const std::exception& e) {
  return std::string("unexpected exception ") + typeid(e).name() + ": " + e.what();
}

std::string CheckPoints(const TargetPointsPx& t, int w, int h, const char* who) {
  if (!t.valid()) return "";
  for (int k = 0; k < kNumTargetPoints; ++k) {
    const Vec2& p = t.point_px[static_cast<std::size_t>(k)];
    if (!(std::isfinite(p.x()) && std::isfinite(p.y()) && p.x() >= 0.0 && p.y() >= 0.0 &&
          p.x() <= w - 1 && p.y() <= h - 1)) {
      char buf[200];
      std::snprintf(buf, sizeof(buf), "%s: point %d = (%g, %g) outside the %dx%d image (status %d)",
                    who, k, p.x(), p.y(), w, h, static_cast<int>(t.status));
      return buf;
    }
  }
  return "";
}

}  // namespace

std::string BlobImage(const std::uint8_t* data, std::size_t size) {
  if (size < 3) return "";
  const int w = 1 + data[0], h = 1 + data[1];
  static const int kTypes[3] = {CV_8UC1, CV_8UC3, CV_8UC4};
  cv::Mat image(h, w, kTypes[data[2] % 3], cv::Scalar::all(0));
  const std::size_t n = std::min(size - 3, image.total() * image.elemSize());
  std::copy(data + 3, data + 3 + n, image.data);  // continuous: freshly allocated
  try {
    std::string r = CheckPoints(vision::ExtractTargetPoints(image), w, h, "ExtractTargetPoints");
    if (!r.empty()) return r;
    vision::BlobTracker tracker;
    for (int i = 0; i < 2; ++i) {
      r = CheckPoints(tracker.Update(image), w, h, "BlobTracker::Update");
      if (!r.empty()) return r;
    }
  } catch (const std::exception& e) {
    return Describe(e);
  }
  return "";
}

}  // namespace ibvs::fuzz
