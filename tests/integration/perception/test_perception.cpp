// Perception on rendered images: render (OSMesa) → blob extraction (Alg. 1–3) → virtual plane
// (2.20)–(2.21) → moments (2.27), against the analytic projection of the target.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <random>

#include "features/feature_pipeline.hpp"
#include "plant/plant.hpp"
#include "sensing/renderer.hpp"
#include "vision/blob_extractor.hpp"

namespace ibvs {
namespace {

PlantParams Params() { return PlantParams{}; }  // models/quadrotor_scene.xml, thesis vehicle

/// The thesis camera's field of view at px × px.
CameraIntrinsics ThesisFovCamera(int px) { return ThesisFieldOfView(px, px); }

FeatureParams Features(const CameraIntrinsics& K) {
  FeatureParams f;
  f.intrinsics = K;
  return f;
}

/// Renders the camera at a pose and returns the frame (renderer kept alive by the fixture).
struct Scene {
  explicit Scene(int px, double light_scale = 1.0) : plant(Params()), K(ThesisFovCamera(px)) {
    RenderOptions o;
    o.light_scale = light_scale;
    renderer = std::make_unique<OffscreenRenderer>(plant.model(), plant.camera_id(), K, o);
  }
  cv::Mat Render(const Vec3& p_NB_N, const EulerRPY& euler) {
    InitialState x0;
    x0.p_NB_N = p_NB_N;
    x0.euler = euler;
    plant.Reset(x0);
    const CameraFrame& f = renderer->Render(plant.data());
    pose_p = f.p_NC_N;
    pose_R = f.R_NC;
    return f.gray.clone();
  }
  /// (2.15)–(2.16) of the disc centres at the last rendered pose.
  Vec2 TrueProjection(int k) const {
    const Vec2& c = plant.params().target.disc_centres_N[k];
    return ProjectToPixel(K, pose_R.transpose() * (Vec3(c.x(), c.y(), 0.0) - pose_p));
  }
  /// Largest distance from each extracted point to the nearest true projection.
  double MaxPointError(const TargetPointsPx& pts) const {
    double worst = 0.0;
    for (const Vec2& p : pts.point_px) {
      double best = 1e9;
      for (int k = 0; k < kNumTargetPoints; ++k)
        best = std::min(best, (p - TrueProjection(k)).norm());
      worst = std::max(worst, best);
    }
    return worst;
  }
  ImageMoments IdealMoments() const {
    return MomentsFromPose(pose_p, pose_R, ThesisTargetPointsN(), Features(K));
  }

