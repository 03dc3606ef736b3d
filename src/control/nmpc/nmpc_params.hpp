// Parameters of the nonlinear MPC (3.18)–(3.26). Immutable once a solver is built, except the
// roll/pitch limits, which the adjustment law (3.27)–(3.29) changes through
// NmpcSolver::SetRollPitchLimits.
#pragma once

#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "control/nmpc/nmpc_model.hpp"
#include "control/nmpc/visibility.hpp"

namespace ibvs {

/// Extra Ipopt options applied after the solver's own (tuning, derivative checker, output).
struct IpoptOverrides {
  std::vector<std::pair<std::string, std::string>> string_options;
  std::vector<std::pair<std::string, double>> numeric_options;
  std::vector<std::pair<std::string, int>> integer_options;
};

struct NmpcParams {
  static constexpr double kInf = std::numeric_limits<double>::infinity();

  // ---- Horizon (3.16), (3.19) ----
  int Np = 10;  ///< prediction steps N_p
  int Nc = 1;   ///< control horizon N_c, 1 ≤ N_c ≤ N_p; ū_j = ū_{Nc−1} for j ≥ N_c
  /// Move blocking: stages per control input b ≥ 1 — input i acts on stages i·b … i·b + b − 1
  /// and the last one on every stage after (c(j) = min(⌊j/b⌋, Nc − 1)). b = 1 is (3.19); b > 1
  /// lets Nc inputs span a long horizon. Needs (Nc − 1)·b < Np and warm_start_shift = 0.
  int move_block_stages = 1;
  double T_pred_s = 0.03;  ///< prediction step of (3.16), s (§4.4.1 uses 1 s)

  // ---- Model (3.3) and (3.23) ----
  double z_star_m = 1.0;  ///< Z*, desired height, m
  double mass_kg = 1.2;   ///< m
  double g = 9.8;         ///< gravitational acceleration, m/s²

  // ---- Cost (3.19): Σ_{j=1..Np} ‖x̄_j − x_ref‖²_Q + Σ_{j=0..Nc−1} ‖ū_j‖²_R ----
  nmpc::State q_diag = (nmpc::State() << 10, 10, 10, 1, 1, 1, 1).finished();  ///< diag Q
  nmpc::State x_ref = (nmpc::State() << 0, 0, 1, 0, 0, 0, 0).finished();      ///< x_ref
  nmpc::Input r_diag = nmpc::Input::Zero();                                   ///< diag R

  // ---- Input constraints (3.25)–(3.26) ----
  bool tilt_constraints = true;           ///< enforce (3.25) through the smooth form
  double roll_max_rad = 0.1;              ///< φmax, in (0, π/2)
  double pitch_max_rad = 0.1;             ///< θmax, in (0, π/2)
  double yaw_rate_max_radps = 0.4;        ///< ψ̇max (a variable bound)
  bool thrust_constraints = true;         ///< enforce Tmin ≤ T ≤ Tmax of (3.26)
  double thrust_min_N = 0.5 * 1.2 * 9.8;  ///< Tmin, N (0.5 m g for the default mass), > 0
  double thrust_max_N = 1.5 * 1.2 * 9.8;  ///< Tmax, N (1.5 m g for the default mass)

  // ---- Optional boxes (§4.4.1); ±inf = unbounded ----
  /// State box on the predicted x̄_1..x̄_Np (x̄_0 = x_k is data and is not constrained).
  nmpc::State x_min = nmpc::State::Constant(-kInf);
  nmpc::State x_max = nmpc::State::Constant(kInf);
  /// Input box on every ū_j, intersected with |ψ̇| ≤ ψ̇max.
  nmpc::Input u_min = nmpc::Input::Constant(-kInf);
  nmpc::Input u_max = nmpc::Input::Constant(kInf);

