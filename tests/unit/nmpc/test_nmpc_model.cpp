// Prediction model (2.28)+(3.2), (3.16)–(3.17) and the smooth form of (3.23)+(3.25)–(3.26).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "common/frames.hpp"
#include "control/nmpc/nmpc_model.hpp"

namespace ibvs::nmpc {
namespace {

// Image moments of a point target from first principles (§2.4): with d = p_target − p_cam in
// N and R_NV = Rz(ψ), s1,2 = (R_VN d)_{1,2}/Z*, s3 = Z/Z* = d_3/Z* (2.30), s4 = β − ψ (2.35).
State GeometricState(const Vec3& p_cam_N, const Vec3& v_N, double psi, const Vec3& p_tgt_N,
                     double beta, double z_star) {
  const Vec3 d_V = Rz(psi).transpose() * (p_tgt_N - p_cam_N);
  const Vec3 v_V = Rz(psi).transpose() * v_N;
  State x;
  x << d_V.x() / z_star, d_V.y() / z_star, d_V.z() / z_star, beta - psi, v_V;
  return x;
}

// (2.28)+(3.2) against the time derivative of the geometric definitions along a trajectory
// with constant yaw rate and constant acceleration a_N = R_NV f (f constant in V is not
// constant in N; differentiate at t = 0 where a_N = Rz(ψ0) f). Central differences, h = 1e-6.
// This is the evidence for the erratum in (3.3): ṡ2 = −v2/Z* − s1 ψ̇ (as in (2.28)), not
// + s1 ψ̇.
TEST(NmpcModel, ContinuousDynamicsMatchGeometry) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    const double z_star = 1.0 + 0.5 * std::abs(U(rng));
    const Vec3 p0(U(rng), U(rng), -2.0 + U(rng));
    const Vec3 v0(U(rng), U(rng), U(rng));
    const Vec3 tgt(0.3 * U(rng), 0.3 * U(rng), 0.0);
    const double psi0 = 3.0 * U(rng), rate = U(rng), beta = U(rng);
    const Vec3 f_V(U(rng), U(rng), U(rng));
    const Vec3 a_N = Rz(psi0) * f_V;
    auto state_at = [&](double t) {
      const double psi = psi0 + rate * t;
      return GeometricState(p0 + v0 * t + 0.5 * a_N * t * t, v0 + a_N * t, psi, tgt, beta, z_star);
    };
    const double h = 1e-6;
    const State fd = (state_at(h) - state_at(-h)) / (2 * h);
    const State x = state_at(0.0);
    Input u;
    u << rate, f_V;
    const State model = ContinuousDynamics(x, u, z_star);
    EXPECT_LT((model - fd).cwiseAbs().maxCoeff(), 1e-7) << "trial " << trial;
    // The sign printed in (3.3) for ẋ2 (+ x1 u1) contradicts the geometry whenever s1 ψ̇ ≠ 0
    const double s2dot_33 = -x[kV2] / z_star + x[kS1] * rate;
    if (std::abs(x[kS1] * rate) > 1e-2) {
      EXPECT_GT(std::abs(s2dot_33 - fd[kS2]), 1e-3);
    }
  }
}

// (3.16) equals the matrix form (3.17), and the step Jacobians match central differences.
TEST(NmpcModel, DiscreteStepMatchesExpandedForm317AndJacobians) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> U(-2.0, 2.0);
  for (int trial = 0; trial < 30; ++trial) {
    State x;
    Input u;
    for (int i = 0; i < kNx; ++i) x[i] = U(rng);
    for (int i = 0; i < kNu; ++i) u[i] = U(rng);
    const double T = 0.03 + 0.5 * std::abs(U(rng)), z = 1.0 + 0.3 * std::abs(U(rng));
    // (3.17): x+ = A(ψ̇) x + B u with the constant B of (3.17)
    Eigen::Matrix<double, 7, 4> B317 = Eigen::Matrix<double, 7, 4>::Zero();
    B317(kS4, kPsiRate) = -T;
    B317(kV1, kF1) = B317(kV2, kF2) = B317(kV3, kF3) = T;
    const State x317 = StepJacobianState(u, T, z) * x + B317 * u;
    EXPECT_LT((DiscreteStep(x, u, T, z) - x317).norm(), 1e-12);
    // Jacobians
    const double h = 1e-6;
    for (int i = 0; i < kNx; ++i) {
      State e = State::Zero();
      e[i] = h;
      const State fd = (DiscreteStep(x + e, u, T, z) - DiscreteStep(x - e, u, T, z)) / (2 * h);
      EXPECT_LT((StepJacobianState(u, T, z).col(i) - fd).norm(), 1e-8);
    }
    for (int i = 0; i < kNu; ++i) {
      Input e = Input::Zero();
      e[i] = h;
      const State fd = (DiscreteStep(x, u + e, T, z) - DiscreteStep(x, u - e, T, z)) / (2 * h);
      EXPECT_LT((StepJacobianInput(x, T).col(i) - fd).norm(), 1e-8);
    }
  }
}

// (3.23): the right-hand set inverts the left-hand set for |φ|, |θ| < π/2, T > 0.
TEST(NmpcModel, InputTransformationRoundTrip323) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    ThrustAttitude ta{5.0 + 10.0 * std::abs(U(rng)), 1.4 * U(rng), 1.4 * U(rng)};
    const Input u = ThrustAttitudeToInput(0.2, ta, 1.2, 9.8);
    const ThrustAttitude back = InputToThrustAttitude(u, 1.2, 9.8);
    EXPECT_NEAR(back.thrust_N, ta.thrust_N, 1e-10);
    EXPECT_NEAR(back.roll_rad, ta.roll_rad, 1e-10);
    EXPECT_NEAR(back.pitch_rad, ta.pitch_rad, 1e-10);
    EXPECT_LT(u[kF3], 9.8);
  }
}

