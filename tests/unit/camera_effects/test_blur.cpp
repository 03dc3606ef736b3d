// Motion blur by sub-frame averaging: sub-frame times, exact rounding, and the streak of a
// moving dot.
#include <gtest/gtest.h>

#include <cstdio>
#include <numeric>
#include <stdexcept>

#include "camera_effects/camera_effects.hpp"
#include "support/synthetic_dot.hpp"

namespace ibvs {
namespace {

using test::Centroid;
using test::RenderDisc;

TEST(SubframeTimes, MidpointsOfTheWindowEndingAtCapture) {
  const std::vector<double> t = SubframeTimes(1.0, 0.02, 4);
  ASSERT_EQ(t.size(), 4u);
  const double expected[] = {0.9825, 0.9875, 0.9925, 0.9975};
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(t[i], expected[i], 1e-15);
  EXPECT_NEAR(std::accumulate(t.begin(), t.end(), 0.0) / 4, 1.0 - 0.01, 1e-15);
  EXPECT_EQ(SubframeTimes(2.5, 0.0, 3), (std::vector<double>{2.5, 2.5, 2.5}));
  EXPECT_EQ(SubframeTimes(2.5, 0.04, 1), std::vector<double>{2.48});
  EXPECT_THROW(SubframeTimes(0, 0.01, 0), std::invalid_argument);
  EXPECT_THROW(SubframeTimes(0, -0.01, 2), std::invalid_argument);

  CameraEffectsParams p;
  p.exposure_time_s = 0.02;
  p.blur_subframes = 4;
  EXPECT_EQ(CameraEffects(p, 0).SubframeTimesFor(1.0), t);
}

cv::Mat Level(int v) { return cv::Mat(2, 3, CV_8UC1, cv::Scalar(v)); }

// Exact rounding: ⌊(Σ + ⌊n/2⌋)/n⌋, i.e. round half up.
TEST(AverageSubframes, RoundsHalfUp) {
  auto avg = [](std::initializer_list<int> v) {
    std::vector<cv::Mat> m;
    for (int x : v) m.push_back(Level(x));
    return static_cast<int>(AverageSubframes(m).at<uchar>(1, 2));
  };
  EXPECT_EQ(avg({0, 1}), 1);        // 0.5 → 1
  EXPECT_EQ(avg({0, 0, 1}), 0);     // 0.333 → 0
  EXPECT_EQ(avg({0, 1, 1}), 1);     // 0.667 → 1
  EXPECT_EQ(avg({0, 0, 0, 2}), 1);  // 0.5 → 1
  EXPECT_EQ(avg({1, 2, 2, 2}), 2);  // 1.75 → 2
  EXPECT_EQ(avg({254, 255}), 255);
  EXPECT_EQ(avg({255, 255, 255, 255, 255, 255, 255}), 255);
  EXPECT_EQ(avg({17}), 17);

  // Random images against the formula.
  cv::RNG rng(5);
  std::vector<cv::Mat> m(7);
  for (cv::Mat& x : m) {
    x.create(31, 17, CV_8UC1);
    rng.fill(x, cv::RNG::UNIFORM, 0, 256);
  }
  const cv::Mat a = AverageSubframes(m);
  for (int r = 0; r < a.rows; ++r) {
    for (int c = 0; c < a.cols; ++c) {
      int s = 0;
      for (const cv::Mat& x : m) s += x.at<uchar>(r, c);
      ASSERT_EQ(a.at<uchar>(r, c), (s + 3) / 7);
    }
  }
  // Compose with every effect off is the same mean.
  cv::Mat composed;
  CameraEffects({}, 0).Compose(m, 0, 0.0, composed);
  EXPECT_EQ(cv::countNonZero(composed != a), 0);

  EXPECT_THROW(AverageSubframes({}), std::invalid_argument);
  EXPECT_THROW(AverageSubframes({Level(1), cv::Mat(3, 3, CV_8UC1)}), std::invalid_argument);
  EXPECT_THROW(AverageSubframes({Level(1), cv::Mat(2, 3, CV_16UC1)}), std::invalid_argument);
}

// Compose = exposure of the float mean, rounded once; Apply(AverageSubframes) rounds twice, so
// the two agree within one grey level.
TEST(AverageSubframes, ComposeAppliesExposureToTheMean) {
  cv::RNG rng(6);
  std::vector<cv::Mat> m(4);
  for (cv::Mat& x : m) {
    x.create(20, 20, CV_8UC1);
    rng.fill(x, cv::RNG::UNIFORM, 0, 256);
  }
  CameraEffectsParams p;
  p.exposure.gain.base = 1.3;
  p.exposure.offset.base = -5;
  const CameraEffects fx(p, 0);
  cv::Mat composed, twice = AverageSubframes(m);
  fx.Compose(m, 0, 0.0, composed);
  fx.Apply(twice, 0, 0.0);
  cv::Mat diff;
  cv::absdiff(composed, twice, diff);
  double max_diff = 0;
  cv::minMaxLoc(diff, nullptr, &max_diff);
  EXPECT_LE(max_diff, 1.0);
}

/// Full width at half maximum of a 1-D profile, crossings interpolated linearly.
double Fwhm(const std::vector<double>& f) {
  const double half = 0.5 * *std::max_element(f.begin(), f.end());
  std::size_t i = 0;
  while (f[i] < half) ++i;
  const double left = i - (f[i] - half) / (f[i] - f[i - 1]);
  std::size_t j = f.size() - 1;
  while (f[j] < half) --j;
  const double right = j + (f[j] - half) / (f[j] - f[j + 1]);
  return right - left;
}

// A disc of radius 4 px moving at v px/s along the columns, rendered at the n = 2 v T
// sub-frame times of an exposure T and averaged. Along its centre row the streak is the
// disc's chord (8 px) convolved with a box of length v·T; when v·T > 8 px that trapezoid's full
// width at half maximum is v·T. Tolerance 0.5 px (the sub-frame spacing); the streak's
// centroid is the disc's position at the mid-exposure time t − T/2 within 0.05 px, and the
// total brightness is kept within 0.5 %.
TEST(AverageSubframes, MovingDotStreakLengthIsSpeedTimesExposure) {
  const cv::Size size(200, 40);
  const double row = 19.3, radius = 4.0, t_capture = 1.0;
  const int level = 250, S = 8;
  struct Case {
    double speed_pxps, exposure_s;
  };
  for (const Case& k : {Case{1000.0, 0.02}, Case{800.0, 0.05}, Case{1500.0, 0.04}}) {
    const double length = k.speed_pxps * k.exposure_s;
    const int n = static_cast<int>(2 * length);
    auto col_at = [&](double t) {
      return 100.0 + k.speed_pxps * (t - (t_capture - 0.5 * k.exposure_s));
    };
    std::vector<cv::Mat> subframes;
    for (double t : SubframeTimes(t_capture, k.exposure_s, n)) {
      subframes.push_back(RenderDisc(size, Vec2(col_at(t), row), radius, level, S));
    }
    const cv::Mat streak = AverageSubframes(subframes);

    std::vector<double> profile(size.width);
    for (int c = 0; c < size.width; ++c) profile[c] = streak.at<uchar>(19, c);
    const double fwhm = Fwhm(profile);
    const Vec2 centre = Centroid(streak, cv::Rect({0, 0}, size));
    const Vec2 mid(col_at(t_capture - 0.5 * k.exposure_s), row);
    const double still = cv::sum(RenderDisc(size, mid, radius, level, S))[0];
    EXPECT_NEAR(fwhm, length, 0.5) << "v " << k.speed_pxps << " T " << k.exposure_s;
    EXPECT_LT((centre - mid).norm(), 0.05) << "v " << k.speed_pxps << " T " << k.exposure_s;
    EXPECT_NEAR(cv::sum(streak)[0] / still, 1.0, 0.005);
    std::printf(
        "[ measured ] v %.0f px/s T %.3f s: FWHM %.3f px (v T = %.1f), centroid error "
        "%.4f px, brightness ratio %.4f\n",
        k.speed_pxps, k.exposure_s, fwhm, length, (centre - mid).norm(),
        cv::sum(streak)[0] / still);
  }
}

}  // namespace
}  // namespace ibvs
