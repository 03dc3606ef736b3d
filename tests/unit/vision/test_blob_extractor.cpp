// Blob extraction, thesis §4.3.2 Algorithms 1–3, on synthetic images rendered from the analytic
// pinhole projection (tests/support/synthetic_target.hpp, 4×4 supersampled unless noted).
//
// Ground truth for a measured blob is the area centroid of the projected disc (the ellipse
// centre); it differs from the projection of the disc centre by the perspective bias, which is
// computed in PerspectiveBiasOfDiscCentroids. Completed points are predicted ellipse centres too.
#include <gtest/gtest.h>

#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <random>

#include "common/frames.hpp"
#include "support/synthetic_target.hpp"
#include "vision/blob_extractor.hpp"

namespace ibvs::vision {
namespace {

using test::CameraPose;
using test::GroundDisc;
using test::ProjectedDiscCentroidPx;
using test::ProjectGroundPoint;
using test::RenderSyntheticTarget;
using test::SyntheticScene;

constexpr double kMeasuredTolPx = 0.05;  // measured blob vs projected-disc area centroid
constexpr double kNoisyTolPx = 0.15;     // same, with Gaussian noise σ = 8 grey levels
constexpr double kCompletedTolPx = 0.3;  // completed blob vs projected-disc area centroid
constexpr double kCornerTolPx = 0.3;     // refined board corner vs projected board corner

// Same field of view at every resolution: fx = 2000 px × width / 2800 (the default camera).
CameraIntrinsics Camera(int w, int h) {
  return ThesisFieldOfView(w, h);  // w >= h in every use
}

// Camera at height h whose optical axis meets the ground at `aim` (N frame), attitude (φ,θ,ψ).
CameraPose Pose(double h, double roll, double pitch, double yaw, Vec2 aim = Vec2::Zero()) {
  CameraPose p;
  p.R_NC = RotationFromEuler({roll, pitch, yaw});
  const Vec3 d = p.R_NC.col(2);
  p.p_NC_N = Vec3(aim.x(), aim.y(), 0.0) - (h / d.z()) * d;
  return p;
}

struct Truth {
  std::array<Vec2, 4> centroid;  // area centroids of the projected discs
  std::array<Vec2, 4> center;    // projections of the disc centres
};

Truth MakeTruth(const CameraIntrinsics& K, const CameraPose& pose, const TargetGeometry& L,
                double yaw) {
  Truth t;
  const int shift = std::cos(yaw) >= 0 ? 0 : 2;  // the half-turn rule of the point order
  for (int k = 0; k < 4; ++k) {
    const Vec2 c = L.disc_centres_N[(k + shift) % 4];
    t.centroid[k] = ProjectedDiscCentroidPx(K, pose, c, L.disc_radius_m);
    t.center[k] = ProjectGroundPoint(K, pose, c);
  }
  return t;
}

double MaxError(const TargetPointsPx& p, const std::array<Vec2, 4>& truth) {
  double e = 0.0;
  for (int k = 0; k < 4; ++k) e = std::max(e, (p.point_px[k] - truth[k]).norm());
  return e;
}

struct PoseCase {
  double h, roll, pitch, yaw;
  Vec2 aim;
};

const std::vector<PoseCase>& Poses() {
  static const std::vector<PoseCase> poses{
      {1.5, 0.0, 0.0, 0.0, {0, 0}},        {2.0, 0.1, -0.05, 0.3, {0.2, -0.1}},
      {1.2, -0.3, 0.0, -0.6, {0.1, 0.1}},  {2.5, 0.0, 0.3, 1.2, {-0.3, 0.2}},
      {3.0, 0.2, 0.2, -1.4, {0.5, -0.4}},  {1.8, -0.2, 0.25, 2.4, {0, 0}},
      {1.4, 0.3, -0.3, 0.8, {-0.1, 0.05}}, {2.2, -0.1, 0.1, -2.9, {0.3, 0.3}},
  };
  return poses;
}

// Several poses (tilts ≤ 0.3 rad, yaws on both sides of ±90°, 1.2–3 m) at 640×480.
TEST(BlobExtractor, FindsFourBlobsAcrossPoses) {
  const CameraIntrinsics K = Camera(640, 480);
  SyntheticScene scene;
  BlobExtractor ex;
  double worst = 0.0, worst_corner = 0.0;
  for (const PoseCase& c : Poses()) {
    const CameraPose pose = Pose(c.h, c.roll, c.pitch, c.yaw, c.aim);
    cv::Mat img;
    RenderSyntheticTarget(K, pose, scene, &img);
    const TargetPointsPx p = ex.Extract(img);
    ASSERT_EQ(p.status, ExtractionStatus::kFound)
        << "h " << c.h << " yaw " << c.yaw << ": " << ex.diagnostics().reject_reason;
    for (bool m : p.measured) EXPECT_TRUE(m);
    const double e = MaxError(p, MakeTruth(K, pose, scene.target, c.yaw).centroid);
    EXPECT_LT(e, kMeasuredTolPx) << "h " << c.h << " yaw " << c.yaw;
    worst = std::max(worst, e);
    // Board corners (sub-pixel, in the point order's frame) whenever they are all in view.
    const TargetGeometry& L = scene.target;
    const int shift = std::cos(c.yaw) >= 0 ? 0 : 2;
    const std::array<Vec2, 4> bc{Vec2(0.4, 0.3), Vec2(-0.4, 0.3), Vec2(-0.4, -0.3),
                                 Vec2(0.4, -0.3)};
    bool in_view = true;
    for (const Vec2& b : bc) {
      const Vec2 q = ProjectGroundPoint(K, pose, b);
      in_view =
          in_view && q.x() > 3 && q.y() > 3 && q.x() < K.width_px - 4 && q.y() < K.height_px - 4;
    }
    (void)L;
    EXPECT_EQ(ex.diagnostics().corners_valid, in_view) << "h " << c.h << " yaw " << c.yaw;
    if (ex.diagnostics().corners_valid) {
      for (int k = 0; k < 4; ++k) {
        const double ec = (ex.diagnostics().board_corners_px[k] -
                           ProjectGroundPoint(K, pose, bc[(k + shift) % 4]))
                              .norm();
        EXPECT_LT(ec, kCornerTolPx) << k;
        worst_corner = std::max(worst_corner, ec);
      }
    }
  }
  std::printf("[ accuracy ] 640x480, %zu poses: max centroid error %.4f px, corner error %.4f px\n",
              Poses().size(), worst, worst_corner);
}

// The same at 700×700 and 2800×2800 (pyramid levels 1 and 3; 2×2 supersampling at 2800).
TEST(BlobExtractor, FindsFourBlobsAtOtherResolutions) {
  for (int n : {700, 2800}) {
    const CameraIntrinsics K = Camera(n, n);
    SyntheticScene scene;
    scene.supersample = n > 1000 ? 2 : 4;
    double worst = 0.0;
    for (int i : {1, 4, 6}) {
      const PoseCase& c = Poses()[i];
      const CameraPose pose = Pose(c.h, c.roll, c.pitch, c.yaw, c.aim);
      cv::Mat img;
      RenderSyntheticTarget(K, pose, scene, &img);
      ExtractionDiagnostics d;
      const TargetPointsPx p = ExtractTargetPoints(img, {}, &d);
      ASSERT_EQ(p.status, ExtractionStatus::kFound) << n << ": " << d.reject_reason;
      const double e = MaxError(p, MakeTruth(K, pose, scene.target, c.yaw).centroid);
      EXPECT_LT(e, kMeasuredTolPx * n / 640.0) << n;  // same tolerance in angle
      worst = std::max(worst, e);
      EXPECT_EQ(d.pyramid_level, n > 1000 ? 3 : 1);
    }
    std::printf("[ accuracy ] %dx%d: max centroid error %.4f px\n", n, n, worst);
  }
}

// 5600×5600, twice the thesis resolution: pyramid level 4, so the corner refinement's edge
// profiles (2·(2 s + 4) + 1 = 73 samples at scale s = 16) are longer than at 2800 px (41).
TEST(BlobExtractor, FindsFourBlobsAtTwiceTheThesisResolution) {
  const CameraIntrinsics K = Camera(5600, 5600);
  SyntheticScene scene;
  scene.supersample = 1;
  const PoseCase& c = Poses()[1];
  const CameraPose pose = Pose(c.h, c.roll, c.pitch, c.yaw, c.aim);
  cv::Mat img;
  RenderSyntheticTarget(K, pose, scene, &img);
  ExtractionDiagnostics d;
  const TargetPointsPx p = ExtractTargetPoints(img, {}, &d);
  ASSERT_EQ(p.status, ExtractionStatus::kFound) << d.reject_reason;
  EXPECT_EQ(d.pyramid_level, 4);
  EXPECT_TRUE(d.corners_valid);
  // Without supersampling the rendered discs carry ±0.5-px aliasing on their outline; the
  // centroid averages it over ~10^5 pixels, so the angle tolerance of the test above holds.
  EXPECT_LT(MaxError(p, MakeTruth(K, pose, scene.target, c.yaw).centroid),
            kMeasuredTolPx * 5600 / 640.0);
}

// Perspective bias: area centroid of a projected disc vs the projection of its centre.
TEST(BlobExtractor, PerspectiveBiasOfDiscCentroids) {
  const CameraIntrinsics K = Camera(640, 480);
  const TargetGeometry L;
  double worst = 0.0;
  for (const PoseCase& c : Poses()) {
    const CameraPose pose = Pose(c.h, c.roll, c.pitch, c.yaw, c.aim);
    const Truth t = MakeTruth(K, pose, L, c.yaw);
    worst = std::max(worst,
                     MaxError(TargetPointsPx{ExtractionStatus::kFound, t.centroid, {}}, t.center));
  }
  std::printf("[ accuracy ] perspective bias (centroid - projected centre): max %.4f px\n", worst);
  EXPECT_GT(worst, 0.1);  // not negligible against kMeasuredTolPx: hence the ellipse centres
  EXPECT_LT(worst, 0.5);
}

// Darker (×0.45: board 101 < the thesis' start threshold 120) and brighter (×1.2 + 40: ground
// 148 > 120) images.
TEST(BlobExtractor, DarkerAndBrighterImages) {
  const CameraIntrinsics K = Camera(640, 480);
  SyntheticScene scene;
  const PoseCase& c = Poses()[1];
  const CameraPose pose = Pose(c.h, c.roll, c.pitch, c.yaw, c.aim);
  const Truth truth = MakeTruth(K, pose, scene.target, c.yaw);
  for (auto [gain, offset] : {std::pair{0.45, 0.0}, std::pair{1.2, 40.0}, std::pair{0.8, 30.0}}) {
    SyntheticScene s = scene;
    s.ground_level = gain * scene.ground_level + offset;
    s.board_level = std::min(255.0, gain * scene.board_level + offset);
    s.disc_level = gain * scene.disc_level + offset;
    cv::Mat img;
    RenderSyntheticTarget(K, pose, s, &img);
    BlobExtractor ex;
    const TargetPointsPx p = ex.Extract(img);
    ASSERT_EQ(p.status, ExtractionStatus::kFound) << gain << ": " << ex.diagnostics().reject_reason;
    EXPECT_LT(MaxError(p, truth.centroid), kMeasuredTolPx) << gain;
    std::printf("[ accuracy ] gain %.2f offset %.0f: threshold %d, error %.4f px\n", gain, offset,
                ex.diagnostics().threshold, MaxError(p, truth.centroid));
  }
}

// One blob hidden under a white patch: completed from the board corners by the homography.
TEST(BlobExtractor, OccludedBlobIsCompleted) {
  const CameraIntrinsics K = Camera(640, 480);
  double worst = 0.0;
  for (int i : {0, 1, 3, 6}) {
    const PoseCase& c = Poses()[i];
    for (int hidden = 0; hidden < 4; ++hidden) {
      SyntheticScene scene;
      scene.extras.push_back({scene.target.disc_centres_N[hidden], 0.07, scene.board_level, true});
      const CameraPose pose = Pose(c.h, c.roll, c.pitch, c.yaw, c.aim);
      cv::Mat img;
      RenderSyntheticTarget(K, pose, scene, &img);
      BlobExtractor ex;
      const TargetPointsPx p = ex.Extract(img);
      ASSERT_EQ(p.status, ExtractionStatus::kCompleted) << ex.diagnostics().reject_reason;
      const Truth t = MakeTruth(K, pose, scene.target, c.yaw);
      const int k_hidden = (hidden + (std::cos(c.yaw) >= 0 ? 0 : 2)) % 4;
      for (int k = 0; k < 4; ++k) {
        EXPECT_EQ(p.measured[k], k != k_hidden);
        if (k == k_hidden) {
          const double e = (p.point_px[k] - t.centroid[k]).norm();
          EXPECT_LT(e, kCompletedTolPx) << "pose " << i << " hidden " << hidden;
          worst = std::max(worst, e);
        } else {
          EXPECT_LT((p.point_px[k] - t.centroid[k]).norm(), kMeasuredTolPx);
        }
      }
    }
  }
  std::printf("[ accuracy ] completed blob: max error %.4f px\n", worst);
}

// Two blobs hidden: still completed (2 measured + 4 corners).
TEST(BlobExtractor, TwoOccludedBlobsAreCompleted) {
  const CameraIntrinsics K = Camera(640, 480);
  SyntheticScene scene;
  scene.extras.push_back({scene.target.disc_centres_N[0], 0.07, scene.board_level, true});
  scene.extras.push_back({scene.target.disc_centres_N[2], 0.07, scene.board_level, true});
  const PoseCase& c = Poses()[1];
  const CameraPose pose = Pose(c.h, c.roll, c.pitch, c.yaw, c.aim);
  cv::Mat img;
  RenderSyntheticTarget(K, pose, scene, &img);
  const TargetPointsPx p = ExtractTargetPoints(img);
  ASSERT_EQ(p.status, ExtractionStatus::kCompleted);
  const Truth t = MakeTruth(K, pose, scene.target, c.yaw);
  EXPECT_FALSE(p.measured[0]);
  EXPECT_FALSE(p.measured[2]);
  EXPECT_LT(MaxError(p, t.centroid), kCompletedTolPx);
}

// A half-covered blob has a wrong centroid: it must be dropped (and completed), not reported.
TEST(BlobExtractor, PartlyCoveredBlobIsNotReportedAsMeasured) {
  const CameraIntrinsics K = Camera(640, 480);
  SyntheticScene scene;
  const Vec2 c1 = scene.target.disc_centres_N[1];
  scene.extras.push_back({c1 + Vec2(0.05, 0.0), 0.05, scene.board_level, true});
  const CameraPose pose = Pose(1.5, 0.05, 0.1, 0.2);
  cv::Mat img;
  RenderSyntheticTarget(K, pose, scene, &img);
  const TargetPointsPx p = ExtractTargetPoints(img);
  ASSERT_EQ(p.status, ExtractionStatus::kCompleted);
  EXPECT_FALSE(p.measured[1]);
  EXPECT_LT(MaxError(p, MakeTruth(K, pose, scene.target, 0.2).centroid), kCompletedTolPx);
}

// A blob partly outside the image: its centroid is unknowable and the board corners near it are
// outside too, so nothing is reported. With the board cut but all blobs inside: found.
TEST(BlobExtractor, BlobPartlyOutsideTheImage) {
  const CameraIntrinsics K = Camera(640, 480);
  SyntheticScene scene;
  // Disc 0 at (0.25, 0.2) straddles the right image border (col 639) at 1.5 m, yaw 0.
  const double fx = K.fx_px(), h = 1.5;
  const double x_shift = (320.0 / fx) * h - 0.25;  // disc 0 centre on the border column
  const CameraPose cut = Pose(h, 0, 0, 0, Vec2(-x_shift, 0.0));
  cv::Mat img;
  RenderSyntheticTarget(K, cut, scene, &img);
  BlobExtractor ex;
  EXPECT_EQ(ex.Extract(img).status, ExtractionStatus::kNotFound) << ex.diagnostics().reject_reason;

  // Board cut by the border, all four discs inside the image.
  const double x_in = (300.0 / fx) * h - 0.3;
  const CameraPose board_cut = Pose(h, 0, 0, 0, Vec2(-x_in, 0.0));
  RenderSyntheticTarget(K, board_cut, scene, &img);
  const TargetPointsPx p = ex.Extract(img);
  ASSERT_EQ(p.status, ExtractionStatus::kFound) << ex.diagnostics().reject_reason;
  EXPECT_FALSE(ex.diagnostics().corners_valid);
  EXPECT_LT(MaxError(p, MakeTruth(K, board_cut, scene.target, 0).centroid), kMeasuredTolPx);
}

TEST(BlobExtractor, TargetOutsideTheImageIsNotFound) {
  const CameraIntrinsics K = Camera(640, 480);
  SyntheticScene scene;
  cv::Mat img;
  RenderSyntheticTarget(K, Pose(1.5, 0, 0, 0.3, Vec2(3.0, 0.0)), scene, &img);
  EXPECT_EQ(ExtractTargetPoints(img).status, ExtractionStatus::kNotFound);
  EXPECT_EQ(ExtractTargetPoints(cv::Mat()).status, ExtractionStatus::kNoImage);
}

// Random dark shapes on the ground, a bright decoy card and a card with two holes.
TEST(BlobExtractor, ClutterOffTheBoard) {
  const CameraIntrinsics K = Camera(640, 480);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.5, 1.5), r(0.02, 0.15), lv(0, 60);
  for (int trial = 0; trial < 4; ++trial) {
    SyntheticScene scene;
    while (scene.extras.size() < 40) {
      const Vec2 c(u(rng), u(rng));
      const double rad = r(rng);
      if (std::abs(c.x()) < 0.4 + rad + 0.02 && std::abs(c.y()) < 0.3 + rad + 0.02) continue;
      scene.extras.push_back({c, rad, lv(rng), false});
    }
    // A bright disc with two dark spots next to the board (a 2-child decoy parent).
    scene.extras.push_back({Vec2(0.0, -0.62), 0.2, 235.0, false});
    scene.extras.push_back({Vec2(-0.08, -0.62), 0.04, 20.0, false});
    scene.extras.push_back({Vec2(0.08, -0.62), 0.04, 20.0, false});
    const PoseCase& c = Poses()[trial];
    const CameraPose pose = Pose(c.h + 0.5, c.roll, c.pitch, c.yaw, c.aim);
    cv::Mat img;
    RenderSyntheticTarget(K, pose, scene, &img);
    BlobExtractor ex;
    const TargetPointsPx p = ex.Extract(img);
    ASSERT_EQ(p.status, ExtractionStatus::kFound)
        << trial << ": " << ex.diagnostics().reject_reason;
    EXPECT_LT(MaxError(p, MakeTruth(K, pose, scene.target, c.yaw).centroid), kMeasuredTolPx);
  }
}

// Dark disc-sized marks on the board itself (a fifth, sixth … blob inside the parent): the
// four blobs the board-corner homography predicts are reported, found and measured, at the
// accuracy of a clean board; the marks are ignored. With max_children 4 (the thesis's
// Algorithm 1) such a board is rejected, and with the board cut by the image border (no usable
// corners) nothing is reported rather than a guess.
TEST(BlobExtractor, MarksOnTheBoardAreIgnored) {
  const CameraIntrinsics K = Camera(640, 480);
  const std::vector<std::vector<Vec2>> marks{
      {Vec2(0.3, 0.0)},
      {Vec2(0.0, 0.2), Vec2(0.0, -0.2)},
      {Vec2(0.3, 0.0), Vec2(-0.3, 0.0), Vec2(0.0, 0.2), Vec2(0.0, -0.2)}};
  double worst = 0.0;
  for (const std::vector<Vec2>& on_board : marks) {
    for (int i : {0, 1, 3, 6}) {  // the poses whose board corners are all in the image
      SyntheticScene scene;
      for (const Vec2& c : on_board) {
        scene.extras.push_back({c, scene.target.disc_radius_m, scene.disc_level, true});
      }
      const PoseCase& pc = Poses()[i];
      const CameraPose pose = Pose(pc.h, pc.roll, pc.pitch, pc.yaw, pc.aim);
      cv::Mat img;
      RenderSyntheticTarget(K, pose, scene, &img);
      BlobExtractor ex;
      const TargetPointsPx p = ex.Extract(img);
      ASSERT_EQ(p.status, ExtractionStatus::kFound)
          << on_board.size() << " marks, pose " << i << ": " << ex.diagnostics().reject_reason;
      for (int k = 0; k < 4; ++k) EXPECT_TRUE(p.measured[k]);
      const double e = MaxError(p, MakeTruth(K, pose, scene.target, pc.yaw).centroid);
      EXPECT_LT(e, kMeasuredTolPx) << on_board.size() << " marks, pose " << i;
      worst = std::max(worst, e);
      BlobExtractorParams thesis;
      thesis.max_children = 4;
      BlobExtractor four(thesis);
      EXPECT_EQ(four.Extract(img).status, ExtractionStatus::kNotFound);
    }
  }
  std::printf("[ accuracy ] with marks on the board: max error %.4f px\n", worst);
  // The board cut by the image border: its corners are unusable, so five blobs are not sorted out
  SyntheticScene scene;
  scene.extras.push_back({Vec2(0.3, 0.0), scene.target.disc_radius_m, scene.disc_level, true});
  const CameraPose cut = Pose(1.2, 0.0, 0.0, 0.0, Vec2(0.0, 0.55));
  cv::Mat img;
  RenderSyntheticTarget(K, cut, scene, &img);
  BlobExtractor ex;
  EXPECT_NE(ex.Extract(img).status, ExtractionStatus::kFound) << ex.diagnostics().reject_reason;
  BlobExtractorParams bad;
  bad.max_children = 3;
  EXPECT_THROW(BlobExtractor{bad}, std::invalid_argument);
}

TEST(BlobExtractor, GaussianNoise) {
  const CameraIntrinsics K = Camera(640, 480);
  SyntheticScene scene;
  double worst = 0.0;
  cv::RNG rng(11);
  for (int i = 0; i < 8; ++i) {
    const PoseCase& c = Poses()[i];
    const CameraPose pose = Pose(c.h, c.roll, c.pitch, c.yaw, c.aim);
    cv::Mat img, noise(K.height_px, K.width_px, CV_16SC1), noisy;
    RenderSyntheticTarget(K, pose, scene, &img);
    rng.fill(noise, cv::RNG::NORMAL, 0, 8);
    img.convertTo(noisy, CV_16SC1);
    noisy += noise;
    noisy.convertTo(img, CV_8UC1);
    const TargetPointsPx p = ExtractTargetPoints(img);
    ASSERT_EQ(p.status, ExtractionStatus::kFound) << i;
    const double e = MaxError(p, MakeTruth(K, pose, scene.target, c.yaw).centroid);
    EXPECT_LT(e, kNoisyTolPx) << i;
    worst = std::max(worst, e);
  }
  std::printf("[ accuracy ] Gaussian noise sigma 8: max centroid error %.4f px\n", worst);
}

TEST(BlobExtractor, RandomNoiseImageIsNotFound) {
  for (int seed = 0; seed < 4; ++seed) {
    cv::Mat img(480, 640, CV_8UC1);
    cv::RNG rng(seed);
    rng.fill(img, cv::RNG::UNIFORM, 0, 256);
    if (seed >= 2) cv::GaussianBlur(img, img, cv::Size(0, 0), 1.5 * seed);  // blotchy noise
    EXPECT_EQ(ExtractTargetPoints(img).status, ExtractionStatus::kNotFound) << seed;
  }
}

// Colour input (BGR, BGRA) gives the points of the grey image.
TEST(BlobExtractor, ColourInput) {
  const CameraIntrinsics K = Camera(640, 480);
  SyntheticScene scene;
  cv::Mat img, bgr, bgra;
  RenderSyntheticTarget(K, Pose(2.0, 0.1, 0.0, 0.4), scene, &img);
  cv::cvtColor(img, bgr, cv::COLOR_GRAY2BGR);
  cv::cvtColor(img, bgra, cv::COLOR_GRAY2BGRA);
  const TargetPointsPx g = ExtractTargetPoints(img);
  ASSERT_EQ(g.status, ExtractionStatus::kFound);
  for (const cv::Mat* m : {&bgr, &bgra}) {
    const TargetPointsPx c = ExtractTargetPoints(*m);
    ASSERT_EQ(c.status, ExtractionStatus::kFound);
    EXPECT_LT(MaxError(c, g.point_px), 1e-12);
  }
}

// The tracker searches a window around the last board and gives the full search's points.
TEST(BlobTracker, MatchesFullSearch) {
  for (int n : {480, 700}) {
    const CameraIntrinsics K = Camera(n == 480 ? 640 : n, n);
    SyntheticScene scene;
    scene.extras.push_back({Vec2(0.3, 0.2), 0.07, scene.board_level, true});  // one completed
    BlobTracker tracker;
    int roi_frames = 0;
    for (int f = 0; f < 12; ++f) {
      if (f == 6) scene.extras.clear();
      const double t = 0.1 * f;
      const CameraPose pose = Pose(2.0 - 0.05 * f, 0.1 * std::sin(t), 0.1 * std::cos(t),
                                   0.3 + 0.05 * f, Vec2(0.02 * f, -0.01 * f));
      cv::Mat img;
      RenderSyntheticTarget(K, pose, scene, &img);
      const TargetPointsPx a = tracker.Update(img);
      const TargetPointsPx b = ExtractTargetPoints(img);
      ASSERT_TRUE(a.valid()) << f;
      ASSERT_EQ(a.status, b.status) << f;
      EXPECT_EQ(a.measured, b.measured);
      EXPECT_LT(MaxError(a, b.point_px), 1e-9) << f;
      roi_frames += tracker.last_used_roi();
    }
    EXPECT_EQ(roi_frames, 11);
    // Lost target: falls back to the full image and reports not found.
    cv::Mat empty(K.height_px, K.width_px, CV_8UC1, cv::Scalar(90));
    EXPECT_EQ(tracker.Update(empty).status, ExtractionStatus::kNotFound);
    EXPECT_FALSE(tracker.last_used_roi());
  }
}

// continuous_order keeps the labels through a yaw of ±90° (the default flips them by two).
TEST(BlobTracker, ContinuousOrderThroughNinetyDegrees) {
  const CameraIntrinsics K = Camera(640, 480);
  SyntheticScene scene;
  BlobTracker tracker({}, BlobTrackerParams{0.3, 16, true});
  for (double yaw = 1.2; yaw < 2.0; yaw += 0.1) {
    const CameraPose pose = Pose(2.0, 0, 0, yaw);
    cv::Mat img;
    RenderSyntheticTarget(K, pose, scene, &img);
    const TargetPointsPx p = tracker.Update(img);
    ASSERT_EQ(p.status, ExtractionStatus::kFound);
    // Labels stay those of yaw < 90°, i.e. of the N-frame layout.
    EXPECT_LT(MaxError(p, MakeTruth(K, pose, scene.target, 0.0).centroid), kMeasuredTolPx) << yaw;
  }
}

}  // namespace
}  // namespace ibvs::vision
