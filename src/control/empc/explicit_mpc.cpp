#include "control/empc/explicit_mpc.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>
#include <stdexcept>

namespace ibvs::empc {
namespace {

constexpr const char* kMagic = "IBVS-EXPLICIT-MPC";
constexpr int kVersion = 1;

std::string Num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%.17g", v);
  return buf;
}

template <typename V>
std::string Vec(const V& v) {
  std::string s;
  for (int i = 0; i < v.size(); ++i) s += (i ? " " : "") + Num(v(i));
  return s;
}

std::uint64_t Fnv1a64(const std::string& data) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : data) {
    h ^= c;
    h *= 0x100000001b3ull;
  }
  return h;
}

LinearMpc MakeMpc(const EmpcSettings& s, int axis) {
  LinearMpc mpc;
  mpc.N = s.N;
  mpc.constrain_terminal_state = s.constrain_terminal_state;
  const Vector6d lo = s.x_min - s.x_ref, hi = s.x_max - s.x_ref;
  if (axis < 0) {
    mpc.A = Eigen::MatrixXd::Identity(6, 6);
    mpc.A.block(0, 3, 3, 3) = -(s.T_s / s.z_star_m) * Eigen::Matrix3d::Identity();
    mpc.B = Eigen::MatrixXd::Zero(6, 3);
    mpc.B.block(3, 0, 3, 3) = s.T_s * Eigen::Matrix3d::Identity();
    mpc.q_diag = s.q_diag;
    mpc.r_diag = s.r_diag;
    mpc.x_min = lo;
    mpc.x_max = hi;
    mpc.u_min = s.u_min;
    mpc.u_max = s.u_max;
  } else {
    const int i = axis, v = 3 + axis;
    mpc.A.resize(2, 2);
    mpc.A << 1.0, -s.T_s / s.z_star_m, 0.0, 1.0;
    mpc.B.resize(2, 1);
    mpc.B << 0.0, s.T_s;
    mpc.q_diag = Eigen::Vector2d(s.q_diag(i), s.q_diag(v));
    mpc.r_diag = Eigen::VectorXd::Constant(1, s.r_diag(i));
    mpc.x_min = Eigen::Vector2d(lo(i), lo(v));
    mpc.x_max = Eigen::Vector2d(hi(i), hi(v));
    mpc.u_min = Eigen::VectorXd::Constant(1, s.u_min(i));
    mpc.u_max = Eigen::VectorXd::Constant(1, s.u_max(i));
  }
  mpc.p_diag = s.penalize_terminal_state ? mpc.q_diag : Eigen::VectorXd::Zero(mpc.q_diag.size());
  return mpc;
}

void Validate(const EmpcSettings& s) {
  auto fail = [](const std::string& m) { throw std::invalid_argument("EmpcSettings: " + m); };
  if (!(s.T_s > 0)) fail("T_s must be > 0");
  if (s.N < 1 || s.N > 50) fail("N must be in [1, 50]");
  if (!(s.z_star_m > 0)) fail("z_star_m must be > 0");
  if ((s.r_diag.array() <= 0).any()) fail("r_diag must be > 0 (H positive definite)");
  if ((s.q_diag.array() < 0).any()) fail("q_diag must be ≥ 0");
  if (!(s.x_min.array() < s.x_ref.array()).all() || !(s.x_ref.array() < s.x_max.array()).all()) {
    fail("x_ref must lie strictly inside [x_min, x_max]");
  }
  if (!(s.u_min.array() < 0).all() || !(s.u_max.array() > 0).all()) {
    fail("u = 0 must lie strictly inside [u_min, u_max]");
  }
  if (s.x_ref(3) != 0 || s.x_ref(4) != 0 || s.x_ref(5) != 0) {
    fail("x_ref velocities must be 0 (the reference must be an equilibrium of (3.30))");
  }
  if (!(s.x_min.allFinite() && s.x_max.allFinite())) fail("state bounds must be finite (box)");
}

}  // namespace

