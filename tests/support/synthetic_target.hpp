// Synthetic camera images of the IBVS target for tests and benchmarks: an exact pinhole view
// (thesis (2.15)–(2.16), ibvs::CameraIntrinsics without distortion) of the white board with its
// four black discs (TargetGeometry) on a uniform ground, rendered by casting `supersample`² rays
// per pixel onto the ground plane n3 = 0 and averaging (box-filter anti-aliasing).
//
// Ground truth: the image of a disc is an ellipse whose centre — the blob's area centroid — is
// not exactly the projection of the disc centre under perspective; ProjectedDiscCentroidPx gives
// the former (area centroid of the projected, densely sampled circle), ProjectToPixel the latter.
#pragma once

#include <array>
#include <opencv2/core.hpp>
#include <vector>

#include "common/camera_model.hpp"
#include "vision/blob_extractor.hpp"

namespace ibvs::test {

/// A disc lying on the ground plane (N frame, m), drawn at grey level `level` after the board
/// (clutter on the ground) or over it (occluders when `on_top`).
struct GroundDisc {
  Vec2 center_N = Vec2::Zero();
  double radius_m = 0.05;
  double level = 0.0;
  bool on_top = false;
};

/// A rectangle drawn over everything (an occluder's image on the ground plane): centre, half
/// extents along its own axes, its long axis at angle_rad from n1 towards n2.
struct GroundBar {
  Vec2 center_N = Vec2::Zero();
  Vec2 half_extent_m = Vec2(0.4, 0.03);
  double angle_rad = 0.0;
  double level = 15.0;
};

struct SyntheticScene {
  TargetGeometry target;       ///< board centred at the N origin, x along n1
  double ground_level = 90.0;  ///< grey levels 0..255
  double board_level = 225.0;
  double disc_level = 25.0;
  std::vector<GroundDisc> extras;  ///< clutter and occluders
  std::vector<GroundBar> bars;     ///< drawn last, over everything
  int supersample = 4;             ///< rays per pixel = supersample²
};

/// Pose of the camera: R_NC (C → N) and the optical centre p_NC_N (n3 < 0 above the ground).
struct CameraPose {
  Mat3 R_NC = Mat3::Identity();
  Vec3 p_NC_N = Vec3(0.0, 0.0, -1.5);
};

/// Render a CV_8UC1 image of size K.width_px × K.height_px.
void RenderSyntheticTarget(const CameraIntrinsics& K, const CameraPose& pose,
                           const SyntheticScene& scene, cv::Mat* image);

/// Pixel of a ground point (x_N, y_N, 0): p_C = R_NC^T (P − O_C).
Vec2 ProjectGroundPoint(const CameraIntrinsics& K, const CameraPose& pose, const Vec2& p_N);

/// Area centroid of the image of the ground disc (centre c_N, radius r), px.
Vec2 ProjectedDiscCentroidPx(const CameraIntrinsics& K, const CameraPose& pose, const Vec2& c_N,
                             double radius_m);

}  // namespace ibvs::test
