#include "control/lost_target.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "common/camera_model.hpp"

namespace ibvs {

const char* ToString(LostTargetPhase p) {
  switch (p) {
    case LostTargetPhase::kHold:
      return "hold";
    case LostTargetPhase::kBrake:
      return "brake";
    case LostTargetPhase::kSearchClimb:
      return "search_climb";
    case LostTargetPhase::kSearchHold:
      return "search_hold";
    case LostTargetPhase::kReacquire:
      return "reacquire";
  }
  return "?";
}

Vec3 BacktrackDirectionV(const ImageMoments& s) {
  const Vec3 d(s.s1, s.s2, 0.0);
  return d.allFinite() && d.norm() > 0 ? Vec3(d / d.norm()) : Vec3::Zero();
}

double PointsMarginPx(const TargetPointsPx& points, int width_px, int height_px) {
  double m = std::numeric_limits<double>::infinity();
  if (!points.valid()) return m;
  for (const Vec2& p : points.point_px) m = std::min(m, BorderMarginPx(p, width_px, height_px));
  return m;
}

bool LostTargetLaw::Engaged(const OuterLoopInput& in) {
  const bool usable = MeasurementUsable(in);
  if (usable) {
    last_valid_t_s_ = in.t_s;
    last_s_ = in.features.s;
  }
  if (!episode_) {
    if (usable) return false;
    episode_ = true;  // a new episode starts with the hold phase
    episode_start_t_s_ = in.t_s;
    inside_since_t_s_ = kNaN;
    phase_ = LostTargetPhase::kHold;
    return true;
  }
  if (!usable) {  // (re-detected and lost again: reacquire continues for reacquire_hold_s)
    inside_since_t_s_ = kNaN;
    return true;
  }
  const double margin_px = PointsMarginPx(in.points, p_.image_width_px, p_.image_height_px);
  const double needed_px = p_.handover_margin * p_.fx_px;
  if (margin_px < needed_px) {  // near the border: centre it first
    inside_since_t_s_ = kNaN;
    phase_ = LostTargetPhase::kReacquire;
    return true;
  }
  // Within the hold time the servoing simply resumes (a dropout, not a loss); after it, once
  // the target has been inside the margin for handover_confirm_s (the hysteresis).
  // Without extracted points (perception.mode ideal) the margin is unknown: at once.
  if (std::isnan(inside_since_t_s_)) inside_since_t_s_ = in.t_s;
  if (phase_ == LostTargetPhase::kHold || !in.points.valid() ||
      in.t_s - inside_since_t_s_ >= p_.handover_confirm_s - 1e-9) {
    episode_ = false;
    return false;
  }
  phase_ = LostTargetPhase::kReacquire;
  return true;
}

OuterCommand LostTargetLaw::VelocityHold(const Vec3& v_ref_V, const Vec3& v_meas_V) const {
  OuterCommand u;
  u.f_V = p_.velocity_gain_per_s * (v_ref_V - v_meas_V);
  const double fh = u.f_V.head<2>().norm();
  if (fh > p_.max_horizontal_accel_mps2) u.f_V.head<2>() *= p_.max_horizontal_accel_mps2 / fh;
  return u;
}

OuterCommand LostTargetLaw::Compute(const OuterLoopInput& in) {
  const Vec3& v = in.velocity_sensor.v_V;
  const double since_valid_s =
      in.t_s - (std::isnan(last_valid_t_s_) ? episode_start_t_s_ : last_valid_t_s_);
  if ((phase_ == LostTargetPhase::kHold && since_valid_s > p_.hold_s) ||
      (phase_ == LostTargetPhase::kReacquire && since_valid_s > p_.reacquire_hold_s)) {
    phase_ = LostTargetPhase::kBrake;
  }
  if (phase_ == LostTargetPhase::kBrake && v.norm() < p_.brake_speed_mps) {
    phase_ = LostTargetPhase::kSearchClimb;
  }
  if (phase_ == LostTargetPhase::kSearchClimb && in.height_above_ground_m >= p_.search_ceiling_m) {
    phase_ = LostTargetPhase::kSearchHold;
  }
  switch (phase_) {
    case LostTargetPhase::kHold:
      return last_u_;
    case LostTargetPhase::kBrake:
    case LostTargetPhase::kSearchHold:
      return VelocityHold(Vec3::Zero(), v);
    case LostTargetPhase::kSearchClimb: {
      Vec3 v_ref = p_.backtrack_speed_mps * BacktrackDirectionV(last_s_);
      v_ref.z() = -p_.search_climb_rate_mps;  // V's third axis points down
      return VelocityHold(v_ref, v);
    }
    case LostTargetPhase::kReacquire:
      return VelocityHold(p_.centre_speed_mps * BacktrackDirectionV(last_s_), v);
  }
  return {};
}

}  // namespace ibvs
