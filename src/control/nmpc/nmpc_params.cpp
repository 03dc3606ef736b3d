// Parameter presets of §3.8.2 and §4.4.1.
#include "control/nmpc/nmpc_params.hpp"

namespace ibvs {

NmpcParams NmpcParams::ThesisSimulation() { return NmpcParams{}; }

NmpcParams NmpcParams::ThesisExperiment() {
  NmpcParams p;
  // Horizon: 4 s in four 1-s steps, four free inputs
  p.Np = 4;
  p.Nc = 4;
  p.T_pred_s = 1.0;
  // Bebop: mass and desired height
  p.mass_kg = 0.5;
  p.z_star_m = 1.35;
  p.thrust_min_N = 0.5 * p.mass_kg * p.g;
  p.thrust_max_N = 1.5 * p.mass_kg * p.g;
  // Weights
  p.q_diag << 200, 200, 200, 2, 10, 10, 10;
  p.r_diag << 1, 1, 1, 1;
  // Boxes instead of (3.25)–(3.26)
  p.tilt_constraints = false;
  p.thrust_constraints = false;
  p.x_max << 2, 2, 5, 3.14, 0.5, 0.5, 0.5;
  p.x_min = -p.x_max;
  p.yaw_rate_max_radps = 0.06;
  p.u_max << 0.06, 2, 2, 2;
  p.u_min = -p.u_max;
  // The controller runs every 0.1 s, much shorter than the 1-s prediction step
  p.warm_start_shift = 0;
  return p;
}

nmpc::InputLimits NmpcParams::input_limits() const {
  nmpc::InputLimits lim;
  lim.roll_max_rad = roll_max_rad;
  lim.pitch_max_rad = pitch_max_rad;
  lim.yaw_rate_max_radps = yaw_rate_max_radps;
  lim.thrust_min_N = thrust_min_N;
  lim.thrust_max_N = thrust_max_N;
  lim.mass_kg = mass_kg;
  lim.g = g;
  lim.tilt = tilt_constraints;
  lim.thrust = thrust_constraints;
  return lim;
}

}  // namespace ibvs
