#include "io/run_log.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <vector>

#include "io/output_dir.hpp"

namespace ibvs {
namespace {

// Fixed formatting keeps log.csv byte-identical for the same scenario and seed.
void Put(std::string& line, double v) {
  char buf[32];
  if (std::isfinite(v)) {
    std::snprintf(buf, sizeof buf, "%.9g", v == 0.0 ? 0.0 : v);  // no "-0"
  } else {
    std::snprintf(buf, sizeof buf, "nan");
  }
  if (!line.empty()) line += ',';
  line += buf;
}
void Put(std::string& line, const char* s) {
  if (!line.empty()) line += ',';
  line += s;
}

/// Writes log.csv rows and, optionally, the camera frames.
class LogWriter final : public StepObserver {
 public:
  LogWriter(OutputDir& dir, const RunOptions& o, const Scenario& s)
      : dir_(dir),
        csv_(dir.Open("log.csv")),
        frames_every_(s.frames_every),
        overlay_(o.overlay),
        camera_(s.camera) {
    if (o.write_frames) frames_dir_ = dir.Folder("frames");
    if (o.write_video) {
      const double fps = 1.0 / (s.outer_period_s * s.frames_every);
      const std::string path = dir.PartialFile("video.mp4").string();
      video_.open(path, cv::VideoWriter::fourcc('m', 'p', '4', 'v'), fps,
                  cv::Size(s.camera.width_px, s.camera.height_px), true);
      if (!video_.isOpened()) throw OutputError("cannot open a video writer for '" + path + "'");
    }
    csv_ << LogCsvHeader() << '\n';
  }

  void OnStep(const StepRecord& r) override {
    const EulerRPY eta = EulerFromRotation(r.truth.R_NB);
    std::string l;
    Put(l, r.t_s);
    for (int i = 0; i < 3; ++i) Put(l, r.truth.p_NB_N[i]);
    Put(l, eta.roll_rad);
    Put(l, eta.pitch_rad);
    Put(l, eta.yaw_rad);
    for (int i = 0; i < 3; ++i) Put(l, r.truth.v_NB_N[i]);
    for (int i = 0; i < 3; ++i) Put(l, r.v_V_true[i]);
    for (int i = 0; i < 3; ++i) Put(l, r.truth.w_NB_B[i]);
    Put(l, ToString(r.points.status));
    Put(l, r.outer.mode);
    Put(l, r.outer.solver_failed ? 1.0 : 0.0);
    Put(l, static_cast<double>(r.outer.iterations));
    Put(l, r.outer.roll_max_rad);
    Put(l, r.outer.pitch_max_rad);
    Put(l, r.outer.scaling_factor);
    const bool v = r.features.valid;
    Put(l, v ? r.features.s.s1 : kNaN);
    Put(l, v ? r.features.s.s2 : kNaN);
    Put(l, v ? r.features.s.s3 : kNaN);
    Put(l, v ? r.features.s.s4 : kNaN);
    for (int i = 0; i < 3; ++i) Put(l, r.velocity.v_V[i]);
    Put(l, r.command.psi_rate_d);
    for (int i = 0; i < 3; ++i) Put(l, r.command.f_V[i]);
    Put(l, r.setpoint.euler_d.roll_rad);
    Put(l, r.setpoint.euler_d.pitch_rad);
    Put(l, r.setpoint.euler_d.yaw_rad);
    Put(l, r.setpoint.thrust_N);
    for (int i = 0; i < kNumRotors; ++i) Put(l, r.truth.rotor_thrust_N[i]);
    for (int i = 0; i < 3; ++i) Put(l, r.wind_N[i]);
    // Extracted points (real image, px; NaN when not found) and virtual-plane points (m).
    const bool have_points = r.points.valid();
    for (int k = 0; k < kNumTargetPoints; ++k) {
      Put(l, have_points ? r.points.point_px[k].x() : kNaN);
      Put(l, have_points ? r.points.point_px[k].y() : kNaN);
    }
    for (int k = 0; k < kNumTargetPoints; ++k) {
      Put(l, r.feature_detail.uv_V_m[k].x());
      Put(l, r.feature_detail.uv_V_m[k].y());
    }
    csv_ << l << '\n';
    dir_.Check(csv_, "log.csv");

    if ((!frames_dir_.empty() || video_.isOpened()) && r.frame && r.step % frames_every_ == 0) {
      const cv::Mat image = overlay_ ? Overlay(r) : r.frame->gray;
      if (!frames_dir_.empty()) {
        char name[32];
        std::snprintf(name, sizeof name, "%06ld.png", r.step / frames_every_);
        const std::string path = (frames_dir_ / name).string();
        // PNG compression level 1: faster to write than the default 3, files a little larger.
        if (!cv::imwrite(path, image, {cv::IMWRITE_PNG_COMPRESSION, 1})) {
          throw OutputError("cannot write frame '" + path + "'");
        }
      }
      if (video_.isOpened()) {
        cv::Mat bgr;
        if (image.channels() == 1) cv::cvtColor(image, bgr, cv::COLOR_GRAY2BGR);
        video_.write(image.channels() == 1 ? bgr : image);
      }
    }
  }

