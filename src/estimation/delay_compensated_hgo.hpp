// observer.type high_gain_delay_compensated: the high-gain observer (3.8)–(3.11) run at the
// time of each measurement, and a predictor over the known delay.
//
// A measurement y taken at t_m reaches the loop at t_now ≥ t_m (exposure, read-out, transfer,
// processing). The thesis's observer (HighGainEstimator) uses it as if t_m = t_now: with a
// delay d its poles at −100 and −900 rad/s differentiate an output that is d old, and the
// virtual-plane features mixed with the present attitude; its estimate then lags and biases.
// Here:
//   1. the observer's state ξ̂ lives at the last measurement time t_lag. A new measurement at
//      t_m advances it from t_lag to t_m with the commands actually applied in between (the
//      inner-rate command history, piecewise constant) and the output interpolated linearly
//      between the two measurements (the observer's first-order hold), exactly as the thesis's
//      observer would have run had each image arrived at its own time;
//   2. the estimate at t_now is ξ̂ predicted open loop from t_m to t_now through the same model
//      (ObserverPredict: (3.5) with H = 0, Δ0 held over ≤ 3 ms steps, the ψ̇ coordinate change
//      at each command change) with the commands applied over (t_m, t_now]. It gives v̂(t_now) by
//      (3.11) and the predicted features ŝ1..ŝ3(t_now) — which the loop hands to the controller
//      in place of the stale measurement.
// Without delay (t_m = t_now) and without drops, step 1 is one Update per camera period and step
// 2 is the identity: the estimate equals the thesis observer's up to rounding.
//
// Gaps: after missing frames (drops) the output is still interpolated linearly from the last
// measurement to the new one — not predicted open loop and then held, as the thesis observer
// does after a missing frame: a held output over a whole period drives the fast observer's
// derivative states toward zero (measured: 0.23 m/s RMS at 20 % drops, against 4 mm/s with the
// interpolation). When no measurement has arrived for longer than
// gap_reset_s (counted from the arrival, so a constant latency does not shorten it), the
// estimate is frozen (stale()) and the next measurement re-initialises ξ̂ from it and the
// velocity hint, as in HighGainObserver. The prediction of step 2 is not limited: a stale estimate
// is reported stale.
#pragma once

#include <deque>

#include "estimation/high_gain_observer.hpp"
#include "estimation/velocity_estimator.hpp"

namespace ibvs {

class DelayCompensatedHgo final : public VelocityEstimator {
 public:
  explicit DelayCompensatedHgo(const HighGainObserverParams& params);
  const char* name() const override { return "high_gain_delay_compensated"; }
  void OnInnerSample(const ImuReading& imu, const OuterCommand& u_applied) override;
  void OnMeasurement(double dt_s, double t_meas_s, const Vec3& y_s123) override;
  FeatureVelocityEstimate Estimate(double t_now_s) override;
  bool stale() const override { return stale_; }
  void SetVelocityHint(const Vec3& v_V) override { v_hint_ = v_V; }
  long reinitialisations() const override { return reinitialisations_; }

  /// The observer at the last measurement time (tests).
  const HighGainObserver& lagged() const { return lagged_; }

 private:
  struct AppliedInput {
    double t_s;      ///< applied from this time on
    OuterCommand u;  ///< until the next entry's time
  };
  /// The command applied at time t (the last entry with t_s ≤ t + 1e-9; the first before it).
  const OuterCommand& InputAt(double t_s) const;
  /// Calls step(dt, u, t_end) over the constant-input pieces of [t0, t1].
  template <typename Step>
  void ForEachPiece(double t0, double t1, Step step) const;

  HighGainObserverParams params_;
  HighGainObserver lagged_;  ///< ξ̂ at t_lag_ (its own gap rule off: gaps are handled here)
  std::deque<AppliedInput> inputs_;
  double t_lag_ = kNaN;  ///< time of the last valid measurement (NaN: none yet)
  Vec3 y_lag_ = Vec3::Zero();
  bool arrived_ = false;     ///< a measurement was used since the last Estimate
  double t_arrival_ = kNaN;  ///< the Estimate time at which the last one arrived
  bool stale_ = false;
  Vec3 v_hint_ = Vec3::Zero();
  long reinitialisations_ = 0;
};

}  // namespace ibvs