std::string EmpcSettings::ToText() const {
  std::ostringstream o;
  o << "T_s " << Num(T_s) << "\n"
    << "N " << N << "\n"
    << "z_star_m " << Num(z_star_m) << "\n"
    << "q_diag " << Vec(q_diag) << "\n"
    << "r_diag " << Vec(r_diag) << "\n"
    << "x_ref " << Vec(x_ref) << "\n"
    << "penalize_terminal_state " << (penalize_terminal_state ? 1 : 0) << "\n"
    << "x_min " << Vec(x_min) << "\n"
    << "x_max " << Vec(x_max) << "\n"
    << "u_min " << Vec(u_min) << "\n"
    << "u_max " << Vec(u_max) << "\n"
    << "constrain_terminal_state " << (constrain_terminal_state ? 1 : 0) << "\n"
    << "min_region_radius " << Num(min_region_radius) << "\n"
    << "facet_step " << Num(facet_step) << "\n"
    << "coverage_samples " << coverage_samples << "\n";
  return o.str();
}

MpQp BuildMpQp(const EmpcSettings& settings, int axis) {
  Validate(settings);
  return Condense(MakeMpc(settings, axis));
}

ExplicitController::ExplicitController(EmpcSettings settings, EmpcForm form,
                                       std::vector<Partition> parts)
    : settings_(std::move(settings)), form_(form), parts_(std::move(parts)) {}

long long ExplicitController::region_count() const {
  if (parts_.empty()) return 0;
  long long n = 1;
  for (const Partition& p : parts_) n *= static_cast<long long>(p.regions.size());
  return n;
}

EmpcEval ExplicitController::Evaluate(const Vector6d& x) const {
  EmpcEval out;
  if (!x.allFinite() || parts_.empty()) return out;  // kInvalidInput, u0 = 0
  const Vector6d xt = x - settings_.x_ref;
  out.status = EmpcEval::kInside;
  auto eval_part = [&](const Partition& p, const double* xp, double* u, int* region) {
    int r = p.Locate(xp);
    if (r < 0) {
      double viol = 0.0;
      r = p.Nearest(xp, &viol);
      out.status = EmpcEval::kOutsideNearest;
      out.violation = std::max(out.violation, viol);
    }
    const Region& reg = p.regions[static_cast<size_t>(r)];
    for (int i = 0; i < p.nu; ++i) {
      double s = reg.k(i);
      for (int j = 0; j < p.nx; ++j) s += reg.K(i, j) * xp[j];
      u[i] = s;
    }
    *region = r;
  };
  if (form_ == EmpcForm::kJoint) {
    eval_part(parts_[0], xt.data(), out.u0.data(), &out.region);
  } else {
    int code = 0, mult = 1;
    for (int a = 0; a < 3; ++a) {
      const double xa[2] = {xt(a), xt(3 + a)};
      int r = 0;
      eval_part(parts_[static_cast<size_t>(a)], xa, &out.u0(a), &r);
      code += mult * r;
      mult *= static_cast<int>(parts_[static_cast<size_t>(a)].regions.size());
    }
    out.region = code;
  }
  if (out.status == EmpcEval::kOutsideNearest) {
    out.u0 = out.u0.cwiseMax(settings_.u_min).cwiseMin(settings_.u_max);
  }
  return out;
}

