// Nonlinear MPC of the IBVS outer loop (thesis §3.4, (3.18)–(3.26)), solved by Ipopt on the
// condensed formulation of nmpc_problem.hpp with exact first and second derivatives.
//
// Inputs:  x_k = (s1..s4, v̂1..v̂3) — image moments and the velocity estimate in V (3.21).
// Outputs: ū_0 = (ψ̇_d, f1d, f2d, f3d) (3.3), to be turned into T_d, φ_d, θ_d by (3.23), and
//          the whole plan ū_0..ū_{Nc−1}.
//
// Warm start: each solve starts from the previous plan shifted by params.warm_start_shift
// steps (the last input repeated) together with the shifted Ipopt multipliers; the first solve
// (or after Reset) starts from hover, u = 0 (T = m g, level).
// Failure (any Ipopt status other than Solve_Succeeded / Solved_To_Acceptable_Level, an
// exception inside Ipopt, or a non-finite x_k): success = false, used_fallback = true and
//   u0 = the last successful plan shifted by one more step per failed solve (its last input
//        repeated once exhausted), projected onto the current input constraints
//        (nmpc::ProjectToInputLimits); or u = 0 (hover) when no solve has succeeded since
//        construction / Reset.
// Solve never throws; the constructor throws std::invalid_argument on invalid parameters.
//
// Per-solve cost. A warm solve is about one Ipopt iteration, so its time is Ipopt's fixed cost:
// each ReOptimizeTNLP re-initialises every algorithm object from the options and rebuilds the
// NLP's structures. nmpc_solver.cpp cuts it without changing any result (bit-identical plans):
//   - Ipopt::CpuTime / Ipopt::SysTime are replaced for the whole process (its always-on task
//     timers made ≈ 150 getrusage syscalls per solve): CpuTime reads the steady clock and
//     SysTime is 0, so Ipopt's timing statistics, and a max_cpu_time given through
//     ipopt_overrides, count wall time;
//   - the options list memoises its answers (≈ 200 look-ups per solve);
//   - Ipopt keeps its structures between solves (warm_start_same_structure) when that is exact
//     (NmpcParams::reuse_ipopt_structure; not when its gradient-based scaling is active).
// Np = 10, Nc = 1: median warm solve 0.44 → 0.10 ms in bench_nmpc, 0.66 → 0.27 ms in the
// rendered 700×700 closed loop; what remains is Ipopt's own initialisation and iteration work
// (about 15 % of it malloc/free).
#pragma once

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "common/signals.hpp"
#include "control/nmpc/nmpc_model.hpp"
#include "control/nmpc/nmpc_params.hpp"

namespace ibvs {

/// Outcome of NmpcSolver::Solve.
enum class NmpcStatus {
  kSolved = 0,            ///< Ipopt Solve_Succeeded
  kSolvedAcceptable = 1,  ///< Ipopt Solved_To_Acceptable_Level
  kMaxIterations = 2,     ///< Ipopt Maximum_Iterations_Exceeded → fallback
  kTimeLimit = 3,         ///< a set params.max_solve_time_s exceeded → fallback
  kInfeasible = 4,        ///< Ipopt Infeasible_Problem_Detected → fallback
  kOtherFailure = 5,      ///< any other Ipopt status or an exception → fallback
  kInvalidInput = 6,      ///< non-finite x_k (Ipopt not called) → fallback
};
const char* ToString(NmpcStatus s);

struct NmpcResult {
  bool success = false;  ///< Ipopt converged (kSolved or kSolvedAcceptable)
  NmpcStatus status = NmpcStatus::kOtherFailure;
  int ipopt_status = 0;                  ///< raw Ipopt::ApplicationReturnStatus
  int iterations = 0;                    ///< Ipopt iterations
  double solve_time_s = 0.0;             ///< wall time of Solve (steady_clock)
  double cost = 0.0;                     ///< J of (3.19) at the returned plan
  nmpc::Input u0 = nmpc::Input::Zero();  ///< command to apply: (ψ̇ rad/s, f1, f2, f3 m/s²)
  std::vector<nmpc::Input> plan;         ///< ū_0..ū_{Nc−1} (the fallback plan on failure)
  std::vector<nmpc::State> predicted;    ///< x̄_0..x̄_Np for the returned plan
  bool used_fallback = false;
};

/// u = (ψ̇, f1, f2, f3) as the pipeline's OuterCommand.
OuterCommand ToOuterCommand(const nmpc::Input& u);

class NmpcSolver {
 public:
  explicit NmpcSolver(const NmpcParams& params);
  ~NmpcSolver();
  NmpcSolver(const NmpcSolver&) = delete;
  NmpcSolver& operator=(const NmpcSolver&) = delete;

  /// Solves (3.18)–(3.26) from x_k. Never throws.
  NmpcResult Solve(const nmpc::State& x0);
  /// Same, writing into *out (reuses its vectors: no allocation after the first call).
  void Solve(const nmpc::State& x0, NmpcResult* out);

  /// New φmax, θmax of (3.25) for the following solves (adjustment law (3.27)); values outside
  /// (0, π/2) are clamped into [1e-3, π/2 − 1e-3].
  void SetRollPitchLimits(double roll_max_rad, double pitch_max_rad);
  /// Visibility margin of the following solves, px, clamped into [0, visibility.margin_px]
  /// (CondensedProblem::SetVisibilityMargin); no effect without the visibility rows.
  void SetVisibilityMargin(double margin_px);
  /// Measured roll and pitch (rad) for the visibility rows' tilt extrapolation
  /// (CondensedProblem::SetMeasuredTilt); no effect without visibility.tilt_overshoot. A
  /// non-finite value (an IMU fault) is not taken: the last finite attitude stays.
  void SetMeasuredTilt(double roll_rad, double pitch_rad);
  /// The disturbance d̂ (m/s², V) of the following solves' predictions
  /// (CondensedProblem::SetDisturbance); a non-finite value is not taken.
  void SetDisturbance(const Eigen::Vector3d& d_V);
  /// Forget the warm start and the fallback plan.
  void Reset();

  const NmpcParams& params() const;
  nmpc::InputLimits input_limits() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ibvs
