// Metric sensor points (2.16), re-projection (2.20)–(2.21), (4.4), interaction matrices
// (2.19) and (2.26) against finite differences.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "features/virtual_plane.hpp"
#include "support/feature_poses.hpp"

namespace ibvs {
namespace {

const Vec3 kPointN(0.25, -0.2, 0.0);

// (2.16): a pixel from ProjectToPixel maps back to λ p_xy / p_z (m), with and without
// distortion. Tolerance 1e-15 m (≈ 1e-9 px); with distortion 1e-13 m (fixed-point Undistort).
TEST(SensorPoint, InvertsProjection216) {
  CameraIntrinsics K;
  CameraIntrinsics Kd;
  Kd.k1 = -0.08;
  Kd.k2 = 0.01;
  Kd.p1 = 2e-4;
  Kd.p2 = -1e-4;
  Kd.k3 = 0.001;
  Kd.principal_offset_col_px = 12.5;
  Kd.principal_offset_row_px = -7.0;
  double max_err = 0.0;
  for (int i = 0; i < 50; ++i) {
    const Vec3 p_C(0.6 * std::sin(1.3 * i), 0.55 * std::cos(0.7 * i), 1.0 + 0.05 * i);
    const Vec2 expected = 2.8e-3 * p_C.head<2>() / p_C.z();
    EXPECT_LT((SensorPointFromPixel(K, ProjectToPixel(K, p_C)) - expected).norm(), 1e-15);
    const double e = (SensorPointFromPixel(Kd, ProjectToPixel(Kd, p_C)) - expected).norm();
    EXPECT_LT(e, 1e-13);
    max_err = std::max(max_err, e);
  }
  std::printf("[measured] undistortion round trip max error %.3e m\n", max_err);
}

// (2.20)–(2.21) equals the direct projection (2.22)–(2.23) from the same origin.
TEST(VirtualPlane, ReprojectionEqualsVirtualCameraProjection220) {
  const double lambda = 2.8e-3;
  for (int i = 0; i < 30; ++i) {
    const test::Pose pose = test::SamplePose(i);
    const Mat3 R_NC = RotationFromEuler(pose.euler);
    const Vec3 p_C = R_NC.transpose() * (kPointN - pose.p_NC_N);
    const Vec2 uv_C = lambda * p_C.head<2>() / p_C.z();
    double lambda0 = 0.0;
    const Vec2 uv_V =
        VirtualFromReal(uv_C, RotationVirtualFromCamera(pose.euler), lambda, &lambda0);
    const Vec3 p_V = Rz(pose.euler.yaw_rad).transpose() * (kPointN - pose.p_NC_N);
    EXPECT_LT((uv_V - lambda * p_V.head<2>() / p_V.z()).norm(), 1e-16);
    EXPECT_NEAR(lambda0, lambda * p_V.z() / p_C.z(), 1e-16);  // λ0 = λ p_z^v / p_z^c
  }
}

// (4.4) with the true p_z^c equals the projection from O_v = O_c − R_NC d^c.
TEST(VirtualPlane, OffsetReprojectionEqualsProjectionFromCog44) {
  const double lambda = 2.8e-3;
  const Vec3 d_C(0.12, -0.03, 0.05);
  for (int i = 0; i < 30; ++i) {
    const test::Pose pose = test::SamplePose(i);
    const Mat3 R_NC = RotationFromEuler(pose.euler);
    const Vec3 p_C = R_NC.transpose() * (kPointN - pose.p_NC_N);
    const Vec2 uv_C = lambda * p_C.head<2>() / p_C.z();
    double denom = 0.0;
    const Vec2 uv_V = VirtualFromRealWithOffset(uv_C, RotationVirtualFromCamera(pose.euler), lambda,
                                                p_C.z(), d_C, &denom);
    const Vec3 p_NV_N = pose.p_NC_N - R_NC * d_C;
    const Vec3 p_V = Rz(pose.euler.yaw_rad).transpose() * (kPointN - p_NV_N);
    EXPECT_LT((uv_V - lambda * p_V.head<2>() / p_V.z()).norm(), 1e-16);
    EXPECT_GT(denom, 0.0);
  }
}

// (2.26) against central differences of (2.22)–(2.23) along v^v and ψ̇ (h = 1e-5 s).
// Tolerance: 1e-8 relative to ‖L_v x‖ (truncation O(h²)).
TEST(InteractionMatrix, VirtualMatchesFiniteDifferences226) {
  const double lambda = 2.8e-3, h = 1e-5;
  double max_rel = 0.0;
  for (int i = 0; i < 30; ++i) {
    const test::Pose pose = test::SamplePose(i);
    const Vec3 v_N(0.4 * std::sin(i), -0.3 * std::cos(2.0 * i), 0.2 * std::sin(0.5 * i));
    const double psi_rate = 0.5 * std::cos(1.3 * i);
    auto uv_at = [&](double t) {
      const Vec3 p_V =
          Rz(pose.euler.yaw_rad + psi_rate * t).transpose() * (kPointN - (pose.p_NC_N + v_N * t));
      return Vec2(lambda * p_V.head<2>() / p_V.z());
    };
    const Vec2 fd = (uv_at(h) - uv_at(-h)) / (2 * h);
    const Vec3 p_V = Rz(pose.euler.yaw_rad).transpose() * (kPointN - pose.p_NC_N);
    const Vec3 v_V = Rz(pose.euler.yaw_rad).transpose() * v_N;
    Eigen::Vector4d x;
    x << v_V, psi_rate;
    const Vec2 analytic = InteractionMatrixVirtual(uv_at(0.0), p_V.z(), lambda) * x;
    const double rel = (fd - analytic).norm() / analytic.norm();
    EXPECT_LT(rel, 1e-8);
    max_rel = std::max(max_rel, rel);
  }
  std::printf("[measured] (2.26) vs FD max relative error %.3e\n", max_rel);
}

// (2.19) against central differences of (2.15)–(2.16) with v^c and Ω^c ((2.6), (2.17)).
TEST(InteractionMatrix, RealMatchesFiniteDifferences219) {
  const double lambda = 2.8e-3, h = 1e-5;
  double max_rel = 0.0;
  for (int i = 0; i < 30; ++i) {
    const test::Pose pose = test::SamplePose(i);
    const Mat3 R_NC = RotationFromEuler(pose.euler);
    const Vec3 v_N(0.4 * std::sin(i), -0.3 * std::cos(2.0 * i), 0.2 * std::sin(0.5 * i));
    const Vec3 w_C(0.3 * std::cos(i), 0.2 * std::sin(1.7 * i), -0.4 * std::cos(0.3 * i));
    auto uv_at = [&](double t) {
      const Mat3 R = R_NC * Eigen::AngleAxisd(w_C.norm() * t, w_C.normalized()).toRotationMatrix();
      const Vec3 p_C = R.transpose() * (kPointN - (pose.p_NC_N + v_N * t));
      return Vec2(lambda * p_C.head<2>() / p_C.z());
    };
    const Vec2 fd = (uv_at(h) - uv_at(-h)) / (2 * h);
    const Vec3 p_C = R_NC.transpose() * (kPointN - pose.p_NC_N);
    Eigen::Matrix<double, 6, 1> x;
    x << R_NC.transpose() * v_N, w_C;
    const Vec2 analytic = InteractionMatrixReal(uv_at(0.0), p_C.z(), lambda) * x;
    const double rel = (fd - analytic).norm() / analytic.norm();
    EXPECT_LT(rel, 1e-8);
    max_rel = std::max(max_rel, rel);
  }
  std::printf("[measured] (2.19) vs FD max relative error %.3e\n", max_rel);
}

}  // namespace
}  // namespace ibvs
