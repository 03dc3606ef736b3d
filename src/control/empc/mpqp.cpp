#include "control/empc/mpqp.hpp"

#include <algorithm>
#include <chrono>
#include <climits>
#include <cmath>
#include <deque>
#include <functional>
#include <limits>
#include <map>
#include <stdexcept>

#include "control/empc/lp.hpp"
#include "control/empc/qp.hpp"

namespace ibvs::empc {
namespace {

constexpr int kBoxTag = INT_MIN;     // row tag: exploration box
constexpr double kInsideTol = 1e-9;  // containment tolerance on unit-norm rows
constexpr double kRedundantTol = 1e-9;

// Deterministic uniform doubles in [0, 1) (independent of the standard library's
// distributions, which are implementation-defined).
struct SplitMix {
  std::uint64_t s;
  double Next() {
    std::uint64_t z = (s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return static_cast<double>(z >> 11) * 0x1.0p-53;
  }
};

struct Polytope {
  std::vector<Eigen::VectorXd> a;
  std::vector<double> b;
  std::vector<int> tag;
};

Eigen::MatrixXd RowsOf(const Polytope& p, int nx, const std::vector<char>* keep, int skip,
                       Eigen::VectorXd* rhs) {
  int m = 0;
  for (size_t i = 0; i < p.a.size(); ++i) m += (!keep || (*keep)[i]) ? 1 : 0;
  Eigen::MatrixXd A(m, nx);
  rhs->resize(m);
  int r = 0;
  for (size_t i = 0; i < p.a.size(); ++i) {
    if (keep && !(*keep)[i]) continue;
    A.row(r) = p.a[i].transpose();
    (*rhs)(r) = p.b[i] + (static_cast<int>(i) == skip ? 1.0 : 0.0);  // relax the tested row
    ++r;
  }
  return A;
}

}  // namespace

double Region::Violation(const double* x) const {
  const int m = static_cast<int>(A.rows());
  const int n = static_cast<int>(A.cols());
  const double* a = A.data();
  double worst = -std::numeric_limits<double>::infinity();
  for (int i = 0; i < m; ++i, a += n) {
    double s = -b(i);
    for (int j = 0; j < n; ++j) s += a[j] * x[j];
    worst = std::max(worst, s);
  }
  return worst;
}

MpQp Condense(const LinearMpc& mpc) {
  const int n = static_cast<int>(mpc.A.rows());
  const int m = static_cast<int>(mpc.B.cols());
  const int N = mpc.N;
  if (N < 1) throw std::invalid_argument("Condense: N must be ≥ 1");
  MpQp qp;
  qp.nx = n;
  qp.nU = N * m;
  qp.nu = m;
  // Prediction X = Φ x + Γ U, X = (x_1, …, x_N).
  Eigen::MatrixXd Phi(n * N, n), Gam = Eigen::MatrixXd::Zero(n * N, m * N);
  Eigen::MatrixXd Ap = Eigen::MatrixXd::Identity(n, n);
  for (int j = 0; j < N; ++j) {
    Ap = mpc.A * Ap;
    Phi.block(j * n, 0, n, n) = Ap;
    for (int k = 0; k <= j; ++k) {
      Eigen::MatrixXd Apow = Eigen::MatrixXd::Identity(n, n);
      for (int i = 0; i < j - k; ++i) Apow = mpc.A * Apow;
      Gam.block(j * n, k * m, n, m) = Apow * mpc.B;
    }
  }
  Eigen::VectorXd qbar(n * N), rbar(m * N);
  for (int j = 0; j < N; ++j) {
    qbar.segment(j * n, n) = (j == N - 1) ? mpc.p_diag : mpc.q_diag;
    rbar.segment(j * m, m) = mpc.r_diag;
  }
  // J = (Φx + ΓU)ᵀQ̄(Φx + ΓU) + UᵀR̄U = ½UᵀHU + xᵀFU + const.
  qp.H = 2.0 * (Gam.transpose() * qbar.asDiagonal() * Gam);
  qp.H.diagonal() += 2.0 * rbar;
  qp.F = 2.0 * Phi.transpose() * qbar.asDiagonal() * Gam;
  // Constraints.
  std::vector<Eigen::VectorXd> g;
  std::vector<Eigen::VectorXd> s;
  std::vector<double> w;
  auto add = [&](const Eigen::VectorXd& gi, const Eigen::VectorXd& si, double wi) {
    if (!std::isfinite(wi)) return;
    g.push_back(gi);
    s.push_back(si);
    w.push_back(wi);
  };
  for (int j = 0; j < N; ++j) {
    for (int i = 0; i < m; ++i) {
      Eigen::VectorXd e = Eigen::VectorXd::Zero(m * N);
      e(j * m + i) = 1.0;
      add(e, Eigen::VectorXd::Zero(n), mpc.u_max(i));
      add(-e, Eigen::VectorXd::Zero(n), -mpc.u_min(i));
    }
  }
  const int last = mpc.constrain_terminal_state ? N : N - 1;
  for (int j = 0; j < last; ++j) {
    for (int i = 0; i < n; ++i) {
      const Eigen::VectorXd gi = Gam.row(j * n + i).transpose();
      const Eigen::VectorXd pi = Phi.row(j * n + i).transpose();
      add(gi, -pi, mpc.x_max(i));
      add(-gi, pi, -mpc.x_min(i));
    }
  }
  const int rows = static_cast<int>(g.size());
  qp.G.resize(rows, qp.nU);
  qp.S.resize(rows, n);
  qp.w.resize(rows);
  for (int r = 0; r < rows; ++r) {
    qp.G.row(r) = g[static_cast<size_t>(r)].transpose();
    qp.S.row(r) = s[static_cast<size_t>(r)].transpose();
    qp.w(r) = w[static_cast<size_t>(r)];
  }
  qp.box_lo = mpc.x_min;
  qp.box_hi = mpc.x_max;
  return qp;
}

// ---- Exploration ------------------------------------------------------------------------------
namespace {

class Explorer {
 public:
  Explorer(const MpQp& qp, const ExploreOptions& opt, ExploreStats* st)
      : P_(qp), opt_(opt), st_(st), solver_(qp.H), Hinv_(solver_.Hinv()) {}

