// Estimate of a constant acceleration disturbance for offset-free prediction (not in the
// thesis): the NMPC's model (3.3) has v̇ = f (+ the ψ̇ terms), so a steady force it does not
// model — the drag of a mean wind, a thrust or mass error — leaves the loop at rest off the
// goal, where the state error's feedback balances the force (≈ 16 mm per m/s of mean wind in
// robustness_nmpc_visibility_level.yaml; README "Offset-free NMPC"). With the estimate d̂ in
// the prediction, v̇ = f + d̂, the rest state is the goal itself.
//
// The accelerometer measures the specific force f_B = R_NBᵀ (a_N − g n3) (sensing/imu.hpp); the
// commanded thrust T_d accounts for −T_d/m b3 of it, so the rest,
//   d_B = f_B + (T_d/m) b3,   d_V = R_VB d_B,   R_VB = Ry(θ) Rx(φ) (2.3), measured θ, φ,
// is the acceleration the model lacks, in V (the model's f is g e3 − R_VB e3 T/m, (3.1)). It is
// low-passed, d̂ ← d̂ + Δt/(τ + Δt) (d_V − d̂), and bounded by ‖d̂‖ ≤ d_max. Knows nothing of the
// controller that uses it.
#pragma once

#include "common/signals.hpp"

namespace ibvs {

struct DisturbanceEstimatorParams {
  double time_constant_s = 1.0;  ///< τ of the low-pass, s (> 0)
  double max_mps2 = 2.0;         ///< d_max, bound on ‖d̂‖, m/s² (> 0)
  double mass_kg = 1.2;          ///< m
};

class DisturbanceEstimator {
 public:
  explicit DisturbanceEstimator(const DisturbanceEstimatorParams& params);
  /// One sample: the IMU's reading and the thrust T_d (N) commanded over the period that ended
  /// at it. The first sample only starts the clock, and so does one more than τ after the
  /// previous (the caller was not running: T_d may not be what was applied); a non-finite sample
  /// is skipped.
  void Update(const ImuReading& imu, double thrust_cmd_N);
  /// d̂, m/s² in V (zero until the second sample).
  const Vec3& estimate_V() const { return d_V_; }

 private:
  DisturbanceEstimatorParams params_;
  Vec3 d_V_ = Vec3::Zero();
  double t_prev_s_ = kNaN;
};

}  // namespace ibvs
