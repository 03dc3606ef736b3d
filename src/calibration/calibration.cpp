#include "calibration/calibration.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <sstream>
#include <stdexcept>

#include "io/media.hpp"
#include "plant/mujoco_support.hpp"

namespace ibvs {
namespace {

// ---- The board of models/calibration_scene.xml ---------------------------------------------
// Inner corners at w1 = (i − 4)·s, w2 = (j − 2.5)·s; in N the second axis flips sign.
constexpr int kCols = 9;  // inner corners along n1
constexpr int kRows = 6;  // inner corners along n2
constexpr double kSquare_m = 0.05;
constexpr double kBackingHalfX_m = 0.3;  // white backing board (pattern + one square of margin)
constexpr double kBackingHalfY_m = 0.225;

std::vector<Vec3> InnerCornersN() {
  std::vector<Vec3> p;
  for (int j = 0; j < kRows; ++j) {
    for (int i = 0; i < kCols; ++i) {
      p.push_back(PositionNFromW(Vec3((i - 4) * kSquare_m, (j - 2.5) * kSquare_m, 0.0)));
    }
  }
  return p;
}

/// Board frame points in OpenCV's detection order (row-major over the pattern size).
std::vector<cv::Point3f> BoardObjectPoints() {
  std::vector<cv::Point3f> p;
  for (int r = 0; r < kRows; ++r) {
    for (int c = 0; c < kCols; ++c) {
      p.emplace_back(static_cast<float>(c * kSquare_m), static_cast<float>(r * kSquare_m), 0.0f);
    }
  }
  return p;
}

/// Uniform in [lo, hi) from the raw output of std::mt19937_64 (fully specified by the standard,
/// unlike std::uniform_real_distribution), so poses are identical on every platform.
class Uniform {
 public:
  explicit Uniform(std::uint64_t seed) : gen_(seed) {}
  double operator()(double lo, double hi) {
    return lo + (hi - lo) * static_cast<double>(gen_() >> 11) * 0x1.0p-53;
  }

