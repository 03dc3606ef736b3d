#include "features/feature_params.hpp"

#include <cmath>

namespace ibvs {

TargetPointsN ThesisTargetPointsN() {
  // §3.8.1: four coplanar points on the level ground, in the order printed in the thesis.
  return {Vec3(0.25, 0.2, 0.0), Vec3(-0.25, 0.2, 0.0), Vec3(-0.25, -0.2, 0.0),
          Vec3(0.25, -0.2, 0.0)};
}

double DesiredMomentArea(double focal_length_m, double z_star_m, const TargetPointsN& target_N) {
  // Horizontal centroid of the layout.
  Vec2 centroid = Vec2::Zero();
  for (const Vec3& p : target_N) centroid += p.head<2>();
  centroid /= static_cast<double>(target_N.size());
  // (2.29): a = λ²/Z² Σ ‖p_k − p̄‖², evaluated at Z = Z*.
  double spread_m2 = 0.0;
  for (const Vec3& p : target_N) spread_m2 += (p.head<2>() - centroid).squaredNorm();
  return focal_length_m * focal_length_m * spread_m2 / (z_star_m * z_star_m);
}

const char* ToString(OffsetCompensation m) {
  switch (m) {
    case OffsetCompensation::kNone:
      return "none";
    case OffsetCompensation::kExact:
      return "exact";
    case OffsetCompensation::kApprox:
      return "approx";
  }
  return "unknown";
}

double FeatureParams::a_star_m2() const {
  if (std::isfinite(a_star_override_m2)) return a_star_override_m2;
  return DesiredMomentArea(intrinsics.focal_length_m, z_star_m, target_N);
}

bool FeatureParams::is_valid() const {
  const double a_star = a_star_m2();
  return std::isfinite(intrinsics.focal_length_m) && intrinsics.focal_length_m > 0.0 &&
         std::isfinite(intrinsics.pixel_size_m) && intrinsics.pixel_size_m > 0.0 &&
         std::isfinite(z_star_m) && z_star_m > 0.0 && std::isfinite(a_star) && a_star > 0.0 &&
         std::isfinite(orientation_eps) && orientation_eps >= 0.0 && d_C_m.allFinite();
}

}  // namespace ibvs
