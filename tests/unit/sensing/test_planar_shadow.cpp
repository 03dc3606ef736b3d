// Planar projected shadows (sensing/planar_shadow.hpp) against closed-form shadows: a sphere
// under a point light above its centre casts a disc of radius H r / √(d² − r²) (the tangent
// cone from the light, d the light's height above the centre, H above the plane); a vertical
// cylinder under a vertical sun casts a disc of its radius; a box under a sun casts its
// footprint translated along the light. The sampled hulls must contain the exact shadow and
// exceed it by at most 1 %.
#include <gtest/gtest.h>

#include <cmath>

#include "sensing/planar_shadow.hpp"

namespace ibvs {
namespace {

/// Smallest and largest distance from c to the polygon's boundary lines and vertices (c
/// inside): the polygon contains the disc of the first radius and lies in that of the second.
std::pair<double, double> InAndCircumradius(const std::vector<Vec2>& poly, const Vec2& c) {
  double in = 1e300, out = 0;
  for (size_t i = 0; i < poly.size(); ++i) {
    const Vec2 a = poly[i], b = poly[(i + 1) % poly.size()];
    const Vec2 e = (b - a).normalized();
    const double cross = e.x() * (c - a).y() - e.y() * (c - a).x();  // > 0: c left of a→b
    EXPECT_GT(cross, 0) << "not counter-clockwise around the centre";
    in = std::min(in, cross);
    out = std::max(out, (a - c).norm());
  }
  return {in, out};
}

double Area(const std::vector<Vec3>& p) {
  double a = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    const Vec3& u = p[i];
    const Vec3& v = p[(i + 1) % p.size()];
    a += u.x() * v.y() - v.x() * u.y();
  }
  return 0.5 * a;
}

TEST(PlanarShadow, SphereUnderAPointLightCastsTheTangentConesDisc) {
  const double r = 0.1, zc = 1.0, H = 3.5;
  ShadowLight light;
  light.position_W = Vec3(0.4, -0.2, H);
  std::vector<Vec3> pts = HullPoints(ConvexShape::kSphere, Vec3(r, 0, 0));
  for (Vec3& p : pts) p += Vec3(0.4, -0.2, zc);
  const std::vector<Vec2> shadow = ShadowOnPlane(pts, light, 0.0);
  ASSERT_GE(shadow.size(), 8u);
  const double d = H - zc, exact = H * r / std::sqrt(d * d - r * r);
  const auto [in, out] = InAndCircumradius(shadow, Vec2(0.4, -0.2));
  EXPECT_GE(in, exact * (1 - 1e-9));
  EXPECT_LE(out, exact * 1.01);
}

TEST(PlanarShadow, CapsuleAndCylinderUnderAVerticalSunCastTheirCrossSection) {
  ShadowLight sun;
  sun.directional = true;
  sun.direction_W = Vec3(0, 0, -1);
  for (ConvexShape shape : {ConvexShape::kCylinder, ConvexShape::kCapsule}) {
    std::vector<Vec3> pts = HullPoints(shape, Vec3(0.05, 0.2, 0));  // axis vertical
    for (Vec3& p : pts) p += Vec3(1, 2, 0.5);
    const auto [in, out] = InAndCircumradius(ShadowOnPlane(pts, sun, 0.0), Vec2(1, 2));
    EXPECT_GE(in, 0.05 * (1 - 1e-9));
    EXPECT_LE(out, 0.05 * 1.01);
  }
  // Lying along x, a capsule casts a stadium: 2 (h + r) long, 2 r wide
  std::vector<Vec3> pts = HullPoints(ConvexShape::kCapsule, Vec3(0.05, 0.2, 0));
  for (Vec3& p : pts) p = Vec3(p.z(), p.y(), p.x() + 0.5);
  double xmax = 0, ymax = 0;
  for (const Vec2& q : ShadowOnPlane(pts, sun, 0.0)) {
    xmax = std::max(xmax, q.x()), ymax = std::max(ymax, q.y());
  }
  EXPECT_NEAR(xmax, 0.25, 0.25 * 0.01);
  EXPECT_NEAR(ymax, 0.05, 0.05 * 0.01);
}

TEST(PlanarShadow, BoxUnderASunCastsItsTranslatedOutline) {
  ShadowLight sun;
  sun.directional = true;
  sun.direction_W = Vec3(0.5, 0.25, -1);  // 0.5 m east, 0.25 m north per metre of descent
  std::vector<Vec3> pts = HullPoints(ConvexShape::kBox, Vec3(0.1, 0.2, 0.05));
  for (Vec3& p : pts) p += Vec3(0, 0, 1.0);
  const std::vector<Vec2> shadow = ShadowOnPlane(pts, sun, 0.0);
  // The top face (z 1.05) moves 0.525 / 0.2625, the bottom (0.95) 0.475 / 0.2375: the hull is
  // the bottom face's rectangle swept to the top face's (a hexagon)
  ASSERT_EQ(shadow.size(), 6u);
  double xmin = 1e9, xmax = -1e9, ymin = 1e9, ymax = -1e9;
  for (const Vec2& q : shadow) {
    xmin = std::min(xmin, q.x()), xmax = std::max(xmax, q.x());
    ymin = std::min(ymin, q.y()), ymax = std::max(ymax, q.y());
  }
  EXPECT_NEAR(xmin, 0.475 - 0.1, 1e-12);
  EXPECT_NEAR(xmax, 0.525 + 0.1, 1e-12);
  EXPECT_NEAR(ymin, 0.2375 - 0.2, 1e-12);
  EXPECT_NEAR(ymax, 0.2625 + 0.2, 1e-12);
}

TEST(PlanarShadow, NoShadowWhereTheLightCannotCastOne) {
  const std::vector<Vec3> box = HullPoints(ConvexShape::kBox, Vec3(0.1, 0.1, 0.1));
  auto at = [&](double z) {
    std::vector<Vec3> p = box;
    for (Vec3& q : p) q.z() += z;
    return p;
  };
  ShadowLight lamp;
  lamp.position_W = Vec3(0, 0, 2);
  EXPECT_FALSE(ShadowOnPlane(at(1.0), lamp, 0.0).empty());
  EXPECT_TRUE(ShadowOnPlane(at(1.95), lamp, 0.0).empty());  // reaches above the lamp
  EXPECT_TRUE(ShadowOnPlane(at(3.0), lamp, 0.0).empty());
  lamp.position_W.z() = -0.5;  // below the plane
  EXPECT_TRUE(ShadowOnPlane(at(1.0), lamp, 0.0).empty());
  ShadowLight up;
  up.directional = true;
  up.direction_W = Vec3(0, 0, 1);
  EXPECT_TRUE(ShadowOnPlane(at(1.0), up, 0.0).empty());
}

TEST(PlanarShadow, ClipKeepsThePositiveSide) {
  const std::vector<Vec3> square{{0, 0, 0}, {2, 0, 0}, {2, 2, 0}, {0, 2, 0}};
  EXPECT_NEAR(Area(ClipPolygon(square, Vec3(1, 0, 0), -1.0)), 2.0, 1e-12);  // x ≥ 1
  EXPECT_NEAR(Area(ClipPolygon(square, Vec3(1, 1, 0), -2.0)), 2.0, 1e-12);  // x + y ≥ 2
  EXPECT_NEAR(Area(ClipPolygon(square, Vec3(0, -1, 0), 0.5)), 1.0, 1e-12);  // y ≤ 0.5
  EXPECT_TRUE(ClipPolygon(square, Vec3(1, 0, 0), -3.0).empty());
  EXPECT_NEAR(Area(ClipPolygon(square, Vec3(1, 0, 0), 1.0)), 4.0, 1e-12);
}

}  // namespace
}  // namespace ibvs
