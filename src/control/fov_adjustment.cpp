#include "control/fov_adjustment.hpp"

#include <algorithm>
#include <cmath>

namespace ibvs {

double ScalingFactor(const FovAdjustmentParams& prm, double norm_px) {
  // Guard: not a number, or at/over the border → the documented maximum.
  const double boundary_px = prm.boundary_px();
  if (!(norm_px < boundary_px)) return prm.max_scaling_factor;
  const double r = std::max(norm_px, 0.0) / boundary_px;
  // (3.28); log1p(−r) = ln((boundary − norm)/boundary) accurately for small r.
  const double sf = -prm.q * std::pow(r, prm.p) * std::log1p(-r) + 1.0;
  return std::min(sf, prm.max_scaling_factor);
}

double FovNorm(const FovAdjustmentParams& prm, const TargetPointsPx& pts) {
  if (!pts.valid()) return kNaN;
  bool any_measured = false;
  for (bool m : pts.measured) any_measured = any_measured || m;
  double norm = 0.0;
  for (int k = 0; k < kNumTargetPoints; ++k) {
    if (any_measured && !pts.measured[k]) continue;
    const Vec2 d = pts.point_px[k] - prm.image_centre_px;
    norm = std::max(norm, d.cwiseAbs().maxCoeff());
  }
  return norm;
}

FovAdjustmentOutput UpdateFovAdjustment(const FovAdjustmentParams& prm, FovAdjustmentState& st,
                                        const TargetPointsPx& pts) {
  FovAdjustmentOutput out;
  out.norm_px = FovNorm(prm, pts);

  // Raw SF (3.28); hold the previous one when there is nothing to measure.
  if (std::isnan(out.norm_px)) {
    out.raw_sf = st.has_previous ? st.previous_raw_sf : 1.0;
  } else {
    out.raw_sf = ScalingFactor(prm, out.norm_px);
  }

  // §3.8.3 averaging of the current and previous values.
  const double prev = st.has_previous ? st.previous_raw_sf : out.raw_sf;
  out.sf = prm.average_with_previous ? 0.5 * (out.raw_sf + prev) : out.raw_sf;
  st.previous_raw_sf = out.raw_sf;
  st.has_previous = true;

  // (3.27) shrink the initial limits.
  out.roll_max_rad = prm.roll_max_initial_rad / out.sf;
  out.pitch_max_rad = prm.pitch_max_initial_rad / out.sf;
  return out;
}

bool SolveFovShapeParameters(double boundary, double norm_a, double sf_a, double norm_b,
                             double sf_b, double* p, double* q) {
  // (SF − 1) = q r^p L with L = −ln(1 − r) > 0: the ratio of the two design points eliminates q,
  //   p = ln[(sf_b − 1) L_a / ((sf_a − 1) L_b)] / ln(r_b / r_a),   q = (sf_a − 1) / (r_a^p L_a).
  const double ra = norm_a / boundary, rb = norm_b / boundary;
  if (!(ra > 0 && ra < 1 && rb > 0 && rb < 1 && ra != rb && sf_a > 1 && sf_b > 1)) return false;
  const double la = -std::log1p(-ra), lb = -std::log1p(-rb);
  const double pp = std::log((sf_b - 1) * la / ((sf_a - 1) * lb)) / std::log(rb / ra);
  if (!(pp > 0)) return false;
  *p = pp;
  *q = (sf_a - 1) / (std::pow(ra, pp) * la);
  return true;
}

}  // namespace ibvs
