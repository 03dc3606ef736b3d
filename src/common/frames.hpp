// Frame conventions and rotations of thesis §2.2 (equations (2.1)–(2.3), (2.8)–(2.10)).
//
//   N   inertial frame, north-east-down (n1 north, n2 east, n3 down).
//   B   body frame at the COG: b1 forward, b2 right, b3 down (FRD).
//   C   camera frame: c1 = image column direction, c2 = image row direction, c3 = optical axis.
//       With the camera under the centre looking down, C has the orientation of B (§2.2).
//   V   virtual camera frame: origin and yaw of C, c3v parallel to n3 (R_NV = Rz(ψ), (2.2)).
//   W   MuJoCo's world frame, z up: w1 = n1, w2 = −n2, w3 = −n3.
//
// Only this header (and frames.cpp) knows how W relates to N; the plant and the renderer call
// these functions whenever a MuJoCo quantity enters or leaves the project (src/README.md).
// MuJoCo bodies and cameras use their own z-up axes: a MuJoCo body frame is FLU
// (forward-left-up) and a MuJoCo camera looks along its −z with +y up in the image, so both
// relate to B and C by the same diag(1, −1, −1) flip as W relates to N.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace ibvs {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

/// ZYX Euler angles η = (φ roll, θ pitch, ψ yaw) in rad, as in (2.1).
struct EulerRPY {
  double roll_rad = 0.0;   ///< φ, rotation about the second intermediate X axis
  double pitch_rad = 0.0;  ///< θ, rotation about the first intermediate Y axis
  double yaw_rad = 0.0;    ///< ψ, rotation about n3
  Vec3 vec() const { return {roll_rad, pitch_rad, yaw_rad}; }
  static EulerRPY from(const Vec3& v) { return {v.x(), v.y(), v.z()}; }
};

Mat3 Rx(double phi);
Mat3 Ry(double theta);
Mat3 Rz(double psi);

/// (2.1) R_NC = Rz(ψ) Ry(θ) Rx(φ): maps vectors expressed in C (or B) to N.
Mat3 RotationFromEuler(const EulerRPY& eta);
/// Inverse of (2.1) for θ in (−π/2, π/2); ψ and φ in (−π, π].
EulerRPY EulerFromRotation(const Mat3& R_NB);
/// (2.3) R_VC = Ry(θ) Rx(φ).
Mat3 RotationVirtualFromCamera(const EulerRPY& eta);
/// (2.10) M(η): Ω^c = M(η) η̇.
Mat3 EulerRateToBodyRate(const EulerRPY& eta);
/// (2.8) W(η) = M(η)^{-1}: η̇ = W(η) Ω^c. Singular at θ = ±π/2.
Mat3 BodyRateToEulerRate(const EulerRPY& eta);
/// [a]× of (2.6): skew(a) b = a × b.
Mat3 Skew(const Vec3& a);

// ---- The one place where MuJoCo's W (z-up) meets N (NED) ----------------------------------
/// diag(1, −1, −1): R_NW = R_WN = R_BF = R_FB (F = MuJoCo FLU body / camera axes).
Mat3 FlipYZ();
Vec3 PositionNFromW(const Vec3& p_W);
Vec3 PositionWFromN(const Vec3& p_N);
/// Orientation of B in N from the orientation of a MuJoCo body (FLU axes) in W.
Mat3 RotationNBFromWF(const Mat3& R_WF);
Mat3 RotationWFFromNB(const Mat3& R_NB);
/// A body-frame vector (angular velocity, torque) from MuJoCo FLU axes to B (FRD) and back.
Vec3 VectorBFromF(const Vec3& v_F);
Vec3 VectorFFromB(const Vec3& v_B);

/// Wrap an angle to (−π, π].
double WrapAngle(double a);

}  // namespace ibvs
