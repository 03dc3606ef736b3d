#include "features/feature_pipeline.hpp"

#include <cmath>

#include "features/virtual_plane.hpp"

namespace ibvs {
namespace {

// A ray is treated as reaching the ground only if λ0 exceeds this fraction of its length
// (cos of the angle to the horizontal > 1e-6).
constexpr double kMinRayCos = 1e-6;

PlanePoints NaNPoints() {
  PlanePoints p;
  p.fill(Vec2(kNaN, kNaN));
  return p;
}

FeatureStatus FromMomentStatus(MomentStatus s) {
  switch (s) {
    case MomentStatus::kOk:
      return FeatureStatus::kOk;
    case MomentStatus::kDegenerateArea:
      return FeatureStatus::kDegenerateArea;
    case MomentStatus::kDegenerateOrientation:
      return FeatureStatus::kDegenerateOrientation;
    case MomentStatus::kInvalidParams:
      return FeatureStatus::kInvalidParams;
  }
  return FeatureStatus::kInvalidParams;
}

}  // namespace

const char* ToString(FeatureStatus s) {
  switch (s) {
    case FeatureStatus::kOk:
      return "ok";
    case FeatureStatus::kNoTarget:
      return "no_target";
    case FeatureStatus::kNonFinitePoint:
      return "non_finite_point";
    case FeatureStatus::kRayAboveHorizon:
      return "ray_above_horizon";
    case FeatureStatus::kDegenerateArea:
      return "degenerate_area";
    case FeatureStatus::kDegenerateOrientation:
      return "degenerate_orientation";
    case FeatureStatus::kOffsetBehind:
      return "offset_behind";
    case FeatureStatus::kInvalidParams:
      return "invalid_params";
  }
  return "unknown";
}

FeatureIntermediates::FeatureIntermediates()
    : uv_C_m(NaNPoints()), uv_Vhat_m(NaNPoints()), uv_V_m(NaNPoints()) {}

FeatureResult ComputeFeaturesDetailed(const TargetPointsPx& points, const EulerRPY& imu_attitude,
                                      const FeatureParams& params) {
  FeatureResult out;
  FeatureIntermediates& im = out.intermediates;
  auto fail = [&](FeatureStatus st) {
    im.status = st;
    out.measurement.valid = false;
    out.measurement.s = ImageMoments{};  // NaN
    return out;
  };

  // Inputs: usable parameters, a reported target, finite pixels.
  if (!params.is_valid()) return fail(FeatureStatus::kInvalidParams);
  if (!points.valid()) return fail(FeatureStatus::kNoTarget);
  for (const Vec2& px : points.point_px) {
    if (!px.allFinite()) return fail(FeatureStatus::kNonFinitePoint);
  }
  const double lambda = params.intrinsics.focal_length_m;
  const double z_star = params.z_star_m;

  // (2.16) pixels → undistorted metric sensor coordinates.
  for (int k = 0; k < kNumTargetPoints; ++k) {
    im.uv_C_m[k] = SensorPointFromPixel(params.intrinsics, points.point_px[k]);
  }

  // (2.20)–(2.21) re-projection through R_VC = Ry(θ)Rx(φ) (2.3); every ray must hit the ground.
  const Mat3 R_VC = RotationVirtualFromCamera(imu_attitude);
  std::array<double, kNumTargetPoints> lambda0_m{};
  for (int k = 0; k < kNumTargetPoints; ++k) {
    const double ray_norm = std::hypot(im.uv_C_m[k].x(), im.uv_C_m[k].y(), lambda);
    const Vec2 uv = VirtualFromReal(im.uv_C_m[k], R_VC, lambda, &lambda0_m[k]);
    if (!(lambda0_m[k] > kMinRayCos * ray_norm)) return fail(FeatureStatus::kRayAboveHorizon);
    im.uv_Vhat_m[k] = uv;
  }

  // (2.27), (2.30) on the O_c-centred virtual points: camera height Z_c = Z* √(a*/â).
  const RawMoments hat = ComputeRawMoments(im.uv_Vhat_m);
  if (!(std::isfinite(hat.a_m2) && hat.a_m2 > 0.0)) return fail(FeatureStatus::kDegenerateArea);
  im.camera_height_m = z_star * std::sqrt(params.a_star_m2() / hat.a_m2);

  // §4.3.3 camera-offset compensation: choose the points the moments are computed from.
  switch (params.offset_mode) {
    case OffsetCompensation::kNone:
      im.uv_V_m = im.uv_Vhat_m;
      break;
    case OffsetCompensation::kExact:
      // (4.4) with p_z^c = λ Z_c / λ0 (the ray through (u^c, n^c) meets the level plane).
      for (int k = 0; k < kNumTargetPoints; ++k) {
        const double p_z_C_m = lambda * im.camera_height_m / lambda0_m[k];
        double denominator_m = kNaN;
        const Vec2 uv = VirtualFromRealWithOffset(im.uv_C_m[k], R_VC, lambda, p_z_C_m, params.d_C_m,
                                                  &denominator_m);
        if (!(denominator_m > 0.0)) return fail(FeatureStatus::kOffsetBehind);
        im.uv_V_m[k] = uv;
      }
      break;
    case OffsetCompensation::kApprox: {
      // (4.7) shift by λ d^c_12 / (s3 Z*) = λ d^c_12 / Z_c; d3 is ignored. Gives (4.9).
      const Vec2 shift_m = params.d_C_m.head<2>() * (lambda / im.camera_height_m);
      for (int k = 0; k < kNumTargetPoints; ++k) im.uv_V_m[k] = im.uv_Vhat_m[k] + shift_m;
      break;
    }
  }

  // (2.27) moments and s on the chosen virtual points.
  im.moments = ComputeRawMoments(im.uv_V_m);
  MomentStatus moment_status = MomentStatus::kOk;
  const ImageMoments s = MomentsFromRaw(im.moments, params, &moment_status);
  if (moment_status != MomentStatus::kOk) return fail(FromMomentStatus(moment_status));
  im.status = FeatureStatus::kOk;
  out.measurement.valid = true;
  out.measurement.s = s;
  return out;
}

FeatureMeasurement ComputeFeatures(const TargetPointsPx& points, const EulerRPY& imu_attitude,
                                   const FeatureParams& params) {
  return ComputeFeaturesDetailed(points, imu_attitude, params).measurement;
}

ImageMoments MomentsFromPose(const Vec3& p_NC_N, const Mat3& R_NC, const TargetPointsN& target_N,
                             const FeatureParams& params) {
  if (!params.is_valid()) return ImageMoments{};
  // Origin of V: O_c, or the COG O_c − R_NC d^c when the offset is compensated.
  const Vec3 p_NV_N =
      params.offset_mode == OffsetCompensation::kNone ? p_NC_N : Vec3(p_NC_N - R_NC * params.d_C_m);
  // (2.2) R_NV = Rz(ψ) with the yaw of C.
  const Mat3 R_NV = Rz(std::atan2(R_NC(1, 0), R_NC(0, 0)));
  // (2.22)–(2.23) projection onto the virtual plane.
  const double lambda = params.intrinsics.focal_length_m;
  PlanePoints uv_V_m;
  for (int k = 0; k < kNumTargetPoints; ++k) {
    const Vec3 p_V = R_NV.transpose() * (target_N[k] - p_NV_N);
    if (!(p_V.z() > 0.0)) return ImageMoments{};
    uv_V_m[k] = p_V.head<2>() * (lambda / p_V.z());
  }
  // (2.27).
  return MomentsFromRaw(ComputeRawMoments(uv_V_m), params);
}

}  // namespace ibvs
