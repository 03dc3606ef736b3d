// Per-frame cost of the camera effects at 700 × 700 (the realistic scenarios' size): read noise,
// read + shot noise (a scene with 9 % dark, exact-Poisson pixels, and an all-dark frame), the
// raw normals alone, and blur composition of 4 sub-frames with and without noise.
#include <benchmark/benchmark.h>

#include <vector>

#include "camera_effects/camera_effects.hpp"
#include "camera_effects/pixel_noise.hpp"

namespace ibvs {
namespace {

constexpr int kSide = 700;

// Bright ground with a gradient and dark discs of level 10 (9 % of the pixels).
cv::Mat Scene(int shift) {
  cv::Mat m(kSide, kSide, CV_8UC1);
  for (int r = 0; r < kSide; ++r) {
    for (int c = 0; c < kSide; ++c) {
      const int dx = (c + shift) % 120 - 60, dy = r % 120 - 60;
      m.at<uchar>(r, c) = static_cast<uchar>(dx * dx + dy * dy < 400 ? 10 : 150 + (r + c) / 20);
    }
  }
  return m;
}

void Apply(benchmark::State& state, double read, double shot, bool dark) {
  CameraEffectsParams p;
  p.read_noise_std = read;
  p.shot_noise_gain = shot;
  const CameraEffects fx(p, 1);
  const cv::Mat scene = dark ? cv::Mat(kSide, kSide, CV_8UC1, cv::Scalar(10)) : Scene(0);
  cv::Mat img;
  long k = 0;
  for (auto _ : state) {
    scene.copyTo(img);
    fx.Apply(img, k++, 0.0);
    benchmark::DoNotOptimize(img.data);
  }
  state.SetItemsProcessed(state.iterations() * kSide * kSide);
}

void Compose(benchmark::State& state, double read) {
  CameraEffectsParams p;
  p.read_noise_std = read;
  p.exposure_time_s = 0.005;
  p.blur_subframes = 4;
  const CameraEffects fx(p, 1);
  std::vector<cv::Mat> subframes;
  for (int i = 0; i < 4; ++i) subframes.push_back(Scene(i));
  cv::Mat out;
  long k = 0;
  for (auto _ : state) {
    fx.Compose(subframes, k++, 0.0, out);
    benchmark::DoNotOptimize(out.data);
  }
  state.SetItemsProcessed(state.iterations() * kSide * kSide);
}

void Normals(benchmark::State& state) {
  std::vector<float> z(static_cast<std::size_t>(kSide) * 704);
  for (auto _ : state) {
    for (std::uint32_t r = 0; r < kSide; ++r) {
      for (std::uint32_t b = 0; b < 11; ++b) {
        pixel_noise::GaussianBlock({1, 2}, r, b, &z[(r * 11 + b) * pixel_noise::kBlock]);
      }
    }
    benchmark::DoNotOptimize(z.data());
  }
  state.SetItemsProcessed(state.iterations() * kSide * 704);
}

BENCHMARK_CAPTURE(Apply, read_3, 3.0, 0.0, false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(Apply, read_3_shot_1, 3.0, 1.0, false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(Apply, read_3_shot_1_all_dark, 3.0, 1.0, true)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(Compose, subframes_4_read_3, 3.0)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(Compose, subframes_4_noise_off, 0.0)->Unit(benchmark::kMillisecond);
BENCHMARK(Normals)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace ibvs

BENCHMARK_MAIN();
