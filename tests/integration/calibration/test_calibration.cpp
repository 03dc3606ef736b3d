// Camera calibration (thesis §4.3.1) on rendered checkerboard views against the ground truth of
// the CameraIntrinsics the views were rendered with.
//
// Tolerances: RMS reprojection ≤ 0.2 px (the thesis' real calibration reached 0.19 px);
// fx, fy, cx, cy within 0.5 % of the truth; a configured principal-point offset recovered within
// 1 px; a radial k1 within 0.005 of the truth.
#include <gtest/gtest.h>

#include <cstdio>

#include "calibration/calibration.hpp"

namespace ibvs {
namespace {

/// The thesis camera's field of view (λ = 2.8 mm, 3.92 mm sensor) at `px` × `px`.
CameraIntrinsics ThesisFovCamera(int px) {
  CameraIntrinsics K;
  K.width_px = K.height_px = px;
  K.pixel_size_m = 1.4e-6 * 2800.0 / px;
  return K;
}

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

}  // namespace
}  // namespace ibvs
