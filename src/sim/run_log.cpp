#include "sim/run_log.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>

#include "common/camera_model.hpp"
#include "io/csv_row.hpp"

namespace ibvs {

std::string LogCsvHeader(bool target_columns) {
  return std::string(
             "t,x,y,z,roll,pitch,yaw,vn_x,vn_y,vn_z,v1,v2,v3,p,q,r,status,controller,solver_failed,"
             "solver_iterations,"
             "roll_max,pitch_max,scaling_factor,s1,s2,s3,s4,"
             "v1_hat,v2_hat,v3_hat,psi_rate_d,f1_d,f2_d,f3_d,phi_d,theta_d,psi_d,thrust_d,"
             "rotor1,rotor2,rotor3,rotor4,wind_n,wind_e,wind_d,"
             "pt1_col,pt1_row,pt2_col,pt2_row,pt3_col,pt3_row,pt4_col,pt4_row,"
             "vp1_u,vp1_n,vp2_u,vp2_n,vp3_u,vp3_n,vp4_u,vp4_n,"
             "vsens1,vsens2,vsens3,acc_b1,acc_b2,acc_b3,t_meas,meas_age,"
             "tp1_col,tp1_row,tp2_col,tp2_row,tp3_col,tp3_row,tp4_col,tp4_row") +
         (target_columns ? ",target_n,target_e,target_d,target_vn,target_ve,target_vd,target_roll,"
                           "target_pitch"
                         : "");
}

std::string LogCsvRow(const StepRecord& r, bool target_columns) {
  const EulerRPY eta = EulerFromRotation(r.truth.R_NB);
  CsvRow l;
  l << r.t_s;
  for (int i = 0; i < 3; ++i) l << r.truth.p_NB_N[i];
  l << eta.roll_rad;
  l << eta.pitch_rad;
  l << eta.yaw_rad;
  for (int i = 0; i < 3; ++i) l << r.truth.v_NB_N[i];
  for (int i = 0; i < 3; ++i) l << r.v_V_true[i];
  for (int i = 0; i < 3; ++i) l << r.truth.w_NB_B[i];
  l << ToString(r.points.status);
  l << r.outer.mode;
  l << (r.outer.solver_failed ? 1.0 : 0.0);
  l << static_cast<double>(r.outer.iterations);
  l << r.outer.roll_max_rad;
  l << r.outer.pitch_max_rad;
  l << r.outer.scaling_factor;
  const bool v = r.features.valid;
  l << (v ? r.features.s.s1 : kNaN);
  l << (v ? r.features.s.s2 : kNaN);
  l << (v ? r.features.s.s3 : kNaN);
  l << (v ? r.features.s.s4 : kNaN);
  for (int i = 0; i < 3; ++i) l << r.velocity.v_V[i];
  l << r.command.psi_rate_d;
  for (int i = 0; i < 3; ++i) l << r.command.f_V[i];
  l << r.setpoint.euler_d.roll_rad;
  l << r.setpoint.euler_d.pitch_rad;
  l << r.setpoint.euler_d.yaw_rad;
  l << r.setpoint.thrust_N;
  for (int i = 0; i < kNumRotors; ++i) l << r.truth.rotor_thrust_N[i];
  for (int i = 0; i < 3; ++i) l << r.wind_N[i];
  // Extracted points (real image, px; NaN when not found) and virtual-plane points (m).
  const bool have_points = r.points.valid();
  for (int k = 0; k < kNumTargetPoints; ++k) {
    l << (have_points ? r.points.point_px[k].x() : kNaN);
    l << (have_points ? r.points.point_px[k].y() : kNaN);
  }
  for (int k = 0; k < kNumTargetPoints; ++k) {
    l << r.feature_detail.uv_V_m[k].x();
    l << r.feature_detail.uv_V_m[k].y();
  }
  // Onboard velocity sensor (V, m/s; NaN when absent) and accelerometer (B, m/s²).
  for (int i = 0; i < 3; ++i) l << (r.velocity_sensor.valid ? r.velocity_sensor.v_V[i] : kNaN);
  for (int i = 0; i < 3; ++i) l << r.imu.specific_force_B[i];
  // The measurement the controller used: its time and its age now (NaN: none).
  const double t_meas = r.features_used.valid ? r.features_used.t_s : kNaN;
  l << t_meas;
  l << r.t_s - t_meas;
  // The true disc-centre projections in the delivered frame (px; NaN: no frame / behind)
  for (int k = 0; k < kNumTargetPoints; ++k) {
    l << r.frame_true_points_px[k].x();
    l << r.frame_true_points_px[k].y();
  }
  if (target_columns) {
    for (int i = 0; i < 3; ++i) l << r.target.p_NT_N[i];
    for (int i = 0; i < 3; ++i) l << r.target.v_NT_N[i];
    const EulerRPY e = EulerFromRotation(r.target.R_NT);
    l << e.roll_rad;
    l << e.pitch_rad;
  }
  return l.str();
}

cv::Mat OverlayImage(const StepRecord& r, const CameraIntrinsics& K) {
  cv::Mat bgr;
  cv::cvtColor(r.frame->gray, bgr, cv::COLOR_GRAY2BGR);
  const int radius = std::max(3, K.width_px / 150), thick = std::max(1, K.width_px / 400);
  double margin = kNaN;
  if (r.points.valid()) {
    margin = 1e300;
    for (int k = 0; k < kNumTargetPoints; ++k) {
      const Vec2& p = r.points.point_px[k];
      cv::circle(bgr, cv::Point(int(std::lround(p.x())), int(std::lround(p.y()))), radius,
                 r.points.measured[k] ? cv::Scalar(0, 200, 0) : cv::Scalar(0, 200, 255), thick);
      margin = std::min(margin, BorderMarginPx(p, K.width_px, K.height_px));
    }
  }
  for (const Vec2& uv : r.feature_detail.uv_V_m) {
    if (!uv.allFinite()) continue;
    const Vec2 px = PixelFromSensor(K, uv);
    cv::drawMarker(bgr, cv::Point(int(std::lround(px.x())), int(std::lround(px.y()))),
                   cv::Scalar(255, 80, 0), cv::MARKER_CROSS, 2 * radius, thick);
  }
  char text[96];
  std::snprintf(text, sizeof text, "t=%.2f s  %s  %s  margin %s px", r.t_s,
                ToString(r.points.status), r.outer.mode,
                std::isfinite(margin) ? std::to_string(std::lround(margin)).c_str() : "-");
  const double scale = std::max(0.4, K.width_px / 1400.0);
  cv::putText(bgr, text, cv::Point(10, int(30 * scale)), cv::FONT_HERSHEY_SIMPLEX, scale,
              cv::Scalar(0, 0, 255), std::max(1, int(2 * scale)));
  return bgr;
}

namespace {
FrameSinkOptions SinkOptions(const LogOptions& o) {
  FrameSinkOptions f;
  f.png = o.frames;
  f.video = o.video;
  f.video_fps = 1.0 / (o.outer_period_s * o.frames_every);
  f.size = cv::Size(o.camera.width_px, o.camera.height_px);
  return f;
}
}  // namespace

LogWriter::LogWriter(OutputDir& dir, const LogOptions& options)
    : dir_(dir), options_(options), csv_(dir.Open("log.csv")), frames_(dir, SinkOptions(options)) {
  csv_ << LogCsvHeader(options.target_columns) << '\n';
}

void LogWriter::OnStep(const StepRecord& r) {
  csv_ << LogCsvRow(r, options_.target_columns) << '\n';
  dir_.Check(csv_, "log.csv");
  if (frames_.enabled() && r.frame && r.step % options_.frames_every == 0) {
    frames_.Write(r.step / options_.frames_every,
                  options_.overlay ? OverlayImage(r, options_.camera) : r.frame->gray);
  }
}

void LogWriter::Close() {
  csv_.close();
  dir_.Check(csv_, "log.csv");
  frames_.Close();
}

}  // namespace ibvs
