#include "disturbance/gust.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace ibvs {

namespace {
constexpr double kPi = 3.14159265358979323846;

void Require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("GustParams: " + what);
}
}  // namespace

ResolvedGust ResolveGust(const GustParams& p, double airspeed_mps) {
  Require(std::isfinite(p.amplitude_mps), "amplitude_mps must be finite");
  Require(p.direction_N.allFinite() && p.direction_N.norm() > 1e-12,
          "direction_N must be a finite non-zero vector");
  Require(std::isfinite(p.start_s), "start_s must be finite");
  Require(std::isfinite(p.hold_s) && p.hold_s >= 0.0, "hold_s must be >= 0");
  ResolvedGust g;
  g.amplitude_N = p.amplitude_mps * p.direction_N.normalized();
  g.start_s = p.start_s;
  g.hold_s = p.hold_s;
  // Rise time: d_m / V when a length is given, else half the duration.
  if (p.length_m > 0.0) {
    Require(std::isfinite(p.length_m), "length_m must be finite");
    Require(std::isfinite(airspeed_mps) && airspeed_mps > 0.0,
            "length_m needs a positive airspeed to become a duration");
    g.rise_s = p.length_m / airspeed_mps;
  } else {
    Require(p.length_m == 0.0, "length_m must be >= 0");
    Require(std::isfinite(p.duration_s) && p.duration_s > 0.0,
            "duration_s must be > 0 when length_m is 0");
    g.rise_s = 0.5 * p.duration_s;
  }
  return g;
}

double GustShape(const ResolvedGust& g, double t_s) {
  const double tau = t_s - g.start_s;
  if (tau <= 0.0) return 0.0;
  // Rise: (1 − cos(π τ / t_r)) / 2.
  if (tau < g.rise_s) return 0.5 * (1.0 - std::cos(kPi * tau / g.rise_s));
  // Hold at the peak.
  const double fall_start = g.rise_s + g.hold_s;
  if (tau <= fall_start) return 1.0;
  // Fall: mirror image of the rise, then zero.
  const double tf = tau - fall_start;
  if (tf >= g.rise_s) return 0.0;
  return 0.5 * (1.0 + std::cos(kPi * tf / g.rise_s));
}

}  // namespace ibvs
