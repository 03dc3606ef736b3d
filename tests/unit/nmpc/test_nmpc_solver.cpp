// NmpcSolver: Ipopt's own derivative check, solution sanity and optimality on the §3.8.2 case,
// closed loop on the discrete model (3.16), warm start, failure fallback, Nc = 10, §4.4.1.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "control/nmpc/nmpc_problem.hpp"
#include "control/nmpc/nmpc_solver.hpp"
#include "thesis_start.hpp"

namespace ibvs {
namespace {

using nmpc::Input;
using nmpc::State;

using nmpc::testing::ThesisX0;

constexpr double kConstraintTol = 1e-6;  // rad, N, rad/s

void ExpectAdmissible(const NmpcParams& p, const NmpcResult& r, const nmpc::InputLimits& lim) {
  for (const Input& u : r.plan) {
    EXPECT_TRUE(nmpc::SatisfiesAttitudeConstraints(u, lim, kConstraintTol)) << u.transpose();
    for (int a = 0; a < nmpc::kNu; ++a) {
      EXPECT_GE(u[a], p.u_min[a] - kConstraintTol);
      EXPECT_LE(u[a], p.u_max[a] + kConstraintTol);
    }
  }
  for (std::size_t j = 1; j < r.predicted.size(); ++j) {
    for (int a = 0; a < nmpc::kNx; ++a) {
      EXPECT_GE(r.predicted[j][a], p.x_min[a] - kConstraintTol) << "j " << j << " a " << a;
      EXPECT_LE(r.predicted[j][a], p.x_max[a] + kConstraintTol) << "j " << j << " a " << a;
    }
  }
}

// Ipopt's derivative checker (first and second order) reports no error at the start point.
TEST(NmpcSolver, IpoptDerivativeCheckerFindsNoErrors) {
  for (int config = 0; config < 3; ++config) {
    NmpcParams p = config == 2 ? NmpcParams::ThesisExperiment() : NmpcParams::ThesisSimulation();
    if (config == 1) p.Nc = 10;
    if (config == 2) p.tilt_constraints = p.thrust_constraints = true;
    const std::string file =
        ::testing::TempDir() + "nmpc_derivative_check_" + std::to_string(config) + ".txt";
    p.ipopt_overrides.string_options = {{"derivative_test", "second-order"}, {"output_file", file}};
    // Ipopt's checker uses forward differences (truncation error O(h)): its default relative
    // tolerance 1e-4 at a 1e-7 step; the central-difference test above checks to 1e-6
    p.ipopt_overrides.numeric_options = {{"derivative_test_tol", 1e-4},
                                         {"derivative_test_perturbation", 1e-7},
                                         {"point_perturbation_radius", 1.0}};
    p.ipopt_overrides.integer_options = {{"file_print_level", 5}};
    NmpcSolver solver(p);
    solver.Solve(ThesisX0());
    std::ifstream in(file);
    std::stringstream ss;
    ss << in.rdbuf();
    const std::string log = ss.str();
    EXPECT_NE(log.find("No errors detected by derivative checker"), std::string::npos)
        << "config " << config << "\n"
        << log.substr(0, 4000);
  }
}

// §3.8.2 settings from the thesis initial state: converged, admissible, the expected signs,
// the tilt limit active.
TEST(NmpcSolver, ThesisInitialStateSolution) {
  const NmpcParams p = NmpcParams::ThesisSimulation();
  NmpcSolver solver(p);
  const NmpcResult r = solver.Solve(ThesisX0());
  ASSERT_TRUE(r.success) << ToString(r.status) << " ipopt " << r.ipopt_status;
  EXPECT_FALSE(r.used_fallback);
  ASSERT_EQ(r.plan.size(), 1u);
  ExpectAdmissible(p, r, solver.input_limits());
  // s1, s2 > 0: target ahead/right → accelerate along +c1v, +c2v (f1, f2 > 0) so that
  // ṡ1,2 = −v1,2/Z* < 0; s3 = 3 > 1: too high → descend, v3 > 0 (down) → f3 > 0;
  // s4 > 0: ṡ4 = −ψ̇ → ψ̇ > 0.
  EXPECT_GT(r.u0[nmpc::kF1], 0.0);
  EXPECT_GT(r.u0[nmpc::kF2], 0.0);
  EXPECT_GT(r.u0[nmpc::kF3], 0.0);
  EXPECT_GT(r.u0[nmpc::kPsiRate], 0.0);
  const nmpc::ThrustAttitude ta = nmpc::InputToThrustAttitude(r.u0, p.mass_kg, p.g);
  EXPECT_GT(std::max(std::abs(ta.roll_rad), std::abs(ta.pitch_rad)), p.roll_max_rad - 1e-5);
  // The cost decreased from hover
  nmpc::CondensedProblem pb(p);
  pb.SetInitialState(ThesisX0());
  const Eigen::Vector4d hover = Eigen::Vector4d::Zero();
  EXPECT_LT(r.cost, pb.Objective(hover.data()));
}

// Optimality for Nc = 1: the feasible set is the box (ψ̇, T, φ, θ) ∈ [±ψ̇max] × [Tmin, Tmax] ×
// [±φmax] × [±θmax] through (3.23). A 21⁴ grid refined twice around its best point (brute
// force) must not beat Ipopt by more than 1e-9 relative; and no admissible perturbation of
// size ≤ 1e-3 in those coordinates lowers the cost.
TEST(NmpcSolver, ThesisSolutionIsOptimalAgainstBruteForce) {
  const NmpcParams p = NmpcParams::ThesisSimulation();
  NmpcSolver solver(p);
  const NmpcResult r = solver.Solve(ThesisX0());
  ASSERT_TRUE(r.success);
  nmpc::CondensedProblem pb(p);
  pb.SetInitialState(ThesisX0());
  auto cost = [&](const Eigen::Vector4d& q) {  // q = (ψ̇, T, φ, θ)
    const Input u = nmpc::ThrustAttitudeToInput(q[0], {q[1], q[2], q[3]}, p.mass_kg, p.g);
    return pb.Objective(u.data());
  };
  Eigen::Vector4d lo(-p.yaw_rate_max_radps, p.thrust_min_N, -p.roll_max_rad, -p.pitch_max_rad);
  Eigen::Vector4d hi(p.yaw_rate_max_radps, p.thrust_max_N, p.roll_max_rad, p.pitch_max_rad);
  Eigen::Vector4d best = 0.5 * (lo + hi);
  double best_cost = cost(best);
  for (int level = 0; level < 3; ++level) {
    const int N = 20;
    const Eigen::Vector4d a = lo, step = (hi - lo) / N;
    for (int i0 = 0; i0 <= N; ++i0)
      for (int i1 = 0; i1 <= N; ++i1)
        for (int i2 = 0; i2 <= N; ++i2)
          for (int i3 = 0; i3 <= N; ++i3) {
            const Eigen::Vector4d q = a + step.cwiseProduct(Eigen::Vector4d(i0, i1, i2, i3));
            const double c = cost(q);
            if (c < best_cost) {
              best_cost = c;
              best = q;
            }
          }
    // Zoom in: ±2 cells around the best, inside the original box
    const Eigen::Vector4d half = 2.0 * step;
    const Eigen::Vector4d lo0(-p.yaw_rate_max_radps, p.thrust_min_N, -p.roll_max_rad,
                              -p.pitch_max_rad);
    lo = (best - half).cwiseMax(lo0);
    hi = (best + half)
             .cwiseMin(Eigen::Vector4d(p.yaw_rate_max_radps, p.thrust_max_N, p.roll_max_rad,
                                       p.pitch_max_rad));
  }
  EXPECT_LE(r.cost, best_cost * (1.0 + 1e-9)) << "grid best " << best.transpose();
  // Feasible perturbations around Ipopt's solution (in the box coordinates)
  const nmpc::ThrustAttitude ta = nmpc::InputToThrustAttitude(r.u0, p.mass_kg, p.g);
  const Eigen::Vector4d q_star(r.u0[0], ta.thrust_N, ta.roll_rad, ta.pitch_rad);
  const Eigen::Vector4d lo0(-p.yaw_rate_max_radps, p.thrust_min_N, -p.roll_max_rad,
                            -p.pitch_max_rad);
  const Eigen::Vector4d hi0(p.yaw_rate_max_radps, p.thrust_max_N, p.roll_max_rad, p.pitch_max_rad);
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> U(-1e-3, 1e-3);
  for (int k = 0; k < 2000; ++k) {
    const Eigen::Vector4d q =
        (q_star + Eigen::Vector4d(U(rng), U(rng), U(rng), U(rng))).cwiseMax(lo0).cwiseMin(hi0);
    EXPECT_GE(cost(q), r.cost * (1.0 - 1e-9));
  }
}

// Closed loop on the prediction model itself: x_{k+1} = F_d(x_k, u0), Ts = T_pred = 0.03 s,
// 20 s from the thesis x0: converges to x_ref (‖x − x_ref‖∞ < 1e-3), every solve succeeds,
// every command is admissible.
TEST(NmpcSolver, ClosedLoopOnDiscreteModelConverges) {
  for (int Nc : {1, 10}) {
    NmpcParams p = NmpcParams::ThesisSimulation();
    p.Nc = Nc;
    NmpcSolver solver(p);
    const nmpc::InputLimits lim = solver.input_limits();
    State x = ThesisX0();
    NmpcResult r;
    int failures = 0, max_iter = 0;
    const int steps = static_cast<int>(std::lround(20.0 / p.T_pred_s));
    for (int k = 0; k < steps; ++k) {
      solver.Solve(x, &r);
      failures += r.success ? 0 : 1;
      max_iter = std::max(max_iter, r.iterations);
      EXPECT_TRUE(nmpc::SatisfiesAttitudeConstraints(r.u0, lim, kConstraintTol));
      x = nmpc::DiscreteStep(x, r.u0, p.T_pred_s, p.z_star_m);
    }
    EXPECT_EQ(failures, 0) << "Nc " << Nc;
    EXPECT_LT((x - p.x_ref).cwiseAbs().maxCoeff(), 1e-3) << "Nc " << Nc << " x " << x.transpose();
    RecordProperty("max_iterations_Nc" + std::to_string(Nc), max_iter);
  }
}

// Warm start: the second solve, from x1 = F_d(x0, u0) and the shifted plan, takes fewer
// iterations than a cold solve from x1.
TEST(NmpcSolver, WarmStartReducesIterations) {
  for (int Nc : {1, 10}) {
    NmpcParams p = NmpcParams::ThesisSimulation();
    p.Nc = Nc;
    NmpcSolver warm(p);
    const NmpcResult r0 = warm.Solve(ThesisX0());
    ASSERT_TRUE(r0.success);
    const State x1 = nmpc::DiscreteStep(ThesisX0(), r0.u0, p.T_pred_s, p.z_star_m);
    const NmpcResult r1 = warm.Solve(x1);
    NmpcSolver cold(p);
    const NmpcResult c1 = cold.Solve(x1);
    ASSERT_TRUE(r1.success);
    ASSERT_TRUE(c1.success);
    EXPECT_LT(r1.iterations, c1.iterations) << "Nc " << Nc;
    EXPECT_NEAR(r1.cost, c1.cost, 1e-6 * (1.0 + c1.cost));
  }
}

// max_iter = 1: failure is reported, no throw, and the fallback is hover (no previous plan).
TEST(NmpcSolver, FailureWithoutHistoryFallsBackToHover) {
  NmpcParams p = NmpcParams::ThesisSimulation();
  p.max_iter = 1;
  NmpcSolver solver(p);
  NmpcResult r;
  EXPECT_NO_THROW(r = solver.Solve(ThesisX0()));
  EXPECT_FALSE(r.success);
  EXPECT_TRUE(r.used_fallback);
  EXPECT_EQ(r.status, NmpcStatus::kMaxIterations);
  EXPECT_EQ(r.u0, Input::Zero());  // hover: T = m g, level
  EXPECT_TRUE(std::isfinite(r.cost));
}

// After a success, a failed solve (non-finite x_k) returns the shifted previous plan, projected
// onto the input set; Nc = 10 so the shift is visible.
TEST(NmpcSolver, FailureAfterSuccessFallsBackToShiftedPlan) {
  NmpcParams p = NmpcParams::ThesisSimulation();
  p.Nc = 10;
  NmpcSolver solver(p);
  const NmpcResult r0 = solver.Solve(ThesisX0());
  ASSERT_TRUE(r0.success);
  State bad = ThesisX0();
  bad[nmpc::kV1] = std::nan("");
  NmpcResult r1;
  EXPECT_NO_THROW(r1 = solver.Solve(bad));
  EXPECT_FALSE(r1.success);
  EXPECT_TRUE(r1.used_fallback);
  EXPECT_EQ(r1.status, NmpcStatus::kInvalidInput);
  const nmpc::InputLimits lim = solver.input_limits();
  for (int i = 0; i < p.Nc; ++i) {
    const Input expected = r0.plan[std::min(i + 1, p.Nc - 1)];
    EXPECT_LT((r1.plan[i] - nmpc::ProjectToInputLimits(expected, lim)).norm(), 1e-12);
  }
  // A second failure shifts once more
  const NmpcResult r2 = solver.Solve(bad);
  EXPECT_TRUE(r2.used_fallback);
  EXPECT_LT((r2.u0 - r0.plan[2]).norm(), 1e-6);
  // And the solver recovers
  const NmpcResult r3 = solver.Solve(ThesisX0());
  EXPECT_TRUE(r3.success);
  EXPECT_NEAR(r3.cost, r0.cost, 1e-6 * r0.cost);
}

// A wall-clock budget shorter than any iteration (1 ns) stops Ipopt after its first
// iteration: kTimeLimit, hover fallback.
TEST(NmpcSolver, TimeLimitReportsFailure) {
  NmpcParams p = NmpcParams::ThesisSimulation();
  p.max_solve_time_s = 1e-9;
  NmpcSolver solver(p);
  NmpcResult r;
  EXPECT_NO_THROW(r = solver.Solve(ThesisX0()));
  EXPECT_FALSE(r.success);
  EXPECT_TRUE(r.used_fallback);
  EXPECT_EQ(r.status, NmpcStatus::kTimeLimit);
  EXPECT_EQ(r.u0, Input::Zero());
}

// Tightened limits (adjustment law (3.27)) take effect on the next solve.
TEST(NmpcSolver, SetRollPitchLimitsApplies) {
  NmpcParams p = NmpcParams::ThesisSimulation();
  NmpcSolver solver(p);
  ASSERT_TRUE(solver.Solve(ThesisX0()).success);
  solver.SetRollPitchLimits(0.05, 0.03);
  const NmpcResult r = solver.Solve(ThesisX0());
  ASSERT_TRUE(r.success);
  const nmpc::ThrustAttitude ta = nmpc::InputToThrustAttitude(r.u0, p.mass_kg, p.g);
  EXPECT_LE(std::abs(ta.roll_rad), 0.05 + kConstraintTol);
  EXPECT_LE(std::abs(ta.pitch_rad), 0.03 + kConstraintTol);
  EXPECT_GT(std::abs(ta.roll_rad), 0.05 - 1e-5);  // both active from this state
  EXPECT_GT(std::abs(ta.pitch_rad), 0.03 - 1e-5);
}

// Np = Nc = 10 with the §3.8.2 constraints.
TEST(NmpcSolver, ControlHorizonTenSolves) {
  NmpcParams p = NmpcParams::ThesisSimulation();
  p.Nc = 10;
  NmpcSolver solver(p);
  const NmpcResult r = solver.Solve(ThesisX0());
  ASSERT_TRUE(r.success) << ToString(r.status);
  ASSERT_EQ(r.plan.size(), 10u);
  ExpectAdmissible(p, r, solver.input_limits());
  // Ten free inputs do at least as well as one held input
  NmpcSolver one(NmpcParams::ThesisSimulation());
  EXPECT_LE(r.cost, one.Solve(ThesisX0()).cost * (1.0 + 1e-8));
}

// §4.4.1: T_pred = 1 s, Np = Nc = 4, boxes on states and inputs; then 30 s of closed loop
// with a 0.1-s controller period (x_{k+1} = x_k + 0.1 F(x_k, u0)).
TEST(NmpcSolver, ExperimentSettingsSolveAndConverge) {
  const NmpcParams p = NmpcParams::ThesisExperiment();
  NmpcSolver solver(p);
  State x;
  x << 0.8, -0.6, 2.2, 0.6, 0.0, 0.0, 0.0;
  NmpcResult r = solver.Solve(x);
  ASSERT_TRUE(r.success) << ToString(r.status);
  ASSERT_EQ(r.plan.size(), 4u);
  nmpc::InputLimits box_only = solver.input_limits();  // only |ψ̇| here; boxes checked below
  ExpectAdmissible(p, r, box_only);
  int failures = 0;
  for (int k = 0; k < 300; ++k) {
    solver.Solve(x, &r);
    failures += r.success ? 0 : 1;
    ExpectAdmissible(p, r, box_only);
    x = nmpc::DiscreteStep(x, r.u0, 0.1, p.z_star_m);
  }
  EXPECT_EQ(failures, 0);
  EXPECT_LT((x - p.x_ref).cwiseAbs().maxCoeff(), 1e-2) << x.transpose();
}

}  // namespace
}  // namespace ibvs

