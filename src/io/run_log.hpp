// Per-run outputs (DESIGN.md §4): log.csv (one row per outer step, SI units), metrics.json,
// scenario.yaml (resolved) and frames/NNNNNN.png, all written through OutputDir.
//
// Metric definitions (s_ref = (0, 0, 1, 0), e = s − s_ref, tol = metrics.convergence_tolerance):
//   converged            the last outer step has a valid measurement with |e|∞ < tol, and
//   convergence_time_s   is the time of the first step after which every step with a valid
//                        measurement has |e|∞ < tol (null when not converged);
//   final_feature_error  e at the last step with a valid measurement (nulls if none);
//   final_position_error_m  ‖p_NB_N − p*‖ at the end, p* = (disc-centre centroid, −Z*);
//   final_yaw_error_rad  ψ − β at the end wrapped to (−π/2, π/2] (the target is symmetric
//                        under a half turn; β = 0: board long axis along n1);
//   min_fov_margin_px    smallest distance from a point to the image border over the camera
//                        frames: the detected points, or — in frames where the target was
//                        lost — the true projections of the disc centres (negative when the
//                        target left the image); null when no point was ever detected or a
//                        disc went behind the camera;
//   frames_target_lost   camera frames without a valid measurement;
//   frames_dropped       camera instants without a frame (camera.drop_*, latency warm-up);
//   status               "completed", or "numerical_error" with `numerical_error` naming the
//                        signal and the time (the run stopped there; exit code 3);
//   imu_fault_steps      inner steps whose IMU sample was non-finite or stale (the last valid
//                        one was used);
//   controller_solve_ms  median / p99 / max wall time of the outer-loop computation;
//   controller_sequence, controller_switch_times_s  the active outer-loop laws in order
//                        (nmpc, empc, yaw, hold, hover, landing, …) and when each started;
//   empc_regions, empc_outside_steps  EMPC runs: region count of the explicit law, and steps
//                        whose state was outside the explored partition (nearest-region law);
//   attitude_error_settled_max_rad  largest |η − η_d| (IMU vs the set-point of the previous
//                        step) once η_d has been constant (within 1e-3 rad) for 0.3 s;
//   max_position_deviation_after_convergence_m  largest ‖p_NB_N − p*‖ after the first step
//                        with |e|∞ < tol (wind rejection; null if never within tolerance);
//   gust_recovery_s      per 1-cosine gust: time from the gust's end to the first step with
//                        |e|∞ < tol (null: never recovered);
//   observer_error_rms_mps, observer_error_max_mps  ‖v̂ − v‖ (V frame) over t ≥ 1 s (after the
//                        observer's transient), while servoing;
//   terminated_at_s, landed, landing_position_error_m (horizontal, at the end)  the §4.4.1
//                        termination rule and the landing after it. With a
//                        termination rule the servoing metrics above cover the servoing phase
//                        only, and reaching the rule counts as converged (convergence_time_s is
//                        the tolerance time if it was reached, else the termination time).
#pragma once

#include <stdexcept>
#include <string>

#include "sim/closed_loop.hpp"

namespace ibvs {

/// The run stopped on a numerical health-check failure; its outputs (log up to the failure,
/// metrics.json with "status": "numerical_error") were written.
struct SimulationStopped : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct RunOptions {
  std::string out_dir = "out/run";
  bool write_frames = false;
  bool write_video = false;  ///< DIR/video.mp4 (OpenCV VideoWriter, mp4v), frames_every decimates
  bool overlay = false;      ///< draw points, virtual-plane points, status and FOV margin
};

struct RunResult {
  std::string out_dir;
  RunSummary summary;
  std::string metrics_json;  ///< the text written to metrics.json
};

/// Runs a scenario end to end and writes its outputs; throws OutputError / ScenarioError /
/// MujocoError with a located message. The output folder is checked before simulating.
RunResult RunScenario(const Scenario& scenario, const RunOptions& options);

/// The log.csv header (column names, in order).
std::string LogCsvHeader();

}  // namespace ibvs
