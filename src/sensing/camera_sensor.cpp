#include "sensing/camera_sensor.hpp"

#include <algorithm>
#include <cmath>

namespace ibvs {

CameraSensor::CameraSensor(const mjModel* m, int camera_id, const CameraSensorParams& params,
                           std::uint64_t seed)
    : params_(params), model_(m), fault_rng_(seed ^ 0x6661756c74ULL) {  // "fault"
  renderer_ = std::make_unique<OffscreenRenderer>(m, camera_id, params_.intrinsics, params_.render);
  const CameraEffectsParams& fx = params_.effects;
  fx.Validate();
  if (fx.has_noise() || !fx.exposure.is_identity() || fx.has_blur()) {
    effects_ = std::make_unique<CameraEffects>(fx, seed ^ 0x63616d6572ULL);  // "camer"
  }
  if (fx.latency_frames > 0 || fx.drop_probability > 0 || !fx.bursts.empty()) {
    delay_line_ = std::make_unique<FrameDelayLine>(fx, seed ^ 0x64726f70ULL);  // "drop"
    captured_.resize(static_cast<size_t>(fx.latency_frames) + 1);
  }
  if (fx.has_blur()) blur_data_.reset(mj_makeData(m));
}

CameraSensor::~CameraSensor() = default;

void CameraSensor::RecordPose(const mjData* d) {
  if (!blur_data_) return;
  qpos_history_.emplace_back(d->qpos, d->qpos + model_->nq);
  const size_t keep =
      static_cast<size_t>(std::ceil(params_.effects.exposure_time_s / params_.physics_dt_s)) + 2;
  while (qpos_history_.size() > keep) qpos_history_.pop_front();
}

void CameraSensor::RenderBlurred(const mjData* d, long k, double t_s) {
  // Sub-frames at the times of the exposure window, from the recorded past poses
  // (physics-step resolution); the first frame has no past poses yet.
  if (qpos_history_.empty()) RecordPose(d);
  std::vector<cv::Mat> subframes;
  for (double ts : effects_->SubframeTimesFor(t_s)) {
    const long back = std::lround((t_s - ts) / params_.physics_dt_s);
    const long idx = static_cast<long>(qpos_history_.size()) - 1 - back;
    const std::vector<double>& q =
        qpos_history_[std::clamp(idx, 0L, static_cast<long>(qpos_history_.size()) - 1)];
    mju_copy(blur_data_->qpos, q.data(), model_->nq);
    subframes.push_back(renderer_->Render(blur_data_.get()).gray.clone());
  }
  out_.gray = cv::Mat();  // Compose allocates its own output
  effects_->Compose(subframes, k, t_s, out_.gray);
}

const CameraFrame* CameraSensor::Capture(const mjData* d, long k, double t_s) {
  // 1. Render the true pose (it also stamps the frame with the pose and the time).
  const CameraFrame& rendered = renderer_->Render(d);
  // Times on the loop's clock (t_s, not the accumulated mjData time): the exposure ends at the
  // capture instant and, without latency, the frame is delivered then.
  out_ = rendered;  // pose and times; a shallow copy of the image, replaced below by effects
  out_.t_s = out_.exposure_end_s = out_.t_delivery_s = t_s;
  out_.exposure_start_s = t_s - (blur_data_ ? params_.effects.exposure_time_s : 0.0);
  const CameraFrame* frame = &out_;
  if (effects_ || delay_line_) {
    // 2. Blur sub-frames, exposure and noise.
    if (blur_data_) {
      RenderBlurred(d, k, t_s);
    } else if (effects_) {
      out_.gray = rendered.gray.clone();  // the renderer owns its buffer
      effects_->Apply(out_.gray, k, t_s);
    }
    // 3. Latency and drops: the frame delivered now was captured latency_frames periods ago.
    // Push copies its input; the delivered image stays valid until the next Push.
    if (delay_line_) {
      CameraFrame& meta = captured_[static_cast<size_t>(captures_++) % captured_.size()];
      meta = out_;
      meta.gray = cv::Mat();
      const DelayedFrame late = delay_line_->Push(effects_ ? out_.gray : rendered.gray, t_s);
      if (!late.delivered()) return nullptr;
      const CameraFrame& then =
          captured_[static_cast<size_t>(late.capture_index) % captured_.size()];
      out_.index = then.index;
      out_.p_NC_N = then.p_NC_N;
      out_.R_NC = then.R_NC;
      out_.exposure_start_s = then.exposure_start_s;
      out_.exposure_end_s = then.exposure_end_s;
      out_.gray = late.gray;
      out_.t_s = late.t_capture_s;
    }
  }
  // 4. Faults of the delivered frame.
  if (!params_.fault.ActiveAt(t_s)) return frame;
  fault_ = *frame;
  fault_.gray = frame->gray.clone();
  switch (params_.fault.mode) {
    case CameraFaultMode::kBlack:
      fault_.gray.setTo(0);
      break;
    case CameraFaultMode::kSaturated:
      fault_.gray.setTo(255);
      break;
    case CameraFaultMode::kGarbage:
      for (int row = 0; row < fault_.gray.rows; ++row) {
        uchar* px = fault_.gray.ptr<uchar>(row);
        for (int c = 0; c < fault_.gray.cols; ++c) px[c] = static_cast<uchar>(fault_rng_() & 0xff);
      }
      break;
    case CameraFaultMode::kNone:
      break;
  }
  return &fault_;
}

}  // namespace ibvs
