// Discrete "1-cosine" gust of MIL-F-8785C §3.7.3 / MIL-HDBK-1797 §A.3.7 ("discrete gust").
//
// The standard shape, with x the distance travelled into the gust and d_m the gust length
// (the distance over which the gust builds up to its peak v_m):
//   v(x) = 0                                for x < 0
//   v(x) = (v_m / 2) (1 − cos(π x / d_m))   for 0 ≤ x ≤ d_m
// The standard then holds v_m (a ramp to a step). Here the gust also dies away with the
// mirror image of its rise, after an optional hold, so a gust is a finite pulse:
//   rise over d_m, hold for hold_s at v_m, fall over d_m back to 0 (and 0 afterwards).
// With hold_s = 0 this is the full 1-cosine pulse v(τ) = (v_m/2)(1 − cos(2π τ / T)),
// τ = t − t_start ∈ [0, T]: peak v_m at T/2, half amplitude at T/4 and 3T/4.
//
// Length versus duration (Taylor's frozen-field hypothesis): a vehicle moving at airspeed V
// through a spatial gust of length d_m meets its rise in d_m / V seconds, so
//   T = duration_s = 2 d_m / V   (rise + fall, hold excluded).
// For a hovering vehicle the "airspeed" is the mean wind speed that carries the gust past it
// (floored, see WindFieldParams::min_airspeed_mps). Give either length_m or duration_s.
#pragma once

#include "common/frames.hpp"

namespace ibvs {

struct GustParams {
  double amplitude_mps = 1.0;        ///< v_m, peak air speed of the gust along direction_N, m/s
  Vec3 direction_N = Vec3::UnitX();  ///< direction of the air motion in N (normalised on use)
  double start_s = 0.0;              ///< time at which the gust starts to rise, s
  double length_m = 0.0;             ///< d_m, rise length, m (> 0 to use; else duration_s)
  double duration_s = 2.0;           ///< T = rise + fall time, s (used when length_m == 0)
  double hold_s = 0.0;               ///< time spent at the peak between rise and fall, s
};

/// A gust with its timing resolved (length converted to time with the airspeed).
struct ResolvedGust {
  Vec3 amplitude_N = Vec3::UnitX();  ///< v_m times the unit direction, m/s
  double start_s = 0.0;
  double rise_s = 1.0;  ///< T/2 = d_m / V
  double hold_s = 0.0;
  double end_s() const { return start_s + 2.0 * rise_s + hold_s; }
};

/// Validates and resolves a gust. length_m > 0 takes precedence over duration_s and is turned
/// into time with airspeed_mps (T = 2 d_m / V; airspeed unused otherwise). Throws
/// std::invalid_argument on non-finite or out-of-range values.
ResolvedGust ResolveGust(const GustParams& p, double airspeed_mps);

/// Scalar shape in [0, 1] at time t (1 at the peak).
double GustShape(const ResolvedGust& g, double t_s);

/// Air velocity of the gust in N at time t, m/s.
inline Vec3 GustVelocityN(const ResolvedGust& g, double t_s) {
  return GustShape(g, t_s) * g.amplitude_N;
}

}  // namespace ibvs
