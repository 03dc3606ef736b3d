#include "support/synthetic_target.hpp"

#include <cmath>

namespace ibvs::test {

namespace {
constexpr double kPi = 3.14159265358979323846;
}

Vec2 ProjectGroundPoint(const CameraIntrinsics& K, const CameraPose& pose, const Vec2& p_N) {
  const Vec3 p_C = pose.R_NC.transpose() * (Vec3(p_N.x(), p_N.y(), 0.0) - pose.p_NC_N);
  return ProjectToPixel(K, p_C);
}

Vec2 ProjectedDiscCentroidPx(const CameraIntrinsics& K, const CameraPose& pose, const Vec2& c_N,
                             double radius_m) {
  // Shoelace moments of the projected circle sampled at 4096 points.
  constexpr int kN = 4096;
  double a = 0.0, cx = 0.0, cy = 0.0;
  Vec2 prev = ProjectGroundPoint(K, pose, c_N + radius_m * Vec2(1.0, 0.0));
  for (int i = 1; i <= kN; ++i) {
    const double t = 2.0 * kPi * i / kN;
    const Vec2 cur = ProjectGroundPoint(K, pose, c_N + radius_m * Vec2(std::cos(t), std::sin(t)));
    const double cr = prev.x() * cur.y() - cur.x() * prev.y();
    a += cr;
    cx += (prev.x() + cur.x()) * cr;
    cy += (prev.y() + cur.y()) * cr;
    prev = cur;
  }
  return Vec2(cx / (3.0 * a), cy / (3.0 * a));
}

void RenderSyntheticTarget(const CameraIntrinsics& K, const CameraPose& pose,
                           const SyntheticScene& scene, cv::Mat* image) {
  image->create(K.height_px, K.width_px, CV_8UC1);
  const TargetGeometry& B = scene.target;
  const int ss = std::max(1, scene.supersample);
  const double hl = 0.5 * B.board_length_m, hw = 0.5 * B.board_width_m,
               r2 = B.disc_radius_m * B.disc_radius_m;
  const double fx = K.fx_px(), fy = K.fy_px(), cx = K.cx_px(), cy = K.cy_px();
  const Mat3& R = pose.R_NC;
  const Vec3& O = pose.p_NC_N;
  // Grey level of the ground point (x, y).
  auto shade = [&](double x, double y) {
    double v = scene.ground_level;
    for (const GroundDisc& e : scene.extras) {
      if (!e.on_top && (Vec2(x, y) - e.center_N).squaredNorm() <= e.radius_m * e.radius_m)
        v = e.level;
    }
    if (std::abs(x) <= hl && std::abs(y) <= hw) {
      v = scene.board_level;
      for (const Vec2& c : B.disc_centres_N) {
        if ((x - c.x()) * (x - c.x()) + (y - c.y()) * (y - c.y()) <= r2) v = scene.disc_level;
      }
    }
    for (const GroundDisc& e : scene.extras) {
      if (e.on_top && (Vec2(x, y) - e.center_N).squaredNorm() <= e.radius_m * e.radius_m)
        v = e.level;
    }
    for (const GroundBar& b : scene.bars) {
      const Vec2 d = Vec2(x, y) - b.center_N;
      const double c = std::cos(b.angle_rad), s = std::sin(b.angle_rad);
      if (std::abs(c * d.x() + s * d.y()) <= b.half_extent_m.x() &&
          std::abs(-s * d.x() + c * d.y()) <= b.half_extent_m.y()) {
        v = b.level;
      }
    }
    return v;
  };
  for (int row = 0; row < K.height_px; ++row) {
    uchar* out = image->ptr<uchar>(row);
    for (int col = 0; col < K.width_px; ++col) {
      double acc = 0.0;
      for (int j = 0; j < ss; ++j) {
        for (int i = 0; i < ss; ++i) {
          // Sub-sample position (pixel centre at integer coordinates), ray to n3 = 0.
          const double u = col - 0.5 + (i + 0.5) / ss, v = row - 0.5 + (j + 0.5) / ss;
          const Vec3 d = R * Vec3((u - cx) / fx, (v - cy) / fy, 1.0);
          if (d.z() <= 1e-9) {
            acc += 0.0;
            continue;
          }
          const double t = -O.z() / d.z();
          acc += shade(O.x() + t * d.x(), O.y() + t * d.y());
        }
      }
      out[col] = cv::saturate_cast<uchar>(acc / (ss * ss));
    }
  }
}

}  // namespace ibvs::test
