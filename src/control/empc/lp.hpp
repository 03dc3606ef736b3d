// Small dense linear programs for the multi-parametric QP: redundancy elimination, Chebyshev
// centres and bounding boxes of critical regions (a handful of variables, a few hundred rows).
#pragma once

#include <Eigen/Dense>

namespace ibvs::empc {

struct LpResult {
  enum Status { kOptimal, kInfeasible, kUnbounded, kNumerical };
  Status status = kNumerical;
  Eigen::VectorXd y;   ///< maximiser (kOptimal only)
  double value = 0.0;  ///< cᵀy at the maximiser
};

/// max cᵀy s.t. A y ≤ b, y ∈ R^d free.
///
/// Solved exactly (up to round-off) by the two-phase tableau simplex with Bland's rule on the
/// dual  min bᵀλ s.t. Aᵀλ = c, λ ≥ 0, whose d equality rows keep the tableau small when
/// d ≪ rows(A). The primal maximiser is the vertex of the d rows in the optimal dual basis.
/// kUnbounded covers "primal unbounded" (dual infeasible), also returned when A has rank < d.
LpResult SolveLp(const Eigen::VectorXd& c, const Eigen::MatrixXd& A, const Eigen::VectorXd& b);

}  // namespace ibvs::empc
