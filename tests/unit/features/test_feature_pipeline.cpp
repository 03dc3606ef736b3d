// ComputeFeatures (pixels + IMU → s) and MomentsFromPose against the thesis numbers, the
// geometry of (2.30), the kinematics (2.28), the offset compensation of §4.3.3 and degenerate
// inputs.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "features/feature_pipeline.hpp"
#include "support/feature_poses.hpp"

namespace ibvs {
namespace {

using test::ProjectTarget;

ImageMoments FromPixels(const Vec3& p_NC_N, const EulerRPY& eta, const FeatureParams& params,
                        const CameraIntrinsics* render_K = nullptr) {
  const TargetPointsPx px = ProjectTarget(p_NC_N, RotationFromEuler(eta), params.target_N,
                                          render_K ? *render_K : params.intrinsics);
  const FeatureMeasurement m = ComputeFeatures(px, eta, params);
  EXPECT_TRUE(m.valid);
  return m.s;
}

double MaxAbsDiff(const ImageMoments& a, const ImageMoments& b) {
  return std::max(
      {std::abs(a.s1 - b.s1), std::abs(a.s2 - b.s2), std::abs(a.s3 - b.s3), std::abs(a.s4 - b.s4)});
}

// §3.8.1: initial pose (−1, −0.6, −3) m, η = (0, 0, −0.174) → s_initial = (0.881, 0.764, 3,
// 0.174). Tolerance 0.5 % (s4: 0.002 rad). The printed values are rounded to 3 digits.
TEST(ThesisSetup, InitialFeatures381) {
  const FeatureParams params;  // 2800×2800, λ = 2.8 mm, 1.4 µm, Z* = 1 m, a* from geometry
  const Vec3 p_NC_N(-1.0, -0.6, -3.0);
  const EulerRPY eta{0.0, 0.0, -0.174};
  const TargetPointsPx px =
      ProjectTarget(p_NC_N, RotationFromEuler(eta), params.target_N, params.intrinsics);
  EXPECT_TRUE(test::InsideImage(px, params.intrinsics));
  const FeatureMeasurement m = ComputeFeatures(px, eta, params);
  ASSERT_TRUE(m.valid);
  EXPECT_NEAR(m.s.s1, 0.881, 0.005 * 0.881);
  EXPECT_NEAR(m.s.s2, 0.764, 0.005 * 0.764);
  EXPECT_NEAR(m.s.s3, 3.0, 0.005 * 3.0);
  EXPECT_NEAR(m.s.s4, 0.174, 0.002);
  // Exact values: s1,2 = Rz(0.174)(1, 0.6)/Z*, s3 = 3, s4 = 0.174.
  EXPECT_NEAR(m.s.s1, std::cos(0.174) - 0.6 * std::sin(0.174), 1e-12);
  EXPECT_NEAR(m.s.s2, std::sin(0.174) + 0.6 * std::cos(0.174), 1e-12);
  EXPECT_NEAR(m.s.s3, 3.0, 1e-12);
  EXPECT_NEAR(m.s.s4, 0.174, 1e-12);
  std::printf("[measured] s_initial = (%.6f, %.6f, %.6f, %.6f)\n", m.s.s1, m.s.s2, m.s.s3, m.s.s4);
  // The desired pose (1 m above the centroid, ψ = 0) gives s_ref = (0, 0, 1, 0).
  const ImageMoments s_ref = FromPixels(Vec3(0, 0, -1), {}, params);
  EXPECT_LT(MaxAbsDiff(s_ref, ImageMoments{0.0, 0.0, 1.0, 0.0}), 1e-12);
}

// The intermediates the logger records: metric real-plane points (2.16), virtual points
// (2.20), camera height (2.30) and raw moments, consistent with s.
TEST(Pipeline, IntermediatesArePopulated) {
  FeatureParams params;
  params.offset_mode = OffsetCompensation::kApprox;
  params.d_C_m = Vec3(0.12, 0.0, 0.0);
  const EulerRPY eta{0.1, -0.05, 0.3};
  const Vec3 p_NC_N(0.2, -0.1, -2.0);
  const Mat3 R_NC = RotationFromEuler(eta);
  const FeatureResult r = ComputeFeaturesDetailed(
      ProjectTarget(p_NC_N, R_NC, params.target_N, params.intrinsics), eta, params);
  ASSERT_TRUE(r.measurement.valid);
  const FeatureIntermediates& im = r.intermediates;
  EXPECT_EQ(im.status, FeatureStatus::kOk);
  for (int k = 0; k < kNumTargetPoints; ++k) {
    const Vec3 p_C = R_NC.transpose() * (params.target_N[k] - p_NC_N);
    EXPECT_LT((im.uv_C_m[k] - 2.8e-3 * p_C.head<2>() / p_C.z()).norm(), 1e-15);
    // (4.7): the approx shift λ d1 / Z_c along u.
    EXPECT_LT((im.uv_V_m[k] - im.uv_Vhat_m[k] - Vec2(2.8e-3 * 0.12 / 2.0, 0.0)).norm(), 1e-15);
  }
  EXPECT_NEAR(im.camera_height_m, 2.0, 1e-12);
  EXPECT_NEAR(r.measurement.s.s1, r.measurement.s.s3 * im.moments.u_g_m / 2.8e-3, 1e-12);
  EXPECT_NEAR(im.moments.a_m2, im.moments.mu20_m2 + im.moments.mu02_m2, 1e-24);
}

// §2.4.2: s depends on position and yaw only. Fixed position and yaw, roll/pitch up to 0.25 rad.
TEST(VirtualPlane, FeaturesIndependentOfRollAndPitch) {
  const FeatureParams params;
  const Vec3 p_NC_N(-0.4, 0.3, -2.0);
  const double yaw = 0.7;
  const ImageMoments s0 = FromPixels(p_NC_N, {0.0, 0.0, yaw}, params);
  double max_diff = 0.0;
  for (int i = 0; i < 25; ++i) {
    const EulerRPY eta{0.25 * std::sin(1.3 * i), 0.25 * std::cos(0.9 * i + 0.4), yaw};
    const ImageMoments s = FromPixels(p_NC_N, eta, params);
    max_diff = std::max(max_diff, MaxAbsDiff(s, s0));
  }
  EXPECT_LT(max_diff, 1e-9);
  std::printf("[measured] roll/pitch independence: max |Δs| = %.3e\n", max_diff);
}

// (2.30) s3 = Z/Z*, and s1, s2 = target centroid in V divided by Z* (see image_moments.hpp).
TEST(Geometry, S3IsHeightRatioAndS12AreCentroidInV230) {
  for (double z_star : {1.0, 1.35}) {
    FeatureParams params;
    params.z_star_m = z_star;
    for (int i = 0; i < 40; ++i) {
      const test::Pose pose = test::SamplePose(i);
      const ImageMoments s = FromPixels(pose.p_NC_N, pose.euler, params);
      Vec3 centroid_V = Vec3::Zero();
      for (const Vec3& p : params.target_N) {
        centroid_V += Rz(pose.euler.yaw_rad).transpose() * (p - pose.p_NC_N);
      }
      centroid_V /= kNumTargetPoints;
      EXPECT_NEAR(s.s3, -pose.p_NC_N.z() / z_star, 1e-9 * s.s3);
      EXPECT_NEAR(s.s3, centroid_V.z() / z_star, 1e-9 * s.s3);
      EXPECT_NEAR(s.s1, centroid_V.x() / z_star, 1e-9);
      EXPECT_NEAR(s.s2, centroid_V.y() / z_star, 1e-9);
      EXPECT_NEAR(s.s4, WrapHalfPi(-pose.euler.yaw_rad), 1e-9);
    }
  }
}

// The pixel path and the ideal path agree (no distortion; and with distortion undone).
TEST(Pipeline, PixelPathMatchesIdealPath) {
  FeatureParams params;
  FeatureParams distorted = params;
  distorted.intrinsics.k1 = -0.08;
  distorted.intrinsics.k2 = 0.01;
  distorted.intrinsics.p1 = 2e-4;
  distorted.intrinsics.p2 = -1e-4;
  double max_diff = 0.0, max_diff_dist = 0.0;
  for (int i = 0; i < 40; ++i) {
    const test::Pose pose = test::SamplePose(i);
    const ImageMoments ideal =
        MomentsFromPose(pose.p_NC_N, RotationFromEuler(pose.euler), params.target_N, params);
    max_diff = std::max(max_diff, MaxAbsDiff(FromPixels(pose.p_NC_N, pose.euler, params), ideal));
    max_diff_dist =
        std::max(max_diff_dist, MaxAbsDiff(FromPixels(pose.p_NC_N, pose.euler, distorted), ideal));
  }
  EXPECT_LT(max_diff, 1e-9);
  EXPECT_LT(max_diff_dist, 1e-9);
  std::printf("[measured] pixel vs ideal path: %.3e (distorted lens: %.3e)\n", max_diff,
              max_diff_dist);
}

// (2.28) along a smooth trajectory with roll, pitch and yaw motion: central differences of s
// (h = 1e-4 s, from the pixel path) against (2.28) with v^v = R_NV^T ṗ and ψ̇.
// Tolerance 1e-6 per component (truncation ~h² s''' ≈ 1e-9, round-off ~1e-12/h ≈ 1e-8).
TEST(Kinematics, FiniteDifferencesMatch228) {
  const FeatureParams params;
  auto p_at = [](double t) {
    return Vec3(-0.3 + 0.2 * std::sin(0.7 * t), -0.2 + 0.15 * std::cos(0.5 * t),
                -2.5 + 0.3 * std::sin(0.3 * t));
  };
  auto v_at = [](double t) {
    return Vec3(0.14 * std::cos(0.7 * t), -0.075 * std::sin(0.5 * t), 0.09 * std::cos(0.3 * t));
  };
  auto eta_at = [](double t) {
    return EulerRPY{0.1 * std::sin(1.1 * t), 0.08 * std::cos(0.9 * t),
                    -0.174 + 0.6 * std::sin(0.6 * t)};
  };
  auto psi_rate_at = [](double t) { return 0.36 * std::cos(0.6 * t); };
  auto s_at = [&](double t) {
    const TargetPointsPx px =
        ProjectTarget(p_at(t), RotationFromEuler(eta_at(t)), params.target_N, params.intrinsics);
    EXPECT_TRUE(test::InsideImage(px, params.intrinsics));
    const FeatureMeasurement m = ComputeFeatures(px, eta_at(t), params);
    EXPECT_TRUE(m.valid);
    return m.s;
  };
  const double h = 1e-4;
  double max_err = 0.0;
  for (int i = 0; i <= 100; ++i) {
    const double t = 0.1 * i;
    const ImageMoments sp = s_at(t + h), sm = s_at(t - h);
    const ImageMoments fd{(sp.s1 - sm.s1) / (2 * h), (sp.s2 - sm.s2) / (2 * h),
                          (sp.s3 - sm.s3) / (2 * h), (sp.s4 - sm.s4) / (2 * h)};
    const Vec3 v_V = Rz(eta_at(t).yaw_rad).transpose() * v_at(t);
    const ImageMoments ds = MomentRates(s_at(t), v_V, psi_rate_at(t), params.z_star_m);
    const double err = MaxAbsDiff(fd, ds);
    EXPECT_LT(err, 1e-6) << "t " << t;
    max_err = std::max(max_err, err);
  }
  std::printf("[measured] (2.28) vs FD max error %.3e (1/s)\n", max_err);
}

// §4.3.3 with the thesis's d^c = (0.12, 0, 0) m and others. The camera is at O_c = O_v + R_NC d
// where O_v is the COG; the reference is the COG-centred camera (MomentsFromPose, mode none, at
// the COG). kExact: equal to 1e-9 at any attitude.
TEST(Offset, ExactEqualsCogCentredCamera44) {
  FeatureParams none;
  double max_diff = 0.0;
  for (const Vec3& d_C : {Vec3(0.12, 0, 0), Vec3(0.1, -0.05, 0.08), Vec3(-0.2, 0.1, -0.05)}) {
    FeatureParams exact;
    exact.offset_mode = OffsetCompensation::kExact;
    exact.d_C_m = d_C;
    for (int i = 0; i < 40; ++i) {
      const test::Pose pose = test::SamplePose(i);  // pose of the COG
      const Mat3 R_NB = RotationFromEuler(pose.euler);
      const Vec3 p_NC_N = pose.p_NC_N + R_NB * d_C;
      const ImageMoments s_cog = MomentsFromPose(pose.p_NC_N, R_NB, none.target_N, none);
      const ImageMoments s_exact = FromPixels(p_NC_N, pose.euler, exact);
      max_diff = std::max(max_diff, MaxAbsDiff(s_exact, s_cog));
      // The ideal path with the offset configured also lands on the COG.
      EXPECT_LT(MaxAbsDiff(MomentsFromPose(p_NC_N, R_NB, exact.target_N, exact), s_cog), 1e-12);
    }
  }
  EXPECT_LT(max_diff, 1e-9);
  std::printf("[measured] offset exact vs COG camera: max |Δs| = %.3e\n", max_diff);
}

// kApprox (4.9) against kExact (4.4): the difference is exactly
//   Δs_12 = ((I − R_VC) d)_12 / Z*,  Δs3 = −(R_VC d)_3 / Z*,  Δs4 = 0        (tolerance 1e-9)
// so a level camera with d3 = 0 is compensated exactly, and the error is linear in |d|.
TEST(Offset, ApproxAgainstExact49) {
  const Vec3 d_thesis(0.12, 0.0, 0.0);
  auto run = [](const Vec3& d_C, const Vec3& p_NB_N, const EulerRPY& eta, OffsetCompensation mode) {
    FeatureParams params;
    params.offset_mode = mode;
    params.d_C_m = d_C;
    const Mat3 R_NB = RotationFromEuler(eta);
    return FromPixels(p_NB_N + R_NB * d_C, eta, params);
  };
  // Level, thesis offset, heights 1 and 3 m: s1, s2, s3 of approx = exact = COG camera.
  FeatureParams none;
  for (double z : {1.0, 3.0}) {
    const Vec3 p_NB_N(0.3, -0.2, -z);
    const EulerRPY level{0.0, 0.0, 0.4};
    const ImageMoments cog = MomentsFromPose(p_NB_N, RotationFromEuler(level), none.target_N, none);
    const ImageMoments approx = run(d_thesis, p_NB_N, level, OffsetCompensation::kApprox);
    EXPECT_LT(MaxAbsDiff(approx, cog), 1e-9);
    // Without compensation s1 is off by d1/Z* (the steady-state error §4.3.3 removes).
    const ImageMoments raw = run(d_thesis, p_NB_N, level, OffsetCompensation::kNone);
    EXPECT_NEAR(raw.s1 - cog.s1, -0.12, 1e-9);
  }
  // Tilted: the closed-form difference.
  double max_pred_err = 0.0, max_ds12 = 0.0, max_ds3 = 0.0;
  for (const Vec3& d_C : {d_thesis, Vec3(0.1, -0.05, 0.08)}) {
    for (int i = 0; i < 40; ++i) {
      const test::Pose pose = test::SamplePose(i);
      const ImageMoments ex = run(d_C, pose.p_NC_N, pose.euler, OffsetCompensation::kExact);
      const ImageMoments ap = run(d_C, pose.p_NC_N, pose.euler, OffsetCompensation::kApprox);
      const Vec3 Rd = RotationVirtualFromCamera(pose.euler) * d_C;
      const ImageMoments predicted{(d_C.x() - Rd.x()), (d_C.y() - Rd.y()), -Rd.z(), 0.0};
      const ImageMoments diff{ap.s1 - ex.s1, ap.s2 - ex.s2, ap.s3 - ex.s3, ap.s4 - ex.s4};
      max_pred_err = std::max(max_pred_err, MaxAbsDiff(diff, predicted));
      if (d_C == d_thesis) {
        max_ds12 = std::max({max_ds12, std::abs(diff.s1), std::abs(diff.s2)});
        max_ds3 = std::max(max_ds3, std::abs(diff.s3));
        // Bounds for d3 = 0: |Δs12| ≤ |d|(1 − cos tilt)-type second-order term, |Δs3| ≤ |d| sin θ.
        const double tilt = std::acos(RotationVirtualFromCamera(pose.euler)(2, 2));
        EXPECT_LE(std::hypot(diff.s1, diff.s2), d_C.norm() * (1.0 - std::cos(tilt)) + 1e-9);
        EXPECT_LE(std::abs(diff.s3), d_C.norm() * std::sin(tilt) + 1e-9);
      }
    }
  }
  EXPECT_LT(max_pred_err, 1e-9);
  // Linear in |d|: doubling d doubles the difference (tolerance 1e-7 relative).
  const test::Pose pose = test::SamplePose(3);
  const ImageMoments e1 = run(d_thesis, pose.p_NC_N, pose.euler, OffsetCompensation::kExact);
  const ImageMoments a1 = run(d_thesis, pose.p_NC_N, pose.euler, OffsetCompensation::kApprox);
  const ImageMoments e2 = run(2 * d_thesis, pose.p_NC_N, pose.euler, OffsetCompensation::kExact);
  const ImageMoments a2 = run(2 * d_thesis, pose.p_NC_N, pose.euler, OffsetCompensation::kApprox);
  EXPECT_NEAR((a2.s3 - e2.s3) / (a1.s3 - e1.s3), 2.0, 1e-7);
  EXPECT_NEAR((a2.s1 - e2.s1) / (a1.s1 - e1.s1), 2.0, 1e-7);
  std::printf(
      "[measured] approx vs exact: closed-form residual %.3e; d=(0.12,0,0), tilt<=0.35 rad: "
      "max|ds12| = %.3e, max|ds3| = %.3e\n",
      max_pred_err, max_ds12, max_ds3);
}

// Degenerate and invalid inputs: valid = false, s all NaN, status says why.
TEST(Degenerate, InvalidInputsAreFlagged) {
  const FeatureParams params;
  const EulerRPY eta{0.05, -0.03, 0.2};
  const TargetPointsPx good = ProjectTarget(Vec3(0.1, 0.1, -2.0), RotationFromEuler(eta),
                                            params.target_N, params.intrinsics);
  auto expect_invalid = [&](const TargetPointsPx& px, const EulerRPY& att, const FeatureParams& p,
                            FeatureStatus expected) {
    const FeatureResult r = ComputeFeaturesDetailed(px, att, p);
    EXPECT_FALSE(r.measurement.valid);
    EXPECT_EQ(r.intermediates.status, expected) << ToString(r.intermediates.status);
    EXPECT_TRUE(std::isnan(r.measurement.s.s1) && std::isnan(r.measurement.s.s2) &&
                std::isnan(r.measurement.s.s3) && std::isnan(r.measurement.s.s4));
    return r;
  };
  // Extraction failed.
  for (ExtractionStatus st : {ExtractionStatus::kNotFound, ExtractionStatus::kNoImage}) {
    TargetPointsPx px = good;
    px.status = st;
    expect_invalid(px, eta, params, FeatureStatus::kNoTarget);
  }
  // Fewer than 4 valid points: one NaN / infinite coordinate.
  {
    TargetPointsPx px = good;
    px.point_px[2].x() = kNaN;
    expect_invalid(px, eta, params, FeatureStatus::kNonFinitePoint);
    px = good;
    px.point_px[0].y() = std::numeric_limits<double>::infinity();
    expect_invalid(px, eta, params, FeatureStatus::kNonFinitePoint);
  }
  // Completed points (measured = false) are still used.
  {
    TargetPointsPx px = good;
    px.status = ExtractionStatus::kCompleted;
    px.measured[1] = false;
    EXPECT_TRUE(ComputeFeatures(px, eta, params).valid);
  }
  // Coincident points.
  {
    TargetPointsPx px = good;
    px.point_px.fill(Vec2(1400.0, 1400.0));
    expect_invalid(px, eta, params, FeatureStatus::kDegenerateArea);
  }
  // A ray that cannot reach the ground: pitch 1.5 rad with a point at the image edge.
  {
    TargetPointsPx px = good;
    px.point_px[0] = Vec2(2799.0, 1400.0);
    expect_invalid(px, EulerRPY{0.0, 1.5, 0.0}, params, FeatureStatus::kRayAboveHorizon);
  }
  // Unusable parameters.
  {
    FeatureParams bad = params;
    bad.z_star_m = -1.0;
    expect_invalid(good, eta, bad, FeatureStatus::kInvalidParams);
    EXPECT_FALSE(MomentsFromPose(Vec3(0, 0, -2), Mat3::Identity(), params.target_N, bad).finite());
  }
  // (4.4) with O_v below the ground.
  {
    FeatureParams exact = params;
    exact.offset_mode = OffsetCompensation::kExact;
    exact.d_C_m = Vec3(0.0, 0.0, -3.0);  // COG 3 m below a camera 2 m above the ground
    expect_invalid(good, eta, exact, FeatureStatus::kOffsetBehind);
  }
  // Target not below the virtual camera in the ideal path.
  EXPECT_FALSE(MomentsFromPose(Vec3(0, 0, 1), Mat3::Identity(), params.target_N, params).finite());
}

// μ20 = μ02 with μ11 = 0 from a square target at any pose: flagged, raw moments still logged.
TEST(Degenerate, SquareTargetFlaggedWithoutNaNArithmetic) {
  FeatureParams square;
  square.target_N = {Vec3(0.2, 0.2, 0), Vec3(-0.2, 0.2, 0), Vec3(-0.2, -0.2, 0),
                     Vec3(0.2, -0.2, 0)};
  for (int i = 0; i < 10; ++i) {
    const test::Pose pose = test::SamplePose(i);
    const TargetPointsPx px = ProjectTarget(pose.p_NC_N, RotationFromEuler(pose.euler),
                                            square.target_N, square.intrinsics);
    const FeatureResult r = ComputeFeaturesDetailed(px, pose.euler, square);
    EXPECT_FALSE(r.measurement.valid);
    EXPECT_EQ(r.intermediates.status, FeatureStatus::kDegenerateOrientation);
    EXPECT_TRUE(std::isnan(r.measurement.s.s4));
    EXPECT_TRUE(std::isfinite(r.intermediates.moments.a_m2));
    EXPECT_NEAR(r.intermediates.moments.mu20_m2, r.intermediates.moments.mu02_m2,
                1e-9 * r.intermediates.moments.a_m2);
    EXPECT_TRUE(std::isfinite(r.intermediates.camera_height_m));
  }
  // The ideal path flags it the same way.
  EXPECT_FALSE(MomentsFromPose(Vec3(0, 0, -1), Mat3::Identity(), square.target_N, square).finite());
}

// No NaN escapes: over a grid of poses (including points behind the camera and outside the
// image), every output is either valid with finite s or invalid with all-NaN s.
TEST(Degenerate, NoUnflaggedNaNOverGrid) {
  int valid = 0, invalid = 0;
  for (OffsetCompensation mode :
       {OffsetCompensation::kNone, OffsetCompensation::kExact, OffsetCompensation::kApprox}) {
    FeatureParams params;
    params.offset_mode = mode;
    params.d_C_m = Vec3(0.12, 0.0, 0.0);
    for (int ix = -2; ix <= 2; ++ix) {
      for (double z : {-5.0, -1.0, -0.1, 0.0, 0.5}) {
        for (double tilt : {0.0, 0.5, 1.2, 1.6}) {
          const Vec3 p_NC_N(0.7 * ix, -0.4 * ix, z);
          const EulerRPY eta{tilt, -0.5 * tilt, 0.3 * ix};
          TargetPointsPx px =
              ProjectTarget(p_NC_N, RotationFromEuler(eta), params.target_N, params.intrinsics);
          const FeatureMeasurement m = ComputeFeatures(px, eta, params);
          if (m.valid) {
            EXPECT_TRUE(m.s.finite());
            ++valid;
          } else {
            EXPECT_TRUE(std::isnan(m.s.s1) && std::isnan(m.s.s2) && std::isnan(m.s.s3) &&
                        std::isnan(m.s.s4));
            ++invalid;
          }
        }
      }
    }
  }
  EXPECT_GT(valid, 0);
  EXPECT_GT(invalid, 0);
}

}  // namespace
}  // namespace ibvs
