// PredictImagePoints (control/nmpc/visibility.hpp): the real-image pixels of the four target
// points predicted from the NMPC's (x, u), and their exact first and second derivatives.
//   - gradient and Hessian against central finite differences at random non-trivial (x, u);
//   - the Hessian is symmetric, orders 0/1/2 give the same values, v and ψ̇ do not matter;
//   - the prediction equals the pinhole projection of the target points for true camera poses,
//     with s from MomentsFromPose and u from the left-hand set of (3.23) (offset modes none and
//     exact, rotated/shifted targets, off-centre principal point, non-square pixels);
//   - a level camera above the centroid sees the points symmetric about (cx, cy).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>

#include "control/nmpc/visibility.hpp"
#include "features/feature_pipeline.hpp"
#include "features/image_moments.hpp"

namespace ibvs {
namespace {

using nmpc::Input;
using nmpc::kNz;
using nmpc::PixelJet;
using nmpc::PredictImagePoints;
using nmpc::State;
using nmpc::VisibilityGeometry;
using Jets = std::array<PixelJet, nmpc::kNumVisibilityRows>;
using Depths = std::array<double, kNumTargetPoints>;

constexpr double kG = 9.8;
constexpr double kMass = 1.2;

Jets Predict(const State& x, const Input& u, const VisibilityGeometry& geo, int order,
             Depths* depth = nullptr) {
  Jets out;
  PredictImagePoints(x, u, geo, order, &out, depth);
  return out;
}

/// z = (s1, s2, s3, s4, f1, f2, f3) written into (x, u).
void SetZ(const Eigen::Matrix<double, kNz, 1>& z, State* x, Input* u) {
  for (int i = 0; i < kNz; ++i) {
    if (i < nmpc::kNzState) {
      (*x)[nmpc::ZStateIndex(i)] = z[i];
    } else {
      (*u)[nmpc::ZInputIndex(i)] = z[i];
    }
  }
}

Eigen::Matrix<double, kNz, 1> GetZ(const State& x, const Input& u) {
  Eigen::Matrix<double, kNz, 1> z;
  z << x[nmpc::kS1], x[nmpc::kS2], x[nmpc::kS3], x[nmpc::kS4], u[nmpc::kF1], u[nmpc::kF2],
      u[nmpc::kF3];
  return z;
}

/// A geometry with every term active: a rotated, shifted rectangle (β ≠ 0), an off-centre
/// principal point, non-square pixels and a camera offset d^C.
VisibilityGeometry RichGeometry() {
  CameraIntrinsics K = ThesisFieldOfView(700, 700);
  K.principal_offset_col_px = 13.25;
  K.principal_offset_row_px = -7.5;
  K.pixel_height_m = 1.1 * K.pixel_size_m;
  TargetPointsN target = ThesisTargetPointsN();
  const Mat3 R = Rz(0.3);
  for (Vec3& p : target) p = R * p + Vec3(0.2, -0.1, 0.0);
  return VisibilityGeometry::From(K, target, TargetPrincipalAxisAngle(target), 1.2, kG,
                                  Vec3(0.12, -0.03, 0.05));
}

/// Random (x, u): s1, s2 ∈ ±1, s3 ∈ [0.8, 3], s4 ∈ ±1, tilts up to 0.3 rad, T/m ∈ [0.7, 1.3] g;
/// resampled until every point is at least 0.3 m in front of the camera.
void RandomCase(std::mt19937* rng, const VisibilityGeometry& geo, State* x, Input* u) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (;;) {
    const double s1 = unit(*rng), s2 = unit(*rng), s3 = 1.9 + 1.1 * unit(*rng);  // s3 ∈ [0.8, 3]
    *x << s1, s2, s3, unit(*rng), unit(*rng), unit(*rng), unit(*rng);
    nmpc::ThrustAttitude ta;
    ta.thrust_N = kMass * kG * (1.0 + 0.3 * unit(*rng));
    ta.roll_rad = 0.3 * unit(*rng);
    ta.pitch_rad = 0.3 * unit(*rng);
    *u = nmpc::ThrustAttitudeToInput(0.4 * unit(*rng), ta, kMass, kG);
    Depths depth{};
    Predict(*x, *u, geo, 0, &depth);
    if (*std::min_element(depth.begin(), depth.end()) > 0.3) return;
  }
}

double MaxAbs(const Eigen::MatrixXd& m) { return m.cwiseAbs().maxCoeff(); }

/// (x, u) with z_i moved by +step (plus) and −step (minus), for central differences.
void PerturbZ(const State& x, const Input& u, int i, double step, State* xp, Input* up, State* xm,
              Input* um) {
  Eigen::Matrix<double, kNz, 1> zp = GetZ(x, u), zm = zp;
  zp[i] += step;
  zm[i] -= step;
  *xp = x, *xm = x, *up = u, *um = u;
  SetZ(zp, xp, up);
  SetZ(zm, xm, um);
}

// ---- 1. Derivatives against central finite differences --------------------------------------

// Gradient: central differences of the order-0 values, step 1e-5 in every z_i; error bound
// 1e-6 · max(1, max_i |∂value/∂z_i|) for every row. Hessian: central differences of the
// order-1 gradients, step 1e-5; error bound 1e-5 · max(1, max_ij |H_ij|).
TEST(VisibilityDerivatives, GradientAndHessianMatchCentralDifferences) {
  const VisibilityGeometry geos[] = {
      VisibilityGeometry::From(ThesisFieldOfView(700, 700), ThesisTargetPointsN(), 0.0, 1.0, kG,
                               Vec3::Zero()),
      RichGeometry()};
  std::mt19937 rng(20240611);
  constexpr double kStep = 1e-5;
  for (const VisibilityGeometry& geo : geos) {
    for (int trial = 0; trial < 20; ++trial) {
      State x;
      Input u;
      RandomCase(&rng, geo, &x, &u);
      const Jets exact = Predict(x, u, geo, 2);
      // fd_grad[r].col(i) / fd_hess[r].col(i): differences along z_i.
      std::array<Eigen::Matrix<double, kNz, 1>, nmpc::kNumVisibilityRows> fd_grad;
      std::array<Eigen::Matrix<double, kNz, kNz>, nmpc::kNumVisibilityRows> fd_hess;
      for (int i = 0; i < kNz; ++i) {
        State xp, xm;
        Input up, um;
        PerturbZ(x, u, i, kStep, &xp, &up, &xm, &um);
        const Jets plus = Predict(xp, up, geo, 1), minus = Predict(xm, um, geo, 1);
        for (int r = 0; r < nmpc::kNumVisibilityRows; ++r) {
          fd_grad[r][i] = (plus[r].value - minus[r].value) / (2 * kStep);
          fd_hess[r].col(i) = (plus[r].grad - minus[r].grad) / (2 * kStep);
        }
      }
      for (int r = 0; r < nmpc::kNumVisibilityRows; ++r) {
        const std::string where = "trial " + std::to_string(trial) + " row " + std::to_string(r);
        const double g_tol = 1e-6 * std::max(1.0, MaxAbs(exact[r].grad));
        const double h_tol = 1e-5 * std::max(1.0, MaxAbs(exact[r].hess));
        EXPECT_LE(MaxAbs(fd_grad[r] - exact[r].grad), g_tol)
            << where << "\nexact " << exact[r].grad.transpose() << "\nfd    "
            << fd_grad[r].transpose();
        EXPECT_LE(MaxAbs(fd_hess[r] - exact[r].hess), h_tol) << where << "\nexact\n"
                                                             << exact[r].hess << "\nfd\n"
                                                             << fd_hess[r];
      }
    }
  }
}

// ---- 2. Symmetry, orders, independence of v and ψ̇ ---------------------------------------------

TEST(VisibilityDerivatives, HessianSymmetricAndOrdersAgree) {
  const VisibilityGeometry geo = RichGeometry();
  std::mt19937 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    State x;
    Input u;
    RandomCase(&rng, geo, &x, &u);
    Depths d0{}, d1{}, d2{};
    const Jets j0 = Predict(x, u, geo, 0, &d0);
    const Jets j1 = Predict(x, u, geo, 1, &d1);
    const Jets j2 = Predict(x, u, geo, 2, &d2);
    // v and ψ̇ do not enter the image points.
    State xv = x;
    Input uv = u;
    xv.tail<3>() += Vec3(0.7, -0.4, 0.3);
    uv[nmpc::kPsiRate] += 0.25;
    const Jets jv = Predict(xv, uv, geo, 2);
    for (int r = 0; r < nmpc::kNumVisibilityRows; ++r) {
      // Values: 1e-9 px between orders (the same arithmetic, typically bit-identical).
      EXPECT_NEAR(j1[r].value, j0[r].value, 1e-9) << r;
      EXPECT_NEAR(j2[r].value, j0[r].value, 1e-9) << r;
      EXPECT_EQ(jv[r].value, j2[r].value) << r;
      // Gradients of orders 1 and 2: 1e-12 relative.
      EXPECT_LE(MaxAbs(j1[r].grad - j2[r].grad), 1e-12 * std::max(1.0, MaxAbs(j2[r].grad))) << r;
      // Exactly symmetric Hessian; order 0/1 leave zeros where nothing is computed.
      EXPECT_EQ(MaxAbs(j2[r].hess - j2[r].hess.transpose()), 0.0) << r;
      EXPECT_EQ(MaxAbs(j1[r].hess), 0.0) << r;
      EXPECT_EQ(MaxAbs(j0[r].grad), 0.0) << r;
    }
    for (int k = 0; k < kNumTargetPoints; ++k) {
      EXPECT_NEAR(d1[k], d0[k], 1e-12) << k;
      EXPECT_NEAR(d2[k], d0[k], 1e-12) << k;
    }
  }
}

