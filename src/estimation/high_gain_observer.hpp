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
// Discretisation. Update(dt, y, u) advances the estimate from the previous update time t_k to
// t_k + dt = t_{k+1}, where y is the measurement taken at t_{k+1} and u the command applied over
// [t_k, t_{k+1}]. Between the previous measurement y_k and y_{k+1} the output is taken as a
// first-order hold (linear interpolation; exact for ramps) — or held at y_{k+1} with
// MeasurementHold::kZeroOrder or when there is no usable previous measurement. dt is
// split into `substeps` steps of h = dt/substeps; each is the exact solution of the linear part
// per channel over h with Δ0(ξ̂, u) held and y linear in time:
//   ξ̂_i ← Φ_i ξ̂_i + Γ_i [Δ0_i ; y_i(start) ; ẏ_i],  Φ_i = e^{(A_i − H_i C_i) h},
// with Γ_i from one 5x5 augmented matrix exponential per channel, recomputed only when h
// changes. Forward Euler would be unstable for h > 2/900 s; this form is stable for any h
// (ErrorTransition shows it). Since Δ is affine in ξ for a given u, the estimation error obeys
// e ← (Φ + Γ_Δ J_Δ) e + (measurement-interpolation error terms) exactly.
// Why FOH: with y held constant over a 3 ms step the moving output biases v̂ (measured: up to
// 0.056 m/s on the unit-test trajectory, vs 1e-5 m/s with FOH).
// Camera at 0.03 s: run the observer once per frame (dt = 0.03, FOH; error ≈ 5e-3 m/s in the
// test). Do not feed a held frame at the inner rate (a staircase that the 100–900 rad/s
// observer follows: ≈ 1 m/s error), and do not alternate 3 ms corrections with 27 ms
// predictions (y = NaN between frames): that error map has spectral radius ≈ 1.2 and diverges.
//
// Input changes: ξ depends on ψ̇ (ξ2, ξ4), so when ψ̇ jumps between updates the estimate is
// re-expressed in the new coordinates keeping v̂ and ŝ unchanged (remap_on_input_change; this is
// the impulse of the ψ̈ term the thesis drops). A non-finite y means "no measurement": the
// step is an open-loop prediction (H = 0) and the next valid y is held (no interpolation).
//
// Gaps (issue 13). The open-loop prediction is a double integrator of the commanded f per
// channel: it drifts with every unmodelled acceleration (wind, drag, the attitude loop's lag),
// and over a long gap it runs away (measured before this rule: 3109 m/s after a 25-s loss). So
// the prediction lasts at most gap_reset_s without a measurement; after that the state is
// frozen (stale(): true) and the first measurement after the gap re-initialises ξ̂ = 𝓗(y,
// v_hint, ψ̇) as a fresh start — v_hint from SetVelocityHint (the onboard velocity sensor), else
// zero. gap_reset_s = 0 keeps the thesis behaviour (prediction for as long as the gap lasts).
#pragma once

#include <Eigen/Core>

#include "common/signals.hpp"
#include "estimation/velocity_estimator.hpp"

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
  enum class MeasurementHold {
    kZeroOrder,   ///< y_{k+1} held over [t_k, t_{k+1}]
    kFirstOrder,  ///< linear from y_k to y_{k+1} (default)
  };
  Init init = Init::kFirstMeasurement;
  MeasurementHold hold = MeasurementHold::kFirstOrder;
  bool remap_on_input_change = true;  ///< keep v̂ continuous when ψ̇ jumps
  double gap_reset_s = 0.2;           ///< longest open-loop prediction, s (0: no limit, the thesis)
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
/// Open-loop prediction of ξ over dt with u applied (the observer's model, H = 0): ξ is first
/// re-expressed from the coordinates of ψ̇ = *psi_rate to those of u.psi_rate_d (v and s kept,
/// *psi_rate updated), then integrated in steps of at most max_step_s with Δ0(ξ, u) held.
Vec6 ObserverPredict(const Vec6& xi, double* psi_rate, double dt, const OuterCommand& u,
                     double z_star_m, double max_step_s = 0.003);

