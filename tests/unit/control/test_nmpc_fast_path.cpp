// NmpcSolver's per-solve fast path (nmpc_solver.cpp): letting Ipopt keep its structures between
// solves (NmpcParams::reuse_ipopt_structure, used only where it is exact) gives bit-identical
// results to rebuilding them at every solve, along closed loops of the discrete model (3.16)
// that include starting points where Ipopt's gradient-based scaling is active, roll/pitch limit
// changes, Reset, invalid inputs and Ipopt failures.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>
#include <utility>

#include "control/nmpc/nmpc_problem.hpp"
#include "control/nmpc/nmpc_solver.hpp"

namespace ibvs {
namespace {

using nmpc::Input;
using nmpc::State;

// Bitwise equality (distinguishes −0 from +0 and compares NaNs).
bool Same(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

template <typename V>
bool SameVector(const V& a, const V& b) {
  if (a.size() != b.size()) return false;
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    if (!Same(a[i], b[i])) return false;
  }
  return true;
}

void ExpectIdentical(const NmpcResult& a, const NmpcResult& b, const std::string& where) {
  EXPECT_EQ(a.success, b.success) << where;
  EXPECT_EQ(a.status, b.status) << where;
  EXPECT_EQ(a.ipopt_status, b.ipopt_status) << where;
  EXPECT_EQ(a.iterations, b.iterations) << where;
  EXPECT_EQ(a.used_fallback, b.used_fallback) << where;
  EXPECT_TRUE(Same(a.cost, b.cost)) << where << ": " << a.cost << " vs " << b.cost;
  EXPECT_TRUE(SameVector(a.u0, b.u0))
      << where << ": " << a.u0.transpose() << " vs " << b.u0.transpose();
  ASSERT_EQ(a.plan.size(), b.plan.size()) << where;
  for (std::size_t i = 0; i < a.plan.size(); ++i) {
    EXPECT_TRUE(SameVector(a.plan[i], b.plan[i])) << where << " plan " << i;
  }
  ASSERT_EQ(a.predicted.size(), b.predicted.size()) << where;
  for (std::size_t j = 0; j < a.predicted.size(); ++j) {
    EXPECT_TRUE(SameVector(a.predicted[j], b.predicted[j])) << where << " predicted " << j;
  }
}

// Two solvers, structure reuse on and off, follow the same closed loop (driven by the first);
// every result must be bit-identical. Events: roll/pitch limits tightened at step 30 and
// restored at 60, a non-finite x_k at 45, the given x_k (if any) at 50 and 51, Reset at 80.
// Returns the statuses of steps 50 and 51.
std::pair<NmpcStatus, NmpcStatus> ExpectSameClosedLoop(NmpcParams p, const State& x0, double dt,
                                                       int steps, const std::string& name,
                                                       const State* x50 = nullptr) {
  p.reuse_ipopt_structure = true;
  NmpcSolver reuse(p);
  p.reuse_ipopt_structure = false;
  NmpcSolver rebuild(p);
  State x = x0;
  NmpcResult a, b;
  int successes = 0;
  std::pair<NmpcStatus, NmpcStatus> status50{NmpcStatus::kSolved, NmpcStatus::kSolved};
  for (int k = 0; k < steps; ++k) {
    if (k == 30 || k == 60) {
      const double lim = k == 30 ? 0.6 * p.roll_max_rad : p.roll_max_rad;
      reuse.SetRollPitchLimits(lim, lim);
      rebuild.SetRollPitchLimits(lim, lim);
    }
    if (k == 80) {
      reuse.Reset();
      rebuild.Reset();
    }
    State xk = x;
    if (k == 45) xk[nmpc::kV2] = std::nan("");
    if ((k == 50 || k == 51) && x50 != nullptr) xk = *x50;
    reuse.Solve(xk, &a);
    rebuild.Solve(xk, &b);
    ExpectIdentical(a, b, name + " step " + std::to_string(k));
    if (::testing::Test::HasFailure()) return status50;
    successes += a.success ? 1 : 0;
    if (k == 50) status50.first = a.status;
    if (k == 51) status50.second = a.status;
    x = nmpc::DiscreteStep(x, a.u0, dt, p.z_star_m);
  }
  EXPECT_GT(successes, steps / 2) << name;
  return status50;
}

// The §3.8.1 initial state.
State ThesisX0() {
  State x;
  x << 0.881, 0.764, 3.0, 0.174, 0.0, 0.0, 0.0;
  return x;
}

TEST(NmpcFastPath, StructureReuseIsBitIdenticalThesisNc1) {
  ExpectSameClosedLoop(NmpcParams::ThesisSimulation(), ThesisX0(), 0.03, 120, "thesis Nc=1");
}

TEST(NmpcFastPath, StructureReuseIsBitIdenticalThesisNc10) {
  NmpcParams p = NmpcParams::ThesisSimulation();
  p.Nc = 10;
  ExpectSameClosedLoop(p, ThesisX0(), 0.03, 100, "thesis Nc=10");
}

// §4.4.1: Ipopt's gradient-based scaling is active at the first starting points (the gradient
// exceeds nlp_scaling_max_gradient = 100), so both paths of the reuse decision are taken; at
// steps 50 and 51 a velocity of 5 m/s makes the state box |v| ≤ 0.5 m/s unreachable: Ipopt
// goes through its restoration phase and fails, twice in a row.
TEST(NmpcFastPath, StructureReuseIsBitIdenticalExperiment) {
  const NmpcParams p = NmpcParams::ThesisExperiment();
  State x0;
  x0 << 0.8, -0.6, 2.2, 0.6, 0.0, 0.0, 0.0;
  nmpc::CondensedProblem problem(p);
  problem.SetInitialState(x0);
  Eigen::VectorXd w = Eigen::VectorXd::Zero(problem.num_variables()), grad(w.size());
  problem.Gradient(w.data(), grad.data());
  ASSERT_GT(grad.cwiseAbs().maxCoeff(), 100.0) << "the case no longer activates the scaling";
  State infeasible = x0;
  infeasible[nmpc::kV1] = 5.0;
  const auto [s50, s51] = ExpectSameClosedLoop(p, x0, 0.1, 120, "experiment", &infeasible);
  EXPECT_EQ(s50, NmpcStatus::kInfeasible);
  EXPECT_EQ(s51, NmpcStatus::kInfeasible);
}

}  // namespace
}  // namespace ibvs
