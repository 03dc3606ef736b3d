#include "camera_effects/frame_delay_line.hpp"

#include <stdexcept>
#include <utility>

namespace ibvs {

namespace {
constexpr std::uint64_t kDropStream = 0x6672616d'6564726fULL;  // "framedro"
}  // namespace

FrameDelayLine::FrameDelayLine(int latency_frames, double drop_probability,
                               std::vector<DropBurst> bursts, std::uint64_t seed)
    : latency_(latency_frames),
      drop_probability_(drop_probability),
      bursts_(std::move(bursts)),
      seed_(seed) {
  CameraEffectsParams p;
  p.latency_frames = latency_;
  p.drop_probability = drop_probability_;
  p.bursts = bursts_;
  p.Validate();
  slots_.resize(static_cast<std::size_t>(latency_) + 1);
  times_s_.resize(slots_.size());
}

FrameDelayLine::FrameDelayLine(const CameraEffectsParams& params, std::uint64_t seed)
    : FrameDelayLine(params.latency_frames, params.drop_probability, params.bursts, seed) {}

bool FrameDelayLine::RandomlyDropped(long capture_index) const {
  if (drop_probability_ <= 0.0) return false;
  if (drop_probability_ >= 1.0) return true;
  // Uniform in [0, 1) from the top 53 bits of the hash.
  const std::uint64_t h = HashSeed(seed_, kDropStream, static_cast<std::uint64_t>(capture_index));
  return static_cast<double>(h >> 11) * 0x1.0p-53 < drop_probability_;
}

bool FrameDelayLine::InBurst(double t_s) const {
  for (const DropBurst& b : bursts_) {
    if (t_s >= b.start_s && t_s < b.start_s + b.duration_s) return true;
  }
  return false;
}

DelayedFrame FrameDelayLine::Push(const cv::Mat& frame, double t_capture_s) {
  // Store the frame captured now.
  const std::size_t n_slots = slots_.size();
  const std::size_t slot_now = static_cast<std::size_t>(pushed_) % n_slots;
  frame.copyTo(slots_[slot_now]);
  times_s_[slot_now] = t_capture_s;
  const long due = pushed_ - latency_;
  ++pushed_;

  // The frame captured k periods ago is due now, unless it is lost.
  DelayedFrame out;
  if (due < 0) return out;
  out.capture_index = due;
  const std::size_t slot_due = static_cast<std::size_t>(due) % n_slots;
  out.t_capture_s = times_s_[slot_due];
  if (InBurst(t_capture_s)) {
    out.status = DeliveryStatus::kBurst;
  } else if (RandomlyDropped(due)) {
    out.status = DeliveryStatus::kDropped;
  } else {
    out.status = DeliveryStatus::kDelivered;
    out.gray = slots_[slot_due];
  }
  return out;
}

}  // namespace ibvs
