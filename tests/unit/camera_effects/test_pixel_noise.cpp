// Counter-based pixel noise (camera_effects/pixel_noise.hpp): Philox known answers, accuracy of
// the single-precision Box–Muller transform, statistics of the normals (moments, normality,
// tails, independence across pixels, rows, frames and seeds), exact Poisson counts, and
// determinism: the vector kernels equal the scalar definition bit for bit, whatever the row
// order, the threads or the image size. Tolerances are 4 standard errors (SE) unless stated.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <thread>
#include <vector>

#include "camera_effects/camera_effects.hpp"
#include "camera_effects/pixel_noise.hpp"

namespace ibvs {
namespace {

using pixel_noise::kBlock;
using Key = std::array<std::uint32_t, 2>;

constexpr double kPi = 3.14159265358979323846;

double NormalCdf(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

// Raw normals of `rows` × `blocks`·64 pixels, laid out as an image (row-major).
std::vector<float> Normals(Key key, int rows, int blocks) {
  std::vector<float> z(static_cast<std::size_t>(rows) * blocks * kBlock);
  for (int r = 0; r < rows; ++r) {
    for (int b = 0; b < blocks; ++b) {
      pixel_noise::GaussianBlock(key, static_cast<std::uint32_t>(r), static_cast<std::uint32_t>(b),
                                 &z[(static_cast<std::size_t>(r) * blocks + b) * kBlock]);
    }
  }
  return z;
}

Key FrameKey(std::uint64_t seed, long frame) {
  const std::uint64_t h =
      HashSeed(seed, pixel_noise::kPixelNoiseStream, static_cast<std::uint64_t>(frame));
  return {static_cast<std::uint32_t>(h), static_cast<std::uint32_t>(h >> 32)};
}

// Known-answer vectors of Philox-4x32-10 (Salmon et al. 2011; the Random123 test vectors).
TEST(PixelNoise, PhiloxKnownAnswers) {
  using W = pixel_noise::Words;
  EXPECT_EQ(pixel_noise::Philox4x32(W{0, 0, 0, 0}, {0, 0}),
            (W{0x6627e8d5, 0xe169c58d, 0xbc57ac4c, 0x9b00dbd8}));
  EXPECT_EQ(pixel_noise::Philox4x32(W{~0u, ~0u, ~0u, ~0u}, {~0u, ~0u}),
            (W{0x408f276d, 0x41c83b0e, 0xa20bc7c6, 0x6d5451fd}));
  EXPECT_EQ(pixel_noise::Philox4x32(W{0x243f6a88, 0x85a308d3, 0x13198a2e, 0x03707344},
                                    {0xa4093822, 0x299f31d0}),
            (W{0xd16cfe09, 0x94fdcceb, 0x5001e420, 0x24126ea1}));
}

// The double-precision Box–Muller of the same words (the definition BoxMuller approximates).
void ExactPair(std::uint32_t w0, std::uint32_t w1, double& z0, double& z1) {
  const double u = ((w0 >> 8) + 1.0) * 0x1p-24;
  const double r = std::sqrt(-2.0 * std::log(u));
  const double phi = (static_cast<double>((w1 >> 6) & 0xFFFFFFu) - 8388607.5) * (kPi / 2) * 0x1p-24;
  const double theta = (w1 >> 30) * (kPi / 2) + phi;
  z0 = r * std::cos(theta);
  z1 = r * std::sin(theta);
}

// ln over every radius uniform the transform can see (u = k·2⁻²⁴, k = 1 … 2²⁴), sin and cos over
// 2²⁰ angles of [−π/4, π/4], and z over 2²⁰ word pairs plus the extremes.
TEST(PixelNoise, TransformAccuracy) {
  double log_err = 0;  // relative
  for (std::uint32_t k = 1; k <= (1u << 24); ++k) {
    const float u = static_cast<float>(k) * 0x1p-24f;
    const double ref = std::log(static_cast<double>(u));
    const double err = std::abs(pixel_noise::LogApprox(u) - ref);
    log_err = std::max(log_err, ref != 0 ? err / std::abs(ref) : err);
  }
  double trig_err = 0;  // absolute
  for (int i = 0; i <= (1 << 20); ++i) {
    const float phi = static_cast<float>((i * 0x1p-20 - 0.5) * (kPi / 2));
    float s, c;
    pixel_noise::SinCosApprox(phi, s, c);
    trig_err = std::max({trig_err, std::abs(s - std::sin(static_cast<double>(phi))),
                         std::abs(c - std::cos(static_cast<double>(phi)))});
  }
  double z_err = 0, r_max = 0;
  std::uint32_t x = 12345;
  auto next = [&x] { return x = x * 1664525u + 1013904223u; };
  for (int i = 0; i < (1 << 20) + 4; ++i) {
    std::uint32_t w0 = next(), w1 = next();
    if (i >= (1 << 20)) w0 = (i & 1) ? 0u : ~0u, w1 = (i & 2) ? 0u : ~0u;  // extremes
    float z0, z1;
    double e0, e1;
    pixel_noise::BoxMuller(w0, w1, z0, z1);
    ExactPair(w0, w1, e0, e1);
    z_err = std::max({z_err, std::abs(z0 - e0), std::abs(z1 - e1)});
    r_max = std::max(r_max, std::hypot(static_cast<double>(z0), static_cast<double>(z1)));
  }
  std::printf("[ measured ] max error: ln %.2e (relative), sin/cos %.2e, z %.2e; max radius %.4f\n",
              log_err, trig_err, z_err, r_max);
  EXPECT_LT(log_err, 3e-7);
  EXPECT_LT(trig_err, 1.5e-7);
  EXPECT_LT(z_err, 1e-6);
  EXPECT_NEAR(r_max, std::sqrt(48 * std::log(2.0)), 1e-5);  // the 24-bit radius truncation
}

// N = 2²² normals: moments, the fractions within ±1σ, ±2σ, ±3σ and beyond ±4σ, and the
// Kolmogorov–Smirnov distance of the first 2²⁰ (bound 1.95/√n, α = 0.1 %).
TEST(PixelNoise, NormalsAreStandardNormal) {
  const std::vector<float> z = Normals({0x12345678u, 0x9abcdef0u}, 1024, 64);
  const double n = static_cast<double>(z.size());
  double s1 = 0, s2 = 0, s3 = 0, s4 = 0;
  std::array<double, 4> within{};  // |z| < 1, 2, 3; |z| > 4
  for (float v : z) {
    const double d = v, d2 = d * d;
    s1 += d, s2 += d2, s3 += d2 * d, s4 += d2 * d2;
    for (int k = 0; k < 3; ++k) within[k] += std::abs(d) < k + 1;
    within[3] += std::abs(d) > 4;
  }
  const double mean = s1 / n, var = s2 / n - mean * mean;
  const double skew = s3 / n / std::pow(var, 1.5), kurt = s4 / n / (var * var) - 3;
  std::printf("[ measured ] N %.0f: mean %.5f (SE %.5f) var %.5f (SE %.5f) skew %.4f kurt %.4f\n",
              n, mean, 1 / std::sqrt(n), var, std::sqrt(2 / n), skew, kurt);
  EXPECT_NEAR(mean, 0.0, 4 / std::sqrt(n));
  EXPECT_NEAR(var, 1.0, 4 * std::sqrt(2 / n));
  EXPECT_NEAR(skew, 0.0, 4 * std::sqrt(6 / n));
  EXPECT_NEAR(kurt, 0.0, 4 * std::sqrt(24 / n));
  for (int k = 0; k < 4; ++k) {
    const double p = k < 3 ? 2 * NormalCdf(k + 1) - 1 : 2 * NormalCdf(-4);
    const double f = within[k] / n, se = std::sqrt(p * (1 - p) / n);
    std::printf("[ measured ] fraction %s %d sigma: %.6f (normal %.6f, SE %.1e)\n",
                k < 3 ? "within" : "beyond", k < 3 ? k + 1 : 4, f, p, se);
    EXPECT_NEAR(f, p, 4 * se) << "k " << k;
  }
  std::vector<float> head(z.begin(), z.begin() + (1 << 20));
  std::sort(head.begin(), head.end());
  const double m = static_cast<double>(head.size());
  double ks = 0;
  for (std::size_t i = 0; i < head.size(); ++i) {
    const double F = NormalCdf(head[i]);
    ks = std::max({ks, std::abs(F - i / m), std::abs((i + 1) / m - F)});
  }
  std::printf("[ measured ] KS distance %.2e over %.0f (bound %.2e)\n", ks, m, 1.95 / std::sqrt(m));
  EXPECT_LT(ks, 1.95 / std::sqrt(m));
}

double Correlation(const std::vector<float>& a, const std::vector<float>& b, int cols, int dr,
                   int dc, bool squares) {
  const int rows = static_cast<int>(a.size() / cols);
  double sab = 0, saa = 0, sbb = 0, sa = 0, sb = 0, n = 0;
  for (int r = 0; r + dr < rows; ++r) {
    for (int c = 0; c + dc < cols; ++c) {
      double x = a[static_cast<std::size_t>(r) * cols + c];
      double y = b[static_cast<std::size_t>(r + dr) * cols + c + dc];
      if (squares) x *= x, y *= y;
      sab += x * y, saa += x * x, sbb += y * y, sa += x, sb += y, n += 1;
    }
  }
  const double cov = sab / n - sa / n * sb / n;
  return cov / std::sqrt((saa / n - sa / n * sa / n) * (sbb / n - sb / n * sb / n));
}

// Neighbours along a row (lag 1), pixels that share a Box–Muller pair (lag 16: R cos θ and
// R sin θ are independent, so even their squares are uncorrelated), a Philox output (lag 32),
// the next block (lag 64), the next row, the next frame and the next seed: |ρ| < 4/√N.
TEST(PixelNoise, NormalsAreUncorrelated) {
  const int rows = 512, blocks = 32, cols = blocks * kBlock;
  const std::vector<float> a = Normals(FrameKey(7, 100), rows, blocks);
  const std::vector<float> next_frame = Normals(FrameKey(7, 101), rows, blocks);
  const std::vector<float> next_seed = Normals(FrameKey(8, 100), rows, blocks);
  const double bound = 4 / std::sqrt(static_cast<double>(a.size()));
  struct Lag {
    const char* what;
    const std::vector<float>& b;
    int dr, dc;
    bool squares;
  };
  const Lag lags[] = {{"lag 1", a, 0, 1, false},
                      {"lag 16", a, 0, 16, false},
                      {"lag 16, squares", a, 0, 16, true},
                      {"lag 32", a, 0, 32, false},
                      {"lag 32, squares", a, 0, 32, true},
                      {"lag 48", a, 0, 48, false},
                      {"lag 64", a, 0, 64, false},
                      {"next row", a, 1, 0, false},
                      {"next row, squares", a, 1, 0, true},
                      {"next frame", next_frame, 0, 0, false},
                      {"next frame, squares", next_frame, 0, 0, true},
                      {"next seed", next_seed, 0, 0, false}};
  for (const Lag& l : lags) {
    const double rho = Correlation(a, l.b, cols, l.dr, l.dc, l.squares);
    std::printf("[ measured ] correlation %-20s %+.5f (bound %.5f)\n", l.what, rho, bound);
    EXPECT_LT(std::abs(rho), bound) << l.what;
  }
}

cv::Mat Flat(int rows, int cols, int level) {
  return cv::Mat(rows, cols, CV_8UC1, cv::Scalar(level));
}

// Through the public API on a 1024 × 1024 flat image (σ_r = 3, as scenarios/realistic): the
// quantised noise has mean 0 and variance σ² + 1/12 (Sheppard), each within 4 SE, and the
// fractions within ±1σ, ±2σ, ±3σ are those of round(σz): P(|σz| < kσ + ½).
TEST(PixelNoise, QuantisedReadNoiseMomentsAndNormality) {
  CameraEffectsParams p;
  p.read_noise_std = 3.0;
  cv::Mat img = Flat(1024, 1024, 128);
  CameraEffects(p, 2024).Apply(img, 3, 0.0);
  const double n = static_cast<double>(img.total()), sigma = p.read_noise_std;
  double s1 = 0, s2 = 0;
  std::array<double, 3> within{};
  for (int r = 0; r < img.rows; ++r) {
    for (int c = 0; c < img.cols; ++c) {
      const double d = img.at<uchar>(r, c) - 128.0;
      s1 += d, s2 += d * d;
      for (int k = 0; k < 3; ++k) within[k] += std::abs(d) <= (k + 1) * sigma;
    }
  }
  const double mean = s1 / n, var = s2 / n - mean * mean, expected = sigma * sigma + 1.0 / 12;
  std::printf(
      "[ measured ] quantised read noise sigma 3: mean %+.5f (4 SE %.5f), var %.4f "
      "(expected %.4f, 4 SE %.4f)\n",
      mean, 4 * std::sqrt(expected / n), var, expected, 4 * expected * std::sqrt(2 / n));
  EXPECT_NEAR(mean, 0.0, 4 * std::sqrt(expected / n));
  EXPECT_NEAR(var, expected, 4 * expected * std::sqrt(2 / n));
  for (int k = 0; k < 3; ++k) {
    const double pk = 2 * NormalCdf(((k + 1) * sigma + 0.5) / sigma) - 1;
    const double f = within[k] / n, se = std::sqrt(pk * (1 - pk) / n);
    std::printf("[ measured ] |y - 128| <= %d: %.5f (expected %.5f, 4 SE %.5f)\n",
                static_cast<int>((k + 1) * sigma), f, pk, 4 * se);
    EXPECT_NEAR(f, pk, 4 * se);
  }
}

// Exact Poisson counts for few electrons: g = 4, levels 3, 18, 49, 78 (λ = 0.75, 4.5, 12.25,
// 19.5), no read noise, 512 × 512 pixels each. Every pmf value within 4 SE, and the χ² of the
// bins with ≥ 5 expected counts below df + 4√(2 df).
TEST(PixelNoise, ShotNoiseCountsArePoisson) {
  CameraEffectsParams p;
  p.shot_noise_gain = 4.0;
  for (int level : {3, 18, 49, 78}) {
    const double lambda = level / 4.0;
    cv::Mat img = Flat(512, 512, level);
    CameraEffects(p, 77).Apply(img, level, 0.0);
    std::vector<double> count(64, 0);
    int off_grid = 0;
    for (int r = 0; r < img.rows; ++r) {
      for (int c = 0; c < img.cols; ++c) {
        const int y = img.at<uchar>(r, c);
        off_grid += y % 4 != 0;
        count[static_cast<std::size_t>(y / 4)] += 1;
      }
    }
    EXPECT_EQ(off_grid, 0);
    const double n = static_cast<double>(img.total());
    double pk = std::exp(-lambda), chi2 = 0, worst = 0;
    int df = -1;
    for (int k = 0; k < 64; ++k, pk *= lambda / k) {
      const double se = std::sqrt(pk * (1 - pk) / n);
      worst = std::max(worst, std::abs(count[k] / n - pk) / std::max(se, 1e-300));
      if (n * pk >= 5) chi2 += (count[k] - n * pk) * (count[k] - n * pk) / (n * pk), ++df;
    }
    std::printf(
        "[ measured ] Poisson lambda %.2f: chi2 %.1f (df %d, bound %.1f), worst bin %.2f SE\n",
        lambda, chi2, df, df + 4 * std::sqrt(2.0 * df), worst);
    EXPECT_LT(chi2, df + 4 * std::sqrt(2.0 * df)) << "lambda " << lambda;
    EXPECT_LT(worst, 4.0) << "lambda " << lambda;
  }
}

// One noisy pixel by the scalar definition (pixel_noise.hpp), for an image with exposure g·x + o,
// read noise σ and shot gain k: Philox words, double-precision Poisson inversion from k = 0 for
// the dark levels (p(k) = p(k − 1)·λ·(1/k)), and the single-precision Gaussian regime.
uchar ReferencePixel(Key key, int r, int c, int x, double gain, double offset, double sigma,
                     double shot) {
  using W = pixel_noise::Words;
  const std::uint32_t block = static_cast<std::uint32_t>(c / kBlock), o = c % kBlock;
  const std::uint32_t ctr0 = block * 16 + o % 16, word = o / 16;
  const W g = pixel_noise::Philox4x32(W{ctr0, static_cast<std::uint32_t>(r), 0, 0}, key);
  float z[4];
  pixel_noise::BoxMuller(g[0], g[1], z[0], z[1]);
  pixel_noise::BoxMuller(g[2], g[3], z[2], z[3]);
  const double signal = std::clamp(gain * x + offset, 0.0, 255.0);
  const double lambda = shot > 0 ? signal / shot : 0;
  if (lambda > 0 && lambda < kExactPoissonBelow) {
    const W u = pixel_noise::Philox4x32(W{ctr0, static_cast<std::uint32_t>(r), 1, 0}, key);
    const double uniform = (u[word] + 0.5) * 0x1p-32;
    int k = 0;
    double pk = std::exp(-lambda), cdf = pk;
    while (uniform >= cdf) pk *= lambda * (1.0 / ++k), cdf += pk;
    const double y = shot * k + sigma * z[word];
    return y <= 0 ? 0 : y >= 254.5 ? 255 : static_cast<uchar>(std::floor(y + 0.5));
  }
  const float s = std::min(
      std::max(static_cast<float>(gain) * static_cast<float>(x) + static_cast<float>(offset), 0.0f),
      255.0f);
  const float sd = std::sqrt(static_cast<float>(sigma * sigma) + static_cast<float>(shot) * s);
  const float y = std::min(std::max(s + sd * z[word] + 0.5f, 0.0f), 255.0f);
  return static_cast<uchar>(static_cast<int>(y));
}

cv::Mat Ramp(int rows, int cols) {
  cv::Mat img(rows, cols, CV_8UC1);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) img.at<uchar>(r, c) = static_cast<uchar>((7 * r + 3 * c) % 256);
  return img;
}

// The vectorised rows (whichever instruction set runs them) give exactly the scalar definition,
// in the Gaussian and in the exact-Poisson regime (λ < 20 for x < 19 here).
TEST(PixelNoise, VectorRowsEqualTheScalarDefinition) {
  CameraEffectsParams p;
  p.read_noise_std = 2.5;
  p.shot_noise_gain = 0.75;
  p.exposure.gain.base = 0.9;
  p.exposure.offset.base = -3.0;
  const cv::Mat ref = Ramp(37, 333);  // not a multiple of the block
  cv::Mat img = ref.clone();
  CameraEffects(p, 31).Apply(img, 12, 0.0);
  const Key key = FrameKey(31, 12);
  int mismatches = 0, dark = 0;
  for (int r = 0; r < img.rows; ++r) {
    for (int c = 0; c < img.cols; ++c) {
      const int x = ref.at<uchar>(r, c);
      dark += x < 19;
      mismatches += img.at<uchar>(r, c) != ReferencePixel(key, r, c, x, 0.9, -3.0, 2.5, 0.75);
    }
  }
  EXPECT_EQ(mismatches, 0);
  EXPECT_GT(dark, 500);
  // Compose of one sub-frame is Apply.
  cv::Mat composed;
  CameraEffects(p, 31).Compose({ref}, 12, 0.0, composed);
  EXPECT_EQ(cv::countNonZero(composed != img), 0);
}

// Rows drawn in reverse order, or split between two threads, give the same image.
TEST(PixelNoise, RowOrderAndThreadsDoNotMatter) {
  const cv::Mat in = Ramp(301, 517);
  std::vector<pixel_noise::PoissonLevel> levels(256);
  for (int x = 0; x < 256; ++x) levels[x] = pixel_noise::MakePoissonLevel(x < 40 ? x / 2.0 : 0.0);
  pixel_noise::FrameNoise f;
  f.key = FrameKey(5, 9);
  f.read_std = 1.5f, f.read_var = 2.25f, f.read_std_d = 1.5;
  f.shot_gain = 2.0f, f.shot_gain_d = 2.0;
  f.levels = levels.data(), f.dark_lo = 1, f.dark_hi = 39;
  auto rows = [&](cv::Mat& out, int first, int step, bool reverse) {
    for (int i = 0; i < in.rows; ++i) {
      const int r = reverse ? in.rows - 1 - i : i;
      if ((r - first) % step != 0) continue;
      pixel_noise::NoisyRow(f, static_cast<std::uint32_t>(r), in.ptr<uchar>(r), out.ptr<uchar>(r),
                            in.cols);
    }
  };
  cv::Mat forward(in.size(), CV_8UC1), backward(in.size(), CV_8UC1), threads(in.size(), CV_8UC1);
  rows(forward, 0, 1, false);
  rows(backward, 0, 1, true);
  std::thread even([&] { rows(threads, 0, 2, true); });
  std::thread odd([&] { rows(threads, 1, 2, false); });
  even.join();
  odd.join();
  EXPECT_EQ(cv::countNonZero(forward != backward), 0);
  EXPECT_EQ(cv::countNonZero(forward != threads), 0);
  EXPECT_GT(cv::countNonZero(forward != in), 0.5 * in.total());
}

// Pixel (r, c) has the same noise in a 256 × 256 and a 100 × 130 image.
TEST(PixelNoise, ImageSizeDoesNotMatter) {
  CameraEffectsParams p;
  p.read_noise_std = 4.0;
  const CameraEffects fx(p, 3);
  cv::Mat big = Flat(256, 256, 100), small = Flat(100, 130, 100);
  fx.Apply(big, 4, 0.0);
  fx.Apply(small, 4, 0.0);
  EXPECT_EQ(cv::countNonZero(big(cv::Rect(0, 0, 130, 100)) != small), 0);
}

// Blur with noise: the mean of 4 sub-frames (levels 100, 101, 102, 103 → 101.5) plus one draw
// of read noise, rounded once: mean 101.5 and variance σ² + 1/12 within 4 SE.
TEST(PixelNoise, ComposeNoiseOnTheMean) {
  CameraEffectsParams p;
  p.read_noise_std = 3.0;
  p.exposure_time_s = 0.005;
  p.blur_subframes = 4;
  std::vector<cv::Mat> subs;
  for (int i = 0; i < 4; ++i) subs.push_back(Flat(512, 512, 100 + i));
  cv::Mat out;
  CameraEffects(p, 11).Compose(subs, 6, 0.0, out);
  const double n = static_cast<double>(out.total());
  double s1 = 0, s2 = 0;
  for (int r = 0; r < out.rows; ++r) {
    for (int c = 0; c < out.cols; ++c) {
      const double d = out.at<uchar>(r, c) - 101.5;
      s1 += d, s2 += d * d;
    }
  }
  const double mean = s1 / n, var = s2 / n - mean * mean, expected = 9.0 + 1.0 / 12;
  std::printf("[ measured ] compose 4 sub-frames: mean %.4f (101.5), var %.4f (%.4f)\n",
              101.5 + mean, var, expected);
  EXPECT_NEAR(mean, 0.0, 4 * std::sqrt(expected / n));
  EXPECT_NEAR(var, expected, 4 * expected * std::sqrt(2 / n));
}

}  // namespace
}  // namespace ibvs
