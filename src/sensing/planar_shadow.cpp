#include "sensing/planar_shadow.hpp"

#include <algorithm>
#include <cmath>

namespace ibvs {
namespace {

constexpr double kPi = 3.14159265358979323846;

/// An ellipsoid's rings of latitude about `centre` (every ring, or only the upper (z_sign 1) or
/// lower (−1) cap's), scaled out so that their hull contains it: 32-gons circumscribing the
/// rings, 17 latitudes scaled by 1 / cos of half their step (the meridian polygon then
/// circumscribes the meridian). The hull exceeds the ellipsoid by at most 1 %.
void AppendEllipsoid(std::vector<Vec3>* pts, const Vec3& centre, const Vec3& radii, int z_sign) {
  constexpr int kLatitudes = 17, kLongitudes = 32;
  const double g_lon = 1.0 / std::cos(kPi / kLongitudes);
  const double g_lat = 1.0 / std::cos(0.5 * kPi / (kLatitudes - 1));
  for (int i = 0; i < kLatitudes; ++i) {
    const double phi = -0.5 * kPi + kPi * i / (kLatitudes - 1);
    if (z_sign * std::sin(phi) < -1e-12) continue;
    const double rho = g_lat * g_lon * std::cos(phi), z = g_lat * std::sin(phi);
    for (int k = 0; k < kLongitudes; ++k) {
      const double th = 2.0 * kPi * k / kLongitudes;
      pts->push_back(centre + radii.cwiseProduct(Vec3(rho * std::cos(th), rho * std::sin(th), z)));
    }
  }
}

double Cross(const Vec2& o, const Vec2& a, const Vec2& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

/// Andrew's monotone chain: the convex hull, counter-clockwise, without collinear points.
std::vector<Vec2> ConvexHull(std::vector<Vec2> p) {
  std::sort(p.begin(), p.end(), [](const Vec2& a, const Vec2& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  if (p.size() < 3) return {};
  std::vector<Vec2> h(2 * p.size());
  size_t k = 0;
  for (size_t i = 0; i < p.size(); ++i) {  // lower hull
    while (k >= 2 && Cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (size_t i = p.size() - 1, t = k + 1; i-- > 0;) {  // upper hull
    while (k >= t && Cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  h.resize(k - 1);
  if (h.size() < 3) return {};
  return h;
}

}  // namespace

std::vector<Vec3> HullPoints(ConvexShape shape, const Vec3& size) {
  std::vector<Vec3> pts;
  switch (shape) {
    case ConvexShape::kBox:
      for (int k = 0; k < 8; ++k) {
        pts.emplace_back((k & 1 ? 1 : -1) * size.x(), (k & 2 ? 1 : -1) * size.y(),
                         (k & 4 ? 1 : -1) * size.z());
      }
      break;
    case ConvexShape::kSphere:
      AppendEllipsoid(&pts, Vec3::Zero(), Vec3::Constant(size.x()), 0);
      break;
    case ConvexShape::kEllipsoid:
      AppendEllipsoid(&pts, Vec3::Zero(), size, 0);
      break;
    case ConvexShape::kCylinder: {
      constexpr int kSides = 48;
      const double r = size.x() / std::cos(kPi / kSides);
      for (int k = 0; k < kSides; ++k) {
        const double th = 2.0 * kPi * k / kSides;
        for (double z : {-size.y(), size.y()})
          pts.emplace_back(r * std::cos(th), r * std::sin(th), z);
      }
      break;
    }
    case ConvexShape::kCapsule:
      AppendEllipsoid(&pts, Vec3(0, 0, size.y()), Vec3::Constant(size.x()), 1);
      AppendEllipsoid(&pts, Vec3(0, 0, -size.y()), Vec3::Constant(size.x()), -1);
      break;
  }
  return pts;
}

std::vector<Vec2> ShadowOnPlane(const std::vector<Vec3>& points_W, const ShadowLight& light,
                                double z0_m) {
  std::vector<Vec2> q;
  q.reserve(points_W.size());
  if (light.directional) {
    const Vec3& d = light.direction_W;
    if (!(d.z() < -1e-9)) return {};
    for (const Vec3& p : points_W) {
      const double s = (z0_m - p.z()) / d.z();
      q.emplace_back(p.x() + s * d.x(), p.y() + s * d.y());
    }
  } else {
    const Vec3& L = light.position_W;
    if (!(L.z() > z0_m)) return {};
    for (const Vec3& p : points_W) {
      if (!(p.z() < L.z() - 1e-9)) return {};  // at or above the light: no shadow on the plane
      const double s = (z0_m - L.z()) / (p.z() - L.z());
      q.emplace_back(L.x() + s * (p.x() - L.x()), L.y() + s * (p.y() - L.y()));
    }
  }
  return ConvexHull(std::move(q));
}

std::vector<Vec3> ClipPolygon(const std::vector<Vec3>& poly, const Vec3& n, double d) {
  std::vector<Vec3> out;
  for (size_t i = 0; i < poly.size(); ++i) {
    const Vec3& a = poly[i];
    const Vec3& b = poly[(i + 1) % poly.size()];
    const double da = n.dot(a) + d, db = n.dot(b) + d;
    if (da >= 0) out.push_back(a);
    if ((da >= 0) != (db >= 0)) out.push_back(a + (da / (da - db)) * (b - a));
  }
  return out;
}

}  // namespace ibvs