  /// The frame in colour with the detected points (green), the virtual-plane points (blue),
  /// the extraction status and the FOV margin.
  cv::Mat Overlay(const StepRecord& r) const {
    cv::Mat bgr;
    cv::cvtColor(r.frame->gray, bgr, cv::COLOR_GRAY2BGR);
    const int radius = std::max(3, camera_.width_px / 150),
              thick = std::max(1, camera_.width_px / 400);
    double margin = kNaN;
    if (r.points.valid()) {
      margin = 1e300;
      for (int k = 0; k < kNumTargetPoints; ++k) {
        const Vec2& p = r.points.point_px[k];
        cv::circle(bgr, cv::Point(int(std::lround(p.x())), int(std::lround(p.y()))), radius,
                   r.points.measured[k] ? cv::Scalar(0, 200, 0) : cv::Scalar(0, 200, 255), thick);
        margin = std::min(
            {margin, p.x(), camera_.width_px - 1 - p.x(), p.y(), camera_.height_px - 1 - p.y()});
      }
    }
    for (const Vec2& uv : r.feature_detail.uv_V_m) {
      if (!uv.allFinite()) continue;
      const Vec2 px = PixelFromSensor(camera_, uv);
      cv::drawMarker(bgr, cv::Point(int(std::lround(px.x())), int(std::lround(px.y()))),
                     cv::Scalar(255, 80, 0), cv::MARKER_CROSS, 2 * radius, thick);
    }
    char text[96];
    std::snprintf(text, sizeof text, "t=%.2f s  %s  %s  margin %s px", r.t_s,
                  ToString(r.points.status), r.outer.mode,
                  std::isfinite(margin) ? std::to_string(std::lround(margin)).c_str() : "-");
    const double scale = std::max(0.4, camera_.width_px / 1400.0);
    cv::putText(bgr, text, cv::Point(10, int(30 * scale)), cv::FONT_HERSHEY_SIMPLEX, scale,
                cv::Scalar(0, 0, 255), std::max(1, int(2 * scale)));
    return bgr;
  }

  void Close() {
    csv_.close();
    dir_.Check(csv_, "log.csv");
    if (video_.isOpened()) video_.release();
  }

 private:
  OutputDir& dir_;
  std::ofstream csv_;
  std::filesystem::path frames_dir_;
  int frames_every_;
  bool overlay_;
  CameraIntrinsics camera_;
  cv::VideoWriter video_;
};

/// Accumulates the metrics of metrics.json over the run.
class MetricsAccumulator final : public StepObserver {
 public:
  MetricsAccumulator(const Scenario& s, std::vector<double> gust_ends)
      : sc_(s), gust_end_s_(std::move(gust_ends)), gust_recovery_s_(gust_end_s_.size(), -1.0) {
    for (const Vec2& p : sc_.disc_centres_ned) centroid_ += p / kNumTargetPoints;
  }

