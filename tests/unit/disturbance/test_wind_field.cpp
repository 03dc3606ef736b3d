// WindField: sum of components, time stepping, determinism per seed, validation.
#include <gtest/gtest.h>

#include <stdexcept>
#include <vector>

#include "disturbance/wind.hpp"

namespace ibvs {
namespace {

WindFieldParams GustyTurbulentField() {
  WindFieldParams p;
  p.constant.push_back(ConstantWindParams{Vec3(3.0, -1.0, 0.0)});
  GustParams g;
  g.amplitude_mps = 2.0;
  g.direction_N = Vec3(0, 1, 0);
  g.start_s = 0.2;
  g.duration_s = 0.4;
  p.gusts.push_back(g);
  p.dryden.push_back(DrydenParams{});
  return p;
}

std::vector<Vec3> Sequence(WindField& f, int n) {
  std::vector<Vec3> out;
  for (int i = 0; i < n; ++i) out.push_back(f.Step());
  return out;
}

TEST(WindField, CalmByDefault) {
  WindField f(WindFieldParams{}, 1);
  EXPECT_EQ(f.current_N(), Vec3::Zero());
  EXPECT_EQ(f.Step(), Vec3::Zero());
  EXPECT_DOUBLE_EQ(f.reference_airspeed_mps(), 1.0);  // the floor
}

// Constant + gusts without turbulence: exact sum at every grid time (tolerance 1e-12).
TEST(WindField, SumsConstantAndGusts) {
  WindFieldParams p;
  p.dt_s = 0.01;
  p.constant.push_back(ConstantWindParams{Vec3(4.0, 0.0, 0.0)});
  p.constant.push_back(ConstantWindParams{Vec3(0.0, 0.0, 0.5)});
  GustParams g1;  // length mode: V_ref = |mean wind| = √(16.25) m/s
  g1.amplitude_mps = 1.5;
  g1.length_m = 6.0;
  g1.start_s = 0.5;
  GustParams g2;
  g2.amplitude_mps = 1.0;
  g2.direction_N = Vec3(0, -1, 0);
  g2.duration_s = 1.0;
  g2.start_s = 1.0;
  p.gusts.push_back(g1);
  p.gusts.push_back(g2);
  WindField f(p, 0);
  const double V = std::sqrt(16.25);
  EXPECT_DOUBLE_EQ(f.reference_airspeed_mps(), V);
  ASSERT_EQ(f.gusts().size(), 2u);
  EXPECT_DOUBLE_EQ(f.gusts()[0].rise_s, 6.0 / V);
  const ResolvedGust r1 = ResolveGust(g1, V), r2 = ResolveGust(g2, V);
  for (int k = 1; k <= 400; ++k) {
    const Vec3 w = f.Step();
    const double t = k * 0.01;
    const Vec3 expect = Vec3(4, 0, 0.5) + GustVelocityN(r1, t) + GustVelocityN(r2, t);
    ASSERT_LT((w - expect).norm(), 1e-12) << "t = " << t;
  }
  // Both gusts over: only the mean wind remains.
  EXPECT_LT((f.current_N() - Vec3(4, 0, 0.5)).norm(), 1e-15);
}

TEST(WindField, SameSeedSameSequenceOtherSeedDifferent) {
  const WindFieldParams p = GustyTurbulentField();
  WindField a(p, 42), b(p, 42), c(p, 43);
  const auto sa = Sequence(a, 5000), sb = Sequence(b, 5000), sc = Sequence(c, 5000);
  int differ = 0;
  for (int i = 0; i < 5000; ++i) {
    ASSERT_EQ(sa[i], sb[i]) << "step " << i;  // bit-identical
    differ += (sa[i] != sc[i]);
  }
  EXPECT_EQ(differ, 5000);
  // Reset restarts the identical sequence; Reset(seed) switches to that seed's sequence.
  a.Reset();
  EXPECT_EQ(a.time_s(), 0.0);
  EXPECT_EQ(Sequence(a, 5000), sa);
  a.Reset(43);
  EXPECT_EQ(Sequence(a, 5000), sc);
}

// Adding a gust changes the wind by exactly the gust: the turbulence has its own streams.
TEST(WindField, TurbulenceIndependentOfOtherComponents) {
  WindFieldParams p;
  p.dryden.push_back(DrydenParams{});
  WindFieldParams q = p;
  GustParams g;
  g.start_s = 0.1;
  q.gusts.push_back(g);
  WindField a(p, 9), b(q, 9);
  const ResolvedGust r = ResolveGust(g, 1.0);
  for (int k = 1; k <= 3000; ++k) {
    const Vec3 wa = a.Step(), wb = b.Step();
    ASSERT_LT((wb - wa - GustVelocityN(r, k * 0.001)).norm(), 1e-12);
  }
}

TEST(WindField, VelocityAtTimeMatchesStepping) {
  const WindFieldParams p = GustyTurbulentField();
  WindField a(p, 5), b(p, 5);
  for (int k = 1; k <= 1000; ++k) a.Step();
  // Jump to t = 1 s in one call (the nearest grid point of 1.0004 s is step 1000).
  EXPECT_EQ(b.VelocityN(1.0004), a.current_N());
  EXPECT_EQ(b.step_index(), 1000);
  EXPECT_EQ(b.VelocityN(1.0), a.current_N());  // same time: no advance
  a.Step();
  EXPECT_EQ(b.VelocityN(1.001), a.current_N());
  EXPECT_THROW(b.VelocityN(0.5), std::logic_error);
}

TEST(WindField, TurbulenceAxesFollowMeanWind) {
  WindFieldParams p;
  p.constant.push_back(ConstantWindParams{Vec3(0.0, 6.0, 0.0)});  // towards east, 6 m/s
  p.dryden.push_back(DrydenParams{});
  WindField f(p, 3);
  ASSERT_EQ(f.dryden().size(), 1u);
  const DrydenTurbulence& d = f.dryden()[0];
  EXPECT_DOUBLE_EQ(d.airspeed_mps(), 6.0);
  EXPECT_LT((d.R_N_uvw().col(0) - Vec3(0, 1, 0)).norm(), 1e-15);
  EXPECT_NEAR(d.scales().L_u_m, 23.0548, 1e-4);  // low altitude, h = 3 m → 10 ft
  // SetFlightCondition: new altitude → new scales; airspeed floor applies.
  f.SetFlightCondition(30.48, 0.2);
  EXPECT_NEAR(f.dryden()[0].scales().L_w_m, 30.48, 1e-12);
  EXPECT_DOUBLE_EQ(f.dryden()[0].airspeed_mps(), 1.0);
}

TEST(WindField, RejectsInvalidWithEntryIndex) {
  WindFieldParams p;
  p.gusts.push_back(GustParams{});
  GustParams g;
  g.duration_s = -1.0;
  p.gusts.push_back(g);
  try {
    WindField f(p, 0);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("gusts[1]"), std::string::npos) << e.what();
  }
  WindFieldParams q;
  q.dt_s = 0.0;
  EXPECT_THROW(WindField(q, 0), std::invalid_argument);
  DrydenParams d;
  d.altitude_m = 400.0;  // > 1000 ft
  WindFieldParams r;
  r.dryden.push_back(d);
  EXPECT_THROW(WindField(r, 0), std::invalid_argument);
}

}  // namespace
}  // namespace ibvs
