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
  if (params_.rolling_shutter_readout_s > 0 && fx.has_blur()) {
    throw std::invalid_argument(
        "camera.rolling_shutter.readout_s: not supported together with camera.blur");
  }
  if (fx.has_blur() || params_.rolling_shutter_readout_s > 0) blur_data_.reset(mj_makeData(m));
}

Vec2 CameraSensor::ProjectInLastRollingFrame(const Vec3& p_N) const {
  if (bands_.empty()) return Vec2::Constant(kNaN);
  size_t b = bands_.size() / 2;
  Vec2 px = Vec2::Constant(kNaN);
  for (int it = 0; it < 8; ++it) {  // converges in 2–3 (a band moves the point by < 1 px)
    const Vec3 p_C = bands_[b].R_NC.transpose() * (p_N - bands_[b].p_NC_N);
    if (p_C.z() <= 0) return Vec2::Constant(kNaN);
    px = ProjectToPixel(params_.intrinsics, p_C);
    size_t next = 0;
    while (next + 1 < bands_.size() && px.y() >= bands_[next].row_end - 0.5) ++next;
    if (next == b) break;
    b = next;
  }
  return px;
}

double CameraSensor::RowTime(double row, double t_s) const {
  const double R = params_.rolling_shutter_readout_s;
  const int H = params_.intrinsics.height_px;
  return R > 0 && H > 1 ? t_s - R * (1.0 - row / (H - 1)) : t_s;
}

void CameraSensor::PoseAt(double back_s) {
  const long n = static_cast<long>(qpos_history_.size());
  const double b = std::clamp(back_s / params_.physics_dt_s, 0.0, static_cast<double>(n - 1));
  const long i1 = n - 1 - static_cast<long>(std::floor(b));  // the later sample
  const long i0 = std::max(0L, i1 - 1);
  const double w = b - std::floor(b);  // weight of the earlier sample
  const std::vector<double>& a = qpos_history_[i1];
  const std::vector<double>& e = qpos_history_[i0];
  for (int i = 0; i < model_->nq; ++i) blur_data_->qpos[i] = (1 - w) * a[i] + w * e[i];
  // The free joint's quaternion (qpos 3..6): the same hemisphere, then normalised
  double dot = 0, norm = 0;
  for (int i = 3; i < 7; ++i) dot += a[i] * e[i];
  for (int i = 3; i < 7; ++i) {
    blur_data_->qpos[i] = (1 - w) * a[i] + w * (dot < 0 ? -e[i] : e[i]);
    norm += blur_data_->qpos[i] * blur_data_->qpos[i];
  }
  for (int i = 3; i < 7; ++i) blur_data_->qpos[i] /= std::sqrt(norm);
}

void CameraSensor::RenderRolling(const mjData* d, double t_s) {
  if (qpos_history_.empty()) RecordPose(d);
  const CameraIntrinsics& K = params_.intrinsics;
  const int H = K.height_px;
  const double R = params_.rolling_shutter_readout_s;
  // Image motion over the read-out: the rotation angle between its first and last poses, and
  // the translation over the camera's height above the ground plane (W z = 0)
  PoseAt(R);
  const Eigen::Vector4d q0(blur_data_->qpos[3], blur_data_->qpos[4], blur_data_->qpos[5],
                           blur_data_->qpos[6]);
  const Vec3 p0(blur_data_->qpos[0], blur_data_->qpos[1], blur_data_->qpos[2]);
  PoseAt(0.0);
  const Eigen::Vector4d q1(blur_data_->qpos[3], blur_data_->qpos[4], blur_data_->qpos[5],
                           blur_data_->qpos[6]);
  const Vec3 p1(blur_data_->qpos[0], blur_data_->qpos[1], blur_data_->qpos[2]);
  const double angle = 2.0 * std::acos(std::min(1.0, std::fabs(q0.dot(q1))));
  const double height = std::max(0.1, std::min(p0.z(), p1.z()));
  const double motion_px = K.fy_px() * (1.5 * angle + (p1 - p0).norm() / height);
  last_bands_ = std::clamp(
      static_cast<int>(std::ceil(motion_px / (2.0 * params_.rolling_shutter_max_row_error_px))), 1,
      H);
  rolling_.gray.create(H, K.width_px, CV_8UC1);
  const double t_mid = RowTime(0.5 * (H - 1), t_s);
  double best = HUGE_VAL;
  bands_.clear();
  for (int b = 0; b < last_bands_; ++b) {
    const int r0 = b * H / last_bands_, r1 = (b + 1) * H / last_bands_;
    const double t = RowTime(0.5 * (r0 + r1 - 1), t_s);
    PoseAt(t_s - t);
    const CameraFrame& band = renderer_->Render(blur_data_.get());
    band.gray.rowRange(r0, r1).copyTo(rolling_.gray.rowRange(r0, r1));
    bands_.push_back({r1, band.p_NC_N, band.R_NC});
    if (std::fabs(t - t_mid) < best) {  // the frame's pose: that of the middle row's band
      best = std::fabs(t - t_mid);
      rolling_.p_NC_N = band.p_NC_N;
      rolling_.R_NC = band.R_NC;
      rolling_.index = band.index;
    }
  }
}

CameraSensor::~CameraSensor() = default;

void CameraSensor::RecordPose(const mjData* d) {
  if (!blur_data_) return;
  qpos_history_.emplace_back(d->qpos, d->qpos + model_->nq);
  const double span_s =
      std::max(params_.effects.exposure_time_s, params_.rolling_shutter_readout_s);
  const size_t keep = static_cast<size_t>(std::ceil(span_s / params_.physics_dt_s)) + 2;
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
  // 1. Render the true pose (it also stamps the frame with the pose and the time), or the row
  // bands of a rolling shutter at theirs.
  const bool rolling = params_.rolling_shutter_readout_s > 0;
  if (rolling) RenderRolling(d, t_s);
  const CameraFrame& rendered = rolling ? rolling_ : renderer_->Render(d);
  // Times on the loop's clock (t_s, not the accumulated mjData time): the exposure ends at the
  // capture instant and, without latency, the frame is delivered then.
  out_ = rendered;  // pose and times; a shallow copy of the image, replaced below by effects
  out_.t_s = out_.exposure_end_s = out_.t_delivery_s = t_s;
  out_.exposure_start_s = t_s - (rolling                      ? params_.rolling_shutter_readout_s
                                 : params_.effects.has_blur() ? params_.effects.exposure_time_s
                                                              : 0.0);
  const CameraFrame* frame = &out_;
  if (effects_ || delay_line_) {
    // 2. Blur sub-frames, exposure and noise.
    if (params_.effects.has_blur()) {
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