 private:
  std::mt19937_64 gen_;
};

/// Camera looking at `aim_N` from distance `d` along the unit direction `a_N` (camera → aim),
/// rolled by `roll` about that direction, panned so that the aim point images at (du, dv) px
/// from the principal point.
struct SampledPose {
  Vec3 p_NC_N;
  Mat3 R_NC;
};

SampledPose LookAt(const Vec3& aim_N, const Vec3& a_N, double d, double roll, double du_n,
                   double dv_n) {
  // R0: c3 = a, c1 = n1 projected on the image plane, then the roll about c3.
  Vec3 c1 = Vec3::UnitX() - Vec3::UnitX().dot(a_N) * a_N;
  c1.normalize();
  Mat3 R0;
  R0 << c1, a_N.cross(c1), a_N;
  R0 = R0 * Rz(roll);
  // Pan: the ray r through (du, dv) must map onto a: R_NC r = a = R0 e3.
  const Vec3 r = Vec3(du_n, dv_n, 1.0).normalized();
  const Mat3 R_off = Eigen::Quaterniond::FromTwoVectors(r, Vec3::UnitZ()).toRotationMatrix();
  return {aim_N - d * a_N, R0 * R_off};
}

/// Every point projects in front of the camera and inside the image with a margin.
bool InsideImage(const CameraIntrinsics& K, const SampledPose& pose, const std::vector<Vec3>& pts,
                 double margin_px) {
  for (const Vec3& p_N : pts) {
    const Vec3 p_C = pose.R_NC.transpose() * (p_N - pose.p_NC_N);
    if (p_C.z() <= 0.0) return false;
    const Vec2 px = ProjectToPixel(K, p_C);
    if (px.x() < margin_px || px.y() < margin_px || px.x() > K.width_px - 1 - margin_px ||
        px.y() > K.height_px - 1 - margin_px) {
      return false;
    }
  }
  return true;
}

/// Seeded poses that frame the whole board (backing board corners inside the final image and
/// inside the renderer's ideal pre-remap image).
std::vector<SampledPose> SamplePoses(const CalibrationOptions& o) {
  const CameraIntrinsics& K = o.camera;
  // The renderer's ideal image: centred, undistorted, square pixels of the height that gives
  // MuJoCo's fovy (equal to K's pixels unless K's pixels are not square).
  CameraIntrinsics ideal = K;
  ideal.principal_offset_col_px = ideal.principal_offset_row_px = 0.0;
  ideal.k1 = ideal.k2 = ideal.p1 = ideal.p2 = ideal.k3 = 0.0;
  ideal.pixel_size_m = 2.0 * K.focal_length_m * std::tan(0.5 * K.fovy_rad()) / K.height_px;
  std::vector<Vec3> outline;
  for (double sx : {-1.0, 1.0}) {
    for (double sy : {-1.0, 1.0})
      outline.emplace_back(sx * kBackingHalfX_m, sy * kBackingHalfY_m, 0.0);
  }
  const double short_px = std::min(K.width_px, K.height_px);
  const double margin_px = std::max(2.0, 0.01 * short_px);

  Uniform u(o.seed);
  std::vector<SampledPose> poses;
  constexpr int kAttemptsPerView = 2000;
  for (int v = 0; v < o.views; ++v) {
    bool found = false;
    for (int attempt = 0; attempt < kAttemptsPerView && !found; ++attempt) {
      // Scale: the pattern's long side (0.5 m) spans 45–90 % of the shorter image side.
      const double fill = u(0.45, 0.9);
      const double d = 10 * kSquare_m * K.fx_px() / (fill * short_px);
      // Viewing direction: tilt from n3 in a random azimuth, random roll, aim near the centre.
      const double tilt = u(0.0, o.max_tilt_rad), azimuth = u(-M_PI, M_PI);
      const Vec3 a_N(std::sin(tilt) * std::cos(azimuth), std::sin(tilt) * std::sin(azimuth),
                     std::cos(tilt));
      const Vec3 aim_N(u(-0.05, 0.05), u(-0.05, 0.05), 0.0);
      const double roll = u(-M_PI, M_PI);
      // Pan: place the aim point anywhere the board could still fit.
      const double free_x = std::max(0.0, 0.5 * (K.width_px - fill * short_px));
      const double free_y = std::max(0.0, 0.5 * (K.height_px - fill * short_px));
      const double du_n = u(-free_x, free_x) / K.fx_px();
      const double dv_n = u(-free_y, free_y) / K.fy_px();
      const SampledPose pose = LookAt(aim_N, a_N, d, roll, du_n, dv_n);
      const double axis_tilt = std::acos(std::clamp(pose.R_NC(2, 2), -1.0, 1.0));
      found = axis_tilt <= o.max_tilt_rad && InsideImage(K, pose, outline, margin_px) &&
              InsideImage(ideal, pose, outline, margin_px);
      if (found) poses.push_back(pose);
    }
    if (!found) {
      throw std::runtime_error(
          "calibration: cannot find a camera pose that frames the whole "
          "checkerboard in a " +
          std::to_string(K.width_px) + "x" + std::to_string(K.height_px) + " image");
    }
  }
  return poses;
}

/// Half-size of the cornerSubPix window: a quarter of the shortest square side in the image,
/// so the window never reaches a neighbouring corner.
int SubPixHalfWindow(const std::vector<cv::Point2f>& c) {
  double shortest = std::numeric_limits<double>::infinity();
  for (int r = 0; r < kRows; ++r) {
    for (int k = 0; k < kCols; ++k) {
      const cv::Point2f& p = c[r * kCols + k];
      if (k + 1 < kCols) shortest = std::min(shortest, cv::norm(c[r * kCols + k + 1] - p));
      if (r + 1 < kRows) shortest = std::min(shortest, cv::norm(c[(r + 1) * kCols + k] - p));
    }
  }
  return std::clamp(static_cast<int>(0.25 * shortest), 2, 15);
}

double RelError(double est, double truth) { return std::abs(est - truth) / std::abs(truth); }

IntrinsicsEstimate FromCv(const cv::Mat& K, const cv::Mat& dist) {
  IntrinsicsEstimate e;
  e.fx_px = K.at<double>(0, 0);
  e.fy_px = K.at<double>(1, 1);
  e.cx_px = K.at<double>(0, 2);
  e.cy_px = K.at<double>(1, 2);
  const auto coeff = [&](int i) {
    return i < static_cast<int>(dist.total()) ? dist.at<double>(i) : 0.0;
  };
  e.k1 = coeff(0);
  e.k2 = coeff(1);
  e.p1 = coeff(2);
  e.p2 = coeff(3);
  e.k3 = coeff(4);
  return e;
}

nlohmann::ordered_json Json(const IntrinsicsEstimate& e) {
  return {{"fx_px", e.fx_px}, {"fy_px", e.fy_px}, {"cx_px", e.cx_px},
          {"cy_px", e.cy_px}, {"k1", e.k1},       {"k2", e.k2},
          {"p1", e.p1},       {"p2", e.p2},       {"k3", e.k3}};
}

}  // namespace

double CalibrationReport::fx_rel_error() const { return RelError(estimate.fx_px, truth.fx_px); }
double CalibrationReport::fy_rel_error() const { return RelError(estimate.fy_px, truth.fy_px); }
double CalibrationReport::cx_rel_error() const { return RelError(estimate.cx_px, truth.cx_px); }
double CalibrationReport::cy_rel_error() const { return RelError(estimate.cy_px, truth.cy_px); }
double CalibrationReport::max_rel_error() const {
  return std::max({fx_rel_error(), fy_rel_error(), cx_rel_error(), cy_rel_error()});
}

std::string CalibrationReport::ToText() const {
  std::ostringstream os;
  char line[256];
  std::snprintf(line, sizeof(line),
                "Camera calibration (thesis 4.3.1): %dx%d px, %dx%d inner corners of %.0f mm\n",
                image_width_px, image_height_px, pattern_cols, pattern_rows, square_m * 1e3);
  os << line;
  std::snprintf(line, sizeof(line), "  views used        %d of %d\n", views_used, views_rendered);
  os << line;
  std::snprintf(line, sizeof(line), "  RMS reprojection  %.4f px\n", rms_reprojection_px);
  os << line;
  std::snprintf(line, sizeof(line),
                "  corner error      %.4f px RMS, %.4f px max (detected vs exact projection)\n",
                corner_error_rms_px, corner_error_max_px);
  os << line;
  os << "  parameter      estimate        truth      std.dev.   error (rel)\n";
  const auto row = [&](const char* name, double est, double tru, double sd) {
    std::snprintf(line, sizeof(line), "  %-4s   %13.4f  %11.4f  %12.4f   %+.4f (%.3f %%)\n", name,
                  est, tru, sd, est - tru, 100.0 * RelError(est, tru));
    os << line;
  };
  row("fx", estimate.fx_px, truth.fx_px, stddev.fx_px);
  row("fy", estimate.fy_px, truth.fy_px, stddev.fy_px);
  row("cx", estimate.cx_px, truth.cx_px, stddev.cx_px);
  row("cy", estimate.cy_px, truth.cy_px, stddev.cy_px);
  const auto drow = [&](const char* name, double est, double tru, double sd, bool fixed) {
    std::snprintf(line, sizeof(line), "  %-4s   %13.6f  %11.6f  %12.6f   %+.6f%s\n", name, est, tru,
                  sd, est - tru, fixed ? " (fixed)" : "");
    os << line;
  };
  drow("k1", estimate.k1, truth.k1, stddev.k1, false);
  drow("k2", estimate.k2, truth.k2, stddev.k2, false);
  drow("p1", estimate.p1, truth.p1, stddev.p1, false);
  drow("p2", estimate.p2, truth.p2, stddev.p2, false);
  drow("k3", estimate.k3, truth.k3, stddev.k3, fix_k3);
  os << "  view  height_m  tilt_rad   yaw_rad  detected  rms_px  corner_err_px\n";
  for (size_t i = 0; i < views.size(); ++i) {
    const CalibrationView& v = views[i];
    std::snprintf(line, sizeof(line), "  %4zu  %8.3f  %8.3f  %+8.3f  %8s  %6.3f  %13.3f\n", i,
                  -v.p_NC_N.z(), v.tilt_rad, v.euler.yaw_rad, v.detected ? "yes" : "no", v.rms_px,
                  v.corner_error_px);
    os << line;
  }
  return os.str();
}

std::string CalibrationReport::ToJson() const {
  nlohmann::ordered_json j;
  j["image_width_px"] = image_width_px;
  j["image_height_px"] = image_height_px;
  j["pattern_cols"] = pattern_cols;
  j["pattern_rows"] = pattern_rows;
  j["square_m"] = square_m;
  j["views_rendered"] = views_rendered;
  j["views_used"] = views_used;
  j["rms_reprojection_px"] = rms_reprojection_px;
  j["corner_error_rms_px"] = corner_error_rms_px;
  j["corner_error_max_px"] = corner_error_max_px;
  j["fix_k3"] = fix_k3;
  j["estimate"] = Json(estimate);
  j["truth"] = Json(truth);
  j["stddev"] = Json(stddev);
  j["relative_error"] = {{"fx", fx_rel_error()},
                         {"fy", fy_rel_error()},
                         {"cx", cx_rel_error()},
                         {"cy", cy_rel_error()}};
  nlohmann::ordered_json vs = nlohmann::ordered_json::array();
  for (const CalibrationView& v : views) {
    vs.push_back({{"p_NC_N", {v.p_NC_N.x(), v.p_NC_N.y(), v.p_NC_N.z()}},
                  {"euler_rpy_rad", {v.euler.roll_rad, v.euler.pitch_rad, v.euler.yaw_rad}},
                  {"tilt_rad", v.tilt_rad},
                  {"detected", v.detected},
                  {"rms_px", v.rms_px},
                  {"corner_error_px", v.corner_error_px}});
  }
  j["views"] = vs;
  return j.dump(2) + "\n";
}

CalibrationReport RunCalibration(const CalibrationOptions& o) {
  const CameraIntrinsics& K = o.camera;
  if (o.views <= 0) throw std::invalid_argument("calibration: views must be > 0");

  // Scene: the rig's free joint carries the camera; C = B (identity camera in the FLU body).
  ModelPtr model = LoadModel(o.model_path);
  const int cam_id = RequireId(model.get(), mjOBJ_CAMERA, "cam");
  const int qadr = model->jnt_qposadr[RequireId(model.get(), mjOBJ_JOINT, "rig_root")];
  DataPtr data(mj_makeData(model.get()));
  OffscreenRenderer renderer(model.get(), cam_id, K, o.render);

  if (!o.save_views_dir.empty()) std::filesystem::create_directories(o.save_views_dir);

  CalibrationReport rep;
  rep.image_width_px = K.width_px;
  rep.image_height_px = K.height_px;
  rep.pattern_cols = kCols;
  rep.pattern_rows = kRows;
  rep.square_m = kSquare_m;
  rep.fix_k3 = o.fix_k3;
  rep.truth = {K.fx_px(), K.fy_px(), K.cx_px(), K.cy_px(), K.k1, K.k2, K.p1, K.p2, K.k3};

  // Render each pose and detect the inner corners.
  const std::vector<Vec3> corners_N = InnerCornersN();
  const std::vector<cv::Point3f> object = BoardObjectPoints();
  std::vector<std::vector<cv::Point3f>> object_points;
  std::vector<std::vector<cv::Point2f>> image_points;
  std::vector<int> used;  // index into rep.views of each calibrated view
  double err2_sum = 0.0;
  for (const SampledPose& pose : SamplePoses(o)) {
    // Pose in N → MuJoCo qpos (position in W, FLU orientation in W, quaternion w x y z).
    const Vec3 p_W = PositionWFromN(pose.p_NC_N);
    const Eigen::Quaterniond q(RotationWFFromNB(pose.R_NC));
    mjtNum* qpos = data->qpos + qadr;
    qpos[0] = p_W.x(), qpos[1] = p_W.y(), qpos[2] = p_W.z();
    qpos[3] = q.w(), qpos[4] = q.x(), qpos[5] = q.y(), qpos[6] = q.z();
    const CameraFrame& frame = renderer.Render(data.get());

    CalibrationView view;
    view.p_NC_N = frame.p_NC_N;
    view.euler = EulerFromRotation(frame.R_NC);
    view.tilt_rad = std::acos(std::clamp(frame.R_NC(2, 2), -1.0, 1.0));
    if (!o.save_views_dir.empty()) {
      char name[64];
      std::snprintf(name, sizeof(name), "view_%02d.png", static_cast<int>(rep.views.size()));
      media::WriteImage((std::filesystem::path(o.save_views_dir) / name).string(), frame.gray);
    }

    std::vector<cv::Point2f> corners;
    view.detected =
        cv::findChessboardCorners(frame.gray, cv::Size(kCols, kRows), corners,
                                  cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE);
    if (view.detected) {
      const int hw = SubPixHalfWindow(corners);
      cv::cornerSubPix(
          frame.gray, corners, cv::Size(hw, hw), cv::Size(-1, -1),
          cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 100, 1e-4));
      // Ground truth: each detected corner against the nearest exact projection (the detector's
      // starting corner is arbitrary, the nearest projection is not: squares are > 10 px).
      double view_err2 = 0.0;
      for (const cv::Point2f& c : corners) {
        double best = std::numeric_limits<double>::infinity();
        for (const Vec3& p_N : corners_N) {
          const Vec2 px = ProjectToPixel(K, frame.R_NC.transpose() * (p_N - frame.p_NC_N));
          best = std::min(best, (px - Vec2(c.x, c.y)).squaredNorm());
        }
        view_err2 += best;
        rep.corner_error_max_px = std::max(rep.corner_error_max_px, std::sqrt(best));
      }
      err2_sum += view_err2;
      view.corner_error_px = std::sqrt(view_err2 / corners.size());
      object_points.push_back(object);
      image_points.push_back(corners);
      used.push_back(static_cast<int>(rep.views.size()));
    }
    rep.views.push_back(view);
  }
  rep.views_rendered = static_cast<int>(rep.views.size());
  rep.views_used = static_cast<int>(used.size());
  if (rep.views_used < o.min_views) {
    throw std::runtime_error("calibration: the checkerboard was detected in only " +
                             std::to_string(rep.views_used) + " of " +
                             std::to_string(rep.views_rendered) + " views (need at least " +
                             std::to_string(o.min_views) + ")");
  }
  rep.corner_error_rms_px = std::sqrt(err2_sum / (rep.views_used * kCols * kRows));

