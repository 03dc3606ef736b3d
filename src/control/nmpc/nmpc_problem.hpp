// Condensed (single-shooting) NLP of the NMPC (3.18)–(3.26), independent of Ipopt.
//
// Decision variables w = (ū_0, …, ū_{Nc−1}, [σ_0, …, σ_Np]) ∈ R^{4 Nc [+ Np + 1]}; the stage-j
// input is ū_{c(j)} with c(j) = min(⌊j/b⌋, Nc − 1) (b = move_block_stages, 1 in the thesis:
// inputs held after the control horizon). States
// are propagated with (3.16) from x̄_0 = x_k (3.20)–(3.21) [+ T d̂ on v̄ with the offset-free
// prediction, SetDisturbance]. The slacks σ_j (px) exist only with
// the visibility rows.
//
//   J(w) = Σ_{j=1..Np} (x̄_j − x_ref)ᵀ Q (x̄_j − x_ref) + Σ_{i=0..Nc−1} ū_iᵀ R ū_i     (3.19)
//          [+ Σ_{j=0..Np} (ρ1 σ_j + ρ2 σ_j²)]
//
// Variable bounds: |ψ̇_i| ≤ ψ̇max (3.26) ∩ the optional input box; σ_j ≥ 0.
// Constraint rows, in this order:
//   for each input i < Nc:  [roll, pitch_pos, pitch_neg] if tilt constraints (3.25),
//                           [thrust_sq] if thrust constraints (3.26) — see nmpc_model.hpp
//   for each j = 1..Np and each state component a with a finite box bound: x̄_{j,a};
//   visibility (optional), one row per stage j = 0..Np: the soft minimum KS_j (px) of the
//   distances of the four points predicted from (x̄_j, ū_{c(j)}) to the image border
//   (visibility.hpp, SoftMinBorderDistance: a smooth lower bound within h log 16 of the true
//   minimum), scaled by 1/fx (rows of order 1, not in px, for Ipopt's scaling test):
//       (KS_j + σ_j)/fx ≥ m/fx      (m = margin, px).
//     Stage 0 constrains the tilt ū_0 commands at the current features; x̄_0 is data. One row
//     instead of the 16 point–border pairs keeps Ipopt's KKT system at n + m ≈ 2 (Np + 1) + 8.
//   terminal level view (optional, visibility.terminal_level_view), last, with its own slack:
//   the same row at x̄_Np seen LEVEL (f = 0, hover thrust): the plan must end where hovering
//   keeps the target in view. A terminal set in the sense of MPC stability: without it a
//   plan may keep the points inside the horizon by tilting towards the target, which
//   accelerates the vehicle away from it (the camera looks opposite to the acceleration), and
//   the next plan must tilt further — a flyaway.
//
// Derivatives (exact):
//   gradient by the adjoint  p_Np = ∇ℓ_Np,  p_j = ∇ℓ_j + A_jᵀ p_{j+1},
//                            ∂J/∂ū_i = Σ_{j: c(j)=i} B_jᵀ p_{j+1} + 2 R ū_i,
//     with ℓ_j(x) = (x − x_ref)ᵀQ(x − x_ref), A_j = ∂F_d/∂x, B_j = ∂F_d/∂u at stage j;
//   Jacobian of the state rows by forward sensitivities S_{j+1} = A_j S_j + B_j E_{c(j)},
//     S_0 = 0 (S_j = ∂x̄_j/∂w, E_i selects ū_i);
//   Hessian of the Lagrangian σ J + Σ λ_r c_r (the condensed, reduced Hessian):
//     Σ_j S_jᵀ (2σQ) S_j + Σ_j (S_jᵀ M_j E_{c(j)} + transpose) + 2σR + input-constraint terms,
//     where the adjoint is run on σ ℓ_j + μ_jᵀ x (μ_j = multipliers of the state rows) and
//     M_j = Σ_a p_{j+1,a} ∂²F_{d,a}/∂x∂u has a single non-zero column (ψ̇):
//     M_j[:, ψ̇] = T (−p_{s2}, p_{s1}, 0, 0, −p_{v2}, p_{v1}, 0) — the model is bilinear.
//   Visibility row of stage j, with z = (s1..s4 of x̄_j, f of ū_{c(j)}) and
//   Z_j = ∂z/∂w = [S_j rows s1..s4; E_{c(j)} rows f]: Jacobian ∇_z KS_jᵀ Z_j / fx (1/fx for
//   σ_j); Hessian λ_j/fx · Z_jᵀ ∇²_z KS_j Z_j, and λ_j/fx · ∇_s KS_j joins μ_j in the adjoint
//   (the dynamics' curvature then follows from M_j as for the state rows).
//   The Hessian is stored as a dense lower triangle (n (n + 1)/2 entries).
#pragma once

