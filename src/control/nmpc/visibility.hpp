// Real-image pixel positions of the four target points predicted from the NMPC's state and
// input (thesis §2.2, §2.4, §3.3–3.4), with exact first and second derivatives, for visibility
// constraints ("every disc centre stays inside the image with a margin").
//
// Pure algorithm: no MuJoCo, YAML or logging. Conventions of nmpc_model.hpp and
// features/image_moments.hpp:
//   State x = (s1, s2, s3, s4, v1, v2, v3), Input u = (ψ̇, f1, f2, f3), f in m/s².
//
// Chain from (x, u) to pixels, for target point k (k = 0..3, the order of the target layout):
//  1. Target point in V (yaw-aligned level frame at O_v, z down, m). (2.22) P^V = R_NVᵀ(P^N − O_v)
//     with R_NV = Rz(ψ); (2.27), (2.30): s1 = x̄^V/Z*, s2 = ȳ^V/Z*, s3 = Z/Z* (centroid of the
//     points in V over Z*); (2.35): s4 = β − ψ (mod π). Hence
//         P_k^V = Z* (s1, s2, s3) + (Rz(s4 − β) o_k, 0),
//     o_k = (n1, n2) of point k minus the centroid of the layout, m, in N (level target).
//     s4 is only known modulo π (image_moments.hpp: s4 ∈ (−π/2, π/2]); an odd multiple of π
//     maps o_k to −o_k. For a centrally symmetric layout (the §3.8.1 rectangle) that only
//     permutes the points (the predicted SET is exact); for another layout the prediction is
//     exact when s4 is continued from β − ψ without the π jump.
//  2. Tilt from the input, (3.23) without trig: h = g − f3, ρ = √(f1² + h²),
//     n = ‖(f1, f2, f3 − g)‖ = T/m, and
//         cφ = ρ/n, sφ = f2/n, cθ = h/ρ, sθ = −f1/ρ     (φ = asin(f2/n), θ = atan(f1/(f3 − g))).
//     The camera has the attitude of B (§2.2), and the inner loop is taken to realise the
//     commanded tilt exactly, as in the NMPC model. Valid for f3 < g (h > 0).
//  3. (2.3) R_VC = Ry(θ) Rx(φ); a point in C: P^C = R_VCᵀ P^V − d^C, where d^C = O_c − O_v
//     expressed in C (FeatureParams::d_C_m; 0 when V sits at the optical centre O_c, i.e.
//     OffsetCompensation::kNone, since then s describes O_c). With
//         R_VCᵀ = [ cθ      0    −sθ   ]
//                 [ sθ sφ   cφ   cθ sφ ]
//                 [ sθ cφ  −sφ   cθ cφ ]   (third row = R_VC E3 = (−f1, −f2, g − f3)/n).
//  4. (2.16) pinhole + pixel conversion of camera_model.hpp:
//         col = cx + fx p_x^C/p_z^C,   row = cy + fy p_y^C/p_z^C   (px; fx = λ/pixel width).
//     LENS DISTORTION IS IGNORED: the values are undistorted (ideal pinhole) pixels; with a
//     distorted lens the real detections differ by the distortion, which the margin must cover.
//
// The derivatives are exact (forward-mode second-order automatic differentiation of the one
// templated projection in visibility.cpp), with respect to the 7 components z of (x, u) that
// the points depend on; they do not depend on v or ψ̇.
#pragma once

#include <Eigen/Core>
#include <array>

#include "common/camera_model.hpp"
#include "common/signals.hpp"
#include "control/nmpc/nmpc_model.hpp"

namespace ibvs::nmpc {

/// Camera and target data of the visibility rows (fixed during a run). The defaults are the
/// §3.8.1 target and ThesisFieldOfView(700, 700) with V at O_c; use From() for real data.
struct VisibilityGeometry {
  double z_star_m = 1.0;  ///< Z* of (2.30), m
  double g = 9.8;         ///< gravity of (3.1), m/s²
  /// o_k: target point k minus the layout centroid, (n1, n2), m, in N (level target plane).
  std::array<Vec2, kNumTargetPoints> offsets_m{Vec2(0.25, 0.2), Vec2(-0.25, 0.2), Vec2(-0.25, -0.2),
                                               Vec2(0.25, -0.2)};
  double beta_rad = 0.0;  ///< β of (2.35): TargetPrincipalAxisAngle(target_N), rad
  double fx_px = 500.0;   ///< λ / pixel width, px
  double fy_px = 500.0;   ///< λ / pixel height, px
  double cx_px = 349.5;   ///< principal point column, px
  double cy_px = 349.5;   ///< principal point row, px
  /// d^C = O_c − O_v expressed in C, m (FeatureParams::d_C_m with kExact / kApprox; zero with
  /// kNone).
  Vec3 d_C_m = Vec3::Zero();

