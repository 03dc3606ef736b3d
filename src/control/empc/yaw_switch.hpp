// Switching between the explicit position law (3.30) and the yaw law (3.31) of thesis §3.6.
//
// §3.6's rules:
//   position → yaw   "when the position regulation has been achieved and the yaw regulation
//                    had not been achieved yet";
//   yaw → position   "if the position error exceeds a pre-specified upper bound during yaw
//                    regulation or the yaw regulation has been achieved".
// §4.4.2 makes "achieved" concrete: the weighted state error (x − x_ref)ᵀQ(x − x_ref) over the
// six EMPC states x = (s1, s2, s3, v1, v2, v3) below 0.1 (with Q = diag(100, 100, 100, 10, 10,
// 10) of §3.8.4). That is rule `weighted_state`. In turbulence it may fire late or never: its
// velocity part 10‖v‖² alone exceeds 0.1 whenever ‖v‖ > 0.1 m/s (in the robustness study,
// Dryden W20 = 7.7 m/s, 27 of the first 502 starts were still yawed more than 0.1 rad at 25 s).
// Its position part does too when the law holds the vehicle more than 3 cm off the goal (the
// EMPC has no integral action: 5–12 cm in that turbulence); the disturbance feed-forward
// (controller.disturbance_feedforward) removes that offset, a switching rule cannot.
//
// Rule `position` (the default) measures the position only: the same Q restricted to
// (s1, s2, s3),
//   e = Σ_{i=1..3} q_i (x̄_i − x_ref,i)²,
// and either rule evaluates its error on x̄, x low-pass filtered with time constant τ
// (filter_time_constant_s; 0, the default and the thesis: x̄ = x),
//   x̄_k = x̄_{k−1} + (1 − exp(−Δt/τ)) (x_k − x̄_{k−1}),
// restarted (x̄ = x) at the first sample and after a gap longer than τ. Without wind the
// velocity part of §4.4.2's error is small next to the position part near convergence (the
// law converges with ‖v‖ ≈ ‖s − s_ref‖ Z*/τ_c, τ_c ≈ 1–2 s): unfiltered, both rules switch
// within 0.06 s of each other in the thesis scenario (§3.8.4, thesis/empc.yaml at 700 px: 5.73
// and 5.79 s). A filter (τ = 1 s) averages the turbulence out of e but delays the switch (there
// to 7.8 s; in wind/empc_dryden_strong.yaml by 0.5 s, enough to miss the 3-s settle window), so
// it is off by default.
//
// Both rules then use the same hysteresis on e and on |s4|:
//   position → yaw   e < switch_to_yaw_below and yaw not regulated: |s4| ≥ yaw_tolerance_rad
//                    and, once regulated, not until |s4| > yaw_retrigger_rad again;
//   yaw → position   e > switch_back_above (e.g. a gust) or |s4| < yaw_tolerance_rad.
#pragma once

#include "control/empc/explicit_mpc.hpp"

namespace ibvs::empc {

enum class YawSwitchRule {
  kWeightedState,  ///< §3.6 / §4.4.2: (x − x_ref)ᵀQ(x − x_ref) over the six states
  kPosition,       ///< the s1..s3 part of it, of the low-pass-filtered state
};

struct YawSwitchParams {
  YawSwitchRule rule = YawSwitchRule::kPosition;
  double filter_time_constant_s = 0.0;  ///< τ of the state filter, s (0: none, the thesis)
  double switch_to_yaw_below = 0.1;     ///< e that counts as converged (§4.4.2: 0.1)
  double switch_back_above = 1.0;       ///< e that interrupts the yaw regulation
  double yaw_tolerance_rad = 0.01;      ///< |s4| below which yaw counts as regulated
  double yaw_retrigger_rad = 0.03;      ///< |s4| above which a regulated yaw is regulated again
};

/// The switching state: the filter and the two latches.
struct YawSwitchState {
  bool yaw_mode = false;
  bool yaw_regulated = false;  ///< reached the tolerance since it last exceeded retrigger
  bool filter_started = false;
  double last_t_s = 0.0;
  Vector6d x_filtered = Vector6d::Zero();
  double error = 0.0;  ///< e of the last update
};

/// e of `rule` for the (filtered) state x with the law's Q (q_diag) and x_ref.
double SwitchingError(YawSwitchRule rule, const Vector6d& x, const Vector6d& x_ref,
                      const Vector6d& q_diag);

/// One outer step at time t_s with the measured state x and s4: updates the filter, e and the
/// latches; returns true when the yaw law (3.31) commands, false for the position law (3.30).
bool UpdateYawSwitch(const YawSwitchParams& p, const Vector6d& x_ref, const Vector6d& q_diag,
                     double t_s, const Vector6d& x, double s4, YawSwitchState* st);

}  // namespace ibvs::empc
