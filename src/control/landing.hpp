// Automatic landing after the servoing terminates (§4.4.1: "terminated when the state error
// weighted sum in (3.19) has diminished to below 0.8", then the vehicle lands).
//
// The law is a level descent at a constant rate with velocity damping in V:
//   f1 = −k v1,  f2 = −k v2,  f3 = k (v_descent − v3),  ψ̇ = 0,
// i.e. through (3.23) a thrust slightly below m g and small tilts that null the drift. On
// touchdown (COG height below touchdown_height_m) the motors are cut (T = 0).
// Optionally (position_gain_per_s2 = k_p > 0, issue 17) it also centres over the target:
// f1 += k_p r1, f2 += k_p r2 with r the target's horizontal offset from the vehicle in V. While
// the features are measured, r = Z* (s1, s2) (the centroid of the points in V, (2.30)); below
// the height where the discs leave the image (≈ 0.45 m for the §3.8.1 board) the supervisor
// dead-reckons it with the measured velocity, r ← r − v Ts. Without it the turbulence drifts
// the vehicle during the descent (lateral touchdown error median 8 cm, p90 25 cm on a deck).
#pragma once

#include "common/signals.hpp"

namespace ibvs {

struct LandingParams {
  double descent_rate_mps = 0.3;      ///< v3 target (down positive), m/s
  double velocity_gain_per_s = 2.0;   ///< k
  double touchdown_height_m = 0.05;   ///< COG height above the ground that counts as landed
  double position_gain_per_s2 = 0.0;  ///< k_p of the centring term (0: none, the thesis's law)
};

/// The outer command of the landing law from the velocity in V and, with k_p > 0 and
/// offset_V non-null, the target's horizontal offset r from the vehicle in V (m).
OuterCommand LandingCommand(const LandingParams& p, const Vec3& v_V, const Vec2* offset_V);

/// (x − x_ref)ᵀ Q (x − x_ref) of (3.19) for one state x = (s1..s4, v1..v3).
double WeightedStateError(const ImageMoments& s, const Vec3& v_V,
                          const Eigen::Matrix<double, 7, 1>& q_diag,
                          const Eigen::Matrix<double, 7, 1>& x_ref);

}  // namespace ibvs
