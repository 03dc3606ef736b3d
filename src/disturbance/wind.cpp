#include "disturbance/wind.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace ibvs {

namespace {
DrydenScales ScalesOf(const DrydenParams& p, double altitude_m) {
  return p.scale_source == DrydenParams::ScaleSource::kLowAltitude
             ? DrydenLowAltitudeScales(altitude_m, p.wind_speed_20ft_mps)
             : p.scales;
}
}  // namespace

WindField::WindField(const WindFieldParams& params, std::uint64_t seed)
    : params_(params), seed_(seed) {
  if (!(std::isfinite(params_.dt_s) && params_.dt_s > 0.0))
    throw std::invalid_argument("WindFieldParams: dt_s must be > 0");
  if (!(std::isfinite(params_.min_airspeed_mps) && params_.min_airspeed_mps > 0.0))
    throw std::invalid_argument("WindFieldParams: min_airspeed_mps must be > 0");
  if (!(std::isfinite(params_.reference_airspeed_mps) && params_.reference_airspeed_mps >= 0.0))
    throw std::invalid_argument("WindFieldParams: reference_airspeed_mps must be >= 0");

  // Mean wind = sum of the constant winds; it sets V_ref and the turbulence axes.
  for (std::size_t i = 0; i < params_.constant.size(); ++i) {
    if (!params_.constant[i].velocity_N_mps.allFinite())
      throw std::invalid_argument("constant[" + std::to_string(i) +
                                  "]: velocity_N_mps must be finite");
    mean_wind_N_ += params_.constant[i].velocity_N_mps;
  }
  reference_airspeed_mps_ = params_.reference_airspeed_mps > 0.0
                                ? params_.reference_airspeed_mps
                                : std::max(mean_wind_N_.norm(), params_.min_airspeed_mps);

  // Gusts: timing resolved with V_ref.
  for (std::size_t i = 0; i < params_.gusts.size(); ++i) {
    try {
      gusts_.push_back(ResolveGust(params_.gusts[i], reference_airspeed_mps_));
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("gusts[" + std::to_string(i) + "]: " + e.what());
    }
  }
  // Turbulence: one filter set per entry, each with its own seed stream.
  dryden_.reserve(params_.dryden.size());
  for (std::size_t j = 0; j < params_.dryden.size(); ++j) {
    const DrydenParams& d = params_.dryden[j];
    try {
      const double V = d.airspeed_mps > 0.0 ? d.airspeed_mps : reference_airspeed_mps_;
      const Vec3 axis = d.u_axis_N.squaredNorm() > 0.0 ? d.u_axis_N : mean_wind_N_;
      dryden_.emplace_back(ScalesOf(d, d.altitude_m), V, axis, params_.dt_s, MixSeed(seed_, j),
                           d.start_stationary);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("dryden[" + std::to_string(j) + "]: " + e.what());
    }
  }
  Evaluate();
}

void WindField::Reset() { Reset(seed_); }

void WindField::Reset(std::uint64_t seed) {
  seed_ = seed;
  step_ = 0;
  for (std::size_t j = 0; j < dryden_.size(); ++j) dryden_[j].Reset(MixSeed(seed_, j));
  Evaluate();
}

const Vec3& WindField::Step() {
  ++step_;
  for (auto& d : dryden_) d.Step();
  Evaluate();
  return current_N_;
}

const Vec3& WindField::VelocityN(double t_s) {
  const auto target = static_cast<std::int64_t>(std::llround(t_s / params_.dt_s));
  if (!std::isfinite(t_s) || target < step_)
    throw std::logic_error(
        "WindField::VelocityN: time must not go backwards (t = " + std::to_string(t_s) +
        " s, field at " + std::to_string(time_s()) + " s)");
  if (target == step_) return current_N_;
  // Advance the filters to one step short, then a final step that also evaluates the sum.
  for (; step_ < target - 1; ++step_)
    for (auto& d : dryden_) d.Step();
  return Step();
}

void WindField::SetFlightCondition(double altitude_m, double airspeed_mps) {
  for (std::size_t j = 0; j < dryden_.size(); ++j) {
    const double V = airspeed_mps > 0.0 ? std::max(airspeed_mps, params_.min_airspeed_mps)
                                        : dryden_[j].airspeed_mps();
    dryden_[j].SetFlightCondition(ScalesOf(params_.dryden[j], altitude_m), V);
  }
  Evaluate();
}

void WindField::Evaluate() {
  // Constant + gusts at t_k + turbulence state at step k.
  const double t = time_s();
  Vec3 w = mean_wind_N_;
  for (const auto& g : gusts_) w += GustVelocityN(g, t);
  for (const auto& d : dryden_) w += d.velocity_N();
  current_N_ = w;
}

}  // namespace ibvs