namespace ibvs {
namespace {

// The dense KKT solver and MUMPS give the same solutions (§3.8.2 with Nc = 1 and 10, §4.4.1).
TEST(NmpcSolver, DenseAndMumpsLinearSolversAgree) {
  for (int config = 0; config < 3; ++config) {
    NmpcParams p = config == 2 ? NmpcParams::ThesisExperiment() : NmpcParams::ThesisSimulation();
    if (config == 1) p.Nc = 10;
    NmpcParams q = p;
    q.linear_solver = NmpcParams::LinearSolver::kMumps;
    NmpcSolver dense(p), mumps(q);
    State x = ThesisX0();
    if (config == 2) x << 0.8, -0.6, 2.2, 0.6, 0.0, 0.0, 0.0;
    for (int k = 0; k < 20; ++k) {
      const NmpcResult a = dense.Solve(x), b = mumps.Solve(x);
      ASSERT_TRUE(a.success && b.success) << "config " << config << " k " << k;
      EXPECT_NEAR(a.cost, b.cost, 1e-7 * (1.0 + b.cost));
      EXPECT_LT((a.u0 - b.u0).norm(), 1e-4);
      x = nmpc::DiscreteStep(x, a.u0, config == 2 ? 0.1 : p.T_pred_s, p.z_star_m);
    }
  }
}

}  // namespace
}  // namespace ibvs