ExplicitController BuildExplicitController(const EmpcSettings& settings, EmpcForm form,
                                           BuildReport* report) {
  Validate(settings);
  BuildReport local;
  BuildReport& rep = report ? *report : local;
  rep = BuildReport{};
  rep.form = form;
  std::vector<Partition> parts;
  const int n_parts = form == EmpcForm::kJoint ? 1 : 3;
  for (int p = 0; p < n_parts; ++p) {
    const int axis = form == EmpcForm::kJoint ? -1 : p;
    const MpQp qp = BuildMpQp(settings, axis);
    ExploreOptions opt;
    opt.min_radius = settings.min_region_radius;
    opt.facet_step = settings.facet_step;
    opt.coverage_samples = settings.coverage_samples;
    opt.seed = 12345 + static_cast<std::uint64_t>(p);
    ExploreStats st;
    Partition part = ExplorePartition(qp, opt, &st);
    const auto t0 = std::chrono::steady_clock::now();
    rep.tree_lps.push_back(BuildSearchTree(&part));
    rep.tree_seconds +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    rep.tree_depth.push_back(part.tree.depth);
    rep.explore_seconds += st.seconds;
    rep.explore.push_back(st);
    rep.region_counts.push_back(static_cast<int>(part.regions.size()));
    parts.push_back(std::move(part));
  }
  ExplicitController ctrl(settings, form, std::move(parts));
  rep.joint_region_count = ctrl.region_count();
  return ctrl;
}

// ---- File format ------------------------------------------------------------------------------
// Header (text lines):
//   IBVS-EXPLICIT-MPC
//   version 1
//   payload_bytes <n>
//   checksum_fnv1a64 <16 hex digits of the payload's FNV-1a 64>
// then exactly <n> payload bytes:
//   settings / <EmpcSettings::ToText() lines> / end_settings
//   form joint|separated
//   partitions <P>
//   per partition: partition <nx> <nu> <regions>
//     per region: region <rows> <n_active> <radius> / active … / center … / lo … / hi … /
//                 <rows> lines "a_1 … a_nx b" / <nu> lines "K_1 … K_nx k"
//     tree <planes> <nodes> <leaves> <leaf_entries> <root> <depth> / plane lines /
//          node lines "plane left right" / leaf_begin line / leaf_regions line
//   end
void SaveExplicitController(const ExplicitController& c, const std::string& path) {
  std::ostringstream o;
  o << "settings\n" << c.settings().ToText() << "end_settings\n";
  o << "form " << (c.form() == EmpcForm::kJoint ? "joint" : "separated") << "\n";
  o << "partitions " << c.partitions().size() << "\n";
  for (const Partition& p : c.partitions()) {
    o << "partition " << p.nx << " " << p.nu << " " << p.regions.size() << "\n";
    for (const Region& r : p.regions) {
      o << "region " << r.A.rows() << " " << r.active.size() << " " << Num(r.radius) << "\n";
      o << "active";
      for (int a : r.active) o << " " << a;
      o << "\ncenter " << Vec(r.center) << "\nlo " << Vec(r.lo) << "\nhi " << Vec(r.hi) << "\n";
      for (int i = 0; i < r.A.rows(); ++i) {
        o << Vec(r.A.row(i)) << " " << Num(r.b(i)) << "\n";
      }
      for (int i = 0; i < r.K.rows(); ++i) o << Vec(r.K.row(i)) << " " << Num(r.k(i)) << "\n";
    }
    const SearchTree& t = p.tree;
    const size_t planes = t.planes.size() / static_cast<size_t>(p.nx + 1);
    o << "tree " << planes << " " << t.node_plane.size() << " "
      << (t.leaf_begin.empty() ? 0 : t.leaf_begin.size() - 1) << " " << t.leaf_regions.size() << " "
      << t.root << " " << t.depth << "\n";
    for (size_t i = 0; i < planes; ++i) {
      for (int j = 0; j <= p.nx; ++j) {
        o << (j ? " " : "")
          << Num(t.planes[i * static_cast<size_t>(p.nx + 1) + static_cast<size_t>(j)]);
      }
      o << "\n";
    }
    for (size_t i = 0; i < t.node_plane.size(); ++i) {
      o << t.node_plane[i] << " " << t.node_left[i] << " " << t.node_right[i] << "\n";
    }
    o << "leaf_begin";
    for (int v : t.leaf_begin) o << " " << v;
    o << "\nleaf_regions";
    for (int v : t.leaf_regions) o << " " << v;
    o << "\n";
  }
  o << "end\n";
  const std::string payload = o.str();
  char sum[32];
  std::snprintf(sum, sizeof(sum), "%016llx", static_cast<unsigned long long>(Fnv1a64(payload)));
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  if (!f)
    throw std::runtime_error("SaveExplicitController: cannot open '" + path + "' for writing");
  f << kMagic << "\nversion " << kVersion << "\npayload_bytes " << payload.size()
    << "\nchecksum_fnv1a64 " << sum << "\n"
    << payload;
  f.flush();
  if (!f) throw std::runtime_error("SaveExplicitController: write to '" + path + "' failed");
}

