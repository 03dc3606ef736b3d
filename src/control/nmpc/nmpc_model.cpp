// Prediction model (2.28)+(3.2), Euler step (3.16)–(3.17) and input transformation (3.23).
#include "control/nmpc/nmpc_model.hpp"

#include <algorithm>
#include <cmath>

namespace ibvs::nmpc {

State ContinuousDynamics(const State& x, const Input& u, double z_star_m) {
  const double inv_z = 1.0 / z_star_m;
  const double r = u[kPsiRate];
  State dx;
  // (2.28): image-moment kinematics in V
  dx[kS1] = -inv_z * x[kV1] + x[kS2] * r;
  dx[kS2] = -inv_z * x[kV2] - x[kS1] * r;
  dx[kS3] = -inv_z * x[kV3];
  dx[kS4] = -r;
  // (3.2): translational dynamics in V with the transformed input f of (3.1)
  dx[kV1] = x[kV2] * r + u[kF1];
  dx[kV2] = -x[kV1] * r + u[kF2];
  dx[kV3] = u[kF3];
  return dx;
}

State DiscreteStep(const State& x, const Input& u, double T_s, double z_star_m) {
  return x + T_s * ContinuousDynamics(x, u, z_star_m);
}

StateMatrix StepJacobianState(const Input& u, double T_s, double z_star_m) {
  const double a = T_s * u[kPsiRate];
  const double b = T_s / z_star_m;
  StateMatrix A = StateMatrix::Identity();
  // The 7×7 matrix of (3.17)
  A(kS1, kS2) = a;
  A(kS1, kV1) = -b;
  A(kS2, kS1) = -a;
  A(kS2, kV2) = -b;
  A(kS3, kV3) = -b;
  A(kV1, kV2) = a;
  A(kV2, kV1) = -a;
  return A;
}

InputMatrix StepJacobianInput(const State& x, double T_s) {
  InputMatrix B = InputMatrix::Zero();
  // Input matrix of (3.17) plus the bilinear ψ̇ column
  B(kS1, kPsiRate) = T_s * x[kS2];
  B(kS2, kPsiRate) = -T_s * x[kS1];
  B(kS4, kPsiRate) = -T_s;
  B(kV1, kPsiRate) = T_s * x[kV2];
  B(kV2, kPsiRate) = -T_s * x[kV1];
  B(kV1, kF1) = T_s;
  B(kV2, kF2) = T_s;
  B(kV3, kF3) = T_s;
  return B;
}

ThrustAttitude InputToThrustAttitude(const Input& u, double mass_kg, double g) {
  const double f1 = u[kF1], f2 = u[kF2], f3g = u[kF3] - g;
  const double n = std::sqrt(f1 * f1 + f2 * f2 + f3g * f3g);
  ThrustAttitude ta;
  ta.thrust_N = mass_kg * n;
  ta.roll_rad = n > 0.0 ? std::asin(std::clamp(f2 / n, -1.0, 1.0)) : 0.0;
  ta.pitch_rad = std::atan(f1 / f3g);
  return ta;
}

Input ThrustAttitudeToInput(double psi_rate_radps, const ThrustAttitude& ta, double mass_kg,
                            double g) {
  const double a = ta.thrust_N / mass_kg;
  const double cphi = std::cos(ta.roll_rad);
  Input u;
  u[kPsiRate] = psi_rate_radps;
  u[kF1] = -a * std::sin(ta.pitch_rad) * cphi;
  u[kF2] = a * std::sin(ta.roll_rad);
  u[kF3] = -a * std::cos(ta.pitch_rad) * cphi + g;
  return u;
}

SmoothInputConstraints EvaluateSmoothConstraints(const Input& u, const InputLimits& lim) {
  const double f1 = u[kF1], f2 = u[kF2], f3g = u[kF3] - lim.g;
  const double n2 = f1 * f1 + f2 * f2 + f3g * f3g;
  const double s = std::sin(lim.roll_max_rad);
  const double t = std::tan(lim.pitch_max_rad);
  SmoothInputConstraints c;
  c.roll = f2 * f2 - s * s * n2;
  c.pitch_pos = f1 + t * f3g;   //  f1 − t (g − f3)
  c.pitch_neg = -f1 + t * f3g;  // −f1 − t (g − f3)
  c.thrust_sq = n2;
  return c;
}

bool SatisfiesSmoothConstraints(const Input& u, const InputLimits& lim, double tol) {
  if (std::abs(u[kPsiRate]) > lim.yaw_rate_max_radps + tol) return false;
  const SmoothInputConstraints c = EvaluateSmoothConstraints(u, lim);
  if (lim.tilt && (c.roll > tol || c.pitch_pos > tol || c.pitch_neg > tol)) return false;
  if (lim.thrust) {
    const double lo = lim.thrust_min_N / lim.mass_kg, hi = lim.thrust_max_N / lim.mass_kg;
    if (c.thrust_sq < lo * lo - tol || c.thrust_sq > hi * hi + tol) return false;
  }
  return true;
}

bool SatisfiesAttitudeConstraints(const Input& u, const InputLimits& lim, double tol) {
  if (std::abs(u[kPsiRate]) > lim.yaw_rate_max_radps + tol) return false;
  if (!(u[kF3] < lim.g)) return false;
  const ThrustAttitude ta = InputToThrustAttitude(u, lim.mass_kg, lim.g);
  if (lim.tilt && (std::abs(ta.roll_rad) > lim.roll_max_rad + tol ||
                   std::abs(ta.pitch_rad) > lim.pitch_max_rad + tol)) {
    return false;
  }
  if (lim.thrust &&
      (ta.thrust_N < lim.thrust_min_N - tol || ta.thrust_N > lim.thrust_max_N + tol)) {
    return false;
  }
  return true;
}

Input ProjectToInputLimits(const Input& u, const InputLimits& lim) {
  const double f1 = u[kF1], f2 = u[kF2], gf3 = lim.g - u[kF3];
  const double n = std::sqrt(f1 * f1 + f2 * f2 + gf3 * gf3);
  // Thrust and tilt of (3.23); atan2 also covers g − f3 ≤ 0 (then the tilt clamps)
  ThrustAttitude ta;
  ta.thrust_N = lim.mass_kg * n;
  ta.roll_rad = n > 0.0 ? std::asin(std::clamp(f2 / n, -1.0, 1.0)) : 0.0;
  ta.pitch_rad = std::atan2(-f1, gf3);
  // Clamp each to its limit
  if (lim.tilt) {
    ta.roll_rad = std::clamp(ta.roll_rad, -lim.roll_max_rad, lim.roll_max_rad);
    ta.pitch_rad = std::clamp(ta.pitch_rad, -lim.pitch_max_rad, lim.pitch_max_rad);
  } else if (gf3 <= 0.0) {
    ta.pitch_rad = 0.0;
  }
  if (lim.thrust) ta.thrust_N = std::clamp(ta.thrust_N, lim.thrust_min_N, lim.thrust_max_N);
  const double psi_rate = std::clamp(u[kPsiRate], -lim.yaw_rate_max_radps, lim.yaw_rate_max_radps);
  return ThrustAttitudeToInput(psi_rate, ta, lim.mass_kg, lim.g);
}

}  // namespace ibvs::nmpc
