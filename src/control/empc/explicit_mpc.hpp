// Explicit MPC of the translational subsystem (thesis §3.6, (3.30); settings of §3.8.4).
//
// Model (3.30), x = (s1, s2, s3, v1, v2, v3), u = (f1, f2, f3), prediction step T:
//   x_{k+1} = A x_k + B u_k,   A = [I, −(T/Z*) I; 0, I],   B = [0; T I].
// Deviation coordinates x̃ = x − x_ref (x_ref = (0, 0, 1, 0, 0, 0) is an equilibrium with u = 0),
// control horizon = prediction horizon = N, decision U = (u_0, …, u_{N−1}) ∈ R^{3N}:
//   min_U  Σ_{j=1..N−1} x̃_jᵀQx̃_j + x̃_Nᵀ P x̃_N + Σ_{j=0..N−1} u_jᵀRu_j,
//          P = 0 (default: MPT3's MPCController without a terminal penalty, whose cost is
//          Σ_{j=0..N−1} of the stage cost) or P = Q (penalize_terminal_state: Σ_{j=1..N});
//          the j = 0 state term is a constant and is left out;
//   s.t.   x_min ≤ x_j ≤ x_max  for j = 1..N (constrain_terminal_state, default) or 1..N−1,
//          u_min ≤ u_j ≤ u_max  for j = 0..N−1,
//          x_0 ∈ [x_min, x_max] (the exploration box: the partition covers only this box).
// The bounds are on x (not x̃): after the shift s̃3 ∈ [−6, 4] is asymmetric.
//
// Condensed: min_U ½UᵀHU + x̃ᵀFU s.t. GU ≤ w + Sx̃ (mpqp.hpp). With diagonal Q, R the problem
// separates exactly into three (s_i, v_i, f_i) subproblems with a 2-D state and U ∈ R^N; the
// joint critical regions are then the Cartesian products of the per-axis regions.
#pragma once

#include <Eigen/Dense>
#include <array>
#include <string>
#include <vector>

#include "control/empc/mpqp.hpp"
#include "control/empc/qp.hpp"

namespace ibvs::empc {

using Vector6d = Eigen::Matrix<double, 6, 1>;

struct EmpcSettings {
  // ---- Model (3.30) ----
  double T_s = 0.5;       ///< prediction step T, s (§3.8.4: 0.5 s)
  int N = 10;             ///< prediction = control horizon, steps (§3.8.4: 5 s / 0.5 s)
  double z_star_m = 1.0;  ///< Z*, desired height, m

  // ---- Cost ----
  Vector6d q_diag = (Vector6d() << 100, 100, 100, 10, 10, 10).finished();  ///< diag Q
  Eigen::Vector3d r_diag = Eigen::Vector3d(1, 1, 1);                       ///< diag R
  Vector6d x_ref = (Vector6d() << 0, 0, 1, 0, 0, 0).finished();            ///< x_ref
  /// Q on x̃_N. Default off: reproduces the thesis's 3825 regions (15 × 15 × 17); with it on
  /// the s3 subproblem has 19 regions (15 × 15 × 19 = 4275).
  bool penalize_terminal_state = false;

  // ---- Constraints ----
  Vector6d x_min = (Vector6d() << -2, -2, -5, -0.5, -0.5, -0.5).finished();  ///< s, v lower
  Vector6d x_max = (Vector6d() << 2, 2, 5, 0.5, 0.5, 0.5).finished();        ///< s, v upper
  Eigen::Vector3d u_min = Eigen::Vector3d::Constant(-2.0);                   ///< f lower
  Eigen::Vector3d u_max = Eigen::Vector3d::Constant(2.0);                    ///< f upper
  bool constrain_terminal_state = true;  ///< state box also on x_N

  // ---- Exploration numerics ----
  double min_region_radius = 1e-7;  ///< smallest Chebyshev radius of a kept region
  double facet_step = 1e-6;         ///< step across a facet when exploring
  int coverage_samples = 2000;      ///< random QP checks for missed regions (per partition)

