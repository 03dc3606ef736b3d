// Image moments on the virtual image plane and their kinematics (thesis §2.4.3–2.4.4).
//
//   (2.27)  u_g = Σu_k/K, n_g = Σn_k/K, μij = Σ(u_k − u_g)^i (n_k − n_g)^j, a = μ20 + μ02,
//           s1 = s3 u_g/λ, s2 = s3 n_g/λ, s3 = √(a*/a), s4 = ½ atan2(2μ11, μ20 − μ02)
//   (2.30)  s3 = Z/Z* (Z = depth of the level target plane below O_v)
//   (2.28)  ṡ1 = −v1/Z* + s2 ψ̇,  ṡ2 = −v2/Z* − s1 ψ̇,  ṡ3 = −v3/Z*,  ṡ4 = −ψ̇   (v = v^v)
//   (2.35)  s4 = α = β − ψ (β: angle from n1 to the principal axis of the target, in N)
//
// Derivation of (2.28) used here. With P^v = R_NV^T (P^n − O_v^n) (2.22) and u^v = λ p_x^v/Z,
// n^v = λ p_y^v/Z (2.23), all points share p_z^v = Z, so s1 = (Z/Z*) · (λ x̄^v/Z)/λ = x̄^v/Z*
// and s2 = ȳ^v/Z*: s1, s2 are the target centroid in V divided by Z*, and s3 = Z/Z*. From
// (2.24), Ṗ^v = −ψ̇ E3 × P^v − v^v = (ψ̇ p_y^v − v1, −ψ̇ p_x^v − v2, −v3), which gives
// (2.28) directly. s4 is the angle of the principal axis measured from c1^v towards c2^v; the
// target is static in N, so s4 = β − ψ and ṡ4 = −ψ̇ (2.36).
//
// s4 branch: atan2 (not the thesis's arctan) gives s4 ∈ (−π/2, π/2], the direction of the
// MAJOR principal axis modulo π. The thesis's arctan form has range (−π/4, π/4), switches to the
// minor axis at |α| = π/4 and divides by zero at μ20 = μ02; atan2 is continuous there and only
// jumps by π where the major axis crosses ±c2^v (|β − ψ| = π/2). Compare s4 errors modulo π.
// For the §3.8.1 target (long side along n1, β = 0): s4 = −ψ wrapped to (−π/2, π/2].
#pragma once

#include <Eigen/Core>
#include <array>

#include "common/signals.hpp"
#include "features/feature_params.hpp"

namespace ibvs {

using PlanePoints = std::array<Vec2, kNumTargetPoints>;

/// Centroid and central second-order moments of (2.27), m and m².
struct RawMoments {
  double u_g_m = kNaN;  ///< u_g
  double n_g_m = kNaN;  ///< n_g
  double mu20_m2 = kNaN;
  double mu02_m2 = kNaN;
  double mu11_m2 = kNaN;
  double a_m2 = kNaN;  ///< a = μ20 + μ02
};

/// (2.27) centroid and central moments of the K = 4 points (m).
RawMoments ComputeRawMoments(const PlanePoints& uv_m);

/// Outcome of turning raw moments into s.
enum class MomentStatus {
  kOk = 0,
  kDegenerateArea = 1,         ///< a ≤ 0 or not finite (coincident points): s3 undefined
  kDegenerateOrientation = 2,  ///< μ20 ≈ μ02 and μ11 ≈ 0 (isotropic layout): s4 undefined
  kInvalidParams = 3,          ///< λ, Z* or a* not usable
};
const char* ToString(MomentStatus s);

/// (2.27) s from raw moments. On any status other than kOk all of s is NaN.
ImageMoments MomentsFromRaw(const RawMoments& m, const FeatureParams& params,
                            MomentStatus* status = nullptr);

/// (2.28) ṡ from s, v^v (m/s, in V) and ψ̇ (rad/s), for the desired height Z* (m).
ImageMoments MomentRates(const ImageMoments& s, const Vec3& v_V, double psi_rate, double z_star_m);

/// β of (2.35): angle from n1 towards n2 of the target's major principal axis, rad, in
/// (−π/2, π/2] (0 for the §3.8.1 target). NaN when the layout is isotropic (see orientation_eps).
double TargetPrincipalAxisAngle(const TargetPointsN& target_N, double orientation_eps = 1e-6);

/// Wrap an angle to (−π/2, π/2], the range of s4 (axes are directions modulo π).
double WrapHalfPi(double a);

}  // namespace ibvs