// The inner loop's overshoot (TiltExtrapolation): the prediction at the extrapolated force
// f' = (1 + o) f − o f_measured, with derivatives by the chain rule (∂f'/∂f = (1 + o) I);
// f_measured = ForceOfTilt(φ, θ) has the tilt (φ, θ) under (3.23) and magnitude g; o = 0 is
// the plain prediction, bit for bit.
TEST(VisibilityDerivatives, TiltExtrapolationIsThePredictionAtTheExtrapolatedForce) {
  const VisibilityGeometry geo = RichGeometry();
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> U(-0.3, 0.3);
  for (int trial = 0; trial < 20; ++trial) {
    State x;
    Input u;
    RandomCase(&rng, geo, &x, &u);
    const double roll = U(rng), pitch = U(rng);
    nmpc::TiltExtrapolation tilt;
    tilt.f_measured = nmpc::TiltExtrapolation::ForceOfTilt(roll, pitch, geo.g);
    const Vec3& fm = tilt.f_measured;
    const Vec3 fm_minus_g(fm.x(), fm.y(), fm.z() - geo.g);
    EXPECT_NEAR(fm_minus_g.norm(), geo.g, 1e-12);
    EXPECT_NEAR(std::asin(fm.y() / geo.g), roll, 1e-12);
    EXPECT_NEAR(std::atan(fm.x() / (fm.z() - geo.g)), pitch, 1e-12);
    Jets plain_o0, with_o0;
    PredictImagePoints(x, u, geo, 2, &plain_o0);
    PredictImagePoints(x, u, geo, 2, &with_o0, nullptr, &tilt);  // overshoot 0
    tilt.overshoot = 0.4;
    const double k = 1.0 + tilt.overshoot;
    Input ue = u;
    for (int a = 0; a < 3; ++a) ue[nmpc::kF1 + a] = k * u[nmpc::kF1 + a] - tilt.overshoot * fm[a];
    Jets with, at;
    PredictImagePoints(x, u, geo, 2, &with, nullptr, &tilt);
    PredictImagePoints(x, ue, geo, 2, &at);
    Eigen::Matrix<double, kNz, 1> scale = Eigen::Matrix<double, kNz, 1>::Ones();
    scale.tail<3>().setConstant(k);
    for (int r = 0; r < nmpc::kNumVisibilityRows; ++r) {
      EXPECT_EQ(with_o0[r].value, plain_o0[r].value) << r;
      EXPECT_EQ(MaxAbs(with_o0[r].hess - plain_o0[r].hess), 0.0) << r;
      const double tol = 1e-9 * std::max(1.0, MaxAbs(at[r].hess));
      EXPECT_NEAR(with[r].value, at[r].value, 1e-9) << r;
      EXPECT_LE(MaxAbs(with[r].grad - at[r].grad.cwiseProduct(scale)), tol) << r;
      const Eigen::Matrix<double, kNz, kNz> chain =
          scale.asDiagonal() * at[r].hess * scale.asDiagonal();
      EXPECT_LE(MaxAbs(with[r].hess - chain), tol) << r;
    }
  }
}

