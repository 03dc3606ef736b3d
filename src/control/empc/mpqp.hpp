// Multi-parametric QP: condensing of a linear MPC, exploration of the critical regions of its
// explicit solution, and point location (binary space partition) over the regions.
//
//   min_U ½UᵀHU + xᵀFU   s.t.   G U ≤ w + S x,   x ∈ box = {lo ≤ x ≤ hi}
//
// For an optimal active set W (rows of G linearly independent) the KKT conditions give
//   λ_W(x) = L x + l,   L = −M⁻¹(S_W + G_W H⁻¹Fᵀ),  l = −M⁻¹w_W,   M = G_W H⁻¹ G_Wᵀ,
//   U(x)   = K x + k,   K = −H⁻¹(Fᵀ + G_WᵀL),       k = −H⁻¹G_Wᵀ l,
// valid in the critical region CR_W = {x ∈ box : G_i U(x) ≤ w_i + S_i x (i ∉ W), λ_W(x) ≥ 0}
// (Bemporad, Morari, Dua, Pistikopoulos 2002).
#pragma once

#include <Eigen/Dense>
#include <cstdint>
#include <vector>

namespace ibvs::empc {

using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// Linear MPC in deviation coordinates x̃ = x − x_ref (ũ = u, the reference is an equilibrium):
///   x̃_{j+1} = A x̃_j + B u_j,
///   J = Σ_{j=1..N−1} x̃_jᵀQx̃_j + x̃_Nᵀ P x̃_N + Σ_{j=0..N−1} u_jᵀRu_j,  P = Q or 0,
///   x_min ≤ x̃_j ≤ x_max for j = 1..N (or 1..N−1), u_min ≤ u_j ≤ u_max for j = 0..N−1.
/// The j = 0 state term is a constant (dropped); x̃_0 is restricted to the exploration box.
struct LinearMpc {
  Eigen::MatrixXd A, B;
  int N = 10;
  Eigen::VectorXd q_diag, r_diag, p_diag;  ///< diag Q, diag R, diag P (terminal)
  Eigen::VectorXd x_min, x_max, u_min, u_max;
  bool constrain_terminal_state = true;  ///< state box also on x̃_N
};

/// Condensed problem; constraint rows are ordered: inputs (u_j ≤ max, −u_j ≤ −min, j-major),
/// then states (x_j ≤ max, −x_j ≤ −min, j-major). Rows with G_i = 0 (e.g. the position at
/// j = 1, which no input reaches) restrict x only.
struct MpQp {
  int nx = 0, nU = 0, nu = 0;  ///< parameter size, decision size (N·nu), first-input size
  Eigen::MatrixXd H, F, G, S;
  Eigen::VectorXd w;
  Eigen::VectorXd box_lo, box_hi;  ///< exploration box in x
};
MpQp Condense(const LinearMpc& mpc);

/// One critical region: {x : A x ≤ b} (rows of unit norm, irredundant) with the first-input law
/// u0 = K x + k. `active` is the optimal working set W (indices into the rows of G).
struct Region {
  RowMatrix A;
  Eigen::VectorXd b;
  RowMatrix K;
  Eigen::VectorXd k;
  std::vector<int> active;
  Eigen::VectorXd center;  ///< Chebyshev centre
  double radius = 0.0;     ///< Chebyshev radius
  Eigen::VectorXd lo, hi;  ///< bounding box

  /// max_i (A_i x − b_i): ≤ 0 inside, the largest (normalised) violation outside.
  double Violation(const double* x) const;
};

struct ExploreOptions {
  double min_radius = 1e-7;  ///< regions with a smaller Chebyshev radius are not kept
  double facet_step = 1e-6;  ///< step beyond a facet's Chebyshev centre (then 10x, 100x)
  int coverage_samples = 0;  ///< random QP checks after exploration (re-seed if uncovered)
  std::uint64_t seed = 1;    ///< for the coverage samples
};

struct ExploreStats {
  int regions = 0;
  int qp_solves = 0;
  int lp_solves = 0;
  int degenerate_points = 0;     ///< QP solutions with more active rows than the working set
  int rejected_low_dim = 0;      ///< working sets whose region had radius < min_radius
  int duplicates = 0;            ///< working sets describing an already-found region
  int unresolved_facets = 0;     ///< facets whose neighbour could not be identified
  int coverage_new_regions = 0;  ///< regions found only by the coverage samples (should be 0)
  double seconds = 0.0;
};

/// Binary space partition over the regions' hyperplanes (Tøndel, Johansen, Bemporad 2003,
/// without cell intersection): a node sends x left when aᵀx ≤ b. Regions cut by a node's plane
/// go to both children; leaves list candidate regions, checked in order.
struct SearchTree {
  int nx = 0;
  std::vector<double> planes;  ///< per plane: nx coefficients, then b
  std::vector<int> node_plane;
  std::vector<int> node_left, node_right;  ///< ≥ 0: node index; < 0: leaf −1−id
  std::vector<int> leaf_begin;             ///< leaves: [leaf_begin[i], leaf_begin[i+1])
  std::vector<int> leaf_regions;
  int root = -1;  ///< node index, or leaf code (−1 = leaf 0) when there is no node
  int depth = 0;
};

/// Explicit solution of an mp-QP over its exploration box.
struct Partition {
  int nx = 0, nu = 0;
  std::vector<Region> regions;
  SearchTree tree;

  /// Region containing x (tolerance `tol` on the normalised rows), −1 if none. Tree descent,
  /// then (if the leaf does not contain x) a linear scan.
  int Locate(const double* x, double tol = 1e-9) const;
  /// Region with the smallest largest violation (the "nearest" one) and that violation.
  int Nearest(const double* x, double* violation) const;
};

/// Geometric exploration (facet crossing, Tøndel et al. 2003 / Spjøtvold et al. 2006):
/// start at the region containing x = 0, and from the Chebyshev centre of every facet step
/// just outside and solve the QP there; its optimal working set (linearly independent by
/// construction, so degenerate points with dependent active rows are handled) names the
/// neighbouring region, which is built from the KKT system, checked for full dimension,
/// and reduced to its irredundant rows by LPs. Facets on the box or on the boundary of the
/// feasible set (QP infeasible just outside) end the search.
Partition ExplorePartition(const MpQp& qp, const ExploreOptions& opt, ExploreStats* stats);

/// Builds `partition->tree`; returns the number of LPs solved.
int BuildSearchTree(Partition* partition);

}  // namespace ibvs::empc
