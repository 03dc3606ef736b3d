// The perception-aware NMPC (NmpcParams::visibility): from the §3.8.1 start at 700 × 700 px with
// tilt limits of 0.35 rad, the plain NMPC's plan tilts the target out of the predicted image;
// with the visibility rows every predicted disc centre stays margin_px inside the image
// (slacks zero), the plan still uses the tilt the margin allows, a margin no tilt can meet
// relaxes through the slacks instead of failing, and a margin set per solve replaces it; the
// terminal level-view row constrains the last stage's points seen by a level camera.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "control/nmpc/nmpc_problem.hpp"
#include "control/nmpc/nmpc_solver.hpp"
#include "control/nmpc/visibility.hpp"
#include "thesis_start.hpp"

namespace ibvs {
namespace {

using nmpc::Input;
using nmpc::State;

using nmpc::testing::ThesisX0;

NmpcParams Params(bool visibility, double margin_px) {
  NmpcParams p = NmpcParams::ThesisSimulation();
  p.roll_max_rad = p.pitch_max_rad = 0.35;
  p.visibility.enabled = visibility;
  p.visibility.margin = margin_px / p.visibility.geometry.fx_px;
  p.visibility.width_px = p.visibility.height_px = 700;  // geometry default: 700-px thesis FOV
  return p;
}

// Smallest distance of a predicted point to the image border over stages 0..Np, px.
double MinPredictedMargin(const NmpcParams& p, const NmpcResult& r) {
  double m = std::numeric_limits<double>::infinity();
  std::array<nmpc::PixelJet, nmpc::kNumVisibilityRows> px;
  for (int j = 0; j <= p.Np; ++j) {
    const Input& u = r.plan[std::min(j, p.Nc - 1)];
    nmpc::PredictImagePoints(r.predicted[j], u, p.visibility.geometry, 0, &px);
    for (int q = 0; q < nmpc::kNumVisibilityRows; ++q) {
      const int size = q % 2 == 0 ? p.visibility.width_px : p.visibility.height_px;
      m = std::min({m, px[q].value, size - 1 - px[q].value});
    }
  }
  return m;
}

TEST(NmpcVisibility, RowsKeepThePredictedPointsInsideTheMargin) {
  constexpr double kMargin = 40.0;
  const NmpcParams plain = Params(false, kMargin), vis = Params(true, kMargin);
  NmpcSolver s_plain(plain), s_vis(vis);
  const NmpcResult r_plain = s_plain.Solve(ThesisX0());
  const NmpcResult r_vis = s_vis.Solve(ThesisX0());
  ASSERT_TRUE(r_plain.success);
  ASSERT_TRUE(r_vis.success);
  // Without the rows the 0.35-rad tilt takes a point past the margin (the start has 156 px)
  EXPECT_LT(MinPredictedMargin(vis, r_plain), kMargin - 20.0);
  // With them: inside, within Ipopt's tolerances (constr_viol_tol 1e-8 in normalised units)
  const double m_vis = MinPredictedMargin(vis, r_vis);
  EXPECT_GE(m_vis, kMargin - 1e-3);
  // ... and not more cautious than the soft minimum makes it: its row is active, and the soft
  // minimum is within h log n of the true one when n distances compete (here at most 4)
  EXPECT_LE(m_vis, kMargin + vis.visibility.softness_px() * std::log(4.0));
  const nmpc::ThrustAttitude ta = nmpc::InputToThrustAttitude(r_vis.u0, vis.mass_kg, vis.g);
  EXPECT_GT(std::max(std::abs(ta.roll_rad), std::abs(ta.pitch_rad)), 0.1);  // beyond 0.1 rad
}

TEST(NmpcVisibility, UnreachableMarginRelaxesThroughTheSlack) {
  // A 330-px margin leaves a 39-px window in the middle of the 700-px image; the board spans
  // ≈ 0.5 m / 3 m · 500 px ≈ 83 px at the start: no tilt meets it, the slacks must pay ≈ 22 px
  const NmpcParams p = Params(true, 330.0);
  NmpcSolver solver(p);
  const NmpcResult r = solver.Solve(ThesisX0());
  ASSERT_TRUE(r.success);
  const double m = MinPredictedMargin(p, r);
  EXPECT_LT(m, 330.0 - 15.0);
  EXPECT_GT(m, 330.0 - 45.0);  // the board grows in the image as the plan descends
  // The cost includes the slack penalty of all Np + 1 stages
  nmpc::CondensedProblem plain(Params(false, 330.0));
  plain.SetInitialState(ThesisX0());
  Eigen::VectorXd w = r.plan[0];
  EXPECT_GT(r.cost, plain.Objective(w.data()) + p.visibility.penalty_per_px() * (p.Np + 1) * 15.0);
}

// SetVisibilityMargin (relax_to_measured): the rows keep the given margin instead of margin_px
// (clamped to it); with a reachable one the slacks vanish again.
TEST(NmpcVisibility, SetVisibilityMarginReplacesTheMargin) {
  const NmpcParams p = Params(true, 330.0);
  NmpcSolver solver(p);
  solver.SetVisibilityMargin(100.0);
  const NmpcResult r = solver.Solve(ThesisX0());
  ASSERT_TRUE(r.success);
  const double m = MinPredictedMargin(p, r);
  EXPECT_GE(m, 100.0 - 1e-3);
  EXPECT_LE(m, 100.0 + p.visibility.softness_px() * std::log(4.0));
  nmpc::CondensedProblem plain(Params(false, 330.0));
  plain.SetInitialState(ThesisX0());
  Eigen::VectorXd w = r.plan[0];
  EXPECT_NEAR(r.cost, plain.Objective(w.data()), 1e-3);  // no slack paid
  // Above margin_px it is clamped to margin_px: the unreachable case again
  solver.SetVisibilityMargin(1000.0);
  solver.Reset();
  EXPECT_LT(MinPredictedMargin(p, solver.Solve(ThesisX0())), 330.0 - 15.0);
}

// Level-view margin of a state: the smallest distance of its points, seen by a level camera
// (f = 0), to the image border, px.
double LevelViewMargin(const NmpcParams& p, const State& x) {
  std::array<nmpc::PixelJet, nmpc::kNumVisibilityRows> px;
  nmpc::PredictImagePoints(x, Input::Zero(), p.visibility.geometry, 0, &px);
  double m = std::numeric_limits<double>::infinity();
  for (int q = 0; q < nmpc::kNumVisibilityRows; ++q) {
    const int size = q % 2 == 0 ? p.visibility.width_px : p.visibility.height_px;
    m = std::min({m, px[q].value, size - 1 - px[q].value});
  }
  return m;
}

// The terminal level-view row is the soft minimum of the level view of x̄_Np plus its own
// slack, bounded by terminal_margin_px, and SetVisibilityMargin (relax_to_measured) leaves it.
TEST(NmpcVisibility, TerminalRowIsTheLevelViewOfTheLastStage) {
  NmpcParams p = Params(true, 60.0);
  p.Np = 20;
  p.T_pred_s = 0.05;
  p.visibility.terminal_level_view = true;
  p.visibility.terminal_margin = 150.0 / p.visibility.geometry.fx_px;
  nmpc::CondensedProblem pb(p);
  ASSERT_EQ(pb.num_visibility_rows(), p.Np + 2);
  const int n = pb.num_variables(), m = pb.num_constraints();
  Eigen::VectorXd w = Eigen::VectorXd::Zero(n);
  w.head<nmpc::kNu>() << 0.1, 0.8, -0.5, 1.0;  // tilted and descending
  w[n - 1] = 7.0;                              // the terminal slack
  State x0 = ThesisX0();
  x0[nmpc::kV1] = 0.3;
  pb.SetInitialState(x0);
  Eigen::VectorXd g(m), lo(m), hi(m);
  pb.Constraints(w.data(), g.data());
  pb.ConstraintBounds(lo.data(), hi.data());
  std::array<nmpc::PixelJet, nmpc::kNumVisibilityRows> px;
  const State xN = pb.PredictedStates(w.data()).col(p.Np);
  nmpc::PredictImagePoints(xN, Input::Zero(), p.visibility.geometry, 0, &px);
  const double ks = nmpc::SoftMinBorderDistance(px, 700, 700, p.visibility.softness_px(), 0).value;
  const double fx = p.visibility.geometry.fx_px;
  EXPECT_NEAR(g[m - 1], (ks + 7.0) / fx, 1e-12);
  EXPECT_NEAR(lo[m - 1], 150.0 / fx, 1e-15);
  EXPECT_NEAR(lo[m - 2], 60.0 / fx, 1e-15);  // the last stage row keeps margin_px
  // ... and differs from the stage row of the same state, which sees it through the tilt
  EXPECT_GT(std::abs(g[m - 2] - w[n - 2] / fx - ks / fx), 10.0 / fx);
  pb.SetVisibilityMargin(20.0);  // shifts the stage rows by 40 px, not the terminal row
  Eigen::VectorXd g2(m);
  pb.Constraints(w.data(), g2.data());
  EXPECT_NEAR(g2[m - 2] - g[m - 2], 40.0 / fx, 1e-12);
  EXPECT_NEAR(g2[m - 1], g[m - 1], 1e-15);
}

// From a start whose level view has two points outside the image (the board is seen only
// through the tilt the plan commands), the row trades height for view: the 1-s plan climbs
// instead of descending and ends with its level view 38 px further inside (measured: −39.6 px
// without the row, −1.9 px with a 100-px terminal margin; s3 at Np 2.78 vs 3.09). The row is
// soft, so the margin itself is not reached within the horizon with a single held input.
TEST(NmpcVisibility, TerminalRowTradesHeightForTheLevelView) {
  NmpcParams p = Params(true, 30.0);
  p.Np = 20;
  p.T_pred_s = 0.05;
  State x0 = ThesisX0();
  x0[nmpc::kS1] = 2.0;  // centroid 333 px off the centre at level: two points outside
  ASSERT_LT(LevelViewMargin(p, x0), 0.0);
  NmpcSolver without(p);
  const NmpcResult r0 = without.Solve(x0);
  p.visibility.terminal_level_view = true;
  p.visibility.terminal_margin = 100.0 / p.visibility.geometry.fx_px;
  NmpcSolver with(p);
  const NmpcResult r1 = with.Solve(x0);
  ASSERT_TRUE(r0.success);
  ASSERT_TRUE(r1.success);
  EXPECT_GT(LevelViewMargin(p, r1.predicted[p.Np]), LevelViewMargin(p, r0.predicted[p.Np]) + 30.0);
  EXPECT_LT(r0.predicted[p.Np][nmpc::kS3], x0[nmpc::kS3]);  // without: descends
  EXPECT_GT(r1.predicted[p.Np][nmpc::kS3], x0[nmpc::kS3]);  // with: climbs
}

}  // namespace
}  // namespace ibvs
