// Unmodelled acceleration of the translational dynamics in V (issue 17): the thesis's model
// (3.2) v̇1 = ψ̇ v2 + f1, v̇2 = −ψ̇ v1 + f2, v̇3 = f3 has no term for what else accelerates the
// vehicle relative to the board — the board's own acceleration (a circle's centripetal, a
// deck's heave), drag, a steady wind. With v the relative velocity, write v̇ = f + c(v, ψ̇) + d
// (c the ψ̇ coupling above) and estimate d from the velocity estimate and the applied command:
//   d_raw,k = (v̂_k − v̂_{k−1})/Δt − f_{k−1} − c(v̂_{k−1}, ψ̇_{k−1}),
//   d̂_k = d̂_{k−1} + Δt/(τ + Δt) (d_raw,k − d̂_{k−1})        (first-order low-pass, τ)
// clamped to |d̂_i| ≤ d_max. Subtracting d̂ from the outer loop's f (ClosedLoop::Decide) gives
// the MPCs the dynamics their model assumes: the feed-forward of a disturbance estimate.
// Pure algorithm: no MuJoCo, YAML or logging.
#pragma once

#include "common/signals.hpp"

namespace ibvs {

struct AccelerationDisturbanceParams {
  bool enabled = false;
  double time_constant_s = 1.0;  ///< τ > 0 of the low-pass, s
  double max_mps2 = 1.0;         ///< d_max > 0: bound on each component, m/s²
  /// Also during the landing descent (the loop's choice): blind below the image's reach, v̂ is
  /// the optical-flow sensor's there
  bool during_landing = false;
};

class AccelerationDisturbanceEstimator {
 public:
  explicit AccelerationDisturbanceEstimator(const AccelerationDisturbanceParams& p);
  /// One step: v̂ now, and the command (ψ̇, f in V) applied since the previous step, dt later.
  /// The first call (or the first after Restart or a non-finite input) only stores v̂.
  void Update(double dt_s, const Vec3& v_hat_V, double psi_rate_radps, const Vec3& f_V);
  /// Forget the history (after a gap in the velocity estimate); the estimate is kept.
  void Restart() { have_prev_ = false; }
  const Vec3& estimate_mps2() const { return d_; }

 private:
  AccelerationDisturbanceParams p_;
  Vec3 d_ = Vec3::Zero(), v_prev_ = Vec3::Zero();
  bool have_prev_ = false;
};

}  // namespace ibvs
