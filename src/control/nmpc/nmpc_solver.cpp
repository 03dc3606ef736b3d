// Ipopt driver of the condensed NMPC (3.18)–(3.26): one IpoptApplication, initialised once and
// reused; warm start from the shifted previous plan and multipliers; documented fallback.
#include "control/nmpc/nmpc_solver.hpp"

#include <IpIpoptApplication.hpp>
#include <IpTNLP.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>

#include "control/nmpc/dense_kkt_solver.hpp"
#include "control/nmpc/nmpc_problem.hpp"

namespace ibvs {
namespace {

using Ipopt::Index;
using Ipopt::Number;

// Starting point given to Ipopt and the solution it hands back (sized once).
struct Iterates {
  Eigen::VectorXd w, z_L, z_U, lambda;                // starting point
  bool multipliers = false;                           // z_L, z_U, lambda are meaningful
  Eigen::VectorXd w_sol, zL_sol, zU_sol, lambda_sol;  // finalize_solution
  bool solution = false;
  int iterations = 0;
  bool has_deadline = false;                       // a wall-clock budget is set
  std::chrono::steady_clock::time_point deadline;  // wall-clock budget of this solve
  bool timed_out = false;
};

// The TNLP is a thin adapter from Ipopt's callbacks to CondensedProblem.
class NmpcTnlp final : public Ipopt::TNLP {
 public:
  NmpcTnlp(nmpc::CondensedProblem* problem, Iterates* it) : pb_(problem), it_(it) {}

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    n = pb_->num_variables();
    m = pb_->num_constraints();
    nnz_jac_g = pb_->nnz_jacobian();
    nnz_h_lag = pb_->nnz_hessian();
    index_style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Index, Number* x_l, Number* x_u, Index, Number* g_l, Number* g_u) override {
    pb_->VariableBounds(x_l, x_u);
    pb_->ConstraintBounds(g_l, g_u);
    return true;
  }
  bool get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number* z_L, Number* z_U,
                          Index m, bool init_lambda, Number* lambda) override {
    if (init_x) std::copy_n(it_->w.data(), n, x);
    if (init_z) {
      for (Index i = 0; i < n; ++i) {
        z_L[i] = it_->multipliers ? it_->z_L[i] : 1.0;
        z_U[i] = it_->multipliers ? it_->z_U[i] : 1.0;
      }
    }
    if (init_lambda) {
      for (Index i = 0; i < m; ++i) lambda[i] = it_->multipliers ? it_->lambda[i] : 0.0;
    }
    return true;
  }
  bool eval_f(Index, const Number* x, bool, Number& obj_value) override {
    obj_value = pb_->Objective(x);
    return std::isfinite(obj_value);
  }
  bool eval_grad_f(Index, const Number* x, bool, Number* grad_f) override {
    pb_->Gradient(x, grad_f);
    return true;
  }
  bool eval_g(Index, const Number* x, bool, Index, Number* g) override {
    pb_->Constraints(x, g);
    return true;
  }
  bool eval_jac_g(Index, const Number* x, bool, Index, Index, Index* iRow, Index* jCol,
                  Number* values) override {
    if (values == nullptr) {
      pb_->JacobianStructure(iRow, jCol);
    } else {
      pb_->JacobianValues(x, values);
    }
    return true;
  }
  bool eval_h(Index, const Number* x, bool, Number obj_factor, Index, const Number* lambda, bool,
              Index, Index* iRow, Index* jCol, Number* values) override {
    if (values == nullptr) {
      pb_->HessianStructure(iRow, jCol);
    } else {
      pb_->HessianValues(x, obj_factor, lambda, values);
    }
    return true;
  }
  bool intermediate_callback(Ipopt::AlgorithmMode, Index iter, Number, Number, Number, Number,
                             Number, Number, Number, Number, Index, const Ipopt::IpoptData*,
                             Ipopt::IpoptCalculatedQuantities*) override {
    it_->iterations = iter;
    // Wall-clock budget (Ipopt 3.11's max_cpu_time accumulates across ReOptimizeTNLP calls)
    if (it_->has_deadline && std::chrono::steady_clock::now() > it_->deadline) {
      it_->timed_out = true;
      return false;
    }
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn, Index n, const Number* x, const Number* z_L,
                         const Number* z_U, Index m, const Number*, const Number* lambda, Number,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    std::copy_n(x, n, it_->w_sol.data());
    std::copy_n(z_L, n, it_->zL_sol.data());
    std::copy_n(z_U, n, it_->zU_sol.data());
    std::copy_n(lambda, m, it_->lambda_sol.data());
    it_->solution = true;
  }

