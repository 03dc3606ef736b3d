// IMU: attitude η = (φ, θ, ψ) of (2.1), gyro rate Ω^c and Euler rates η̇ = W(η) Ω^c (2.8), and
// the accelerometer's specific force f_B = R_NBᵀ (a_N − g n3) (N is NED: gravity is +g n3; at
// hover f_B = (0, 0, −g)). Ideal by default; optional white noise and constant biases (seeded,
// deterministic; the accelerometer draws after the attitude, only when its noise is on).
//
// ImuSensor is the IMU as the loop sees it: the Imu, the configured faults (non-finite or
// frozen samples over a time window), and the health fallback — a non-finite sample, or a
// stale one (a time stamp that does not advance while the plant's does), is replaced by the
// last valid sample (counted), so no NaN reaches the attitude controller; before the first
// valid sample the fallback is level and at rest.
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
  double accel_noise_std_mps2 = 0.0;  ///< white noise on each accelerometer axis
  Vec3 accel_bias_mps2 = Vec3::Zero();
  double gravity_mps2 = 9.8;  ///< g (the vehicle's, copied in by the scenario loader)
};

/// IMU faults (faults.imu.mode): none | nan (non-finite attitude) | stale (frozen readings).
enum class ImuFaultMode { kNone, kNan, kStale };

struct ImuFaultParams {
  ImuFaultMode mode = ImuFaultMode::kNone;
  TimeWindow window;  ///< sample times affected
  bool ActiveAt(double t_s) const { return mode != ImuFaultMode::kNone && window.Contains(t_s); }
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

class ImuSensor {
 public:
  ImuSensor(const ImuParams& params, const ImuFaultParams& fault, std::uint64_t seed);
  /// The sample of the state x (at x.t_s): finite and with an advancing time stamp, or the
  /// last valid sample.
  ImuReading Measure(const PlantState& x);
  /// Samples replaced by the fallback (non-finite or stale).
  long fault_samples() const { return fault_samples_; }

 private:
  Imu imu_;
  ImuFaultParams fault_;
  ImuReading last_valid_;
  bool have_valid_ = false;
  long fault_samples_ = 0;
};

}  // namespace ibvs
