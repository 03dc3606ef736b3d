// Point geometry on the real and virtual image planes (thesis §2.4.1–2.4.2, §4.3.3).
//
//   (2.16)        u^c = λ p_x^c / p_z^c, n^c = λ p_y^c / p_z^c       (metres on the sensor)
//   (2.19)        real-plane interaction matrix L_c (6 columns: v^c, Ω^c)
//   (2.20)–(2.21) re-projection to the virtual plane: [u^v n^v λ]^T = λ/λ0 · R_VC [u^c n^c λ]^T,
//                 λ0 = E3^T R_VC [u^c n^c λ]^T
//   (2.26)        virtual-plane interaction matrix L_v (4 columns: v^v, ψ̇)
//   (4.4)         exact re-projection to a virtual plane whose origin O_v is displaced by −d^c
//                 from O_c: [u^v n^v λ]^T = λ q / (E3^T q), q = R_VC([u^c n^c λ]^T + λ/p_z^c d^c)
//   (4.7)         its approximation at the desired pose: [u^v n^v] ≈ [û^v n̂^v] + λ/(s3 Z*) d^c_12
//
// Pixels follow common/camera_model.hpp (column along c1, row along c2).
#pragma once

#include <Eigen/Core>

#include "common/camera_model.hpp"
#include "common/frames.hpp"

namespace ibvs {

/// Pixel → undistorted metric sensor-plane coordinates (u^c, n^c) of (2.16), m.
/// With distortion, the pixel is normalised by λ, undistorted (Undistort) and scaled back.
Vec2 SensorPointFromPixel(const CameraIntrinsics& K, const Vec2& px);

/// (2.20)–(2.21) re-projection of a real-plane point (u^c, n^c) (m) through R_VC = Ry(θ)Rx(φ).
/// Writes λ0 of (2.21) (> 0 when the ray points below the horizon) to *lambda0_m if given.
Vec2 VirtualFromReal(const Vec2& uv_C_m, const Mat3& R_VC, double focal_length_m,
                     double* lambda0_m = nullptr);

/// (4.4) exact re-projection onto the virtual plane of the COG-centred V (origin O_v, with
/// O_c = O_v + R_NC d^c). p_z^c is the depth of the point along c3 (m); for a ground point it is
/// λ Z_c / λ0 with Z_c the height of O_c above the target plane. Writes the denominator
/// E3^T q (m, > 0 when O_v is above the point) to *denominator_m if given.
Vec2 VirtualFromRealWithOffset(const Vec2& uv_C_m, const Mat3& R_VC, double focal_length_m,
                               double p_z_C_m, const Vec3& d_C_m, double* denominator_m = nullptr);

/// (2.19) L_c: d/dt (u^c, n^c) = L_c [v^c; Ω^c] (point at depth p_z^c, m; λ in m).
Eigen::Matrix<double, 2, 6> InteractionMatrixReal(const Vec2& uv_C_m, double p_z_C_m,
                                                  double focal_length_m);

/// (2.26) L_v: d/dt (u^v, n^v) = L_v [v^v; ψ̇] (point at depth p_z^v, m; λ in m).
Eigen::Matrix<double, 2, 4> InteractionMatrixVirtual(const Vec2& uv_V_m, double p_z_V_m,
                                                     double focal_length_m);

}  // namespace ibvs