namespace {

// Token reader over the payload; every failure names the file and what was expected.
class Reader {
 public:
  Reader(const std::string& text, const std::string& path) : in_(text), path_(path) {}
  [[noreturn]] void Fail(const std::string& what) const {
    throw std::runtime_error("LoadExplicitController: '" + path_ + "': malformed payload: " + what);
  }
  void Expect(const std::string& word) {
    std::string w;
    if (!(in_ >> w) || w != word) Fail("expected '" + word + "', found '" + w + "'");
  }
  template <typename T>
  T Get(const char* what) {
    T v{};
    if (!(in_ >> v)) Fail(std::string("expected a number (") + what + ")");
    return v;
  }
  double Real(const char* what) {
    std::string w;
    if (!(in_ >> w)) Fail(std::string("expected a number (") + what + ")");
    char* end = nullptr;
    const double v = std::strtod(w.c_str(), &end);
    if (end == w.c_str() || *end != '\0' || !std::isfinite(v)) {
      Fail(std::string("bad number '") + w + "' (" + what + ")");
    }
    return v;
  }
  int Count(const char* what, long long max) {
    const long long v = Get<long long>(what);
    if (v < 0 || v > max) Fail(std::string("count out of range (") + what + ")");
    return static_cast<int>(v);
  }
  /// Fails unless `items` numbers can still follow (each takes ≥ 2 characters), so that a
  /// corrupt count cannot make the reader allocate far more than the file holds.
  void Fits(std::size_t items, const char* what) {
    if (items > static_cast<std::size_t>(in_.rdbuf()->in_avail()) / 2) {
      Fail(std::string("count larger than the rest of the file (") + what + ")");
    }
  }
  std::istringstream& in() { return in_; }

 private:
  std::istringstream in_;
  std::string path_;
};

}  // namespace

