// Dense symmetric-indefinite solver with the MA27 calling convention (see the header).
#include "control/nmpc/dense_kkt_solver.hpp"

#include <HSLLoader.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <mutex>
#include <numeric>
#include <vector>

extern "C" {
// LAPACK (Fortran ABI; the trailing size_t is gfortran's hidden length of UPLO)
void dsytrf_(const char* uplo, const int* n, double* a, const int* lda, int* ipiv, double* work,
             const int* lwork, int* info, std::size_t uplo_len);
void dsytrs_(const char* uplo, const int* n, const int* nrhs, const double* a, const int* lda,
             const int* ipiv, double* b, const int* ldb, int* info, std::size_t uplo_len);
}

namespace ibvs::nmpc {
namespace {

constexpr int kMagic = 0x4b4b5431;   // marks an IW array written by this module
constexpr int kMaxStaticDegree = 8;  // sparse pivots are eliminated before the dense block
constexpr int kLapackBlock = 64;     // dsytrf workspace per row

// ---- IW layout (ints) ------------------------------------------------------------------------
// [0] magic [1] N [2] NZ [3] k (static pivots) [4] nR (dense block) [5] neg [6] singular
// [H ..)            (unused)
// [H+N ..)          factor order: k static pivots, then the nR dense indices (N)
// [H+2N ..)         BK pivots of the dense block (N)
// [H+3N ..)         start of each static pivot's list in the list arrays (N + 1)
// [H+4N+1 ..)       list row indices (≤ N · kMaxStaticDegree)
// [.. + N)          scratch: still-uneliminated flags
constexpr int kHeader = 8;
int IwOrder(int n) { return kHeader + n; }
int IwIpiv(int n) { return kHeader + 2 * n; }
int IwListStart(int n) { return kHeader + 3 * n; }
int IwListRows(int n) { return kHeader + 4 * n + 1; }
int IwAlive(int n) { return IwListRows(n) + n * kMaxStaticDegree; }
int IwSize(int n) { return IwAlive(n) + n; }

// ---- A layout (doubles) ----------------------------------------------------------------------
// [0, NZ)              matrix values (Ipopt writes them before each factorisation)
// [NZ, +N²)            dense working copy M (column-major, full symmetric)
// [.., +N²)            dense Schur block S (nR × nR, column-major)
// [.., +N)             static pivots d
// [.., +N·kMax)        static multipliers l (parallel to the list rows)
// [.., +64N)           LAPACK workspace
std::ptrdiff_t ASize(int n, int nz) {
  const std::ptrdiff_t N = n;
  return nz + 2 * N * N + N + N * kMaxStaticDegree + kLapackBlock * N;
}

}  // namespace

namespace ma27 {

void Ma27id(int* icntl, double* cntl) {
  std::fill(icntl, icntl + 30, 0);
  std::fill(cntl, cntl + 5, 0.0);
  cntl[0] = 0.1;  // pivot threshold (Ipopt overwrites it with ma27_pivtol)
}

// Analysis: candidate order by ascending pattern degree; workspace sizes.
void Ma27ad(int* N, int* NZ, const int* IRN, const int* ICN, int* /*IW*/, int* /*LIW*/, int* IKEEP,
            int* /*IW1*/, int* NSTEPS, int* IFLAG, int* /*ICNTL*/, double* /*CNTL*/, int* INFO,
            double* OPS) {
  const int n = *N, nz = *NZ;
  std::fill(INFO, INFO + 20, 0);
  *NSTEPS = 1;
  *OPS = 0.0;
  *IFLAG = 0;
  if (n <= 0) {
    INFO[0] = -1;
    return;
  }
  // Degrees of the (symmetric) pattern, duplicates counted once per entry; good enough for
  // an order in which slacks and multipliers of sparse rows come first.
  std::vector<int> degree(n, 0);
  for (int k = 0; k < nz; ++k) {
    const int r = IRN[k] - 1, c = ICN[k] - 1;
    if (r < 0 || r >= n || c < 0 || c >= n) {
      INFO[0] = 1;  // out-of-range index (Ipopt treats any IFLAG ≠ 0 as an error)
      return;
    }
    if (r != c) {
      ++degree[r];
      ++degree[c];
    }
  }
  // The analysis result lives in IKEEP (3N ints, kept by Ipopt); IW is reallocated later.
  int* cand = IKEEP;
  std::iota(cand, cand + n, 0);
  std::stable_sort(cand, cand + n, [&](int a, int b) { return degree[a] < degree[b]; });
  INFO[4] = static_cast<int>(ASize(n, nz));  // NRLNEC
  INFO[5] = IwSize(n);                       // NIRNEC
}

// Factorisation (see the header).
void Ma27bd(int* N, int* NZ, const int* IRN, const int* ICN, double* A, int* LA, int* IW, int* LIW,
            int* IKEEP, int* NSTEPS, int* MAXFRT, int* /*IW1*/, int* /*ICNTL*/, double* CNTL,
            int* INFO) {
  const int n = *N, nz = *NZ;
  std::fill(INFO, INFO + 20, 0);
  *NSTEPS = 1;
  *MAXFRT = n;
  if (*LIW < IwSize(n)) {
    INFO[0] = -3;
    INFO[1] = IwSize(n);
    return;
  }
  if (*LA < ASize(n, nz)) {
    INFO[0] = -4;
    INFO[1] = static_cast<int>(ASize(n, nz));
    return;
  }
  IW[0] = kMagic;
  IW[1] = n;
  IW[2] = nz;
  const std::ptrdiff_t NN = static_cast<std::ptrdiff_t>(n) * n;
  double* M = A + nz;
  double* S = M + NN;
  double* d = S + NN;
  double* lval = d + n;
  double* work = lval + static_cast<std::ptrdiff_t>(n) * kMaxStaticDegree;
  const int* cand = IKEEP;
  int* order = IW + IwOrder(n);
  int* ipiv = IW + IwIpiv(n);
  int* lstart = IW + IwListStart(n);
  int* lrows = IW + IwListRows(n);

  // Dense symmetric copy
  std::fill(M, M + NN, 0.0);
  for (int k = 0; k < nz; ++k) {
    const int r = IRN[k] - 1, c = ICN[k] - 1;
    M[r + static_cast<std::ptrdiff_t>(c) * n] += A[k];
    if (r != c) M[c + static_cast<std::ptrdiff_t>(r) * n] += A[k];
  }

  // Static 1×1 pivots on sparse columns, MA27 threshold test, deferral otherwise
  const double u = std::max(CNTL[0], 1e-12);
  int* alive = IW + IwAlive(n);
  std::fill(alive, alive + n, 1);
  int list[kMaxStaticDegree];
  int k = 0, nlist = 0, neg = 0;
  for (int t = 0; t < n; ++t) {
    const int q = cand[t];
    const double* col = M + static_cast<std::ptrdiff_t>(q) * n;
    int deg = 0;
    double colmax = 0.0;
    bool too_dense = false;
    for (int i = 0; i < n; ++i) {
      if (i == q || !alive[i] || col[i] == 0.0) continue;
      if (deg == kMaxStaticDegree) {
        too_dense = true;
        break;
      }
      list[deg++] = i;
      colmax = std::max(colmax, std::abs(col[i]));
    }
    const double dq = col[q];
    if (too_dense || !(std::abs(dq) > 0.0) || std::abs(dq) < u * colmax) continue;
    // Accept q: multipliers and the rank-1 Schur update on its neighbours
    alive[q] = 0;
    order[k] = q;
    d[k] = dq;
    neg += dq < 0.0 ? 1 : 0;
    lstart[k] = nlist;
    for (int a = 0; a < deg; ++a) {
      lrows[nlist + a] = list[a];
      lval[nlist + a] = col[list[a]] / dq;
    }
    for (int a = 0; a < deg; ++a) {
      const double la = lval[nlist + a];
      double* Ma = M + static_cast<std::ptrdiff_t>(list[a]) * n;
      for (int b = 0; b < deg; ++b) Ma[list[b]] -= la * col[list[b]];
    }
    nlist += deg;
    ++k;
  }
  lstart[k] = nlist;

  // Dense block: Bunch–Kaufman on the Schur complement of the remaining indices
  int nR = 0;
  for (int i = 0; i < n; ++i) {
    if (alive[i]) order[k + nR++] = i;
  }
  int singular = 0;
  if (nR > 0) {
    const int* R = order + k;
    for (int c = 0; c < nR; ++c) {
      const double* Mc = M + static_cast<std::ptrdiff_t>(R[c]) * n;
      for (int r = 0; r < nR; ++r) S[r + static_cast<std::ptrdiff_t>(c) * nR] = Mc[R[r]];
    }
    const int lwork = kLapackBlock * n;
    int info = 0;
    dsytrf_("L", &nR, S, &nR, ipiv, work, &lwork, &info, 1);
    if (info < 0) {
      INFO[0] = -1;
      return;
    }
    singular = info > 0 ? 1 : 0;
    // Inertia of the block-diagonal D
    for (int i = 0; i < nR;) {
      const double a = S[i + static_cast<std::ptrdiff_t>(i) * nR];
      if (ipiv[i] > 0) {
        neg += a < 0.0 ? 1 : 0;
        i += 1;
      } else {
        const double b = S[i + 1 + static_cast<std::ptrdiff_t>(i) * nR];
        const double c = S[i + 1 + static_cast<std::ptrdiff_t>(i + 1) * nR];
        const double det = a * c - b * b;
        neg += det < 0.0 ? 1 : (a + c < 0.0 ? 2 : 0);
        i += 2;
      }
    }
  }
  IW[3] = k;
  IW[4] = nR;
  IW[5] = neg;
  IW[6] = singular;
  INFO[14] = neg;
  if (singular) {
    INFO[0] = 3;  // rank deficient
    INFO[1] = n - 1;
  }
}

// Solve with the factors of Ma27bd; RHS is overwritten by the solution.
void Ma27cd(int* N, double* A, int* /*LA*/, int* IW, int* /*LIW*/, double* W, int* /*MAXFRT*/,
            double* RHS, int* /*IW1*/, int* /*NSTEPS*/, int* /*ICNTL*/, double* /*CNTL*/) {
  const int n = *N;
  if (IW[0] != kMagic || IW[1] != n) return;
  const int nz = IW[2], k = IW[3], nR = IW[4];
  const std::ptrdiff_t NN = static_cast<std::ptrdiff_t>(n) * n;
  const double* S = A + nz + NN;
  const double* d = S + NN;
  const double* lval = d + n;
  const int* order = IW + IwOrder(n);
  const int* ipiv = IW + IwIpiv(n);
  const int* lstart = IW + IwListStart(n);
  const int* lrows = IW + IwListRows(n);
  // Forward substitution through the static pivots
  for (int t = 0; t < k; ++t) {
    const double bq = RHS[order[t]];
    for (int p = lstart[t]; p < lstart[t + 1]; ++p) RHS[lrows[p]] -= lval[p] * bq;
  }
  // Dense block
  if (nR > 0) {
    const int* R = order + k;
    for (int r = 0; r < nR; ++r) W[r] = RHS[R[r]];
    const int one = 1;
    int info = 0;
    dsytrs_("L", &nR, &one, S, &nR, ipiv, W, &nR, &info, 1);
    for (int r = 0; r < nR; ++r) RHS[R[r]] = W[r];
  }
  // Diagonal and back substitution through the static pivots
  for (int t = k - 1; t >= 0; --t) {
    const int q = order[t];
    double x = RHS[q] / d[t];
    for (int p = lstart[t]; p < lstart[t + 1]; ++p) x -= lval[p] * RHS[lrows[p]];
    RHS[q] = x;
  }
}

}  // namespace ma27

void RegisterDenseKktSolver() {
  static std::once_flag once;
  std::call_once(once,
                 [] { LSL_setMA27(&ma27::Ma27ad, &ma27::Ma27bd, &ma27::Ma27cd, &ma27::Ma27id); });
}

}  // namespace ibvs::nmpc
