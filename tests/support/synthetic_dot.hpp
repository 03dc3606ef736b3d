// Synthetic test images: an anti-aliased bright disc at a sub-pixel position, and its centroid.
// Pixel coordinates follow common/camera_model.hpp: the centre of pixel (col, row) is at
// (col, row); pixel (0, 0) covers [−½, ½]².
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "common/frames.hpp"

namespace ibvs::test {

/// Supersampled-coordinate of a pixel coordinate x at factor S: the S×S block of pixel j spans
/// supersampled pixels jS … jS + S − 1, whose centres average to S(j + ½) − ½.
inline double Supersampled(double x, int S) { return S * (x + 0.5) - 0.5; }

/// Filled disc of `level` and radius r_px centred at `centre_px`, drawn at S× resolution with
/// cv::circle's sub-pixel shift and area-averaged to `size` (INTER_AREA on an exact S× grid).
inline cv::Mat RenderDisc(cv::Size size, const Vec2& centre_px, double r_px, int level, int S) {
  constexpr int kShift = 8;
  constexpr double kOne = 1 << kShift;
  cv::Mat hi(size.height * S, size.width * S, CV_8UC1, cv::Scalar(0));
  const cv::Point c(cvRound(Supersampled(centre_px.x(), S) * kOne),
                    cvRound(Supersampled(centre_px.y(), S) * kOne));
  cv::circle(hi, c, cvRound(r_px * S * kOne), cv::Scalar(level), cv::FILLED, cv::LINE_8, kShift);
  cv::Mat out;
  cv::resize(hi, out, size, 0, 0, cv::INTER_AREA);
  return out;
}

/// Intensity-weighted centroid (col, row) of `img` (any single-channel depth) over `roi`,
/// in the coordinates of the full image, with `background` subtracted.
inline Vec2 Centroid(const cv::Mat& img, const cv::Rect& roi, double background = 0.0) {
  cv::Mat f;
  img(roi).convertTo(f, CV_64F);
  double s = 0, sc = 0, sr = 0;
  for (int r = 0; r < f.rows; ++r) {
    for (int c = 0; c < f.cols; ++c) {
      const double w = f.at<double>(r, c) - background;
      s += w;
      sc += w * (roi.x + c);
      sr += w * (roi.y + r);
    }
  }
  return {sc / s, sr / s};
}

}  // namespace ibvs::test