  /// Geometry from the intrinsics (distortion ignored), the target points in N (m, level; the
  /// same array as features' TargetPointsN) and β of (2.35) — pass
  /// TargetPrincipalAxisAngle(target_N) (features/image_moments.hpp; ibvs_nmpc does not link
  /// ibvs_features).
  static VisibilityGeometry From(const CameraIntrinsics& intrinsics,
                                 const std::array<Vec3, kNumTargetPoints>& target_N,
                                 double beta_rad, double z_star_m, double g, const Vec3& d_C_m);
};

/// z = (s1, s2, s3, s4, f1, f2, f3): the state/input components the image points depend on.
constexpr int kNz = 7;
/// Indices into z.
enum VisibilityVariable { kZs1 = 0, kZs2, kZs3, kZs4, kZf1, kZf2, kZf3 };
/// z_i = x[ZStateIndex(i)] for i < kNzState (kS1..kS4), u[ZInputIndex(i)] for i ≥ kNzState
/// (kF1..kF3).
constexpr int kNzState = 4;
constexpr int ZStateIndex(int i) { return i; }
constexpr int ZInputIndex(int i) { return i - kNzState + kF1; }

/// Number of pixel coordinates predicted: col and row of each target point.
constexpr int kNumVisibilityRows = 2 * kNumTargetPoints;

/// One predicted pixel coordinate, px, with its derivatives with respect to z.
struct PixelJet {
  double value = 0.0;                    ///< px
  Eigen::Matrix<double, kNz, 1> grad;    ///< ∂value/∂z
  Eigen::Matrix<double, kNz, kNz> hess;  ///< ∂²value/∂z², symmetric
};

/// The inner loop's overshoot in the early stages (NmpcParams::Visibility::tilt_overshoot):
/// the tilt is taken beyond the commanded one, away from the measured attitude, by the fraction
/// `overshoot` of the step between them. In force terms (the tilt of step 2 depends only on the
/// direction of (f1, f2, f3 − g)): f ← (1 + o) f − o f_measured, where f_measured is the
/// hover-magnitude force of the measured roll φ and pitch θ,
/// f_measured = g (−cφ sθ, sφ, 1 − cφ cθ) (step 2 inverted). Data, not a variable: the
/// derivatives with respect to f are those of the extrapolated force.
struct TiltExtrapolation {
  double overshoot = 0.0;                                ///< o ≥ 0
  Eigen::Vector3d f_measured = Eigen::Vector3d::Zero();  ///< m/s²
  /// f_measured for the measured roll and pitch (rad) and gravity g.
  static Eigen::Vector3d ForceOfTilt(double roll_rad, double pitch_rad, double g);
};

/// Predicted pixels of the four target points for state x and input u (see the header comment).
/// order 0: values only; 1: + gradient; 2: + Hessian (entries not computed are set to zero).
/// out[2k] = column of point k, out[2k + 1] = row, px.
/// depth_m[k] (optional) = p_z^C of point k, m (> 0 in front of the camera; the pixels are
/// meaningless otherwise). Requires f3 < g (or f1 ≠ 0) so that ρ > 0.
/// Throws std::invalid_argument for order ∉ {0, 1, 2} or out == nullptr.
/// `tilt` (optional) extrapolates the commanded tilt (TiltExtrapolation).
void PredictImagePoints(const State& x, const Input& u, const VisibilityGeometry& geo, int order,
                        std::array<PixelJet, kNumVisibilityRows>* out,
                        std::array<double, kNumTargetPoints>* depth_m = nullptr,
                        const TiltExtrapolation* tilt = nullptr);

/// Smooth lower bound on the distance of the nearest predicted point to the image border, px:
/// the Kreisselmeier–Steinhauser soft minimum of the 16 distances d_i (col, W − 1 − col, row,
/// H − 1 − row of each point; pixel centres 0 … size − 1, as BorderMarginPx),
///     KS = −h log Σ_i exp(−d_i / h),    min_i d_i − h log 16 ≤ KS ≤ min_i d_i,
/// with h = softness_px > 0 (it equals the minimum when one distance is h·log 16 below all the
/// others). With w_i = exp(−d_i/h) / Σ exp(−d_j/h):
///     ∇KS = Σ w_i ∇d_i,   ∇²KS = Σ w_i ∇²d_i − (1/h) (Σ w_i ∇d_i ∇d_iᵀ − ∇KS ∇KSᵀ).
/// `points` are PredictImagePoints' output of the same order (0, 1 or 2).
PixelJet SoftMinBorderDistance(const std::array<PixelJet, kNumVisibilityRows>& points, int width_px,
                               int height_px, double softness_px, int order);

}  // namespace ibvs::nmpc
