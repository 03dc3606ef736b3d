// The downward camera as a sensor: what the perception receives at each camera instant.
//
// One Capture() per camera period runs, in this order:
//   1. render   the true pose (OffscreenRenderer) — or, with motion blur, n sub-frames at the
//               poses of the exposure window, taken from a history of past physics-step poses
//               that the scheduler records with RecordPose() after every physics step;
//   2. effects  exposure, blur composition, read/shot noise, quantisation (CameraEffects);
//   3. delivery latency in frames, random and burst drops (FrameDelayLine): the frame
//               delivered now may have been captured earlier, or there may be none;
//   4. faults   a black, saturated or garbage (uniform random) frame over a time window of
//               delivery (faults.camera.*), standing in for a broken sensor or link.
// Every stage that is off costs nothing: with no effect, latency, drop or fault configured the
// renderer's frame is returned as is.
//
// Time stamps: the delivered frame carries its capture time t_s (the end of the exposure),
// its exposure window [exposure_start_s, exposure_end_s] (equal without blur) and the true
// camera pose at its capture time — for a late frame, the pose when it was captured, not now.
#pragma once

#include <cstdint>
#include <deque>
#include <memory>
#include <random>
#include <vector>

#include "camera_effects/camera_effects.hpp"
#include "camera_effects/frame_delay_line.hpp"
#include "common/signals.hpp"
#include "sensing/renderer.hpp"

namespace ibvs {

/// Broken-sensor faults of delivered frames (faults.camera.mode).
enum class CameraFaultMode { kNone, kBlack, kSaturated, kGarbage };

struct CameraFaultParams {
  CameraFaultMode mode = CameraFaultMode::kNone;
  TimeWindow window;  ///< delivery times affected
  bool ActiveAt(double t_s) const { return mode != CameraFaultMode::kNone && window.Contains(t_s); }
};

struct CameraSensorParams {
  CameraIntrinsics intrinsics;
  RenderOptions render;
  CameraEffectsParams effects;  ///< noise, exposure, blur, latency, drops (each off by default)
  CameraFaultParams fault;
  double physics_dt_s = 0.001;  ///< resolution of the pose history used for blur sub-frames
};

class CameraSensor {
 public:
  /// `m` is the plant's model; `seed` derives the effect, drop and fault random streams.
  /// Throws std::invalid_argument for invalid effect parameters.
  CameraSensor(const mjModel* m, int camera_id, const CameraSensorParams& params,
               std::uint64_t seed);
  ~CameraSensor();
  CameraSensor(const CameraSensor&) = delete;
  CameraSensor& operator=(const CameraSensor&) = delete;

  /// True when motion blur needs the pose history (RecordPose after every physics step).
  bool records_poses() const { return blur_data_ != nullptr; }
  /// Stores the pose of `d` (only with blur; keeps the last exposure window).
  void RecordPose(const mjData* d);
  /// Moves a body without joints in the rendered scene (see OffscreenRenderer::SetBodyPose).
  /// Blurred frames show it at this pose in every sub-frame.
  void SetBodyPose(int body, const BodyPose& pose) { renderer_->SetBodyPose(body, pose); }

  /// The frame delivered at camera instant k (time t_s) from the state `d`; null when no
  /// frame arrives (latency warm-up, a drop). Valid until the next Capture.
  const CameraFrame* Capture(const mjData* d, long k, double t_s);

  const CameraIntrinsics& intrinsics() const { return renderer_->intrinsics(); }

 private:
  /// Motion blur: mean of renders at the sub-frame times of the exposure ending at t_s.
  void RenderBlurred(const mjData* d, long k, double t_s);

  CameraSensorParams params_;
  std::unique_ptr<OffscreenRenderer> renderer_;
  std::unique_ptr<CameraEffects> effects_;      ///< null: no exposure/noise/blur effect
  std::unique_ptr<FrameDelayLine> delay_line_;  ///< null: no latency and no drops
  DataPtr blur_data_;                           ///< scratch data for blur sub-frame poses
  const mjModel* model_;
  std::deque<std::vector<double>> qpos_history_;  ///< past poses (physics steps), blur only
  /// Pose and times (no image) of the frames in the delay line, by capture index mod size.
  std::vector<CameraFrame> captured_;
  long captures_ = 0;
  CameraFrame out_;    ///< the delivered frame when an effect or the delay line is on
  CameraFrame fault_;  ///< the delivered frame with a fault applied
  std::mt19937_64 fault_rng_;
};

}  // namespace ibvs