TEST(VisibilityDerivatives, RejectsBadArguments) {
  const VisibilityGeometry geo;
  State x = State::Zero();
  x[nmpc::kS3] = 1.0;
  const Input u = Input::Zero();
  Jets out;
  EXPECT_THROW(PredictImagePoints(x, u, geo, 3, &out), std::invalid_argument);
  EXPECT_THROW(PredictImagePoints(x, u, geo, -1, &out), std::invalid_argument);
  EXPECT_THROW(PredictImagePoints(x, u, geo, 0, nullptr), std::invalid_argument);
}

// ---- 3. Consistency with the true projection -------------------------------------------------

struct Pose {
  Vec3 p_NB_N;  ///< COG (= O_v) position, m, in N
  EulerRPY eta;
};

/// The true pixels and depths of target_N seen by the camera of the body pose, and the NMPC's
/// (x, u) of the same instant: s from MomentsFromPose, u from the left-hand set of (3.23) with
/// the body's roll and pitch. C has the orientation of B (§2.2), O_c = O_B + R_NB d^C.
struct PoseCase {
  std::array<Vec2, kNumTargetPoints> px;
  Depths depth_m{};
  State x;
  Input u;
};

PoseCase MakePoseCase(const Pose& pose, const FeatureParams& params) {
  PoseCase c;
  const Mat3 R_NC = RotationFromEuler(pose.eta);
  const Vec3 p_NC_N = pose.p_NB_N + R_NC * params.d_C_m;
  for (int k = 0; k < kNumTargetPoints; ++k) {
    const Vec3 p_C = R_NC.transpose() * (params.target_N[k] - p_NC_N);
    c.depth_m[k] = p_C.z();
    c.px[k] = ProjectToPixel(params.intrinsics, p_C);
  }
  const ImageMoments s = MomentsFromPose(p_NC_N, R_NC, params.target_N, params);
  c.x << s.s1, s.s2, s.s3, s.s4, 0.3, -0.2, 0.1;  // v does not enter the points
  nmpc::ThrustAttitude ta;
  ta.thrust_N = 1.1 * kMass * kG;
  ta.roll_rad = pose.eta.roll_rad;
  ta.pitch_rad = pose.eta.pitch_rad;
  c.u = nmpc::ThrustAttitudeToInput(0.1, ta, kMass, kG);
  return c;
}