  Partition Run() {
    const auto t0 = std::chrono::steady_clock::now();
    // Seed: the origin (the reference state), else the box centre.
    Eigen::VectorXd seed = Eigen::VectorXd::Zero(P_.nx).cwiseMax(P_.box_lo).cwiseMin(P_.box_hi);
    if (TryAdd(seed) < 0) TryAdd(0.5 * (P_.box_lo + P_.box_hi));
    Drain();
    // Coverage samples: any feasible point not covered seeds a new exploration.
    SplitMix rng{opt_.seed};
    for (int sample = 0; sample < opt_.coverage_samples; ++sample) {
      Eigen::VectorXd x(P_.nx);
      for (int d = 0; d < P_.nx; ++d) {
        x(d) = P_.box_lo(d) + (P_.box_hi(d) - P_.box_lo(d)) * rng.Next();
      }
      if (Covered(x)) continue;
      const int before = static_cast<int>(regions_.size());
      TryAdd(x);
      Drain();
      st_->coverage_new_regions += static_cast<int>(regions_.size()) - before;
    }
    Partition part;
    part.nx = P_.nx;
    part.nu = P_.nu;
    part.regions = std::move(regions_);
    st_->regions = static_cast<int>(part.regions.size());
    st_->seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return part;
  }

 private:
  LpResult Lp(const Eigen::VectorXd& c, const Eigen::MatrixXd& A, const Eigen::VectorXd& b) {
    ++st_->lp_solves;
    return SolveLp(c, A, b);
  }

