// IMU: attitude η = (φ, θ, ψ) of (2.1), gyro rate Ω^c and Euler rates η̇ = W(η) Ω^c (2.8).
// Ideal by default; optional white noise and constant biases (seeded, deterministic).
#pragma once

#include <cstdint>
#include <random>

#include "common/signals.hpp"

namespace ibvs {

struct ImuParams {
  double attitude_noise_std_rad = 0.0;  ///< white noise on each Euler angle
  double rate_noise_std_radps = 0.0;    ///< white noise on each gyro axis
  Vec3 attitude_bias_rad = Vec3::Zero();
  Vec3 gyro_bias_radps = Vec3::Zero();
};

class Imu {
 public:
  Imu(const ImuParams& params, std::uint64_t seed);
  ImuReading Measure(const PlantState& x);

 private:
  ImuParams params_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

}  // namespace ibvs
