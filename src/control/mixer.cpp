#include "control/mixer.hpp"

#include <algorithm>
#include <cmath>

namespace ibvs {
namespace {

using Vec4 = Eigen::Vector4d;

// Columns of 𝓜ᵀ (2.14): the rotor pattern of each wrench component.
const Vec4 kThrustPattern(1.0, 1.0, 1.0, 1.0);
const Vec4 kRollPattern(-1.0, -1.0, 1.0, 1.0);
const Vec4 kPitchPattern(1.0, -1.0, -1.0, 1.0);
const Vec4 kYawPattern(-1.0, 1.0, -1.0, 1.0);

double LeverArm(const MixerParams& p) { return 0.5 * std::sqrt(2.0) * p.arm_length_m; }

double Sanitise(double x) {
  constexpr double kBig = 1e12;
  if (std::isnan(x)) return 0.0;
  return std::clamp(x, -kBig, kBig);
}

// Largest s ∈ [0, 1] with lo ≤ base + s·dir ≤ hi for every rotor (base assumed feasible).
double LargestFeasibleScale(const Vec4& base, const Vec4& dir, double lo, double hi) {
  double s = 1.0;
  for (int i = 0; i < 4; ++i) {
    if (dir[i] > 0.0) {
      s = std::min(s, (hi - base[i]) / dir[i]);
    } else if (dir[i] < 0.0) {
      s = std::min(s, (lo - base[i]) / dir[i]);
    }
  }
  return std::clamp(s, 0.0, 1.0);
}

}  // namespace

BodyWrenchCommand WrenchFromRotorThrusts(const MixerParams& p, const RotorCommand& cmd) {
  const auto& f = cmd.thrust_N;
  const double a = LeverArm(p);
  BodyWrenchCommand w;
  w.thrust_N = f[0] + f[1] + f[2] + f[3];
  w.tau_B.x() = a * (f[2] + f[3] - f[0] - f[1]);
  w.tau_B.y() = a * (f[0] + f[3] - f[1] - f[2]);
  w.tau_B.z() = p.yaw_moment_per_thrust_m * (f[1] + f[3] - f[0] - f[2]);
  return w;
}

RotorCommand RotorThrustsFromWrench(const MixerParams& p, const BodyWrenchCommand& w) {
  const double a = LeverArm(p);
  const Vec4 f = 0.25 * (w.thrust_N * kThrustPattern + (w.tau_B.x() / a) * kRollPattern +
                         (w.tau_B.y() / a) * kPitchPattern +
                         (w.tau_B.z() / p.yaw_moment_per_thrust_m) * kYawPattern);
  RotorCommand cmd;
  for (int i = 0; i < 4; ++i) cmd.thrust_N[i] = f[i];
  return cmd;
}

RotorCommand MixWithSaturation(const MixerParams& p, const BodyWrenchCommand& w_in,
                               MixerReport* report) {
  const double lo = p.rotor_thrust_min_N, hi = p.rotor_thrust_max_N;
  const double a = LeverArm(p);
  const double k = p.yaw_moment_per_thrust_m;
  MixerReport rep;

  // Sanitise the demand so that no NaN/inf reaches the arithmetic below.
  const double thrust_d = Sanitise(w_in.thrust_N);
  const double tau1_d = Sanitise(w_in.tau_B.x());
  const double tau2_d = Sanitise(w_in.tau_B.y());
  const double tau3_d = Sanitise(w_in.tau_B.z());

  // Step 3 first in code order: the collective part must itself fit (4 f_min ≤ T ≤ 4 f_max).
  const double thrust = std::clamp(thrust_d, 4.0 * lo, 4.0 * hi);
  rep.thrust_saturated = thrust != thrust_d;
  const Vec4 base = 0.25 * thrust * kThrustPattern;

  // Step 2: roll/pitch contribution, scaled by β only if it does not fit with yaw = 0.
  const Vec4 rp = 0.25 * ((tau1_d / a) * kRollPattern + (tau2_d / a) * kPitchPattern);
  const double beta = LargestFeasibleScale(base, rp, lo, hi);
  rep.roll_pitch_scale = beta;
  rep.roll_pitch_saturated = beta < 1.0;
  const Vec4 base_rp = base + beta * rp;

  // Step 1: yaw contribution, clamped to what fits around thrust + roll/pitch.
  const Vec4 yaw = 0.25 * (tau3_d / k) * kYawPattern;
  const double gamma = LargestFeasibleScale(base_rp, yaw, lo, hi);
  rep.yaw_scale = tau3_d == 0.0 ? 1.0 : gamma;
  rep.yaw_saturated = tau3_d != 0.0 && gamma < 1.0;
  const Vec4 f = base_rp + gamma * yaw;

  // Last guard against rounding at the limits.
  RotorCommand cmd;
  for (int i = 0; i < 4; ++i) cmd.thrust_N[i] = std::clamp(f[i], lo, hi);
  rep.achieved = WrenchFromRotorThrusts(p, cmd);
  if (report) *report = rep;
  return cmd;
}

}  // namespace ibvs
