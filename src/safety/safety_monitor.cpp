#include "safety/safety_monitor.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "common/frames.hpp"

namespace ibvs {

const char* ToString(ImpactEvent::Kind k) {
  switch (k) {
    case ImpactEvent::Kind::kCrash:
      return "crash";
    case ImpactEvent::Kind::kTouchdown:
      return "touchdown";
    case ImpactEvent::Kind::kFloor:
      return "floor";
  }
  return "?";
}

int SafetyReport::crashes() const {
  int n = 0;
  for (const ImpactEvent& e : events) n += e.kind != ImpactEvent::Kind::kTouchdown;
  return n;
}

SafetyMonitor::SafetyMonitor(const SafetyParams& params) : p_(params) {}

void SafetyMonitor::Step(const PlantState& x, const std::vector<VehicleContact>& contacts,
                         bool landing_commanded) {
  const double height_m = -x.p_NB_N.z() - p_.ground_depth_m;
  const double dist = (x.p_NB_N.head<2>() - (p_.target_centre_N + target_offset_N_)).norm();
  auto event = [&](ImpactEvent::Kind kind, const std::string& surface) {
    ImpactEvent e;
    const EulerRPY eta = EulerFromRotation(x.R_NB);
    e.kind = kind;
    e.t_s = x.t_s;
    e.surface = surface;
    e.p_NB_N = x.p_NB_N;
    // On the board: relative to it (a moving deck); elsewhere: over the ground
    const bool on_board = surface == "board" || surface.rfind("disc", 0) == 0;
    const Vec3 v = on_board ? Vec3(x.v_NB_N - target_velocity_N_) : x.v_NB_N;
    e.normal_speed_mps = v.z();
    e.tangential_speed_mps = v.head<2>().norm();
    e.lateral_error_m = dist;
    e.roll_rad = eta.roll_rad;
    e.pitch_rad = eta.pitch_rad;
    return e;
  };

  // Contact onset: an impact, a touchdown when commanded and gentle.
  if (!contacts.empty() && !in_contact_) {
    ImpactEvent e = event(ImpactEvent::Kind::kCrash, contacts.front().surface);
    const double tilt = std::acos(std::clamp(x.R_NB(2, 2), -1.0, 1.0));  // b3 vs n3
    const bool gentle = e.normal_speed_mps <= p_.touchdown_max_normal_speed_mps &&
                        e.tangential_speed_mps <= p_.touchdown_max_tangential_speed_mps &&
                        tilt <= p_.touchdown_max_tilt_rad &&
                        (p_.touchdown_max_lateral_error_m <= 0 ||
                         e.lateral_error_m <= p_.touchdown_max_lateral_error_m);
    if (landing_commanded && gentle) e.kind = ImpactEvent::Kind::kTouchdown;
    // A landed vehicle that loses and regains contact gently (a heaving deck) has not touched
    // down again: only the first touchdown of a landing is an event
    if (e.kind != ImpactEvent::Kind::kTouchdown || !touched_down_) Record(e);
    touched_down_ = touched_down_ || e.kind == ImpactEvent::Kind::kTouchdown;
  }
  in_contact_ = !contacts.empty();

  // Altitude floor (outside a commanded landing), once per descent below it.
  const bool below = p_.altitude_floor_m > 0 && height_m < p_.altitude_floor_m;
  if (below && !below_floor_ && !landing_commanded)
    Record(event(ImpactEvent::Kind::kFloor, "floor"));
  below_floor_ = below;

  // Fly-away bounds.
  const bool far = p_.flyaway_distance_m > 0 && dist > p_.flyaway_distance_m;
  const bool high = p_.altitude_ceiling_m > 0 && height_m > p_.altitude_ceiling_m;
  if ((far || high) && !report_.flyaway) {
    report_.flyaway = true;
    char buf[160];
    std::snprintf(buf, sizeof buf, "flyaway: %s at t=%.3f s (distance %.2f m, height %.2f m)",
                  far ? "beyond safety.flyaway_distance_m" : "above safety.altitude_ceiling_m",
                  x.t_s, dist, height_m);
    RequestStop(buf, x.t_s);
  }
}

void SafetyMonitor::Record(const ImpactEvent& e) {
  report_.events.push_back(e);
  if (e.kind == ImpactEvent::Kind::kTouchdown || p_.on_crash == OnCrash::kContinue) return;
  char buf[240];
  if (e.kind == ImpactEvent::Kind::kFloor) {
    std::snprintf(buf, sizeof buf,
                  "crash: below safety.altitude_floor_m at t=%.3f s (down speed %.2f m/s)", e.t_s,
                  e.normal_speed_mps);
  } else {
    std::snprintf(buf, sizeof buf,
                  "crash: %s contact at t=%.3f s (normal %.2f m/s, tangential %.2f m/s, roll "
                  "%.2f rad, pitch %.2f rad, %.3f m from the target)",
                  e.surface.c_str(), e.t_s, e.normal_speed_mps, e.tangential_speed_mps, e.roll_rad,
                  e.pitch_rad, e.lateral_error_m);
  }
  RequestStop(buf, e.t_s);
}

void SafetyMonitor::RequestStop(const std::string& reason, double t_s) {
  if (!report_.stop_reason.empty()) return;  // the first reason stands
  report_.stop_reason = reason;
  report_.stop_t_s = t_s;
}

}  // namespace ibvs
