// Camera realism applied to rendered images: exposure (gain and offset over time), motion blur
// by sub-frame averaging, read and shot noise, quantisation. Frame latency and dropped frames
// are in frame_delay_line.hpp. Every effect is off by default; with the defaults, Apply leaves
// the image untouched and Compose of one sub-frame returns it unchanged.
//
// Inputs are CV_8UC1 grey images (height × width, grey levels 0–255) as the renderer produces
// them, the frame index (0, 1, 2, … per camera period) and the capture time t_s (s). Nothing
// here knows of MuJoCo, YAML or logging.
//
// Order of effects, following the physics of a CMOS sensor:
//   1. exposure   y = g(t)·x + o(t), saturated to [0, 255] (g: gain, dimensionless; o: offset,
//                 grey levels) — a change of scene brightness / exposure / analogue gain scales
//                 the light collected, so it acts on the clean signal, and a full pixel well
//                 clips it;
//   2. blur       the mean of n sub-frame renders across the exposure window (SubframeTimes):
//                 the pixel integrates light over the exposure. Steps 1 and 2 commute (the
//                 exposure map is affine) except where saturation clips;
//   3. noise      shot noise (photon counting, variance ∝ the collected signal, so it must see
//                 the exposed and blurred signal) plus read noise (signal-independent, added by
//                 the read-out electronics after the charge is collected);
//   4. quantise   the ADC: round half up, clip to [0, 255] — once, at the end, so the noise is
//                 not dithered away by an earlier rounding.
// Compose() runs 1–4 on a set of sub-frames in floating point with a single rounding. Apply()
// runs 1, 3, 4 in place on one image (no blur, or sub-frames averaged before with
// AverageSubframes, which rounds once more).
//
// Noise model (grey levels, after exposure), per pixel with signal s ≥ 0:
//   read noise  n_r ~ N(0, σ_r²),                 σ_r = read_noise_std;
//   shot noise  s/g photo-electrons, Poisson:     Var = g·s,   g = shot_noise_gain (grey levels
//               per electron). Exact Poisson g·K, K ~ Poisson(λ) (CDF inversion with one
//               uniform) for a mean count λ = s/g < kExactPoissonBelow; Gaussian N(s, g·s) above
//               (the Poisson skewness 1/√λ < 0.22 there). The mean stays s either way.
//   In the Gaussian regime shot and read noise are one normal of variance σ_r² + g·s.
// Random numbers (pixel_noise.hpp): counter-based, Philox-4x32-10 of (pixel column block, row,
// stream) under a per-frame key, normals by a branch-free single-precision Box–Muller (two
// normals per two uniforms, |z − z_exact| < 10⁻⁶, truncated at |z| ≤ 5.77, a missing mass of
// 6·10⁻⁸), so the pixel loop vectorises (SSE2, and AVX2 / AVX-512 clones chosen at load time on
// x86-64 Linux, all giving the same bits).
// Cost per 700 × 700 frame (thread CPU time, medians of 41 alternating runs of the former and
// the present code on the shared 2-core machine under load ≈ 5; bench_camera_effects runs the
// same cases): read noise 1.15 ms, 2.3 ns/pixel (9.6 ms with the former per-pixel mt19937_64 +
// polar method; ≈ 20 ms of wall time per frame in the closed loop under load), read + shot
// noise 1.3 ms, blur composition of 4 sub-frames with read noise 1.2 ms (10 ms before), without
// noise 0.23 ms (1.5 ms before). Exact-Poisson pixels are drawn only in 64-pixel blocks that
// contain one, ≈ 10–20 ns each: a scene with 9 % dark pixels 2.0 ms (11 ms before), an all-dark
// frame 5.6 ms (27 ms before); ≤ 2 % of a thesis-scene frame is dark. Exposure alone is a 256-entry
// table; everything off costs nothing.
// Determinism: the noise of a frame depends only on (seed, frame_index, image): the key is
// HashSeed(seed, pixel-noise stream, frame_index) and each pixel's numbers are a function of
// (key, row, column) alone — there is no generator state, so they do not depend on call history
// (which frames were processed before, or in which order), on the order in which rows are
// visited or on a thread split, nor on the image size (pixel (r, c) of a crop gets the same
// draw). The normals use only integer and correctly rounded IEEE operations (no libm call, no
// fused multiply-add), so a seed gives the same bits with every compiler and standard library on
// IEEE-754 machines (the time profiles and the exact-Poisson e^−λ use libm). Without noise,
// nothing here draws a random number.
#pragma once

#include <cstdint>
#include <limits>
#include <opencv2/core.hpp>
#include <vector>

