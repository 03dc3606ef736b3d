#include "estimation/delay_compensated_hgo.hpp"

#include <algorithm>

namespace ibvs {
namespace {

constexpr double kTimeTol_s = 1e-9;  ///< times closer than this are the same instant

HighGainObserverParams WithoutGapRule(HighGainObserverParams p) {
  p.gap_reset_s = 0.0;
  return p;
}

}  // namespace

DelayCompensatedHgo::DelayCompensatedHgo(const HighGainObserverParams& params)
    : params_(params), lagged_(WithoutGapRule(params)) {}

void DelayCompensatedHgo::OnInnerSample(const ImuReading& imu, const OuterCommand& u) {
  inputs_.push_back({imu.t_s, u});
  // Keep what a measurement newer than t_lag_ can need: from the input in effect at t_lag_ on
  // (before the first measurement: the last second).
  const double t_keep = std::isnan(t_lag_) ? imu.t_s - 1.0 : t_lag_;
  while (inputs_.size() > 1 && inputs_[1].t_s <= t_keep + kTimeTol_s) inputs_.pop_front();
}

const OuterCommand& DelayCompensatedHgo::InputAt(double t_s) const {
  static const OuterCommand kNone{};
  if (inputs_.empty()) return kNone;
  size_t i = 0;
  while (i + 1 < inputs_.size() && inputs_[i + 1].t_s <= t_s + kTimeTol_s) ++i;
  return inputs_[i].u;
}

template <typename Step>
void DelayCompensatedHgo::ForEachPiece(double t0, double t1, Step step) const {
  static const OuterCommand kNone{};
  size_t i = 0;
  while (i + 1 < inputs_.size() && inputs_[i + 1].t_s <= t0 + kTimeTol_s) ++i;
  double t = t0;
  while (t1 - t > kTimeTol_s) {
    double t_end = t1;
    if (i + 1 < inputs_.size() && inputs_[i + 1].t_s < t1 - kTimeTol_s) t_end = inputs_[i + 1].t_s;
    step(t_end - t, inputs_.empty() ? kNone : inputs_[i].u, t_end);
    t = t_end;
    if (i + 1 < inputs_.size() && inputs_[i + 1].t_s <= t + kTimeTol_s) ++i;
  }
}

void DelayCompensatedHgo::OnMeasurement(double dt_s, double t_m, const Vec3& y) {
  if (!y.allFinite()) return;
  const double z = params_.z_star_m;
  if (std::isnan(t_lag_)) {  // first measurement: the observer's own initialisation
    lagged_.Update(dt_s, y, InputAt(t_m));
  } else if (t_m <= t_lag_ + kTimeTol_s) {
    return;             // not newer than the last one used
  } else if (stale_) {  // after a long gap: a fresh start from y and the hint
    const double w = InputAt(t_m).psi_rate_d;
    lagged_.Reset(ObserverXiFromState(y, v_hint_, w, z), w);
    ++reinitialisations_;
    stale_ = false;
  } else {  // the output interpolated linearly from the last measurement (first-order hold)
    const double t0 = t_lag_, span = t_m - t_lag_;
    const Vec3 y0 = y_lag_;
    ForEachPiece(t0, t_m, [&](double h, const OuterCommand& u, double t_end) {
      lagged_.Update(h, y0 + (y - y0) * ((t_end - t0) / span), u);
    });
  }
  t_lag_ = t_m;
  y_lag_ = y;
  arrived_ = true;
}

FeatureVelocityEstimate DelayCompensatedHgo::Estimate(double t_now) {
  FeatureVelocityEstimate e;
  if (std::isnan(t_lag_)) return e;  // nothing measured yet: v̂ = 0 as the thesis observer
  // The gap is counted from the arrival of the last measurement, not from its time: with a
  // constant latency, the same number of missing frames makes it stale as without.
  if (arrived_) t_arrival_ = t_now;
  arrived_ = false;
  stale_ =
      stale_ || (params_.gap_reset_s > 0 && t_now - t_arrival_ > params_.gap_reset_s + kTimeTol_s);
  e.measurement_t_s = t_lag_;
  const double z = params_.z_star_m;
  if (stale_) {  // frozen at the last measurement time
    e.v_V = lagged_.estimate().v_V;
    return e;
  }
  Vec6 xi = lagged_.xi();
  double w = lagged_.psi_rate();
  ForEachPiece(t_lag_, t_now, [&](double h, const OuterCommand& u, double) {
    xi = ObserverPredict(xi, &w, h, u, z);
  });
  e.v_V = ObserverVelocityFromXi(xi, w, z);
  e.s123 = Vec3(xi[0], xi[2], xi[4]);
  return e;
}

}  // namespace ibvs