  // ---- Visibility rows (perception-aware NMPC; nmpc_problem.hpp, control/nmpc/visibility.hpp) --
  /// Soft constraints that keep the predicted real-image position of every target point inside
  /// the image by `margin` at every stage j = 0..Np (the points of x̄_j seen through the tilt
  /// that ū_{c(j)} commands, (3.23)), one row per stage on the soft minimum of their distances
  /// to the border. One slack σ_j ≥ 0 per stage relaxes it; the cost adds penalty σ_j +
  /// penalty_sq σ_j² (an exact penalty: σ = 0 whenever the rows can be met and `penalty`
  /// exceeds their multipliers).
  ///
  /// Image lengths are in normalised image units (common/camera_model.hpp): pixels divided by
  /// the focal length in pixels, fx = λ / pixel width, so that a value means the same at any
  /// resolution with the same field of view. The *_px() accessors give the pixel values the
  /// rows are evaluated in (fx of `geometry`).
  struct Visibility {
    bool enabled = false;
    double margin = 0.04;  ///< distance kept from the image border, normalised (≥ 0)
    /// h of the soft minimum over the 16 point–border distances, normalised (> 0): the row is
    /// conservative by at most h log 16 (visibility.hpp, SoftMinBorderDistance)
    double softness = 0.02;
    /// Keep the points no closer to the border than they are now when that is less than
    /// margin: each solve uses min(margin, the measured points' distance to the border)
    /// (NmpcOuterLoop). Off: a start inside the margin is pushed out of it at any cost — by
    /// tilting away from the target, which accelerates the vehicle away from it.
    bool relax_to_measured = true;
    /// Add the terminal level-view row (nmpc_problem.hpp): at x̄_Np the points seen by a level
    /// camera keep the same margin, with its own slack and the same penalties.
    bool terminal_level_view = false;
    /// Its margin, normalised (≥ 0; < 0: `margin`). Not relaxed to the measured points: it is
    /// where the plan must end, not where the points are now.
    double terminal_margin = -1.0;
    double penalty = 500.0;      ///< ρ1, cost per normalised unit of a stage's slack (> 0)
    double penalty_sq = 2500.0;  ///< ρ2, cost per squared normalised unit of it (≥ 0)
    /// Factor on ρ1 and ρ2 for the terminal row's slack (> 0): the stage rows and the terminal
    /// row can weigh differently.
    double terminal_penalty_scale = 1.0;
    /// The inner loop's overshoot (TiltExtrapolation, visibility.hpp): the stage rows at times
    /// j T_pred ≤ tilt_overshoot_s see the points through the commanded tilt extrapolated
    /// beyond the measured attitude by this fraction of the step between them (≥ 0; 0: the
    /// commanded tilt, as (3.23)). The measured roll and pitch come with each solve
    /// (NmpcSolver::SetMeasuredTilt); the attitude loop's step response peaks above its
    /// command, and a view kept only at the command is lost at the peak.
    double tilt_overshoot = 0.0;
    double tilt_overshoot_s = 0.0;  ///< s (≥ 0)
    int width_px = 0;               ///< real image columns (set from the camera)
    int height_px = 0;              ///< real image rows
    /// Camera and target (set from the scenario); its z_star_m and g are replaced by the
    /// model's above.
    nmpc::VisibilityGeometry geometry;

    // The values above in the pixels the rows are evaluated in (x fx, / fx, / fx²).
    double margin_px() const { return margin * geometry.fx_px; }
    double softness_px() const { return softness * geometry.fx_px; }
    /// The level-view row's margin, px (`margin` when terminal_margin < 0).
    double terminal_margin_px() const {
      return (terminal_margin >= 0.0 ? terminal_margin : margin) * geometry.fx_px;
    }
    double penalty_per_px() const { return penalty / geometry.fx_px; }
    double penalty_sq_per_px2() const { return penalty_sq / (geometry.fx_px * geometry.fx_px); }
  };
  Visibility visibility;

