// Aerodynamic drag of the airframe in wind.
//
// Relative air velocity: v_rel_N = v_NB_N − wind_N (the body's velocity relative to the air),
// v_rel_B = R_NBᵀ v_rel_N. Per body axis i (quadratic bluff-body drag plus optional linear
// rotor drag):
//   F_B,i = −½ ρ (C_d A)_i |v_rel_B,i| v_rel_B,i − k_i v_rel_B,i
//   F_N = R_NB F_B,   τ_B = r_cp_B × F_B   (drag applied at the centre of pressure r_cp_B)
// The plant takes QuadrotorPlant::SetExternalWrench(force_N, torque_B).
//
// Default coefficients, for the thesis's 1.2-kg, 450-mm (motor-to-motor diagonal, arm
// 0.225 m) quadrotor — estimates, not measurements:
//   x, y: projected side area ≈ 0.025 m² (central body + battery ≈ 0.10 × 0.06 m, two arms and
//         motors seen from the side ≈ 0.013 m², rotors edge-on and landing gear ≈ 0.005 m²) with
//         C_d ≈ 1.0 (bluff body) → C_d A = 0.025 m². At 5 m/s: 0.38 N (≈ 2° of tilt at hover).
//   z:    projected top area ≈ 0.1 m² (body, arms, electronics ≈ 0.04 m² plus about a third of
//         the 0.2 m² swept by four 10-inch rotors, standing for their added axial-flow drag)
//         with C_d ≈ 1.2 (flat plate normal to the flow: 1.17–1.28) → C_d A = 0.12 m².
//   ρ = 1.225 kg/m³ (ISA sea level, 15 °C).
//   Linear rotor drag (blade flapping / induced drag, ∝ v in the rotor plane) is off by
//   default (k = 0); identified values for vehicles of this class are of order 0.1–0.4 N per
//   m/s along b1, b2 — set it from data when available.
//   Drag torque: modelled only through an offset centre of pressure, default r_cp_B = 0 (no
//   torque). Rotational (yaw/roll) aerodynamic damping is not modelled.
#pragma once

#include "common/frames.hpp"

namespace ibvs {

struct DragParams {
  double air_density_kgpm3 = 1.225;            ///< ρ, kg/m³
  Vec3 cd_area_B_m2{0.025, 0.025, 0.12};       ///< (C_d A) along b1, b2, b3, m²
  Vec3 linear_drag_B_Nspm = Vec3::Zero();      ///< k along b1, b2, b3, N/(m/s)
  Vec3 center_of_pressure_B_m = Vec3::Zero();  ///< r_cp relative to the COG, in B, m
};

struct AeroWrench {
  Vec3 force_N = Vec3::Zero();   ///< drag force expressed in N, N
  Vec3 force_B = Vec3::Zero();   ///< the same force expressed in B, N
  Vec3 torque_B = Vec3::Zero();  ///< about the COG, expressed in B, N m
  Vec3 v_rel_B = Vec3::Zero();   ///< velocity of B relative to the air, in B, m/s
};

/// Drag wrench at the COG. R_NB: orientation of B in N; v_NB_N: body velocity in N (m/s);
/// wind_N: air velocity in N (m/s).
AeroWrench ComputeAeroDrag(const DragParams& p, const Mat3& R_NB, const Vec3& v_NB_N,
                           const Vec3& wind_N);

}  // namespace ibvs