 private:
  nmpc::CondensedProblem* pb_;
  Iterates* it_;
};

NmpcStatus StatusFromIpopt(Ipopt::ApplicationReturnStatus s) {
  switch (s) {
    case Ipopt::Solve_Succeeded:
      return NmpcStatus::kSolved;
    case Ipopt::Solved_To_Acceptable_Level:
      return NmpcStatus::kSolvedAcceptable;
    case Ipopt::Maximum_Iterations_Exceeded:
      return NmpcStatus::kMaxIterations;
    case Ipopt::Maximum_CpuTime_Exceeded:
      return NmpcStatus::kTimeLimit;
    case Ipopt::Infeasible_Problem_Detected:
      return NmpcStatus::kInfeasible;
    default:
      return NmpcStatus::kOtherFailure;
  }
}

// Shift a per-block vector by k blocks (block b ← block b + k, the last block repeated).
void ShiftBlocks(Eigen::Ref<Eigen::VectorXd> v, int block, int num_blocks, int k) {
  if (k <= 0 || num_blocks <= 1) return;
  for (int b = 0; b < num_blocks; ++b) {
    const int src = std::min(b + k, num_blocks - 1);
    if (src != b) v.segment(b * block, block) = v.segment(src * block, block);
  }
}

}  // namespace

const char* ToString(NmpcStatus s) {
  switch (s) {
    case NmpcStatus::kSolved:
      return "solved";
    case NmpcStatus::kSolvedAcceptable:
      return "solved_acceptable";
    case NmpcStatus::kMaxIterations:
      return "max_iterations";
    case NmpcStatus::kTimeLimit:
      return "time_limit";
    case NmpcStatus::kInfeasible:
      return "infeasible";
    case NmpcStatus::kOtherFailure:
      return "other_failure";
    case NmpcStatus::kInvalidInput:
      return "invalid_input";
  }
  return "unknown";
}

OuterCommand ToOuterCommand(const nmpc::Input& u) {
  OuterCommand c;
  c.psi_rate_d = u[nmpc::kPsiRate];
  c.f_V = u.tail<3>();
  return c;
}

struct NmpcSolver::Impl {
  explicit Impl(const NmpcParams& p) : params(p), problem(p) {
    const int n = problem.num_variables(), m = problem.num_constraints();
    it.w.setZero(n);
    it.z_L.setOnes(n);
    it.z_U.setOnes(n);
    it.lambda.setZero(m);
    it.w_sol.setZero(n);
    it.zL_sol.setZero(n);
    it.zU_sol.setZero(n);
    it.lambda_sol.setZero(m);
    plan.setZero(n);
    lo.resize(n);
    hi.resize(n);
    tnlp = new NmpcTnlp(&problem, &it);
    app = IpoptApplicationFactory();
    SetOptions();
    if (app->Initialize() != Ipopt::Solve_Succeeded) {
      throw std::invalid_argument("NMPC: Ipopt initialisation failed");
    }
  }