#include <Eigen/Core>
#include <array>
#include <vector>

#include "control/nmpc/nmpc_params.hpp"
#include "control/nmpc/visibility.hpp"

namespace ibvs::nmpc {

class CondensedProblem {
 public:
  /// Large number used for infinite bounds (Ipopt's default nlp_*_bound_inf is ±1e19).
  static constexpr double kBoundInf = 2e19;
  /// Constraint rows per input.
  enum InputRow { kRowRoll = 0, kRowPitchPos = 1, kRowPitchNeg = 2 };

  explicit CondensedProblem(const NmpcParams& params);

  int num_variables() const { return n_; }
  int num_constraints() const { return m_; }
  int nnz_jacobian() const { return static_cast<int>(jac_rows_.size()); }
  int nnz_hessian() const { return n_ * (n_ + 1) / 2; }
  int rows_per_input() const { return rows_per_input_; }
  int num_state_rows_per_stage() const { return static_cast<int>(bounded_states_.size()); }
  /// Stages with a visibility row (Np + 1, or 0 without them; one row each), all visibility
  /// rows (the stages' [+ the terminal level-view row, last]) and the first of those rows;
  /// slacks σ_0..σ_{rows−1} are the variables from first_slack() on, in row order.
  int num_visibility_stages() const { return vis_stages_; }
  int num_visibility_rows() const { return vis_rows_; }
  int first_visibility_row() const { return first_vis_row_; }
  int first_slack() const { return kNu * params_.Nc; }
  const NmpcParams& params() const { return params_; }

  void SetInitialState(const State& x0) {
    x0_ = x0;
    valid_ = false;
  }
  const State& initial_state() const { return x0_; }
  /// New φmax, θmax for (3.25); both in (0, π/2).
  void SetRollPitchLimits(double roll_max_rad, double pitch_max_rad);
  /// The margin m_eff (px) the visibility rows keep from the next evaluation on (initially
  /// visibility.margin_px()). Like SetRollPitchLimits it changes row values, not bounds: the
  /// rows are (KS_j + σ_j + margin_px − m_eff)/fx ≥ margin_px/fx.
  void SetVisibilityMargin(double margin_px) {
    vis_margin_shift_px_ = params_.visibility.margin_px() - margin_px;
  }

  /// The measured roll and pitch (rad) that the visibility rows' tilt extrapolation starts
  /// from (NmpcParams::Visibility::tilt_overshoot); changes row values from the next evaluation.
  void SetMeasuredTilt(double roll_rad, double pitch_rad) {
    tilt_.f_measured = TiltExtrapolation::ForceOfTilt(roll_rad, pitch_rad, params_.g);
    valid_ = false;
  }

  /// The constant acceleration d̂ (m/s², V) the rollout adds to v̇ (NmpcParams::disturbance):
  /// x̄_{j+1} = F_d(x̄_j, ū_{c(j)}) + T (0, 0, 0, 0, d̂). A constant: the derivatives are unchanged.
  void SetDisturbance(const Eigen::Vector3d& d_V) {
    d_V_ = d_V;
    valid_ = false;
  }

  void VariableBounds(double* w_lo, double* w_hi) const;
  void ConstraintBounds(double* g_lo, double* g_hi) const;

  double Objective(const double* w);
  void Gradient(const double* w, double* grad);
  void Constraints(const double* w, double* g);
  void JacobianStructure(int* rows, int* cols) const;
  void JacobianValues(const double* w, double* values);
  void HessianStructure(int* rows, int* cols) const;
  /// Lower triangle of ∇²(obj_factor J + Σ λ_r g_r), in HessianStructure order.
  void HessianValues(const double* w, double obj_factor, const double* lambda, double* values);

