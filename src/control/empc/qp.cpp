#include "control/empc/qp.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace ibvs::empc {

DenseQp::DenseQp(const Eigen::MatrixXd& H) {
  Eigen::LLT<Eigen::MatrixXd> llt(H);
  if (llt.info() != Eigen::Success)
    throw std::invalid_argument("DenseQp: H is not positive definite");
  Hinv_ = llt.solve(Eigen::MatrixXd::Identity(H.rows(), H.cols()));
  Hinv_ = 0.5 * (Hinv_ + Hinv_.transpose()).eval();
}

QpResult DenseQp::Solve(const Eigen::VectorXd& g, const Eigen::MatrixXd& G,
                        const Eigen::VectorXd& h) const {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const int n = static_cast<int>(Hinv_.rows());
  const int m = static_cast<int>(G.rows());
  Eigen::VectorXd row_norm(m);
  for (int i = 0; i < m; ++i) {
    const double nrm = G.row(i).norm();
    row_norm(i) = nrm > 1e-14 ? nrm : 1.0;  // parameter-only rows: slack as is
  }

  QpResult res;
  Eigen::VectorXd x = -Hinv_ * g;
  std::vector<int> A;
  std::vector<double> u;
  std::vector<char> in_A(static_cast<size_t>(m), 0);
  const int max_iter = 10 * (m + n) + 50;
  int iter = 0;
  for (;;) {
    // Step 1: most violated constraint (normalised slack).
    int p = -1;
    double worst = -1e-11;
    for (int i = 0; i < m; ++i) {
      if (in_A[static_cast<size_t>(i)]) continue;
      const double s = (h(i) - G.row(i).dot(x)) / row_norm(i);
      if (s < worst) {
        worst = s;
        p = i;
      }
    }
    if (p < 0) break;
    double u_p = 0.0;
    const Eigen::VectorXd np = -G.row(p).transpose();
    // Step 2: primal/dual steps until p can join the working set.
    for (;;) {
      if (++iter > max_iter) {
        res.status = QpResult::kMaxIter;
        return res;
      }
      const int q = static_cast<int>(A.size());
      Eigen::VectorXd z = Hinv_ * np;
      Eigen::VectorXd r;
      if (q > 0) {
        Eigen::MatrixXd N(n, q);
        for (int j = 0; j < q; ++j) N.col(j) = -G.row(A[static_cast<size_t>(j)]).transpose();
        const Eigen::MatrixXd HinvN = Hinv_ * N;
        const Eigen::MatrixXd M = N.transpose() * HinvN;
        r = M.ldlt().solve(HinvN.transpose() * np);
        z -= HinvN * r;
      }
      // Partial (dual) step: first multiplier that would become negative.
      double t1 = kInf;
      int k = -1;
      for (int j = 0; j < q; ++j) {
        if (r(j) > 1e-12) {
          const double tj = u[static_cast<size_t>(j)] / r(j);
          if (tj < t1) {
            t1 = tj;
            k = j;
          }
        }
      }
      // Full (primal) step: makes constraint p active.
      const double znp = z.dot(np);
      const double scale = np.dot(Hinv_ * np);
      double t2 = kInf;
      const double s_p = h(p) - G.row(p).dot(x);
      if (znp > 1e-10 * scale && scale > 0) t2 = -s_p / znp;
      const double t = std::min(t1, t2);
      if (t == kInf) {
        res.status = QpResult::kInfeasible;
        return res;
      }
      for (int j = 0; j < q; ++j) u[static_cast<size_t>(j)] -= t * r(j);
      u_p += t;
      if (t2 < kInf) x += t * z;
      if (t2 <= t1) {
        A.push_back(p);
        u.push_back(u_p);
        in_A[static_cast<size_t>(p)] = 1;
        break;
      }
      in_A[static_cast<size_t>(A[static_cast<size_t>(k)])] = 0;
      A.erase(A.begin() + k);
      u.erase(u.begin() + k);
    }
  }
  res.status = QpResult::kOptimal;
  res.U = x;
  res.active = A;
  res.lambda = Eigen::Map<const Eigen::VectorXd>(u.data(), static_cast<Eigen::Index>(u.size()));
  res.iterations = iter;
  return res;
}

}  // namespace ibvs::empc
