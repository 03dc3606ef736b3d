#include "target/target_motion.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "common/frames.hpp"

namespace ibvs {
namespace {

bool Finite(const Vec2& v) { return v.allFinite(); }

// Σ a sin(2π f t + φ) and its time derivative.
void SumOfSines(const std::vector<Sinusoid>& terms, double t, double* value, double* rate) {
  *value = *rate = 0.0;
  for (const Sinusoid& s : terms) {
    const double w = 2.0 * M_PI * s.frequency_hz;
    *value += s.amplitude * std::sin(w * t + s.phase_rad);
    *rate += s.amplitude * w * std::cos(w * t + s.phase_rad);
  }
}

std::string InvalidSines(const std::vector<Sinusoid>& terms, const char* name, double max_sum) {
  double sum = 0.0;
  for (const Sinusoid& s : terms) {
    if (!std::isfinite(s.amplitude) || !std::isfinite(s.phase_rad) ||
        !(s.frequency_hz >= 0.0 && std::isfinite(s.frequency_hz))) {
      return std::string(name) + ": expected finite amplitudes and phases, frequencies >= 0";
    }
    sum += std::fabs(s.amplitude);
  }
  if (sum >= max_sum) return std::string(name) + ": expected the amplitudes to sum below pi/2";
  return "";
}

}  // namespace

std::string TargetMotionParams::Invalid() const {
  switch (type) {
    case TargetMotionType::kStatic:
      return "";
    case TargetMotionType::kConstantVelocity:
      return velocity_ned_mps.allFinite() ? "" : "velocity_ned_mps: expected finite values";
    case TargetMotionType::kWaypoints: {
      if (waypoints_ne_m.empty()) return "waypoints_ne_m: expected at least one waypoint";
      Vec2 prev = Vec2::Zero();
      for (const Vec2& w : waypoints_ne_m) {
        if (!Finite(w)) return "waypoints_ne_m: expected finite values";
        if ((w - prev).norm() < 1e-9) {
          return "waypoints_ne_m: expected each waypoint to differ from the one before (the "
                 "first from the start, (0, 0))";
        }
        prev = w;
      }
      if (!(speed_mps > 0.0) || !std::isfinite(speed_mps)) return "speed_mps: expected > 0";
      if (!(accel_mps2 > 0.0) || !std::isfinite(accel_mps2)) return "accel_mps2: expected > 0";
      return "";
    }
    case TargetMotionType::kCircle:
      if (!Finite(circle_centre_ne_m) || circle_centre_ne_m.norm() < 1e-6) {
        return "circle_centre_ne_m: expected a finite centre away from the start (0, 0)";
      }
      if (!std::isfinite(speed_mps) || speed_mps == 0.0) return "speed_mps: expected != 0";
      return "";
    case TargetMotionType::kRandomWalk:
      if (!(speed_std_mps >= 0.0) || !std::isfinite(speed_std_mps)) {
        return "speed_std_mps: expected >= 0";
      }
      if (!(correlation_time_s > 0.0) || !std::isfinite(correlation_time_s)) {
        return "correlation_time_s: expected > 0";
      }
      if (!(dt_s > 0.0)) return "dt_s: expected > 0";
      return "";
    case TargetMotionType::kShipDeck: {
      if (!velocity_ned_mps.allFinite()) return "velocity_ned_mps: expected finite values";
      std::string e = InvalidSines(heave_m, "heave_m", INFINITY);
      if (e.empty()) e = InvalidSines(roll_rad, "roll_rad", 0.5 * M_PI);
      if (e.empty()) e = InvalidSines(pitch_rad, "pitch_rad", 0.5 * M_PI);
      return e;
    }
  }
  return "type: unknown";
}

std::string TargetMotionParams::InvalidHeight() const {
  return height_m >= 0.0 && std::isfinite(height_m) ? "" : "height_m: expected >= 0";
}

TargetMotion::TargetMotion(const TargetMotionParams& params) : p_(params), rng_(params.seed) {
  std::string e = p_.InvalidHeight();
  if (e.empty()) e = p_.Invalid();
  if (!e.empty()) throw std::invalid_argument("target motion: " + e);
  if (p_.type == TargetMotionType::kWaypoints) {
    // Trapezoidal profile from rest to rest on each segment; triangular when it is too short
    // to reach the cruise speed.
    double t0 = 0.0;
    Vec2 start = Vec2::Zero();
    for (const Vec2& w : p_.waypoints_ne_m) {
      Segment s;
      s.t0 = t0;
      s.start = start;
      s.length = (w - start).norm();
      s.dir = (w - start) / s.length;
      const double a = p_.accel_mps2, v = p_.speed_mps;
      s.v_peak = std::min(v, std::sqrt(a * s.length));
      s.t_acc = s.v_peak / a;
      s.t_cruise = (s.length - s.v_peak * s.t_acc) / s.v_peak;
      segments_.push_back(s);
      t0 += 2.0 * s.t_acc + s.t_cruise;
      start = w;
    }
  }
  if (p_.type == TargetMotionType::kRandomWalk) {
    rw_p_[0] = rw_v_[0] = Vec2::Zero();
    rw_n_ = -1;  // the first At() fills grid steps 0 and 1
  }
}

TargetState TargetMotion::At(double t_s) {
  TargetState x = Motion(t_s);
  x.p_NT_N.z() -= p_.height_m;
  return x;
}

TargetState TargetMotion::Motion(double t_s) {
  TargetState x;
  x.t_s = t_s;
  switch (p_.type) {
    case TargetMotionType::kStatic:
      break;
    case TargetMotionType::kConstantVelocity:
      x.p_NT_N = p_.velocity_ned_mps * t_s;
      x.v_NT_N = p_.velocity_ned_mps;
      break;
    case TargetMotionType::kWaypoints:
      return Waypoints(t_s);
    case TargetMotionType::kCircle: {
      const Vec2 c = p_.circle_centre_ne_m;
      const double r = c.norm(), w = p_.speed_mps / r;
      const double phi = std::atan2(-c.y(), -c.x()) + w * t_s;
      x.p_NT_N.head<2>() = c + r * Vec2(std::cos(phi), std::sin(phi));
      x.v_NT_N.head<2>() = r * w * Vec2(-std::sin(phi), std::cos(phi));
      break;
    }
    case TargetMotionType::kRandomWalk:
      return RandomWalk(t_s);
    case TargetMotionType::kShipDeck: {
      double h, hd, phi, phid, th, thd;
      SumOfSines(p_.heave_m, t_s, &h, &hd);
      SumOfSines(p_.roll_rad, t_s, &phi, &phid);
      SumOfSines(p_.pitch_rad, t_s, &th, &thd);
      x.p_NT_N = p_.velocity_ned_mps * t_s + Vec3(0.0, 0.0, -h);
      x.v_NT_N = p_.velocity_ned_mps + Vec3(0.0, 0.0, -hd);
      const EulerRPY eta{phi, th, 0.0};
      x.R_NT = RotationFromEuler(eta);
      x.w_NT_T = EulerRateToBodyRate(eta) * Vec3(phid, thd, 0.0);
      break;
    }
  }
  return x;
}

TargetState TargetMotion::Waypoints(double t_s) const {
  TargetState x;
  x.t_s = t_s;
  const double a = p_.accel_mps2;
  for (const Segment& s : segments_) {
    const double T = 2.0 * s.t_acc + s.t_cruise, tau = t_s - s.t0;
    if (tau >= T && &s != &segments_.back()) continue;
    double dist, speed;
    if (tau <= 0.0) {
      dist = speed = 0.0;
    } else if (tau < s.t_acc) {
      dist = 0.5 * a * tau * tau;
      speed = a * tau;
    } else if (tau < s.t_acc + s.t_cruise) {
      dist = 0.5 * s.v_peak * s.t_acc + s.v_peak * (tau - s.t_acc);
      speed = s.v_peak;
    } else if (tau < T) {
      dist = s.length - 0.5 * a * (T - tau) * (T - tau);
      speed = a * (T - tau);
    } else {
      dist = s.length;
      speed = 0.0;
    }
    x.p_NT_N.head<2>() = s.start + dist * s.dir;
    x.v_NT_N.head<2>() = speed * s.dir;
    return x;
  }
  return x;
}

TargetState TargetMotion::RandomWalk(double t_s) {
  const double dt = p_.dt_s, tau = p_.correlation_time_s;
  // (the plant's clock accumulates rounding: a time a few ulps below a grid point is that point)
  const long n = static_cast<long>(std::floor(t_s / dt + 1e-6));
  if (n < rw_n_) throw std::logic_error("target motion: random walk asked for an earlier time");
  // Exact OU step: v' = a v + σ √(1 − a²) ξ; p' = p + dt (v + v')/2.
  const double a = std::exp(-dt / tau), b = p_.speed_std_mps * std::sqrt(1.0 - a * a);
  while (rw_n_ < n) {
    if (rw_n_ >= 0) {
      rw_p_[0] = rw_p_[1];
      rw_v_[0] = rw_v_[1];
    }
    rw_v_[1] = a * rw_v_[0] + b * Vec2(rng_.Normal(), rng_.Normal());
    rw_p_[1] = rw_p_[0] + 0.5 * dt * (rw_v_[0] + rw_v_[1]);
    ++rw_n_;
  }
  const double f = std::clamp(t_s / dt - static_cast<double>(n), 0.0, 1.0);
  TargetState x;
  x.t_s = t_s;
  x.p_NT_N.head<2>() = (1.0 - f) * rw_p_[0] + f * rw_p_[1];
  x.v_NT_N.head<2>() = (1.0 - f) * rw_v_[0] + f * rw_v_[1];
  return x;
}

}  // namespace ibvs
