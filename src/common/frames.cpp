#include "common/frames.hpp"

#include <algorithm>
#include <cmath>

namespace ibvs {

Mat3 Rx(double phi) {
  const double c = std::cos(phi), s = std::sin(phi);
  Mat3 R;
  R << 1, 0, 0, 0, c, -s, 0, s, c;
  return R;
}

Mat3 Ry(double theta) {
  const double c = std::cos(theta), s = std::sin(theta);
  Mat3 R;
  R << c, 0, s, 0, 1, 0, -s, 0, c;
  return R;
}

Mat3 Rz(double psi) {
  const double c = std::cos(psi), s = std::sin(psi);
  Mat3 R;
  R << c, -s, 0, s, c, 0, 0, 0, 1;
  return R;
}

Mat3 RotationFromEuler(const EulerRPY& e) {
  return Rz(e.yaw_rad) * Ry(e.pitch_rad) * Rx(e.roll_rad);
}

EulerRPY EulerFromRotation(const Mat3& R) {
  // From the last row and first column of (2.1): R31 = −sθ, R32 = cθ sφ, R33 = cθ cφ,
  // R11 = cθ cψ, R21 = cθ sψ.
  EulerRPY e;
  e.pitch_rad = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  e.roll_rad = std::atan2(R(2, 1), R(2, 2));
  e.yaw_rad = std::atan2(R(1, 0), R(0, 0));
  return e;
}

Mat3 RotationVirtualFromCamera(const EulerRPY& e) { return Ry(e.pitch_rad) * Rx(e.roll_rad); }

Mat3 EulerRateToBodyRate(const EulerRPY& e) {
  const double sf = std::sin(e.roll_rad), cf = std::cos(e.roll_rad);
  const double st = std::sin(e.pitch_rad), ct = std::cos(e.pitch_rad);
  Mat3 M;
  M << 1, 0, -st, 0, cf, ct * sf, 0, -sf, ct * cf;
  return M;
}

Mat3 BodyRateToEulerRate(const EulerRPY& e) {
  const double sf = std::sin(e.roll_rad), cf = std::cos(e.roll_rad);
  const double ct = std::cos(e.pitch_rad), tt = std::tan(e.pitch_rad);
  Mat3 W;
  W << 1, sf * tt, cf * tt, 0, cf, -sf, 0, sf / ct, cf / ct;
  return W;
}

Mat3 Skew(const Vec3& a) {
  Mat3 S;
  S << 0, -a.z(), a.y(), a.z(), 0, -a.x(), -a.y(), a.x(), 0;
  return S;
}

Mat3 FlipYZ() { return Eigen::Vector3d(1, -1, -1).asDiagonal(); }
Vec3 PositionNFromW(const Vec3& p_W) { return {p_W.x(), -p_W.y(), -p_W.z()}; }
Vec3 PositionWFromN(const Vec3& p_N) { return {p_N.x(), -p_N.y(), -p_N.z()}; }
Mat3 RotationNBFromWF(const Mat3& R_WF) { return FlipYZ() * R_WF * FlipYZ(); }
Mat3 RotationWFFromNB(const Mat3& R_NB) { return FlipYZ() * R_NB * FlipYZ(); }
Vec3 VectorBFromF(const Vec3& v_F) { return {v_F.x(), -v_F.y(), -v_F.z()}; }
Vec3 VectorFFromB(const Vec3& v_B) { return {v_B.x(), -v_B.y(), -v_B.z()}; }

double WrapAngle(double a) {
  a = std::fmod(a + M_PI, 2.0 * M_PI);
  if (a <= 0.0) a += 2.0 * M_PI;
  return a - M_PI;
}

}  // namespace ibvs