  bool Covered(const Eigen::VectorXd& x) const {
    for (const Region& r : regions_) {
      if (r.Violation(x.data()) <= kInsideTol) return true;
    }
    return false;
  }

  // Region of working set W; false if empty, lower-dimensional or singular.
  bool BuildRegion(const std::vector<int>& W, Region* out, std::vector<int>* tags) {
    const int nx = P_.nx, nU = P_.nU, m = static_cast<int>(P_.G.rows());
    const int q = static_cast<int>(W.size());
    Eigen::MatrixXd K = -Hinv_ * P_.F.transpose();
    Eigen::VectorXd k = Eigen::VectorXd::Zero(nU);
    Eigen::MatrixXd L(q, nx);
    Eigen::VectorXd l(q);
    std::vector<char> inW(static_cast<size_t>(m), 0);
    if (q > 0) {
      Eigen::MatrixXd GW(q, nU), SW(q, nx);
      Eigen::VectorXd wW(q);
      for (int j = 0; j < q; ++j) {
        const int i = W[static_cast<size_t>(j)];
        inW[static_cast<size_t>(i)] = 1;
        GW.row(j) = P_.G.row(i);
        SW.row(j) = P_.S.row(i);
        wW(j) = P_.w(i);
      }
      const Eigen::MatrixXd HGt = Hinv_ * GW.transpose();
      Eigen::FullPivLU<Eigen::MatrixXd> lu(GW * HGt);
      if (lu.rank() < q) return false;
      L = -lu.solve(SW + GW * Hinv_ * P_.F.transpose());
      l = -lu.solve(wW);
      K -= HGt * L;
      k = -HGt * l;
    }
    // Half-spaces: primal feasibility of the inactive rows, dual feasibility, box.
    Polytope poly;
    auto add = [&](Eigen::VectorXd a, double b, int tag) -> bool {
      const double nrm = a.norm();
      if (nrm < 1e-10) return b >= -1e-9;  // 0 ≤ b: always true (else the region is empty)
      poly.a.push_back(a / nrm);
      poly.b.push_back(b / nrm);
      poly.tag.push_back(tag);
      return true;
    };
    for (int i = 0; i < m; ++i) {
      if (inW[static_cast<size_t>(i)]) continue;
      const Eigen::RowVectorXd gi = P_.G.row(i);
      if (!add((gi * K - P_.S.row(i)).transpose(), P_.w(i) - gi.dot(k), i)) return false;
    }
    for (int j = 0; j < q; ++j) {
      if (!add(-L.row(j).transpose(), l(j), -1 - W[static_cast<size_t>(j)])) return false;
    }
    for (int d = 0; d < nx; ++d) {
      Eigen::VectorXd e = Eigen::VectorXd::Zero(nx);
      e(d) = 1.0;
      add(e, P_.box_hi(d), kBoxTag);
      add(-e, -P_.box_lo(d), kBoxTag);
    }
    // Chebyshev ball: max r s.t. a_iᵀx + r ≤ b_i, r ≤ 10.
    Eigen::VectorXd rhs;
    const Eigen::MatrixXd Aall = RowsOf(poly, nx, nullptr, -1, &rhs);
    const int mr = static_cast<int>(Aall.rows());
    {
      Eigen::MatrixXd Ac(mr + 1, nx + 1);
      Eigen::VectorXd bc(mr + 1);
      Ac.setZero();
      Ac.topLeftCorner(mr, nx) = Aall;
      Ac.col(nx).head(mr).setOnes();
      Ac(mr, nx) = 1.0;
      bc.head(mr) = rhs;
      bc(mr) = 10.0;
      Eigen::VectorXd c = Eigen::VectorXd::Zero(nx + 1);
      c(nx) = 1.0;
      const LpResult cheb = Lp(c, Ac, bc);
      if (cheb.status == LpResult::kOptimal) out->radius = cheb.y(nx);
      if (cheb.status != LpResult::kOptimal || cheb.y(nx) < opt_.min_radius) return false;
      out->center = cheb.y.head(nx);
      out->radius = cheb.y(nx);
    }
    // Bounding box, then LP redundancy elimination of the rows that reach it.
    out->lo.resize(nx);
    out->hi.resize(nx);
    for (int d = 0; d < nx; ++d) {
      Eigen::VectorXd c = Eigen::VectorXd::Zero(nx);
      c(d) = 1.0;
      const LpResult up = Lp(c, Aall, rhs);
      const LpResult dn = Lp(-c, Aall, rhs);
      out->hi(d) = up.status == LpResult::kOptimal ? up.value : P_.box_hi(d);
      out->lo(d) = dn.status == LpResult::kOptimal ? -dn.value : P_.box_lo(d);
    }
    std::vector<char> keep(poly.a.size(), 1);
    for (size_t i = 0; i < poly.a.size(); ++i) {
      const Eigen::VectorXd& a = poly.a[i];
      double mx = 0.0;
      for (int d = 0; d < nx; ++d) mx += std::max(a(d) * out->lo(d), a(d) * out->hi(d));
      if (mx < poly.b[i] - kRedundantTol) keep[i] = 0;  // cannot reach the box of the region
    }
    for (size_t i = 0; i < poly.a.size(); ++i) {
      if (!keep[i]) continue;
      Eigen::VectorXd bi;
      const Eigen::MatrixXd Ai = RowsOf(poly, nx, &keep, static_cast<int>(i), &bi);
      const LpResult r = Lp(poly.a[i], Ai, bi);
      if (r.status == LpResult::kOptimal && r.value <= poly.b[i] + kRedundantTol) keep[i] = 0;
    }
    int kept = 0;
    for (char c : keep) kept += c;
    out->A.resize(kept, nx);
    out->b.resize(kept);
    tags->clear();
    int r = 0;
    for (size_t i = 0; i < poly.a.size(); ++i) {
      if (!keep[i]) continue;
      out->A.row(r) = poly.a[i].transpose();
      out->b(r) = poly.b[i];
      tags->push_back(poly.tag[i]);
      ++r;
    }
    out->K = K.topRows(P_.nu);
    out->k = k.head(P_.nu);
    out->active = W;
    return true;
  }