  // Calibrate: K with zero skew, (k1, k2, p1, p2[, k3]).
  cv::Mat Kcv, dist, std_int, std_ext, per_view;
  std::vector<cv::Mat> rvecs, tvecs;
  const int flags = o.fix_k3 ? cv::CALIB_FIX_K3 : 0;
  rep.rms_reprojection_px = cv::calibrateCamera(
      object_points, image_points, cv::Size(K.width_px, K.height_px), Kcv, dist, rvecs, tvecs,
      std_int, std_ext, per_view, flags,
      cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 200, 1e-12));
  rep.estimate = FromCv(Kcv, dist);
  // stdDeviationsIntrinsics: (fx, fy, cx, cy, k1, k2, p1, p2, k3, ...).
  rep.stddev.fx_px = std_int.at<double>(0);
  rep.stddev.fy_px = std_int.at<double>(1);
  rep.stddev.cx_px = std_int.at<double>(2);
  rep.stddev.cy_px = std_int.at<double>(3);
  rep.stddev.k1 = std_int.at<double>(4);
  rep.stddev.k2 = std_int.at<double>(5);
  rep.stddev.p1 = std_int.at<double>(6);
  rep.stddev.p2 = std_int.at<double>(7);
  rep.stddev.k3 = std_int.at<double>(8);
  for (size_t i = 0; i < used.size(); ++i)
    rep.views[used[i]].rms_px = per_view.at<double>(static_cast<int>(i));
  return rep;
}

}  // namespace ibvs