VisibilityGeometry GeometryFor(const FeatureParams& params) {
  // With kNone, s describes O_c: the predictor's d^C is zero.
  const Vec3 d = params.offset_mode == OffsetCompensation::kNone ? Vec3::Zero() : params.d_C_m;
  return VisibilityGeometry::From(params.intrinsics, params.target_N,
                                  TargetPrincipalAxisAngle(params.target_N), params.z_star_m, kG,
                                  d);
}

std::vector<Pose> TestPoses() {
  // Heights 1–3 m above the target plane, yaws past ±π/2 (s4 wraps there), tilts to 0.3 rad.
  return {
      {Vec3(0.0, 0.0, -1.0), {0.0, 0.0, 0.0}},       {Vec3(0.1, -0.2, -1.5), {0.2, -0.1, 0.4}},
      {Vec3(-0.3, 0.2, -2.5), {-0.3, 0.25, -1.2}},   {Vec3(0.4, 0.3, -3.0), {0.15, 0.3, 2.0}},
      {Vec3(-0.2, -0.4, -2.0), {-0.25, -0.3, -2.6}}, {Vec3(0.05, 0.1, -1.2), {0.3, 0.1, 3.1}},
  };
}

/// Predicted points match the true ones as a set within tol_px (the nearest true point of
/// every predicted point, each used once) and the depths of matched points within 1e-9 m.
void ExpectSameSet(const Jets& pred, const Depths& pred_depth, const PoseCase& truth, double tol_px,
                   const std::string& where) {
  std::array<bool, kNumTargetPoints> used{};
  for (int k = 0; k < kNumTargetPoints; ++k) {
    const Vec2 p(pred[2 * k].value, pred[2 * k + 1].value);
    int best = 0;
    for (int j = 1; j < kNumTargetPoints; ++j) {
      if ((truth.px[j] - p).norm() < (truth.px[best] - p).norm()) best = j;
    }
    EXPECT_FALSE(used[best]) << where << ": two predicted points near true point " << best;
    used[best] = true;
    EXPECT_LE((truth.px[best] - p).norm(), tol_px)
        << where << " point " << k << ": predicted " << p.transpose() << " true "
        << truth.px[best].transpose();
    EXPECT_NEAR(pred_depth[k], truth.depth_m[best], 1e-9) << where << " point " << k;
  }
}