  // Solves the QP at x and adds the region of its working set. Returns the region index,
  // −1 if the QP is infeasible at x, −2 if no full-dimensional region could be built.
  int TryAdd(const Eigen::VectorXd& x) {
    ++st_->qp_solves;
    const QpResult res = solver_.Solve(P_.F.transpose() * x, P_.G, P_.w + P_.S * x);
    if (res.status == QpResult::kInfeasible) return -1;
    if (res.status != QpResult::kOptimal) return -2;
    // LICQ check: rows active at the optimum beyond the (independent) working set.
    const Eigen::VectorXd slack = P_.w + P_.S * x - P_.G * res.U;
    int n_active = 0;
    for (int i = 0; i < slack.size(); ++i) {
      const double nrm = P_.G.row(i).norm();
      if (nrm > 1e-12 && slack(i) / nrm < 1e-9) ++n_active;
    }
    if (n_active > static_cast<int>(res.active.size())) ++st_->degenerate_points;
    std::vector<int> key = res.active;
    std::sort(key.begin(), key.end());
    if (auto it = by_key_.find(key); it != by_key_.end()) return it->second;
    Region reg;
    std::vector<int> tags;
    if (!BuildRegion(key, &reg, &tags)) {
      ++st_->rejected_low_dim;
      return -2;
    }
    // A second working set for an already-found region (weakly active rows): reuse it.
    for (size_t r = 0; r < regions_.size(); ++r) {
      if (regions_[r].Violation(reg.center.data()) < -kInsideTol) {
        ++st_->duplicates;
        by_key_[key] = static_cast<int>(r);
        return static_cast<int>(r);
      }
    }
    const int id = static_cast<int>(regions_.size());
    regions_.push_back(std::move(reg));
    tags_.push_back(std::move(tags));
    by_key_[key] = id;
    queue_.push_back(id);
    return id;
  }

