// Compiled with -fno-math-errno (std::sqrt then has no error branch, so the loops vectorise) and
// -ffp-contract=off (src/camera_effects/CMakeLists.txt): the vector body and the scalar tail of
// a loop round identically, whatever the target's FMA support.
#include "camera_effects/pixel_noise.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

// The block loops are also compiled for AVX2 and AVX-512F (two and four times the lanes of
// SSE2), chosen at load time on x86-64 Linux with GCC. Every operation is an integer one or a
// correctly rounded IEEE one (+ − × ÷ √, conversions), so all versions give the same bits.
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__linux__) && \
    !defined(__SANITIZE_ADDRESS__)
#define IBVS_NOISE_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
#else
#define IBVS_NOISE_CLONES
#endif
// The block loops must be inlined into each clone to be compiled for its target.
#if defined(__GNUC__)
#define IBVS_NOISE_INLINE inline __attribute__((always_inline))
#else
#define IBVS_NOISE_INLINE inline
#endif

namespace ibvs::pixel_noise {

namespace {

using u32 = std::uint32_t;
using u64 = std::uint64_t;

// Philox-4x32 multipliers and Weyl key increments (Salmon et al. 2011, table 2).
constexpr u32 kM0 = 0xD2511F53u, kM1 = 0xCD9E8D57u;
constexpr u32 kW0 = 0x9E3779B9u, kW1 = 0xBB67AE85u;
constexpr int kRounds = 10;

inline u32 FloatBits(float f) {
  u32 b;
  std::memcpy(&b, &f, sizeof b);
  return b;
}
inline float BitsFloat(u32 b) {
  float f;
  std::memcpy(&f, &b, sizeof f);
  return f;
}

// Ten Philox rounds on (c0, c1, c2, c3), in place. Inlined into the block loops, where the
// 32×32 → 64-bit products vectorise (pmuludq).
IBVS_NOISE_INLINE void Rounds(u32& c0, u32& c1, u32& c2, u32& c3, u32 k0, u32 k1) {
  for (int r = 0; r < kRounds; ++r) {
    const u64 p0 = static_cast<u64>(kM0) * c0;
    const u64 p1 = static_cast<u64>(kM1) * c2;
    const u32 n0 = static_cast<u32>(p1 >> 32) ^ c1 ^ k0;
    const u32 n2 = static_cast<u32>(p0 >> 32) ^ c3 ^ k1;
    c1 = static_cast<u32>(p1);
    c3 = static_cast<u32>(p0);
    c0 = n0;
    c2 = n2;
    k0 += kW0;
    k1 += kW1;
  }
}

// ln u: u = m·2^e with m in [√½, √2) (exponent read from the bits, offset so that the split is
// at √½), ln m = 2 atanh t, t = (m − 1)/(m + 1), |t| ≤ 0.1716, atanh series to t⁷ (truncation
// 2t⁹/9 < 3·10⁻⁸); ln 2 split in two floats so e·ln 2 is exact to 2·10⁻¹⁰.
IBVS_NOISE_INLINE float Log(float u) {
  constexpr u32 kSqrtHalf = 0x3f3504f3u;  // √½ in single precision
  const u32 shifted = FloatBits(u) + (0x3f800000u - kSqrtHalf);
  const float e = static_cast<float>(static_cast<int>(shifted >> 23) - 127);
  const float m = BitsFloat((shifted & 0x007fffffu) + kSqrtHalf);
  const float t = (m - 1.0f) / (m + 1.0f);
  const float t2 = t * t;
  const float p = t * (2.0f + t2 * (2.0f / 3.0f + t2 * (2.0f / 5.0f + t2 * (2.0f / 7.0f))));
  constexpr float kLn2Hi = 0.693145751953125f;       // 15 significant bits: e·kLn2Hi is exact
  constexpr float kLn2Lo = 1.4286068202862268e-06f;  // ln 2 − kLn2Hi
  return (e * kLn2Hi + p) + e * kLn2Lo;
}

// Taylor polynomials on |φ| ≤ π/4: truncation φ¹¹/11! < 2·10⁻⁹ (sin), φ¹⁰/10! < 3·10⁻⁸ (cos).
IBVS_NOISE_INLINE void SinCos(float phi, float& s, float& c) {
  const float x2 = phi * phi;
  s = phi +
      phi * x2 *
          (-1.0f / 6.0f + x2 * (1.0f / 120.0f + x2 * (-1.0f / 5040.0f + x2 * (1.0f / 362880.0f))));
  c = 1.0f + x2 * (-0.5f + x2 * (1.0f / 24.0f + x2 * (-1.0f / 720.0f + x2 * (1.0f / 40320.0f))));
}

// Box–Muller, branch-free. θ = q·π/2 + φ covers one full turn uniformly: q (2 bits of w1) picks
// the quadrant, φ (the next 24 bits) is uniform in (−π/4, π/4); rotating (cos φ, sin φ) by q
// quarter turns is a swap and two sign flips, done on the bits.
IBVS_NOISE_INLINE void Pair(u32 w0, u32 w1, float& z0, float& z1) {
  const float u = static_cast<float>(static_cast<int>(w0 >> 8) + 1) * 0x1p-24f;  // (0, 1]
  const float r = std::sqrt(-2.0f * Log(u));
  constexpr float kStep = 1.5707963267948966f * 0x1p-24f;  // (π/2)/2²⁴
  // (f + ½)·2⁻²⁴ − ½ of a quarter turn; f − (2²³ − ½) is exact in single precision.
  const float phi =
      (static_cast<float>(static_cast<int>((w1 >> 6) & 0xFFFFFFu)) - 8388607.5f) * kStep;
  float s, c;
  SinCos(phi, s, c);
  const u32 q = w1 >> 30;
  const u32 swap = 0u - (q & 1u);  // all ones for q = 1, 3
  const u32 sb = FloatBits(s), cb = FloatBits(c);
  // q = 0: (c, s); 1: (−s, c); 2: (−c, −s); 3: (s, −c).
  const u32 xb = ((cb & ~swap) | (sb & swap)) ^ ((((q + 1u) >> 1) & 1u) << 31);
  const u32 yb = ((sb & ~swap) | (cb & swap)) ^ ((q >> 1) << 31);
  z0 = r * BitsFloat(xb);
  z1 = r * BitsFloat(yb);
}

constexpr int kMaxCount = 1000;  // cap of a Poisson count (λ < 20 reaches it with p < 10⁻⁹⁰⁰)

// 1/k, k = 0 … kMaxCount, so a step of the CDF is a multiply, not a divide.
constexpr std::array<double, kMaxCount + 1> kInverse = [] {
  std::array<double, kMaxCount + 1> inv{};
  for (int k = 1; k <= kMaxCount; ++k) inv[k] = 1.0 / k;
  return inv;
}();

// Exact Poisson counts of m pixels by inversion of the CDF, K = #{k : F(k) ≤ u} with F(k) the
// running sum of p(k) = p(k − 1)·λ·(1/k) from p(0) = e^−λ: `steps` branch-free CDF steps for all
// pixels at once (vectorised across pixels; a branch per pixel and step mispredicts often), then
// a scalar continuation for a pixel still above F(steps − 1) — the same K either way.
IBVS_NOISE_INLINE void PoissonCounts(const double* __restrict lambda, double* __restrict p,
                                     double* __restrict cdf, const double* __restrict u,
                                     double* __restrict count, int m, int steps) {
  for (int k = 0; k < steps; ++k) {
    const double inv = kInverse[k + 1];
    for (int j = 0; j < m; ++j) {
      count[j] += u[j] >= cdf[j] ? 1.0 : 0.0;  // cdf[j] = F(k)
      p[j] *= lambda[j] * inv;
      cdf[j] += p[j];
    }
  }
  for (int j = 0; j < m; ++j) {
    if (count[j] < steps) continue;
    int k = steps;  // cdf[j] = F(steps)
    while (u[j] >= cdf[j] && k < kMaxCount) {
      ++k;
      p[j] *= lambda[j] * kInverse[k];
      cdf[j] += p[j];
    }
    count[j] = k;
  }
}

// ADC: round half up and clip to [0, 255] (as camera_effects.cpp's Quantise).
inline std::uint8_t QuantiseD(double y) {
  if (!(y > 0.0)) return 0;
  if (y >= 254.5) return 255;
  return static_cast<std::uint8_t>(std::floor(y + 0.5));
}

// Gaussian regime of a block, vectorised: y = s + sd·z, rounded half up and clipped (truncation
// of y + ½ clamped to [0, 255] is the same rounding for y ≥ −½). Returns whether an input lies
// in the exact-Poisson range. `x` and `z` are block-local copies, so nothing aliases `out`.
template <bool kShot, class T>
IBVS_NOISE_INLINE bool CombineBlock(const FrameNoise& f, const T* __restrict x,
                                    const float* __restrict z, std::uint8_t* __restrict out,
                                    int n) {
  const float gain = f.gain, offset = f.offset, read_var = f.read_var, shot = f.shot_gain;
  const float read_std = f.read_std;
  const int lo = f.dark_lo, hi = f.dark_hi;
  int dark = 0;
  for (int o = 0; o < n; ++o) {
    const float s = std::min(std::max(gain * static_cast<float>(x[o]) + offset, 0.0f), 255.0f);
    const float sd = kShot ? std::sqrt(read_var + shot * s) : read_std;
    const float y = std::min(std::max(s + sd * z[o] + 0.5f, 0.0f), 255.0f);
    out[o] = static_cast<std::uint8_t>(static_cast<int>(y));
    if (kShot) dark |= static_cast<int>(x[o] >= lo) & static_cast<int>(x[o] <= hi);
  }
  return dark != 0;
}

IBVS_NOISE_INLINE void GaussianBlockImpl(std::array<u32, 2> key, u32 row, u32 block,
                                         float* __restrict z) {
  const u32 base = block * kCountersPerBlock;
  constexpr int q = kCountersPerBlock;
  for (int i = 0; i < q; ++i) {
    u32 c0 = base + static_cast<u32>(i), c1 = row, c2 = kGaussianStream, c3 = 0;
    Rounds(c0, c1, c2, c3, key[0], key[1]);
    Pair(c0, c1, z[i], z[q + i]);
    Pair(c2, c3, z[2 * q + i], z[3 * q + i]);
  }
}

IBVS_NOISE_INLINE void UniformBlockImpl(std::array<u32, 2> key, u32 row, u32 block,
                                        u32* __restrict u) {
  const u32 base = block * kCountersPerBlock;
  constexpr int q = kCountersPerBlock;
  for (int i = 0; i < q; ++i) {
    u32 c0 = base + static_cast<u32>(i), c1 = row, c2 = kPoissonStream, c3 = 0;
    Rounds(c0, c1, c2, c3, key[0], key[1]);
    u[i] = c0;
    u[q + i] = c1;
    u[2 * q + i] = c2;
    u[3 * q + i] = c3;
  }
}

template <class T>
IBVS_NOISE_INLINE void Row(const FrameNoise& f, u32 row, const T* in, std::uint8_t* out, int cols) {
  alignas(64) T x[kBlock];
  alignas(64) float z[kBlock];
  alignas(64) u32 u[kBlock];
  for (int c0 = 0, block = 0; c0 < cols; c0 += kBlock, ++block) {
    const int n = std::min(kBlock, cols - c0);
    std::copy(in + c0, in + c0 + n, x);  // before `out` is written: they may alias
    GaussianBlockImpl(f.key, row, static_cast<u32>(block), z);
    std::uint8_t* o = out + c0;
    if (!f.levels) {
      CombineBlock<false>(f, x, z, o, n);
      continue;
    }
    if (!CombineBlock<true>(f, x, z, o, n)) continue;
    // Dark pixels (few electrons): exact Poisson counts plus read noise, drawn only here.
    UniformBlockImpl(f.key, row, static_cast<u32>(block), u);
    alignas(64) double lambda[kBlock], p[kBlock], cdf[kBlock], uniform[kBlock], count[kBlock];
    int index[kBlock], m = 0, steps = 0;
    for (int i = 0; i < n; ++i) {
      const PoissonLevel& l = f.levels[x[i]];
      if (!(l.lambda > 0.0)) continue;
      index[m] = i;
      lambda[m] = l.lambda;
      p[m] = cdf[m] = l.p0;
      uniform[m] = (u[i] + 0.5) * 0x1p-32;  // (0, 1)
      count[m] = 0;
      steps = std::max(steps, l.steps);
      ++m;
    }
    PoissonCounts(lambda, p, cdf, uniform, count, m, steps);
    for (int j = 0; j < m; ++j) {
      const int i = index[j];
      o[i] = QuantiseD(f.shot_gain_d * count[j] + f.read_std_d * z[i]);
    }
  }
}

}  // namespace

Words Philox4x32(Words ctr, std::array<u32, 2> key) {
  Rounds(ctr[0], ctr[1], ctr[2], ctr[3], key[0], key[1]);
  return ctr;
}

void BoxMuller(u32 w0, u32 w1, float& z0, float& z1) { Pair(w0, w1, z0, z1); }

float LogApprox(float u) { return Log(u); }

void SinCosApprox(float phi, float& s, float& c) { SinCos(phi, s, c); }

PoissonLevel MakePoissonLevel(double lambda) {
  PoissonLevel l;
  if (!(lambda > 0.0)) return l;
  l.lambda = lambda;
  l.p0 = std::exp(-lambda);
  // The first k with F(k) ≥ 1 − 2⁻⁴⁰, above every uniform (≤ 1 − 2⁻³³): no pixel of this level
  // needs the scalar continuation.
  double p = l.p0, cdf = l.p0;
  int k = 0;
  while (cdf < 1.0 - 0x1p-40 && k < kMaxCount) {
    ++k;
    p *= lambda * kInverse[k];
    cdf += p;
  }
  l.steps = std::min(k + 1, kMaxCount);
  return l;
}

IBVS_NOISE_CLONES void GaussianBlock(std::array<u32, 2> key, u32 row, u32 block, float* z) {
  GaussianBlockImpl(key, row, block, z);
}

IBVS_NOISE_CLONES void UniformBlock(std::array<u32, 2> key, u32 row, u32 block, u32* u) {
  UniformBlockImpl(key, row, block, u);
}

IBVS_NOISE_CLONES void NoisyRow(const FrameNoise& f, u32 row, const std::uint8_t* in,
                                std::uint8_t* out, int cols) {
  Row(f, row, in, out, cols);
}
IBVS_NOISE_CLONES void NoisyRow(const FrameNoise& f, u32 row, const std::uint16_t* in,
                                std::uint8_t* out, int cols) {
  Row(f, row, in, out, cols);
}
IBVS_NOISE_CLONES void NoisyRow(const FrameNoise& f, u32 row, const std::int32_t* in,
                                std::uint8_t* out, int cols) {
  Row(f, row, in, out, cols);
}

}  // namespace ibvs::pixel_noise
