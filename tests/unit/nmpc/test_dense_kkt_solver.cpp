// Dense MA27-convention solver (dense_kkt_solver.hpp): solution residual and inertia on
// Ipopt-like KKT matrices (slack curvature from 1e-10 to 1e10), dense indefinite matrices and
// sparse matrices with zero diagonals, against Eigen's symmetric eigen-decomposition.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>
#include <vector>

#include "control/nmpc/dense_kkt_solver.hpp"

namespace ibvs::nmpc {
namespace {

struct Outcome {
  int iflag = 0, negevals = 0;
  Eigen::VectorXd x;
};

// Factor and solve M x = b through the MA27 entry points, triplets from the lower triangle
// (plus duplicated diagonal pieces and some upper-triangle entries, which must be summed).
Outcome SolveWithMa27(const Eigen::MatrixXd& M, const Eigen::VectorXd& b, std::mt19937& rng) {
  const int n = static_cast<int>(M.rows());
  std::vector<int> irn, icn;
  std::vector<double> val;
  std::bernoulli_distribution coin(0.5);
  for (int c = 0; c < n; ++c) {
    for (int r = c; r < n; ++r) {
      if (M(r, c) == 0.0 && r != c) continue;
      if (r == c && coin(rng)) {  // split a diagonal into two triplets
        irn.insert(irn.end(), {r + 1, r + 1});
        icn.insert(icn.end(), {c + 1, c + 1});
        val.insert(val.end(), {0.25 * M(r, c), 0.75 * M(r, c)});
      } else if (coin(rng)) {  // upper-triangle spelling
        irn.push_back(c + 1);
        icn.push_back(r + 1);
        val.push_back(M(r, c));
      } else {
        irn.push_back(r + 1);
        icn.push_back(c + 1);
        val.push_back(M(r, c));
      }
    }
  }
  int N = n, NZ = static_cast<int>(val.size());
  int icntl[30], info[20], nsteps = 0, iflag = 0, maxfrt = 0;
  double cntl[5], ops = 0.0;
  ma27::Ma27id(icntl, cntl);
  cntl[0] = 1e-8;
  std::vector<int> ikeep(3 * n), iw1(2 * n), iw(10);
  int liw = static_cast<int>(iw.size());
  ma27::Ma27ad(&N, &NZ, irn.data(), icn.data(), iw.data(), &liw, ikeep.data(), iw1.data(), &nsteps,
               &iflag, icntl, cntl, info, &ops);
  EXPECT_EQ(info[0], 0);
  std::vector<double> a(info[4]);
  iw.assign(info[5], 0);
  liw = info[5];
  int la = info[4];
  std::copy(val.begin(), val.end(), a.begin());
  ma27::Ma27bd(&N, &NZ, irn.data(), icn.data(), a.data(), &la, iw.data(), &liw, ikeep.data(),
               &nsteps, &maxfrt, iw1.data(), icntl, cntl, info);
  Outcome out;
  out.iflag = info[0];
  out.negevals = info[14];
  std::vector<double> w(maxfrt), rhs(b.data(), b.data() + n);
  ma27::Ma27cd(&N, a.data(), &la, iw.data(), &liw, w.data(), &maxfrt, rhs.data(), iw1.data(),
               &nsteps, icntl, cntl);
  out.x = Eigen::Map<Eigen::VectorXd>(rhs.data(), n);
  return out;
}

void Check(const Eigen::MatrixXd& M, std::mt19937& rng, const std::string& what) {
  const int n = static_cast<int>(M.rows());
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(M);
  const Eigen::VectorXd ev = es.eigenvalues();
  const double scale = ev.cwiseAbs().maxCoeff();
  if (ev.cwiseAbs().minCoeff() < 1e-9 * scale) return;  // numerically singular: ambiguous
  Eigen::VectorXd b = Eigen::VectorXd::Random(n);
  const Outcome o = SolveWithMa27(M, b, rng);
  ASSERT_EQ(o.iflag, 0) << what;
  EXPECT_EQ(o.negevals, (ev.array() < 0.0).count()) << what;
  // Backward error ‖Mx − b‖ / (‖M‖ ‖x‖ + ‖b‖) ≤ 1e-8: the MA27 threshold test with pivtol
  // 1e-8 admits element growth up to 1e8 (Ipopt refines iteratively on top of this)
  const double berr = (M * o.x - b).norm() / (scale * o.x.norm() + b.norm());
  EXPECT_LT(berr, 1e-8) << what;
}

// Ipopt's aug system for min f s.t. d(x) − s = 0: [W + Σx, 0, Jᵀ; 0, Σs, −I; J, −I, −δ].
TEST(DenseKktSolver, IpoptLikeKktMatrices) {
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> U(-1.0, 1.0), E(-10.0, 10.0);
  for (int trial = 0; trial < 200; ++trial) {
    const int nx = 4 + trial % 37, m = 2 + trial % 29;
    const int n = nx + 2 * m;
    Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n, n);
    Eigen::MatrixXd W = Eigen::MatrixXd::Random(nx, nx);
    W = (W + W.transpose()).eval();
    if (trial % 2) W += nx * Eigen::MatrixXd::Identity(nx, nx);  // convex half
    M.topLeftCorner(nx, nx) = W;
    for (int i = 0; i < m; ++i) {
      const int s = nx + i, y = nx + m + i;
      M(s, s) = std::pow(10.0, E(rng));  // Σs spans 1e-10 … 1e10
      M(s, y) = M(y, s) = -1.0;
      M(y, y) = trial % 3 == 0 ? -1e-8 : 0.0;
      for (int k = 0; k < 3; ++k) {  // three Jacobian entries per row
        const int c = (i * 7 + k * 3 + trial) % nx;
        M(y, c) = M(c, y) = M(y, c) + U(rng);
      }
    }
    Check(M, rng, "kkt trial " + std::to_string(trial));
  }
}

TEST(DenseKktSolver, DenseAndSparseIndefiniteMatrices) {
  std::mt19937 rng(22);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  std::bernoulli_distribution sparse(0.8);
  for (int trial = 0; trial < 200; ++trial) {
    const int n = 1 + trial % 60;
    Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n, n);
    for (int c = 0; c < n; ++c) {
      for (int r = c; r < n; ++r) {
        if (trial % 2 && sparse(rng) && r != c) continue;
        M(r, c) = M(c, r) = U(rng);
      }
      if (trial % 4 == 1 && c % 3 == 0) M(c, c) = 0.0;  // zero diagonals
    }
    Check(M, rng, "random trial " + std::to_string(trial));
  }
}

TEST(DenseKktSolver, ExactlySingularIsReported) {
  std::mt19937 rng(23);
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(6, 6);
  M.topLeftCorner(3, 3) = Eigen::Matrix3d::Identity();  // rows 3..5 all zero
  const Outcome o = SolveWithMa27(M, Eigen::VectorXd::Ones(6), rng);
  EXPECT_EQ(o.iflag, 3);
}

}  // namespace
}  // namespace ibvs::nmpc
