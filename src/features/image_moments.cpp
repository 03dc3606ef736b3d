#include "features/image_moments.hpp"

#include <cmath>

namespace ibvs {

RawMoments ComputeRawMoments(const PlanePoints& uv_m) {
  // (2.27) centroid u_g, n_g.
  Vec2 g = Vec2::Zero();
  for (const Vec2& p : uv_m) g += p;
  g /= static_cast<double>(uv_m.size());
  // (2.27) central moments μij = Σ (u_k − u_g)^i (n_k − n_g)^j (sums, not means).
  RawMoments m;
  m.u_g_m = g.x();
  m.n_g_m = g.y();
  m.mu20_m2 = m.mu02_m2 = m.mu11_m2 = 0.0;
  for (const Vec2& p : uv_m) {
    const Vec2 e = p - g;
    m.mu20_m2 += e.x() * e.x();
    m.mu02_m2 += e.y() * e.y();
    m.mu11_m2 += e.x() * e.y();
  }
  m.a_m2 = m.mu20_m2 + m.mu02_m2;
  return m;
}

const char* ToString(MomentStatus s) {
  switch (s) {
    case MomentStatus::kOk:
      return "ok";
    case MomentStatus::kDegenerateArea:
      return "degenerate_area";
    case MomentStatus::kDegenerateOrientation:
      return "degenerate_orientation";
    case MomentStatus::kInvalidParams:
      return "invalid_params";
  }
  return "unknown";
}

ImageMoments MomentsFromRaw(const RawMoments& m, const FeatureParams& params,
                            MomentStatus* status) {
  auto fail = [&](MomentStatus st) {
    if (status != nullptr) *status = st;
    return ImageMoments{};  // all NaN
  };
  if (!params.is_valid()) return fail(MomentStatus::kInvalidParams);
  // s3 needs a > 0 (not all points coincident).
  if (!(std::isfinite(m.a_m2) && m.a_m2 > 0.0) || !std::isfinite(m.u_g_m) ||
      !std::isfinite(m.n_g_m) || !std::isfinite(m.mu11_m2)) {
    return fail(MomentStatus::kDegenerateArea);
  }
  // s4 needs an anisotropic layout: |(μ20 − μ02, 2μ11)| is (λmax − λmin) of the moment matrix.
  const double anisotropy_m2 = std::hypot(m.mu20_m2 - m.mu02_m2, 2.0 * m.mu11_m2);
  if (!(anisotropy_m2 > params.orientation_eps * m.a_m2)) {
    return fail(MomentStatus::kDegenerateOrientation);
  }
  // (2.27c), (2.27a–b), (2.27d) with atan2: s4 ∈ (−π/2, π/2], the major principal axis.
  const double lambda = params.intrinsics.focal_length_m;
  ImageMoments s;
  s.s3 = std::sqrt(params.a_star_m2() / m.a_m2);
  s.s1 = s.s3 * m.u_g_m / lambda;
  s.s2 = s.s3 * m.n_g_m / lambda;
  s.s4 = 0.5 * std::atan2(2.0 * m.mu11_m2, m.mu20_m2 - m.mu02_m2);
  if (status != nullptr) *status = MomentStatus::kOk;
  return s;
}

ImageMoments MomentRates(const ImageMoments& s, const Vec3& v_V, double psi_rate, double z_star_m) {
  // (2.28).
  ImageMoments ds;
  ds.s1 = -v_V.x() / z_star_m + s.s2 * psi_rate;
  ds.s2 = -v_V.y() / z_star_m - s.s1 * psi_rate;
  ds.s3 = -v_V.z() / z_star_m;
  ds.s4 = -psi_rate;
  return ds;
}

double TargetPrincipalAxisAngle(const TargetPointsN& target_N, double orientation_eps) {
  // Same moments as (2.27), on the horizontal coordinates in N (the scale λ/Z cancels, (2.35)).
  PlanePoints xy;
  for (size_t k = 0; k < target_N.size(); ++k) xy[k] = target_N[k].head<2>();
  const RawMoments m = ComputeRawMoments(xy);
  const double anisotropy = std::hypot(m.mu20_m2 - m.mu02_m2, 2.0 * m.mu11_m2);
  if (!(m.a_m2 > 0.0) || !(anisotropy > orientation_eps * m.a_m2)) return kNaN;
  return 0.5 * std::atan2(2.0 * m.mu11_m2, m.mu20_m2 - m.mu02_m2);
}

double WrapHalfPi(double a) {
  // Shift to (−π/2, π/2] modulo π.
  a = std::fmod(a + 0.5 * M_PI, M_PI);
  if (a <= 0.0) a += M_PI;
  return a - 0.5 * M_PI;
}

}  // namespace ibvs
