// Rotor mixer of thesis §2.3.1: thrust/torque ↔ rotor thrusts, (2.12)–(2.14), with saturation.
//
// Rotor order and geometry (X configuration, B = forward-right-down, see signals.hpp):
//   1 front-right, 2 rear-right, 3 rear-left, 4 front-left; arm length l; every rotor sits at
//   45° from b1, so its lever arm about b1 and b2 is (√2/2) l.
// Forward map (2.12) with the reaction torque τ_i = K_τ w_i² = k f_i, k = K_τ/K_T (2.13):
//   T  = f1 + f2 + f3 + f4
//   τ1 = (√2/2) l (f3 + f4 − f1 − f2)
//   τ2 = (√2/2) l (f1 + f4 − f2 − f3)
//   τ3 = k (f2 + f4 − f1 − f3)
// i.e. (T, τ) = diag(1, a, a, k) 𝓜 f with a = (√2/2) l and 𝓜 of (2.14). The rows of 𝓜 are
// orthogonal with squared norm 4, so 𝓜⁻¹ = 𝓜ᵀ/4 and the inverse is
//   f = ¼ [T·(1,1,1,1) + (τ1/a)·(−1,−1,1,1) + (τ2/a)·(1,−1,−1,1) + (τ3/k)·(−1,1,−1,1)].
//
// Saturation priority (MixWithSaturation), rotor thrusts limited to [f_min, f_max]:
//   1. Thrust and roll/pitch torque are kept exactly; the yaw torque is clamped to the largest
//      magnitude (same sign) that keeps every rotor inside the limits ("yaw given up first").
//   2. If thrust + roll/pitch alone (yaw = 0) is infeasible, the roll/pitch torque vector is
//      scaled by the largest β ∈ [0, 1] (direction kept) that fits at the demanded thrust; any
//      yaw torque that still fits around that is then added back (as in step 1).
//   3. If the thrust itself is outside [4 f_min, 4 f_max] it is clamped to that range, and
//      steps 1–2 run at the clamped thrust (at 4 f_max or 4 f_min no torque fits: β = 0).
// Non-finite demands are sanitised (NaN → 0, ±inf → ±1e12) so the output is never NaN, and the
// result is clamped to the limits as a last guard against rounding.
#pragma once

#include "common/signals.hpp"

namespace ibvs {

struct MixerParams {
  double arm_length_m = 0.225;             ///< l, centre to rotor axis, m
  double yaw_moment_per_thrust_m = 0.016;  ///< k = K_τ / K_T, N·m per N of rotor thrust
  double rotor_thrust_min_N = 0.0;         ///< lower limit of each rotor thrust, N
  double rotor_thrust_max_N = 5.88;        ///< upper limit of each rotor thrust, N
};

/// What MixWithSaturation had to give up (scales are achieved / demanded, 1 = untouched).
struct MixerReport {
  bool yaw_saturated = false;         ///< τ3 reduced (step 1)
  bool roll_pitch_saturated = false;  ///< (τ1, τ2) scaled (step 2)
  bool thrust_saturated = false;      ///< T clamped (step 3)
  double yaw_scale = 1.0;             ///< τ3_achieved / τ3_demanded (1 when τ3_demanded = 0)
  double roll_pitch_scale = 1.0;      ///< β of step 2
  BodyWrenchCommand achieved;         ///< wrench produced by the returned rotor thrusts
};

/// (2.12) forward map: rotor thrusts → total thrust T and body torque τ^c.
BodyWrenchCommand WrenchFromRotorThrusts(const MixerParams& p, const RotorCommand& f);

/// (2.14) exact inverse without limits (may return thrusts outside [f_min, f_max]).
RotorCommand RotorThrustsFromWrench(const MixerParams& p, const BodyWrenchCommand& w);

/// (2.14) inverse with rotor saturation and the priority documented above. No allocation.
RotorCommand MixWithSaturation(const MixerParams& p, const BodyWrenchCommand& w,
                               MixerReport* report = nullptr);

}  // namespace ibvs
