// Parameters of the feature pipeline (thesis §2.4, §3.8.1, §4.3.3): camera intrinsics, the
// desired height Z*, the desired moment area a* of (2.27c), the target layout in N and the
// camera-offset compensation of §4.3.3 ((4.4) exact, (4.9) approximate).
//
// a* is derived from the target geometry, never typed in: for K points on level ground,
//   a* = λ²/Z*² · Σ_k ‖(x_k, y_k) − (x̄, ȳ)‖²                              (2.29) at Z = Z*
// (thesis §3.8.1 prints a* = 3.572e-7 for λ = 2.8 mm, Z* = 1 m and the points (±0.25, ±0.2, 0);
// the definition gives 3.2144e-6 — the printed number is a at Z = 3 m, the initial height.)
#pragma once

#include <array>

#include "common/camera_model.hpp"
#include "common/signals.hpp"

namespace ibvs {

/// Target points in N (m), in the extractor's point order.
using TargetPointsN = std::array<Vec3, kNumTargetPoints>;

/// The four coplanar ground points of thesis §3.8.1, m, in N (long side, 0.5 m, along n1).
TargetPointsN ThesisTargetPointsN();

/// (2.29) at Z = Z*: the moment area a = μ20 + μ02 the virtual camera would measure at height
/// z_star_m above the level target, m². Uses the horizontal (n1, n2) coordinates only; the
/// points are assumed to lie in one level plane. Returns 0 for coincident points.
double DesiredMomentArea(double focal_length_m, double z_star_m, const TargetPointsN& target_N);

/// §4.3.3 camera-offset compensation: where the origin of V sits and how it is handled.
enum class OffsetCompensation {
  kNone = 0,    ///< V at the optical centre O_c (thesis §2.2; d ignored)
  kExact = 1,   ///< V at the COG; (4.4) per point, p_z^c from the ground plane and (2.30)
  kApprox = 2,  ///< V at the COG; (4.7) per point ⇒ (4.9) s1 += d1/Z*, s2 += d2/Z*; d3 ignored
};
const char* ToString(OffsetCompensation m);

/// Immutable parameters of ComputeFeatures / MomentsFromPose.
struct FeatureParams {
  CameraIntrinsics intrinsics{};  ///< λ = focal_length_m (2.8 mm), pixels, distortion (§3.8.1)
  double z_star_m = 1.0;          ///< Z*, desired height of V above the target, m (§3.8.1)
  /// Target layout in N, m: used for a* (and by tests / the ideal-measurement mode).
  TargetPointsN target_N = ThesisTargetPointsN();
  /// a* override, m² (e.g. a value measured by hovering at the desired pose, as in §4.4, where
  /// a* = 5.5e-8 was measured at 1.35 m). NaN (default): a* = DesiredMomentArea(λ, Z*, target).
  double a_star_override_m2 = kNaN;
  OffsetCompensation offset_mode = OffsetCompensation::kNone;  ///< §4.3.3
  /// d^c: displacement from O_v (COG) to O_c (optical centre), expressed in C, m.
  /// The thesis's Bebop experiment measured (0.12, 0, 0) m (§4.3.3). Unused with kNone.
  Vec3 d_C_m = Vec3::Zero();
  /// s4 is undefined when the second-order moments are isotropic (μ20 = μ02 and μ11 = 0, e.g. a
  /// square target). Flagged when hypot(μ20 − μ02, 2μ11) ≤ orientation_eps · (μ20 + μ02),
  /// i.e. when (λmax − λmin)/(λmax + λmin) of the moment matrix is below this (thesis target:
  /// 0.22).
  double orientation_eps = 1e-6;

  /// a* of (2.27c), m²: the override when finite, else DesiredMomentArea(λ, Z*, target_N).
  double a_star_m2() const;
  /// True when λ, pixel size, Z*, a*, orientation_eps and d are finite and positive / usable.
  bool is_valid() const;
};

}  // namespace ibvs
