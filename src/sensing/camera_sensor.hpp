// The downward camera as a sensor: what the perception receives at each camera instant.
//
// One Capture() per camera period runs, in this order:
//   1. render   the true pose (OffscreenRenderer) — or, with motion blur, n sub-frames at the
//               poses of the exposure window, taken from a history of past physics-step poses
//               that the scheduler records with RecordPose() after every physics step — or,
//               with a rolling shutter, row bands each rendered at the pose of its middle row's
//               read-out time from the same history (RenderRolling);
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
  /// Rolling shutter (camera.rolling_shutter.*, issue 19): the rows are read out top to bottom
  /// over readout_s, row r at t_s − readout_s (1 − r/(H − 1)), the last at the capture instant;
  /// 0 = a global shutter. The frame is composed of N row bands, each rendered at the pose of
  /// its middle row's time (interpolated between physics steps), with N per frame the smallest
  /// that keeps the image motion within a band's half-duration below max_row_error_px (the
  /// motion over the read-out, bounded from the rotation angle — ×1.5 for the image corners —
  /// and the translation over the height). Not combined with motion blur.
  double rolling_shutter_readout_s = 0.0;
  double rolling_shutter_max_row_error_px = 0.5;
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

  /// True when motion blur or a rolling shutter needs the pose history (RecordPose after every
  /// physics step).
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
  /// Read-out time of image row `row` of the frame captured at t_s (t_s without a rolling
  /// shutter).
  double RowTime(double row, double t_s) const;
  /// Row bands of the last rolling-shutter frame (1 for a global shutter).
  int last_band_count() const { return last_bands_; }
  /// Where a point of N (m) appears in the last rendered rolling-shutter frame: its projection
  /// (2.15)–(2.16) through the pose of the band it lands in (the fixed point of row → band →
  /// projection). NaN behind the camera or without a rolling-shutter frame.
  Vec2 ProjectInLastRollingFrame(const Vec3& p_N) const;

 private:
  /// Motion blur: mean of renders at the sub-frame times of the exposure ending at t_s.
  void RenderBlurred(const mjData* d, long k, double t_s);
  /// Rolling shutter: the frame of row bands at their own poses (into rolling_).
  void RenderRolling(const mjData* d, double t_s);
  /// The recorded pose `back_s` before the newest one, interpolated between physics steps
  /// (positions linearly, the free joint's quaternion normalised), into pose_data_.
  void PoseAt(double back_s);

  CameraSensorParams params_;
  std::unique_ptr<OffscreenRenderer> renderer_;
  std::unique_ptr<CameraEffects> effects_;      ///< null: no exposure/noise/blur effect
  std::unique_ptr<FrameDelayLine> delay_line_;  ///< null: no latency and no drops
  DataPtr blur_data_;  ///< scratch data for the past poses of blur sub-frames and shutter rows
  const mjModel* model_;
  std::deque<std::vector<double>> qpos_history_;  ///< past poses (physics steps), blur only
  /// Pose and times (no image) of the frames in the delay line, by capture index mod size.
  std::vector<CameraFrame> captured_;
  long captures_ = 0;
  CameraFrame out_;      ///< the delivered frame when an effect or the delay line is on
  CameraFrame fault_;    ///< the delivered frame with a fault applied
  CameraFrame rolling_;  ///< the composed rolling-shutter frame
  int last_bands_ = 1;
  struct Band {
    int row_end = 0;  ///< rows [previous band's row_end, row_end)
    Vec3 p_NC_N = Vec3::Zero();
    Mat3 R_NC = Mat3::Identity();
  };
  std::vector<Band> bands_;  ///< of the last rolling-shutter frame
  std::mt19937_64 fault_rng_;
};

}  // namespace ibvs
