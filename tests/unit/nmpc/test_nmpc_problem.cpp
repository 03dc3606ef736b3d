// Condensed NLP (nmpc_problem.hpp): cost against a plain rollout of (3.16), and the exact
// gradient, constraint Jacobian and Lagrangian Hessian against central finite differences.
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "control/nmpc/nmpc_problem.hpp"

namespace ibvs::nmpc {
namespace {

// Configurations the derivatives are checked on.
std::vector<NmpcParams> Configurations() {
  std::vector<NmpcParams> out;
  NmpcParams a = NmpcParams::ThesisSimulation();  // Np = 10, Nc = 1
  out.push_back(a);
  a.Nc = 10;  // Np = Nc = 10
  out.push_back(a);
  NmpcParams b = NmpcParams::ThesisSimulation();  // Nc < Np, R ≠ 0, general weights, boxes
  b.Np = 7;
  b.Nc = 3;
  b.T_pred_s = 0.2;
  b.z_star_m = 1.3;
  b.q_diag << 3, 5, 7, 0.5, 2, 1, 4;
  b.r_diag << 0.3, 1.0, 2.0, 0.7;
  b.x_ref << 0.1, -0.2, 1.1, 0.3, 0, 0, 0;
  b.x_min << -2, -2, -5, -3, -0.5, -0.5, -0.5;
  b.x_max = -b.x_min;
  b.roll_max_rad = 0.3;
  b.pitch_max_rad = 0.25;
  out.push_back(b);
  out.push_back(NmpcParams::ThesisExperiment());  // §4.4.1: boxes only, T = 1 s
  NmpcParams c = NmpcParams::ThesisExperiment();  // ... with (3.25)–(3.26) as well
  c.tilt_constraints = c.thrust_constraints = true;
  c.x_min[kS4] = -NmpcParams::kInf;  // a partly bounded state vector
  c.x_max[kV3] = NmpcParams::kInf;
  out.push_back(c);
  // Visibility rows (perception-aware NMPC): the thesis set-up at 700 px, and the general
  // configuration with a camera offset, an off-centre principal point and non-square pixels
  NmpcParams d = NmpcParams::ThesisSimulation();
  d.visibility.enabled = true;
  d.visibility.width_px = d.visibility.height_px = 700;
  d.roll_max_rad = d.pitch_max_rad = 0.35;
  out.push_back(d);
  b.visibility = d.visibility;
  b.visibility.width_px = 640;
  b.visibility.height_px = 480;
  VisibilityGeometry& geo = b.visibility.geometry;
  geo.fx_px = 450;
  b.visibility.margin = 30.0 / geo.fx_px;                  // 30 px
  b.visibility.penalty = 2.0 * geo.fx_px;                  // 2 per px
  b.visibility.penalty_sq = 0.05 * geo.fx_px * geo.fx_px;  // 0.05 per px²
  geo.fy_px = 470;
  geo.cx_px = 330;
  geo.cy_px = 231;
  geo.beta_rad = 0.3;
  geo.d_C_m = Vec3(0.12, 0.02, -0.03);
  out.push_back(b);
  // Move blocking and the terminal level-view row: the 1-s visibility horizon with 4 inputs of
  // 5 stages, and the general configuration with blocks of 2 (the last input holds longer)
  d.Np = 20;
  d.T_pred_s = 0.05;
  d.Nc = 4;
  d.move_block_stages = 5;
  d.warm_start_shift = 0;
  d.visibility.terminal_level_view = true;
  d.visibility.terminal_margin = 150.0 / d.visibility.geometry.fx_px;  // 150 px
  out.push_back(d);
  b.move_block_stages = 2;
  b.warm_start_shift = 0;
  b.visibility.terminal_level_view = true;
  b.visibility.terminal_penalty_scale = 3.5;  // the terminal slack weighs differently
  out.push_back(b);
  // The inner loop's overshoot on the first 0.2 s of stage rows (from the measured tilt that
  // the derivative test sets)
  d.visibility.tilt_overshoot = 0.4;
  d.visibility.tilt_overshoot_s = 0.2;
  out.push_back(d);
  return out;
}

Eigen::VectorXd RandomW(int n, std::mt19937& rng) {
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  Eigen::VectorXd w(n);
  for (int i = 0; i < n; ++i) w[i] = (i % kNu == kPsiRate ? 0.5 : 3.0) * U(rng);
  return w;
}

State RandomState(std::mt19937& rng) {
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  State x;
  x << U(rng), U(rng), 2.0 + U(rng), U(rng), 0.5 * U(rng), 0.5 * U(rng), 0.5 * U(rng);
  return x;
}

// |a − b| ≤ tol (1 + max(|a|, |b|)) elementwise.
void ExpectClose(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, double tol,
                 const std::string& what) {
  ASSERT_EQ(a.rows(), b.rows());
  ASSERT_EQ(a.cols(), b.cols());
  for (int i = 0; i < a.rows(); ++i) {
    for (int j = 0; j < a.cols(); ++j) {
      const double scale = 1.0 + std::max(std::abs(a(i, j)), std::abs(b(i, j)));
      EXPECT_LE(std::abs(a(i, j) - b(i, j)), tol * scale)
          << what << "(" << i << "," << j << "): " << a(i, j) << " vs " << b(i, j);
    }
  }
}

Eigen::MatrixXd DenseJacobian(CondensedProblem& pb, const Eigen::VectorXd& w) {
  std::vector<int> r(pb.nnz_jacobian()), c(pb.nnz_jacobian());
  std::vector<double> v(pb.nnz_jacobian());
  pb.JacobianStructure(r.data(), c.data());
  pb.JacobianValues(w.data(), v.data());
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(pb.num_constraints(), pb.num_variables());
  for (int k = 0; k < pb.nnz_jacobian(); ++k) J(r[k], c[k]) += v[k];
  return J;
}

Eigen::MatrixXd DenseHessian(CondensedProblem& pb, const Eigen::VectorXd& w, double sigma,
                             const Eigen::VectorXd& lambda) {
  std::vector<int> r(pb.nnz_hessian()), c(pb.nnz_hessian());
  std::vector<double> v(pb.nnz_hessian());
  pb.HessianStructure(r.data(), c.data());
  pb.HessianValues(w.data(), sigma, lambda.data(), v.data());
  const int n = pb.num_variables();
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
  for (int k = 0; k < pb.nnz_hessian(); ++k) {
    EXPECT_GE(r[k], c[k]);  // lower triangle
    H(r[k], c[k]) += v[k];
    if (r[k] != c[k]) H(c[k], r[k]) += v[k];
  }
  return H;
}

// ∇_w (σ J + λᵀ g)
Eigen::VectorXd LagrangianGradient(CondensedProblem& pb, const Eigen::VectorXd& w, double sigma,
                                   const Eigen::VectorXd& lambda) {
  Eigen::VectorXd grad(pb.num_variables());
  pb.Gradient(w.data(), grad.data());
  return sigma * grad + DenseJacobian(pb, w).transpose() * lambda;
}

// The cost equals (3.19) evaluated on a plain rollout of (3.16) with held inputs.
TEST(NmpcProblem, ObjectiveMatchesPlainRollout) {
  std::mt19937 rng(1);
  for (const NmpcParams& p : Configurations()) {
    CondensedProblem pb(p);
    for (int trial = 0; trial < 10; ++trial) {
      const State x0 = RandomState(rng);
      const Eigen::VectorXd w = RandomW(pb.num_variables(), rng);
      pb.SetInitialState(x0);
      double J = 0.0;
      State x = x0;
      for (int j = 0; j < p.Np; ++j) {
        const Input u = w.segment<kNu>(kNu * std::min(j / p.move_block_stages, p.Nc - 1));
        x = DiscreteStep(x, u, p.T_pred_s, p.z_star_m);
        J += (x - p.x_ref).dot(p.q_diag.cwiseProduct(x - p.x_ref));
        EXPECT_LT((pb.PredictedStates(w.data()).col(j + 1) - x).norm(), 1e-12);
      }
      for (int i = 0; i < p.Nc; ++i) {
        const Input u = w.segment<kNu>(kNu * i);
        J += u.dot(p.r_diag.cwiseProduct(u));
      }
      for (int j = 0; j < pb.num_visibility_rows(); ++j) {
        const double sj = w[pb.first_slack() + j];
        const bool terminal = p.visibility.terminal_level_view && j == pb.num_visibility_rows() - 1;
        J += (terminal ? p.visibility.terminal_penalty_scale : 1.0) *
             (p.visibility.penalty_per_px() * sj + p.visibility.penalty_sq_per_px2() * sj * sj);
      }
      EXPECT_NEAR(pb.Objective(w.data()), J, 1e-10 * (1.0 + J));
    }
  }
}

// The offset-free prediction: each step adds T d̂ to the velocity of the plain rollout.
TEST(NmpcProblem, DisturbanceAddsToThePredictedAcceleration) {
  std::mt19937 rng(3);
  for (const NmpcParams& p : Configurations()) {
    CondensedProblem pb(p);
    const State x0 = RandomState(rng);
    const Eigen::VectorXd w = RandomW(pb.num_variables(), rng);
    const Eigen::Vector3d d(0.3, -0.2, 0.5);
    pb.SetInitialState(x0);
    pb.SetDisturbance(d);
    State x = x0;
    for (int j = 0; j < p.Np; ++j) {
      const Input u = w.segment<kNu>(kNu * pb.InputIndexOfStage(j));
      x = DiscreteStep(x, u, p.T_pred_s, p.z_star_m);
      x.tail<3>() += p.T_pred_s * d;
      EXPECT_LT((pb.PredictedStates(w.data()).col(j + 1) - x).norm(), 1e-12) << j;
    }
    pb.SetDisturbance(Eigen::Vector3d::Zero());  // back to (3.16)
    EXPECT_LT((pb.PredictedStates(w.data()).col(1) -
               DiscreteStep(x0, w.segment<kNu>(0), p.T_pred_s, p.z_star_m))
                  .norm(),
              1e-12);
  }
}

// Gradient, Jacobian and Hessian of the Lagrangian vs central differences, h = 1e-5, relative
// tolerance 1e-6 (the functions are polynomials: truncation error O(h²)).
TEST(NmpcProblem, DerivativesMatchFiniteDifferences) {
  std::mt19937 rng(2);
  std::normal_distribution<double> N01(0.0, 1.0);
  const double h = 1e-5, tol = 1e-6;
  int config = 0;
  for (const NmpcParams& p : Configurations()) {
    CondensedProblem pb(p);
    const int n = pb.num_variables(), m = pb.num_constraints();
    for (int trial = 0; trial < 8; ++trial) {
      const std::string tag =
          "config " + std::to_string(config) + " trial " + std::to_string(trial) + " ";
      pb.SetInitialState(RandomState(rng));
      pb.SetMeasuredTilt(0.2 * N01(rng), 0.2 * N01(rng));
      // Odd trials with a disturbance in the prediction (a constant: no new derivative terms)
      pb.SetDisturbance(trial % 2 ? Eigen::Vector3d(N01(rng), N01(rng), N01(rng)).eval()
                                  : Eigen::Vector3d::Zero().eval());
      const Eigen::VectorXd w = RandomW(n, rng);
      Eigen::VectorXd lambda(m);
      for (int i = 0; i < m; ++i) lambda[i] = N01(rng);
      const double sigma = 0.5 + std::abs(N01(rng));

      Eigen::VectorXd grad(n);
      pb.Gradient(w.data(), grad.data());
      const Eigen::MatrixXd J = DenseJacobian(pb, w);
      const Eigen::MatrixXd H = DenseHessian(pb, w, sigma, lambda);
      Eigen::VectorXd grad_fd(n), g_plus(m), g_minus(m);
      Eigen::MatrixXd J_fd(m, n), H_fd(n, n);
      for (int i = 0; i < n; ++i) {
        Eigen::VectorXd wp = w, wm = w;
        wp[i] += h;
        wm[i] -= h;
        grad_fd[i] = (pb.Objective(wp.data()) - pb.Objective(wm.data())) / (2 * h);
        pb.Constraints(wp.data(), g_plus.data());
        pb.Constraints(wm.data(), g_minus.data());
        J_fd.col(i) = (g_plus - g_minus) / (2 * h);
        H_fd.col(i) = (LagrangianGradient(pb, wp, sigma, lambda) -
                       LagrangianGradient(pb, wm, sigma, lambda)) /
                      (2 * h);
      }
      ExpectClose(grad, grad_fd, tol, tag + "grad");
      ExpectClose(J, J_fd, tol, tag + "jac");
      ExpectClose(H, H_fd, tol, tag + "hess");
    }
    ++config;
  }
}

// Every Jacobian entry outside the declared sparsity is zero (checked densely by FD).
TEST(NmpcProblem, JacobianSparsityCoversAllNonZeros) {
  std::mt19937 rng(4);
  for (const NmpcParams& p : Configurations()) {
    CondensedProblem pb(p);
    const int n = pb.num_variables(), m = pb.num_constraints();
    std::vector<int> r(pb.nnz_jacobian()), c(pb.nnz_jacobian());
    pb.JacobianStructure(r.data(), c.data());
    Eigen::MatrixXi declared = Eigen::MatrixXi::Zero(m, n);
    for (int k = 0; k < pb.nnz_jacobian(); ++k) declared(r[k], c[k]) = 1;
    EXPECT_EQ(declared.sum(), pb.nnz_jacobian());  // no duplicates
    pb.SetInitialState(RandomState(rng));
    const Eigen::VectorXd w = RandomW(n, rng);
    Eigen::VectorXd gp(m), gm(m);
    for (int i = 0; i < n; ++i) {
      Eigen::VectorXd wp = w, wm = w;
      wp[i] += 1e-4;
      wm[i] -= 1e-4;
      pb.Constraints(wp.data(), gp.data());
      pb.Constraints(wm.data(), gm.data());
      for (int row = 0; row < m; ++row) {
        if (!declared(row, i)) {
          EXPECT_EQ(gp[row] - gm[row], 0.0) << row << "," << i;
        }
      }
    }
  }
}

}  // namespace
}  // namespace ibvs::nmpc