  void OnStep(const StepRecord& r) override {
    // After the §4.4.1 termination (landing) the servoing metrics are frozen; the final pose
    // metrics still use the last step.
    const bool servoing =
        std::strcmp(r.outer.mode, "landing") != 0 && std::strcmp(r.outer.mode, "landed") != 0;
    // Sequence of active outer-loop laws (e.g. empc → yaw → empc, Fig. 3.12c).
    if (sequence_.empty() || sequence_.back() != r.outer.mode) {
      sequence_.push_back(r.outer.mode);
      switch_times_.push_back(r.t_s);
    }
    last_ = r;
    if (servoing) last_servo_ = r;
    if (!servoing) {
      if (!landing_started_) landing_t_ = r.t_s;
      landing_started_ = true;
      return;
    }
    // Inner-loop health: attitude error once the set-point has been constant for 0.3 s.
    const Vec3 eta_d = r.setpoint.euler_d.vec();
    if ((eta_d - last_eta_d_).cwiseAbs().maxCoeff() > 1e-3) last_change_t_ = r.t_s;
    last_eta_d_ = eta_d;
    if (r.t_s - last_change_t_ >= kSettleS && r.step > 0) {
      Vec3 e = r.imu.euler.vec() - prev_eta_d_;
      e.z() = WrapAngle(e.z());
      att_settled_max_ = std::max(att_settled_max_, e.cwiseAbs().maxCoeff());
    }
    prev_eta_d_ = eta_d;
    max_roll_ = std::max(max_roll_, std::fabs(r.setpoint.euler_d.roll_rad));
    max_pitch_ = std::max(max_pitch_, std::fabs(r.setpoint.euler_d.pitch_rad));
    solve_ms_.push_back(r.controller_solve_ms);
    if (r.outer.solver_failed) ++solver_failures_;
    if (r.outer.outside_feasible_set) ++empc_outside_;
    // Observer error after its transient (velocity estimate vs the true velocity in V).
    if (r.t_s >= kObserverTransientS) {
      const double e = (r.velocity.v_V - r.v_V_true).norm();
      obs_err_sq_ += e * e;
      obs_err_max_ = std::max(obs_err_max_, e);
      ++obs_n_;
    }
    if (r.frame && !r.features.valid) ++frames_lost_;
    if (!r.frame && sc_.camera_enabled && sc_.perception_mode == "rendered") ++frames_dropped_;
    // FOV margin: detected points; where the target was lost, the true projections (so a
    // target that left the image gives a negative margin).
    if (r.frame) {
      const bool detected = r.points.valid();
      const auto& pts = detected ? r.points.point_px : r.true_points_px;
      const double W = sc_.camera.width_px - 1, H = sc_.camera.height_px - 1;
      for (const Vec2& p : pts) {
        const double m = std::isfinite(p.x()) ? std::min({p.x(), W - p.x(), p.y(), H - p.y()})
                                              : -std::numeric_limits<double>::infinity();
        min_margin_ = std::min(min_margin_, m);
      }
      any_point_ = any_point_ || detected;
    }
    if (r.features.valid) {
      const ImageMoments& s = r.features.s;
      last_error_ = {s.s1, s.s2, s.s3 - 1.0, s.s4};
      have_error_ = true;
      const double e =
          std::max({std::fabs(s.s1), std::fabs(s.s2), std::fabs(s.s3 - 1.0), std::fabs(s.s4)});
      const bool within = e < sc_.convergence_tolerance;
      if (within) {
        if (converged_since_ < 0) converged_since_ = r.t_s;
        ever_converged_ = true;
        // Recovery after each gust: first step within tolerance after the gust has passed.
        for (size_t g = 0; g < gust_end_s_.size(); ++g) {
          if (gust_recovery_s_[g] < 0 && r.t_s >= gust_end_s_[g]) {
            gust_recovery_s_[g] = r.t_s - gust_end_s_[g];
          }
        }
      } else {
        converged_since_ = -1;
      }
    }
    last_valid_converged_ = r.features.valid && converged_since_ >= 0;
    // Wind: largest position deviation from the desired point after the first convergence.
    if (ever_converged_) {
      const Vec3 p_des(centroid_.x(), centroid_.y(), -sc_.z_star_m);
      max_dev_after_conv_ = std::max(max_dev_after_conv_, (r.truth.p_NB_N - p_des).norm());
    }
  }

