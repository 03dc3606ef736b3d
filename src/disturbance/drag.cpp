#include "disturbance/drag.hpp"

namespace ibvs {

AeroWrench ComputeAeroDrag(const DragParams& p, const Mat3& R_NB, const Vec3& v_NB_N,
                           const Vec3& wind_N) {
  AeroWrench out;
  // Relative air velocity in B.
  out.v_rel_B = R_NB.transpose() * (v_NB_N - wind_N);
  // Quadratic (per axis, sign-preserving) plus linear drag in B.
  const Vec3& v = out.v_rel_B;
  out.force_B =
      -0.5 * p.air_density_kgpm3 * p.cd_area_B_m2.cwiseProduct(v.cwiseAbs()).cwiseProduct(v) -
      p.linear_drag_B_Nspm.cwiseProduct(v);
  // Express in N; torque from the centre-of-pressure offset.
  out.force_N = R_NB * out.force_B;
  out.torque_B = p.center_of_pressure_B_m.cross(out.force_B);
  return out;
}

}  // namespace ibvs