  void Drain() {
    const int nx = P_.nx;
    while (!queue_.empty()) {
      const int id = queue_.front();
      queue_.pop_front();
      const Region R = regions_[static_cast<size_t>(id)];
      const std::vector<int> tags = tags_[static_cast<size_t>(id)];
      const int m = static_cast<int>(R.A.rows());
      for (int f = 0; f < m; ++f) {
        if (tags[static_cast<size_t>(f)] == kBoxTag) continue;
        const Eigen::VectorXd af = R.A.row(f).transpose();
        // Chebyshev centre of the facet: rows j ≠ f with the norm of a_j projected on it.
        Eigen::MatrixXd Ac = Eigen::MatrixXd::Zero(m + 2, nx + 1);
        Eigen::VectorXd bc(m + 2);
        int r = 0;
        for (int j = 0; j < m; ++j) {
          if (j == f) continue;
          const Eigen::VectorXd aj = R.A.row(j).transpose();
          Ac.block(r, 0, 1, nx) = aj.transpose();
          Ac(r, nx) = (aj - aj.dot(af) * af).norm();
          bc(r++) = R.b(j);
        }
        Ac.block(r, 0, 1, nx) = af.transpose();
        bc(r++) = R.b(f);
        Ac.block(r, 0, 1, nx) = -af.transpose();
        bc(r++) = -R.b(f);
        Ac(r, nx) = 1.0;
        bc(r++) = 10.0;
        Eigen::VectorXd c = Eigen::VectorXd::Zero(nx + 1);
        c(nx) = 1.0;
        const LpResult fc = Lp(c, Ac, bc);
        if (fc.status != LpResult::kOptimal || fc.y(nx) <= 1e-10) {
          ++st_->unresolved_facets;
          continue;
        }
        const Eigen::VectorXd xc = fc.y.head(nx);
        // Neighbour guess from the active-set update rule across this facet.
        const int tag = tags[static_cast<size_t>(f)];
        std::vector<int> guess = R.active;
        if (tag >= 0) {
          guess.push_back(tag);
        } else {
          guess.erase(std::remove(guess.begin(), guess.end(), -1 - tag), guess.end());
        }
        std::sort(guess.begin(), guess.end());
        const auto git = by_key_.find(guess);
        bool resolved = false;
        double step = opt_.facet_step;
        for (int attempt = 0; attempt < 3 && !resolved; ++attempt, step *= 10.0) {
          const Eigen::VectorXd xn =
              (xc + step * af).cwiseMax(P_.box_lo).cwiseMin(P_.box_hi).eval();
          if (R.Violation(xn.data()) <= 0.0) continue;  // clamped back inside: larger step
          if (git != by_key_.end() &&
              regions_[static_cast<size_t>(git->second)].Violation(xn.data()) <= kInsideTol) {
            resolved = true;
            break;
          }
          const int got = TryAdd(xn);
          if (got == -1) {
            resolved = true;  // infeasible beyond: boundary of the feasible set
          } else if (got >= 0 && regions_[static_cast<size_t>(got)].Violation(xn.data()) <= 1e-7) {
            resolved = true;
          }
        }
        if (!resolved) ++st_->unresolved_facets;
      }
    }
  }

