// Shared fixtures for the feature tests: analytic projection of the target into the camera.
#pragma once

#include <gtest/gtest.h>

#include "common/camera_model.hpp"
#include "common/frames.hpp"
#include "common/signals.hpp"
#include "features/feature_params.hpp"

namespace ibvs::test {

/// (2.15)–(2.16) through ProjectToPixel: the four target points seen from camera pose
/// (p_NC_N, R_NC), status kFound.
inline TargetPointsPx ProjectTarget(const Vec3& p_NC_N, const Mat3& R_NC,
                                    const TargetPointsN& target_N, const CameraIntrinsics& K) {
  TargetPointsPx pts;
  pts.status = ExtractionStatus::kFound;
  for (int k = 0; k < kNumTargetPoints; ++k) {
    const Vec3 p_C = R_NC.transpose() * (target_N[k] - p_NC_N);
    pts.point_px[k] = ProjectToPixel(K, p_C);
    pts.measured[k] = true;
  }
  return pts;
}

/// True when every point lies inside the real image (the test poses are physically visible).
inline bool InsideImage(const TargetPointsPx& pts, const CameraIntrinsics& K) {
  for (const Vec2& px : pts.point_px) {
    if (!(px.x() >= 0 && px.x() <= K.width_px - 1 && px.y() >= 0 && px.y() <= K.height_px - 1)) {
      return false;
    }
  }
  return true;
}

/// A deterministic set of poses over the target: heights 1–4 m, offsets ≤ 0.8 m, tilt ≤ 0.25 rad.
struct Pose {
  Vec3 p_NC_N;
  EulerRPY euler;
};
inline Pose SamplePose(int i) {
  Pose p;
  p.p_NC_N = Vec3(0.6 * std::sin(1.7 * i + 0.3), 0.5 * std::cos(1.1 * i),
                  -1.0 - 1.5 * (1.0 + std::sin(0.9 * i)));
  p.euler = {0.25 * std::sin(2.3 * i), 0.25 * std::cos(1.9 * i + 0.5),
             2.5 * std::sin(0.63 * i + 0.1)};
  return p;
}

}  // namespace ibvs::test
