// High-gain observer of thesis §3.3 for the linear velocity v^v, (3.1)–(3.11), re-derived.
//
// Model: image kinematics (2.28) and translational dynamics in V (3.2), u = (ψ̇, f1, f2, f3):
//   ṡ1 = −v1/Z* + s2 ψ̇      v̇1 =  ψ̇ v2 + f1
//   ṡ2 = −v2/Z* − s1 ψ̇      v̇2 = −ψ̇ v1 + f2
//   ṡ3 = −v3/Z*             v̇3 = f3
// (Erratum: the thesis's (3.3) writes ẋ2 = −x6/Z* + x1 u1 and (3.4) ξ4 = −x6/Z* + x1 u1; (2.28)
// and the point geometry give −s1 ψ̇. Its (3.7) Δ and (3.11) inverse are consistent with the
// corrected sign, not with its own (3.4).)
//
// Coordinates ξ = 𝓗(x, u) (three chains of double integrators), corrected (3.4):
//   ξ1 = s1, ξ2 = ṡ1 = −v1/Z* + s2 ψ̇,  ξ3 = s2, ξ4 = ṡ2 = −v2/Z* − s1 ψ̇,  ξ5 = s3, ξ6 = −v3/Z*.
// Transformed dynamics (3.5)–(3.6): ξ̇ = A ξ + B Δ(ξ, u), y = C ξ = (s1, s2, s3), with (for u
// constant, i.e. ψ̈ = 0 — the outer-loop command is held over each period):
//   Δ1 = ξ̇2 = −f1/Z* + 2 ψ̇ ξ4 + ψ̇² ξ1
//   Δ2 = ξ̇4 = −f2/Z* − 2 ψ̇ ξ2 + ψ̇² ξ3
//   Δ3 = ξ̇6 = −f3/Z*                                                      (3.7)
// Inverse map (3.11): v1 = −Z*(ξ2 − ξ3 ψ̇),  v2 = −Z*(ξ4 + ξ1 ψ̇),  v3 = −Z* ξ6.
//
// Observer (3.8)–(3.10): ξ̂̇ = A ξ̂ + B Δ0(ξ̂, u) + H (y − C ξ̂), H_i = (α1/ε, α2/ε²); with the
// defaults ε = 0.01, α1 = 10, α2 = 9 the error poles are −α/ε roots: −100 and −900 rad/s.
//
// Discretisation: Update(dt, y, u) splits dt into `substeps` steps of h = dt/substeps; each is
// the exact solution of the linear part per channel over h with y and Δ0(ξ̂, u) held (ZOH):
//   ξ̂_i ← Φ_i(h) ξ̂_i + Γ_i(h) [Δ0_i ; y_i],  Φ_i = e^{(A_i − H_i C_i) h},
//   Γ_i = ∫_0^h e^{(A_i − H_i C_i) σ} dσ [B_i H_i]
// (one 4x4 matrix exponential per channel, recomputed only when h changes). Forward Euler would
// be unstable for h > 2/900 s; this form is stable for any h (ErrorTransition shows it).
// Since Δ is affine in ξ for a given u, the estimation error obeys e ← (Φ + Γ_B J_Δ) e exactly.
//
// Input changes: ξ depends on ψ̇ (ξ2, ξ4), so when ψ̇ jumps between updates the estimate is
// re-expressed in the new coordinates keeping v̂ and ŝ unchanged (remap_on_input_change; this is
// the impulse of the ψ̈ term the thesis drops). A non-finite y means "no measurement": the
// step is an open-loop prediction (H = 0). Update with y at time t_k and the command u applied
// over [t_k, t_k + dt] leaves the estimate at t_k + dt.
#pragma once

#include <Eigen/Core>

#include "common/signals.hpp"

namespace ibvs {

using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

struct HighGainObserverParams {
  enum class Init {
    kZero,              ///< ξ̂(0) = 0 (thesis Fig. 3.6)
    kFirstMeasurement,  ///< ξ̂(0) = (y1, 0, y2, 0, y3, 0) (thesis Fig. 3.7)
  };
  double epsilon = 0.01;                 ///< ε of (3.9), s
  Vec3 alpha1 = Vec3(10.0, 10.0, 10.0);  ///< α1^i of (3.9)–(3.10)
  Vec3 alpha2 = Vec3(9.0, 9.0, 9.0);     ///< α2^i of (3.9)–(3.10)
  double z_star_m = 1.0;                 ///< Z*, desired height, m (§3.8.1)
  int substeps = 1;                      ///< exact-discretisation steps per Update
  Init init = Init::kFirstMeasurement;
  bool remap_on_input_change = true;  ///< keep v̂ continuous when ψ̇ jumps
};

/// Corrected (3.4): ξ = 𝓗(s, v, ψ̇).
Vec6 ObserverXiFromState(const Vec3& s123, const Vec3& v_V, double psi_rate, double z_star_m);
/// (3.11): v = 𝓗⁻¹(ξ, ψ̇) (velocity part), m/s in V.
Vec3 ObserverVelocityFromXi(const Vec6& xi, double psi_rate, double z_star_m);
/// (3.7): Δ(ξ, u).
Vec3 ObserverDelta(const Vec6& xi, const OuterCommand& u, double z_star_m);
/// (3.5): A ξ + B Δ(ξ, u).
Vec6 ObserverTransformedDynamics(const Vec6& xi, const OuterCommand& u, double z_star_m);
/// ∂Δ/∂ξ (3x6) for a given ψ̇ (Δ is affine in ξ).
Eigen::Matrix<double, 3, 6> ObserverDeltaJacobian(double psi_rate);

class HighGainObserver {
 public:
  explicit HighGainObserver(const HighGainObserverParams& params = {});

  /// Forget the state; the next Update initialises it according to params.init.
  void Reset();
  /// Start from a given ξ̂, expressed in the coordinates of yaw rate psi_rate (see 𝓗).
  void Reset(const Vec6& xi0, double psi_rate = 0.0);

  /// Advance by dt (s) with the measurement y = (s1, s2, s3) held and the command u applied over
  /// the step. y with a NaN: prediction only. No allocation (matrices cached per step size).
  void Update(double dt, const Vec3& y_s123, const OuterCommand& u_applied);

  /// v̂ = 𝓗⁻¹(ξ̂, u) (3.11) with the last applied ψ̇; zero before the first Update.
  VelocityEstimate estimate() const;
  Vec6 xi() const { return xi_; }
  bool initialised() const { return initialised_; }
  const HighGainObserverParams& params() const { return params_; }

  /// Transition matrix of the estimation error over one Update of length dt at constant ψ̇
  /// (with measurements): e ← T e, T = Π (Φ + Γ_B J_Δ) over the substeps.
  Mat6 ErrorTransition(double dt, double psi_rate);

 private:
  void CacheDiscretisation(double h);

  HighGainObserverParams params_;
  Vec6 xi_ = Vec6::Zero();
  bool initialised_ = false;
  double last_psi_rate_ = 0.0;
  // Exact discretisation per channel for step h_ (Φ_i 2x2; Γ_i 2x2 = [Γ_B Γ_H]).
  double h_ = -1.0;
  Eigen::Matrix2d phi_[3];
  Eigen::Matrix2d gamma_[3];
};

}  // namespace ibvs