  // ---- Offset-free prediction (not in the thesis; control/disturbance_estimator.hpp) ----
  /// A constant acceleration d̂ (m/s², V frame) added to v̇ over the horizon, v̇ = f + d̂ (+ the
  /// ψ̇ terms), estimated at every step by the outer loop from the accelerometer: the drag of a
  /// mean wind, a thrust or mass error. Off (the thesis), such a force leaves the loop at rest
  /// off the goal.
  struct Disturbance {
    bool enabled = false;
    double time_constant_s = 1.0;  ///< the estimate's low-pass time constant τ, s (> 0)
    double max_mps2 = 2.0;         ///< bound on ‖d̂‖, m/s² (> 0)
  };
  Disturbance disturbance;

  // ---- Warm start ----
  /// Steps by which the previous plan (and its multipliers) is shifted to initialise the next
  /// solve: 1 when the controller period equals T_pred_s, 0 when it is much shorter (§4.4.1).
  int warm_start_shift = 1;

  // ---- Ipopt ----
  /// Linear solver for Ipopt's KKT systems: kDense = the project's dense solver behind the
  /// MA27 interface (dense_kkt_solver.hpp; fast for these small systems), kMumps = MUMPS.
  enum class LinearSolver { kDense, kMumps };
  LinearSolver linear_solver = LinearSolver::kDense;
  /// Ipopt max_iter: the default bound on a solve's work. It is what makes results independent
  /// of the machine's speed and load (a warm-started solve takes 1–2 iterations).
  int max_iter = 100;
  /// Optional wall-clock budget of one solve, s; 0 (default) = none. A positive budget is
  /// checked after each Ipopt iteration (Ipopt's own max_cpu_time is not used: in 3.11 it
  /// accumulates over ReOptimizeTNLP calls); it makes the result depend on the machine's speed,
  /// so only scenarios that ask for real-time behaviour set it.
  double max_solve_time_s = 0.0;
  /// Ipopt tol (scaled KKT error). 1e-5: with 1e-6 almost every warm-started solve of the
  /// rendered thesis loop took a second iteration (636 of 666) that moved u by ≤ 6e-5 N; with
  /// 1e-5, 628 of 666 solves take one (median solve 0.67 → 0.52 ms in the 700×700 loop).
  double tol = 1e-5;
  double acceptable_tol = 1e-4;   ///< Ipopt acceptable_tol
  double constr_viol_tol = 1e-8;  ///< Ipopt constr_viol_tol (and acceptable_constr_viol_tol)
  int print_level = 0;            ///< Ipopt print_level
  /// Let Ipopt keep its structures between solves (warm_start_same_structure) when that
  /// leaves the result unchanged: the dense linear solver, no ipopt_overrides, no fixed
  /// variables, and gradient-based scaling inactive (see nmpc_solver.hpp). false = rebuild
  /// them at every solve (same results, ≈ 18 % slower).
  bool reuse_ipopt_structure = true;
  IpoptOverrides ipopt_overrides;

  /// §3.8.2 simulation study: Np = 10, Nc = 1, Ts = 0.03 s, Q = diag(10,10,10,1,1,1,1),
  /// R = 0, φmax = θmax = 0.1 rad, ψ̇max = 0.4 rad/s, T ∈ [0.5, 1.5] m g, m = 1.2 kg, Z* = 1 m.
  static NmpcParams ThesisSimulation();
  /// §4.4.1 experiment: T_pred = 1 s, Np = Nc = 4, Q = diag(200,200,200,2,10,10,10), R = I,
  /// m = 0.5 kg, Z* = 1.35 m; (3.25)–(3.26) replaced by the boxes |s1|,|s2| ≤ 2, |s3| ≤ 5,
  /// |s4| ≤ 3.14, |v| ≤ 0.5 m/s, |ψ̇| ≤ 0.06 rad/s, |f_i| ≤ 2 m/s²; controller period 0.1 s
  /// (hence warm_start_shift = 0).
  static NmpcParams ThesisExperiment();

  /// The input constraint set (3.25)–(3.26) these parameters describe.
  nmpc::InputLimits input_limits() const;
};

}  // namespace ibvs
