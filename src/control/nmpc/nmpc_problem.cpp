// Condensed NLP of (3.18)–(3.26): objective, constraints and their exact derivatives.
#include "control/nmpc/nmpc_problem.hpp"

#include <cmath>
#include <cstring>
#include <stdexcept>

namespace ibvs::nmpc {
namespace {

double Finite(double v) {
  if (v >= CondensedProblem::kBoundInf) return CondensedProblem::kBoundInf;
  if (v <= -CondensedProblem::kBoundInf) return -CondensedProblem::kBoundInf;
  return v;
}

// out = A(r) in, A = ∂F_d/∂x of (3.17), rows of a 7×k block (in and out must not alias).
template <typename In, typename Out>
void ApplyStateJacobian(double r, double T, double inv_z, const In& in, Out& out) {
  out.row(kS1) = in.row(kS1) + T * (r * in.row(kS2) - inv_z * in.row(kV1));
  out.row(kS2) = in.row(kS2) + T * (-r * in.row(kS1) - inv_z * in.row(kV2));
  out.row(kS3) = in.row(kS3) - (T * inv_z) * in.row(kV3);
  out.row(kS4) = in.row(kS4);
  out.row(kV1) = in.row(kV1) + (T * r) * in.row(kV2);
  out.row(kV2) = in.row(kV2) - (T * r) * in.row(kV1);
  out.row(kV3) = in.row(kV3);
}

}  // namespace

CondensedProblem::CondensedProblem(const NmpcParams& params) : params_(params) {
  tilt_.overshoot = params.visibility.tilt_overshoot;
  const NmpcParams& p = params_;
  // Validate what the formulation relies on
  if (p.Np < 1 || p.Nc < 1 || p.Nc > p.Np) throw std::invalid_argument("NMPC: need 1 <= Nc <= Np");
  if (p.move_block_stages < 1 || (p.Nc - 1) * p.move_block_stages >= p.Np) {
    throw std::invalid_argument("NMPC: need move_block_stages >= 1 and (Nc - 1) * it < Np");
  }
  if (p.move_block_stages > 1 && p.warm_start_shift != 0) {
    throw std::invalid_argument("NMPC: move_block_stages > 1 needs warm_start_shift = 0");
  }
  if (!(p.T_pred_s > 0.0) || !(p.z_star_m > 0.0) || !(p.mass_kg > 0.0)) {
    throw std::invalid_argument("NMPC: T_pred_s, z_star_m and mass_kg must be > 0");
  }
  if (p.thrust_constraints && !(p.thrust_min_N > 0.0 && p.thrust_max_N >= p.thrust_min_N)) {
    throw std::invalid_argument("NMPC: need 0 < thrust_min_N <= thrust_max_N");
  }
  if (!(p.yaw_rate_max_radps >= 0.0)) throw std::invalid_argument("NMPC: yaw_rate_max_radps < 0");
  SetRollPitchLimits(p.roll_max_rad, p.pitch_max_rad);
  // The visibility geometry predicts with the model's own Z* and g
  params_.visibility.geometry.z_star_m = p.z_star_m;
  params_.visibility.geometry.g = p.g;
  const NmpcParams::Visibility& vis = p.visibility;
  if (vis.enabled) {
    const VisibilityGeometry& geo = vis.geometry;
    if (!(vis.margin >= 0.0) || !(vis.penalty > 0.0) || !(vis.penalty_sq >= 0.0) ||
        !(vis.tilt_overshoot >= 0.0) || !(vis.tilt_overshoot_s >= 0.0) ||
        !(vis.terminal_penalty_scale > 0.0) || !(vis.softness > 0.0) || vis.width_px < 1 ||
        vis.height_px < 1 || !(geo.fx_px > 0.0) || !(geo.fy_px > 0.0) ||
        !std::isfinite(geo.cx_px) || !std::isfinite(geo.cy_px)) {
      throw std::invalid_argument(
          "NMPC: visibility needs margin >= 0, softness > 0, penalty > 0, "
          "penalty_sq >= 0, terminal_penalty_scale > 0, tilt_overshoot(_s) >= 0, an image "
          "size and focal lengths > 0");
    }
    vis_stages_ = p.Np + 1;
    vis_rows_ = vis_stages_ + (vis.terminal_level_view ? 1 : 0);
  }

  // Sizes and row layout
  n_ = kNu * p.Nc + vis_rows_;
  rows_per_input_ = (p.tilt_constraints ? 3 : 0) + (p.thrust_constraints ? 1 : 0);
  first_state_row_ = p.Nc * rows_per_input_;
  for (int a = 0; a < kNx; ++a) {
    if (std::isfinite(p.x_min[a]) || std::isfinite(p.x_max[a])) bounded_states_.push_back(a);
  }
  const int nb = static_cast<int>(bounded_states_.size());
  first_vis_row_ = first_state_row_ + p.Np * nb;
  m_ = first_vis_row_ + vis_rows_;  // one visibility row per stage [+ the level view]

  // Jacobian sparsity: input rows touch (f1, f2, f3) of their input; the row of x̄_j touches
  // every input used before stage j.
  int row = 0;
  auto add = [this](int r, int c) {
    jac_rows_.push_back(r);
    jac_cols_.push_back(c);
  };
  for (int i = 0; i < p.Nc; ++i) {
    const int c0 = kNu * i;
    if (p.tilt_constraints) {
      for (int a : {kF1, kF2, kF3}) add(row + kRowRoll, c0 + a);
      for (int a : {kF1, kF3}) add(row + kRowPitchPos, c0 + a);
      for (int a : {kF1, kF3}) add(row + kRowPitchNeg, c0 + a);
      row += 3;
    }
    if (p.thrust_constraints) {
      for (int a : {kF1, kF2, kF3}) add(row, c0 + a);
      row += 1;
    }
  }
  for (int j = 1; j <= p.Np; ++j) {
    const int k = kNu * (InputIndexOfStage(j - 1) + 1);
    for (int b = 0; b < nb; ++b, ++row) {
      for (int c = 0; c < k; ++c) add(row, c);
    }
  }
  // The visibility row r (of stage j) touches every input up to ū_{c(j)} and σ_r.
  for (int r = 0; r < vis_rows_; ++r, ++row) {
    const int k = kNu * (InputIndexOfStage(VisStage(r)) + 1);
    for (int c = 0; c < k; ++c) add(row, c);
    add(row, first_slack() + r);
  }

  // Workspace
  w_ = Eigen::VectorXd::Constant(n_, std::numeric_limits<double>::quiet_NaN());
  xs_.resize(kNx, p.Np + 1);
  ps_.setZero(kNx, p.Np + 1);
  S_.assign(p.Np + 1, Eigen::Matrix<double, kNx, Eigen::Dynamic>::Zero(kNx, n_));
  H_.setZero(n_, n_);
  tmp_.setZero(kNx, n_);
  col_.setZero(n_);
  vis_nu_.setZero(kNx, p.Np + 1);
  Z_.setZero(kNz, n_);
  ZH_.setZero(kNz, n_);
}

void CondensedProblem::SetRollPitchLimits(double roll_max_rad, double pitch_max_rad) {
  const double half_pi = 0.5 * M_PI;
  if (!(roll_max_rad > 0.0 && roll_max_rad < half_pi && pitch_max_rad > 0.0 &&
        pitch_max_rad < half_pi)) {
    throw std::invalid_argument("NMPC: roll/pitch limits must lie in (0, pi/2)");
  }
  params_.roll_max_rad = roll_max_rad;
  params_.pitch_max_rad = pitch_max_rad;
  sin_roll_ = std::sin(roll_max_rad);
  tan_pitch_ = std::tan(pitch_max_rad);
}

void CondensedProblem::VariableBounds(double* w_lo, double* w_hi) const {
  const NmpcParams& p = params_;
  for (int i = 0; i < p.Nc; ++i) {
    for (int a = 0; a < kNu; ++a) {
      double lo = p.u_min[a], hi = p.u_max[a];
      if (a == kPsiRate) {
        lo = std::max(lo, -p.yaw_rate_max_radps);
        hi = std::min(hi, p.yaw_rate_max_radps);
      }
      w_lo[kNu * i + a] = Finite(lo);
      w_hi[kNu * i + a] = Finite(hi);
    }
  }
  for (int r = 0; r < vis_rows_; ++r) {
    w_lo[first_slack() + r] = 0.0;
    w_hi[first_slack() + r] = kBoundInf;
  }
}

void CondensedProblem::ConstraintBounds(double* g_lo, double* g_hi) const {
  const NmpcParams& p = params_;
  int row = 0;
  for (int i = 0; i < p.Nc; ++i) {
    if (p.tilt_constraints) {
      for (int r = 0; r < 3; ++r, ++row) {
        g_lo[row] = -kBoundInf;
        g_hi[row] = 0.0;
      }
    }
    if (p.thrust_constraints) {
      const double lo = p.thrust_min_N / p.mass_kg, hi = p.thrust_max_N / p.mass_kg;
      g_lo[row] = lo * lo;
      g_hi[row] = hi * hi;
      ++row;
    }
  }
  for (int j = 1; j <= p.Np; ++j) {
    for (int a : bounded_states_) {
      g_lo[row] = Finite(p.x_min[a]);
      g_hi[row] = Finite(p.x_max[a]);
      ++row;
    }
  }
  // Visibility: (KS_r + σ_r)/fx ≥ margin/fx
  for (int r = 0; r < vis_rows_; ++r) {
    g_lo[row] = RowMargin(r) / p.visibility.geometry.fx_px;
    g_hi[row++] = kBoundInf;
  }
}

bool CondensedProblem::SameW(const double* w) const {
  return std::memcmp(w, w_.data(), sizeof(double) * n_) == 0;
}

void CondensedProblem::Rollout(const double* w) {
  if (valid_ && SameW(w)) return;
  std::memcpy(w_.data(), w, sizeof(double) * n_);
  sens_valid_ = false;
  const double T = params_.T_pred_s, inv_z = 1.0 / params_.z_star_m;
  // (3.20)–(3.21): x̄_0 = x_k, x̄_{j+1} = F_d(x̄_j, ū_{c(j)})
  xs_.col(0) = x0_;
  for (int j = 0; j < params_.Np; ++j) {
    const double* u = w + kNu * InputIndexOfStage(j);
    const auto x = xs_.col(j);
    auto xn = xs_.col(j + 1);
    const double r = u[kPsiRate];
    xn[kS1] = x[kS1] + T * (-inv_z * x[kV1] + x[kS2] * r);
    xn[kS2] = x[kS2] + T * (-inv_z * x[kV2] - x[kS1] * r);
    xn[kS3] = x[kS3] - T * inv_z * x[kV3];
    xn[kS4] = x[kS4] - T * r;
    xn[kV1] = x[kV1] + T * (x[kV2] * r + u[kF1] + d_V_.x());
    xn[kV2] = x[kV2] + T * (-x[kV1] * r + u[kF2] + d_V_.y());
    xn[kV3] = x[kV3] + T * (u[kF3] + d_V_.z());
  }
  valid_ = true;
}

void CondensedProblem::Sensitivities(const double* w) {
  Rollout(w);
  if (sens_valid_) return;
  const double T = params_.T_pred_s, inv_z = 1.0 / params_.z_star_m;
  // S_{j+1} = A_j S_j + B_j E_{c(j)}, only the first 4 (c(j) + 1) columns can be non-zero
  S_[0].setZero();
  for (int j = 0; j < params_.Np; ++j) {
    const int c = InputIndexOfStage(j);
    const int k_prev = j == 0 ? 0 : kNu * (InputIndexOfStage(j - 1) + 1);
    const int k = kNu * (c + 1);
    const double r = w[kNu * c + kPsiRate];
    auto& Sn = S_[j + 1];
    if (k > k_prev) Sn.middleCols(k_prev, k - k_prev).setZero();
    if (k_prev > 0) {
      auto out = Sn.leftCols(k_prev);
      ApplyStateJacobian(r, T, inv_z, S_[j].leftCols(k_prev), out);
    }
    const auto x = xs_.col(j);
    const int cu = kNu * c;
    Sn(kS1, cu + kPsiRate) += T * x[kS2];
    Sn(kS2, cu + kPsiRate) -= T * x[kS1];
    Sn(kS4, cu + kPsiRate) -= T;
    Sn(kV1, cu + kPsiRate) += T * x[kV2];
    Sn(kV2, cu + kPsiRate) -= T * x[kV1];
    Sn(kV1, cu + kF1) += T;
    Sn(kV2, cu + kF2) += T;
    Sn(kV3, cu + kF3) += T;
  }
  sens_valid_ = true;
}

void CondensedProblem::StageDistance(int r, int order) {
  const NmpcParams::Visibility& vis = params_.visibility;
  const int j = VisStage(r);
  Input u = Eigen::Map<const Input>(w_.data() + kNu * InputIndexOfStage(j));
  if (IsLevelViewRow(r)) u.tail<3>().setZero();  // f = 0: level, at hover thrust
  const bool overshoot = !IsLevelViewRow(r) && vis.tilt_overshoot > 0.0 &&
                         j * params_.T_pred_s <= vis.tilt_overshoot_s + 1e-12;
  PredictImagePoints(xs_.col(j), u, vis.geometry, order, &jets_, nullptr,
                     overshoot ? &tilt_ : nullptr);
  dist_ = SoftMinBorderDistance(jets_, vis.width_px, vis.height_px, vis.softness_px(), order);
}

void CondensedProblem::StageZ(int r, int k) {
  const int j = VisStage(r);
  Z_.leftCols(k).setZero();
  for (int i = 0; i < kNzState; ++i) Z_.row(i).head(k) = S_[j].row(ZStateIndex(i)).head(k);
  if (IsLevelViewRow(r)) return;  // f is fixed at 0 there
  const int c0 = kNu * InputIndexOfStage(j);
  for (int i = kNzState; i < kNz; ++i) Z_(i, c0 + ZInputIndex(i)) = 1.0;
}

void CondensedProblem::Adjoint(double sigma, const double* mu, bool with_nu) {
  const NmpcParams& p = params_;
  const double T = p.T_pred_s, inv_z = 1.0 / p.z_star_m;
  const int nb = static_cast<int>(bounded_states_.size());
  // p_j = ∇(σ ℓ_j + μ_jᵀ x) + A_jᵀ p_{j+1}, p_{Np+1} = 0
  State next = State::Zero();
  for (int j = p.Np; j >= 1; --j) {
    State pj = (2.0 * sigma) * p.q_diag.cwiseProduct(xs_.col(j) - p.x_ref);
    if (mu != nullptr) {
      const double* mj = mu + (j - 1) * nb;
      for (int b = 0; b < nb; ++b) pj[bounded_states_[b]] += mj[b];
    }
    if (with_nu) pj += vis_nu_.col(j);
    if (j < p.Np) {
      const double r = w_[kNu * InputIndexOfStage(j) + kPsiRate];
      const State& q = next;
      pj[kS1] += q[kS1] - T * r * q[kS2];
      pj[kS2] += q[kS2] + T * r * q[kS1];
      pj[kS3] += q[kS3];
      pj[kS4] += q[kS4];
      pj[kV1] += q[kV1] - T * inv_z * q[kS1] - T * r * q[kV2];
      pj[kV2] += q[kV2] - T * inv_z * q[kS2] + T * r * q[kV1];
      pj[kV3] += q[kV3] - T * inv_z * q[kS3];
    }
    ps_.col(j) = pj;
    next = pj;
  }
}

double CondensedProblem::Objective(const double* w) {
  Rollout(w);
  const NmpcParams& p = params_;
  double J = 0.0;
  // (3.19): state stage costs j = 1..Np and input costs j = 0..Nc−1
  for (int j = 1; j <= p.Np; ++j) {
    const State e = xs_.col(j) - p.x_ref;
    J += e.dot(p.q_diag.cwiseProduct(e));
  }
  for (int i = 0; i < p.Nc; ++i) {
    const Eigen::Map<const Input> u(w + kNu * i);
    J += u.dot(p.r_diag.cwiseProduct(u));
  }
  for (int r = 0; r < vis_rows_; ++r) {
    const double sr = w[first_slack() + r], k = PenaltyScale(r);
    J += k * sr * (p.visibility.penalty_per_px() + p.visibility.penalty_sq_per_px2() * sr);
  }
  return J;
}

void CondensedProblem::Gradient(const double* w, double* grad) {
  Rollout(w);
  Adjoint(1.0, nullptr);
  const NmpcParams& p = params_;
  const double T = p.T_pred_s;
  // ∂J/∂ū_i = 2 R ū_i + Σ_{j: c(j) = i} B_jᵀ p_{j+1}
  for (int i = 0; i < p.Nc; ++i) {
    for (int a = 0; a < kNu; ++a) grad[kNu * i + a] = 2.0 * p.r_diag[a] * w[kNu * i + a];
  }
  for (int j = 0; j < p.Np; ++j) {
    const auto x = xs_.col(j);
    const auto q = ps_.col(j + 1);
    double* gi = grad + kNu * InputIndexOfStage(j);
    gi[kPsiRate] +=
        T * (x[kS2] * q[kS1] - x[kS1] * q[kS2] - q[kS4] + x[kV2] * q[kV1] - x[kV1] * q[kV2]);
    gi[kF1] += T * q[kV1];
    gi[kF2] += T * q[kV2];
    gi[kF3] += T * q[kV3];
  }
  for (int r = 0; r < vis_rows_; ++r) {
    const int v = first_slack() + r;
    grad[v] = PenaltyScale(r) *
              (p.visibility.penalty_per_px() + 2.0 * p.visibility.penalty_sq_per_px2() * w[v]);
  }
}

void CondensedProblem::Constraints(const double* w, double* g) {
  const NmpcParams& p = params_;
  const double s2 = sin_roll_ * sin_roll_, t = tan_pitch_;
  int row = 0;
  // Smooth (3.25)–(3.26) per input (nmpc_model.hpp)
  for (int i = 0; i < p.Nc; ++i) {
    const double* u = w + kNu * i;
    const double f1 = u[kF1], f2 = u[kF2], f3g = u[kF3] - p.g;
    const double n2 = f1 * f1 + f2 * f2 + f3g * f3g;
    if (p.tilt_constraints) {
      g[row++] = f2 * f2 - s2 * n2;
      g[row++] = f1 + t * f3g;
      g[row++] = -f1 + t * f3g;
    }
    if (p.thrust_constraints) g[row++] = n2;
  }
  // Optional state box rows x̄_{j,a}
  if (!bounded_states_.empty()) {
    Rollout(w);
    for (int j = 1; j <= p.Np; ++j) {
      for (int a : bounded_states_) g[row++] = xs_(a, j);
    }
  }
  // Visibility rows (KS_r + σ_r)/fx
  if (vis_rows_ > 0) Rollout(w);
  const double inv_f = 1.0 / p.visibility.geometry.fx_px;
  for (int r = 0; r < vis_rows_; ++r) {
    StageDistance(r, 0);
    const double shift = IsLevelViewRow(r) ? 0.0 : vis_margin_shift_px_;
    g[row++] = (dist_.value + w[first_slack() + r] + shift) * inv_f;
  }
}

void CondensedProblem::JacobianStructure(int* rows, int* cols) const {
  std::memcpy(rows, jac_rows_.data(), sizeof(int) * jac_rows_.size());
  std::memcpy(cols, jac_cols_.data(), sizeof(int) * jac_cols_.size());
}

void CondensedProblem::JacobianValues(const double* w, double* values) {
  const NmpcParams& p = params_;
  const double s2 = sin_roll_ * sin_roll_, t = tan_pitch_;
  int k = 0;
  // Input rows, in the JacobianStructure order (f1, f2, f3) / (f1, f3)
  for (int i = 0; i < p.Nc; ++i) {
    const double* u = w + kNu * i;
    const double f1 = u[kF1], f2 = u[kF2], f3g = u[kF3] - p.g;
    if (p.tilt_constraints) {
      values[k++] = -2.0 * s2 * f1;
      values[k++] = 2.0 * (1.0 - s2) * f2;
      values[k++] = -2.0 * s2 * f3g;
      values[k++] = 1.0;
      values[k++] = t;
      values[k++] = -1.0;
      values[k++] = t;
    }
    if (p.thrust_constraints) {
      values[k++] = 2.0 * f1;
      values[k++] = 2.0 * f2;
      values[k++] = 2.0 * f3g;
    }
  }
  // State rows: rows of S_j
  if (!bounded_states_.empty()) {
    Sensitivities(w);
    for (int j = 1; j <= p.Np; ++j) {
      const int kc = kNu * (InputIndexOfStage(j - 1) + 1);
      for (int a : bounded_states_) {
        for (int c = 0; c < kc; ++c) values[k++] = S_[j](a, c);
      }
    }
  }
  // Visibility rows: ∇_z KSᵀ Z_r / fx, and 1/fx for σ_r
  if (vis_rows_ > 0) Sensitivities(w);
  const double inv_f = 1.0 / p.visibility.geometry.fx_px;
  for (int r = 0; r < vis_rows_; ++r) {
    StageDistance(r, 1);
    const int kc = kNu * (InputIndexOfStage(VisStage(r)) + 1);
    StageZ(r, kc);
    col_.head(kc).noalias() = Z_.leftCols(kc).transpose() * (dist_.grad * inv_f);
    for (int c = 0; c < kc; ++c) values[k++] = col_[c];
    values[k++] = inv_f;
  }
}

void CondensedProblem::HessianStructure(int* rows, int* cols) const {
  int k = 0;
  for (int r = 0; r < n_; ++r) {
    for (int c = 0; c <= r; ++c, ++k) {
      rows[k] = r;
      cols[k] = c;
    }
  }
}

void CondensedProblem::HessianValues(const double* w, double obj_factor, const double* lambda,
                                     double* values) {
  const NmpcParams& p = params_;
  const double T = p.T_pred_s;
  Sensitivities(w);
  H_.setZero();
  // Visibility rows: λ_r/fx · Z_rᵀ ∇²KS_r Z_r now, their s-gradients through the adjoint
  // (ν_j sums those of the rows of stage j)
  const bool with_nu = lambda != nullptr && vis_rows_ > 0;
  if (with_nu) {
    vis_nu_.setZero();
    for (int r = 0; r < vis_rows_; ++r) {
      StageDistance(r, 2);
      const double lr = lambda[first_vis_row_ + r] / p.visibility.geometry.fx_px;
      const Eigen::Matrix<double, kNz, kNz> Hz = lr * dist_.hess;
      for (int i = 0; i < kNzState; ++i) vis_nu_(ZStateIndex(i), VisStage(r)) += lr * dist_.grad[i];
      const int kc = kNu * (InputIndexOfStage(VisStage(r)) + 1);
      StageZ(r, kc);
      ZH_.leftCols(kc).noalias() = Hz * Z_.leftCols(kc);
      H_.topLeftCorner(kc, kc).noalias() += Z_.leftCols(kc).transpose() * ZH_.leftCols(kc);
    }
  }
  Adjoint(obj_factor,
          lambda != nullptr && !bounded_states_.empty() ? lambda + first_state_row_ : nullptr,
          with_nu);
  // Gauss–Newton part: Σ_j S_jᵀ (2σQ) S_j
  for (int j = 1; j <= p.Np; ++j) {
    const int k = kNu * (InputIndexOfStage(j - 1) + 1);
    tmp_.leftCols(k).noalias() = (2.0 * obj_factor * p.q_diag).asDiagonal() * S_[j].leftCols(k);
    H_.topLeftCorner(k, k).noalias() += S_[j].leftCols(k).transpose() * tmp_.leftCols(k);
  }
  // Second-order dynamics part: S_jᵀ M_j E_{c(j)} + transpose, M_j has only the ψ̇ column
  for (int j = 1; j < p.Np; ++j) {
    const int k = kNu * (InputIndexOfStage(j - 1) + 1);
    const auto q = ps_.col(j + 1);
    State m = State::Zero();
    m[kS1] = -T * q[kS2];
    m[kS2] = T * q[kS1];
    m[kV1] = -T * q[kV2];
    m[kV2] = T * q[kV1];
    col_.head(k).noalias() = S_[j].leftCols(k).transpose() * m;
    const int cidx = kNu * InputIndexOfStage(j) + kPsiRate;
    H_.col(cidx).head(k) += col_.head(k);
    H_.row(cidx).head(k) += col_.head(k).transpose();
  }
  // Input weights 2σR and the input-constraint curvature (diagonal in f1, f2, f3)
  const double s2 = sin_roll_ * sin_roll_;
  int row = 0;
  for (int i = 0; i < p.Nc; ++i) {
    const int c0 = kNu * i;
    for (int a = 0; a < kNu; ++a) H_(c0 + a, c0 + a) += 2.0 * obj_factor * p.r_diag[a];
    if (lambda == nullptr) continue;
    double d13 = 0.0, d2 = 0.0;
    if (p.tilt_constraints) {
      const double l_roll = lambda[row + kRowRoll];
      d13 += -2.0 * s2 * l_roll;
      d2 += 2.0 * (1.0 - s2) * l_roll;
      row += 3;
    }
    if (p.thrust_constraints) {
      d13 += 2.0 * lambda[row];
      d2 += 2.0 * lambda[row];
      row += 1;
    }
    H_(c0 + kF1, c0 + kF1) += d13;
    H_(c0 + kF2, c0 + kF2) += d2;
    H_(c0 + kF3, c0 + kF3) += d13;
  }
  for (int r = 0; r < vis_rows_; ++r) {
    H_(first_slack() + r, first_slack() + r) +=
        2.0 * obj_factor * PenaltyScale(r) * p.visibility.penalty_sq_per_px2();
  }
  // Lower triangle, row-major
  int k = 0;
  for (int r = 0; r < n_; ++r) {
    for (int c = 0; c <= r; ++c) values[k++] = H_(r, c);
  }
}

const Eigen::Matrix<double, kNx, Eigen::Dynamic>& CondensedProblem::PredictedStates(
    const double* w) {
  Rollout(w);
  return xs_;
}

}  // namespace ibvs::nmpc
