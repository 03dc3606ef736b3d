#include "control/supervisor.hpp"

#include <cmath>
#include <stdexcept>

#include "control/input_transform.hpp"

namespace ibvs {

Supervisor::Supervisor(const SupervisorParams& params, std::unique_ptr<OuterLoopController> servo)
    : params_(params), servo_(std::move(servo)), lost_(params.lost_target) {
  if (!servo_) throw std::invalid_argument("Supervisor: no servoing law");
}

OuterCommand Supervisor::Compute(const OuterLoopInput& in) {
  if (params_.square_wave_study) {  // the inner-loop study: no servoing
    diag_ = {};
    diag_.mode = "attitude_square_wave";
    return {};
  }
  if (phase_ == Phase::kServoing) {
    const bool recover = params_.lost_target.policy == LostTargetPolicyKind::kRecover;
    if (recover && lost_.Engaged(in)) {
      const OuterCommand u = lost_.Compute(in);
      diag_ = {};
      diag_.mode = ToString(lost_.phase());
      return u;
    }
    const OuterCommand u = servo_->Compute(in);
    if (recover) lost_.OnServo(u);
    diag_ = servo_->diagnostics();
    // §4.4.1 termination: the weighted error of (3.19) below the threshold → land.
    if (params_.termination_weighted_error > 0 && in.features.valid &&
        WeightedStateError(in.features.s, in.velocity.v_V, params_.q_diag, params_.x_ref) <
            params_.termination_weighted_error) {
      phase_ = Phase::kLanding;
      terminated_at_s_ = in.t_s;
    }
    return u;
  }
  // Landing: the descent law until touchdown.
  // The target's offset for the centring term: measured, else dead-reckoned (landing.hpp)
  if (in.features.valid) {
    landing_offset_V_ = params_.z_star_m * Vec2(in.features.s.s1, in.features.s.s2);
    have_landing_offset_ = true;
  } else if (have_landing_offset_) {
    landing_offset_V_ -= params_.outer_period_s * in.velocity.v_V.head<2>();
  }
  const OuterCommand u = LandingCommand(params_.landing, in.velocity.v_V,
                                        have_landing_offset_ ? &landing_offset_V_ : nullptr);
  if (in.height_above_ground_m < params_.landing.touchdown_height_m) phase_ = Phase::kLanded;
  diag_ = {};
  diag_.mode = phase_ == Phase::kLanded ? "landed" : "landing";
  return u;
}

AttitudeSetpoint Supervisor::Setpoint(const OuterCommand& active, double yaw_m_rad,
                                      double t_s) const {
  if (phase_ == Phase::kLanded) return AttitudeSetpoint{};  // motors off after touchdown
  if (params_.square_wave_study) {
    AttitudeSetpoint sp = SquareWaveSetpoint(params_.square_wave, t_s);
    sp.thrust_N = params_.mass_kg * params_.gravity_mps2 /
                  (std::cos(sp.euler_d.roll_rad) * std::cos(sp.euler_d.pitch_rad));
    return sp;
  }
  return SetpointFromOuterCommand(active, params_.mass_kg, params_.gravity_mps2, yaw_m_rad,
                                  params_.outer_period_s);
}

}  // namespace ibvs
