#include "control/attitude_pd.hpp"

#include <cmath>

namespace ibvs {

Mat3 EulerRateToBodyRateDerivative(const EulerRPY& eta, const Vec3& eta_dot) {
  const double sf = std::sin(eta.roll_rad), cf = std::cos(eta.roll_rad);
  const double st = std::sin(eta.pitch_rad), ct = std::cos(eta.pitch_rad);
  const double df = eta_dot.x(), dt = eta_dot.y();
  Mat3 Md;
  Md << 0.0, 0.0, -ct * dt,                         //
      0.0, -sf * df, -st * sf * dt + ct * cf * df,  //
      0.0, -cf * df, -st * cf * dt - ct * sf * df;
  return Md;
}

Vec3 AttitudeBiasTorque(const Mat3& inertia_B, const EulerRPY& eta, const Vec3& eta_dot) {
  const Vec3 w_B = EulerRateToBodyRate(eta) * eta_dot;
  return inertia_B * (EulerRateToBodyRateDerivative(eta, eta_dot) * eta_dot) +
         w_B.cross(inertia_B * w_B);
}

Vec3 AttitudePdVirtualInput(const AttitudePdParams& p, const AttitudeSetpoint& sp,
                            const ImuReading& imu) {
  // Tracking error η_d − η, every component wrapped to (−π, π] (yaw is the one that matters).
  const Vec3 eta = imu.euler.vec();
  const Vec3 eta_d = sp.euler_d.vec();
  Vec3 err;
  for (int i = 0; i < 3; ++i) err[i] = WrapAngle(eta_d[i] - eta[i]);

  // (3.40) with feed-forward, or its simplification (3.41).
  if (p.use_feedforward) {
    return sp.euler_accel_d + p.kp.cwiseProduct(err) +
           p.kd.cwiseProduct(sp.euler_rate_d - imu.euler_rate);
  }
  return p.kp.cwiseProduct(err) - p.kd.cwiseProduct(imu.euler_rate);
}

Vec3 AttitudePdTorque(const AttitudePdParams& p, const AttitudeSetpoint& sp,
                      const ImuReading& imu) {
  // (3.38) τ = D(η) τ̃ + c(η, η̇), D = I M(η).
  const Vec3 tau_virtual = AttitudePdVirtualInput(p, sp, imu);
  const Mat3 D = p.inertia_B * EulerRateToBodyRate(imu.euler);
  return D * tau_virtual + AttitudeBiasTorque(p.inertia_B, imu.euler, imu.euler_rate);
}

}  // namespace ibvs
