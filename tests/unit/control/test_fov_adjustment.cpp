// Roll/pitch limit adjustment law (3.27)–(3.29) and the §3.8.3 averaging.
#include <gtest/gtest.h>

#include <cmath>

#include "control/fov_adjustment.hpp"

namespace ibvs {
namespace {

TargetPointsPx PointsAtOffset(const FovAdjustmentParams& prm, double du, double dn) {
  TargetPointsPx pts;
  pts.status = ExtractionStatus::kFound;
  for (int k = 0; k < kNumTargetPoints; ++k) {
    pts.point_px[k] = prm.image_centre_px + Vec2(0.2 * du * k, 0.1 * dn * k);
    pts.measured[k] = true;
  }
  pts.point_px[2] = prm.image_centre_px + Vec2(du, dn);  // the extreme one
  return pts;
}

// Thesis (3.29): p = 10, q = 5 at boundary 1400 px vs the design points SF(1000) = 1.2,
// SF(1200) = 3. The rounded values give 1.21655 and 3.08269; the exact (p, q) are printed.
TEST(FovAdjustment, ThesisParametersVsDesignPoints) {
  const FovAdjustmentParams prm;  // p = 10, q = 5, boundary 1400
  const double sf1000 = ScalingFactor(prm, 1000.0), sf1200 = ScalingFactor(prm, 1200.0);
  std::printf("thesis p=10, q=5: SF(1000)=%.5f  SF(1200)=%.5f\n", sf1000, sf1200);
  // Hand-computed: −5 (5/7)^10 ln(2/7) + 1 and −5 (6/7)^10 ln(1/7) + 1.
  EXPECT_NEAR(sf1000, -5 * std::pow(5.0 / 7, 10) * std::log(2.0 / 7) + 1, 1e-12);
  EXPECT_NEAR(sf1000, 1.21655, 1e-5);
  EXPECT_NEAR(sf1200, 3.08269, 1e-5);
  double p = 0, q = 0;
  ASSERT_TRUE(SolveFovShapeParameters(1400, 1000, 1.2, 1200, 3.0, &p, &q));
  std::printf("exact from the specs: p=%.4f q=%.4f\n", p, q);
  EXPECT_NEAR(p, 10.21, 0.01);
  EXPECT_NEAR(q, 4.96, 0.01);
  FovAdjustmentParams exact = prm;
  exact.p = p;
  exact.q = q;
  EXPECT_NEAR(ScalingFactor(exact, 1000.0), 1.2, 1e-12);
  EXPECT_NEAR(ScalingFactor(exact, 1200.0), 3.0, 1e-12);
  // The rounding is what the thesis printed: p, q round to 10 and 5.
  EXPECT_EQ(std::lround(p), 10);
  EXPECT_EQ(std::lround(q), 5);
}

TEST(FovAdjustment, FlatNearCentreMonotoneAndGuarded) {
  const FovAdjustmentParams prm;
  EXPECT_EQ(ScalingFactor(prm, 0.0), 1.0);
  EXPECT_LT(ScalingFactor(prm, 500.0), 1.001);
  double last = 1.0;
  for (double n = 0; n < 1400; n += 10) {
    const double sf = ScalingFactor(prm, n);
    ASSERT_TRUE(std::isfinite(sf));
    EXPECT_GE(sf, last);
    EXPECT_LE(sf, prm.max_scaling_factor);
    last = sf;
  }
  // At and over the border, and for NaN: the documented maximum.
  EXPECT_EQ(ScalingFactor(prm, 1400.0), prm.max_scaling_factor);
  EXPECT_EQ(ScalingFactor(prm, 5000.0), prm.max_scaling_factor);
  EXPECT_EQ(ScalingFactor(prm, kNaN), prm.max_scaling_factor);
  EXPECT_EQ(ScalingFactor(prm, 1399.999999), prm.max_scaling_factor);
}

TEST(FovAdjustment, NormIsInfinityNormFromCentre) {
  const FovAdjustmentParams prm;
  EXPECT_NEAR(FovNorm(prm, PointsAtOffset(prm, -1000.0, 300.0)), 1000.0, 1e-9);
  EXPECT_NEAR(FovNorm(prm, PointsAtOffset(prm, 200.0, -1200.0)), 1200.0, 1e-9);
  TargetPointsPx lost;
  lost.status = ExtractionStatus::kNotFound;
  EXPECT_TRUE(std::isnan(FovNorm(prm, lost)));
}

TEST(FovAdjustment, AveragingAndLimits327) {
  FovAdjustmentParams prm;
  prm.roll_max_initial_rad = 0.3;
  prm.pitch_max_initial_rad = 0.2;
  FovAdjustmentState st;
  // First call: no previous value, SF = raw.
  FovAdjustmentOutput o = UpdateFovAdjustment(prm, st, PointsAtOffset(prm, 0.0, 0.0));
  EXPECT_EQ(o.sf, 1.0);
  EXPECT_NEAR(o.roll_max_rad, 0.3, 1e-15);
  // Jump to 1200 px: the applied SF is the mean of 1 and SF(1200).
  o = UpdateFovAdjustment(prm, st, PointsAtOffset(prm, 1200.0, 0.0));
  const double sf1200 = ScalingFactor(prm, 1200.0);
  EXPECT_NEAR(o.raw_sf, sf1200, 1e-15);
  EXPECT_NEAR(o.sf, 0.5 * (1.0 + sf1200), 1e-15);
  EXPECT_NEAR(o.roll_max_rad, 0.3 / o.sf, 1e-15);
  EXPECT_NEAR(o.pitch_max_rad, 0.2 / o.sf, 1e-15);
  // Target lost: the raw SF is held.
  TargetPointsPx lost;
  lost.status = ExtractionStatus::kNotFound;
  o = UpdateFovAdjustment(prm, st, lost);
  EXPECT_NEAR(o.sf, sf1200, 1e-15);
  // Target over the border: finite, capped.
  o = UpdateFovAdjustment(prm, st, PointsAtOffset(prm, 1500.0, 0.0));
  EXPECT_NEAR(o.raw_sf, prm.max_scaling_factor, 0);
  EXPECT_TRUE(std::isfinite(o.sf) && std::isfinite(o.roll_max_rad));
}

}  // namespace
}  // namespace ibvs
