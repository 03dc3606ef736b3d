// Explicit MPC (§3.6, (3.30), settings of §3.8.4): region counts, equality with the online QP,
// joint vs separated form, controller files, outside-set behaviour and the closed loop.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <iterator>
#include <random>
#include <set>

#include "control/empc/explicit_mpc.hpp"

namespace ibvs::empc {
namespace {

constexpr double kLawTol = 1e-6;  // |u0_explicit − u0_QP|: the verification tolerance

// Built once: the separated form takes milliseconds, the joint 6-D one a few seconds.
const ExplicitController& Separated() {
  static const ExplicitController c = BuildExplicitController(EmpcSettings{}, EmpcForm::kSeparated);
  return c;
}
const ExplicitController& Joint() {
  static BuildReport report;
  static const ExplicitController c =
      BuildExplicitController(EmpcSettings{}, EmpcForm::kJoint, &report);
  return c;
}

std::string TempPath(const std::string& name) {
  return ::testing::TempDir() + "/empc_" + name + ".txt";
}
std::string ReadAll(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}
void WriteAll(const std::string& path, const std::string& data) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f << data;
}

// Uniform samples of the state box, kept when the online QP is feasible there.
std::vector<Vector6d> FeasibleStates(const EmpcSettings& s, int count, unsigned seed) {
  const OnlineMpc online(s);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::vector<Vector6d> out;
  while (static_cast<int>(out.size()) < count) {
    Vector6d x;
    for (int i = 0; i < 6; ++i) x(i) = s.x_min(i) + (s.x_max(i) - s.x_min(i)) * u01(rng);
    Eigen::Vector3d u;
    if (online.Solve(x, &u)) out.push_back(x);
  }
  return out;
}

TEST(EmpcRegions, CountsReproduceThesis3825) {
  BuildReport rep;
  const ExplicitController c = BuildExplicitController(EmpcSettings{}, EmpcForm::kSeparated, &rep);
  EXPECT_EQ(rep.region_counts, (std::vector<int>{15, 15, 17}));
  EXPECT_EQ(c.region_count(), 3825);
  for (const ExploreStats& st : rep.explore) {
    EXPECT_EQ(st.unresolved_facets, 0);
    EXPECT_EQ(st.coverage_new_regions, 0);  // facet crossing alone found every region
  }
  EXPECT_EQ(Joint().region_count(), 3825);  // the 6-D exploration: the product of the three
  // With the terminal weight Q on x_N the asymmetric s3 subproblem has two more regions.
  EmpcSettings terminal;
  terminal.penalize_terminal_state = true;
  BuildReport rep_t;
  BuildExplicitController(terminal, EmpcForm::kSeparated, &rep_t);
  EXPECT_EQ(rep_t.region_counts, (std::vector<int>{15, 15, 19}));
}

TEST(EmpcCondensing, ObjectiveEqualsSimulatedCost) {
  for (bool terminal : {false, true}) {
    EmpcSettings s;
    s.penalize_terminal_state = terminal;
    const MpQp qp = BuildMpQp(s, -1);
    std::mt19937 rng(11);
    std::normal_distribution<double> n01;
    for (int trial = 0; trial < 5; ++trial) {
      const Vector6d xt = Vector6d::NullaryExpr([&]() { return n01(rng); });
      const Eigen::VectorXd U = Eigen::VectorXd::NullaryExpr(3 * s.N, [&]() { return n01(rng); });
      // Direct simulation of (3.30) and the stated cost.
      Vector6d x = xt;
      double J = 0.0, Jx0 = xt.dot(s.q_diag.asDiagonal() * xt);
      for (int j = 0; j < s.N; ++j) {
        const Eigen::Vector3d u = U.segment<3>(3 * j);
        J += u.dot(s.r_diag.asDiagonal() * u);
        x.head<3>() -= s.T_s / s.z_star_m * x.tail<3>();
        x.tail<3>() += s.T_s * u;
        if (j < s.N - 1 || terminal) J += x.dot(s.q_diag.asDiagonal() * x);
      }
      // ½UᵀHU + xᵀFU + const: compare differences to U = 0 (removes the constant).
      Vector6d x0 = xt;
      double J0 = 0.0;
      for (int j = 0; j < s.N; ++j) {
        x0.head<3>() -= s.T_s / s.z_star_m * x0.tail<3>();
        if (j < s.N - 1 || terminal) J0 += x0.dot(s.q_diag.asDiagonal() * x0);
      }
      const double quad = 0.5 * U.dot(qp.H * U) + xt.dot(qp.F * U);
      EXPECT_NEAR(quad, J - J0, 1e-9 * (1 + std::abs(J))) << terminal;
      (void)Jx0;
    }
  }
}

TEST(EmpcVerification, SeparatedLawEqualsOnlineQpAt10000States) {
  const EmpcSettings s;
  const OnlineMpc online(s);
  double max_diff = 0.0;
  for (const Vector6d& x : FeasibleStates(s, 10000, 1)) {
    Eigen::Vector3d u_qp;
    ASSERT_TRUE(online.Solve(x, &u_qp));
    const EmpcEval e = Separated().Evaluate(x);
    ASSERT_EQ(e.status, EmpcEval::kInside) << x.transpose();
    max_diff = std::max(max_diff, (e.u0 - u_qp).cwiseAbs().maxCoeff());
  }
  std::printf("[ info     ] separated: max |u0 - u0_qp| = %.3g over 10000 states\n", max_diff);
  EXPECT_LE(max_diff, kLawTol);
}

TEST(EmpcVerification, JointLawEqualsOnlineQpAndSeparatedAt10000States) {
  const EmpcSettings s;
  const OnlineMpc online(s);
  double max_diff = 0.0, max_sep = 0.0;
  for (const Vector6d& x : FeasibleStates(s, 10000, 2)) {
    Eigen::Vector3d u_qp;
    ASSERT_TRUE(online.Solve(x, &u_qp));
    const EmpcEval e = Joint().Evaluate(x);
    ASSERT_EQ(e.status, EmpcEval::kInside) << x.transpose();
    max_diff = std::max(max_diff, (e.u0 - u_qp).cwiseAbs().maxCoeff());
    max_sep = std::max(max_sep, (e.u0 - Separated().Evaluate(x).u0).cwiseAbs().maxCoeff());
  }
  std::printf("[ info     ] joint: max |u0 - u0_qp| = %.3g, max |u0 - u0_separated| = %.3g\n",
              max_diff, max_sep);
  EXPECT_LE(max_diff, kLawTol);
  EXPECT_LE(max_sep, 1e-9);
}

TEST(EmpcVerification, RegionsDoNotOverlapAndActiveSetsAreDistinct) {
  for (const Partition& p : Separated().partitions()) {
    std::set<std::vector<int>> keys;
    for (const Region& r : p.regions) {
      EXPECT_TRUE(keys.insert(r.active).second);
      EXPECT_LT(r.Violation(r.center.data()), -0.5 * r.radius);
      for (const Region& q : p.regions) {
        if (&q != &r) {
          EXPECT_GT(q.Violation(r.center.data()), 1e-9);  // centres are exclusive
        }
      }
    }
  }
}

// LICQ failure: every constraint row duplicated (and one dependent row per pair) gives the same
// partition and law; the working sets stay linearly independent.
TEST(EmpcVerification, DuplicatedConstraintsGiveTheSamePartition) {
  const EmpcSettings s;
  const MpQp base = BuildMpQp(s, 2);
  MpQp dup = base;
  const int m = static_cast<int>(base.G.rows());
  dup.G.resize(2 * m, base.nU);
  dup.S.resize(2 * m, base.nx);
  dup.w.resize(2 * m);
  dup.G << base.G, 2.0 * base.G;
  dup.S << base.S, 2.0 * base.S;
  dup.w << base.w, 2.0 * base.w;
  ExploreOptions opt;
  opt.coverage_samples = 500;
  ExploreStats st_base, st_dup;
  const Partition pb = ExplorePartition(base, opt, &st_base);
  const Partition pd = ExplorePartition(dup, opt, &st_dup);
  EXPECT_EQ(pd.regions.size(), pb.regions.size());
  EXPECT_GT(st_dup.degenerate_points, 0);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  for (int i = 0; i < 2000; ++i) {
    const double x[2] = {base.box_lo(0) + (base.box_hi(0) - base.box_lo(0)) * u01(rng),
                         base.box_lo(1) + (base.box_hi(1) - base.box_lo(1)) * u01(rng)};
    const int rb = pb.Locate(x), rd = pd.Locate(x);
    ASSERT_EQ(rb < 0, rd < 0);
    if (rb < 0) continue;
    const Region& a = pb.regions[static_cast<size_t>(rb)];
    const Region& b = pd.regions[static_cast<size_t>(rd)];
    EXPECT_NEAR(a.K.row(0).dot(Eigen::Vector2d(x[0], x[1])) + a.k(0),
                b.K.row(0).dot(Eigen::Vector2d(x[0], x[1])) + b.k(0), 1e-9);
  }
}

TEST(EmpcFile, RoundTripIsExactAndDeterministic) {
  for (EmpcForm form : {EmpcForm::kSeparated, EmpcForm::kJoint}) {
    const ExplicitController& c = form == EmpcForm::kJoint ? Joint() : Separated();
    const std::string path = TempPath(form == EmpcForm::kJoint ? "joint" : "sep");
    SaveExplicitController(c, path);
    const ExplicitController back = LoadExplicitController(path, EmpcSettings{});
    EXPECT_EQ(back.region_count(), c.region_count());
    for (const Vector6d& x : FeasibleStates(EmpcSettings{}, 300, 9)) {
      const EmpcEval a = c.Evaluate(x), b = back.Evaluate(x);
      EXPECT_EQ(a.region, b.region);
      EXPECT_EQ(a.u0, b.u0);  // exact: 17 significant digits round-trip
    }
    const std::string path2 = TempPath("again");
    SaveExplicitController(back, path2);
    EXPECT_EQ(ReadAll(path), ReadAll(path2));
  }
  // A fresh build of the same settings writes the same bytes.
  const std::string p1 = TempPath("build1"), p2 = TempPath("build2");
  SaveExplicitController(Separated(), p1);
  SaveExplicitController(BuildExplicitController(EmpcSettings{}, EmpcForm::kSeparated), p2);
  EXPECT_EQ(ReadAll(p1), ReadAll(p2));
}

void ExpectLoadError(const std::string& path, const EmpcSettings& s, const std::string& what) {
  try {
    LoadExplicitController(path, s);
    ADD_FAILURE() << "no error for " << what;
  } catch (const std::runtime_error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(path), std::string::npos) << msg;
    EXPECT_NE(msg.find(what), std::string::npos) << msg;
  }
}

