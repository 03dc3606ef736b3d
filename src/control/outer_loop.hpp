// Outer-loop controller interface (src/README.md): image moments and the velocity estimate in,
// u* = (ψ̇_d, f1d, f2d, f3d) out. NMPC (3.18)–(3.26) and EMPC (3.30)–(3.31) implement it.
#pragma once

#include "common/signals.hpp"

namespace ibvs {

struct OuterLoopInput {
  double t_s = 0.0;
  /// Latest measurement (valid == false when the target is lost); features.t_s is its
  /// measurement time, so its age is t_s − features.t_s. With a delay-aware estimator
  /// (observer.type) s is predicted to t_s (features.predicted).
  FeatureMeasurement features;
  VelocityEstimate velocity;  ///< observer output, V frame
  ImuReading imu;
  TargetPointsPx points;  ///< real-image points (used by the FOV adjustment law)
  /// COG height above the ground, m (touchdown sensing of the landing phase, the lost-target
  /// search ceiling; an ideal altimeter: the truth); NaN when unknown.
  double height_above_ground_m = kNaN;
  /// Onboard velocity sensor (optical flow / odometry), V frame; valid == false when absent.
  VelocityMeasurement velocity_sensor;
};

/// A measurement the servoing laws can use: valid, finite features and a finite estimate.
inline bool MeasurementUsable(const OuterLoopInput& in) {
  return in.features.valid && in.features.s.finite() && in.velocity.v_V.allFinite();
}

/// What the last Compute did (logged per step; counted in metrics.json).
struct OuterLoopDiagnostics {
  const char* mode = "hover";         ///< active law: nmpc, empc, yaw, hold (target lost), hover
  bool outside_feasible_set = false;  ///< EMPC: state outside the explored partition
  bool solver_failed = false;         ///< the optimiser did not converge (a fallback was applied)
  int iterations = 0;                 ///< optimiser iterations
  double roll_max_rad = kNaN;         ///< roll/pitch bounds in force (3.25), (3.27)
  double pitch_max_rad = kNaN;
  double scaling_factor = kNaN;  ///< SF of the adjustment law (3.28), when enabled
};

class OuterLoopController {
 public:
  virtual ~OuterLoopController() = default;
  virtual const char* name() const = 0;
  /// Never throws and never returns non-finite values.
  virtual OuterCommand Compute(const OuterLoopInput& in) = 0;
  virtual OuterLoopDiagnostics diagnostics() const { return {}; }
};

/// Safe behaviour without a measurement, shared by the MPC loops: hold the last command for at
/// most hold_s after the last valid measurement, then hover (u = 0: T = m g, level, ψ̇ = 0).
class LostTargetPolicy {
 public:
  explicit LostTargetPolicy(double hold_s) : hold_s_(hold_s) {}
  /// True (and the command to apply in *u, the mode in *mode) when `in` has no usable
  /// measurement; false otherwise (the caller computes the command and calls Remember).
  bool Handle(const OuterLoopInput& in, OuterCommand* u, const char** mode) {
    if (MeasurementUsable(in)) {
      last_valid_t_s_ = in.t_s;
      return false;
    }
    const bool hold = in.t_s - last_valid_t_s_ <= hold_s_;
    *mode = hold ? "hold" : "hover";
    if (!hold) last_ = OuterCommand{};
    *u = last_;
    return true;
  }
  void Remember(const OuterCommand& u) { last_ = u; }

 private:
  double hold_s_;
  double last_valid_t_s_ = -1e300;
  OuterCommand last_;
};

/// Hover hold (controller.type: hover): f = 0, ψ̇ = 0, i.e. by (3.23) T_d = m g and level
/// attitude, whatever the measurement.
class HoverHold final : public OuterLoopController {
 public:
  const char* name() const override { return "hover"; }
  OuterCommand Compute(const OuterLoopInput&) override { return {}; }
};

}  // namespace ibvs
