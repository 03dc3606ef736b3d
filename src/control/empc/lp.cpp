#include "control/empc/lp.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace ibvs::empc {
namespace {

constexpr double kPivotTol = 1e-9;
constexpr double kCostTol = 1e-11;

// Tableau rows: d equality rows of the dual; columns 0..n-1 variables, column n = rhs.
struct Tableau {
  Eigen::MatrixXd t;
  std::vector<int> basis;  // basic column of each row

  void Pivot(int row, int col) {
    const int rows = static_cast<int>(t.rows());
    t.row(row) /= t(row, col);
    for (int r = 0; r < rows; ++r) {
      if (r != row && t(r, col) != 0.0) t.row(r) -= t(r, col) * t.row(row);
    }
    basis[static_cast<size_t>(row)] = col;
  }

  // Minimises cost over columns [0, n_allowed) (others never enter). Entering: Bland's rule.
  // Returns false when unbounded.
  bool Minimise(const Eigen::VectorXd& cost, int n_allowed, int max_iter) {
    const int rows = static_cast<int>(t.rows());
    const int rhs = static_cast<int>(t.cols()) - 1;
    for (int iter = 0; iter < max_iter; ++iter) {
      // Entering column: the first with negative reduced cost.
      int enter = -1;
      for (int j = 0; j < n_allowed; ++j) {
        double rc = cost(j);
        for (int r = 0; r < rows; ++r) rc -= cost(basis[static_cast<size_t>(r)]) * t(r, j);
        if (rc < -kCostTol) {
          enter = j;
          break;
        }
      }
      if (enter < 0) return true;
      // Leaving row: minimum ratio, ties broken by the smallest basic index.
      // Leaving row: minimum ratio; among (near-)ties the largest pivot, for stability
      // (ties are the rule here: most right-hand sides of the dual are 0).
      double best = std::numeric_limits<double>::infinity();
      for (int r = 0; r < rows; ++r) {
        if (t(r, enter) > kPivotTol) best = std::min(best, t(r, rhs) / t(r, enter));
      }
      int leave = -1;
      for (int r = 0; r < rows; ++r) {
        if (t(r, enter) > kPivotTol && t(r, rhs) / t(r, enter) <= best + 1e-12 * (1.0 + best) &&
            (leave < 0 || t(r, enter) > t(leave, enter))) {
          leave = r;
        }
      }
      if (leave < 0) return false;
      Pivot(leave, enter);
    }
    return true;  // iteration cap: caller checks optimality through the result
  }
};

}  // namespace

LpResult SolveLp(const Eigen::VectorXd& c, const Eigen::MatrixXd& A, const Eigen::VectorXd& b) {
  const int m = static_cast<int>(A.rows());
  const int d = static_cast<int>(A.cols());
  LpResult result;
  // Round-off noise in the rows (|a| ≪ 1 on unit-norm rows) only makes pivots ill-conditioned.
  const double amax = A.size() > 0 ? A.cwiseAbs().maxCoeff() : 1.0;
  const Eigen::MatrixXd Ac = (A.cwiseAbs().array() < 1e-13 * amax).select(0.0, A);
  // Phase 1 tableau: Aᵀλ + art = c (rows sign-flipped so that c ≥ 0).
  Tableau tab;
  tab.t.setZero(d, m + d + 1);
  tab.basis.resize(static_cast<size_t>(d));
  for (int r = 0; r < d; ++r) {
    const double sign = c(r) < 0.0 ? -1.0 : 1.0;
    tab.t.block(r, 0, 1, m) = sign * Ac.col(r).transpose();
    tab.t(r, m + r) = 1.0;
    tab.t(r, m + d) = sign * c(r);
    tab.basis[static_cast<size_t>(r)] = m + r;
  }
  const int max_iter = 50 * (m + d) + 100;
  Eigen::VectorXd cost1 = Eigen::VectorXd::Zero(m + d);
  cost1.tail(d).setOnes();
  tab.Minimise(cost1, m + d, max_iter);
  double infeas = 0.0;
  for (int r = 0; r < d; ++r) {
    if (tab.basis[static_cast<size_t>(r)] >= m) infeas += tab.t(r, m + d);
  }
  if (infeas > 1e-9 * (1.0 + c.cwiseAbs().sum())) {
    result.status = LpResult::kUnbounded;
    return result;
  }
  // Drive the remaining (zero-level) artificials out of the basis.
  for (int r = 0; r < d; ++r) {
    if (tab.basis[static_cast<size_t>(r)] < m) continue;
    int col = -1;
    double best = 1e-9;
    for (int j = 0; j < m; ++j) {
      if (std::abs(tab.t(r, j)) > best) {
        best = std::abs(tab.t(r, j));
        col = j;
      }
    }
    if (col < 0) {  // rank(A) < d: some direction of y is unconstrained
      result.status = LpResult::kUnbounded;
      return result;
    }
    tab.Pivot(r, col);
  }
  // Phase 2: minimise bᵀλ; artificials may not re-enter.
  Eigen::VectorXd cost2 = Eigen::VectorXd::Zero(m + d);
  cost2.head(m) = b;
  if (!tab.Minimise(cost2, m, max_iter)) {
    result.status = LpResult::kInfeasible;
    return result;
  }
  // Primal vertex: the d rows of the optimal basis hold with equality.
  Eigen::MatrixXd AB(d, d);
  Eigen::VectorXd bB(d);
  for (int r = 0; r < d; ++r) {
    const int i = tab.basis[static_cast<size_t>(r)];
    AB.row(r) = A.row(i);
    bB(r) = b(i);
  }
  Eigen::FullPivLU<Eigen::MatrixXd> lu(AB);
  if (lu.rank() < d) {
    result.status = LpResult::kNumerical;
    return result;
  }
  result.y = lu.solve(bB);
  result.value = c.dot(result.y);
  // Guard against an iteration cap or round-off: the vertex must be (nearly) feasible.
  const double viol = m > 0 ? (A * result.y - b).maxCoeff() : 0.0;
  result.status =
      viol <= 1e-7 * (1.0 + b.cwiseAbs().maxCoeff()) ? LpResult::kOptimal : LpResult::kNumerical;
  return result;
}

}  // namespace ibvs::empc