class HighGainObserver {
 public:
  explicit HighGainObserver(const HighGainObserverParams& params = {});

  /// Forget the state; the next Update initialises it according to params.init
  /// (kFirstMeasurement: ξ̂ = (y1, 0, y2, 0, y3, 0) at the time of that y, no propagation;
  /// kZero: ξ̂ = 0 one step before that y, then propagated).
  void Reset();
  /// Start from a given ξ̂, expressed in the coordinates of yaw rate psi_rate (see 𝓗).
  void Reset(const Vec6& xi0, double psi_rate = 0.0);

  /// Advance by dt (s) to the time of the measurement y = (s1, s2, s3), with the command u
  /// applied over the step. y with a NaN: prediction only. No allocation (matrices cached).
  void Update(double dt, const Vec3& y_s123, const OuterCommand& u_applied);

  /// v̂ = 𝓗⁻¹(ξ̂, u) (3.11) with the last applied ψ̇; zero before the first Update.
  VelocityEstimate estimate() const;
  /// True while a measurement gap is longer than gap_reset_s (the estimate is frozen there).
  bool stale() const { return stale_; }
  /// Velocity (V frame, m/s) to start from at a re-initialisation after a gap.
  void SetVelocityHint(const Vec3& v_V) { v_hint_ = v_V; }
  /// Re-initialisations after gaps so far.
  long reinitialisations() const { return reinitialisations_; }
  Vec6 xi() const { return xi_; }
  /// ψ̇ of the coordinates ξ̂ is expressed in (the last applied command's).
  double psi_rate() const { return last_psi_rate_; }
  bool initialised() const { return initialised_; }
  const HighGainObserverParams& params() const { return params_; }

  /// Transition matrix of the estimation error over one Update of length dt at constant ψ̇
  /// (with exact measurements): e ← T e, T = Π (Φ + Γ_Δ J_Δ) over the substeps.
  Mat6 ErrorTransition(double dt, double psi_rate);

 private:
  void CacheDiscretisation(double h);

  HighGainObserverParams params_;
  Vec6 xi_ = Vec6::Zero();
  bool initialised_ = false;
  double last_psi_rate_ = 0.0;
  bool has_prev_y_ = false;
  Vec3 prev_y_ = Vec3::Zero();
  double gap_s_ = 0.0;  ///< time since the last measurement
  bool stale_ = false;
  Vec3 v_hint_ = Vec3::Zero();
  long reinitialisations_ = 0;
  // Exact discretisation per channel for step h_: Φ_i (2x2), Γ_i = [Γ_Δ Γ_y Γ_ẏ] (2x3).
  double h_ = -1.0;
  Eigen::Matrix2d phi_[3];
  Eigen::Matrix<double, 2, 3> gamma_[3];
};

/// observer.type high_gain: the thesis's observer behind the estimator interface. Each camera
/// instant is one Update over dt_s with the command of the last inner sample, and the
/// measurement is used as if it were taken now (its time stamp is not used: with latency, this
/// is the thesis loop's flaw that the delay-compensated form removes).
class HighGainEstimator final : public VelocityEstimator {
 public:
  explicit HighGainEstimator(const HighGainObserverParams& params) : observer_(params) {}
  const char* name() const override { return "high_gain"; }
  void OnInnerSample(const ImuReading&, const OuterCommand& u) override { u_ = u; }
  void OnMeasurement(double dt_s, double t_meas_s, const Vec3& y) override;
  FeatureVelocityEstimate Estimate(double) override;
  bool stale() const override { return observer_.stale(); }
  void SetVelocityHint(const Vec3& v_V) override { observer_.SetVelocityHint(v_V); }
  long reinitialisations() const override { return observer_.reinitialisations(); }

 private:
  HighGainObserver observer_;
  OuterCommand u_;  ///< the command applied over the last inner step
  double t_meas_s_ = kNaN;
};

}  // namespace ibvs
