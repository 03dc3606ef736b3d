// Outer-loop command → inner-loop set-point: input transformation (3.23), yaw reference (3.24),
// and the forward map (3.1).
//
// (3.1) f = g E3 − R_VC E3 T/m with R_VC = Ry(θ) Rx(φ) (2.3), R_VC E3 = (sθ cφ, −sφ, cθ cφ):
//   f1 = −(T/m) sθ cφ,   f2 = (T/m) sφ,   f3 = g − (T/m) cθ cφ        (left half of (3.23))
// Inverse (right half of (3.23)), with ρ = ‖(f1, f2, f3 − g)‖ = T/m:
//   T_d = m ρ,   φ_d = asin(f2 / ρ),   θ_d = atan2(−f1, g − f3).
// The thesis writes θ_d = atan(f1 / (f3 − g)). Both agree whenever f3 < g (thrust has an upward
// component — normal flight, cθ cφ > 0). For f3 ≥ g the atan form returns a θ whose forward map
// gives f3 < g again (wrong quadrant; at f3 = g it even returns the wrong sign of ±π/2), so the
// atan2 form is used: it inverts (3.1) for every f with cφ > 0 (for f3 > g that means |θ_d| >
// π/2, i.e. inverted flight; the outer loop's constraints (3.25) keep f away from there).
// Degenerate ρ = 0 (free fall demanded): T_d = 0 and a level attitude is returned.
//
// (3.24) ψ_d(k+1) = ψ_m(k) + ψ̇_d(k) Ts, wrapped to (−π, π]. The feed-forward fields of the
// set-point (η̇_d, η̈_d) are left at zero: ψ_d is held constant over the period.
#pragma once

#include "common/signals.hpp"

namespace ibvs {

/// (3.23)–(3.24): u = (ψ̇_d, f_V) → (T_d, φ_d, θ_d, ψ_d). mass_kg m, g in m/s², ψ_m in rad,
/// Ts_s the outer-loop period.
AttitudeSetpoint SetpointFromOuterCommand(const OuterCommand& u, double mass_kg, double g,
                                          double psi_measured_rad, double Ts_s);

/// (3.1) forward map: thrust T (N) and roll/pitch of η → f (m/s², in V). Yaw is not used.
Vec3 OuterInputFromThrustAttitude(double thrust_N, const EulerRPY& eta, double mass_kg, double g);

/// The thesis's literal θ_d = atan(f1 / (f3 − g)) of (3.23), kept for the erratum test.
double ThesisPitchFromOuterInput(const Vec3& f_V, double g);

}  // namespace ibvs
