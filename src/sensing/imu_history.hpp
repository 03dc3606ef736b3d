// A short history of the IMU samples the loop has received (one per inner step), to look up
// the attitude at a past instant: the features of a frame are computed with the attitude at
// the frame's measurement time (mid-exposure), not with the attitude when the frame arrives
// (the virtual-plane projection (2.20)–(2.21) of an old image with a new attitude is wrong by
// the rotation in between).
#pragma once

#include <deque>

#include "common/signals.hpp"

namespace ibvs {

class ImuHistory {
 public:
  /// Keeps the samples of the last span_s seconds (at least two samples).
  explicit ImuHistory(double span_s) : span_s_(span_s) {}

  /// Appends a sample; times must not decrease (a sample at the time of the last one replaces
  /// it).
  void Push(const ImuReading& imu);
  /// The attitude at t_s: a stored sample's own attitude when t_s is its time (within 1e-9 s);
  /// between two samples, linear interpolation of each angle (yaw across ±π by the shorter
  /// way); before the oldest or after the newest sample, that sample (counted in clamped()).
  /// Throws std::logic_error when empty.
  EulerRPY AttitudeAt(double t_s);
  /// Look-ups that fell outside the stored span.
  long clamped() const { return clamped_; }
  bool empty() const { return samples_.empty(); }

 private:
  double span_s_;
  std::deque<ImuReading> samples_;
  long clamped_ = 0;
};

}  // namespace ibvs
