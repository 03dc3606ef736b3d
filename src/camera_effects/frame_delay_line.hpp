// Frame latency and dropped frames between the camera and the perception.
//
// Push(frame, t_s) is called once per camera period with the frame just captured at t_s; it
// returns what the perception receives at that instant:
//   - the frame captured k = latency_frames periods earlier (k = 0: the frame itself), with its
//     capture index and capture time, or
//   - no frame: while warming up (fewer than k + 1 frames pushed), when that frame was dropped,
//     or when t_s lies in a burst.
// Random drops are decided per captured frame: frame i is lost with probability p, from a
// splitmix64 hash of (seed, i) — independent across frames, deterministic for a seed and
// independent of call history. Bursts are intervals of delivery time: no frame is delivered
// while start_s ≤ t_s < start_s + duration_s (a link outage; the frames captured during it
// but due after it are delivered). A burst takes precedence over a random drop in the status.
// Storage: k + 1 preallocated slots; after the first k + 1 frames of a fixed size, Push copies
// into them without allocating.
#pragma once

#include <cstdint>
#include <limits>
#include <opencv2/core.hpp>
#include <vector>

#include "camera_effects/camera_effects.hpp"

namespace ibvs {

enum class DeliveryStatus { kDelivered, kWarmingUp, kDropped, kBurst };

struct DelayedFrame {
  DeliveryStatus status = DeliveryStatus::kWarmingUp;
  /// The delivered image: a view of the line's storage, valid until the next Push (clone it to
  /// keep it); empty unless delivered.
  cv::Mat gray;
  long capture_index = -1;  ///< index (0, 1, …) of the frame due now; -1 while warming up
  double t_capture_s = std::numeric_limits<double>::quiet_NaN();  ///< its capture time, s
  bool delivered() const { return status == DeliveryStatus::kDelivered; }
};

class FrameDelayLine {
 public:
  /// Throws std::invalid_argument for latency_frames < 0, drop_probability ∉ [0, 1] or a
  /// burst with a negative duration.
  FrameDelayLine(int latency_frames, double drop_probability, std::vector<DropBurst> bursts,
                 std::uint64_t seed);
  /// From the latency_frames, drop_probability and bursts fields.
  FrameDelayLine(const CameraEffectsParams& params, std::uint64_t seed);

  /// Stores the frame captured now (deep copy) and returns the one due now.
  DelayedFrame Push(const cv::Mat& frame, double t_capture_s);

  /// The random drop decision for captured frame `capture_index` (a pure function of it and the
  /// seed).
  bool RandomlyDropped(long capture_index) const;
  /// True when t_s lies in a burst.
  bool InBurst(double t_s) const;

  int latency_frames() const { return latency_; }
  long frames_pushed() const { return pushed_; }

 private:
  int latency_;
  double drop_probability_;
  std::vector<DropBurst> bursts_;
  std::uint64_t seed_;
  std::vector<cv::Mat> slots_;   ///< k + 1 frames, frame i in slot i mod (k + 1)
  std::vector<double> times_s_;  ///< their capture times
  long pushed_ = 0;
};

}  // namespace ibvs
