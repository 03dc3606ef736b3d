// Ipopt driver of the condensed NMPC (3.18)–(3.26): one IpoptApplication, initialised once and
// reused; warm start from the shifted previous plan and multipliers; documented fallback.
#include "control/nmpc/nmpc_solver.hpp"

#include <IpIpoptApplication.hpp>
#include <IpOptionsList.hpp>
#include <IpTNLP.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <exception>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "control/nmpc/dense_kkt_solver.hpp"
#include "control/nmpc/nmpc_problem.hpp"

// Ipopt's clocks. Ipopt 3.11 times every task of every iteration (TimedTask::Start/End, always
// on, no option), each reading Ipopt::CpuTime() and Ipopt::SysTime(): a getrusage(RUSAGE_SELF)
// syscall each, ≈ 150 per warm solve, which took 0.37 ms of bench_nmpc's 0.70 ms median warm
// solve on the (virtualised) development machine. The readings only feed print_timing_statistics
// and the max_cpu_time test, which Ipopt skips for max_cpu_time ≥ 999999 (SetOptions sets 1e6;
// the budget is Iterates::deadline), so they never change a result.
// These definitions take precedence over libipopt's (ELF symbol interposition: libipopt calls
// both through its PLT, and the executable's definitions come first); they must stay in this
// translation unit, which every user of NmpcSolver links. CpuTime now reads the steady clock
// (a vDSO call, no syscall), so timing statistics and a max_cpu_time override count wall time.
namespace Ipopt {
Number CpuTime() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
Number SysTime() { return 0.0; }
}  // namespace Ipopt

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

// An Ipopt options list that memoises its answers. Every solve re-initialises all of Ipopt's
// algorithm objects (IpoptApplication::call_optimize → IpoptAlgorithm::Initialize), which re-read
// every option: ≈ 200 look-ups per solve, each a lower-cased copy of the name, std::map searches
// in the user and the registered options and a string → number conversion (17 % of a warm
// solve in the 700×700 closed loop). The options do not change between solves, so each (prefix,
// name, type of query) is answered once by the base class (which validates it and throws for an
// unknown name) and then from memory; any change to the list forgets every answer.
class CachedOptionsList final : public Ipopt::OptionsList {
 public:
  bool GetStringValue(const std::string& tag, std::string& value,
                      const std::string& prefix) const override {
    return Answer(Find(tag, prefix).str, value,
                  [&](std::string& v) { return OptionsList::GetStringValue(tag, v, prefix); });
  }
  bool GetEnumValue(const std::string& tag, Index& value,
                    const std::string& prefix) const override {
    return Answer(Find(tag, prefix).enumeration, value,
                  [&](Index& v) { return OptionsList::GetEnumValue(tag, v, prefix); });
  }
  bool GetNumericValue(const std::string& tag, Number& value,
                       const std::string& prefix) const override {
    return Answer(Find(tag, prefix).number, value,
                  [&](Number& v) { return OptionsList::GetNumericValue(tag, v, prefix); });
  }
  bool GetIntegerValue(const std::string& tag, Index& value,
                       const std::string& prefix) const override {
    return Answer(Find(tag, prefix).integer, value,
                  [&](Index& v) { return OptionsList::GetIntegerValue(tag, v, prefix); });
  }
  bool GetBoolValue(const std::string& tag, bool& value, const std::string& prefix) const override {
    return Answer(Find(tag, prefix).boolean, value,
                  [&](bool& v) { return OptionsList::GetBoolValue(tag, v, prefix); });
  }

  // Every way of changing the list forgets the answers
  bool SetStringValue(const std::string& tag, const std::string& value, bool allow_clobber,
                      bool dont_print) override {
    Forget();
    return OptionsList::SetStringValue(tag, value, allow_clobber, dont_print);
  }
  bool SetNumericValue(const std::string& tag, Number value, bool allow_clobber,
                       bool dont_print) override {
    Forget();
    return OptionsList::SetNumericValue(tag, value, allow_clobber, dont_print);
  }
  bool SetIntegerValue(const std::string& tag, Index value, bool allow_clobber,
                       bool dont_print) override {
    Forget();
    return OptionsList::SetIntegerValue(tag, value, allow_clobber, dont_print);
  }
  bool SetStringValueIfUnset(const std::string& tag, const std::string& value, bool allow_clobber,
                             bool dont_print) override {
    Forget();
    return OptionsList::SetStringValueIfUnset(tag, value, allow_clobber, dont_print);
  }
  bool SetNumericValueIfUnset(const std::string& tag, Number value, bool allow_clobber,
                              bool dont_print) override {
    Forget();
    return OptionsList::SetNumericValueIfUnset(tag, value, allow_clobber, dont_print);
  }
  bool SetIntegerValueIfUnset(const std::string& tag, Index value, bool allow_clobber,
                              bool dont_print) override {
    Forget();
    return OptionsList::SetIntegerValueIfUnset(tag, value, allow_clobber, dont_print);
  }
  void SetRegisteredOptions(const Ipopt::SmartPtr<Ipopt::RegisteredOptions> reg) override {
    Forget();
    OptionsList::SetRegisteredOptions(reg);
  }
  void operator=(const OptionsList& source) override {
    Forget();
    OptionsList::operator=(source);
  }
  void clear() override {
    Forget();
    OptionsList::clear();
  }
  bool ReadFromStream(const Ipopt::Journalist& jnlst, std::istream& is) override {
    Forget();
    return OptionsList::ReadFromStream(jnlst, is);
  }

