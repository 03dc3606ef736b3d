// Explicit-MPC outer loop of thesis §3.6: the explicit law of the linear model (3.30) for
// position (ψ̇_d = 0), the proportional yaw law (3.31) ψ̇_d = K_ψ s4 (f = 0: hover thrust,
// level), and the switching rules:
//   position → yaw   when the position has converged — (x − x_ref)ᵀQ(x − x_ref) over the six
//                    EMPC states below switch_to_yaw_below — and yaw has not been regulated
//                    yet: |s4| ≥ yaw_tolerance_rad at first, |s4| > yaw_retrigger_rad once it
//                    has been (hysteresis, so that a regulated yaw does not chatter);
//   yaw → position   when that error exceeds switch_back_above during yaw regulation (e.g. a
//                    gust), or when |s4| < yaw_tolerance_rad (yaw regulated).
// States outside the explored partition use the controller's nearest-region law and are
// flagged (OuterLoopDiagnostics::outside_feasible_set). Without a measurement the loop holds
// the last command for lost_hold_s, then hovers (LostTargetPolicy).
#pragma once

#include <memory>

#include "control/empc/explicit_mpc.hpp"
#include "control/outer_loop.hpp"

namespace ibvs {

struct EmpcOuterLoopParams {
  double yaw_gain = 2.0;             ///< K_ψ of (3.31), 1/s (§3.8.4: 2; §4.4.2: 10)
  double switch_to_yaw_below = 0.1;  ///< weighted position error that counts as converged
  double switch_back_above = 1.0;    ///< weighted position error that interrupts yaw control
  double yaw_tolerance_rad = 0.01;   ///< |s4| below which yaw counts as regulated
  double yaw_retrigger_rad = 0.03;   ///< |s4| above which a regulated yaw is regulated again
  double lost_hold_s = 0.5;
};

class EmpcOuterLoop final : public OuterLoopController {
 public:
  EmpcOuterLoop(std::shared_ptr<const empc::ExplicitController> law,
                const EmpcOuterLoopParams& params);
  const char* name() const override { return "empc"; }
  OuterCommand Compute(const OuterLoopInput& in) override;
  OuterLoopDiagnostics diagnostics() const override { return diag_; }

  /// (x − x_ref)ᵀ Q (x − x_ref) over (s1, s2, s3, v1, v2, v3) with the law's Q and x_ref.
  double PositionError(const empc::Vector6d& x) const;

 private:
  std::shared_ptr<const empc::ExplicitController> law_;
  EmpcOuterLoopParams params_;
  bool yaw_mode_ = false;
  bool yaw_regulated_ = false;  ///< yaw reached the tolerance since it last exceeded retrigger
  OuterLoopDiagnostics diag_;
  LostTargetPolicy lost_;
};

}  // namespace ibvs
