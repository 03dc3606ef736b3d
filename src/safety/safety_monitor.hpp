// Safety monitor: what ends a flight that went wrong, decided from the truth at the physics rate.
//
// Inputs per physics step: the true state (N frame, NED: z down, the ground 2 mm below the
// target plane z_N = 0), the vehicle's contacts of that step (from the plant: which surface,
// where), and whether the mission commanded a landing (Supervisor phase landing/landed).
//
// Events:
//   impact     a contact with the ground or the board that starts in this step (no vehicle
//              contact in the previous step). Its speed is the velocity at the contact pose
//              (MuJoCo computes the contacts of a step at the pose before integrating, so the
//              velocity of that pose is the pre-impact velocity): normal = along the surface
//              normal (the ground and board normals are −n3, so normal speed = v_z, down
//              positive), tangential = the horizontal speed. It is a `touchdown` (a landing,
//              not a crash) when a landing was commanded and normal speed ≤
//              touchdown_max_normal_speed_mps, tangential ≤ touchdown_max_tangential_speed_mps
//              tilt ≤ touchdown_max_tilt_rad and (when set) its lateral error, the horizontal
//              distance of the COG from the target centre, ≤ touchdown_max_lateral_error_m;
//              otherwise a `crash`.
//   floor      the COG below altitude_floor_m above the ground outside a commanded landing:
//              a crash without contact (models without collision geoms, or a vehicle about to
//              hit); recorded once per descent below the floor.
//   flyaway    horizontal distance from the target centre above flyaway_distance_m, or COG
//              height above altitude_ceiling_m (0 disables either).
// Verdict: a crash stops the run with on_crash = stop (default) and is counted with continue;
// a fly-away always stops the run (nothing comes back from it). The stop takes effect at the end
// of the current outer period (the closed loop finishes the period, logs one last row, ends).
#pragma once

#include <string>
#include <vector>

#include "common/signals.hpp"

namespace ibvs {

enum class OnCrash { kStop, kContinue };

struct SafetyParams {
  OnCrash on_crash = OnCrash::kStop;
  double altitude_floor_m = 0.0;     ///< COG height above ground; 0 = no floor (contacts only)
  double flyaway_distance_m = 10.0;  ///< horizontal distance from the target centre; 0 = off
  double altitude_ceiling_m = 10.0;  ///< COG height above ground; 0 = off
  double touchdown_max_normal_speed_mps = 1.0;      ///< a commanded landing's vertical speed
  double touchdown_max_tangential_speed_mps = 0.5;  ///< … its horizontal speed
  double touchdown_max_tilt_rad = 0.3;              ///< … its tilt (angle of b3 from n3)
  double touchdown_max_lateral_error_m = 0.0;  ///< … and its distance from the target; 0 = off
  Vec2 target_centre_N = Vec2::Zero();         ///< for the fly-away distance, m
  /// The ground plane below z_N = 0 (models/quadrotor_scene.xml), m: the altitude reference.
  double ground_depth_m = 0.002;
};

struct ImpactEvent {
  enum class Kind { kCrash, kTouchdown, kFloor };
  Kind kind = Kind::kCrash;
  double t_s = 0.0;
  std::string surface;            ///< ground | board | … ; "floor" for an altitude-floor breach
  Vec3 p_NB_N = Vec3::Zero();     ///< COG position, m
  double normal_speed_mps = 0.0;  ///< down positive
  double tangential_speed_mps = 0.0;
  double lateral_error_m = 0.0;  ///< horizontal distance of the COG from the target centre
  double roll_rad = 0.0, pitch_rad = 0.0;
};
const char* ToString(ImpactEvent::Kind k);

/// Everything the monitor decided over a run (metrics.json reads it).
struct SafetyReport {
  std::vector<ImpactEvent> events;
  bool flyaway = false;
  std::string stop_reason;  ///< empty: the run was not stopped by the monitor
  double stop_t_s = -1.0;
  /// Crash impacts and floor breaches (touchdowns excluded).
  int crashes() const;
};

class SafetyMonitor {
 public:
  explicit SafetyMonitor(const SafetyParams& params);
  /// One physics step: `x` the state at the pose whose contacts are `contacts`.
  void Step(const PlantState& x, const std::vector<VehicleContact>& contacts,
            bool landing_commanded);
  /// Where a moving target is (its frame's origin in N, m) and its velocity (m/s): the fly-away
  /// distance is measured from target_centre_N + the horizontal offset, and a contact with the
  /// board ("board" or a "disc" geom) has its speeds relative to the board's velocity.
  /// The touchdown's lateral error is measured from the same moving centre.
  void SetTargetMotion(const Vec3& offset_N, const Vec3& velocity_N) {
    target_offset_N_ = offset_N.head<2>();
    target_velocity_N_ = velocity_N;
  }
  /// True once the run must end (crash with on_crash stop, or fly-away).
  bool stop_requested() const { return !report_.stop_reason.empty(); }
  const SafetyReport& report() const { return report_; }

 private:
  void Record(const ImpactEvent& e);
  void RequestStop(const std::string& reason, double t_s);

  SafetyParams p_;
  Vec2 target_offset_N_ = Vec2::Zero();
  Vec3 target_velocity_N_ = Vec3::Zero();
  SafetyReport report_;
  bool in_contact_ = false, below_floor_ = false, touched_down_ = false;
};

}  // namespace ibvs