  /// Predicted states x̄_0..x̄_Np for w (column j = x̄_j).
  const Eigen::Matrix<double, kNx, Eigen::Dynamic>& PredictedStates(const double* w);
  /// Stage-j input index c(j) = min(⌊j/b⌋, Nc − 1), b = move_block_stages.
  int InputIndexOfStage(int j) const {
    const int i = j / params_.move_block_stages;
    return i < params_.Nc ? i : params_.Nc - 1;
  }

 private:
  void Rollout(const double* w);        // x̄_j
  void Sensitivities(const double* w);  // S_j (after Rollout)
  // Adjoint on Σ_j (σ ℓ_j + μ_jᵀ x̄_j + ν_jᵀ x̄_j); mu may be null (no state rows), nu is
  // vis_nu_ when given (the visibility rows' s-gradients weighted by their multipliers).
  void Adjoint(double sigma, const double* mu, bool with_nu = false);
  // Visibility row r: its stage, and whether it is the terminal level-view row.
  int VisStage(int r) const { return r < vis_stages_ ? r : params_.Np; }
  bool IsLevelViewRow(int r) const { return r >= vis_stages_; }
  /// Factor on the penalties of row r's slack: terminal_penalty_scale for the level view.
  double PenaltyScale(int r) const {
    return IsLevelViewRow(r) ? params_.visibility.terminal_penalty_scale : 1.0;
  }
  double RowMargin(int r) const {
    const NmpcParams::Visibility& v = params_.visibility;
    return IsLevelViewRow(r) ? v.terminal_margin_px() : v.margin_px();
  }
  // Soft-minimum border distance of visibility row r at the cached rollout into dist_ (order
  // of visibility.hpp).
  void StageDistance(int r, int order);
  // Z_r of the header: the first k columns of ∂z/∂w of row r (after Sensitivities).
  void StageZ(int r, int k);
  bool SameW(const double* w) const;

  NmpcParams params_;
  int n_ = 0, m_ = 0, rows_per_input_ = 0, first_state_row_ = 0;
  int vis_stages_ = 0, vis_rows_ = 0, first_vis_row_ = 0;  // Np + 1 [+ 1] with them, else 0
  double vis_margin_shift_px_ = 0.0;               // margin_px − m_eff (SetVisibilityMargin)
  TiltExtrapolation tilt_;                         // overshoot and measured tilt (SetMeasuredTilt)
  Eigen::Vector3d d_V_ = Eigen::Vector3d::Zero();  // SetDisturbance
  std::vector<int> bounded_states_;                // components a with a finite x_min or x_max
  std::vector<int> jac_rows_, jac_cols_;
  double sin_roll_ = 0.0, tan_pitch_ = 0.0;

  State x0_ = State::Zero();
  // Workspace (sized once)
  Eigen::VectorXd w_;  // w of the cached rollout
  bool valid_ = false, sens_valid_ = false;
  Eigen::Matrix<double, kNx, Eigen::Dynamic> xs_;              // x̄_0..x̄_Np
  Eigen::Matrix<double, kNx, Eigen::Dynamic> ps_;              // p_1..p_Np in columns 1..Np
  std::vector<Eigen::Matrix<double, kNx, Eigen::Dynamic>> S_;  // S_0..S_Np
  Eigen::MatrixXd H_;                                          // dense Hessian
  Eigen::Matrix<double, kNx, Eigen::Dynamic> tmp_;             // S-sized scratch
  Eigen::VectorXd col_;                                        // n-sized scratch
  std::array<PixelJet, kNumVisibilityRows> jets_;              // StageDistance: the points
  PixelJet dist_;                                              // ... and KS_j
  Eigen::Matrix<double, kNx, Eigen::Dynamic> vis_nu_;          // ν_j (columns 0..Np)
  Eigen::Matrix<double, kNz, Eigen::Dynamic> Z_;               // StageZ
  Eigen::Matrix<double, kNz, Eigen::Dynamic> ZH_;              // scratch, kNz × n
};

}  // namespace ibvs::nmpc