  nlohmann::ordered_json Json(const RunSummary& sum) {
    using nlohmann::ordered_json;
    ordered_json j;
    // With a termination rule, reaching it is convergence (the run then lands).
    const bool converged = last_valid_converged_ || landing_started_;
    j["converged"] = converged;
    const double t_conv = landing_started_ && converged_since_ < 0 ? landing_t_ : converged_since_;
    j["convergence_time_s"] = converged ? ordered_json(t_conv) : ordered_json(nullptr);
    ordered_json fe = ordered_json::array();
    for (double e : last_error_)
      fe.push_back(have_error_ ? ordered_json(e) : ordered_json(nullptr));
    j["final_feature_error"] = fe;
    Vec2 c = Vec2::Zero();
    for (const Vec2& p : sc_.disc_centres_ned) c += p / kNumTargetPoints;
    const Vec3 p_des(c.x(), c.y(), -sc_.z_star_m);
    j["final_position_error_m"] = (last_servo_.truth.p_NB_N - p_des).norm();
    const double yaw = EulerFromRotation(last_servo_.truth.R_NB).yaw_rad;
    double yaw_err = WrapAngle(2.0 * yaw) / 2.0;  // (−π/2, π/2]
    j["final_yaw_error_rad"] = yaw_err;
    if (landing_started_) {
      j["landing_position_error_m"] = (last_.truth.p_NB_N.head<2>() - c).norm();
    }
    j["max_abs_roll_cmd_rad"] = max_roll_;
    j["max_abs_pitch_cmd_rad"] = max_pitch_;
    j["min_fov_margin_px"] = any_point_ && std::isfinite(min_margin_) ? ordered_json(min_margin_)
                                                                      : ordered_json(nullptr);
    j["frames_target_lost"] = frames_lost_;
    j["frames_dropped"] = frames_dropped_;
    j["solver_failures"] = solver_failures_;
    j["empc_outside_steps"] = empc_outside_;
    std::vector<double> t = solve_ms_;
    std::sort(t.begin(), t.end());
    auto q = [&](double f) {
      return t.empty() ? 0.0 : t[std::min(t.size() - 1, size_t(f * t.size()))];
    };
    j["controller_solve_ms"] = {
        {"median", q(0.5)}, {"p99", q(0.99)}, {"max", t.empty() ? 0.0 : t.back()}};
    j["attitude_error_settled_max_rad"] = att_settled_max_;
    j["max_position_deviation_after_convergence_m"] =
        ever_converged_ ? ordered_json(max_dev_after_conv_) : ordered_json(nullptr);
    ordered_json rec = ordered_json::array();
    for (double g : gust_recovery_s_)
      rec.push_back(g >= 0 ? ordered_json(g) : ordered_json(nullptr));
    j["gust_recovery_s"] = rec;
    j["observer_error_rms_mps"] = obs_n_ ? std::sqrt(obs_err_sq_ / obs_n_) : 0.0;
    j["observer_error_max_mps"] = obs_err_max_;
    j["controller_sequence"] = sequence_;
    j["controller_switch_times_s"] = switch_times_;
    j["outer_steps"] = sum.outer_steps;
    j["sim_time_s"] = sum.sim_time_s;
    j["wall_time_s"] = sum.wall_time_s;
    j["realtime_factor"] = sum.wall_time_s > 0 ? sum.sim_time_s / sum.wall_time_s : 0.0;
    const StageWallTimes& st = sum.stages;
    j["wall_time_breakdown_s"] = {{"render", st.render_s},     {"perception", st.perception_s},
                                  {"observer", st.observer_s}, {"controller", st.controller_s},
                                  {"inner_loop", st.inner_s},  {"logging", st.logging_s}};
    return j;
  }

