#include "common/camera_model.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace ibvs {

double CameraIntrinsics::fovy_rad() const {
  return 2.0 * std::atan(0.5 * height_px * pixel_h() / focal_length_m);
}

CameraIntrinsics ThesisFieldOfView(int width_px, int height_px) {
  CameraIntrinsics K;
  K.width_px = width_px;
  K.height_px = height_px;
  K.pixel_size_m = 3.92e-3 / std::max(width_px, height_px);
  return K;
}

Vec2 SensorFromPixel(const CameraIntrinsics& K, const Vec2& px) {
  return {(px.x() - K.cx_px()) * K.pixel_size_m, (px.y() - K.cy_px()) * K.pixel_h()};
}

Vec2 PixelFromSensor(const CameraIntrinsics& K, const Vec2& uv_m) {
  return {K.cx_px() + uv_m.x() / K.pixel_size_m, K.cy_px() + uv_m.y() / K.pixel_h()};
}

Vec2 Distort(const CameraIntrinsics& K, const Vec2& xn) {
  const double x = xn.x(), y = xn.y(), r2 = x * x + y * y;
  const double radial = 1.0 + r2 * (K.k1 + r2 * (K.k2 + r2 * K.k3));
  return {x * radial + 2 * K.p1 * x * y + K.p2 * (r2 + 2 * x * x),
          y * radial + K.p1 * (r2 + 2 * y * y) + 2 * K.p2 * x * y};
}

Vec2 Undistort(const CameraIntrinsics& K, const Vec2& xd) {
  // Fixed-point iteration, as cv::undistortPoints does; converges for moderate distortion.
  Vec2 x = xd;
  for (int i = 0; i < 50; ++i) x += xd - Distort(K, x);
  return x;
}

Vec2 ProjectToPixel(const CameraIntrinsics& K, const Vec3& p_C) {
  const Vec2 xn(p_C.x() / p_C.z(), p_C.y() / p_C.z());
  const Vec2 xd = K.has_distortion() ? Distort(K, xn) : xn;
  return PixelFromSensor(K, xd * K.focal_length_m);
}

double BorderMarginPx(const Vec2& px, int width_px, int height_px) {
  if (!px.allFinite()) return -std::numeric_limits<double>::infinity();
  return std::min({px.x(), width_px - 1 - px.x(), px.y(), height_px - 1 - px.y()});
}

}  // namespace ibvs
