// Classical moment-based IBVS (issue 18's example plug-in and the baseline every MPC result is
// compared with): a proportional law on the virtual-plane features, inverted through their
// interaction matrix (2.28), with a velocity loop on the translational dynamics (3.2) — the
// Tahri–Chaumette scheme for image moments, made dynamic for a quadrotor.
//
// Features s = (s1, s2, s3, s4) of (2.27), reference s* (x_ref of (3.19): (0, 0, 1, 0)),
// error e = s − s* (e4 wrapped to (−π, π]). (2.28):
//   ṡ1 = −v1/Z* + s2 ψ̇,  ṡ2 = −v2/Z* − s1 ψ̇,  ṡ3 = −v3/Z*,  ṡ4 = −ψ̇.
// Asking ė = −Λ e (Λ = diag(λ, λ, λ_z, λ_ψ)) and solving (2.28) for the inputs:
//   ψ̇_d = λ_ψ e4,  v_d = Z* (λ e1 + s2 ψ̇_d,  λ e2 − s1 ψ̇_d,  λ_z e3),
// the desired velocity in V limited to speed_max (horizontal and vertical separately, the
// direction kept). The velocity loop on (3.2) v̇ = (ψ̇ v2, −ψ̇ v1, 0) + f:
//   f = k_v (v_d − v̂) − (ψ̇_d v̂2, −ψ̇_d v̂1, 0),
// then f3 in the range the thrust allows, g − T_max/m ≤ f3 ≤ g − T_min/m, and
// |f_h| ≤ (g − f3) tan(tilt_max): by (3.23) the thrust's vertical part is m (g − f3) and its
// horizontal part m |f_h|, so the tilt of b3 is atan(|f_h| / (g − f3)) ≤ tilt_max — the camera
// stays near level, the thesis's visibility means.
// Without a measurement: hold the last command for lost_hold_s, then hover (LostTargetPolicy).
// Pure algorithm: no MuJoCo, YAML or logging; only the inline parts of the testbed's headers,
// so the same source builds into `ibvs` and into a stand-alone plug-in library.
#pragma once

#include "control/outer_loop.hpp"
#include "plugin/plugin.hpp"

namespace ibvs::classical_ibvs {

struct Params {
  double gain_per_s = 0.6;           ///< λ of e1, e2, 1/s
  double height_gain_per_s = 0.6;    ///< λ_z of e3, 1/s
  double yaw_gain_per_s = 0.6;       ///< λ_ψ of e4, 1/s
  double velocity_gain_per_s = 3.0;  ///< k_v of the velocity loop, 1/s
  double speed_max_mps = 1.0;        ///< bound on |v_d| horizontally and on |v_d3|, m/s
  double tilt_max_rad = 0.1;         ///< bound on the tilt the horizontal f asks for, rad
  double yaw_rate_max_radps = 0.4;   ///< bound on |ψ̇_d|, rad/s
  Eigen::Vector4d reference = Eigen::Vector4d(0, 0, 1, 0);  ///< s*
  // From the scenario (plugin::ControllerContext)
  double z_star_m = 1.0;
  double gravity_mps2 = 9.8;
  double mass_kg = 1.2;
  double thrust_min_N = 0.0, thrust_max_N = 1e9;
  double lost_hold_s = 0.5;
};

/// The parameters from a scenario: controller.params (the keys and defaults above, checked) and
/// the context's vehicle, Z* and hold time.
Params ParamsFrom(const plugin::ControllerContext& c);

class ClassicalIbvs final : public OuterLoopController {
 public:
  explicit ClassicalIbvs(const Params& p) : p_(p), lost_(p.lost_hold_s) {}
  const char* name() const override { return "classical_ibvs"; }
  OuterCommand Compute(const OuterLoopInput& in) override;
  OuterLoopDiagnostics diagnostics() const override { return diag_; }

 private:
  Params p_;
  LostTargetPolicy lost_;
  OuterLoopDiagnostics diag_;
};

}  // namespace ibvs::classical_ibvs
