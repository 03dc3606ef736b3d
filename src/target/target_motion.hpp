// Scripted motion of the target board (issue 17, thesis §5 "tracking moving targets"): the pose
// and velocity of the board frame T over time, for a kinematically driven board.
//
// Pure algorithm: no MuJoCo, YAML or logging. Frames: N (NED, m) as everywhere; T is the board's
// frame, with the orientation of N at rest and its origin where the N origin is at rest, so the
// target layout of common/target.hpp (disc centres in N, z_N = 0) is the layout in T:
//     P_k^N(t) = p_NT_N(t) + R_NT(t) (x_k, y_k, 0).
// Motions (TargetMotionParams::type), all starting at p = 0, R = I at t = 0:
//   static            p = 0.
//   constant_velocity p = v t (v horizontal or not, as given).
//   waypoints         the polyline 0 → w_1 → … → w_n (horizontal, m) at `speed_mps`, with a
//                     trapezoidal speed profile on each segment (accelerate at `accel_mps2` from
//                     rest, cruise, brake to rest at each waypoint); rest after the last one.
//   circle            p = c + r (cos(φ0 + ω t), sin(φ0 + ω t), 0): the circle through the start
//                     around c = `circle_centre_ne_m` (r = |c|, φ0 = atan2(−c_e, −c_n)), with
//                     ω = speed_mps / r (speed > 0: positive about the down axis, n towards e,
//                     clockwise seen from above). The board keeps its orientation.
//   random_walk       horizontal velocity of two independent Ornstein–Uhlenbeck processes
//                     dv = −v/τ dt + σ √(2/τ) dW (stationary std σ = `speed_std_mps`,
//                     correlation time τ = `correlation_time_s`), started at v = 0 and integrated
//                     exactly on the grid `dt_s` (v_{n+1} = a v_n + σ √(1 − a²) ξ, a = e^{−dt/τ};
//                     p by the trapezoidal rule), seeded; linear interpolation between grid points.
//   ship_deck         heave, roll and pitch as sums of sinusoids (amplitudes, frequencies in Hz,
//                     phases) on top of an optional constant velocity (the ship's way):
//                     p = v t + (0, 0, −Σ a_i sin(2π f_i t + φ_i)) (positive heave = up),
//                     R_NT = RotationFromEuler(φ(t), θ(t), 0) of (2.1).
// `height_m` lifts every motion (p_z −= height_m): a board above the ground plane.
// Velocities are the exact time derivatives of the positions (tests/unit/target compare them
// with central differences), and ω_T the angular velocity of T in T.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/signals.hpp"
#include "disturbance/gaussian.hpp"

namespace ibvs {

enum class TargetMotionType {
  kStatic,
  kConstantVelocity,
  kWaypoints,
  kCircle,
  kRandomWalk,
  kShipDeck
};

/// One sinusoid a sin(2π f t + φ).
struct Sinusoid {
  double amplitude = 0.0;     ///< m (heave) or rad (roll, pitch)
  double frequency_hz = 0.0;  ///< ≥ 0
  double phase_rad = 0.0;
};

struct TargetMotionParams {
  TargetMotionType type = TargetMotionType::kStatic;
  /// constant_velocity, and the ship's way under ship_deck: velocity of T in N, m/s.
  Vec3 velocity_ned_mps = Vec3::Zero();
  // waypoints
  std::vector<Vec2> waypoints_ne_m;  ///< horizontal waypoints (n, e) in N, m, at least one
  double speed_mps = 0.5;            ///< waypoints: cruise speed (> 0); circle: signed speed
  double accel_mps2 = 0.5;           ///< waypoints: acceleration and braking (> 0)
  // circle
  Vec2 circle_centre_ne_m = Vec2(0.0, 2.0);  ///< centre (n, e) in N, m; radius = its distance
  // random walk
  double speed_std_mps = 0.3;       ///< σ: stationary standard deviation of each velocity axis
  double correlation_time_s = 5.0;  ///< τ > 0
  double dt_s = 0.001;              ///< integration grid, s (> 0): the physics step
  std::uint64_t seed = 1;
  // ship deck (heave positive up, roll and pitch in rad)
  std::vector<Sinusoid> heave_m, roll_rad, pitch_rad;
  /// Every motion: the board this high above its rest pose (m, ≥ 0), e.g. a deck above the
  /// ground plane, which would otherwise hide a board that heaves or tilts below z_N = 0.
  double height_m = 0.0;

  /// "" when the parameters are usable, else what is wrong (the parameter's name first).
  std::string Invalid() const;
  std::string InvalidHeight() const;
  bool moving() const { return type != TargetMotionType::kStatic || height_m != 0.0; }
};

/// Truth of the board frame T at one time.
struct TargetState {
  double t_s = 0.0;
  Vec3 p_NT_N = Vec3::Zero();  ///< origin of T in N, m
  Vec3 v_NT_N = Vec3::Zero();  ///< its velocity in N, m/s
  Mat3 R_NT = Mat3::Identity();
  Vec3 w_NT_T = Vec3::Zero();  ///< angular velocity of T in T, rad/s

  /// A point of the layout (T coordinates, m) in N.
  Vec3 PointN(const Vec3& p_T) const { return p_NT_N + R_NT * p_T; }
};

class TargetMotion {
 public:
  /// Throws std::invalid_argument with Invalid()'s message.
  explicit TargetMotion(const TargetMotionParams& params);

  /// State at t_s ≥ 0. The random walk advances its grid: calls with a t_s earlier than the
  /// latest grid step reached minus one step throw std::logic_error (the loop asks at
  /// non-decreasing times).
  TargetState At(double t_s);

  const TargetMotionParams& params() const { return p_; }

 private:
  TargetState Motion(double t_s);  // without height_m
  TargetState Waypoints(double t_s) const;
  TargetState RandomWalk(double t_s);

  TargetMotionParams p_;
  // waypoints: per segment start time, start point, unit direction, length, timing
  struct Segment {
    double t0, length, t_acc, t_cruise, v_peak;
    Vec2 start, dir;
  };
  std::vector<Segment> segments_;
  // random walk: grid states n and n + 1 (position, velocity), horizontal
  long rw_n_ = 0;
  Vec2 rw_p_[2], rw_v_[2];
  GaussianRng rng_;
};

}  // namespace ibvs
