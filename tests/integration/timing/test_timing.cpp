// Timing-correct perception in the closed loop (issue 14), on rendered images at 240 × 240 px
// with the thesis field of view: a late frame's features carry its measurement time and are
// computed with the attitude at that time (not at delivery); a blurred frame's measurement
// time is mid-exposure; the delay-aware estimators hand the controller features predicted to
// the present; log.csv records the measurement time and age.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "sim/closed_loop.hpp"
#include "sim/run.hpp"

namespace ibvs {
namespace {

const std::vector<std::string> kSmall{"camera.width=240", "camera.height=240",
                                      "camera.pixel_size_m=1.633e-5", "duration_s=1.5"};

Scenario Load(std::vector<std::string> overrides) {
  overrides.insert(overrides.begin(), kSmall.begin(), kSmall.end());
  return LoadScenarioFile(IBVS_SOURCE_DIR "/scenarios/thesis/nmpc.yaml", overrides);
}

struct Row {
  double t_s;
  ImuReading imu;
  TargetPointsPx points;
  FeatureMeasurement features, used;
  ImageMoments true_now;  ///< the features of the true pose at t_s
};

struct Recorder : StepObserver {
  explicit Recorder(const Scenario& s) : sc(s) {
    fp.intrinsics = s.camera;
    fp.z_star_m = s.z_star_m;
    fp.target_N = s.target.points_N();
    fp.d_C_m = s.camera_offset_body_m;
  }
  void OnStep(const StepRecord& r) override {
    const Vec3 p_C = r.truth.p_NB_N + r.truth.R_NB * sc.camera_offset_body_m;
    rows.push_back({r.t_s, r.imu, r.points, r.features, r.features_used,
                    MomentsFromPose(p_C, r.truth.R_NB, fp.target_N, fp)});
  }
  const Scenario& sc;
  FeatureParams fp;
  std::vector<Row> rows;
};

std::vector<Row> Record(const Scenario& s) {
  ClosedLoop loop(s);
  Recorder rec(s);
  loop.Run(&rec);
  return rec.rows;
}

// Two frames late: the features are those of the frame's points with the IMU attitude of the
// camera instant the frame was captured at (two rows earlier), bit for bit, and stamped with
// that time; with the attitude at delivery they would differ during the initial tilt.
TEST(Timing, LateFramesUseTheAttitudeAtTheirMeasurementTime) {
  const Scenario s = Load({"camera.latency_frames=2"});
  const std::vector<Row> rows = Record(s);
  FeatureParams fp;
  fp.intrinsics = s.camera;
  fp.z_star_m = s.z_star_m;
  fp.target_N = s.target.points_N();
  long checked = 0;
  double worst_now = 0.0;
  for (size_t k = 2; k < rows.size(); ++k) {
    const Row& r = rows[k];
    if (!r.features.valid) continue;
    EXPECT_NEAR(r.features.t_s, rows[k - 2].t_s, 1e-12);
    const ImageMoments then =
        ComputeFeaturesDetailed(r.points, rows[k - 2].imu.euler, fp).measurement.s;
    EXPECT_EQ(then.s1, r.features.s.s1);
    EXPECT_EQ(then.s2, r.features.s.s2);
    EXPECT_EQ(then.s3, r.features.s.s3);
    const ImageMoments now = ComputeFeaturesDetailed(r.points, r.imu.euler, fp).measurement.s;
    worst_now = std::max(worst_now, std::hypot(now.s1 - then.s1, now.s2 - then.s2));
    ++checked;
  }
  std::printf("checked %ld frames; the attitude at delivery would move s1, s2 by up to %.4f\n",
              checked, worst_now);
  EXPECT_GT(checked, 40);
  EXPECT_GT(worst_now, 0.05);  // measured 0.34 during the initial tilt
}

// With a 5-ms exposure (motion blur) and no latency the measurement time is mid-exposure.
TEST(Timing, BlurredFramesAreMeasuredAtMidExposure) {
  const std::vector<Row> rows =
      Record(Load({"camera.blur.exposure_time_s=0.005", "camera.blur.subframes=4"}));
  long valid = 0;
  for (const Row& r : rows) {
    if (!r.features.valid) continue;
    EXPECT_NEAR(r.features.t_s, r.t_s - 0.0025, 1e-12);
    ++valid;
  }
  EXPECT_GT(valid, 40);
}

// Three frames late: the delay-compensated observer and the Kalman filter give the controller
// features predicted to now, much closer to the true present features than the 90-ms-old
// measurement (during the descent); the thesis observer passes the measurement on.
TEST(Timing, DelayAwareEstimatorsPredictTheFeaturesToNow) {
  for (const char* type : {"high_gain", "high_gain_delay_compensated", "ekf"}) {
    const std::vector<Row> rows =
        Record(Load({"camera.latency_frames=3", std::string("observer.type=") + type}));
    double e_meas = 0.0, e_used = 0.0;
    long n = 0;
    for (const Row& r : rows) {
      if (r.t_s < 0.3 || !r.features.valid || !r.used.valid) continue;
      e_meas += std::pow(r.features.s.s1 - r.true_now.s1, 2) +
                std::pow(r.features.s.s3 - r.true_now.s3, 2);
      e_used += std::pow(r.used.s.s1 - r.true_now.s1, 2) + std::pow(r.used.s.s3 - r.true_now.s3, 2);
      EXPECT_EQ(r.used.predicted, std::string(type) != "high_gain");
      EXPECT_NEAR(r.used.t_s, r.features.t_s, 1e-12);  // the time of the measurement used
      ++n;
    }
    e_meas = std::sqrt(e_meas / n);
    e_used = std::sqrt(e_used / n);
    std::printf("%s: RMS error to the present features: measurement %.4f, controller input %.4f\n",
                type, e_meas, e_used);
    ASSERT_GT(n, 30);
    if (std::string(type) == "high_gain") {
      EXPECT_EQ(e_used, e_meas);
    } else {
      EXPECT_LT(e_used, 0.5 * e_meas);  // measured 0.22 (delay-compensated), 0.06 (ekf)
    }
  }
}

// log.csv: t_meas and meas_age per row (three frames: 0.09 s once frames arrive; NaN before).
TEST(Timing, LogRecordsMeasurementTimeAndAge) {
  const Scenario s = Load({"camera.latency_frames=3"});
  RunOptions o;
  o.out_dir = std::string(IBVS_TEST_TIMING_DIR) + "/log";
  std::filesystem::create_directories(o.out_dir);
  RunScenario(s, o);
  std::ifstream in(o.out_dir + "/log.csv");
  std::string line;
  std::getline(in, line);
  std::vector<std::string> header;
  std::stringstream hs(line);
  for (std::string c; std::getline(hs, c, ',');) header.push_back(c);
  auto column = [&](const std::string& name) {
    const auto it = std::find(header.begin(), header.end(), name);
    EXPECT_NE(it, header.end()) << name;
    return static_cast<size_t>(it - header.begin());
  };
  const size_t t_meas = column("t_meas"), meas_age = column("meas_age");
  const size_t pt1 = column("pt1_col"), tp1 = column("tp1_col");
  long rows = 0, aged = 0;
  double worst_px = 0.0;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ls(line);
    for (std::string c; std::getline(ls, c, ',');) f.push_back(c);
    ASSERT_EQ(f.size(), header.size());
    const double t = std::stod(f[0]), age = std::stod(f[meas_age]);
    if (rows < 3) {
      EXPECT_TRUE(std::isnan(age)) << "row " << rows;  // no frame delivered yet
    } else {
      EXPECT_NEAR(age, 0.09, 1e-9) << "t " << t;
      EXPECT_NEAR(std::stod(f[t_meas]), t - 0.09, 1e-9);
      ++aged;
      // tp1..tp4 are the projections in the delivered (3-frame-old) image: the detected points
      // lie on them, not on the projections of the present pose
      for (size_t k = 0; k < 8; ++k) {
        const double d = std::fabs(std::stod(f[pt1 + k]) - std::stod(f[tp1 + k]));
        ASSERT_TRUE(std::isfinite(d)) << "t " << t;  // the target is in view throughout
        worst_px = std::max(worst_px, d);
      }
    }
    ++rows;
  }
  EXPECT_LT(worst_px, 1.0);
  EXPECT_EQ(rows, 50);
  EXPECT_EQ(aged, 47);
}

}  // namespace
}  // namespace ibvs
