// Pixels + IMU attitude → image moments s (thesis §2.4, §4.3.3), and the ideal-measurement path
// pose → s.
//
//   pixels ─(2.16, undistortion)→ (u^c, n^c) ─(2.20)–(2.21), R_VC = Ry(θ)Rx(φ) (2.3)→ (û^v, n̂^v)
//          ─offset: none | (4.4) exact | (4.7) approx→ (u^v, n^v) ─(2.27)→ s
//
// Offset modes (FeatureParams::offset_mode, d^c = O_c − O_v in C):
//   kNone   V at O_c: s from (û^v, n̂^v).
//   kExact  V at the COG. The camera height Z_c (O_c above the plane) is s3 of the O_c-centred
//           virtual points times Z* (2.30); each point's depth is p_z^c = λ Z_c / λ0 (the ray
//           meets the level target plane), and (4.4) re-projects it from O_v. Exact whenever a*
//           matches the target (so Z_c is right): s equals MomentsFromPose at the COG.
//   kApprox (4.7) shifts every point by λ d^c_12/(s3 Z*), so (4.9) s1 = ŝ1 + d1/Z*,
//           s2 = ŝ2 + d2/Z*, s3 and s4 unchanged (d3 cannot be represented and is ignored).
//           Against kExact the error is exactly (s_approx − s_exact)_12 = ((I − R_VC) d^c)_12/Z*
//           and (s_approx − s_exact)_3 = −(R_VC d^c)_3/Z* = (d1 sθ − d2 cθ sφ − d3 cθ cφ)/Z*,
//           s4 equal. So s1, s2 agree for a level camera and differ by O(|d| tilt²/Z*) (plus
//           O(|d3| tilt/Z*)); s3 differs by −d3/Z* level and by O(|d| tilt/Z*) for d3 = 0 —
//           a relative height error of (|d|/Z)·O(tilt). Every term is linear in |d|.
//
// The real-image field of view is not checked: callers pass points the extractor found.
#pragma once

#include "common/signals.hpp"
#include "features/feature_params.hpp"
#include "features/image_moments.hpp"

namespace ibvs {

/// Why a measurement is invalid (kOk when valid).
enum class FeatureStatus {
  kOk = 0,
  kNoTarget = 1,               ///< extraction status kNotFound / kNoImage
  kNonFinitePoint = 2,         ///< a pixel coordinate is NaN or infinite
  kRayAboveHorizon = 3,        ///< λ0 of (2.21) ≤ 0: a ray does not reach the ground
  kDegenerateArea = 4,         ///< a = 0 (coincident points)
  kDegenerateOrientation = 5,  ///< μ20 = μ02 and μ11 = 0: s4 undefined (flagged, no NaN math)
  kOffsetBehind = 6,           ///< (4.4): O_v is not above the target plane
  kInvalidParams = 7,          ///< FeatureParams::is_valid() is false
};
const char* ToString(FeatureStatus s);

/// Intermediate results for the logger. Entries not reached are NaN.
struct FeatureIntermediates {
  FeatureStatus status = FeatureStatus::kNoTarget;
  PlanePoints uv_C_m;             ///< (u^c, n^c): real image plane, undistorted, m
  PlanePoints uv_Vhat_m;          ///< (û^v, n̂^v): virtual plane of O_c, (2.20)–(2.21), m
  PlanePoints uv_V_m;             ///< (u^v, n^v): virtual plane used for s (after §4.3.3), m
  RawMoments moments;             ///< (2.27) raw moments of uv_V_m
  double camera_height_m = kNaN;  ///< Z_c of O_c from (2.30) on uv_Vhat_m, m
  FeatureIntermediates();
};

struct FeatureResult {
  FeatureMeasurement measurement;  ///< t_s is left 0: the caller stamps it
  FeatureIntermediates intermediates;
};

/// Full pipeline with intermediates. imu_attitude supplies φ, θ (ψ is not used: V has C's yaw).
FeatureResult ComputeFeaturesDetailed(const TargetPointsPx& points, const EulerRPY& imu_attitude,
                                      const FeatureParams& params);

/// Full pipeline: valid = false and s = NaN when the target is not measured or degenerate.
FeatureMeasurement ComputeFeatures(const TargetPointsPx& points, const EulerRPY& imu_attitude,
                                   const FeatureParams& params);

/// Ideal measurement from the true camera pose (p_NC_N, m; R_NC) and known target points in N
/// (m): (2.22)–(2.23) then (2.27). V has the yaw of C; its origin is O_c with kNone and the COG
/// O_c − R_NC d^c with kExact or kApprox (the exact COG-centred features, which kApprox
/// approximates). s is NaN when a point is not below O_v or the layout is degenerate.
ImageMoments MomentsFromPose(const Vec3& p_NC_N, const Mat3& R_NC, const TargetPointsN& target_N,
                             const FeatureParams& params);

}  // namespace ibvs
