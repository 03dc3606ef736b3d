// Lens distortion check for the perception: the renderer renders an ideal centred pinhole and
// then applies principal offset, Brown–Conrady distortion and non-square pixels by one cv::remap
// (src/sensing/renderer.cpp); the perception undoes it with Undistort (common/camera_model.hpp).
// Here, on synthetic images, a bright dot at a known ideal position, distorted by a remap
// built from the same model, must land where ProjectToPixel predicts.
#include <gtest/gtest.h>

#include <cstdio>
#include <opencv2/imgproc.hpp>

#include "common/camera_model.hpp"
#include "support/synthetic_dot.hpp"

namespace ibvs {
namespace {

using test::Centroid;
using test::RenderDisc;
using test::Supersampled;

/// 640×480, fx = 500 px, fy ≈ 476 px, principal point off-centre, barrel distortion.
CameraIntrinsics DistortedCamera() {
  CameraIntrinsics K;
  K.focal_length_m = 2.8e-3;
  K.pixel_size_m = 5.6e-6;
  K.pixel_height_m = 5.88e-6;
  K.width_px = 640;
  K.height_px = 480;
  K.principal_offset_col_px = 6.5;
  K.principal_offset_row_px = -4.25;
  K.k1 = -0.1;
  K.k2 = 0.01;
  K.p1 = 1e-3;
  K.p2 = -5e-4;
  K.k3 = -1e-3;
  return K;
}

/// The ideal image MuJoCo renders for K: centred principal point, square pixels of K's height,
/// no distortion (as in renderer.cpp).
CameraIntrinsics IdealCamera(const CameraIntrinsics& K) {
  CameraIntrinsics ideal = K;
  ideal.principal_offset_col_px = ideal.principal_offset_row_px = 0;
  ideal.pixel_size_m = ideal.pixel_height_m = K.pixel_h();
  ideal.k1 = ideal.k2 = ideal.p1 = ideal.p2 = ideal.k3 = 0;
  return ideal;
}

/// Output (distorted) pixel → ideal pixel: xd = ((c − cx)/fx, (r − cy)/fy), xn = Undistort(xd),
/// ideal = (cx' + fx' xn.x, cy' + fy' xn.y).
Vec2 IdealFromDistortedPixel(const CameraIntrinsics& K, const CameraIntrinsics& ideal,
                             const Vec2& px) {
  const Vec2 xd((px.x() - K.cx_px()) / K.fx_px(), (px.y() - K.cy_px()) / K.fy_px());
  const Vec2 xn = Undistort(K, xd);
  return {ideal.cx_px() + ideal.fx_px() * xn.x(), ideal.cy_px() + ideal.fy_px() * xn.y()};
}

/// The test grid of normalised ideal coordinates: centre, edges and corners of the image.
std::vector<Vec2> GridPoints() {
  std::vector<Vec2> pts;
  for (double x : {-0.55, -0.2, 0.0, 0.3, 0.55})
    for (double y : {-0.42, -0.1, 0.0, 0.25, 0.42}) pts.emplace_back(x, y);
  return pts;
}

TEST(Distortion, UndistortInvertsDistortOverTheImage) {
  const CameraIntrinsics K = DistortedCamera();
  for (double x = -0.6; x <= 0.6; x += 0.05) {
    for (double y = -0.45; y <= 0.45; y += 0.05) {
      const Vec2 xn(x, y);
      EXPECT_LT((Undistort(K, Distort(K, xn)) - xn).norm(), 1e-12) << x << " " << y;
      // ProjectToPixel is the distorted pinhole (2.16).
      const Vec3 p_C(2.0 * x, 2.0 * y, 2.0);
      const Vec2 px = PixelFromSensor(K, K.focal_length_m * Distort(K, xn));
      EXPECT_LT((ProjectToPixel(K, p_C) - px).norm(), 1e-9);
    }
  }
}

// Exact image formation: each output pixel is the area mean of the distorted continuous image,
// sampled 8×8 per pixel through the distortion map and area-averaged. The centroid of a disc
// of radius 2.5 px (ideal image) lands on ProjectToPixel's distorted position within 0.1 px.
TEST(Distortion, DotCentroidLandsAtDistortedProjection) {
  const CameraIntrinsics K = DistortedCamera(), ideal = IdealCamera(K);
  constexpr int S = 8, kHalf = 12;  // supersampling; output window half-size, px
  constexpr double kRadius = 2.5;
  double worst = 0, worst_shift = 0;
  for (const Vec2& xn : GridPoints()) {
    const Vec3 p_C(xn.x(), xn.y(), 1.0);
    const Vec2 expected = ProjectToPixel(K, p_C);
    const Vec2 ideal_px = ProjectToPixel(ideal, p_C);
    worst_shift = std::max(worst_shift, (expected - ideal_px).norm());

    // Ideal image: the disc, supersampled S×, in a local window.
    const cv::Point ideal_org(cvRound(ideal_px.x()) - 2 * kHalf, cvRound(ideal_px.y()) - 2 * kHalf);
    cv::Mat ideal_hi(4 * kHalf * S, 4 * kHalf * S, CV_8UC1, cv::Scalar(0));
    {
      constexpr int kShift = 8;
      const Vec2 c = ideal_px - Vec2(ideal_org.x, ideal_org.y);
      cv::circle(
          ideal_hi,
          cv::Point(cvRound(Supersampled(c.x(), S) * 256), cvRound(Supersampled(c.y(), S) * 256)),
          cvRound(kRadius * S * 256), cv::Scalar(255), cv::FILLED, cv::LINE_8, kShift);
    }
    // Distorted output window, sampled S× through the model, then area-averaged.
    const cv::Rect win(cvRound(expected.x()) - kHalf, cvRound(expected.y()) - kHalf, 2 * kHalf + 1,
                       2 * kHalf + 1);
    cv::Mat mx(win.height * S, win.width * S, CV_32FC1), my(mx.size(), CV_32FC1);
    for (int r = 0; r < mx.rows; ++r) {
      for (int c = 0; c < mx.cols; ++c) {
        const Vec2 out_px(win.x + (c + 0.5) / S - 0.5, win.y + (r + 0.5) / S - 0.5);
        const Vec2 src = IdealFromDistortedPixel(K, ideal, out_px);
        mx.at<float>(r, c) = static_cast<float>(Supersampled(src.x() - ideal_org.x, S));
        my.at<float>(r, c) = static_cast<float>(Supersampled(src.y() - ideal_org.y, S));
      }
    }
    cv::Mat out_hi, out;
    cv::remap(ideal_hi, out_hi, mx, my, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(0));
    out_hi.convertTo(out_hi, CV_32F);
    cv::resize(out_hi, out, win.size(), 0, 0, cv::INTER_AREA);
    cv::Mat full(K.height_px, K.width_px, CV_32FC1, cv::Scalar(0));
    out.copyTo(full(win));
    const Vec2 centroid = Centroid(full, win);
    const double err = (centroid - expected).norm();
    worst = std::max(worst, err);
    EXPECT_LT(err, 0.1) << "xn " << xn.transpose() << " expected " << expected.transpose()
                        << " centroid " << centroid.transpose();
  }
  // The check has power: distortion and offset move the dots by up to worst_shift px.
  EXPECT_GT(worst_shift, 5.0);
  std::printf(
      "[ measured ] supersampled remap: worst centroid error %.4f px (max shift from "
      "ideal %.2f px)\n",
      worst, worst_shift);
}

// The renderer's pipeline: the ideal image at 1× (an anti-aliased disc of radius 3 px), one
// cv::remap with INTER_LINEAR through the renderer's map. Centroid within 0.1 px.
TEST(Distortion, RendererStyleRemapPutsTheDotAtTheDistortedProjection) {
  const CameraIntrinsics K = DistortedCamera(), ideal = IdealCamera(K);
  constexpr int kHalf = 12;
  double worst = 0;
  for (const Vec2& xn : GridPoints()) {
    const Vec3 p_C(xn.x(), xn.y(), 1.0);
    const Vec2 expected = ProjectToPixel(K, p_C);
    const cv::Mat ideal_img =
        RenderDisc({K.width_px, K.height_px}, ProjectToPixel(ideal, p_C), 3.0, 255, 8);
    const cv::Rect win(cvRound(expected.x()) - kHalf, cvRound(expected.y()) - kHalf, 2 * kHalf + 1,
                       2 * kHalf + 1);
    cv::Mat mx(win.size(), CV_32FC1), my(win.size(), CV_32FC1);
    for (int r = 0; r < win.height; ++r) {
      for (int c = 0; c < win.width; ++c) {
        const Vec2 src = IdealFromDistortedPixel(K, ideal, Vec2(win.x + c, win.y + r));
        mx.at<float>(r, c) = static_cast<float>(src.x());
        my.at<float>(r, c) = static_cast<float>(src.y());
      }
    }
    cv::Mat out;
    cv::remap(ideal_img, out, mx, my, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    cv::Mat full(K.height_px, K.width_px, CV_8UC1, cv::Scalar(0));
    out.copyTo(full(win));
    const Vec2 centroid = Centroid(full, win);
    const double err = (centroid - expected).norm();
    worst = std::max(worst, err);
    EXPECT_LT(err, 0.1) << "xn " << xn.transpose();
  }
  std::printf("[ measured ] renderer-style remap: worst centroid error %.4f px\n", worst);
}

}  // namespace
}  // namespace ibvs
