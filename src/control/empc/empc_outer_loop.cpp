#include "control/empc/empc_outer_loop.hpp"

namespace ibvs {

EmpcOuterLoop::EmpcOuterLoop(std::shared_ptr<const empc::ExplicitController> law,
                             const EmpcOuterLoopParams& params)
    : law_(std::move(law)), params_(params), lost_(params.lost_hold_s) {}

OuterCommand EmpcOuterLoop::Compute(const OuterLoopInput& in) {
  diag_ = {};
  OuterCommand u;
  if (lost_.Handle(in, &u, &diag_.mode)) return u;

  // Switching rules of §3.6 (yaw_switch.hpp).
  empc::Vector6d x;
  x << in.features.s.s1, in.features.s.s2, in.features.s.s3, in.velocity.v_V;
  const double s4 = in.features.s.s4;
  const empc::EmpcSettings& s = law_->settings();
  if (empc::UpdateYawSwitch(params_.switching, s.x_ref, s.q_diag, in.t_s, x, s4, &switch_)) {
    // (3.31): ψ̇_d = K_ψ s4, so that ṡ4 = −K_ψ s4 (3.32); no translational command.
    u.psi_rate_d = params_.yaw_gain * s4;
    diag_.mode = "yaw";
  } else {
    const empc::EmpcEval ev = law_->Evaluate(x);
    u.f_V = ev.u0;
    diag_.mode = "empc";
    diag_.outside_feasible_set = ev.status != empc::EmpcEval::kInside;
  }
  lost_.Remember(u);
  return u;
}

}  // namespace ibvs