TEST(EmpcFile, CorruptTruncatedMismatchedFilesFailWithClearErrors) {
  const std::string good = TempPath("good");
  SaveExplicitController(Separated(), good);
  const std::string data = ReadAll(good);
  const std::string bad = TempPath("bad");
  // Corrupt: one digit in the payload changed.
  std::string corrupt = data;
  const size_t at = corrupt.rfind("0.");
  corrupt[at] = '1';
  WriteAll(bad, corrupt);
  ExpectLoadError(bad, EmpcSettings{}, "checksum mismatch");
  // Truncated.
  WriteAll(bad, data.substr(0, data.size() / 2));
  ExpectLoadError(bad, EmpcSettings{}, "truncated");
  WriteAll(bad, data.substr(0, 20));
  ExpectLoadError(bad, EmpcSettings{}, "truncated");
  // Not a controller file / other version / missing.
  WriteAll(bad, "hello\n");
  ExpectLoadError(bad, EmpcSettings{}, "bad magic");
  std::string other = data;
  other.replace(other.find("version 1"), 9, "version 7");
  WriteAll(bad, other);
  ExpectLoadError(bad, EmpcSettings{}, "unsupported format");
  ExpectLoadError(TempPath("does_not_exist"), EmpcSettings{}, "cannot open");
  // Settings differ from the expected ones: the message names the key.
  EmpcSettings other_settings;
  other_settings.q_diag(0) = 50;
  ExpectLoadError(good, other_settings, "different settings");
  ExpectLoadError(good, other_settings, "q_diag");
}

