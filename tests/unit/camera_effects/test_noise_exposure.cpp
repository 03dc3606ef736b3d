// Read and shot noise statistics, determinism, and exposure gain/offset with saturation.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "camera_effects/camera_effects.hpp"

namespace ibvs {
namespace {

constexpr int kSide = 512;                       // flat test region: N = 262 144 pixels
constexpr double kQuantisationVar = 1.0 / 12.0;  // rounding a continuous value to integers

struct Moments {
  double mean = 0, var = 0, skew = 0;
};

Moments Measure(const cv::Mat& img) {
  const double n = static_cast<double>(img.total());
  double s = 0;
  for (int r = 0; r < img.rows; ++r)
    for (int c = 0; c < img.cols; ++c) s += img.at<uchar>(r, c);
  Moments m;
  m.mean = s / n;
  double s2 = 0, s3 = 0;
  for (int r = 0; r < img.rows; ++r) {
    for (int c = 0; c < img.cols; ++c) {
      const double d = img.at<uchar>(r, c) - m.mean;
      s2 += d * d;
      s3 += d * d * d;
    }
  }
  m.var = s2 / (n - 1);
  m.skew = (s3 / n) / std::pow(s2 / n, 1.5);
  return m;
}

cv::Mat Flat(int level) { return cv::Mat(kSide, kSide, CV_8UC1, cv::Scalar(level)); }

cv::Mat Ramp() {
  cv::Mat img(64, 80, CV_8UC1);
  for (int r = 0; r < img.rows; ++r)
    for (int c = 0; c < img.cols; ++c) img.at<uchar>(r, c) = static_cast<uchar>((3 * r + c) % 256);
  return img;
}

cv::Mat Noisy(const CameraEffectsParams& p, std::uint64_t seed, long frame, int level = 128) {
  cv::Mat img = Flat(level);
  CameraEffects(p, seed).Apply(img, frame, 0.0);
  return img;
}

TEST(CameraEffects, DefaultsLeaveTheImageUntouched) {
  const cv::Mat ref = Ramp();
  cv::Mat img = ref.clone();
  CameraEffects fx({}, 1);
  fx.Apply(img, 0, 0.3);
  EXPECT_EQ(cv::countNonZero(img != ref), 0);
  cv::Mat out;
  fx.Compose({ref}, 0, 0.3, out);
  EXPECT_EQ(cv::countNonZero(out != ref), 0);
  EXPECT_EQ(fx.SubframeTimesFor(0.3), std::vector<double>{0.3});
}

// Read noise: Var = σ² + 1/12 (rounding), tolerance 2 % of σ² (the estimate's standard error
// is σ²·√(2/N) = 0.28 %); mean unbiased within 0.05 grey levels (standard error 0.008).
TEST(CameraEffects, ReadNoiseVarianceIsSigmaSquared) {
  for (double sigma : {1.5, 4.0, 10.0}) {
    CameraEffectsParams p;
    p.read_noise_std = sigma;
    const Moments m = Measure(Noisy(p, 42, 7));
    const double expected = sigma * sigma + kQuantisationVar;
    EXPECT_NEAR(m.var, expected, 0.02 * sigma * sigma) << "sigma " << sigma;
    EXPECT_NEAR(m.mean, 128.0, 0.05) << "sigma " << sigma;
    EXPECT_NEAR(m.skew, 0.0, 0.02) << "sigma " << sigma;
    std::printf("[ measured ] read noise sigma %.1f: var %.4f (expected %.4f), mean %.4f\n", sigma,
                m.var, expected, m.mean);
  }
}

// Shot noise in the Gaussian regime (λ = level/g ≥ 20): Var = g·level + 1/12, tolerance 2 %.
TEST(CameraEffects, ShotNoiseVarianceIsGainTimesLevel) {
  const double gain = 0.5;
  for (int level : {30, 100, 200}) {
    CameraEffectsParams p;
    p.shot_noise_gain = gain;
    const Moments m = Measure(Noisy(p, 3, 0, level));
    const double expected = gain * level + kQuantisationVar;
    EXPECT_NEAR(m.var, expected, 0.02 * gain * level) << "level " << level;
    EXPECT_NEAR(m.mean, level, 0.05) << "level " << level;
    std::printf("[ measured ] shot noise g %.2f level %d: var %.4f (expected %.4f), mean %.4f\n",
                gain, level, m.var, expected, m.mean);
  }
}

// Few electrons (λ = 40/4 = 10 < 20): exact Poisson counts times g — every value a multiple of
// g, Var = g·level within 2 %, and the Poisson skewness 1/√λ = 0.316 within 0.03 (a Gaussian
// would give 0).
TEST(CameraEffects, ShotNoiseIsExactPoissonForFewElectrons) {
  CameraEffectsParams p;
  p.shot_noise_gain = 4.0;
  const cv::Mat img = Noisy(p, 11, 5, 40);
  const Moments m = Measure(img);
  EXPECT_NEAR(m.var, 160.0, 0.02 * 160.0);
  EXPECT_NEAR(m.mean, 40.0, 0.1);
  EXPECT_NEAR(m.skew, 1.0 / std::sqrt(10.0), 0.03);
  int off_grid = 0;
  for (int r = 0; r < img.rows; ++r)
    for (int c = 0; c < img.cols; ++c) off_grid += img.at<uchar>(r, c) % 4 != 0;
  EXPECT_EQ(off_grid, 0);
  std::printf("[ measured ] Poisson g 4 level 40: var %.3f (160), mean %.4f, skew %.4f (%.4f)\n",
              m.var, m.mean, m.skew, 1.0 / std::sqrt(10.0));
}

// Both sources add: Var = σ² + g·level + 1/12, tolerance 2 %.
TEST(CameraEffects, ReadAndShotNoiseVariancesAdd) {
  CameraEffectsParams p;
  p.read_noise_std = 2.0;
  p.shot_noise_gain = 0.25;
  const Moments m = Measure(Noisy(p, 5, 1, 200));
  const double expected = 4.0 + 50.0 + kQuantisationVar;
  EXPECT_NEAR(m.var, expected, 0.02 * expected);
  EXPECT_NEAR(m.mean, 200.0, 0.05);
}

// Horizontally adjacent pixels are uncorrelated: |ρ| < 0.01 (standard error 1/√N = 0.002).
TEST(CameraEffects, NoiseIsWhiteAcrossPixels) {
  CameraEffectsParams p;
  p.read_noise_std = 5.0;
  const cv::Mat img = Noisy(p, 9, 2);
  double sxy = 0, sxx = 0;
  for (int r = 0; r < img.rows; ++r) {
    for (int c = 0; c + 1 < img.cols; ++c) {
      const double a = img.at<uchar>(r, c) - 128.0, b = img.at<uchar>(r, c + 1) - 128.0;
      sxy += a * b;
      sxx += a * a;
    }
  }
  EXPECT_LT(std::abs(sxy / sxx), 0.01);
}

double Correlation(const cv::Mat& a, const cv::Mat& b, double mean) {
  double sab = 0, saa = 0, sbb = 0;
  for (int r = 0; r < a.rows; ++r) {
    for (int c = 0; c < a.cols; ++c) {
      const double x = a.at<uchar>(r, c) - mean, y = b.at<uchar>(r, c) - mean;
      sab += x * y;
      saa += x * x;
      sbb += y * y;
    }
  }
  return sab / std::sqrt(saa * sbb);
}

// The same (seed, frame) gives identical noise, whatever was processed before; another frame
// or another seed gives independent noise (|ρ| < 0.01).
TEST(CameraEffects, NoiseIsDeterministicPerSeedAndFrame) {
  CameraEffectsParams p;
  p.read_noise_std = 3.0;
  p.shot_noise_gain = 0.2;
  const cv::Mat a = Noisy(p, 1234, 17);
  // Same instance, after other frames and out of order.
  CameraEffects fx(p, 1234);
  for (long f : {3L, 99L, 0L}) {
    cv::Mat other = Flat(128);
    fx.Apply(other, f, 0.0);
  }
  cv::Mat b = Flat(128);
  fx.Apply(b, 17, 0.0);
  EXPECT_EQ(cv::countNonZero(a != b), 0);

  const cv::Mat other_frame = Noisy(p, 1234, 18);
  const cv::Mat other_seed = Noisy(p, 1235, 17);
  EXPECT_GT(cv::countNonZero(a != other_frame), 0.7 * a.total());
  EXPECT_GT(cv::countNonZero(a != other_seed), 0.7 * a.total());
  EXPECT_LT(std::abs(Correlation(a, other_frame, 128.0)), 0.01);
  EXPECT_LT(std::abs(Correlation(a, other_seed, 128.0)), 0.01);
}

// y = clamp(round(g·x + o), 0, 255) for every grey level x.
void ExpectExposureMap(const CameraEffectsParams& p, double t_s, double g, double o) {
  cv::Mat img(1, 256, CV_8UC1);
  for (int x = 0; x < 256; ++x) img.at<uchar>(0, x) = static_cast<uchar>(x);
  CameraEffects(p, 0).Apply(img, 0, t_s);
  for (int x = 0; x < 256; ++x) {
    const double y = std::clamp(std::floor(g * x + o + 0.5), 0.0, 255.0);
    ASSERT_EQ(img.at<uchar>(0, x), y) << "x " << x << " t " << t_s;
  }
}

TEST(CameraEffects, ConstantExposureGainOffsetSaturates) {
  CameraEffectsParams p;
  p.exposure.gain.base = 1.5;
  p.exposure.offset.base = 10.0;
  ExpectExposureMap(p, 0.0, 1.5, 10.0);  // x ≥ 163 saturates at 255
  p.exposure.gain.base = 0.8;
  p.exposure.offset.base = -30.0;
  ExpectExposureMap(p, 2.0, 0.8, -30.0);  // x ≤ 37 clips at 0
}

TEST(CameraEffects, SinusoidalAndRampExposure) {
  CameraEffectsParams p;
  // gain(t) = 1 + 0.5 sin(2π·2 t): 1.5 at t = 0.125 s, 0.5 at t = 0.375 s.
  p.exposure.gain = {1.0, 0.5, 2.0, 0.0};
  // offset(t) = −10 + 20/s · clamp(t − 1 s, 0, 2 s): −10 before 1 s, +30 after 3 s.
  p.exposure.offset.base = -10.0;
  p.exposure.offset.ramp_rate_per_s = 20.0;
  p.exposure.offset.ramp_start_s = 1.0;
  p.exposure.offset.ramp_duration_s = 2.0;
  EXPECT_NEAR(p.exposure.gain.At(0.125), 1.5, 1e-12);
  EXPECT_NEAR(p.exposure.gain.At(0.375), 0.5, 1e-12);
  EXPECT_DOUBLE_EQ(p.exposure.offset.At(0.5), -10.0);
  EXPECT_DOUBLE_EQ(p.exposure.offset.At(2.0), 10.0);
  EXPECT_DOUBLE_EQ(p.exposure.offset.At(7.0), 30.0);
  for (double t : {0.125, 0.375, 0.5, 1.6, 2.0, 7.0}) {
    ExpectExposureMap(p, t, p.exposure.gain.At(t), p.exposure.offset.At(t));
  }
}

// Saturation happens before the noise (full well): a clipped flat region keeps read noise but
// loses its upper half, so its mean is below 255 and nothing exceeds 255.
TEST(CameraEffects, ExposureThenNoise) {
  CameraEffectsParams p;
  p.exposure.gain.base = 2.0;  // 200 → 400 → 255
  p.read_noise_std = 2.0;
  const Moments m = Measure(Noisy(p, 8, 0, 200));
  EXPECT_LT(m.mean, 255.0);
  EXPECT_GT(m.mean, 253.0);  // E[min(255, 255 + 2z)] ≈ 255 − 0.8
}

TEST(CameraEffects, InvalidParametersThrow) {
  auto bad = [](auto edit) {
    CameraEffectsParams p;
    edit(p);
    return p;
  };
  EXPECT_THROW(CameraEffects(bad([](auto& p) { p.read_noise_std = -1; }), 0),
               std::invalid_argument);
  EXPECT_THROW(CameraEffects(bad([](auto& p) { p.shot_noise_gain = -1; }), 0),
               std::invalid_argument);
  EXPECT_THROW(CameraEffects(bad([](auto& p) { p.blur_subframes = 0; }), 0), std::invalid_argument);
  EXPECT_THROW(CameraEffects(bad([](auto& p) { p.exposure_time_s = -0.01; }), 0),
               std::invalid_argument);
  EXPECT_THROW(CameraEffects(bad([](auto& p) { p.drop_probability = 1.5; }), 0),
               std::invalid_argument);
  EXPECT_THROW(CameraEffects(bad([](auto& p) { p.exposure.gain.ramp_duration_s = -1; }), 0),
               std::invalid_argument);
  cv::Mat rgb(4, 4, CV_8UC3);
  CameraEffectsParams p;
  p.read_noise_std = 1;
  EXPECT_THROW(CameraEffects(p, 0).Apply(rgb, 0, 0), std::invalid_argument);
}

}  // namespace
}  // namespace ibvs
