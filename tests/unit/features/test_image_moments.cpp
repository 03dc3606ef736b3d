// Image moments (2.27), a* from (2.29), s4 convention (2.35)–(2.36), (2.28) helper.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "features/feature_pipeline.hpp"
#include "features/image_moments.hpp"
#include "support/feature_poses.hpp"

namespace ibvs {
namespace {

// a* of the §3.8.1 set-up from its definition: λ² Σ‖p_k − p̄‖² / Z*² with Σ = 4(0.25² + 0.2²).
TEST(DesiredArea, ThesisSetupFromDefinition) {
  const double expected = 2.8e-3 * 2.8e-3 * 4.0 * (0.25 * 0.25 + 0.2 * 0.2) / 1.0;  // 3.2144e-6
  const double a_star = DesiredMomentArea(2.8e-3, 1.0, ThesisTargetPointsN());
  EXPECT_NEAR(a_star, 3.2144e-6, 1e-18);
  EXPECT_NEAR(a_star, expected, 1e-18);
  EXPECT_NEAR(FeatureParams{}.a_star_m2(), expected, 1e-18);  // default params derive it
  std::printf("[measured] a* (lambda=2.8mm, Z*=1m, thesis points) = %.6e m^2\n", a_star);
}

// Thesis erratum (§3.8.1): the printed a* = 3.572e-7 is a at Z = 3 m (the initial height), not
// at Z* = 1 m; with it s3 at the initial pose would be 1, not the printed s_initial s3 = 3.
TEST(DesiredArea, ThesisPrintedValueIsAreaAtThreeMetres) {
  const double printed = 3.572e-7;
  const double a_at_1m = DesiredMomentArea(2.8e-3, 1.0, ThesisTargetPointsN());
  const double a_at_3m = DesiredMomentArea(2.8e-3, 3.0, ThesisTargetPointsN());
  EXPECT_NEAR(a_at_3m / printed, 1.0, 2e-4);  // 3.5716e-7 vs 3.572e-7
  EXPECT_NEAR(a_at_1m / printed, 9.0, 2e-3);  // off by the factor (3/1)²
  // With the printed a*, the initial pose would report s3 = 1.
  FeatureParams printed_params;
  printed_params.a_star_override_m2 = printed;
  const Vec3 p_NC_N(-1.0, -0.6, -3.0);
  const Mat3 R_NC = RotationFromEuler({0.0, 0.0, -0.174});
  const ImageMoments s = MomentsFromPose(p_NC_N, R_NC, ThesisTargetPointsN(), printed_params);
  EXPECT_NEAR(s.s3, 1.0, 2e-4);
  std::printf("[measured] a(Z=3m) = %.6e (thesis prints a* = 3.572e-7); s3 with it = %.6f\n",
              a_at_3m, s.s3);
}

TEST(DesiredArea, OverrideAndValidity) {
  FeatureParams p;
  p.a_star_override_m2 = 5.5e-8;  // §4.4 measured value
  EXPECT_EQ(p.a_star_m2(), 5.5e-8);
  EXPECT_TRUE(p.is_valid());
  FeatureParams coincident;
  coincident.target_N.fill(Vec3(0.1, 0.2, 0.0));
  EXPECT_EQ(coincident.a_star_m2(), 0.0);
  EXPECT_FALSE(coincident.is_valid());
  FeatureParams bad_z;
  bad_z.z_star_m = 0.0;
  EXPECT_FALSE(bad_z.is_valid());
}

// (2.27) raw moments of a hand-computed layout.
TEST(RawMoments, HandComputedRectangle) {
  // Rectangle 2a × 2b centred at (c1, c2), rotated by 0: μ20 = 4a², μ02 = 4b², μ11 = 0.
  const double a = 3e-4, b = 1e-4, c1 = 2e-4, c2 = -5e-4;
  const PlanePoints pts = {Vec2(c1 + a, c2 + b), Vec2(c1 - a, c2 + b), Vec2(c1 - a, c2 - b),
                           Vec2(c1 + a, c2 - b)};
  const RawMoments m = ComputeRawMoments(pts);
  EXPECT_NEAR(m.u_g_m, c1, 1e-18);
  EXPECT_NEAR(m.n_g_m, c2, 1e-18);
  EXPECT_NEAR(m.mu20_m2, 4 * a * a, 1e-20);
  EXPECT_NEAR(m.mu02_m2, 4 * b * b, 1e-20);
  EXPECT_NEAR(m.mu11_m2, 0.0, 1e-20);
  EXPECT_NEAR(m.a_m2, 4 * (a * a + b * b), 1e-20);
}

// s4 = ½ atan2(2μ11, μ20 − μ02) is the major-axis angle from c1 towards c2, in (−π/2, π/2].
TEST(S4, MajorAxisAngleOverFullRange) {
  FeatureParams params;
  const double a = 3e-4, b = 1e-4;
  for (int i = -89; i <= 90; ++i) {
    const double alpha = i * M_PI / 180.0;  // (−π/2, π/2]
    const Eigen::Rotation2Dd R(alpha);
    const PlanePoints pts = {R * Vec2(a, b), R * Vec2(-a, b), R * Vec2(-a, -b), R * Vec2(a, -b)};
    MomentStatus st;
    const ImageMoments s = MomentsFromRaw(ComputeRawMoments(pts), params, &st);
    ASSERT_EQ(st, MomentStatus::kOk);
    EXPECT_NEAR(s.s4, alpha, 1e-12) << "alpha " << alpha;
  }
}

// μ20 = μ02 with μ11 ≠ 0 (major axis at ±π/4) is regular with atan2; the thesis's arctan form
// would divide by zero here.
TEST(S4, DiagonalAxisIsRegular) {
  FeatureParams params;
  for (double alpha : {M_PI / 4, -M_PI / 4}) {
    const Eigen::Rotation2Dd R(alpha);
    const double a = 3e-4, b = 1e-4;
    const PlanePoints pts = {R * Vec2(a, b), R * Vec2(-a, b), R * Vec2(-a, -b), R * Vec2(a, -b)};
    const RawMoments m = ComputeRawMoments(pts);
    EXPECT_NEAR(m.mu20_m2 - m.mu02_m2, 0.0, 1e-20);
    MomentStatus st;
    const ImageMoments s = MomentsFromRaw(m, params, &st);
    EXPECT_EQ(st, MomentStatus::kOk);
    EXPECT_NEAR(s.s4, alpha, 1e-12);
  }
}

// μ20 = μ02 and μ11 = 0 (a square, at any rotation): flagged, all s NaN, no arithmetic on 0/0.
TEST(S4, IsotropicLayoutIsFlagged) {
  FeatureParams params;
  for (double alpha : {0.0, 0.3, 1.0}) {
    const Eigen::Rotation2Dd R(alpha);
    const double a = 2e-4;
    const PlanePoints pts = {R * Vec2(a, a), R * Vec2(-a, a), R * Vec2(-a, -a), R * Vec2(a, -a)};
    MomentStatus st = MomentStatus::kOk;
    const ImageMoments s = MomentsFromRaw(ComputeRawMoments(pts), params, &st);
    EXPECT_EQ(st, MomentStatus::kDegenerateOrientation);
    EXPECT_TRUE(std::isnan(s.s1) && std::isnan(s.s2) && std::isnan(s.s3) && std::isnan(s.s4));
  }
  PlanePoints same;
  same.fill(Vec2(1e-4, 2e-4));
  MomentStatus st = MomentStatus::kOk;
  MomentsFromRaw(ComputeRawMoments(same), params, &st);
  EXPECT_EQ(st, MomentStatus::kDegenerateArea);
}

// (2.35): s4 = β − ψ with β = 0 for the §3.8.1 target (long side along n1); the sign is checked
// numerically at fixed position over a yaw sweep, including the ±π/2 branch cut.
TEST(S4, EqualsBetaMinusYaw235) {
  const FeatureParams params;
  EXPECT_NEAR(TargetPrincipalAxisAngle(ThesisTargetPointsN()), 0.0, 1e-15);
  // A target rotated by β = 0.3 rad in N.
  TargetPointsN rotated = ThesisTargetPointsN();
  for (Vec3& p : rotated) p = Rz(0.3) * p;
  EXPECT_NEAR(TargetPrincipalAxisAngle(rotated), 0.3, 1e-12);
  for (const auto& [target, beta] : {std::pair{ThesisTargetPointsN(), 0.0}, {rotated, 0.3}}) {
    for (int i = -30; i <= 30; ++i) {
      const double psi = 0.1 * i;  // ±3 rad: crosses the branch at β − ψ = ±π/2
      const ImageMoments s = MomentsFromPose(Vec3(0.2, -0.1, -2.0),
                                             RotationFromEuler({0.0, 0.0, psi}), target, params);
      EXPECT_NEAR(s.s4, WrapHalfPi(beta - psi), 1e-12) << "psi " << psi;
    }
  }
  EXPECT_TRUE(std::isnan(
      TargetPrincipalAxisAngle({Vec3(1, 1, 0), Vec3(-1, 1, 0), Vec3(-1, -1, 0), Vec3(1, -1, 0)})));
}

TEST(S4, WrapHalfPi) {
  EXPECT_NEAR(WrapHalfPi(0.3), 0.3, 1e-15);
  EXPECT_NEAR(WrapHalfPi(0.3 + M_PI), 0.3, 1e-14);
  EXPECT_NEAR(WrapHalfPi(0.3 - 3 * M_PI), 0.3, 1e-14);
  EXPECT_NEAR(WrapHalfPi(M_PI / 2), M_PI / 2, 1e-15);
  EXPECT_NEAR(WrapHalfPi(-M_PI / 2), M_PI / 2, 1e-15);
  EXPECT_NEAR(WrapHalfPi(1.7), 1.7 - M_PI, 1e-15);
}

// (2.28) helper: hand-evaluated.
TEST(MomentRates, MatchesHandEvaluation228) {
  ImageMoments s;
  s.s1 = 0.4;
  s.s2 = -0.3;
  s.s3 = 2.0;
  s.s4 = 0.1;
  const ImageMoments ds = MomentRates(s, Vec3(0.5, -0.2, 0.1), 0.3, 1.25);
  EXPECT_NEAR(ds.s1, -0.5 / 1.25 + (-0.3) * 0.3, 1e-15);
  EXPECT_NEAR(ds.s2, 0.2 / 1.25 - 0.4 * 0.3, 1e-15);
  EXPECT_NEAR(ds.s3, -0.1 / 1.25, 1e-15);
  EXPECT_NEAR(ds.s4, -0.3, 1e-15);
}

}  // namespace
}  // namespace ibvs