  /// One "key value" line per field, numbers with 17 significant digits (exact round trip).
  std::string ToText() const;
};

enum class EmpcForm { kJoint, kSeparated };

struct EmpcEval {
  enum Status {
    kInside,          ///< x in a critical region: u0 is the MPC solution
    kOutsideNearest,  ///< x outside the explored feasible set (see Evaluate)
    kInvalidInput     ///< x not finite: u0 = 0
  };
  Eigen::Vector3d u0 = Eigen::Vector3d::Zero();  ///< (f1, f2, f3) to apply now
  int region = -1;  ///< joint: region index; separated: r1 + n1 (r2 + n2 r3)
  Status status = kInvalidInput;
  double violation = 0.0;  ///< kOutsideNearest: largest row violation of the region used
};

struct BuildReport {
  EmpcForm form = EmpcForm::kSeparated;
  std::vector<int> region_counts;    ///< per partition (joint: 1 entry; separated: s1, s2, s3)
  long long joint_region_count = 0;  ///< joint: its count; separated: product of the three
  std::vector<ExploreStats> explore;
  std::vector<int> tree_lps;
  std::vector<int> tree_depth;
  double explore_seconds = 0.0, tree_seconds = 0.0;
};

class ExplicitController {
 public:
  ExplicitController() = default;
  ExplicitController(EmpcSettings settings, EmpcForm form, std::vector<Partition> parts);

  /// u0 for the state x (not shifted). Inside the explored set: the affine law of the region
  /// that contains x (tree descent). Outside (beyond the box, or infeasible): the law of the
  /// region with the smallest largest normalised row violation ("nearest"), evaluated at x and
  /// saturated to [u_min, u_max], flagged kOutsideNearest. Separated form: per axis, the status
  /// is the worst of the three.
  EmpcEval Evaluate(const Vector6d& x) const;

  /// Joint: number of regions; separated: product of the per-axis counts (= joint count).
  long long region_count() const;
  const EmpcSettings& settings() const { return settings_; }
  EmpcForm form() const { return form_; }
  const std::vector<Partition>& partitions() const { return parts_; }

 private:
  EmpcSettings settings_;
  EmpcForm form_ = EmpcForm::kSeparated;
  std::vector<Partition> parts_;  ///< joint: 1 (6-D); separated: 3 (2-D, axis i: (s̃_i, v_i))
};

/// Condensed mp-QP of the joint problem (axis < 0) or of subproblem axis ∈ {0, 1, 2}.
MpQp BuildMpQp(const EmpcSettings& settings, int axis);

/// Offline construction: exploration of every partition, then its search tree.
ExplicitController BuildExplicitController(const EmpcSettings& settings, EmpcForm form,
                                           BuildReport* report = nullptr);

/// Versioned text file with an FNV-1a 64 checksum of the payload and the settings it was built
/// from; byte-identical for identical controllers. Throws std::runtime_error on I/O failure.
void SaveExplicitController(const ExplicitController& controller, const std::string& path);
/// Throws std::runtime_error naming the file and the problem if it cannot be read, is not a
/// controller file, has another version, is truncated, fails the checksum, is malformed, or
/// was built from settings other than `expected_settings`.
ExplicitController LoadExplicitController(const std::string& path,
                                          const EmpcSettings& expected_settings);

/// Online reference: the joint condensed QP solved by the dense active-set solver.
class OnlineMpc {
 public:
  explicit OnlineMpc(const EmpcSettings& settings);
  /// false if the QP is infeasible at x; else u0 (and the whole U if requested).
  bool Solve(const Vector6d& x, Eigen::Vector3d* u0, Eigen::VectorXd* U = nullptr) const;

 private:
  MpQp qp_;
  DenseQp solver_;
  Eigen::Vector3d u_min_, u_max_;
  Vector6d x_ref_;
};

}  // namespace ibvs::empc