  void SetOptions() {
    Ipopt::SmartPtr<Ipopt::OptionsList> o = app->Options();
    // Output: silent
    o->SetIntegerValue("print_level", params.print_level);
    o->SetStringValue("sb", "yes");
    // Exact derivatives of a small dense problem
    o->SetStringValue("hessian_approximation", "exact");
    o->SetStringValue("hessian_constant", "no");
    if (params.linear_solver == NmpcParams::LinearSolver::kDense) {
      nmpc::RegisterDenseKktSolver();
      o->SetStringValue("linear_solver", "ma27");
      o->SetStringValue("linear_system_scaling", "none");
      o->SetNumericValue("ma27_la_init_factor", 1.0);
      o->SetNumericValue("ma27_liw_init_factor", 1.0);
    } else {
      o->SetStringValue("linear_solver", "mumps");
    }
    // Termination
    o->SetIntegerValue("max_iter", params.max_iter);
    o->SetNumericValue("max_cpu_time", 1e6);  // see Iterates::deadline
    o->SetNumericValue("tol", params.tol);
    o->SetNumericValue("acceptable_tol", params.acceptable_tol);
    o->SetIntegerValue("acceptable_iter", 5);
    o->SetNumericValue("constr_viol_tol", params.constr_viol_tol);
    o->SetNumericValue("acceptable_constr_viol_tol", params.constr_viol_tol);
    o->SetNumericValue("dual_inf_tol", 1e-4);
    // Barrier strategy and warm-start pushes (tuned in bench_nmpc)
    o->SetStringValue("mu_strategy", "adaptive");
    o->SetStringValue("mu_oracle", "probing");
    o->SetStringValue("nlp_scaling_method", "gradient-based");
    o->SetNumericValue("warm_start_bound_push", 1e-6);
    o->SetNumericValue("warm_start_slack_bound_push", 1e-6);
    o->SetNumericValue("warm_start_mult_bound_push", 1e-6);
    // Caller's overrides last
    for (const auto& [k, v] : params.ipopt_overrides.string_options) o->SetStringValue(k, v);
    for (const auto& [k, v] : params.ipopt_overrides.numeric_options) o->SetNumericValue(k, v);
    for (const auto& [k, v] : params.ipopt_overrides.integer_options) o->SetIntegerValue(k, v);
  }

  // ū = 0 (hover) clipped into the variable bounds.
  void HoverPlan(Eigen::VectorXd& w) const {
    w.setZero();
    w = w.cwiseMax(lo).cwiseMin(hi);
  }

  // Fallback: the shifted previous plan projected onto the current input set, else hover.
  void FallbackPlan() {
    if (!have_plan) {
      HoverPlan(plan);
      return;
    }
    const nmpc::InputLimits lim = problem.params().input_limits();
    for (int i = 0; i < params.Nc; ++i) {
      nmpc::Input u = plan.segment<nmpc::kNu>(nmpc::kNu * i);
      u = nmpc::ProjectToInputLimits(u, lim);
      plan.segment<nmpc::kNu>(nmpc::kNu * i) = u.cwiseMax(lo.segment<nmpc::kNu>(nmpc::kNu * i))
                                                   .cwiseMin(hi.segment<nmpc::kNu>(nmpc::kNu * i));
    }
  }

  void Solve(const nmpc::State& x0, NmpcResult* r) {
    const auto t0 = std::chrono::steady_clock::now();
    const int Nc = params.Nc;
    problem.VariableBounds(lo.data(), hi.data());
    // Shift the previous plan (and multipliers): it is both the warm start and the fallback
    if (have_plan) {
      ShiftBlocks(plan, nmpc::kNu, Nc, params.warm_start_shift);
    } else {
      HoverPlan(plan);
    }
    if (it.multipliers) ShiftMultipliers();

    r->ipopt_status = Ipopt::Internal_Error;
    r->iterations = 0;
    bool ok = false;
    if (!x0.allFinite()) {
      r->status = NmpcStatus::kInvalidInput;
    } else {
      problem.SetInitialState(x0);
      it.w = plan;
      it.solution = false;
      it.iterations = 0;
      it.timed_out = false;
      it.has_deadline = params.max_solve_time_s > 0;
      it.deadline = t0 + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                             std::chrono::duration<double>(params.max_solve_time_s));
      try {
        app->Options()->SetStringValue("warm_start_init_point", it.multipliers ? "yes" : "no");
        const Ipopt::ApplicationReturnStatus s =
            initialized ? app->ReOptimizeTNLP(tnlp) : app->OptimizeTNLP(tnlp);
        initialized = true;
        r->ipopt_status = static_cast<int>(s);
        r->status = it.timed_out ? NmpcStatus::kTimeLimit : StatusFromIpopt(s);
      } catch (const std::exception&) {
        r->status = NmpcStatus::kOtherFailure;
        initialized = false;
      } catch (...) {
        r->status = NmpcStatus::kOtherFailure;
        initialized = false;
      }
      r->iterations = it.iterations;
      ok = (r->status == NmpcStatus::kSolved || r->status == NmpcStatus::kSolvedAcceptable) &&
           it.solution && it.w_sol.allFinite();
    }