TEST(EmpcOutside, FlaggedNearestRegionAndSaturatedInput) {
  const EmpcSettings s;
  const OnlineMpc online(s);
  for (const ExplicitController* c : {&Separated(), &Joint()}) {
    // Beyond the box.
    Vector6d x;
    x << 3.0, 0.2, 1.0, 0.0, 0.0, 0.0;
    EmpcEval e = c->Evaluate(x);
    EXPECT_EQ(e.status, EmpcEval::kOutsideNearest);
    EXPECT_GT(e.violation, 0.0);
    EXPECT_TRUE((e.u0.array() <= s.u_max.array() + 1e-12).all());
    EXPECT_TRUE((e.u0.array() >= s.u_min.array() - 1e-12).all());
    // Inside the box but infeasible: s1 at its bound and moving outwards at full speed.
    x << 2.0, 0.0, 1.0, -0.5, 0.0, 0.0;
    Eigen::Vector3d u;
    EXPECT_FALSE(online.Solve(x, &u));
    e = c->Evaluate(x);
    EXPECT_EQ(e.status, EmpcEval::kOutsideNearest);
    EXPECT_NEAR(e.u0(0), s.u_max(0), 1e-9);  // full braking
    // Not finite.
    x(0) = std::nan("");
    e = c->Evaluate(x);
    EXPECT_EQ(e.status, EmpcEval::kInvalidInput);
    EXPECT_EQ(e.u0, Eigen::Vector3d::Zero());
  }
}

// Thesis §3.8.4 initial state on the linear model (3.30): converges, constraints hold.
TEST(EmpcClosedLoop, ThesisInitialStateConvergesWithinConstraints) {
  const EmpcSettings s;
  for (const ExplicitController* c : {&Separated(), &Joint()}) {
    Vector6d x;
    x << 0.881, 0.764, 3.0, 0.0, 0.0, 0.0;
    for (int k = 0; k < 60; ++k) {  // 30 s
      const EmpcEval e = c->Evaluate(x);
      ASSERT_EQ(e.status, EmpcEval::kInside) << k;
      ASSERT_TRUE((e.u0.array() <= s.u_max.array() + 1e-9).all());
      ASSERT_TRUE((e.u0.array() >= s.u_min.array() - 1e-9).all());
      x.head<3>() -= s.T_s / s.z_star_m * x.tail<3>();
      x.tail<3>() += s.T_s * e.u0;
      ASSERT_TRUE((x.array() <= s.x_max.array() + 1e-9).all()) << k;
      ASSERT_TRUE((x.array() >= s.x_min.array() - 1e-9).all()) << k;
    }
    EXPECT_LT((x - s.x_ref).norm(), 1e-3);
  }
}

}  // namespace
}  // namespace ibvs::empc