ExplicitController LoadExplicitController(const std::string& path, const EmpcSettings& expected) {
  const std::string where = "LoadExplicitController: '" + path + "': ";
  std::ifstream f(path, std::ios::binary);
  if (!f) throw std::runtime_error(where + "cannot open file");
  const std::string data((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  // Header: four lines.
  size_t pos = 0;
  auto line = [&](const char* what) {
    const size_t nl = data.find('\n', pos);
    if (nl == std::string::npos)
      throw std::runtime_error(where + "truncated header (" + what + ")");
    std::string l = data.substr(pos, nl - pos);
    pos = nl + 1;
    return l;
  };
  if (line("magic") != kMagic) {
    throw std::runtime_error(where + "not an explicit MPC controller file (bad magic line)");
  }
  const std::string ver = line("version");
  if (ver != "version " + std::to_string(kVersion)) {
    throw std::runtime_error(where + "unsupported format '" + ver + "' (expected version " +
                             std::to_string(kVersion) + ")");
  }
  const std::string bytes_line = line("payload_bytes");
  const std::string sum_line = line("checksum");
  unsigned long long bytes = 0, sum = 0;
  if (std::sscanf(bytes_line.c_str(), "payload_bytes %llu", &bytes) != 1) {
    throw std::runtime_error(where + "bad header line '" + bytes_line + "'");
  }
  if (std::sscanf(sum_line.c_str(), "checksum_fnv1a64 %llx", &sum) != 1) {
    throw std::runtime_error(where + "bad header line '" + sum_line + "'");
  }
  const size_t have = data.size() - pos;
  if (have < bytes) {
    throw std::runtime_error(where + "truncated: payload has " + std::to_string(have) +
                             " bytes, header says " + std::to_string(bytes));
  }
  if (have > bytes) {
    throw std::runtime_error(where + "trailing data: payload has " + std::to_string(have) +
                             " bytes, header says " + std::to_string(bytes));
  }
  const std::string payload = data.substr(pos);
  if (Fnv1a64(payload) != sum) {
    throw std::runtime_error(where + "checksum mismatch (file is corrupt)");
  }
  // Settings: must equal the expected ones exactly.
  const size_t s0 = payload.find("settings\n");
  const size_t s1 = payload.find("end_settings\n");
  if (s0 != 0 || s1 == std::string::npos) throw std::runtime_error(where + "no settings block");
  const std::string file_settings = payload.substr(9, s1 - 9);
  const std::string want = expected.ToText();
  if (file_settings != want) {
    std::istringstream a(file_settings), b(want);
    std::string la, lb, diff;
    while (true) {
      const bool ga = static_cast<bool>(std::getline(a, la));
      const bool gb = static_cast<bool>(std::getline(b, lb));
      if (!ga && !gb) break;
      if (la != lb || ga != gb) {
        diff += (diff.empty() ? "" : "; ") + std::string("file '") + (ga ? la : "") +
                "' vs expected '" + (gb ? lb : "") + "'";
      }
      if (!ga) la.clear();
      if (!gb) lb.clear();
    }
    throw std::runtime_error(where + "built from different settings: " + diff);
  }
  Reader r(payload.substr(s1 + 13), path);
  r.Expect("form");
  std::string form_word;
  r.in() >> form_word;
  EmpcForm form;
  if (form_word == "joint") {
    form = EmpcForm::kJoint;
  } else if (form_word == "separated") {
    form = EmpcForm::kSeparated;
  } else {
    r.Fail("unknown form '" + form_word + "'");
  }
  r.Expect("partitions");
  const int n_parts = r.Count("partitions", 3);
  if (n_parts != (form == EmpcForm::kJoint ? 1 : 3))
    r.Fail("partition count does not fit the form");
  std::vector<Partition> parts(static_cast<size_t>(n_parts));
  for (Partition& p : parts) {
    r.Expect("partition");
    p.nx = r.Count("nx", 6);
    p.nu = r.Count("nu", 3);
    const int expect_nx = form == EmpcForm::kJoint ? 6 : 2;
    if (p.nx != expect_nx || p.nu != expect_nx / 2)
      r.Fail("partition dimensions do not fit the form");
    const int n_regions = r.Count("regions", 10000000);
    r.Fits(static_cast<size_t>(n_regions), "regions");
    p.regions.resize(static_cast<size_t>(n_regions));
    for (Region& g : p.regions) {
      r.Expect("region");
      const int rows = r.Count("rows", 100000);
      const int n_active = r.Count("active", 100000);
      g.radius = r.Real("radius");
      r.Fits(
          static_cast<size_t>(n_active) + static_cast<size_t>(rows) * static_cast<size_t>(p.nx + 1),
          "region rows");
      r.Expect("active");
      g.active.resize(static_cast<size_t>(n_active));
      for (int& a : g.active) a = r.Count("active index", 100000);
      auto vec = [&](const char* name, Eigen::VectorXd* v) {
        r.Expect(name);
        v->resize(p.nx);
        for (int j = 0; j < p.nx; ++j) (*v)(j) = r.Real(name);
      };
      vec("center", &g.center);
      vec("lo", &g.lo);
      vec("hi", &g.hi);
      g.A.resize(rows, p.nx);
      g.b.resize(rows);
      for (int i = 0; i < rows; ++i) {
        for (int j = 0; j < p.nx; ++j) g.A(i, j) = r.Real("region row");
        g.b(i) = r.Real("region rhs");
      }
      g.K.resize(p.nu, p.nx);
      g.k.resize(p.nu);
      for (int i = 0; i < p.nu; ++i) {
        for (int j = 0; j < p.nx; ++j) g.K(i, j) = r.Real("law gain");
        g.k(i) = r.Real("law offset");
      }
    }
    SearchTree& t = p.tree;
    t.nx = p.nx;
    r.Expect("tree");
    const int planes = r.Count("planes", 10000000);
    const int nodes = r.Count("nodes", 100000000);
    const int leaves = r.Count("leaves", 100000000);
    const int entries = r.Count("leaf entries", 1000000000);
    t.root = r.Get<int>("root");
    t.depth = r.Count("depth", 1000);
    r.Fits(static_cast<size_t>(planes) * static_cast<size_t>(p.nx + 1) +
               3 * static_cast<size_t>(nodes) + static_cast<size_t>(leaves) + 1 +
               static_cast<size_t>(entries),
           "tree");
    t.planes.resize(static_cast<size_t>(planes) * static_cast<size_t>(p.nx + 1));
    for (double& v : t.planes) v = r.Real("plane");
    t.node_plane.resize(static_cast<size_t>(nodes));
    t.node_left.resize(static_cast<size_t>(nodes));
    t.node_right.resize(static_cast<size_t>(nodes));
    // Nodes are stored in pre-order (children after their parent): anything else is corrupt
    // and could make the tree descent of Locate() loop forever.
    auto child_ok = [&](int c, int parent) {
      return (c > parent && c < nodes) || (c < 0 && -1 - c < leaves);
    };
    for (int i = 0; i < nodes; ++i) {
      t.node_plane[static_cast<size_t>(i)] = r.Count("node plane", planes - 1);
      t.node_left[static_cast<size_t>(i)] = r.Get<int>("node child");
      t.node_right[static_cast<size_t>(i)] = r.Get<int>("node child");
      if (!child_ok(t.node_left[static_cast<size_t>(i)], i) ||
          !child_ok(t.node_right[static_cast<size_t>(i)], i)) {
        r.Fail("tree child index out of range");
      }
    }
    if (!child_ok(t.root, -1)) r.Fail("tree root out of range");
    r.Expect("leaf_begin");
    t.leaf_begin.resize(static_cast<size_t>(leaves) + 1);
    for (int& v : t.leaf_begin) v = r.Count("leaf begin", entries);
    r.Expect("leaf_regions");
    t.leaf_regions.resize(static_cast<size_t>(entries));
    for (int& v : t.leaf_regions) v = r.Count("leaf region", n_regions - 1);
    for (int i = 0; i < leaves; ++i) {
      if (t.leaf_begin[static_cast<size_t>(i)] > t.leaf_begin[static_cast<size_t>(i) + 1]) {
        r.Fail("leaf offsets not increasing");
      }
    }
    if (n_regions == 0) r.Fail("partition without regions");
  }
  r.Expect("end");
  return ExplicitController(expected, form, std::move(parts));
}

// ---- Online reference -------------------------------------------------------------------------
OnlineMpc::OnlineMpc(const EmpcSettings& settings)
    : qp_(BuildMpQp(settings, -1)),
      solver_(qp_.H),
      u_min_(settings.u_min),
      u_max_(settings.u_max),
      x_ref_(settings.x_ref) {}

bool OnlineMpc::Solve(const Vector6d& x, Eigen::Vector3d* u0, Eigen::VectorXd* U) const {
  const Eigen::VectorXd xt = x - x_ref_;
  const QpResult res = solver_.Solve(qp_.F.transpose() * xt, qp_.G, qp_.w + qp_.S * xt);
  if (res.status != QpResult::kOptimal) return false;
  if (u0) *u0 = res.U.head(3);
  if (U) *U = res.U;
  return true;
}

}  // namespace ibvs::empc