  /// Marks the start of a solve: the questions come again in the recorded order.
  void Rewind() const { next_ = 0; }

 private:
  // One remembered answer: asked yet, whether the option was found, its value.
  template <class T>
  struct Memo {
    bool known = false, found = false;
    T value{};
  };
  // The answers for one (prefix, name), per type of query.
  struct Entry {
    std::string tag, prefix;
    Memo<std::string> str;
    Memo<Index> enumeration, integer;
    Memo<Number> number;
    Memo<bool> boolean;
  };
  /// The memo's answer, asking `query` (the base class) the first time.
  template <class T, class Query>
  static bool Answer(Memo<T>& m, T& value, Query query) {
    if (!m.known) {
      m.found = query(m.value);
      m.known = true;
    }
    value = m.value;
    return m.found;
  }

  // Ipopt asks the same questions in the same order at every solve: the next one in the
  // recorded order is tried first (a sequential walk through memory), an index of all answers
  // is the fallback, and the order is recorded anew from the first difference.
  Entry& Find(const std::string& tag, const std::string& prefix) const {
    if (next_ < order_.size()) {
      Entry& e = *order_[next_];
      if (e.tag == tag && e.prefix == prefix) {
        ++next_;
        return e;
      }
      order_.resize(next_);
    }
    if (order_.size() > kMaxOrder) {  // Rewind is not being called: start over
      order_.clear();
      next_ = 0;
    }
    Entry*& slot = index_[prefix + '\n' + tag];
    if (slot == nullptr) {
      slot = &entries_.emplace_back();
      slot->tag = tag;
      slot->prefix = prefix;
    }
    order_.push_back(slot);
    ++next_;
    return *slot;
  }
  void Forget() {
    entries_.clear();
    index_.clear();
    order_.clear();
    next_ = 0;
  }

  static constexpr std::size_t kMaxOrder = 1 << 14;
  mutable std::deque<Entry> entries_;                      // stable addresses, first-use order
  mutable std::unordered_map<std::string, Entry*> index_;  // "prefix\ntag" → entry
  mutable std::vector<Entry*> order_;                      // the questions of a solve, in order
  mutable std::size_t next_ = 0;                           // position in order_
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
    grad0.resize(n);
    jac0.resize(problem.nnz_jacobian());
    // Structure reuse (ReuseIsExact): our dense solver, Ipopt's own scaling settings, no
    // fixed variables (which Ipopt removes from x)
    problem.VariableBounds(lo.data(), hi.data());
    reuse_allowed =
        params.reuse_ipopt_structure && params.linear_solver == NmpcParams::LinearSolver::kDense &&
        params.ipopt_overrides.string_options.empty() &&
        params.ipopt_overrides.numeric_options.empty() &&
        params.ipopt_overrides.integer_options.empty() && (lo.array() < hi.array()).all();
    tnlp = new NmpcTnlp(&problem, &it);
    // An application with the memoising options list: the default one lends it its registered
    // options and journalist (console output as usual).
    const Ipopt::SmartPtr<Ipopt::IpoptApplication> proto = IpoptApplicationFactory();
    options = new CachedOptionsList();
    options->SetJournalist(proto->Jnlst());
    options->SetRegisteredOptions(proto->RegOptions());
    app =
        new Ipopt::IpoptApplication(proto->RegOptions(), Ipopt::GetRawPtr(options), proto->Jnlst());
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
    // The restoration phase builds its structures afresh in any case (it has none to reuse)
    if (reuse_allowed) o->SetStringValue("resto.warm_start_same_structure", "no");
    // Ipopt's restoration phase sets this default on its copy of the options at every solve
    // unless it is given (MinC_1NrmRestorationPhase::InitializeImpl): the same value, given once
    o->SetNumericValue("resto.theta_max_fact", 1e8);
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
      const int vs = problem.num_visibility_stages();
      if (vs > 0)
        ShiftBlocks(plan.segment(problem.first_slack(), vs), 1, vs, params.warm_start_shift);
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
        SetYesNo("warm_start_init_point", it.multipliers, &warm_start_option);
        // Keep Ipopt's structures of the previous solve when that is exact (ReuseIsExact)
        if (reuse_allowed) {
          const bool scaling_off = ScalingInactiveAt(it.w);
          const bool reuse = initialized && last_ipopt_ok && scaling_off && retained_scaling_off;
          SetYesNo("warm_start_same_structure", reuse, &same_structure_option);
          if (!reuse) retained_scaling_off = scaling_off;
        }
        options->Rewind();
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
      last_ipopt_ok = ok;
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

