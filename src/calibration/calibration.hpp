// Camera calibration on rendered checkerboard images (thesis §4.3.1, model (4.1)–(4.2)).
//
// The thesis calibrates its real camera with MATLAB's Camera Calibrator on 76 photos of a 22 mm
// checkerboard and reports K (4.3) with a 0.19 px mean reprojection error. Here the same
// procedure runs on the simulator's own camera: the OffscreenRenderer images an exact box-geom
// checkerboard (models/calibration_scene.xml) from seeded random poses, OpenCV detects the inner
// corners (findChessboardCorners + cornerSubPix) and cv::calibrateCamera estimates
//   K = [fx 0 cx; 0 fy cy; 0 0 1] (skew γ = 0) and Brown–Conrady (k1, k2, p1, p2[, k3]),
// which are compared with the ground truth of the CameraIntrinsics the images were rendered with
// (fx = λ / pixel, cx = (W − 1)/2 + principal offset, OpenCV pixel-index convention).
//
// Poses: the camera looks at a point near the board centre from a distance at which the
// pattern's long side spans 45–90 % of the shorter image side, with the optical axis tilted from
// the board normal by up to `max_tilt_rad` in a random direction, a random roll about the optical
// axis, and a small pan so the board also lands off-centre; a pose is kept only when every inner
// corner (plus a margin) projects inside the image, both before and after the renderer's remap.
//
// k3 is fixed at zero by default (`fix_k3`): with a planar target and corners inside the image
// it is poorly observable and trades off against k1, k2 (OpenCV's documentation recommends
// fixing it for non-fisheye lenses); the renderer's distortion model is the same polynomial.
//
// Rendering uses 4x multisampling by default: on aliased edges (multisamples = 0) cornerSubPix
// is off by ≈ 0.25 px RMS and the 0.2 px reprojection target is missed; with 4x it is ≈ 0.07 px.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/camera_model.hpp"
#include "sensing/renderer.hpp"

namespace ibvs {

struct CalibrationOptions {
  CameraIntrinsics camera;  ///< camera that renders the views (ground truth of the calibration)
  int views = 20;           ///< views rendered (each from a pose that frames the whole board)
  std::uint64_t seed = 1;   ///< pose sampler seed; the same seed gives the same report
  std::string model_path = IBVS_SOURCE_DIR "/models/calibration_scene.xml";
  std::string save_views_dir;  ///< when not empty, rendered views are written there as PNGs
  RenderOptions render{4};     ///< 4x multisampling: anti-aliased edges for sub-pixel corners
  double max_tilt_rad = 0.5;   ///< largest angle between the optical axis and the board normal
  bool fix_k3 = true;          ///< keep k3 = 0 (see the header comment)
  int min_views = 5;           ///< fewer views with a detected board → std::runtime_error
};

/// One rendered view: the true camera pose and what the detector found.
struct CalibrationView {
  Vec3 p_NC_N = Vec3::Zero();    ///< camera origin in N, m
  EulerRPY euler;                ///< camera attitude R_NC = Rz(ψ) Ry(θ) Rx(φ), rad
  double tilt_rad = 0.0;         ///< angle between the optical axis and the board normal
  bool detected = false;         ///< all 9 × 6 inner corners found
  double rms_px = 0.0;           ///< reprojection RMS of this view after calibration
  double corner_error_px = 0.0;  ///< RMS of detected corners − exact projection (truth)
};

/// Estimated and true intrinsics of one parameter set.
struct IntrinsicsEstimate {
  double fx_px = 0, fy_px = 0, cx_px = 0, cy_px = 0;
  double k1 = 0, k2 = 0, p1 = 0, p2 = 0, k3 = 0;
};

struct CalibrationReport {
  int image_width_px = 0, image_height_px = 0;
  int pattern_cols = 0, pattern_rows = 0;  ///< inner corners
  double square_m = 0.0;
  int views_rendered = 0;
  int views_used = 0;                ///< views in which the board was detected
  double rms_reprojection_px = 0.0;  ///< calibrateCamera's RMS over all corners
  double corner_error_rms_px = 0.0;  ///< detected corners vs exact projection, all views
  double corner_error_max_px = 0.0;
  IntrinsicsEstimate estimate;
  IntrinsicsEstimate truth;
  IntrinsicsEstimate stddev;  ///< calibrateCamera's standard deviations of the estimate
  bool fix_k3 = true;
  std::vector<CalibrationView> views;

  /// Relative errors |estimate − truth| / truth of fx, fy, cx, cy.
  double fx_rel_error() const;
  double fy_rel_error() const;
  double cx_rel_error() const;
  double cy_rel_error() const;
  /// Largest of the four relative errors.
  double max_rel_error() const;

  std::string ToText() const;
  std::string ToJson() const;
};

/// Render `options.views` checkerboard views, detect the corners and calibrate. Deterministic for
/// a seed. Throws std::runtime_error when fewer than `min_views` views show the whole board.
CalibrationReport RunCalibration(const CalibrationOptions& options);

}  // namespace ibvs
