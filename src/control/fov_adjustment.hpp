// Roll/pitch limit adjustment law of thesis §3.5, (3.27)–(3.29), with the averaging of §3.8.3.
//
//   norm = max_k ‖(u_k, n_k)‖∞, pixel offsets of the target points from the image centre
//   SF   = −q (norm/boundary)^p · ln((boundary − norm)/boundary) + 1                     (3.28)
//   φ_max,new = φ_max,initial / SF,  θ_max,new = θ_max,initial / SF                        (3.27)
// The boundary is a parameter in normalised image units (pixels / fx, common/camera_model.hpp)
// so that it means the same at any resolution with the same field of view; the thesis's
// 1400 px of the 2800-px image (fx = 2000 px) is 0.7, the border of the §3.8.1 camera.
// The thesis's (3.29) uses p = 10, q = 5 for boundary = 1400 px, derived from the design points
// SF(1000 px) = 1.2 and SF(1200 px) = 3 (those rounded values give 1.217 and 3.083; the exact
// solution is p ≈ 10.21, q ≈ 4.96 — see SolveFovShapeParameters and its test).
// §3.8.3: the SF applied is the mean of the current and the previous raw SF, to avoid jumps.
//
// Guards: SF → ∞ as norm → boundary; the raw SF is capped at max_scaling_factor, which is also
// returned for norm ≥ boundary (target at or beyond the border), so SF is always finite and
// ≥ 1. When no valid target points are available the previous raw SF is held (1 before any).
#pragma once

#include "common/signals.hpp"

namespace ibvs {

struct FovAdjustmentParams {
  double p = 10.0;        ///< shape exponent (width of the flat region), (3.29)
  double q = 5.0;         ///< growth gain, (3.29)
  double boundary = 0.7;  ///< norm at which SF → ∞, normalised (0.7: §3.8.1's border)
  double fx_px = 2000.0;  ///< focal length in pixels, λ / pixel width (§3.8.1: 2000)
  double max_scaling_factor = 20.0;    ///< cap on the raw SF (and its value for norm ≥ boundary)
  double roll_max_initial_rad = 0.3;   ///< φ_max,initial
  double pitch_max_initial_rad = 0.3;  ///< θ_max,initial
  Vec2 image_centre_px = Vec2(1399.5, 1399.5);  ///< (col, row) of the image centre, px
  bool average_with_previous = true;            ///< §3.8.3 mean of current and previous raw SF

  double boundary_px() const { return boundary * fx_px; }  ///< the boundary in pixels
};

/// Mutable state: the previous raw SF (for the averaging).
struct FovAdjustmentState {
  bool has_previous = false;
  double previous_raw_sf = 1.0;
};

struct FovAdjustmentOutput {
  double norm_px = 0.0;  ///< max ∞-norm of the point offsets, px (NaN if no valid points)
  double raw_sf = 1.0;   ///< (3.28), capped
  double sf = 1.0;       ///< the factor applied (averaged)
  double roll_max_rad = 0.0;
  double pitch_max_rad = 0.0;
};

/// (3.28) raw scaling factor for a given norm (px), capped at max_scaling_factor.
double ScalingFactor(const FovAdjustmentParams& prm, double norm_px);

/// norm of (3.28) from real-image pixel points (only the points marked measured are used if
/// any are; NaN when the points are not valid).
double FovNorm(const FovAdjustmentParams& prm, const TargetPointsPx& pts);

/// One update of the law: SF from the points, averaged, and the new limits (3.27).
FovAdjustmentOutput UpdateFovAdjustment(const FovAdjustmentParams& prm, FovAdjustmentState& st,
                                        const TargetPointsPx& pts);

/// Solve (3.28) for (p, q) from two design points (norm_a, sf_a), (norm_b, sf_b), both
/// 0 < norm < boundary and sf > 1 (any one length unit). Returns false if they admit no positive
/// solution.
bool SolveFovShapeParameters(double boundary, double norm_a, double sf_a, double norm_b,
                             double sf_b, double* p, double* q);

}  // namespace ibvs
