#include "control/input_transform.hpp"

#include <algorithm>
#include <cmath>

namespace ibvs {

AttitudeSetpoint SetpointFromOuterCommand(const OuterCommand& u, double mass_kg, double g,
                                          double psi_measured_rad, double Ts_s) {
  AttitudeSetpoint sp;
  const Vec3& f = u.f_V;

  // Thrust magnitude per unit mass ρ = ‖(f1, f2, f3 − g)‖ = T/m.
  const double a3 = f.z() - g;
  const double rho = std::sqrt(f.x() * f.x() + f.y() * f.y() + a3 * a3);
  sp.thrust_N = mass_kg * rho;

  // Roll and pitch (3.23), atan2 form for θ; level when no thrust is demanded.
  if (rho > 0.0) {
    sp.euler_d.roll_rad = std::asin(std::clamp(f.y() / rho, -1.0, 1.0));
    // (+ 0.0 turns −0 into +0 so that atan2(±0, ±0) gives 0, not ±π.)
    sp.euler_d.pitch_rad = std::atan2(-f.x() + 0.0, -a3 + 0.0);
  }

  // (3.24) yaw reference integrated from the measured yaw.
  sp.euler_d.yaw_rad = WrapAngle(psi_measured_rad + u.psi_rate_d * Ts_s);
  return sp;
}

Vec3 OuterInputFromThrustAttitude(double thrust_N, const EulerRPY& eta, double mass_kg, double g) {
  // (3.1) f = g E3 − R_VC E3 T/m.
  return g * Vec3::UnitZ() - RotationVirtualFromCamera(eta) * Vec3::UnitZ() * (thrust_N / mass_kg);
}

double ThesisPitchFromOuterInput(const Vec3& f_V, double g) {
  return std::atan(f_V.x() / (f_V.z() - g));
}

}  // namespace ibvs
