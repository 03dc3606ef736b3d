// Camera calibration (thesis §4.3.1) on rendered checkerboard views against the ground truth of
// the CameraIntrinsics the views were rendered with.
//
// Tolerances: RMS reprojection ≤ 0.2 px (the thesis' real calibration reached 0.19 px);
// fx, fy, cx, cy within 0.5 % of the truth; a configured principal-point offset recovered within
// 1 px; a radial k1 within 0.005 of the truth. The detected corners must also agree with the
// exact projection of the board's corners from the true camera pose (0.15 px RMS), which checks
// the scene geometry, the pose conversion N → MuJoCo and the image axes independently of OpenCV.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "calibration/calibration.hpp"

namespace ibvs {
namespace {

/// The thesis camera's field of view (λ = 2.8 mm, 3.92 mm sensor) at `px` × `px`.
CameraIntrinsics ThesisFovCamera(int px) { return ThesisFieldOfView(px, px); }

/// The thesis' real camera (§4.3.1): 856 × 480, λ = 1.8 mm, fx ≈ 530 px.
CameraIntrinsics ThesisRealCamera() {
  CameraIntrinsics K;
  K.width_px = 856;
  K.height_px = 480;
  K.focal_length_m = 1.8e-3;
  K.pixel_size_m = 1.8e-3 / 530.0;
  return K;
}

void ExpectCalibrated(const CalibrationReport& r) {
  std::printf("%s", r.ToText().c_str());
  EXPECT_EQ(r.views_used, r.views_rendered);
  EXPECT_LE(r.rms_reprojection_px, 0.2);
  EXPECT_LE(r.corner_error_rms_px, 0.15);
  EXPECT_LE(r.fx_rel_error(), 0.005);
  EXPECT_LE(r.fy_rel_error(), 0.005);
  EXPECT_LE(r.cx_rel_error(), 0.005);
  EXPECT_LE(r.cy_rel_error(), 0.005);
}

TEST(Calibration, IdealThesisFovCamera) {
  CalibrationOptions o;
  o.camera = ThesisFovCamera(1400);
  const CalibrationReport r = RunCalibration(o);
  ExpectCalibrated(r);
  // Poses are varied: tilts up to 0.5 rad, several heights and yaws.
  double tilt_max = 0, z_min = 1e9, z_max = -1e9, yaw_min = 1e9, yaw_max = -1e9;
  for (const CalibrationView& v : r.views) {
    tilt_max = std::max(tilt_max, v.tilt_rad);
    z_min = std::min(z_min, v.p_NC_N.z());
    z_max = std::max(z_max, v.p_NC_N.z());
    yaw_min = std::min(yaw_min, v.euler.yaw_rad);
    yaw_max = std::max(yaw_max, v.euler.yaw_rad);
  }
  EXPECT_LE(tilt_max, o.max_tilt_rad + 1e-9);
  EXPECT_GE(tilt_max, 0.35);
  EXPECT_GE(z_max - z_min, 0.2);
  EXPECT_GE(yaw_max - yaw_min, 3.0);
}

TEST(Calibration, ThesisRealCameraWithPrincipalOffset) {
  CalibrationOptions o;
  o.camera = ThesisRealCamera();
  // The thesis' calibrated principal point (434.46, 238.34) as an offset from the centre.
  o.camera.principal_offset_col_px = 434.46 - 427.5;
  o.camera.principal_offset_row_px = 238.34 - 239.5;
  const CalibrationReport r = RunCalibration(o);
  ExpectCalibrated(r);
  EXPECT_NEAR(r.estimate.cx_px, r.truth.cx_px, 1.0);
  EXPECT_NEAR(r.estimate.cy_px, r.truth.cy_px, 1.0);
}

TEST(Calibration, RadialDistortion) {
  CalibrationOptions o;
  o.camera = ThesisFovCamera(1400);
  o.camera.k1 = -0.05;
  const CalibrationReport r = RunCalibration(o);
  ExpectCalibrated(r);
  EXPECT_NEAR(r.estimate.k1, o.camera.k1, 0.005);
}

// The same seed gives the same report (byte-identical JSON); another seed gives other poses.
TEST(Calibration, DeterministicForASeed) {
  CalibrationOptions o;
  o.camera = ThesisFovCamera(480);
  o.views = 8;
  const std::string a = RunCalibration(o).ToJson();
  EXPECT_EQ(RunCalibration(o).ToJson(), a);
  o.seed = 2;
  EXPECT_NE(RunCalibration(o).ToJson(), a);
  const nlohmann::json j = nlohmann::json::parse(a);
  EXPECT_EQ(j.at("views_used").get<int>(), 8);
  EXPECT_EQ(j.at("views").size(), 8u);
  EXPECT_EQ(j.at("truth").at("fx_px").get<double>(), o.camera.fx_px());
}

// Views in which the board cannot be detected (here: no light, black images) → a clear error.
TEST(Calibration, ThrowsWhenTooFewViewsShowTheBoard) {
  CalibrationOptions o;
  o.camera = ThesisFovCamera(320);
  o.views = 6;
  o.render.light_scale = 0.0;
  try {
    RunCalibration(o);
    FAIL() << "expected std::runtime_error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("detected in only 0 of 6 views"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace ibvs
