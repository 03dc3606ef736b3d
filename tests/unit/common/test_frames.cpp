// Frame conventions: (2.1)–(2.3), (2.8)–(2.10) and the W ↔ N conversion.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "common/camera_model.hpp"
#include "common/frames.hpp"

namespace ibvs {
namespace {

constexpr double kTol = 1e-12;

EulerRPY SampleEuler(int i) {
  return {0.3 * std::sin(1.3 * i), 0.4 * std::cos(0.7 * i), 3.0 * std::sin(0.37 * i + 0.2)};
}

TEST(Frames, EulerMatrixMatchesExpandedForm21) {
  for (int i = 0; i < 20; ++i) {
    const EulerRPY e = SampleEuler(i);
    const double cf = std::cos(e.roll_rad), sf = std::sin(e.roll_rad);
    const double ct = std::cos(e.pitch_rad), st = std::sin(e.pitch_rad);
    const double cp = std::cos(e.yaw_rad), sp = std::sin(e.yaw_rad);
    Mat3 expanded;                                                        // the third line of (2.1)
    expanded << ct * cp, st * sf * cp - sp * cf, st * cf * cp + sp * sf,  //
        ct * sp, st * sf * sp + cp * cf, st * cf * sp - sf * cp,          //
        -st, ct * sf, ct * cf;
    EXPECT_LT((RotationFromEuler(e) - expanded).norm(), kTol);
  }
}

TEST(Frames, EulerRoundTrip) {
  for (int i = 0; i < 20; ++i) {
    const EulerRPY e = SampleEuler(i);
    const EulerRPY back = EulerFromRotation(RotationFromEuler(e));
    EXPECT_NEAR(back.roll_rad, e.roll_rad, kTol);
    EXPECT_NEAR(back.pitch_rad, e.pitch_rad, kTol);
    EXPECT_NEAR(WrapAngle(back.yaw_rad - e.yaw_rad), 0.0, kTol);
  }
}

TEST(Frames, VirtualFromCameraIs23) {
  for (int i = 0; i < 20; ++i) {
    const EulerRPY e = SampleEuler(i);
    const Mat3 R_VC = Rz(e.yaw_rad).transpose() * RotationFromEuler(e);
    EXPECT_LT((RotationVirtualFromCamera(e) - R_VC).norm(), kTol);
  }
}

TEST(Frames, EulerRateMapsAreInverse210) {
  for (int i = 0; i < 20; ++i) {
    const EulerRPY e = SampleEuler(i);
    EXPECT_LT((BodyRateToEulerRate(e) * EulerRateToBodyRate(e) - Mat3::Identity()).norm(), 1e-12);
  }
}

// (2.6)/(2.10): integrating Ṙ = R [Ω]× over a short step must move the Euler angles by
// W(η) Ω dt (central finite difference of the rotation).
TEST(Frames, BodyRateMatchesRotationDerivative26) {
  const double h = 1e-6;
  for (int i = 0; i < 20; ++i) {
    const EulerRPY e = SampleEuler(i);
    const Vec3 w(0.3 - 0.05 * i, 0.2 * std::cos(i), -0.4 + 0.03 * i);
    const Mat3 R = RotationFromEuler(e);
    const Mat3 Rp = R * Eigen::AngleAxisd(w.norm() * h, w.normalized()).toRotationMatrix();
    const Mat3 Rm = R * Eigen::AngleAxisd(-w.norm() * h, w.normalized()).toRotationMatrix();
    const Vec3 ep = EulerFromRotation(Rp).vec(), em = EulerFromRotation(Rm).vec();
    Vec3 rate = (ep - em) / (2 * h);
    rate.z() = WrapAngle(ep.z() - em.z()) / (2 * h);
    EXPECT_LT((rate - BodyRateToEulerRate(e) * w).norm(), 1e-6);
  }
}

TEST(Frames, SkewIsCrossProduct) {
  const Vec3 a(0.3, -1.2, 2.0), b(-0.7, 0.4, 1.1);
  EXPECT_LT((Skew(a) * b - a.cross(b)).norm(), kTol);
}

// W is z-up with w1 = n1: a point 3 m above the origin, north-east of it.
TEST(Frames, WorldToNedConversion) {
  const Vec3 p_W(1.0, -2.0, 3.0);  // 1 m north, 2 m east, 3 m up
  EXPECT_LT((PositionNFromW(p_W) - Vec3(1.0, 2.0, -3.0)).norm(), kTol);
  EXPECT_LT((PositionWFromN(PositionNFromW(p_W)) - p_W).norm(), kTol);
  // A MuJoCo body with identity orientation (FLU aligned with W) is level and faces north.
  EXPECT_LT((RotationNBFromWF(Mat3::Identity()) - Mat3::Identity()).norm(), kTol);
  // Yaw of +0.5 rad about W's up axis turns the nose west: yaw −0.5 rad in NED.
  const Mat3 R_WF = Eigen::AngleAxisd(0.5, Vec3::UnitZ()).toRotationMatrix();
  EXPECT_NEAR(EulerFromRotation(RotationNBFromWF(R_WF)).yaw_rad, -0.5, kTol);
  // Positive roll in NED (right side down) is a positive rotation about the shared x axis:
  // it turns FLU's left (+y) axis up.
  const Mat3 R_WF2 = Eigen::AngleAxisd(0.2, Vec3::UnitX()).toRotationMatrix();
  EXPECT_NEAR(EulerFromRotation(RotationNBFromWF(R_WF2)).roll_rad, 0.2, kTol);
  EXPECT_LT((RotationWFFromNB(RotationNBFromWF(R_WF)) - R_WF).norm(), kTol);
  EXPECT_LT((VectorBFromF(VectorFFromB(Vec3(1, 2, 3))) - Vec3(1, 2, 3)).norm(), kTol);
}

TEST(Frames, WrapAngle) {
  EXPECT_NEAR(WrapAngle(3 * M_PI), M_PI, kTol);
  EXPECT_NEAR(WrapAngle(-M_PI), M_PI, kTol);
  EXPECT_NEAR(WrapAngle(0.5 + 4 * M_PI), 0.5, 1e-12);
}

TEST(CameraModel, ThesisFieldOfViewAndPrincipalPoint) {
  CameraIntrinsics K;  // λ = 2.8 mm, 1.4 µm, 2800×2800
  EXPECT_NEAR(K.fx_px(), 2000.0, 1e-9);
  EXPECT_NEAR(K.cx_px(), 1399.5, 1e-12);
  EXPECT_NEAR(K.fovy_rad(), 2 * std::atan(0.7), 1e-12);
  const Vec2 px = ProjectToPixel(K, Vec3(0.5, -0.25, 2.0));
  EXPECT_NEAR(px.x(), 1399.5 + 500.0, 1e-9);
  EXPECT_NEAR(px.y(), 1399.5 - 250.0, 1e-9);
  EXPECT_LT((SensorFromPixel(K, px) - Vec2(0.7e-3, -0.35e-3)).norm(), 1e-15);
}

TEST(CameraModel, UndistortInvertsDistort) {
  CameraIntrinsics K;
  K.k1 = -0.2;
  K.k2 = 0.05;
  K.p1 = 1e-3;
  K.p2 = -5e-4;
  K.k3 = 0.01;
  for (double x = -0.6; x <= 0.6; x += 0.2)
    for (double y = -0.6; y <= 0.6; y += 0.2) {
      const Vec2 xn(x, y);
      EXPECT_LT((Undistort(K, Distort(K, xn)) - xn).norm(), 1e-10);
    }
}

// Border margin (the FOV margin of metrics.json, the hand-over test of the lost-target law):
// pixel centres run 0 … width − 1.
TEST(CameraModel, BorderMarginPx) {
  EXPECT_DOUBLE_EQ(BorderMarginPx(Vec2(10, 50), 101, 81), 10.0);
  EXPECT_DOUBLE_EQ(BorderMarginPx(Vec2(50, 75), 101, 81), 5.0);  // 80 − 75
  EXPECT_DOUBLE_EQ(BorderMarginPx(Vec2(103, 40), 101, 81), -3.0);
  EXPECT_EQ(BorderMarginPx(Vec2(std::nan(""), std::nan("")), 101, 81),
            -std::numeric_limits<double>::infinity());
}

}  // namespace
}  // namespace ibvs
