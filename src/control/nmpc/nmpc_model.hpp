// Outer-loop prediction model of the nonlinear MPC (thesis §3.3–3.4) and the input
// transformation (3.23) behind its roll/pitch/thrust constraints (3.25)–(3.26).
//
//   State  x = (s1, s2, s3, s4, v1, v2, v3): image moments (2.27) and velocity in V.
//   Input  u = (ψ̇, f1, f2, f3) with f = g E3 − R_VC E3 T/m (3.1), m/s².
//
// Continuous dynamics, from (2.28) and (3.2):
//   ṡ1 = −v1/Z* + s2 ψ̇     ṡ2 = −v2/Z* − s1 ψ̇     ṡ3 = −v3/Z*     ṡ4 = −ψ̇
//   v̇1 =  v2 ψ̇ + f1        v̇2 = −v1 ψ̇ + f2        v̇3 = f3
// (the thesis's (3.3) prints ẋ2 = −x6/Z* + x1 u1; (2.28) and (3.17) give −s1 ψ̇, used here).
// Discretisation: Euler forward with the prediction step T, x+ = x + T F(x, u) (3.16)–(3.17).
// The model is bilinear in (x, u): the only second derivatives are ∂²/∂x∂ψ̇.
#pragma once

#include <Eigen/Core>

namespace ibvs::nmpc {

constexpr int kNx = 7;  ///< state dimension of (3.3)
constexpr int kNu = 4;  ///< input dimension of (3.3)

using State = Eigen::Matrix<double, kNx, 1>;
using Input = Eigen::Matrix<double, kNu, 1>;
using StateMatrix = Eigen::Matrix<double, kNx, kNx>;
using InputMatrix = Eigen::Matrix<double, kNx, kNu>;

/// Indices into State.
enum StateIndex { kS1 = 0, kS2, kS3, kS4, kV1, kV2, kV3 };
/// Indices into Input.
enum InputIndex { kPsiRate = 0, kF1, kF2, kF3 };

/// Continuous dynamics F(x, u) of (2.28)+(3.2), z_star_m = Z* of (2.28).
State ContinuousDynamics(const State& x, const Input& u, double z_star_m);
/// (3.16) F_d(x, u) = x + T F(x, u), T = prediction step, s.
State DiscreteStep(const State& x, const Input& u, double T_s, double z_star_m);
/// ∂F_d/∂x of (3.17): depends on ψ̇ only.
StateMatrix StepJacobianState(const Input& u, double T_s, double z_star_m);
/// ∂F_d/∂u of (3.17): depends on x only.
InputMatrix StepJacobianInput(const State& x, double T_s);

/// Thrust and tilt of (3.23) that realise an input u.
struct ThrustAttitude {
  double thrust_N = 0.0;   ///< T_d = m ‖(f1, f2, f3 − g)‖
  double roll_rad = 0.0;   ///< φ_d = asin(f2 / ‖(f1, f2, f3 − g)‖)
  double pitch_rad = 0.0;  ///< θ_d = atan(f1 / (f3 − g))
};
/// (3.23), right-hand set. Uses atan (not atan2) exactly as printed; valid for f3 < g.
ThrustAttitude InputToThrustAttitude(const Input& u, double mass_kg, double g);
/// (3.23), left-hand set: f1 = −T/m sθ cφ, f2 = T/m sφ, f3 = −T/m cθ cφ + g.
Input ThrustAttitudeToInput(double psi_rate_radps, const ThrustAttitude& ta, double mass_kg,
                            double g);

/// The input constraint set 𝕌 of (3.22), i.e. (3.25)–(3.26) plus optional input boxes.
struct InputLimits {
  double roll_max_rad = 0.1;              ///< φmax of (3.25), in (0, π/2)
  double pitch_max_rad = 0.1;             ///< θmax of (3.25), in (0, π/2)
  double yaw_rate_max_radps = 0.4;        ///< ψ̇max of (3.26)
  double thrust_min_N = 0.5 * 1.2 * 9.8;  ///< Tmin of (3.26), > 0
  double thrust_max_N = 1.5 * 1.2 * 9.8;  ///< Tmax of (3.26)
  double mass_kg = 1.2;
  double g = 9.8;
  bool tilt = true;    ///< enforce (3.25)
  bool thrust = true;  ///< enforce the thrust part of (3.26)
};

/// Smooth (polynomial) form of (3.25)–(3.26) used by the NLP; each value must be ≤ 0 except
/// thrust_sq, which must lie in [(Tmin/m)², (Tmax/m)²]. With n² = f1² + f2² + (f3 − g)²:
///   roll:       f2² − sin²φmax · n²                 ≤ 0   ⇔ |asin(f2/n)| ≤ φmax
///   pitch_pos:   f1 − tanθmax · (g − f3)            ≤ 0   ⎫ ⇔ |f1| ≤ tanθmax (g − f3)
///   pitch_neg:  −f1 − tanθmax · (g − f3)            ≤ 0   ⎭ ⇔ |atan(f1/(f3 − g))| ≤ θmax
///   thrust_sq:  n²                                   ∈ [(Tmin/m)², (Tmax/m)²]
/// The pitch pair implies g − f3 ≥ 0, and with n > 0 (Tmin > 0) and the roll row it forces
/// g − f3 > 0, the branch on which atan(f1/(f3 − g)) is the pitch of (3.23).
struct SmoothInputConstraints {
  double roll = 0.0;
  double pitch_pos = 0.0;
  double pitch_neg = 0.0;
  double thrust_sq = 0.0;
};
SmoothInputConstraints EvaluateSmoothConstraints(const Input& u, const InputLimits& lim);
/// u satisfies the smooth form above (and |ψ̇| ≤ ψ̇max) within tol.
bool SatisfiesSmoothConstraints(const Input& u, const InputLimits& lim, double tol);
/// u satisfies (3.25)–(3.26) evaluated through (3.23) within tol (angles in rad, thrust in N),
/// and f3 < g (the thrust points up, the branch on which (3.23) is defined).
bool SatisfiesAttitudeConstraints(const Input& u, const InputLimits& lim, double tol);
/// A feasible input near u: clamps ψ̇, and T, φ, θ of (3.23) to their limits, then maps back
/// with the left-hand set of (3.23). Used for the fallback command.
Input ProjectToInputLimits(const Input& u, const InputLimits& lim);

}  // namespace ibvs::nmpc
