// The LP and QP solvers behind the explicit MPC: checked against brute force and KKT conditions.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "control/empc/lp.hpp"
#include "control/empc/qp.hpp"

namespace ibvs::empc {
namespace {

// max cᵀy over a 2-D polygon by enumerating the vertices (all pairs of rows).
double BruteForceLp2(const Eigen::Vector2d& c, const Eigen::MatrixXd& A, const Eigen::VectorXd& b,
                     bool* feasible) {
  double best = -1e300;
  *feasible = false;
  for (int i = 0; i < A.rows(); ++i) {
    for (int j = i + 1; j < A.rows(); ++j) {
      Eigen::Matrix2d M;
      M << A.row(i), A.row(j);
      if (std::abs(M.determinant()) < 1e-12) continue;
      const Eigen::Vector2d y = M.partialPivLu().solve(Eigen::Vector2d(b(i), b(j)));
      if ((A * y - b).maxCoeff() <= 1e-9) {
        *feasible = true;
        best = std::max(best, c.dot(y));
      }
    }
  }
  return best;
}

TEST(Lp, RandomPolygonsMatchVertexEnumeration) {
  std::mt19937 rng(7);
  std::normal_distribution<double> n01;
  int feasible_cases = 0, infeasible_cases = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const int m = 3 + trial % 12;
    Eigen::MatrixXd A(m + 4, 2);
    Eigen::VectorXd b(m + 4);
    for (int i = 0; i < m; ++i) {
      A.row(i) << n01(rng), n01(rng);
      b(i) = n01(rng) + (trial % 3 == 0 ? -1.0 : 1.0);
    }
    A.bottomRows(4) << 1, 0, -1, 0, 0, 1, 0, -1;  // box |y| ≤ 5 keeps it bounded
    b.tail(4).setConstant(5.0);
    const Eigen::Vector2d c(n01(rng), n01(rng));
    bool feasible = false;
    const double expect = BruteForceLp2(c, A, b, &feasible);
    const LpResult r = SolveLp(c, A, b);
    if (feasible) {
      ++feasible_cases;
      ASSERT_EQ(r.status, LpResult::kOptimal) << trial;
      EXPECT_NEAR(r.value, expect, 1e-8) << trial;
      EXPECT_LE((A * r.y - b).maxCoeff(), 1e-8);
    } else {
      ++infeasible_cases;
      EXPECT_EQ(r.status, LpResult::kInfeasible) << trial;
    }
  }
  EXPECT_GT(feasible_cases, 50);
  EXPECT_GT(infeasible_cases, 5);
}

TEST(Lp, DegenerateVertexAndUnbounded) {
  // Many rows through the optimal vertex (1, 1), including duplicates and noise-level entries.
  Eigen::MatrixXd A(6, 2);
  Eigen::VectorXd b(6);
  A << 1, 0, 0, 1, 1, 1, 1, 1, 2, 1, 1e-17, 1;
  b << 1, 1, 2, 2, 3, 1;
  const LpResult r = SolveLp(Eigen::Vector2d(1, 1), A, b);
  ASSERT_EQ(r.status, LpResult::kOptimal);
  EXPECT_NEAR(r.value, 2.0, 1e-12);
  // y1 unbounded above.
  Eigen::MatrixXd A2(2, 2);
  A2 << -1, 0, 0, 1;
  EXPECT_EQ(SolveLp(Eigen::Vector2d(1, 0), A2, Eigen::Vector2d(0, 0)).status, LpResult::kUnbounded);
}

// KKT residuals of min ½UᵀHU + gᵀU s.t. GU ≤ h at a solver result.
void ExpectKkt(const Eigen::MatrixXd& H, const Eigen::VectorXd& g, const Eigen::MatrixXd& G,
               const Eigen::VectorXd& h, const QpResult& r) {
  ASSERT_EQ(r.status, QpResult::kOptimal);
  EXPECT_LE((G * r.U - h).maxCoeff(), 1e-9);
  Eigen::VectorXd grad = H * r.U + g;
  for (size_t j = 0; j < r.active.size(); ++j) {
    EXPECT_GE(r.lambda(static_cast<int>(j)), -1e-10);
    EXPECT_NEAR(G.row(r.active[j]).dot(r.U), h(r.active[j]), 1e-9);
    grad += r.lambda(static_cast<int>(j)) * G.row(r.active[j]).transpose();
  }
  EXPECT_LE(grad.cwiseAbs().maxCoeff(), 1e-8 * (1.0 + g.cwiseAbs().maxCoeff()));
  // Working set rows are linearly independent.
  if (!r.active.empty()) {
    Eigen::MatrixXd GW(r.active.size(), G.cols());
    for (size_t j = 0; j < r.active.size(); ++j) GW.row(static_cast<int>(j)) = G.row(r.active[j]);
    EXPECT_EQ(Eigen::FullPivLU<Eigen::MatrixXd>(GW).rank(), static_cast<int>(r.active.size()));
  }
}

TEST(Qp, RandomStrictlyConvexQpsSatisfyKkt) {
  std::mt19937 rng(3);
  std::normal_distribution<double> n01;
  for (int trial = 0; trial < 200; ++trial) {
    const int n = 2 + trial % 9, m = 3 + trial % 25;
    Eigen::MatrixXd R = Eigen::MatrixXd::NullaryExpr(n, n, [&]() { return n01(rng); });
    const Eigen::MatrixXd H = R * R.transpose() + 0.1 * Eigen::MatrixXd::Identity(n, n);
    const Eigen::VectorXd g = Eigen::VectorXd::NullaryExpr(n, [&]() { return 3 * n01(rng); });
    Eigen::MatrixXd G = Eigen::MatrixXd::NullaryExpr(m, n, [&]() { return n01(rng); });
    Eigen::VectorXd h = Eigen::VectorXd::NullaryExpr(m, [&]() { return std::abs(n01(rng)); });
    if (trial % 4 == 0) {  // degenerate: duplicated rows and a dependent row, all active
      G.row(1) = G.row(0);
      h(1) = h(0);
      G.row(2) = G.row(0) + G.row(1);
      h(2) = h(0) + h(1);
    }
    ExpectKkt(H, g, G, h, DenseQp(H).Solve(g, G, h));
  }
}

TEST(Qp, DetectsInfeasibility) {
  const Eigen::MatrixXd H = Eigen::MatrixXd::Identity(2, 2);
  Eigen::MatrixXd G(2, 2);
  G << 1, 0, -1, 0;  // y0 ≤ −1 and y0 ≥ 1
  EXPECT_EQ(DenseQp(H).Solve(Eigen::Vector2d(0, 0), G, Eigen::Vector2d(-1, -1)).status,
            QpResult::kInfeasible);
  Eigen::MatrixXd G0 = Eigen::MatrixXd::Zero(1, 2);  // 0 ≤ −1
  EXPECT_EQ(DenseQp(H).Solve(Eigen::Vector2d(0, 0), G0, Eigen::VectorXd::Constant(1, -1)).status,
            QpResult::kInfeasible);
}

}  // namespace
}  // namespace ibvs::empc