  const MpQp& P_;
  ExploreOptions opt_;
  ExploreStats* st_;
  DenseQp solver_;
  Eigen::MatrixXd Hinv_;
  std::vector<Region> regions_;
  std::vector<std::vector<int>> tags_;
  std::map<std::vector<int>, int> by_key_;
  std::deque<int> queue_;
};

}  // namespace

Partition ExplorePartition(const MpQp& qp, const ExploreOptions& opt, ExploreStats* stats) {
  ExploreStats local;
  Explorer ex(qp, opt, stats ? stats : &local);
  return ex.Run();
}

// ---- Point location ---------------------------------------------------------------------------
int Partition::Locate(const double* x, double tol) const {
  if (!tree.leaf_begin.empty()) {
    int node = tree.root;
    while (node >= 0) {
      const double* a =
          &tree.planes[static_cast<size_t>(tree.node_plane[static_cast<size_t>(node)]) *
                       static_cast<size_t>(nx + 1)];
      double s = 0.0;
      for (int j = 0; j < nx; ++j) s += a[j] * x[j];
      node = s <= a[nx] ? tree.node_left[static_cast<size_t>(node)]
                        : tree.node_right[static_cast<size_t>(node)];
    }
    const int leaf = -1 - node;
    for (int i = tree.leaf_begin[static_cast<size_t>(leaf)];
         i < tree.leaf_begin[static_cast<size_t>(leaf) + 1]; ++i) {
      const int r = tree.leaf_regions[static_cast<size_t>(i)];
      if (regions[static_cast<size_t>(r)].Violation(x) <= tol) return r;
    }
  }
  for (size_t r = 0; r < regions.size(); ++r) {
    if (regions[r].Violation(x) <= tol) return static_cast<int>(r);
  }
  return -1;
}

int Partition::Nearest(const double* x, double* violation) const {
  int best = -1;
  double best_v = std::numeric_limits<double>::infinity();
  for (size_t r = 0; r < regions.size(); ++r) {
    const double v = regions[r].Violation(x);
    if (v < best_v) {
      best_v = v;
      best = static_cast<int>(r);
    }
  }
  if (violation) *violation = best_v;
  return best;
}

int BuildSearchTree(Partition* part) {
  const int nx = part->nx;
  const int R = static_cast<int>(part->regions.size());
  SearchTree& T = part->tree;
  T = SearchTree{};
  T.nx = nx;
  int lps = 0;
  // Distinct hyperplanes (orientation: first non-zero coefficient positive).
  std::map<std::vector<long long>, int> index;
  std::vector<std::vector<std::pair<int, signed char>>> own(static_cast<size_t>(R));
  for (int r = 0; r < R; ++r) {
    const Region& reg = part->regions[static_cast<size_t>(r)];
    for (int i = 0; i < reg.A.rows(); ++i) {
      Eigen::VectorXd a = reg.A.row(i).transpose();
      double b = reg.b(i);
      int d = 0;
      while (d < nx && std::abs(a(d)) < 1e-12) ++d;
      signed char side = -1;
      if (d < nx && a(d) < 0) {
        a = -a;
        b = -b;
        side = 1;
      }
      std::vector<long long> key(static_cast<size_t>(nx + 1));
      for (int j = 0; j < nx; ++j) key[static_cast<size_t>(j)] = std::llround(a(j) * 1e9);
      key[static_cast<size_t>(nx)] = std::llround(b * 1e9);
      auto [it, inserted] = index.emplace(key, static_cast<int>(T.planes.size()) / (nx + 1));
      if (inserted) {
        for (int j = 0; j < nx; ++j) T.planes.push_back(a(j));
        T.planes.push_back(b);
      }
      own[static_cast<size_t>(r)].push_back({it->second, side});
    }
  }
  const int P = static_cast<int>(T.planes.size()) / (nx + 1);
  std::vector<signed char> cache(static_cast<size_t>(R) * static_cast<size_t>(P), 2);
  for (int r = 0; r < R; ++r) {
    for (auto [p, side] : own[static_cast<size_t>(r)]) {
      cache[static_cast<size_t>(r) * static_cast<size_t>(P) + static_cast<size_t>(p)] = side;
    }
  }
  // Side of region r w.r.t. plane p: −1 (in aᵀx ≤ b), +1 (in aᵀx ≥ b), 0 (cut).
  auto side_of = [&](int r, int p) -> int {
    signed char& c =
        cache[static_cast<size_t>(r) * static_cast<size_t>(P) + static_cast<size_t>(p)];
    if (c != 2) return c;
    const Region& reg = part->regions[static_cast<size_t>(r)];
    const double* a = &T.planes[static_cast<size_t>(p) * static_cast<size_t>(nx + 1)];
    double mx = 0.0, mn = 0.0;
    for (int j = 0; j < nx; ++j) {
      mx += std::max(a[j] * reg.lo(j), a[j] * reg.hi(j));
      mn += std::min(a[j] * reg.lo(j), a[j] * reg.hi(j));
    }
    const double b = a[nx];
    if (mx <= b + kInsideTol) return c = -1;
    if (mn >= b - kInsideTol) return c = 1;
    const Eigen::Map<const Eigen::VectorXd> av(a, nx);
    const Eigen::MatrixXd A = reg.A;
    lps += 2;
    const LpResult up = SolveLp(av, A, reg.b);
    if (up.status == LpResult::kOptimal && up.value <= b + kInsideTol) return c = -1;
    const LpResult dn = SolveLp(-av, A, reg.b);
    if (dn.status == LpResult::kOptimal && -dn.value >= b - kInsideTol) return c = 1;
    return c = 0;
  };
  std::vector<int> stamp(static_cast<size_t>(P), -1);
  int stamp_id = 0;
  std::function<int(const std::vector<int>&, int)> build = [&](const std::vector<int>& set,
                                                               int depth) -> int {
    T.depth = std::max(T.depth, depth);
    auto make_leaf = [&]() {
      const int leaf = static_cast<int>(T.leaf_begin.size());
      T.leaf_begin.push_back(static_cast<int>(T.leaf_regions.size()));
      T.leaf_regions.insert(T.leaf_regions.end(), set.begin(), set.end());
      return -1 - leaf;
    };
    if (set.size() <= 1 || depth >= 64) return make_leaf();
    // Candidate planes: the facets of the regions in the set; best = most balanced split.
    const int sid = stamp_id++;
    int best = -1;
    size_t best_max = set.size(), best_sum = 2 * set.size();
    for (int r : set) {
      for (auto [p, side] : own[static_cast<size_t>(r)]) {
        (void)side;
        if (stamp[static_cast<size_t>(p)] == sid) continue;
        stamp[static_cast<size_t>(p)] = sid;
        size_t nl = 0, nr = 0;
        for (int q : set) {
          const int s = side_of(q, p);
          nl += s <= 0 ? 1 : 0;
          nr += s >= 0 ? 1 : 0;
        }
        const size_t mx = std::max(nl, nr);
        if (mx < best_max || (mx == best_max && best >= 0 && nl + nr < best_sum)) {
          best = p;
          best_max = mx;
          best_sum = nl + nr;
        }
      }
    }
    if (best < 0) return make_leaf();
    std::vector<int> left, right;
    for (int q : set) {
      const int s = side_of(q, best);
      if (s <= 0) left.push_back(q);
      if (s >= 0) right.push_back(q);
    }
    const int node = static_cast<int>(T.node_plane.size());
    T.node_plane.push_back(best);
    T.node_left.push_back(0);
    T.node_right.push_back(0);
    const int l = build(left, depth + 1);
    const int rr = build(right, depth + 1);
    T.node_left[static_cast<size_t>(node)] = l;
    T.node_right[static_cast<size_t>(node)] = rr;
    return node;
  };
  std::vector<int> all(static_cast<size_t>(R));
  for (int r = 0; r < R; ++r) all[static_cast<size_t>(r)] = r;
  T.root = build(all, 0);
  T.leaf_begin.push_back(static_cast<int>(T.leaf_regions.size()));
  return lps;
}

}  // namespace ibvs::empc