  QuadrotorPlant plant;
  CameraIntrinsics K;
  std::unique_ptr<OffscreenRenderer> renderer;
  Vec3 pose_p = Vec3::Zero();
  Mat3 pose_R = Mat3::Identity();
};

// At the §3.8.1 initial pose the full 2800×2800 image gives the thesis's
// s_initial = (0.881, 0.764, 3, 0.174) within 0.5 % (s4 within 0.002 rad).
TEST(Perception, ThesisInitialPoseFeatures) {
  Scene scene(2800);
  const EulerRPY eta{0.0, 0.0, -0.174};
  const cv::Mat img = scene.Render(Vec3(-1.0, -0.6, -3.0), eta);
  const TargetPointsPx pts = vision::ExtractTargetPoints(img);
  ASSERT_EQ(pts.status, ExtractionStatus::kFound);
  const FeatureMeasurement m = ComputeFeatures(pts, eta, Features(scene.K));
  ASSERT_TRUE(m.valid);
  EXPECT_NEAR(m.s.s1, 0.881, 0.005 * 0.881);
  EXPECT_NEAR(m.s.s2, 0.764, 0.005 * 0.764);
  EXPECT_NEAR(m.s.s3, 3.0, 0.005 * 3.0);
  EXPECT_NEAR(m.s.s4, 0.174, 0.002);
  std::printf("[ measure ] s_initial from the 2800x2800 render: (%.5f, %.5f, %.5f, %.5f)\n", m.s.s1,
              m.s.s2, m.s.s3, m.s.s4);
}

// a* computed from the target geometry equals the a of a rendered image at the desired pose
// (1 m above the target centre, yaw aligned): s = s_ref = (0, 0, 1, 0).
TEST(Perception, DesiredPoseGivesReferenceFeatures) {
  Scene scene(1400);
  const EulerRPY eta{0.0, 0.0, 0.0};
  const cv::Mat img = scene.Render(Vec3(0.0, 0.0, -1.0), eta);
  const TargetPointsPx pts = vision::ExtractTargetPoints(img);
  ASSERT_EQ(pts.status, ExtractionStatus::kFound);
  const FeatureParams fp = Features(scene.K);
  const FeatureResult r = ComputeFeaturesDetailed(pts, eta, fp);
  ASSERT_TRUE(r.measurement.valid);
  EXPECT_NEAR(r.intermediates.moments.a_m2 / fp.a_star_m2(), 1.0, 0.005);
  EXPECT_NEAR(r.measurement.s.s1, 0.0, 1e-3);
  EXPECT_NEAR(r.measurement.s.s2, 0.0, 1e-3);
  EXPECT_NEAR(r.measurement.s.s3, 1.0, 0.0025);
  EXPECT_NEAR(r.measurement.s.s4, 0.0, 2e-3);
  std::printf("[ measure ] a(rendered, desired pose) / a* = %.5f\n",
              r.intermediates.moments.a_m2 / fp.a_star_m2());
}

// Rendered features agree with the features of the true pose for tilted views: the virtual
// plane removes roll and pitch.
TEST(Perception, RenderedFeaturesMatchIdealOnTiltedViews) {
  Scene scene(1400);
  struct P {
    Vec3 p;
    EulerRPY e;
  };
  const std::vector<P> poses{{Vec3(-0.3, 0.2, -1.5), {0.2, -0.1, 0.3}},
                             {Vec3(0.4, -0.3, -2.0), {-0.25, 0.15, -0.6}},
                             {Vec3(-0.6, -0.4, -2.5), {0.1, 0.25, 1.2}},
                             {Vec3(0.2, 0.5, -1.2), {0.15, 0.2, -1.4}}};
  for (const P& pose : poses) {
    const cv::Mat img = scene.Render(pose.p, pose.e);
    const TargetPointsPx pts = vision::ExtractTargetPoints(img);
    ASSERT_EQ(pts.status, ExtractionStatus::kFound);
    EXPECT_LT(scene.MaxPointError(pts), 1.0);
    const FeatureMeasurement m = ComputeFeatures(pts, pose.e, Features(scene.K));
    const ImageMoments ideal = scene.IdealMoments();
    ASSERT_TRUE(m.valid);
    EXPECT_NEAR(m.s.s1, ideal.s1, 2e-3);
    EXPECT_NEAR(m.s.s2, ideal.s2, 2e-3);
    EXPECT_NEAR(m.s.s3, ideal.s3, 2e-3 * ideal.s3);
    EXPECT_NEAR(m.s.s4, ideal.s4, 3e-3);
  }
}

// A board moved kinematically (a moving target, issue 17: the plant's and the renderer's body
// poses) is rendered where it is: the extracted points match the projection of the moved disc
// centres P_k = p_NT + R_NT (x_k, y_k, 0) within 1 px, translated and on a tilted, heaving
// deck, and the features of a translated level board equal those of the vehicle moved the
// other way.
TEST(Perception, MovedBoardIsRenderedAtItsPose) {
  Scene scene(1400);
  const int target = mj_name2id(scene.plant.model(), mjOBJ_BODY, "target");
  ASSERT_GE(target, 0);
  struct Case {
    Vec3 p_NT;
    EulerRPY tilt;
  };
  for (const Case& c : {Case{Vec3(0.7, -0.4, 0.0), {0.0, 0.0, 0.0}},
                        Case{Vec3(-0.2, 0.3, -0.15), {5.0 * M_PI / 180, -3.0 * M_PI / 180, 0.0}}}) {
    const Mat3 R_NT = RotationFromEuler(c.tilt);
    const BodyPose moved_pose = QuadrotorPlant::TargetBodyPose(c.p_NT, R_NT);
    scene.plant.SetTargetPose(moved_pose);
    scene.renderer->SetBodyPose(target, moved_pose);
    const Vec3 p_NB = c.p_NT + Vec3(-0.3, 0.2, -1.8);
    const cv::Mat img = scene.Render(p_NB, {0.1, -0.05, 0.4});
    const TargetPointsPx pts = vision::ExtractTargetPoints(img);
    ASSERT_EQ(pts.status, ExtractionStatus::kFound);
    double worst = 0.0;
    for (const Vec2& q : pts.point_px) {
      double best = 1e9;
      for (const Vec2& d : scene.plant.params().target.disc_centres_N) {
        const Vec3 P_N = c.p_NT + R_NT * Vec3(d.x(), d.y(), 0.0);
        best = std::min(
            best,
            (q - ProjectToPixel(scene.K, scene.pose_R.transpose() * (P_N - scene.pose_p))).norm());
      }
      worst = std::max(worst, best);
    }
    EXPECT_LT(worst, 1.0);
    if (c.tilt.roll_rad == 0.0) {  // level: the relative pose is what the features see
      const ImageMoments moved = ComputeFeatures(pts, {0.1, -0.05, 0.4}, Features(scene.K)).s;
      const BodyPose rest_pose = QuadrotorPlant::TargetBodyPose(Vec3::Zero(), Mat3::Identity());
      scene.plant.SetTargetPose(rest_pose);
      scene.renderer->SetBodyPose(target, rest_pose);
      const cv::Mat still = scene.Render(p_NB - c.p_NT, {0.1, -0.05, 0.4});
      const ImageMoments rest =
          ComputeFeatures(vision::ExtractTargetPoints(still), {0.1, -0.05, 0.4}, Features(scene.K))
              .s;
      EXPECT_NEAR(moved.s1, rest.s1, 1e-3);
      EXPECT_NEAR(moved.s2, rest.s2, 1e-3);
      EXPECT_NEAR(moved.s3, rest.s3, 1e-3);
      EXPECT_NEAR(moved.s4, rest.s4, 1e-3);
    }
  }
}

// ---- Robustness: correct points within a stated tolerance, or a clear "not found" -------------

TEST(PerceptionRobustness, BrighterAndDarkerLighting) {
  for (double light : {0.45, 0.7, 1.5}) {
    Scene scene(1400, light);
    const cv::Mat img = scene.Render(Vec3(-0.3, 0.2, -1.8), {0.1, -0.1, 0.4});
    const TargetPointsPx pts = vision::ExtractTargetPoints(img);
    ASSERT_EQ(pts.status, ExtractionStatus::kFound) << "light scale " << light;
    EXPECT_LT(scene.MaxPointError(pts), 1.0) << "light scale " << light;
  }
}

TEST(PerceptionRobustness, OneBlobOccludedIsCompleted) {
  Scene scene(1400);
  cv::Mat img = scene.Render(Vec3(-0.2, 0.1, -1.6), {0.05, 0.1, 0.2});
  const Vec2 hidden = scene.TrueProjection(2);
  cv::circle(img, cv::Point(int(hidden.x()), int(hidden.y())), 45, cv::Scalar(255), cv::FILLED);
  const TargetPointsPx pts = vision::ExtractTargetPoints(img);
  ASSERT_EQ(pts.status, ExtractionStatus::kCompleted);
  int completed = 0;
  for (int k = 0; k < kNumTargetPoints; ++k) {
    if (!pts.measured[k]) {
      ++completed;
      EXPECT_LT((pts.point_px[k] - hidden).norm(), 3.0);
    }
  }
  EXPECT_EQ(completed, 1);
  EXPECT_LT(scene.MaxPointError(pts), 3.0);
}

TEST(PerceptionRobustness, TargetPartlyOrFullyOutsideTheImage) {
  Scene scene(1400);
  // Partly outside, 1 m above the ground (half field of view 0.7 m): from dx = 0.3 m the board
  // is cut by the image border, from 0.4 m two discs are. Either correct points or not
  // found — never wrong points; with the discs inside, the points must be found.
  int valid = 0;
  for (double dx : {0.32, 0.36, 0.39, 0.45, 0.5}) {
    const cv::Mat img = scene.Render(Vec3(-dx, 0.0, -1.0), {0.0, 0.0, 0.0});
    const TargetPointsPx pts = vision::ExtractTargetPoints(img);
    std::printf("[ measure ] target %.2f m off-centre: %s\n", dx, ToString(pts.status));
    if (pts.valid()) {
      EXPECT_LT(scene.MaxPointError(pts), 3.0) << "offset " << dx;
      ++valid;
    }
  }
  EXPECT_GE(valid, 2);  // 0.32 and 0.36 m (at 0.39 m the discs are 10 px from the border)
  // Fully outside.
  const cv::Mat img = scene.Render(Vec3(3.0, 3.0, -1.5), {0.0, 0.0, 0.0});
  EXPECT_EQ(vision::ExtractTargetPoints(img).status, ExtractionStatus::kNotFound);
}

TEST(PerceptionRobustness, DarkClutterOffTheBoard) {
  Scene scene(1400);
  cv::Mat img = scene.Render(Vec3(-0.2, 0.1, -2.0), {0.0, 0.0, 0.3});
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> u(0, 1399);
  int drawn = 0;
  while (drawn < 25) {
    const cv::Point c(u(rng), u(rng));
    const Vec2 cc(c.x, c.y);
    bool near_board = false;
    for (int k = 0; k < kNumTargetPoints; ++k)
      near_board |= (cc - scene.TrueProjection(k)).norm() < 350;
    if (near_board) continue;
    cv::circle(img, c, 8 + drawn % 20, cv::Scalar(drawn % 3 * 20), cv::FILLED);
    ++drawn;
  }
  const TargetPointsPx pts = vision::ExtractTargetPoints(img);
  ASSERT_EQ(pts.status, ExtractionStatus::kFound);
  EXPECT_LT(scene.MaxPointError(pts), 1.0);
}

TEST(PerceptionRobustness, GaussianImageNoise) {
  Scene scene(1400);
  cv::Mat img = scene.Render(Vec3(-0.2, 0.1, -2.0), {0.1, 0.0, -0.3});
  cv::Mat noise(img.size(), CV_16SC1);
  cv::theRNG().state = 12345;
  cv::randn(noise, 0, 12);
  cv::Mat noisy;
  img.convertTo(noisy, CV_16SC1);
  noisy += noise;
  noisy.convertTo(img, CV_8UC1);  // saturating
  const TargetPointsPx pts = vision::ExtractTargetPoints(img);
  ASSERT_EQ(pts.status, ExtractionStatus::kFound);
  EXPECT_LT(scene.MaxPointError(pts), 1.0);
}

}  // namespace
}  // namespace ibvs
