// Supervision of the outer loop: what runs above the servoing law, and the one place where the
// mission's phases live (the place the failure-outcome and recovery logic extends).
//
// Phases:
//   servoing  the servoing law (NMPC, EMPC + yaw law, hover) computes u; with a §4.4.1
//             termination rule, servoing ends when the weighted error (x − x_ref)ᵀQ(x − x_ref)
//             of (3.19) over a valid measurement falls below termination_weighted_error;
//   landing   the landing law (landing.hpp): level descent with velocity damping, until the
//             COG is less than touchdown_height_m above the ground;
//   landed    motors off (T = 0).
// The §3.8.5 inner-loop study replaces all of this with its square-wave attitude reference
// (no servoing; thrust m g / (cos φ_d cos θ_d), which holds the altitude).
// Without a measurement (target lost), while servoing: with lost_target.policy recover the
// lost-target law (lost_target.hpp: hold, brake, search_climb, search_hold) runs instead of the
// servoing law until a measurement returns; with policy thesis the servoing laws themselves hold
// the last command, then hover (LostTargetPolicy, outer_loop.hpp).
//
// The set-point (3.23)–(3.24) of the command in effect is also decided here (Setpoint), because
// the phase decides it: motors off once landed, the square wave in the study.
#pragma once

#include <memory>

#include "control/attitude_reference.hpp"
#include "control/landing.hpp"
#include "control/lost_target.hpp"
#include "control/outer_loop.hpp"

namespace ibvs {

struct SupervisorParams {
  /// §4.4.1 termination: weighted error of (3.19) below which servoing ends (0 = never).
  double termination_weighted_error = 0.0;
  Eigen::Matrix<double, 7, 1> q_diag = Eigen::Matrix<double, 7, 1>::Ones();  ///< Q of (3.19)
  Eigen::Matrix<double, 7, 1> x_ref =
      (Eigen::Matrix<double, 7, 1>() << 0, 0, 1, 0, 0, 0, 0).finished();  ///< x_ref of (3.19)
  LandingParams landing;
  LostTargetParams lost_target;
  bool square_wave_study = false;  ///< §3.8.5: square-wave η_d instead of servoing
  SquareWaveReferenceParams square_wave;
  double z_star_m = 1.0;         ///< Z* of (2.30) (the landing's centring term)
  double mass_kg = 1.2;          ///< m of (3.23)
  double gravity_mps2 = 9.8;     ///< g of (3.23)
  double outer_period_s = 0.03;  ///< Ts of (3.24)
};

class Supervisor final : public OuterLoopController {
 public:
  enum class Phase { kServoing, kLanding, kLanded };

  /// `servo` is the servoing law (not null).
  Supervisor(const SupervisorParams& params, std::unique_ptr<OuterLoopController> servo);
  const char* name() const override { return "supervisor"; }
  /// The command of the current phase; needs in.height_above_ground_m once landing or when the
  /// target is lost (and in.velocity_sensor then, with policy recover).
  OuterCommand Compute(const OuterLoopInput& in) override;
  OuterLoopDiagnostics diagnostics() const override { return diag_; }

  /// Set-point for the inner loop from the command in effect: (3.23)–(3.24) with the measured
  /// yaw ψ_m, zero thrust once landed, the square wave at time t_s in the study.
  AttitudeSetpoint Setpoint(const OuterCommand& active, double yaw_m_rad, double t_s) const;

  Phase phase() const { return phase_; }
  /// Time the termination rule fired, s (negative: never).
  double terminated_at_s() const { return terminated_at_s_; }
  bool landed() const { return phase_ == Phase::kLanded; }
  const OuterLoopController& servo() const { return *servo_; }

 private:
  SupervisorParams params_;
  std::unique_ptr<OuterLoopController> servo_;
  Phase phase_ = Phase::kServoing;
  double terminated_at_s_ = -1.0;
  Vec2 landing_offset_V_ = Vec2::Zero();  // target offset from the vehicle in V (landing)
  bool have_landing_offset_ = false;
  LostTargetLaw lost_;
  OuterLoopDiagnostics diag_;
};

}  // namespace ibvs