    // Accept the solution, or fall back
    if (ok) {
      plan = it.w_sol;
      have_plan = true;
      it.z_L = it.zL_sol;
      it.z_U = it.zU_sol;
      it.lambda = it.lambda_sol;
      it.multipliers = true;
    } else {
      if (r->status == NmpcStatus::kSolved || r->status == NmpcStatus::kSolvedAcceptable) {
        r->status = NmpcStatus::kOtherFailure;
      }
      FallbackPlan();
      it.multipliers = false;
    }
    r->success = ok;
    r->used_fallback = !ok;

    // Report the plan, its cost and its predicted states
    r->plan.resize(Nc);
    for (int i = 0; i < Nc; ++i) r->plan[i] = plan.segment<nmpc::kNu>(nmpc::kNu * i);
    r->u0 = r->plan.front();
    r->predicted.resize(params.Np + 1);
    if (x0.allFinite()) {
      problem.SetInitialState(x0);
      r->cost = problem.Objective(plan.data());
      const auto& xs = problem.PredictedStates(plan.data());
      for (int j = 0; j <= params.Np; ++j) r->predicted[j] = xs.col(j);
    } else {
      r->cost = std::numeric_limits<double>::quiet_NaN();
      for (auto& x : r->predicted) x.setConstant(std::numeric_limits<double>::quiet_NaN());
    }
    r->solve_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }

  // Multipliers follow their inputs / stages; the dual of the bound of a shifted variable
  // is shifted with it.
  void ShiftMultipliers() {
    const int k = params.warm_start_shift;
    if (k <= 0) return;
    ShiftBlocks(it.z_L, nmpc::kNu, params.Nc, k);
    ShiftBlocks(it.z_U, nmpc::kNu, params.Nc, k);
    const int rpi = problem.rows_per_input();
    if (rpi > 0) ShiftBlocks(it.lambda.head(rpi * params.Nc), rpi, params.Nc, k);
    const int nb = problem.num_state_rows_per_stage();
    if (nb > 0) ShiftBlocks(it.lambda.tail(nb * params.Np), nb, params.Np, k);
  }

  NmpcParams params;
  nmpc::CondensedProblem problem;
  Iterates it;
  Eigen::VectorXd plan, lo, hi;
  bool have_plan = false;
  bool initialized = false;
  Ipopt::SmartPtr<Ipopt::TNLP> tnlp;
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app;
};

NmpcSolver::NmpcSolver(const NmpcParams& params) : impl_(std::make_unique<Impl>(params)) {}
NmpcSolver::~NmpcSolver() = default;

NmpcResult NmpcSolver::Solve(const nmpc::State& x0) {
  NmpcResult r;
  Solve(x0, &r);
  return r;
}

void NmpcSolver::Solve(const nmpc::State& x0, NmpcResult* out) {
  try {
    impl_->Solve(x0, out);
  } catch (...) {
    // Last resort (e.g. allocation failure): hover
    out->success = false;
    out->used_fallback = true;
    out->status = NmpcStatus::kOtherFailure;
    out->u0.setZero();
  }
}

void NmpcSolver::SetRollPitchLimits(double roll_max_rad, double pitch_max_rad) {
  const double lo = 1e-3, hi = 0.5 * M_PI - 1e-3;
  const double r = std::isfinite(roll_max_rad) ? std::clamp(roll_max_rad, lo, hi) : hi;
  const double p = std::isfinite(pitch_max_rad) ? std::clamp(pitch_max_rad, lo, hi) : hi;
  impl_->problem.SetRollPitchLimits(r, p);
  impl_->params.roll_max_rad = r;
  impl_->params.pitch_max_rad = p;
}

void NmpcSolver::Reset() {
  impl_->have_plan = false;
  impl_->it.multipliers = false;
}

const NmpcParams& NmpcSolver::params() const { return impl_->params; }
nmpc::InputLimits NmpcSolver::input_limits() const { return impl_->params.input_limits(); }

}  // namespace ibvs
