// The perception-aware NMPC (NmpcParams::visibility): from the §3.8.1 start at 700 × 700 px with
// tilt limits of 0.35 rad, the plain NMPC's plan tilts the target out of the predicted image;
// with the visibility rows every predicted disc centre stays margin_px inside the image
// (slacks zero), the plan still uses the tilt the margin allows, a margin no tilt can meet
// relaxes through the slacks instead of failing, and a margin set per solve replaces it.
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
  p.visibility.margin_px = margin_px;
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
  EXPECT_LE(m_vis, kMargin + vis.visibility.softness_px * std::log(4.0));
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
  EXPECT_GT(r.cost, plain.Objective(w.data()) + p.visibility.penalty_px * (p.Np + 1) * 15.0);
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
  EXPECT_LE(m, 100.0 + p.visibility.softness_px * std::log(4.0));
  nmpc::CondensedProblem plain(Params(false, 330.0));
  plain.SetInitialState(ThesisX0());
  Eigen::VectorXd w = r.plan[0];
  EXPECT_NEAR(r.cost, plain.Objective(w.data()), 1e-3);  // no slack paid
  // Above margin_px it is clamped to margin_px: the unreachable case again
  solver.SetVisibilityMargin(1000.0);
  solver.Reset();
  EXPECT_LT(MinPredictedMargin(p, solver.Solve(ThesisX0())), 330.0 - 15.0);
}

}  // namespace
}  // namespace ibvs
