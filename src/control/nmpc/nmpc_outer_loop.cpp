#include "control/nmpc/nmpc_outer_loop.hpp"

#include <algorithm>
#include <limits>

#include "common/camera_model.hpp"
#include "control/input_transform.hpp"

namespace ibvs {

namespace {

DisturbanceEstimatorParams EstimatorParamsOf(const NmpcParams& p) {
  DisturbanceEstimatorParams e;
  e.time_constant_s = p.disturbance.time_constant_s;
  e.max_mps2 = p.disturbance.max_mps2;
  e.mass_kg = p.mass_kg;
  return e;
}

/// T_d of (3.23), as the loop's set-point will have it.
double ThrustOf(const OuterCommand& u, double mass_kg, double g) {
  return SetpointFromOuterCommand(u, mass_kg, g, 0.0, 0.0).thrust_N;
}

}  // namespace

NmpcOuterLoop::NmpcOuterLoop(const NmpcOuterLoopParams& params)
    : params_(params),
      lost_(params.lost_hold_s),
      disturbance_(EstimatorParamsOf(params.nmpc)),
      last_thrust_N_(params.nmpc.mass_kg * params.nmpc.g) {
  if (params_.fov_adjustment) {
    params_.nmpc.roll_max_rad = params_.fov.roll_max_initial_rad;
    params_.nmpc.pitch_max_rad = params_.fov.pitch_max_initial_rad;
  }
  solver_ = std::make_unique<NmpcSolver>(params_.nmpc);
}

OuterCommand NmpcOuterLoop::Compute(const OuterLoopInput& in) {
  diag_ = {};
  diag_.roll_max_rad = params_.nmpc.roll_max_rad;
  diag_.pitch_max_rad = params_.nmpc.pitch_max_rad;

  if (params_.nmpc.disturbance.enabled) {
    disturbance_.Update(in.imu, last_thrust_N_);
    solver_->SetDisturbance(disturbance_.estimate_V());
  }

  // No measurement: hold the last command for a bounded time, then hover.
  OuterCommand u;
  if (lost_.Handle(in, &u, &diag_.mode)) {
    last_thrust_N_ = ThrustOf(u, params_.nmpc.mass_kg, params_.nmpc.g);
    return u;
  }

  // Adjustment law (3.27)–(3.29): new roll/pitch bounds from the real-image points.
  if (params_.fov_adjustment) {
    const FovAdjustmentOutput a = UpdateFovAdjustment(params_.fov, fov_state_, in.points);
    solver_->SetRollPitchLimits(a.roll_max_rad, a.pitch_max_rad);
    diag_.roll_max_rad = a.roll_max_rad;
    diag_.pitch_max_rad = a.pitch_max_rad;
    diag_.scaling_factor = a.sf;
  }

  // Visibility rows: no closer to the border than the measured points are now
  if (params_.nmpc.visibility.enabled && params_.nmpc.visibility.relax_to_measured) {
    double d = std::numeric_limits<double>::infinity();
    for (const Vec2& p : in.points.point_px) {
      d = std::min(d, BorderMarginPx(p, params_.nmpc.visibility.width_px,
                                     params_.nmpc.visibility.height_px));
    }
    solver_->SetVisibilityMargin(d);
  }

  // The attitude the tilt extrapolation of the visibility rows starts from
  if (params_.nmpc.visibility.enabled && params_.nmpc.visibility.tilt_overshoot > 0.0) {
    solver_->SetMeasuredTilt(in.imu.euler.roll_rad, in.imu.euler.pitch_rad);
  }

  // x_k = (s, v̂) (3.21) → ū_0.
  nmpc::State x0;
  x0 << in.features.s.s1, in.features.s.s2, in.features.s.s3, in.features.s.s4, in.velocity.v_V.x(),
      in.velocity.v_V.y(), in.velocity.v_V.z();
  solver_->Solve(x0, &result_);
  diag_.mode = "nmpc";
  diag_.solver_failed = !result_.success;
  diag_.iterations = result_.iterations;
  u = result_.u0.allFinite() ? ToOuterCommand(result_.u0) : OuterCommand{};
  lost_.Remember(u);
  last_thrust_N_ = ThrustOf(u, params_.nmpc.mass_kg, params_.nmpc.g);
  return u;
}

}  // namespace ibvs
