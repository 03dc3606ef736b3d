// What the vehicle does when the target is not measured (issue 13; the thesis has no such law:
// §4.4's Bebop hovered on its own autopilot, an optical-flow velocity hold).
//
// policy thesis   (inside the NMPC/EMPC loops, LostTargetPolicy of outer_loop.hpp) hold the last
//                 command for controller.lost_hold_s, then hover open loop (T = m g, level):
//                 no velocity feedback, the vehicle keeps its momentum.
// policy recover  (this law, run by the Supervisor in place of the servoing law). An episode
//                 starts at the first instant without a usable measurement; its phases:
//   hold          the last servoing command (hover before any) until hold_s after the last
//                 valid measurement — a dropout of a frame or two does not interrupt servoing;
//   brake         velocity hold to v = 0 with the onboard velocity sensor (altitude held by
//                 v3 = 0), until |v_meas| < brake_speed_mps;
//   search_climb  climb at search_climb_rate_mps — the footprint of the view grows with the
//                 height — moving at backtrack_speed_mps towards where the target was last
//                 seen (BacktrackDirectionV), up to search_ceiling_m above the ground;
//   search_hold   velocity hold at zero at the ceiling;
//   reacquire     the target is measured again but a point is within handover_margin of the
//                 image border, or it has been inside the margin for less than
//                 handover_confirm_s: level flight at centre_speed_mps towards it (direction
//                 from the latest features), altitude held; lost again, it keeps flying towards
//                 where it was last seen, and brakes only after reacquire_hold_s without a
//                 measurement. Handing an edge-of-image target straight to the servoing law
//                 makes it tilt towards the target, which turns the camera away and loses it
//                 again (measured: 20-m/s gust, 6 losses in 12 s before this phase existed).
// Hysteresis, so that one loss is one re-acquisition: the episode ends — the servoing resumes —
// once every point has been inside the margin for handover_confirm_s of usable measurements
// without a break (a flicker at the border restarts that clock, a re-loss does not end the
// episode); within the hold phase (a dropout of a frame or two) at the first usable
// measurement with every point inside the margin, and one near the border goes to reacquire
// (without extracted points, e.g. perception.mode ideal, every point counts as inside).
// Measured in the EMPC robustness study (scenarios/sweeps/robustness/README.md): without it,
// braking at every flicker kept the vehicle at the border, up to 12 returns of the target in
// one loss (2.5 s).
// Every phase is a velocity hold f = k (v_ref − v_meas) in V, ψ̇ = 0 (3.1), the
// horizontal |f| bounded: through (3.23) a thrust near m g and small tilts. The observer
// re-initialises after a long gap (estimation/high_gain_observer.hpp).
#pragma once

#include "control/outer_loop.hpp"

namespace ibvs {

enum class LostTargetPolicyKind { kThesis, kRecover };

struct LostTargetParams {
  LostTargetPolicyKind policy = LostTargetPolicyKind::kRecover;
  double hold_s = 0.1;                     ///< keep the last servoing command this long
  double velocity_gain_per_s = 2.0;        ///< k of f = k (v_ref − v), 1/s
  double max_horizontal_accel_mps2 = 3.0;  ///< |(f1, f2)| bound (≈ 0.3 rad of tilt at g)
  double brake_speed_mps = 0.1;            ///< brake ends below this speed
  double search_climb_rate_mps = 0.3;      ///< up, m/s
  double search_ceiling_m = 4.0;           ///< COG height above the ground where the climb stops
  double backtrack_speed_mps = 0.2;        ///< towards the last seen target while climbing
  double centre_speed_mps = 0.3;           ///< reacquire: towards the re-detected target
  /// reacquire ends when every point is this far inside the border, normalised image units
  /// (pixels / fx, common/camera_model.hpp; 0.21 = 105 px of the 700-px thesis image)
  double handover_margin = 0.21;
  double handover_confirm_s = 0.3;  ///< inside the margin this long before the hand-back, s
  double reacquire_hold_s = 1.0;    ///< reacquire: fly on without a measurement this long, s
  int image_width_px = 700, image_height_px = 700;  ///< for the margin (the camera's)
  double fx_px = 500.0;                             ///< λ / pixel width (the camera's), px
};

/// The phase of the law (log.csv `controller`, metrics `controller_sequence`).
enum class LostTargetPhase { kHold, kBrake, kSearchClimb, kSearchHold, kReacquire };
const char* ToString(LostTargetPhase p);

/// Horizontal unit direction in V towards the target from features s: ṡ1 = −v1/Z* (2.28), so
/// moving along +(s1, s2) reduces s1, s2 — the target lies along (s1, s2). Zero at (0, 0).
Vec3 BacktrackDirectionV(const ImageMoments& s);

/// Smallest distance of the points to the image border, px (+inf without points).
double PointsMarginPx(const TargetPointsPx& points, int width_px, int height_px);

class LostTargetLaw {
 public:
  explicit LostTargetLaw(const LostTargetParams& params) : p_(params) {}
  /// True when the law must command at this instant (no usable measurement, or an episode
  /// whose re-detected target is still near the border); false: the servoing law commands and
  /// the caller reports its command with OnServo.
  bool Engaged(const OuterLoopInput& in);
  /// The law's command at an instant where Engaged returned true. Uses in.velocity_sensor and
  /// in.height_above_ground_m.
  OuterCommand Compute(const OuterLoopInput& in);
  /// The servoing law's command at an instant where Engaged returned false (what hold repeats).
  void OnServo(const OuterCommand& u) { last_u_ = u; }
  LostTargetPhase phase() const { return phase_; }

 private:
  OuterCommand VelocityHold(const Vec3& v_ref_V, const Vec3& v_meas_V) const;

  LostTargetParams p_;
  bool episode_ = false;
  double last_valid_t_s_ = kNaN;  ///< NaN: no valid measurement yet
  double episode_start_t_s_ = 0.0;
  double inside_since_t_s_ = kNaN;  ///< start of the usable, inside-the-margin run (NaN: none)
  ImageMoments last_s_;
  OuterCommand last_u_;
  LostTargetPhase phase_ = LostTargetPhase::kHold;
};

}  // namespace ibvs