InputLimits RandomLimits(std::mt19937& rng) {
  std::uniform_real_distribution<double> U(0.0, 1.0);
  InputLimits lim;
  lim.roll_max_rad = 0.02 + 1.4 * U(rng);
  lim.pitch_max_rad = 0.02 + 1.4 * U(rng);
  lim.mass_kg = 0.5 + U(rng);
  lim.thrust_min_N = (0.1 + 0.8 * U(rng)) * lim.mass_kg * lim.g;
  lim.thrust_max_N = lim.thrust_min_N + (0.1 + U(rng)) * lim.mass_kg * lim.g;
  return lim;
}

// The smooth rows of nmpc_model.hpp accept exactly the inputs that (3.23)+(3.25)–(3.26)
// accept. 200 000 random inputs over f1, f2 ∈ [−12, 12], f3 ∈ [−15, 25] (both sides of g) and
// random limits; points closer than 1e-9 to a boundary (in either form) are not counted.
TEST(NmpcModel, SmoothConstraintsEquivalentToAttitudeForm) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> F12(-12.0, 12.0), F3(-15.0, 25.0), R(-0.5, 0.5);
  int compared = 0, feasible = 0;
  for (int trial = 0; trial < 200000; ++trial) {
    InputLimits lim = RandomLimits(rng);
    lim.tilt = trial % 5 != 0;
    lim.thrust = trial % 7 != 0;
    const Input u(R(rng), F12(rng), F12(rng), F3(rng));
    const bool smooth_strict = SatisfiesSmoothConstraints(u, lim, -1e-9);
    const bool smooth_loose = SatisfiesSmoothConstraints(u, lim, 1e-9);
    const bool att_strict = SatisfiesAttitudeConstraints(u, lim, -1e-9);
    const bool att_loose = SatisfiesAttitudeConstraints(u, lim, 1e-9);
    if (smooth_strict != smooth_loose || att_strict != att_loose) continue;  // on a boundary
    // Without the tilt rows nothing forces f3 < g: the attitude form is then undefined
    if (!lim.tilt && !(u[kF3] < lim.g)) continue;
    ++compared;
    feasible += smooth_strict ? 1 : 0;
    EXPECT_EQ(smooth_strict, att_strict) << "u = " << u.transpose() << " trial " << trial;
  }
  EXPECT_GT(compared, 150000);
  EXPECT_GT(feasible, 1000);  // the feasible side is sampled too
}

// Inputs built at (φ, θ, T) just inside / just outside the limits are classified correctly.
TEST(NmpcModel, SmoothConstraintsAtTheBoundary) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  for (int trial = 0; trial < 2000; ++trial) {
    const InputLimits lim = RandomLimits(rng);
    const double d = 1e-6;
    const double T_mid = 0.5 * (lim.thrust_min_N + lim.thrust_max_N);
    const double sgn = U(rng) > 0 ? 1.0 : -1.0;
    const ThrustAttitude roll_in{T_mid, sgn * (lim.roll_max_rad - d), 0.5 * lim.pitch_max_rad};
    const ThrustAttitude roll_out{T_mid, sgn * (lim.roll_max_rad + d), 0.5 * lim.pitch_max_rad};
    const ThrustAttitude pitch_in{T_mid, 0.5 * lim.roll_max_rad, sgn * (lim.pitch_max_rad - d)};
    const ThrustAttitude pitch_out{T_mid, 0.5 * lim.roll_max_rad, sgn * (lim.pitch_max_rad + d)};
    const ThrustAttitude thr_out{lim.thrust_max_N * (1 + d), 0.0, 0.0};
    const ThrustAttitude thr_low{lim.thrust_min_N * (1 - d), 0.0, 0.0};
    auto ok = [&](const ThrustAttitude& ta) {
      return SatisfiesSmoothConstraints(ThrustAttitudeToInput(0.0, ta, lim.mass_kg, lim.g), lim,
                                        0.0);
    };
    EXPECT_TRUE(ok(roll_in));
    EXPECT_FALSE(ok(roll_out));
    EXPECT_TRUE(ok(pitch_in));
    EXPECT_FALSE(ok(pitch_out));
    EXPECT_FALSE(ok(thr_out));
    EXPECT_FALSE(ok(thr_low));
  }
}

// The fallback projection always returns an admissible input.
TEST(NmpcModel, ProjectionIsFeasible) {
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> F(-30.0, 30.0), R(-2.0, 2.0);
  for (int trial = 0; trial < 5000; ++trial) {
    const InputLimits lim = RandomLimits(rng);
    const Input u(R(rng), F(rng), F(rng), F(rng));
    const Input p = ProjectToInputLimits(u, lim);
    EXPECT_TRUE(SatisfiesSmoothConstraints(p, lim, 1e-9)) << u.transpose();
    EXPECT_TRUE(SatisfiesAttitudeConstraints(p, lim, 1e-9)) << u.transpose();
    if (SatisfiesAttitudeConstraints(u, lim, 0.0)) {
      EXPECT_LT((p - u).norm(), 1e-9);
    }
  }
}

}  // namespace
}  // namespace ibvs::nmpc