 private:
  const Scenario& sc_;
  std::vector<double> gust_end_s_, gust_recovery_s_;
  Vec2 centroid_ = Vec2::Zero();
  bool ever_converged_ = false;
  double max_dev_after_conv_ = 0.0;
  StepRecord last_, last_servo_;
  double max_roll_ = 0, max_pitch_ = 0, min_margin_ = 1e300, converged_since_ = -1;
  bool any_point_ = false, have_error_ = false, last_valid_converged_ = false;
  bool landing_started_ = false;
  static constexpr double kObserverTransientS = 1.0;
  static constexpr double kSettleS = 0.3;
  Vec3 last_eta_d_ = Vec3::Constant(1e9), prev_eta_d_ = Vec3::Zero();
  double last_change_t_ = 0.0, att_settled_max_ = 0.0;
  double obs_err_sq_ = 0.0, obs_err_max_ = 0.0;
  long obs_n_ = 0;
  double landing_t_ = 0.0;
  std::array<double, 4> last_error_{};
  long frames_lost_ = 0, frames_dropped_ = 0, solver_failures_ = 0, empc_outside_ = 0;
  std::vector<double> solve_ms_;
  std::vector<std::string> sequence_;
  std::vector<double> switch_times_;
};

/// Fans one record out to several observers.
struct Tee final : StepObserver {
  std::vector<StepObserver*> sinks;
  void OnStep(const StepRecord& r) override {
    for (StepObserver* s : sinks) s->OnStep(r);
  }
};

}  // namespace

std::string LogCsvHeader() {
  return "t,x,y,z,roll,pitch,yaw,vn_x,vn_y,vn_z,v1,v2,v3,p,q,r,status,controller,solver_failed,"
         "solver_iterations,"
         "roll_max,pitch_max,scaling_factor,s1,s2,s3,s4,"
         "v1_hat,v2_hat,v3_hat,psi_rate_d,f1_d,f2_d,f3_d,phi_d,theta_d,psi_d,thrust_d,"
         "rotor1,rotor2,rotor3,rotor4,wind_n,wind_e,wind_d,"
         "pt1_col,pt1_row,pt2_col,pt2_row,pt3_col,pt3_row,pt4_col,pt4_row,"
         "vp1_u,vp1_n,vp2_u,vp2_n,vp3_u,vp3_n,vp4_u,vp4_n";
}

RunResult RunScenario(const Scenario& scenario, const RunOptions& options) {
  // Outputs first: a read-only or missing location fails before anything is simulated.
  OutputDir dir(options.out_dir);
  {
    std::ofstream y = dir.Open("scenario.yaml");
    y << ScenarioToYaml(scenario);
    y.close();
    dir.Check(y, "scenario.yaml");
  }

  ClosedLoop loop(scenario);
  LogWriter log(dir, options, scenario);
  MetricsAccumulator metrics(scenario, loop.gust_end_times_s());
  Tee tee;
  tee.sinks = {&log, &metrics};
  RunResult result;
  std::string numerical_error;
  try {
    result.summary = loop.Run(&tee);
  } catch (const NumericalHealthError& e) {
    // Stop at the first non-finite signal: keep the log up to there and record where.
    numerical_error = e.what();
    result.summary.wall_time_s = 0;
  }
  log.Close();

  nlohmann::ordered_json mj = metrics.Json(result.summary);
  mj["status"] = numerical_error.empty() ? "completed" : "numerical_error";
  if (!numerical_error.empty()) mj["numerical_error"] = numerical_error;
  mj["imu_fault_steps"] = loop.imu_fault_steps();
  mj["terminated_at_s"] = loop.terminated_at_s() >= 0
                              ? nlohmann::ordered_json(loop.terminated_at_s())
                              : nlohmann::ordered_json(nullptr);
  mj["landed"] = loop.landed();
  if (scenario.controller_type == "empc") mj["empc_regions"] = loop.empc_regions();
  result.metrics_json = mj.dump(2) + "\n";
  {
    std::ofstream m = dir.Open("metrics.json");
    m << result.metrics_json;
    m.close();
    dir.Check(m, "metrics.json");
  }
  dir.Commit("metrics.json");
  result.out_dir = dir.path().string();
  if (!numerical_error.empty())
    throw SimulationStopped(numerical_error + " (outputs in " + result.out_dir + ")");
  return result;
}

}  // namespace ibvs
