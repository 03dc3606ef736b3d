// NMPC outer loop (thesis §3.4–3.5): x_k = (s1..s4, v̂) → NmpcSolver → u0 = (ψ̇_d, f_d), with the
// optional roll/pitch limit adjustment law (3.27)–(3.29) updating φmax, θmax every step, and
// with the visibility rows (NmpcParams::visibility, relax_to_measured) their margin lowered to
// the measured points' distance to the image border when that is smaller.
//
// Target lost (no valid measurement): the last command is held for at most lost_hold_s, then
// the loop commands hover (u = 0: T = m g, level, ψ̇ = 0) until measurements return; the
// solver is not called without a measurement, so no NaN reaches it. A failed solve applies the
// solver's documented fallback (shifted previous plan, else hover) and is flagged.
//
// Offset-free prediction (NmpcParams::disturbance): at every call, also while the target is
// lost, the IMU's reading and the thrust of the command applied over the last period update
// the disturbance estimate d̂ (control/disturbance_estimator.hpp) that the solves predict with.
#pragma once

#include <memory>

#include "control/disturbance_estimator.hpp"
#include "control/fov_adjustment.hpp"
#include "control/nmpc/nmpc_solver.hpp"
#include "control/outer_loop.hpp"

namespace ibvs {

struct NmpcOuterLoopParams {
  NmpcParams nmpc = NmpcParams::ThesisSimulation();
  bool fov_adjustment = false;  ///< (3.27)–(3.29) on the roll/pitch bounds
  FovAdjustmentParams fov;      ///< its initial limits replace nmpc.roll/pitch_max_rad
  double lost_hold_s = 0.5;     ///< hold the last command this long after losing the target
};

class NmpcOuterLoop final : public OuterLoopController {
 public:
  explicit NmpcOuterLoop(const NmpcOuterLoopParams& params);
  const char* name() const override { return "nmpc"; }
  OuterCommand Compute(const OuterLoopInput& in) override;
  OuterLoopDiagnostics diagnostics() const override { return diag_; }

 private:
  NmpcOuterLoopParams params_;
  std::unique_ptr<NmpcSolver> solver_;
  NmpcResult result_;
  FovAdjustmentState fov_state_;
  OuterLoopDiagnostics diag_;
  LostTargetPolicy lost_;
  DisturbanceEstimator disturbance_;
  double last_thrust_N_;  // of the command applied over the last period (hover at first)
};

}  // namespace ibvs
