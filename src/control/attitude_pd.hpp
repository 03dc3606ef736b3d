// Inner-loop attitude tracking of thesis §3.7: dynamics inversion (3.33)–(3.38) + PD (3.40)/(3.41).
//
// Rotational dynamics (2.7) with Ω = M(η) η̇ (2.10)/(3.33) and Ω̇ = Ṁ(η, η̇) η̇ + M(η) η̈ (3.34):
//   τ^c = I (Ṁ η̇ + M η̈) + Ω × (I Ω)
//       = D(η) η̈ + c(η, η̇),   D = I M,   c = I Ṁ η̇ + (M η̇) × (I M η̇).
// (The thesis's (3.36)–(3.37) write the same thing, but its C(η, η̇) mixes a matrix acting on η̇
// with a vector; here c(η, η̇) is the vector term above, derived directly from (2.7), (2.10).)
// With M = [1 0 −sθ; 0 cφ cθsφ; 0 −sφ cθcφ] (2.10):
//   Ṁ = [0  0       −cθ θ̇                ;
//        0  −sφ φ̇   −sθ sφ θ̇ + cθ cφ φ̇     ;
//        0  −cφ φ̇   −sθ cφ θ̇ − cθ sφ φ̇     ].
// Dynamics inversion (3.38): τ^c = D(η) τ̃ + c(η, η̇), which turns (2.7) into η̈ = τ̃ (3.39).
// PD law on e_d = η_d − η (yaw component wrapped to (−π, π]):
//   (3.40) τ̃ = η̈_d + Kp e_d + Kd (η̇_d − η̇)     (use_feedforward = true)
//   (3.41) τ̃ = Kp e_d − Kd η̇                     (use_feedforward = false, thesis default)
// so that e = η − η_d obeys ë = −Kp e − Kd ė (3.43) for a constant (or fed-forward) set-point.
// η and η̇ are taken from the IMU reading (ImuReading::euler, ::euler_rate); Ω is rebuilt as
// M(η) η̇ so the inversion is self-consistent. No singularity: M is never inverted.
#pragma once

#include "common/signals.hpp"

namespace ibvs {

struct AttitudePdParams {
  Vec3 kp = Vec3(3600.0, 3600.0, 3600.0);  ///< Kp diagonal (roll, pitch, yaw), 1/s² (§3.8.5)
  Vec3 kd = Vec3(100.0, 100.0, 100.0);     ///< Kd diagonal, 1/s (§3.8.5)
  Mat3 inertia_B = Eigen::Vector3d(0.013, 0.013, 0.023).asDiagonal();  ///< Î in B, kg·m² (§3.8.1)
  bool use_feedforward = false;  ///< true: (3.40) with η̇_d, η̈_d; false: (3.41)
};

/// Ṁ(η, η̇): time derivative of M(η) (2.10) along η̇.
Mat3 EulerRateToBodyRateDerivative(const EulerRPY& eta, const Vec3& eta_dot);

/// c(η, η̇) = I Ṁ η̇ + (M η̇) × (I M η̇): torque needed for η̈ = 0, N·m in B.
Vec3 AttitudeBiasTorque(const Mat3& inertia_B, const EulerRPY& eta, const Vec3& eta_dot);

/// Virtual input τ̃ of (3.40)/(3.41), rad/s².
Vec3 AttitudePdVirtualInput(const AttitudePdParams& p, const AttitudeSetpoint& sp,
                            const ImuReading& imu);

/// (3.38) body torque τ^c, N·m in B, for the set-point sp given the IMU reading.
Vec3 AttitudePdTorque(const AttitudePdParams& p, const AttitudeSetpoint& sp, const ImuReading& imu);

}  // namespace ibvs