namespace ibvs {

/// A scalar function of time, the sum of a constant, a sinusoid and a clamped ramp:
///   f(t) = base + sine_amplitude · sin(2π sine_frequency_hz · t + sine_phase_rad)
///               + ramp_rate_per_s · clamp(t − ramp_start_s, 0, ramp_duration_s).
/// Units are those of `base` (gain: dimensionless; offset: grey levels).
struct TimeProfile {
  double base = 0.0;
  double sine_amplitude = 0.0;
  double sine_frequency_hz = 0.0;
  double sine_phase_rad = 0.0;
  double ramp_rate_per_s = 0.0;  ///< units of base per second
  double ramp_start_s = 0.0;
  double ramp_duration_s = std::numeric_limits<double>::infinity();  ///< then held constant

  double At(double t_s) const;
  /// True when f(t) = base for every t.
  bool is_constant() const { return sine_amplitude == 0.0 && ramp_rate_per_s == 0.0; }
};

/// Exposure / brightness over time: y = gain(t)·x + offset(t), saturated to [0, 255].
struct ExposureModel {
  TimeProfile gain{1.0};    ///< dimensionless
  TimeProfile offset{0.0};  ///< grey levels
  bool is_identity() const {
    return gain.is_constant() && gain.base == 1.0 && offset.is_constant() && offset.base == 0.0;
  }
};

/// No frame is delivered while t ∈ [start_s, start_s + duration_s) (delivery time, s).
struct DropBurst {
  double start_s = 0.0;
  double duration_s = 0.0;
};

struct CameraEffectsParams {
  double read_noise_std = 0.0;   ///< σ_r, grey levels
  double shot_noise_gain = 0.0;  ///< g, grey levels per electron (Var = g·signal); 0 = off
  ExposureModel exposure;
  int latency_frames = 0;         ///< k: the frame delivered now was captured k periods ago
  double drop_probability = 0.0;  ///< per captured frame, independent, in [0, 1]
  std::vector<DropBurst> bursts;  ///< intervals of delivery time without frames
  double exposure_time_s = 0.0;   ///< T, length of the exposure window ending at capture
  int blur_subframes = 1;         ///< n renders averaged across the window (1 = no blur)

  /// Throws std::invalid_argument naming the field when a value is out of range.
  void Validate() const;
  bool has_noise() const { return read_noise_std > 0.0 || shot_noise_gain > 0.0; }
  bool has_blur() const { return exposure_time_s > 0.0 && blur_subframes > 1; }
};

/// Mean count below which shot noise is drawn from an exact Poisson distribution.
inline constexpr double kExactPoissonBelow = 20.0;

/// splitmix64 of (seed, stream, index): well-mixed, independent sub-seeds. Streams keep
/// different consumers of one seed (pixel noise, frame drops) uncorrelated.
std::uint64_t HashSeed(std::uint64_t seed, std::uint64_t stream, std::uint64_t index);

/// Times (s) at which to render n sub-frames for an exposure window [t − T, t] that ends at the
/// capture time t: the midpoints of n equal slices, t − T + (i + ½)·T/n, i = 0 … n−1 (midpoint
/// quadrature of the exposure integral; their mean is t − T/2). T = 0 gives n copies of t.
/// Throws std::invalid_argument when n < 1 or T < 0.
std::vector<double> SubframeTimes(double t_capture_s, double exposure_time_s, int n);

/// Pixel-wise mean of n ≥ 1 CV_8UC1 images of one size, rounded half up:
///   out = ⌊(Σ x_i + ⌊n/2⌋) / n⌋   (integer arithmetic, exact; e.g. mean 0.5 → 1, 1/3 → 0).
/// Throws std::invalid_argument on an empty list or mismatched sizes or types.
cv::Mat AverageSubframes(const std::vector<cv::Mat>& subframes);

/// Exposure, sub-frame averaging, noise and quantisation with fixed parameters and seed.
class CameraEffects {
 public:
  /// Validates `params` (std::invalid_argument).
  CameraEffects(const CameraEffectsParams& params, std::uint64_t seed);

  /// Exposure, noise and quantisation of one CV_8UC1 image, in place (steps 1, 3, 4). A no-op
  /// with exposure identity and noise off. No allocation.
  void Apply(cv::Mat& gray, long frame_index, double t_s) const;

  /// Steps 1–4 on the sub-frames rendered at SubframeTimes(t_s, …): float mean, exposure,
  /// noise, one rounding. `out` is (re)allocated only when its size or type differs.
  void Compose(const std::vector<cv::Mat>& subframes, long frame_index, double t_s,
               cv::Mat& out) const;

  /// SubframeTimes(t_capture_s, params.exposure_time_s, params.blur_subframes), or {t} without
  /// blur.
  std::vector<double> SubframeTimesFor(double t_capture_s) const;

  const CameraEffectsParams& params() const { return params_; }
  std::uint64_t seed() const { return seed_; }

 private:
  CameraEffectsParams params_;
  std::uint64_t seed_;
};

}  // namespace ibvs
