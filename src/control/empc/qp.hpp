// Dense strictly convex QP solver (Goldfarb–Idnani dual active-set method), used online to
// verify the explicit law and offline to find the optimal active set at a point of x-space.
#pragma once

#include <Eigen/Dense>
#include <vector>

namespace ibvs::empc {

struct QpResult {
  enum Status { kOptimal, kInfeasible, kMaxIter };
  Status status = kMaxIter;
  Eigen::VectorXd U;        ///< minimiser
  std::vector<int> active;  ///< final working set: linearly independent rows of G, λ ≥ 0
  Eigen::VectorXd lambda;   ///< multipliers of `active` (same order)
  int iterations = 0;
};

/// min ½UᵀHU + gᵀU  s.t.  G U ≤ h, with H symmetric positive definite (fixed per instance).
///
/// Goldfarb & Idnani (1983): start at the unconstrained minimiser, add the most violated
/// constraint, take primal/dual steps and drop constraints whose multiplier would go negative.
/// The working set stays linearly independent, so degenerate points (more active constraints
/// than variables, or dependent rows) are handled: dependent active rows are left out of it.
/// Projections are recomputed from scratch every step (n ≤ a few dozen here).
class DenseQp {
 public:
  explicit DenseQp(const Eigen::MatrixXd& H);
  QpResult Solve(const Eigen::VectorXd& g, const Eigen::MatrixXd& G,
                 const Eigen::VectorXd& h) const;
  const Eigen::MatrixXd& Hinv() const { return Hinv_; }

 private:
  Eigen::MatrixXd Hinv_;
};

}  // namespace ibvs::empc
