// Onboard velocity sensor (optical flow / odometry style, as the Bebop's own velocity estimate
// of thesis §4.4): the true linear velocity in V (the yaw-aligned frame of (2.2)) plus a constant
// bias and white noise, sampled at rate_hz (a sample is held until the next; 0 = a new sample
// at every call, i.e. every outer instant). Seeded, deterministic.
#pragma once

#include <cstdint>
#include <random>

#include "common/signals.hpp"

namespace ibvs {

struct VelocitySensorParams {
  bool enabled = true;
  double noise_std_mps = 0.05;   ///< white noise per axis, m/s
  Vec3 bias_mps = Vec3::Zero();  ///< constant bias per axis (V frame), m/s
  double rate_hz = 0.0;          ///< sample rate; 0 = every outer instant
};

class VelocitySensor {
 public:
  VelocitySensor(const VelocitySensorParams& params, std::uint64_t seed);
  /// The sample at the state x (time x.t_s); invalid when the sensor is disabled.
  VelocityMeasurement Measure(const PlantState& x);

 private:
  VelocitySensorParams params_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  VelocityMeasurement last_;
  bool have_sample_ = false;
};

}  // namespace ibvs
