#include "features/virtual_plane.hpp"

namespace ibvs {

Vec2 SensorPointFromPixel(const CameraIntrinsics& K, const Vec2& px) {
  // (2.16) inverse: pixel → sensor metres (still distorted).
  const Vec2 uv_d_m = SensorFromPixel(K, px);
  if (!K.has_distortion()) return uv_d_m;
  // Undistort on normalised coordinates x/z = u/λ, then back to metres.
  const double lambda = K.focal_length_m;
  return Undistort(K, uv_d_m / lambda) * lambda;
}

Vec2 VirtualFromReal(const Vec2& uv_C_m, const Mat3& R_VC, double focal_length_m,
                     double* lambda0_m) {
  // (2.21) λ0 = E3^T R_VC [u^c n^c λ]^T.
  const Vec3 ray_V = R_VC * Vec3(uv_C_m.x(), uv_C_m.y(), focal_length_m);
  if (lambda0_m != nullptr) *lambda0_m = ray_V.z();
  // (2.20) scale the rotated ray back onto the plane at distance λ.
  return ray_V.head<2>() * (focal_length_m / ray_V.z());
}

Vec2 VirtualFromRealWithOffset(const Vec2& uv_C_m, const Mat3& R_VC, double focal_length_m,
                               double p_z_C_m, const Vec3& d_C_m, double* denominator_m) {
  // (4.4) last line: q = R_VC([u^c n^c λ]^T + λ/p_z^c d^c), the ray from O_v scaled by λ/p_z^c.
  const Vec3 ray_C = Vec3(uv_C_m.x(), uv_C_m.y(), focal_length_m);
  const Vec3 q_V = R_VC * (ray_C + (focal_length_m / p_z_C_m) * d_C_m);
  if (denominator_m != nullptr) *denominator_m = q_V.z();
  // Normalise so that the third component is λ.
  return q_V.head<2>() * (focal_length_m / q_V.z());
}

Eigen::Matrix<double, 2, 6> InteractionMatrixReal(const Vec2& uv_C_m, double p_z_C_m,
                                                  double focal_length_m) {
  const double u = uv_C_m.x(), n = uv_C_m.y(), l = focal_length_m, z = p_z_C_m;
  // (2.19), columns (v1, v2, v3, Ω1, Ω2, Ω3) in C.
  Eigen::Matrix<double, 2, 6> L;
  L << -l / z, 0.0, u / z, u * n / l, -(l * l + u * u) / l, n,  //
      0.0, -l / z, n / z, (l * l + n * n) / l, -u * n / l, -u;
  return L;
}

Eigen::Matrix<double, 2, 4> InteractionMatrixVirtual(const Vec2& uv_V_m, double p_z_V_m,
                                                     double focal_length_m) {
  const double u = uv_V_m.x(), n = uv_V_m.y(), l = focal_length_m, z = p_z_V_m;
  // (2.26), columns (v1, v2, v3, ψ̇) in V.
  Eigen::Matrix<double, 2, 4> L;
  L << -l / z, 0.0, u / z, n,  //
      0.0, -l / z, n / z, -u;
  return L;
}

}  // namespace ibvs
