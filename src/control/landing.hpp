// Automatic landing after the servoing terminates (§4.4.1: "terminated when the state error
// weighted sum in (3.19) has diminished to below 0.8", then the vehicle lands).
//
// The law is a level descent at a constant rate with velocity damping in V:
//   f1 = −k v1,  f2 = −k v2,  f3 = k (v_descent − v3),  ψ̇ = 0,
// i.e. through (3.23) a thrust slightly below m g and small tilts that null the drift. On
// touchdown (COG height below touchdown_height_m) the motors are cut (T = 0).
#pragma once

#include "common/signals.hpp"

namespace ibvs {

struct LandingParams {
  double descent_rate_mps = 0.3;     ///< v3 target (down positive), m/s
  double velocity_gain_per_s = 2.0;  ///< k
  double touchdown_height_m = 0.05;  ///< COG height above the ground that counts as landed
};

/// The outer command of the landing law from the velocity in V.
OuterCommand LandingCommand(const LandingParams& p, const Vec3& v_V);

/// (x − x_ref)ᵀ Q (x − x_ref) of (3.19) for one state x = (s1..s4, v1..v3).
double WeightedStateError(const ImageMoments& s, const Vec3& v_V,
                          const Eigen::Matrix<double, 7, 1>& q_diag,
                          const Eigen::Matrix<double, 7, 1>& x_ref);

}  // namespace ibvs