  // Sets a yes/no Ipopt option, only when it changes (a change empties the options cache).
  void SetYesNo(const char* name, bool value, int* last) {
    if (*last == static_cast<int>(value)) return;
    app->Options()->SetStringValue(name, value ? "yes" : "no");
    *last = static_cast<int>(value);
  }

  // ReuseIsExact. With warm_start_same_structure = yes a re-solve keeps the previous solve's
  // NLP spaces, variable/constraint classification, scaling, augmented-system and linear-solver
  // structure and work vectors instead of rebuilding them (≈ 18 % of a warm solve). All of
  // these depend only on the problem's dimensions, sparsity and which bounds are finite, which
  // are fixed for a solver's lifetime (SetRollPitchLimits changes constraint values only) —
  // except the scaling: gradient-based scaling (nlp_scaling_max_gradient = 100) is computed at
  // each starting point and is active when max|∇f(w0)| or a Jacobian entry exceeds 100
  // (Ipopt's GradientScaling::DetermineScalingParametersImpl). Reuse is therefore used only
  // when scaling is off both at this starting point and at the one of the last solve that
  // rebuilt the structures, and after a successful solve; otherwise Ipopt rebuilds everything.
  //
  // Whether Ipopt's gradient-based scaling is off at the starting point w (NaN counts as on).
  bool ScalingInactiveAt(const Eigen::VectorXd& w) {
    constexpr double kMaxGradient = 100.0;  // Ipopt's default nlp_scaling_max_gradient
    const auto small = [](double v) { return std::abs(v) <= kMaxGradient; };
    problem.Gradient(w.data(), grad0.data());
    if (!std::all_of(grad0.begin(), grad0.end(), small)) return false;
    problem.JacobianValues(w.data(), jac0.data());
    return std::all_of(jac0.begin(), jac0.end(), small);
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
    if (nb > 0) ShiftBlocks(it.lambda.segment(rpi * params.Nc, nb * params.Np), nb, params.Np, k);
    const int vs = problem.num_visibility_stages();
    if (vs > 0) {  // one slack and one row per stage (the terminal level view stays)
      ShiftBlocks(it.z_L.segment(problem.first_slack(), vs), 1, vs, k);
      ShiftBlocks(it.z_U.segment(problem.first_slack(), vs), 1, vs, k);
      ShiftBlocks(it.lambda.segment(problem.first_visibility_row(), vs), 1, vs, k);
    }
  }

  NmpcParams params;
  nmpc::CondensedProblem problem;
  Iterates it;
  Eigen::VectorXd plan, lo, hi;
  Eigen::VectorXd grad0, jac0;  // ∇f and Jacobian at the starting point (ScalingInactiveAt)
  bool have_plan = false;
  bool initialized = false;
  bool reuse_allowed = false;         // structure reuse possible at all (ReuseIsExact)
  bool last_ipopt_ok = false;         // the last Ipopt call succeeded
  bool retained_scaling_off = false;  // scaling was off when Ipopt last rebuilt its structures
  int warm_start_option = -1;         // warm_start_init_point as last set (-1 = never)
  int same_structure_option = -1;     // warm_start_same_structure as last set
  Ipopt::SmartPtr<Ipopt::TNLP> tnlp;
  Ipopt::SmartPtr<CachedOptionsList> options;  // app's options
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

void NmpcSolver::SetVisibilityMargin(double margin_px) {
  const double m = impl_->params.visibility.margin_px();
  impl_->problem.SetVisibilityMargin(std::isfinite(margin_px) ? std::clamp(margin_px, 0.0, m) : m);
}

void NmpcSolver::SetMeasuredTilt(double roll_rad, double pitch_rad) {
  if (std::isfinite(roll_rad) && std::isfinite(pitch_rad)) {
    impl_->problem.SetMeasuredTilt(roll_rad, pitch_rad);
  }
}

void NmpcSolver::SetDisturbance(const Eigen::Vector3d& d_V) {
  if (d_V.allFinite()) impl_->problem.SetDisturbance(d_V);
}

void NmpcSolver::Reset() {
  impl_->have_plan = false;
  impl_->it.multipliers = false;
}

const NmpcParams& NmpcSolver::params() const { return impl_->params; }
nmpc::InputLimits NmpcSolver::input_limits() const { return impl_->params.input_limits(); }

}  // namespace ibvs
