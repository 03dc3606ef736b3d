#include "camera_effects/camera_effects.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

#include "camera_effects/pixel_noise.hpp"

namespace ibvs {

namespace {

constexpr double kTwoPi = 6.283185307179586476925286766559;

/// ADC: round half up and clip to [0, 255] (NaN → 0).
inline uchar Quantise(double y) {
  if (!(y > 0.0)) return 0;
  if (y >= 254.5) return 255;
  return static_cast<uchar>(std::floor(y + 0.5));
}

/// Steps 1 and 3 of the header for one input level, precomputed once per frame: the exposed
/// signal and whether its shot noise is drawn as exact Poisson.
struct Level {
  double signal = 0;  ///< after exposure and saturation, grey levels
  double lambda = 0;  ///< mean electron count when drawn as exact Poisson, else 0
};

class PixelPipeline {
 public:
  PixelPipeline(const CameraEffectsParams& p, double t_s)
      : gain_(p.exposure.gain.At(t_s)),
        offset_(p.exposure.offset.At(t_s)),
        read_std_(p.read_noise_std),
        shot_gain_(p.shot_noise_gain) {}

  /// The level of input signal x (grey levels, not yet rounded).
  Level MakeLevel(double x) const {
    Level l;
    // 1. Exposure, saturated (full well).
    l.signal = std::clamp(gain_ * x + offset_, 0.0, 255.0);
    // 3. Shot noise on the collected signal: exact Poisson for few electrons, else Gaussian,
    //    which then merges with the read noise into one normal of variance σ_r² + g·s
    //    (pixel_noise.cpp computes that variance per pixel).
    if (shot_gain_ > 0.0) {
      const double lambda = l.signal / shot_gain_;
      if (lambda < kExactPoissonBelow) l.lambda = lambda;
    }
    return l;
  }

  /// The noisy path's constants for a frame whose input values k = 0 … count−1 are sums of n
  /// sub-frames (mean k/n) with levels[k] = MakeLevel(k/n); `poisson` (count entries) receives
  /// the exact-Poisson levels.
  pixel_noise::FrameNoise Noise(std::uint64_t seed, long frame_index, int n, const Level* levels,
                                int count, pixel_noise::PoissonLevel* poisson) const {
    pixel_noise::FrameNoise f;
    const std::uint64_t h =
        HashSeed(seed, pixel_noise::kPixelNoiseStream, static_cast<std::uint64_t>(frame_index));
    f.key = {static_cast<std::uint32_t>(h), static_cast<std::uint32_t>(h >> 32)};
    f.gain = static_cast<float>(gain_ / n);
    f.offset = static_cast<float>(offset_);
    f.read_std = static_cast<float>(read_std_);
    f.read_var = static_cast<float>(read_std_ * read_std_);
    f.shot_gain = static_cast<float>(shot_gain_);
    f.read_std_d = read_std_;
    f.shot_gain_d = shot_gain_;
    if (shot_gain_ > 0.0) {
      // The exact-Poisson levels are one interval of input values (the signal is monotone in
      // the input), which lets a block skip the Poisson pass after one vectorised range test.
      f.levels = poisson;
      for (int k = 0; k < count; ++k) {
        poisson[k] = pixel_noise::MakePoissonLevel(levels[k].lambda);
        if (levels[k].lambda > 0.0) {
          f.dark_lo = std::min(f.dark_lo, k);
          f.dark_hi = std::max(f.dark_hi, k);
        }
      }
    }
    return f;
  }

