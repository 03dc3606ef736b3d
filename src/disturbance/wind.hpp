// Wind field: the sum of constant wind, discrete 1-cosine gusts and Dryden turbulence, as the
// velocity of the air in N (north-east-down), m/s.
//
// Inputs: WindFieldParams (immutable) and a seed. Output: wind_N(t) on the physics grid
// t_k = k dt (k = 0, 1, …). Time only moves forward, in steps of dt:
//   - Step() advances by one dt and returns the wind at the new time;
//   - VelocityN(t) advances to the grid point nearest t (any number of steps, possibly zero)
//     and returns the wind there; a t that would need going backwards throws std::logic_error.
// The deterministic parts (constant, gusts) are evaluated at t_k exactly; the turbulence
// filters are discretised exactly for dt (dryden.hpp), so stepping at dt reproduces the
// continuous-time statistics at the sample instants. Dryden entry j draws from its own
// generator seeded with MixSeed(seed, j): the same seed gives the same sequence, and adding a
// gust or a constant wind does not change the turbulence sequence.
//
// Airspeed V (for Dryden's L/V and for gust length → duration, gust.hpp): V_ref =
// reference_airspeed_mps when > 0, else max(|mean wind|, min_airspeed_mps), where the mean wind
// is the sum of the constant winds. The floor (default 1 m/s) avoids L/V → ∞ for a calm,
// hovering case; below about 1 m/s Taylor's frozen-turbulence hypothesis, on which the
// time-domain Dryden model rests, is not meaningful anyway. The vehicle's own speed (≤ 0.5 m/s
// in the thesis scenarios) is neglected by default; SetFlightCondition() can update V (and the
// altitude) during a run.
//
// No allocation after construction.
#pragma once

#include <cstdint>
#include <vector>

#include "common/frames.hpp"
#include "disturbance/dryden.hpp"
#include "disturbance/gust.hpp"

namespace ibvs {

/// Steady wind: velocity of the air in N, m/s (e.g. (0, −2, 0) is 2 m/s blowing towards west).
struct ConstantWindParams {
  Vec3 velocity_N_mps = Vec3::Zero();
};

struct DrydenParams {
  enum class ScaleSource {
    kLowAltitude,  ///< L, σ from altitude_m and wind_speed_20ft_mps (MIL-HDBK-1797 low alt.)
    kDirect,       ///< L, σ given in `scales`
  };
  ScaleSource scale_source = ScaleSource::kLowAltitude;
  double altitude_m = 3.0;  ///< h above ground, m (thesis §3.8 flies at 3 m; clamped ≥ 10 ft)
  double wind_speed_20ft_mps = 15.0 * kKnotsToMps;  ///< W20, m/s (15 kt: "light")
  DrydenScales scales;                              ///< used when scale_source == kDirect
  double airspeed_mps = 0.0;                        ///< V, m/s; 0 = the field's V_ref
  /// Mean-wind direction in N defining the u axis; zero = that of the field's mean wind
  /// (n1 when calm).
  Vec3 u_axis_N = Vec3::Zero();
  bool start_stationary = true;  ///< draw x_0 from the stationary distribution (else x_0 = 0)
};

/// The wind is the sum of every entry of the three lists (all empty = calm air).
struct WindFieldParams {
  double dt_s = 0.001;                  ///< step of the field = physics step, s
  double reference_airspeed_mps = 0.0;  ///< V_ref, m/s; 0 = max(|mean wind|, min_airspeed_mps)
  double min_airspeed_mps = 1.0;        ///< floor on V for the automatic V_ref, m/s
  std::vector<ConstantWindParams> constant;
  std::vector<GustParams> gusts;
  std::vector<DrydenParams> dryden;
};

class WindField {
 public:
  /// Validates and resolves every entry; throws std::invalid_argument naming it (e.g.
  /// "gusts[1]: ...").
  WindField(const WindFieldParams& params, std::uint64_t seed);

  /// Back to t = 0 (same seed, or a new one): the sequence restarts identically.
  void Reset();
  void Reset(std::uint64_t seed);

  /// Advances by dt; returns the wind at the new time, m/s in N.
  const Vec3& Step();
  /// Advances to the grid point nearest t_s (≥ the current time) and returns the wind there.
  const Vec3& VelocityN(double t_s);
  /// Wind at the current grid time, m/s in N.
  const Vec3& current_N() const { return current_N_; }

  double time_s() const { return static_cast<double>(step_) * params_.dt_s; }
  std::int64_t step_index() const { return step_; }
  const WindFieldParams& params() const { return params_; }
  /// Sum of the constant winds, m/s in N.
  const Vec3& mean_wind_N() const { return mean_wind_N_; }
  double reference_airspeed_mps() const { return reference_airspeed_mps_; }
  const std::vector<ResolvedGust>& gusts() const { return gusts_; }
  const std::vector<DrydenTurbulence>& dryden() const { return dryden_; }

  /// Updates the Dryden entries: low-altitude scales for the new altitude, and the airspeed
  /// (airspeed_mps ≤ 0 keeps each component's V; otherwise max(airspeed_mps, min_airspeed_mps)).
  /// Gust timings are fixed at construction. Filter states are kept.
  void SetFlightCondition(double altitude_m, double airspeed_mps);

 private:
  void Evaluate();

  WindFieldParams params_;
  std::uint64_t seed_;
  std::int64_t step_ = 0;
  Vec3 mean_wind_N_ = Vec3::Zero();
  double reference_airspeed_mps_ = 1.0;
  std::vector<ResolvedGust> gusts_;
  std::vector<DrydenTurbulence> dryden_;
  Vec3 current_N_ = Vec3::Zero();
};

}  // namespace ibvs