TEST(VisibilityPose, MatchesPinholeProjectionOfTargetPointsAsASet) {
  std::vector<std::pair<std::string, FeatureParams>> configs;
  FeatureParams none;
  none.intrinsics = ThesisFieldOfView(700, 700);
  none.z_star_m = 1.0;
  none.offset_mode = OffsetCompensation::kNone;
  none.d_C_m = Vec3(0.12, 0.0, 0.0);  // ignored with kNone: V sits at O_c
  configs.emplace_back("none", none);

  FeatureParams exact = none;
  exact.offset_mode = OffsetCompensation::kExact;
  exact.d_C_m = Vec3(0.12, 0.02, -0.03);
  exact.z_star_m = 1.5;
  configs.emplace_back("exact", exact);

  FeatureParams rich = exact;  // rotated and shifted target, β = 0.6, skewed camera
  for (Vec3& p : rich.target_N) p = Rz(0.6) * p + Vec3(-0.15, 0.25, 0.0);
  rich.intrinsics.principal_offset_col_px = 13.25;
  rich.intrinsics.principal_offset_row_px = -7.5;
  rich.intrinsics.pixel_height_m = 1.1 * rich.intrinsics.pixel_size_m;
  configs.emplace_back("rotated target, off-centre, non-square", rich);

  for (const auto& [name, params] : configs) {
    const VisibilityGeometry geo = GeometryFor(params);
    for (const Pose& pose : TestPoses()) {
      const PoseCase truth = MakePoseCase(pose, params);
      ASSERT_TRUE(std::isfinite(truth.x[nmpc::kS4])) << name;
      for (int order = 0; order <= 2; ++order) {
        Depths depth{};
        const Jets pred = Predict(truth.x, truth.u, geo, order, &depth);
        ExpectSameSet(pred, depth, truth, 1e-6,
                      name + ", yaw " + std::to_string(pose.eta.yaw_rad) + ", order " +
                          std::to_string(order));
      }
    }
  }
}

// For a layout that is not centrally symmetric, point k is predicted at the true point k when s4
// equals β − ψ without the π wrap (as the prediction continues s4 with ṡ4 = −ψ̇); the wrapped
// s4 of the measurement gives the point reflection through the centroid when it jumped by π.
TEST(VisibilityPose, GeneralLayoutPointByPointWithUnwrappedS4) {
  FeatureParams params;
  params.intrinsics = ThesisFieldOfView(700, 700);
  params.offset_mode = OffsetCompensation::kExact;
  params.d_C_m = Vec3(0.1, -0.02, 0.01);
  params.target_N = {Vec3(0.3, 0.1, 0.0), Vec3(-0.2, 0.25, 0.0), Vec3(-0.25, -0.15, 0.0),
                     Vec3(0.1, -0.3, 0.0)};
  const double beta = TargetPrincipalAxisAngle(params.target_N);
  ASSERT_TRUE(std::isfinite(beta));
  const VisibilityGeometry geo = GeometryFor(params);
  for (const Pose& pose : TestPoses()) {
    PoseCase truth = MakePoseCase(pose, params);
    // The measured s4 is β − ψ modulo π.
    const double unwrapped = beta - pose.eta.yaw_rad;
    EXPECT_NEAR(WrapHalfPi(truth.x[nmpc::kS4] - unwrapped), 0.0, 1e-9);
    truth.x[nmpc::kS4] = unwrapped;
    Depths depth{};
    const Jets pred = Predict(truth.x, truth.u, geo, 2, &depth);
    for (int k = 0; k < kNumTargetPoints; ++k) {
      EXPECT_NEAR(pred[2 * k].value, truth.px[k].x(), 1e-6) << "yaw " << pose.eta.yaw_rad;
      EXPECT_NEAR(pred[2 * k + 1].value, truth.px[k].y(), 1e-6) << "yaw " << pose.eta.yaw_rad;
      EXPECT_NEAR(depth[k], truth.depth_m[k], 1e-9);
    }
  }
}

// ---- 4. Level camera above the centroid -----------------------------------------------------

