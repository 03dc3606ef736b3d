#include "sensing/imu_history.hpp"

#include <stdexcept>

#include "common/frames.hpp"

namespace ibvs {
namespace {
constexpr double kSameTime_s = 1e-9;
}

void ImuHistory::Push(const ImuReading& imu) {
  if (!samples_.empty() && imu.t_s <= samples_.back().t_s + kSameTime_s) samples_.pop_back();
  samples_.push_back(imu);
  while (samples_.size() > 2 && samples_.back().t_s - samples_[1].t_s >= span_s_)
    samples_.pop_front();
}

EulerRPY ImuHistory::AttitudeAt(double t_s) {
  if (samples_.empty()) throw std::logic_error("ImuHistory::AttitudeAt: no IMU sample yet");
  // Newest first: the usual query is recent.
  for (size_t i = samples_.size(); i-- > 0;) {
    const ImuReading& b = samples_[i];
    if (std::fabs(t_s - b.t_s) <= kSameTime_s) return b.euler;
    if (b.t_s < t_s) {
      if (i + 1 == samples_.size()) break;  // after the newest sample
      const ImuReading& c = samples_[i + 1];
      const double a = (t_s - b.t_s) / (c.t_s - b.t_s);
      EulerRPY e;
      e.roll_rad = b.euler.roll_rad + a * (c.euler.roll_rad - b.euler.roll_rad);
      e.pitch_rad = b.euler.pitch_rad + a * (c.euler.pitch_rad - b.euler.pitch_rad);
      e.yaw_rad = WrapAngle(b.euler.yaw_rad + a * WrapAngle(c.euler.yaw_rad - b.euler.yaw_rad));
      return e;
    }
  }
  ++clamped_;
  return t_s < samples_.front().t_s ? samples_.front().euler : samples_.back().euler;
}

}  // namespace ibvs
