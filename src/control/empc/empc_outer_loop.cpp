#include "control/empc/empc_outer_loop.hpp"

#include <cmath>

namespace ibvs {

EmpcOuterLoop::EmpcOuterLoop(std::shared_ptr<const empc::ExplicitController> law,
                             const EmpcOuterLoopParams& params)
    : law_(std::move(law)), params_(params), lost_(params.lost_hold_s) {}

double EmpcOuterLoop::PositionError(const empc::Vector6d& x) const {
  const empc::EmpcSettings& s = law_->settings();
  const empc::Vector6d e = x - s.x_ref;
  return e.dot(s.q_diag.cwiseProduct(e));
}

OuterCommand EmpcOuterLoop::Compute(const OuterLoopInput& in) {
  diag_ = {};
  OuterCommand u;
  if (lost_.Handle(in, &u, &diag_.mode)) return u;

  // Switching rules of §3.6 on the weighted position error and |s4|.
  empc::Vector6d x;
  x << in.features.s.s1, in.features.s.s2, in.features.s.s3, in.velocity.v_V;
  const double e_pos = PositionError(x);
  const double s4 = in.features.s.s4;
  const bool yaw_done = std::fabs(s4) < params_.yaw_tolerance_rad;
  if (yaw_done) yaw_regulated_ = true;
  if (std::fabs(s4) > params_.yaw_retrigger_rad) yaw_regulated_ = false;
  if (!yaw_mode_ && e_pos < params_.switch_to_yaw_below && !yaw_done && !yaw_regulated_) {
    yaw_mode_ = true;
  }
  if (yaw_mode_ && (e_pos > params_.switch_back_above || yaw_done)) yaw_mode_ = false;

  if (yaw_mode_) {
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
