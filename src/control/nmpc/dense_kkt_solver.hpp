// A small dense symmetric-indefinite linear solver behind Ipopt's MA27 interface.
//
// Why: the only sparse solver in Debian's Ipopt 3.11 is MUMPS 5.5, whose every call carries
// ≈ 80 µs of fixed overhead (it recomputes its save/restore memory footprint), i.e. most of an
// NMPC solve whose KKT systems are 12×12 (Nc = 1) to 120×120 (Nc = 10). Ipopt's installed
// header HSLLoader.h exposes LSL_setMA27, which registers user functions with the MA27
// calling convention; this module provides such functions (our own code, no HSL):
//
//   ma27id  defaults;
//   ma27ad  "analysis": records the order in which pivots are tried (ascending degree of the
//           sparsity pattern) and the workspace sizes;
//   ma27bd  factorisation P M Pᵀ = L D Lᵀ: first, 1×1 pivots taken from sparse columns in the
//           recorded order (a pivot is accepted when its column has at most kMaxStaticDegree
//           off-diagonal non-zeros and |d| ≥ pivtol · max|column|, MA27's threshold test;
//           otherwise it is deferred), on a dense copy; then LAPACK's Bunch–Kaufman dsytrf on
//           the dense Schur complement of the remaining indices. Inertia = signs of the 1×1
//           pivots + the BK blocks (Sylvester). INFO(15) = number of negative eigenvalues,
//           IFLAG = 3 (rank deficient) when BK meets an exactly zero pivot;
//   ma27cd  forward/back substitution.
//
// Register once with RegisterDenseKktSolver(), then select it with Ipopt's
// `linear_solver ma27` (and `linear_system_scaling none`).
#pragma once

namespace ibvs::nmpc {

/// Installs the dense solver as Ipopt's MA27 (process-wide, idempotent, thread-safe).
void RegisterDenseKktSolver();

/// The MA27-convention entry points (exposed for the unit test). Indices are 1-based triplets
/// of one triangle; duplicates are summed. Workspace sizes: after Ma27ad, INFO[4] doubles for
/// A (values in A[0..NZ)) and INFO[5] ints for IW; IKEEP holds 3N ints; W of Ma27cd holds N.
namespace ma27 {
void Ma27id(int* icntl, double* cntl);
void Ma27ad(int* N, int* NZ, const int* IRN, const int* ICN, int* IW, int* LIW, int* IKEEP,
            int* IW1, int* NSTEPS, int* IFLAG, int* ICNTL, double* CNTL, int* INFO, double* OPS);
void Ma27bd(int* N, int* NZ, const int* IRN, const int* ICN, double* A, int* LA, int* IW, int* LIW,
            int* IKEEP, int* NSTEPS, int* MAXFRT, int* IW1, int* ICNTL, double* CNTL, int* INFO);
void Ma27cd(int* N, double* A, int* LA, int* IW, int* LIW, double* W, int* MAXFRT, double* RHS,
            int* IW1, int* NSTEPS, int* ICNTL, double* CNTL);
}  // namespace ma27

}  // namespace ibvs::nmpc
