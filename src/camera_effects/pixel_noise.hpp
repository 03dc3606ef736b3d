// Counter-based pixel noise for camera_effects.cpp (internal; exposed for the tests).
//
// Every random number is a pure function of (key, counter): Philox-4x32-10 (Salmon et al.,
// "Parallel random numbers: as easy as 1, 2, 3", SC 2011) maps a 128-bit counter and a 64-bit
// key to four 32-bit words. There is no generator state, so the noise of pixel (r, c) does not
// depend on the order in which rows or pixels are visited, on the thread that draws them, or on
// the width or height of the image. Pixel (r, c) lies in block j = ⌊c/64⌋ at offset o = c mod 64
// and uses the counter (16j + o mod 16, r, stream, 0): its normal is the cosine (o < 16, or
// 32 ≤ o < 48) or the sine (the other two quarters) of the Box–Muller pair of words (0, 1)
// (o < 32) or (2, 3); its Poisson uniform is word ⌊o/16⌋ of the Poisson stream. The key is
// (low, high) 32 bits of HashSeed(seed, kPixelNoiseStream, frame index).
//
// Normals: Box–Muller on each pair of words (w0 → radius, w1 → angle), two normals per two
// uniforms, branch-free, in single precision with polynomials (no libm call), so the block loop
// auto-vectorises and gives the same bits on every IEEE-754 machine (the file is compiled with
// -ffp-contract=off, so no fused multiply-add changes the rounding):
//   u = (⌊w0/2⁸⌋ + 1)·2⁻²⁴ ∈ (0, 1],  R = √(−2 ln u),
//   θ = q·π/2 + φ,  q = ⌊w1/2³⁰⌋,  φ = ((⌊w1/2⁶⌋ mod 2²⁴) + ½)·2⁻²⁴·π/2 − π/4,
//   z₀ = R cos θ, z₁ = R sin θ.
// Accuracy (test_pixel_noise.cpp, TransformAccuracy): ln u within 2.8·10⁻⁷ (relative) of the
// exact value for every one of the 2²⁴ radius uniforms, sin and cos within 9·10⁻⁸, so
// |z − z_exact| < 10⁻⁶ (6.1·10⁻⁷ over 2²⁰ random word pairs) — 10⁻⁵ grey levels at σ = 10. The
// 24-bit radius uniform truncates the distribution at R ≤ √(48 ln 2) = 5.77, a missing mass of
// 2⁻²⁴ = 6·10⁻⁸ per pair.
#pragma once

#include <array>
#include <cstdint>

namespace ibvs::pixel_noise {

/// Pixels per block (16 counters × 4 words).
inline constexpr int kBlock = 64;
inline constexpr int kCountersPerBlock = kBlock / 4;

/// HashSeed stream of the per-frame key: key = HashSeed(seed, kPixelNoiseStream, frame index).
inline constexpr std::uint64_t kPixelNoiseStream = 0x70697865'6c6e6f69ULL;  // "pixelnoi"

/// Counter word 2 of each use, so the normals and the Poisson uniforms are independent.
inline constexpr std::uint32_t kGaussianStream = 0;
inline constexpr std::uint32_t kPoissonStream = 1;

using Words = std::array<std::uint32_t, 4>;

/// Philox-4x32-10 of counter `ctr` under `key` (scalar; the block functions inline the same
/// rounds).
Words Philox4x32(Words ctr, std::array<std::uint32_t, 2> key);

/// Box–Muller of one pair of words: z0 = R cos θ, z1 = R sin θ (see the file comment).
void BoxMuller(std::uint32_t w0, std::uint32_t w1, float& z0, float& z1);

/// Single-precision ln u for u in [2⁻¹²⁶, 1] (normal, positive), and sin/cos of |φ| ≤ π/4: the
/// approximations BoxMuller uses, exposed for the accuracy test.
float LogApprox(float u);
void SinCosApprox(float phi, float& s, float& c);

/// Normals of the 64 pixels of block `block` of row `row`: z[o] for o = 0 … 63.
void GaussianBlock(std::array<std::uint32_t, 2> key, std::uint32_t row, std::uint32_t block,
                   float* z);

/// Raw words of the Poisson stream for the 64 pixels of a block: u[o] for o = 0 … 63.
void UniformBlock(std::array<std::uint32_t, 2> key, std::uint32_t row, std::uint32_t block,
                  std::uint32_t* u);

/// Exact Poisson regime of one input level: mean count λ (0: the Gaussian regime), p(0) = e^−λ,
/// and the number of CDF steps after which every uniform has found its count.
struct PoissonLevel {
  double lambda = 0;
  double p0 = 1;
  int steps = 0;
};

/// The level of mean count λ ≥ 0 (λ = 0: the Gaussian regime).
PoissonLevel MakePoissonLevel(double lambda);

/// What one frame's noise needs; the signal of input value x (a grey level, or a sum of n
/// sub-frame levels) is s = clamp(gain·x + offset, 0, 255), with gain already divided by n.
struct FrameNoise {
  std::array<std::uint32_t, 2> key{};
  float gain = 1, offset = 0;            ///< exposure on the input value
  float read_std = 0;                    ///< σ_r, grey levels
  float read_var = 0;                    ///< σ_r², grey levels²
  float shot_gain = 0;                   ///< g, grey levels per electron (0: no shot noise)
  double read_std_d = 0;                 ///< σ_r in double, for the exact-Poisson pixels
  double shot_gain_d = 0;                ///< g in double, for the exact-Poisson pixels
  const PoissonLevel* levels = nullptr;  ///< per input value when shot noise is on, else null
  int dark_lo = 1, dark_hi = 0;  ///< input values that may be exact Poisson (empty: lo > hi)
};

/// Noise and quantisation of one row: out[c] from in[c], c = 0 … cols−1 (steps 1, 3, 4 of
/// camera_effects.hpp): round(s + √(σ_r² + g·s)·z) (g = 0 without shot noise), or
/// round(g·K + σ_r·z) with K ~ Poisson(λ) where levels[in[c]].λ > 0; rounded half up and clipped
/// to [0, 255]. `in` and `out` may be the same buffer.
void NoisyRow(const FrameNoise& f, std::uint32_t row, const std::uint8_t* in, std::uint8_t* out,
              int cols);
void NoisyRow(const FrameNoise& f, std::uint32_t row, const std::uint16_t* in, std::uint8_t* out,
              int cols);
void NoisyRow(const FrameNoise& f, std::uint32_t row, const std::int32_t* in, std::uint8_t* out,
              int cols);

}  // namespace ibvs::pixel_noise
