// Seeded standard-normal generator for the wind models.
//
// std::mt19937_64 is specified bit-exactly by the C++ standard, but std::normal_distribution is
// not (libstdc++ and libc++ produce different sequences). The Box–Muller transform below uses
// only the engine's raw 64-bit output, so a seed gives the same sequence on every platform
// that has the same libm (log, sqrt, sin, cos).
#pragma once

#include <cstdint>
#include <random>

namespace ibvs {

/// splitmix64 finaliser: derives well-separated sub-seeds (one per stochastic component).
std::uint64_t MixSeed(std::uint64_t seed, std::uint64_t stream);

class GaussianRng {
 public:
  explicit GaussianRng(std::uint64_t seed = 0) { Reset(seed); }

  void Reset(std::uint64_t seed) {
    engine_.seed(seed);
    has_spare_ = false;
  }

  /// One N(0, 1) sample. Box–Muller: u1 ∈ (0, 1], u2 ∈ [0, 1) from 53-bit mantissas,
  /// z0 = √(−2 ln u1) cos(2π u2), z1 = √(−2 ln u1) sin(2π u2); z1 is kept for the next call.
  double Normal();

 private:
  std::mt19937_64 engine_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace ibvs