 private:
  double gain_, offset_, read_std_, shot_gain_;
};

/// Row r of the sum of the sub-frames (S: std::uint16_t while 255·n fits, else std::int32_t).
template <class S>
void SumRow(const std::vector<cv::Mat>& subframes, int r, S* sum, int cols) {
  const uchar* first = subframes.front().ptr<uchar>(r);
  for (int c = 0; c < cols; ++c) sum[c] = first[c];
  for (std::size_t i = 1; i < subframes.size(); ++i) {
    const uchar* row = subframes[i].ptr<uchar>(r);
    for (int c = 0; c < cols; ++c) sum[c] = static_cast<S>(sum[c] + row[c]);
  }
}

/// Compose's pixel loop: sums of a row are taken before the row is written, so `out` may alias
/// a sub-frame. Without noise, a table of the quantised levels; with noise, the counter-based
/// rows of pixel_noise.hpp.
template <class S>
void ComposeRows(const std::vector<cv::Mat>& subframes, const std::vector<Level>& levels,
                 const pixel_noise::FrameNoise* noise, cv::Mat& out) {
  const int rows = out.rows, cols = out.cols;
  std::vector<S> sum(static_cast<std::size_t>(cols));
  std::vector<uchar> lut;
  if (!noise) {
    lut.resize(levels.size());
    for (std::size_t k = 0; k < levels.size(); ++k) lut[k] = Quantise(levels[k].signal);
  }
  for (int r = 0; r < rows; ++r) {
    SumRow(subframes, r, sum.data(), cols);
    uchar* o = out.ptr<uchar>(r);
    if (noise) {
      pixel_noise::NoisyRow(*noise, static_cast<std::uint32_t>(r), sum.data(), o, cols);
    } else {
      for (int c = 0; c < cols; ++c) o[c] = lut[sum[c]];
    }
  }
}

void RequireGray(const cv::Mat& m, const char* what) {
  if (m.empty() || m.type() != CV_8UC1) {
    throw std::invalid_argument(std::string(what) + ": expected a non-empty CV_8UC1 image");
  }
}

void Require(bool ok, const std::string& field, const char* expectation) {
  if (!ok) {
    throw std::invalid_argument("CameraEffectsParams." + field + ": expected " + expectation);
  }
}

void ValidateProfile(const TimeProfile& f, const std::string& name) {
  Require(std::isfinite(f.base) && std::isfinite(f.sine_amplitude) &&
              std::isfinite(f.sine_phase_rad) && std::isfinite(f.ramp_rate_per_s) &&
              std::isfinite(f.ramp_start_s),
          name, "finite values");
  Require(std::isfinite(f.sine_frequency_hz) && f.sine_frequency_hz >= 0,
          name + ".sine_frequency_hz", "a finite value >= 0");
  Require(f.ramp_duration_s >= 0, name + ".ramp_duration_s", ">= 0 (may be infinite)");
}

}  // namespace

double TimeProfile::At(double t_s) const {
  double f = base;
  if (sine_amplitude != 0.0) {
    f += sine_amplitude * std::sin(kTwoPi * sine_frequency_hz * t_s + sine_phase_rad);
  }
  if (ramp_rate_per_s != 0.0) {
    f += ramp_rate_per_s * std::clamp(t_s - ramp_start_s, 0.0, ramp_duration_s);
  }
  return f;
}

void CameraEffectsParams::Validate() const {
  Require(std::isfinite(read_noise_std) && read_noise_std >= 0, "read_noise_std",
          "a finite value >= 0 (grey levels)");
  Require(std::isfinite(shot_noise_gain) && shot_noise_gain >= 0, "shot_noise_gain",
          "a finite value >= 0 (grey levels per electron)");
  ValidateProfile(exposure.gain, "exposure.gain");
  ValidateProfile(exposure.offset, "exposure.offset");
  Require(latency_frames >= 0, "latency_frames", "an integer >= 0");
  Require(drop_probability >= 0 && drop_probability <= 1, "drop_probability", "a value in [0, 1]");
  for (const DropBurst& b : bursts) {
    Require(std::isfinite(b.start_s) && std::isfinite(b.duration_s) && b.duration_s >= 0, "bursts",
            "finite start_s and duration_s >= 0 (s)");
  }
  Require(std::isfinite(exposure_time_s) && exposure_time_s >= 0, "exposure_time_s",
          "a finite value >= 0 (s)");
  Require(blur_subframes >= 1, "blur_subframes", "an integer >= 1");
}

std::uint64_t HashSeed(std::uint64_t seed, std::uint64_t stream, std::uint64_t index) {
  // splitmix64 finaliser applied to each word in turn.
  auto mix = [](std::uint64_t z) {
    z += 0x9E3779B97F4A7C15ULL;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  };
  return mix(mix(mix(seed) ^ stream) ^ index);
}

std::vector<double> SubframeTimes(double t_capture_s, double exposure_time_s, int n) {
  if (n < 1) throw std::invalid_argument("SubframeTimes: n must be >= 1");
  if (!(exposure_time_s >= 0)) {
    throw std::invalid_argument("SubframeTimes: exposure_time_s must be >= 0");
  }
  std::vector<double> t(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) t[i] = t_capture_s - exposure_time_s * (1.0 - (i + 0.5) / n);
  return t;
}

cv::Mat AverageSubframes(const std::vector<cv::Mat>& subframes) {
  if (subframes.empty()) throw std::invalid_argument("AverageSubframes: no sub-frames");
  const cv::Mat& first = subframes.front();
  RequireGray(first, "AverageSubframes");
  for (const cv::Mat& m : subframes) {
    RequireGray(m, "AverageSubframes");
    if (m.size() != first.size()) {
      throw std::invalid_argument("AverageSubframes: sub-frames differ in size");
    }
  }
  const int n = static_cast<int>(subframes.size());
  if (n == 1) return first.clone();
  // Integer sums, then round half up: ⌊(Σ + ⌊n/2⌋) / n⌋.
  cv::Mat out(first.size(), CV_8UC1);
  std::vector<int> sum(static_cast<std::size_t>(first.cols));
  for (int r = 0; r < first.rows; ++r) {
    std::fill(sum.begin(), sum.end(), n / 2);
    for (const cv::Mat& m : subframes) {
      const uchar* row = m.ptr<uchar>(r);
      for (int c = 0; c < first.cols; ++c) sum[c] += row[c];
    }
    uchar* o = out.ptr<uchar>(r);
    for (int c = 0; c < first.cols; ++c) o[c] = static_cast<uchar>(sum[c] / n);
  }
  return out;
}

CameraEffects::CameraEffects(const CameraEffectsParams& params, std::uint64_t seed)
    : params_(params), seed_(seed) {
  params_.Validate();
}

void CameraEffects::Apply(cv::Mat& gray, long frame_index, double t_s) const {
  RequireGray(gray, "CameraEffects::Apply");
  const bool noise = params_.has_noise();
  if (!noise && params_.exposure.is_identity()) return;
  // One table of levels per frame (the input has 256 levels).
  PixelPipeline pipeline(params_, t_s);
  std::array<Level, 256> levels;
  for (int x = 0; x < 256; ++x) levels[x] = pipeline.MakeLevel(x);
  if (!noise) {
    std::array<uchar, 256> lut;
    for (int x = 0; x < 256; ++x) lut[x] = Quantise(levels[x].signal);
    for (int r = 0; r < gray.rows; ++r) {
      uchar* row = gray.ptr<uchar>(r);
      for (int c = 0; c < gray.cols; ++c) row[c] = lut[row[c]];
    }
    return;
  }
  // The noise of pixel (r, c) is a function of (seed, frame, r, c, its level) alone.
  std::array<pixel_noise::PoissonLevel, 256> poisson;
  const pixel_noise::FrameNoise f =
      pipeline.Noise(seed_, frame_index, 1, levels.data(), 256, poisson.data());
  for (int r = 0; r < gray.rows; ++r) {
    uchar* row = gray.ptr<uchar>(r);
    pixel_noise::NoisyRow(f, static_cast<std::uint32_t>(r), row, row, gray.cols);
  }
}

void CameraEffects::Compose(const std::vector<cv::Mat>& subframes, long frame_index, double t_s,
                            cv::Mat& out) const {
  if (subframes.empty()) throw std::invalid_argument("CameraEffects::Compose: no sub-frames");
  const cv::Mat& first = subframes.front();
  for (const cv::Mat& m : subframes) {
    RequireGray(m, "CameraEffects::Compose");
    if (m.size() != first.size()) {
      throw std::invalid_argument("CameraEffects::Compose: sub-frames differ in size");
    }
  }
  const int rows = first.rows, cols = first.cols;
  const double n = static_cast<double>(subframes.size());
  // One level per possible sum 0 … 255·n: the mean is sum / n.
  PixelPipeline pipeline(params_, t_s);
  std::vector<Level> levels(static_cast<std::size_t>(255 * subframes.size() + 1));
  for (std::size_t k = 0; k < levels.size(); ++k) levels[k] = pipeline.MakeLevel(k / n);
  std::vector<pixel_noise::PoissonLevel> poisson;
  pixel_noise::FrameNoise f;
  if (params_.has_noise()) {
    poisson.resize(levels.size());
    f = pipeline.Noise(seed_, frame_index, static_cast<int>(subframes.size()), levels.data(),
                       static_cast<int>(levels.size()), poisson.data());
  }
  const pixel_noise::FrameNoise* noise = params_.has_noise() ? &f : nullptr;
  out.create(rows, cols, CV_8UC1);
  // 16-bit sums (twice the lanes of 32-bit ones) while 255·n fits.
  if (levels.size() <= 65536) {
    ComposeRows<std::uint16_t>(subframes, levels, noise, out);
  } else {
    ComposeRows<std::int32_t>(subframes, levels, noise, out);
  }
}

std::vector<double> CameraEffects::SubframeTimesFor(double t_capture_s) const {
  if (!params_.has_blur()) return {t_capture_s};
  return SubframeTimes(t_capture_s, params_.exposure_time_s, params_.blur_subframes);
}

}  // namespace ibvs