// s = (0, 0, s3, s4), hover input (f = 0 ⇒ level): opposite points (k, k + 2 of the §3.8.1
// order) are symmetric about (cx, cy) within 1e-9 px, at the pixels (2.16) of Rz(s4) o_k at
// depth Z* s3; with ψ = −s4 = 0 the point (0.25, 0.2) lies right of and below the centre
// (n1 → image columns, n2 → image rows for a level camera of yaw 0).
TEST(VisibilityLevel, PointsSymmetricAboutPrincipalPoint) {
  CameraIntrinsics K = ThesisFieldOfView(700, 700);
  K.principal_offset_col_px = 5.0;
  const VisibilityGeometry geo =
      VisibilityGeometry::From(K, ThesisTargetPointsN(), 0.0, 1.0, kG, Vec3::Zero());
  const double cx = K.cx_px(), cy = K.cy_px();
  for (const double s3 : {0.8, 1.0, 2.5}) {
    for (const double s4 : {0.0, 0.4, -1.1}) {
      State x = State::Zero();
      x[nmpc::kS3] = s3;
      x[nmpc::kS4] = s4;
      const Input u = Input::Zero();
      Depths depth{};
      const Jets pred = Predict(x, u, geo, 2, &depth);
      for (int k = 0; k < 2; ++k) {
        EXPECT_NEAR(pred[2 * k].value + pred[2 * (k + 2)].value, 2 * cx, 1e-9);
        EXPECT_NEAR(pred[2 * k + 1].value + pred[2 * (k + 2) + 1].value, 2 * cy, 1e-9);
      }
      for (int k = 0; k < kNumTargetPoints; ++k) {
        const Vec2 o = Rz(s4).topLeftCorner<2, 2>() * geo.offsets_m[k];
        EXPECT_NEAR(depth[k], s3, 1e-12);
        EXPECT_NEAR(pred[2 * k].value, cx + K.fx_px() * o.x() / s3, 1e-9);
        EXPECT_NEAR(pred[2 * k + 1].value, cy + K.fy_px() * o.y() / s3, 1e-9);
      }
      if (s4 == 0.0) {
        EXPECT_GT(pred[0].value, cx);
        EXPECT_GT(pred[1].value, cy);
      }
    }
  }
}

}  // namespace
}  // namespace ibvs

// ---- 5. Soft minimum of the border distances ---------------------------------------------------

namespace ibvs {
namespace {

// The soft minimum lies within [min − h log 16, min] of the 16 point–border distances, and its
// gradient and Hessian with respect to z match central differences (step 1e-5; bounds 1e-6 and
// 1e-5 relative to max(1, max |entry|)), for softness 2, 10 and 40 px.
TEST(VisibilitySoftMin, BoundsTheMinimumAndMatchesCentralDifferences) {
  const VisibilityGeometry geo = RichGeometry();
  std::mt19937 rng(7);
  constexpr double kStep = 1e-5;
  for (const double h : {2.0, 10.0, 40.0}) {
    for (int trial = 0; trial < 20; ++trial) {
      State x;
      Input u;
      RandomCase(&rng, geo, &x, &u);
      const PixelJet ks = nmpc::SoftMinBorderDistance(Predict(x, u, geo, 2), 700, 700, h, 2);
      const Jets px = Predict(x, u, geo, 0);
      double d_min = std::numeric_limits<double>::infinity();
      for (int q = 0; q < nmpc::kNumVisibilityRows; ++q) {
        d_min = std::min({d_min, px[q].value, 699.0 - px[q].value});
      }
      EXPECT_LE(ks.value, d_min + 1e-9);
      EXPECT_GE(ks.value, d_min - h * std::log(16.0) - 1e-9);
      Eigen::Matrix<double, kNz, 1> fd_grad;
      Eigen::Matrix<double, kNz, kNz> fd_hess;
      for (int i = 0; i < kNz; ++i) {
        State xp, xm;
        Input up, um;
        PerturbZ(x, u, i, kStep, &xp, &up, &xm, &um);
        const PixelJet plus = nmpc::SoftMinBorderDistance(Predict(xp, up, geo, 1), 700, 700, h, 1);
        const PixelJet minus = nmpc::SoftMinBorderDistance(Predict(xm, um, geo, 1), 700, 700, h, 1);
        fd_grad[i] = (plus.value - minus.value) / (2 * kStep);
        fd_hess.col(i) = (plus.grad - minus.grad) / (2 * kStep);
      }
      const std::string where = "h " + std::to_string(h) + " trial " + std::to_string(trial);
      EXPECT_LE(MaxAbs(fd_grad - ks.grad), 1e-6 * std::max(1.0, MaxAbs(ks.grad))) << where;
      EXPECT_LE(MaxAbs(fd_hess - ks.hess), 1e-5 * std::max(1.0, MaxAbs(ks.hess))) << where;
      EXPECT_LE(MaxAbs(ks.hess - ks.hess.transpose()), 1e-12 * std::max(1.0, MaxAbs(ks.hess)));
    }
  }
  EXPECT_THROW(nmpc::SoftMinBorderDistance(Jets{}, 700, 700, 0.0, 0), std::invalid_argument);
}

}  // namespace
}  // namespace ibvs
