// log.csv rows and camera frames of a run: the StepRecord of each outer step formatted as one
// row (columns: LogCsvHeader(), documented in the README), and — with --frames / --video —
// every frames_every-th delivered frame, optionally with the overlay (detected points,
// virtual-plane points, status, active law, FOV margin). The files are written through io/.
#pragma once

#include <fstream>
#include <memory>
#include <string>

#include "io/frame_sink.hpp"
#include "io/output_dir.hpp"
#include "sim/step_record.hpp"

namespace ibvs {

/// The log.csv header (column names, in order).
/// With `target_columns` (a moving target), 8 more columns: the board frame's position
/// target_n, target_e, target_d (m, N), velocity target_vn, target_ve, target_vd (m/s) and tilt
/// target_roll, target_pitch (rad). Static targets keep the columns of before.
std::string LogCsvHeader(bool target_columns = false);
/// One log.csv row (no newline).
std::string LogCsvRow(const StepRecord& r, bool target_columns = false);
/// The frame in colour with the detected points (green; orange where completed), the
/// virtual-plane points (blue crosses), the extraction status, the law and the FOV margin.
cv::Mat OverlayImage(const StepRecord& r, const CameraIntrinsics& K);

struct LogOptions {
  bool frames = false;          ///< frames/NNNNNN.png
  bool video = false;           ///< video.mp4
  bool overlay = false;         ///< draw the overlay on frames and video
  int frames_every = 1;         ///< write every n-th camera frame
  bool target_columns = false;  ///< the moving target's columns (LogCsvHeader)
  double outer_period_s = 0.03;
  CameraIntrinsics camera;
};

class LogWriter final : public StepObserver {
 public:
  /// Opens log.csv (and the frame sink) in `dir`; throws OutputError.
  LogWriter(OutputDir& dir, const LogOptions& options);
  void OnStep(const StepRecord& r) override;
  /// Flushes and checks log.csv, closes the video.
  void Close();

 private:
  OutputDir& dir_;
  LogOptions options_;
  std::ofstream csv_;
  FrameSink frames_;
};

}  // namespace ibvs
