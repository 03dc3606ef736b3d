// Algorithm 3 (thesis §4.3.2, Find Rectangle) and the point-order helpers.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <random>

#include "vision/find_rectangle.hpp"

namespace ibvs::vision {
namespace {

// A noisy, densely sampled rectangle outline (rotated, ±0.4 px noise): its hull reduces to the
// four true corners within 1 px.
TEST(FindRectangle, NoisyRectangleHullGivesItsCorners) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> noise(-0.4, 0.4);
  for (int trial = 0; trial < 20; ++trial) {
    const double ang = 0.3 * trial, hl = 60 + 5 * trial, hw = 40 + 2 * trial;
    const Vec2 c(300, 200);
    const Vec2 ax(std::cos(ang), std::sin(ang)), ay(-std::sin(ang), std::cos(ang));
    std::array<Vec2, 4> truth{c + hl * ax + hw * ay, c - hl * ax + hw * ay, c - hl * ax - hw * ay,
                              c + hl * ax - hw * ay};
    std::vector<cv::Point2f> pts;
    for (int e = 0; e < 4; ++e) {
      const Vec2 a = truth[e], b = truth[(e + 1) % 4];
      for (int k = 0; k < 100; ++k) {
        const Vec2 p = a + (b - a) * (k / 100.0) + Vec2(noise(rng), noise(rng));
        pts.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
      }
    }
    std::vector<cv::Point2f> hull;
    cv::convexHull(pts, hull);
    ASSERT_GE(hull.size(), 4u);
    std::array<cv::Point2d, 4> quad;
    ASSERT_TRUE(ReduceHullToQuad(hull, &quad));
    for (const Vec2& t : truth) {
      double best = 1e9;
      for (const cv::Point2d& q : quad) best = std::min(best, (Vec2(q.x, q.y) - t).norm());
      EXPECT_LT(best, 1.0) << "trial " << trial;
    }
  }
}

// Alg. 3 keeps the input's cyclic order and needs at least four points.
TEST(FindRectangle, KeepsOrderAndRejectsTriangles) {
  const std::vector<cv::Point2f> hull{{0, 0}, {5, -0.2f}, {10, 0}, {10, 10}, {5, 10.1f}, {0, 10}};
  std::array<cv::Point2d, 4> q;
  ASSERT_TRUE(ReduceHullToQuad(hull, &q));
  EXPECT_EQ(q[0], cv::Point2d(0, 0));
  EXPECT_EQ(q[1], cv::Point2d(10, 0));
  EXPECT_EQ(q[2], cv::Point2d(10, 10));
  EXPECT_EQ(q[3], cv::Point2d(0, 10));
  EXPECT_FALSE(ReduceHullToQuad({{0, 0}, {1, 0}, {0, 1}}, &q));
}

// The documented order: (+x,+y), (−x,+y), (−x,−y), (+x,−y) with board +x towards +column.
TEST(FindRectangle, LabelsFollowTheLayoutAndResolveTheHalfTurn) {
  const std::array<Vec2, 4> expected{Vec2(125, 100), Vec2(-125, 100), Vec2(-125, -100),
                                     Vec2(125, -100)};
  for (double yaw : {0.0, 0.4, -0.8, 1.3, -1.3, 2.0, 3.0}) {
    const Eigen::Rotation2Dd R(yaw);
    std::array<Vec2, 4> pts;
    for (int i = 0; i < 4; ++i) pts[(i * 3 + 1) % 4] = R * expected[i];  // shuffled
    ASSERT_TRUE(SortCyclic(&pts));
    LabelCyclicQuad(&pts, LongEdgesFirst(pts), Vec2(1, 0));
    const int shift = std::cos(yaw) > 0 ? 0 : 2;
    for (int i = 0; i < 4; ++i) {
      EXPECT_LT((pts[i] - R * expected[(i + shift) % 4]).norm(), 1e-9) << "yaw " << yaw;
    }
  }
  std::array<Vec2, 4> bad{Vec2(0, 0), Vec2(10, 0), Vec2(5, 1), Vec2(10, 10)};  // not convex
  EXPECT_FALSE(SortCyclic(&bad));
}

}  // namespace
}  // namespace ibvs::vision
