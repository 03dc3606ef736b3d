#include "control/empc/yaw_switch.hpp"

#include <cmath>

namespace ibvs::empc {

double SwitchingError(YawSwitchRule rule, const Vector6d& x, const Vector6d& x_ref,
                      const Vector6d& q_diag) {
  const Vector6d e = x - x_ref;
  const int n = rule == YawSwitchRule::kPosition ? 3 : 6;  // (s1, s2, s3) or all six
  return e.head(n).dot(q_diag.head(n).cwiseProduct(e.head(n)));
}

bool UpdateYawSwitch(const YawSwitchParams& p, const Vector6d& x_ref, const Vector6d& q_diag,
                     double t_s, const Vector6d& x, double s4, YawSwitchState* st) {
  // The state filter: restarted at the first sample and after a gap longer than τ.
  const double tau = p.filter_time_constant_s;
  const double dt = t_s - st->last_t_s;
  if (tau <= 0 || !st->filter_started || dt > tau || dt < 0) {
    st->x_filtered = x;
  } else {
    st->x_filtered += (1.0 - std::exp(-dt / tau)) * (x - st->x_filtered);
  }
  st->filter_started = true;
  st->last_t_s = t_s;
  st->error = SwitchingError(p.rule, st->x_filtered, x_ref, q_diag);

  // The latches of §3.6 with the hysteresis on e and |s4|.
  const bool yaw_done = std::fabs(s4) < p.yaw_tolerance_rad;
  if (yaw_done) st->yaw_regulated = true;
  if (std::fabs(s4) > p.yaw_retrigger_rad) st->yaw_regulated = false;
  if (!st->yaw_mode && st->error < p.switch_to_yaw_below && !yaw_done && !st->yaw_regulated) {
    st->yaw_mode = true;
  }
  if (st->yaw_mode && (st->error > p.switch_back_above || yaw_done)) st->yaw_mode = false;
  return st->yaw_mode;
}

}  // namespace ibvs::empc
