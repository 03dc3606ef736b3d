// The extractor's rules against cut evidence (blob_extractor.hpp): one test per rule, each on a
// synthetic frame (tests/support/synthetic_target.hpp) whose board outline or disc is cut by a
// dark bar (an occluder's image), a white cover or the image border. Each test shows the frame
// is reported as lost or with the cut point not measured — never with a wrong point — and that
// switching the rule off (its tolerance made huge) is what lets the wrong point through; the
// clean counterparts are found at 240 × 240 and at other resolutions of the same field of view.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "common/frames.hpp"
#include "support/synthetic_target.hpp"
#include "vision/blob_extractor.hpp"

namespace ibvs::vision {
namespace {

using test::CameraPose;
using test::GroundBar;
using test::GroundDisc;
using test::ProjectedDiscCentroidPx;
using test::RenderSyntheticTarget;
using test::SyntheticScene;

constexpr double kWrongPx = 5.0;  // metrics.wrong_point_px's default

// Level camera h above the board's centre, yaw 0 (image columns along n1, rows along n2).
CameraPose Above(double h, Vec2 aim = Vec2::Zero()) {
  CameraPose p;
  p.p_NC_N = Vec3(aim.x(), aim.y(), -h);
  return p;
}

// Largest distance of a reported point from the nearest projected disc centroid (the order is
// not what these tests are about).
double WorstPointError(const CameraIntrinsics& K, const CameraPose& pose, const TargetGeometry& L,
                       const TargetPointsPx& p) {
  double worst = 0.0;
  for (const Vec2& q : p.point_px) {
    double best = 1e9;
    for (const Vec2& c : L.disc_centres_N) {
      best = std::min(best, (q - ProjectedDiscCentroidPx(K, pose, c, L.disc_radius_m)).norm());
    }
    worst = std::max(worst, best);
  }
  return worst;
}

struct Result {
  TargetPointsPx points;
  ExtractionDiagnostics diag;
  double error_px = 0.0;
};

Result Extract(const CameraIntrinsics& K, const CameraPose& pose, const SyntheticScene& scene,
               const BlobExtractorParams& params = {}) {
  cv::Mat img;
  RenderSyntheticTarget(K, pose, scene, &img);
  Result r;
  r.points = ExtractTargetPoints(img, params, &r.diag);
  r.error_px = WorstPointError(K, pose, scene.target, r.points);
  return r;
}

// Never a wrong point: lost, or every reported point near its disc.
void ExpectNotWrong(const Result& r, const char* what) {
  if (r.points.valid()) {
    EXPECT_LT(r.error_px, 1.0) << what << ": status " << static_cast<int>(r.points.status);
  }
}

// Rule "rigid board": a dark bar across the board's +n1 end moves the outline's edge 6 cm in;
// the four discs are whole and their blobs measured, two of them far from where the (cut)
// outline's corners put them. The outline is not used: the four blobs are reported, found.
TEST(CutEvidence, DiscsInconsistentWithTheOutlineAreNotCompletedFromIt) {
  const CameraIntrinsics K = ThesisFieldOfView(480, 480);
  SyntheticScene scene;
  scene.supersample = 2;
  scene.bars.push_back({Vec2(0.42, 0.0), Vec2(0.08, 0.5), 0.0, 15.0});  // n1 ∈ [0.34, 0.5]
  const CameraPose pose = Above(1.5);
  const Result r = Extract(K, pose, scene);
  ASSERT_EQ(r.points.status, ExtractionStatus::kFound) << r.diag.reject_reason;
  EXPECT_FALSE(r.diag.corners_valid);
  EXPECT_LT(r.error_px, 0.3);
}

// Rule "completion geometry": a bar over the board's +n2 edge, 5 mm from the two discs there,
// moves that edge 4 cm in. Their holes' windows touch the bar (not refined: not measured); the
// two whole discs lie ≈ 7 mm (1.5 px at 1.5 m) from where the cut outline puts them, and
// completing the other two from it would put them ≈ 3.5 cm (> kWrongPx) off. Reported as lost.
TEST(CutEvidence, NoCompletionFromAnOutlineTheMeasuredDiscsContradict) {
  const CameraIntrinsics K = ThesisFieldOfView(480, 480);
  SyntheticScene scene;
  scene.supersample = 2;
  scene.bars.push_back({Vec2(0.0, 0.33), Vec2(0.6, 0.07), 0.0, 15.0});  // n2 ∈ [0.26, 0.40]
  for (double h : {1.2, 1.5}) {
    const CameraPose pose = Above(h, Vec2(0.05, -0.03));
    const Result r = Extract(K, pose, scene);
    EXPECT_FALSE(r.points.valid()) << h << " m: " << r.error_px << " px";
    ExpectNotWrong(r, "completion geometry");
    BlobExtractorParams off;
    off.completion_tol_frac = 1e9;
    const Result wrong = Extract(K, pose, scene, off);
    ASSERT_EQ(wrong.points.status, ExtractionStatus::kCompleted) << wrong.diag.reject_reason;
    EXPECT_GT(wrong.error_px, kWrongPx) << h << " m";
  }
}

// The same rule keeps the completions it should: a disc under a white cover (its hole missing
// from intact white board) is completed at 240 × 240, 480 × 480 and 1400 × 1400 alike.
TEST(CutEvidence, CompletionUnderAWhiteCoverAtEveryResolution) {
  for (int n : {240, 480, 1400}) {
    const CameraIntrinsics K = ThesisFieldOfView(n, n);
    SyntheticScene scene;
    scene.supersample = n > 1000 ? 1 : 2;
    scene.extras.push_back({scene.target.disc_centres_N[2], 0.07, scene.board_level, true});
    for (double h : {1.2, 2.0, 3.0}) {
      const CameraPose pose = Above(h, Vec2(0.1, 0.05));
      const Result r = Extract(K, pose, scene);
      ASSERT_EQ(r.points.status, ExtractionStatus::kCompleted)
          << n << " px, " << h << " m: " << r.diag.reject_reason;
      EXPECT_LT(r.error_px, 0.5 * n / 480.0 + 0.3) << n << " px, " << h << " m";
    }
  }
}

// Rule "straight outline": something bright along the board's +n2 edge (a white strip on the
// ground, 2 cm ≈ 4 px wide along 20 cm of the edge: a third of its edge points) bends that side.
// Its line is not a board edge: the corners are not used, and the four whole discs are reported
// (found); with a disc under a white cover as well nothing is completed from such an outline
// (lost). (A bar across a corner cuts it by more than the corner refinement's reach, which rejects
// the corners before this rule: the rule is for the bends between quantisation and that reach.)
TEST(CutEvidence, ABentOutlineSideMakesTheCornersUnusable) {
  const CameraIntrinsics K = ThesisFieldOfView(480, 480);
  SyntheticScene scene;
  scene.supersample = 2;
  scene.bars.push_back({Vec2(0.0, 0.31), Vec2(0.1, 0.01), 0.0, scene.board_level});
  const CameraPose pose = Above(1.6);
  const Result r = Extract(K, pose, scene);
  ASSERT_EQ(r.points.status, ExtractionStatus::kFound) << r.diag.reject_reason;
  EXPECT_FALSE(r.diag.corners_valid);
  EXPECT_LT(r.error_px, 0.3);
  EXPECT_GT(r.diag.max_edge_deviation_px, 3.0);
  BlobExtractorParams off;
  off.edge_straightness_tol_frac = 1e9;
  EXPECT_TRUE(Extract(K, pose, scene, off).diag.corners_valid);
  scene.extras.push_back({scene.target.disc_centres_N[2], 0.07, scene.board_level, true});
  const Result lost = Extract(K, pose, scene);
  EXPECT_FALSE(lost.points.valid()) << lost.error_px;
  EXPECT_EQ(Extract(K, pose, scene, off).points.status, ExtractionStatus::kCompleted);
}

// Rule "disc area": white covers over a band above and below a disc's centre leave a blob with
// the disc's centroid but ≈ 50 % of its area. It is a cut disc, not a measurement: completed.
TEST(CutEvidence, ABlobWithoutItsDiscsAreaIsNotMeasured) {
  const CameraIntrinsics K = ThesisFieldOfView(480, 480);
  SyntheticScene scene;
  scene.supersample = 2;
  const Vec2 c = scene.target.disc_centres_N[0];
  for (double dy : {-0.035, 0.035}) {
    scene.bars.push_back({c + Vec2(0.0, dy), Vec2(0.07, 0.015), 0.0, scene.board_level});
  }
  const CameraPose pose = Above(1.5);
  const Result r = Extract(K, pose, scene);
  ASSERT_EQ(r.points.status, ExtractionStatus::kCompleted) << r.diag.reject_reason;
  int measured = 0;
  for (bool m : r.points.measured) measured += m;
  EXPECT_EQ(measured, 3);
  EXPECT_LT(r.error_px, 0.3);
  BlobExtractorParams off;
  off.disc_area_tol_frac = 1e9;
  EXPECT_EQ(Extract(K, pose, scene, off).points.status, ExtractionStatus::kFound);
}

// Rule "outline inside the board" (four blobs, no usable corners): the board cut by the image
// border, one disc under a white cover and a dark disc-sized mark on the board elsewhere. The
// four blobs (three discs and the mark) predict another board, which the visible one
// overhangs: lost. Without the rule the mark is reported as a disc, ≈ 15 cm off.
TEST(CutEvidence, FourBlobsWhoseBoardTheVisibleOneOverhangsAreNotReported) {
  const CameraIntrinsics K = ThesisFieldOfView(480, 480);
  SyntheticScene scene;
  scene.supersample = 2;
  scene.extras.push_back({scene.target.disc_centres_N[2], 0.07, scene.board_level, true});
  scene.extras.push_back({Vec2(-0.25, -0.05), scene.target.disc_radius_m, scene.disc_level, true});
  const double h = 1.5, x_in = (220.0 / K.fx_px()) * h - 0.3;  // +n1 discs 20 px from the border
  const CameraPose pose = Above(h, Vec2(-x_in, 0.0));
  const Result r = Extract(K, pose, scene);
  EXPECT_FALSE(r.points.valid()) << r.error_px << " px";
  ExpectNotWrong(r, "outline inside the board");
  BlobExtractorParams off;
  off.outline_tol_frac = 1e9;
  off.disc_area_tol_frac = 1e9;
  const Result wrong = Extract(K, pose, scene, off);
  ASSERT_EQ(wrong.points.status, ExtractionStatus::kFound) << wrong.diag.reject_reason;
  EXPECT_GT(wrong.error_px, kWrongPx);
  // The clean board cut by the border is still found from its four discs.
  SyntheticScene clean;
  clean.supersample = 2;
  const Result ok = Extract(K, pose, clean);
  ASSERT_EQ(ok.points.status, ExtractionStatus::kFound) << ok.diag.reject_reason;
  EXPECT_LT(ok.error_px, 0.3);
}

// Rule "missing hole": a disc under a white cover and a dark notch (a bar entering the board
// from its +n2 edge) reaching within 3 cm of where the disc is: the disc's image is not wholly
// on visible board, so its absence is not evidence of a cover: lost. With a clearance of 0 (the
// centre inside the outline suffices) it is completed.
TEST(CutEvidence, AMissingDiscReachingTheOutlineIsNotCompleted) {
  const CameraIntrinsics K = ThesisFieldOfView(480, 480);
  SyntheticScene scene;
  scene.supersample = 2;
  const Vec2 c = scene.target.disc_centres_N[0];  // (0.25, 0.2)
  scene.extras.push_back({c, 0.07, scene.board_level, true});
  scene.bars.push_back({Vec2(c.x(), 0.33), Vec2(0.05, 0.1), 0.0, 15.0});  // n2 ∈ [0.23, 0.43]
  const CameraPose pose = Above(1.5);
  const Result r = Extract(K, pose, scene);
  EXPECT_FALSE(r.points.valid()) << r.diag.reject_reason;
  BlobExtractorParams off;
  off.missing_disc_clearance = 0.0;
  const Result completed = Extract(K, pose, scene, off);
  EXPECT_EQ(completed.points.status, ExtractionStatus::kCompleted) << completed.diag.reject_reason;
}

// The clean board at 240 × 240 (discs ≈ 3–6 px in radius): found at every height and tilt the
// rules' pixel terms are there for.
TEST(CutEvidence, CleanBoardsAreFoundAt240) {
  const CameraIntrinsics K = ThesisFieldOfView(240, 240);
  SyntheticScene scene;
  for (double h : {1.0, 2.0, 3.0}) {
    for (double tilt : {0.0, 0.2}) {
      CameraPose pose = Above(h, Vec2(0.1, -0.05));
      pose.R_NC = RotationFromEuler({tilt, -0.5 * tilt, 0.3});
      const Vec3 d = pose.R_NC.col(2);
      pose.p_NC_N = Vec3(0.1, -0.05, 0.0) - (h / d.z()) * d;
      const Result r = Extract(K, pose, scene);
      ASSERT_EQ(r.points.status, ExtractionStatus::kFound)
          << h << " m, tilt " << tilt << ": " << r.diag.reject_reason;
      EXPECT_LT(r.error_px, 0.3) << h << " m, tilt " << tilt;
    }
  }
}

}  // namespace
}  // namespace ibvs::vision
