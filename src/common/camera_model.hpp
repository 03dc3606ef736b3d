// Pinhole camera of thesis (2.15)–(2.16), with the sensor in metres and the image in pixels.
//
// The thesis works in metres on the sensor: u^c = λ p_x^c / p_z^c, n^c = λ p_y^c / p_z^c (2.16).
// Pixels follow OpenCV's index convention: column along c1, row along c2, origin at the centre of
// the top-left pixel, so a centred principal point is ((W−1)/2, (H−1)/2) and
//   col_px = cx_px + u^c / pixel_size_m,   row_px = cy_px + n^c / pixel_size_m.
// Lens distortion (Brown–Conrady k1, k2, p1, p2, k3) acts on normalised coordinates; it is zero
// by default.
#pragma once

#include <algorithm>

#include "common/frames.hpp"

namespace ibvs {

struct CameraIntrinsics {
  double focal_length_m = 2.8e-3;  ///< λ, thesis §3.8.1
  double pixel_size_m = 1.4e-6;    ///< pixel width (along c1); also its height when square
  double pixel_height_m = 0.0;     ///< pixel height (along c2); 0 = square pixels
  int width_px = 2800;             ///< image columns (along c1)
  int height_px = 2800;            ///< image rows (along c2)
  /// Principal point offset from the image centre, px (0 = centred).
  double principal_offset_col_px = 0.0;
  double principal_offset_row_px = 0.0;
  /// Brown–Conrady distortion on normalised coordinates (identity when all zero).
  double k1 = 0.0, k2 = 0.0, p1 = 0.0, p2 = 0.0, k3 = 0.0;

  double fx_px() const { return focal_length_m / pixel_size_m; }
  double fy_px() const { return focal_length_m / pixel_h(); }
  double pixel_h() const { return pixel_height_m > 0 ? pixel_height_m : pixel_size_m; }
  double cx_px() const { return 0.5 * (width_px - 1) + principal_offset_col_px; }
  double cy_px() const { return 0.5 * (height_px - 1) + principal_offset_row_px; }
  /// Vertical field of view of the ideal centred pinhole, rad (what MuJoCo's fovy needs).
  double fovy_rad() const;
  bool has_distortion() const { return k1 != 0 || k2 != 0 || p1 != 0 || p2 != 0 || k3 != 0; }
  /// True when rendering needs a post-render remap (offset, distortion or non-square pixels).
  bool needs_remap() const {
    return has_distortion() || principal_offset_col_px != 0 || principal_offset_row_px != 0 ||
           (pixel_height_m > 0 && pixel_height_m != pixel_size_m);
  }
};

/// The thesis camera's field of view (λ = 2.8 mm on a 3.92-mm square sensor, §3.8.1) at
/// another resolution: the pixel size scales so that the larger side spans 3.92 mm.
CameraIntrinsics ThesisFieldOfView(int width_px, int height_px);

// ---- Image lengths in normalised units ----------------------------------------------------
// Parameters that are lengths in the image (a margin from the border, the adjustment law's
// boundary, the soft minimum's width, the lost-target hand-over margin) are given in normalised
// image units: pixels divided by fx = λ / pixel width (metres on the sensor divided by λ, the
// x/z of the normalised image plane). They mean the same at any resolution with the same field
// of view: the thesis camera's half-side is 0.7 at 2800 px (1400 / 2000) and at 700 px
// (350 / 500). A length converts to pixels with fx along both image axes.

/// `normalised` × fx: an image length in pixels.
inline double NormalisedToPx(const CameraIntrinsics& K, double normalised) {
  return normalised * K.fx_px();
}
/// Half the shorter image side, normalised: 0.5 min(W, H) / fx (a margin of this size or more
/// leaves no image; the adjustment law's default boundary).
inline double ImageHalfSideNormalised(const CameraIntrinsics& K) {
  return 0.5 * std::min(K.width_px, K.height_px) / K.fx_px();
}

/// Sensor-plane point in metres (u^c, n^c) of (2.16).
Vec2 SensorFromPixel(const CameraIntrinsics& K, const Vec2& px);
Vec2 PixelFromSensor(const CameraIntrinsics& K, const Vec2& uv_m);
/// (2.16) with distortion: a point p_C (m, in C, p_z > 0) to pixels.
Vec2 ProjectToPixel(const CameraIntrinsics& K, const Vec3& p_C);
/// Distance of a pixel to the nearest image border, px (pixel centres 0 … width − 1): negative
/// outside the image, −∞ for a non-finite point.
double BorderMarginPx(const Vec2& px, int width_px, int height_px);
/// Apply / remove the distortion model on normalised coordinates (x/z, y/z).
Vec2 Distort(const CameraIntrinsics& K, const Vec2& xn);
Vec2 Undistort(const CameraIntrinsics& K, const Vec2& xd);

}  // namespace ibvs
