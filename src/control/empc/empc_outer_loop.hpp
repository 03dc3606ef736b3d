// Explicit-MPC outer loop of thesis §3.6: the explicit law of the linear model (3.30) for
// position (ψ̇_d = 0), the proportional yaw law (3.31) ψ̇_d = K_ψ s4 (f = 0: hover thrust,
// level), and the switching rules between them (yaw_switch.hpp: §3.6's rules on a switching
// error e — §4.4.2's weighted six-state error, or by default its position part of the filtered
// state — with hysteresis on e and |s4|).
// States outside the explored partition use the controller's nearest-region law and are
// flagged (OuterLoopDiagnostics::outside_feasible_set). Without a measurement the loop holds
// the last command for lost_hold_s, then hovers (LostTargetPolicy).
#pragma once

#include <memory>

#include "control/empc/explicit_mpc.hpp"
#include "control/empc/yaw_switch.hpp"
#include "control/outer_loop.hpp"

namespace ibvs {

struct EmpcOuterLoopParams {
  double yaw_gain = 2.0;            ///< K_ψ of (3.31), 1/s (§3.8.4: 2; §4.4.2: 10)
  empc::YawSwitchParams switching;  ///< §3.6's switching rules
  double lost_hold_s = 0.5;
};

class EmpcOuterLoop final : public OuterLoopController {
 public:
  EmpcOuterLoop(std::shared_ptr<const empc::ExplicitController> law,
                const EmpcOuterLoopParams& params);
  const char* name() const override { return "empc"; }
  OuterCommand Compute(const OuterLoopInput& in) override;
  OuterLoopDiagnostics diagnostics() const override { return diag_; }

 private:
  std::shared_ptr<const empc::ExplicitController> law_;
  EmpcOuterLoopParams params_;
  empc::YawSwitchState switch_;
  OuterLoopDiagnostics diag_;
  LostTargetPolicy lost_;
};

}  // namespace ibvs
