// Planar projected shadows: the shadow that a convex body casts on a horizontal plane.
//
// The scene presets' shadows fall on one plane (the floor, the board and its discs all lie within
// 2 mm of z_W = 0), so the shadow of a body between a light and that plane is exactly the
// projection of the body onto the plane along the light's rays (Blinn, "Me and my (fake)
// shadow", 1988): a point light at L maps p to q = L + (p − L) (z0 − L_z) / (p_z − L_z), a
// directional light travelling along d (d_z < 0) maps it to q = p + d (z0 − p_z) / d_z. Both maps
// take segments to segments, so the shadow of a convex body is the convex hull of the
// projections of any point set whose hull is the body (a box's corners; a circumscribed polygon
// of a round body's rims). The renderer (renderer.cpp) re-renders the pixels that see that
// polygon on the plane with the light off; this library knows nothing of MuJoCo or OpenGL.
#pragma once

#include <vector>

#include "common/frames.hpp"

namespace ibvs {

/// A light that casts shadows, in the world frame W (z up).
struct ShadowLight {
  bool directional = false;
  Vec3 position_W = Vec3::Zero();     ///< point (spot) light position, m
  Vec3 direction_W = -Vec3::UnitZ();  ///< directional light: the direction it travels (d_z < 0)
};

/// Convex primitives, in their own frame (MuJoCo's conventions: z is the axis of revolution).
enum class ConvexShape { kBox, kSphere, kEllipsoid, kCylinder, kCapsule };

/// Points of the shape's frame whose convex hull contains the shape, exceeding it by at most 1 %
/// of its radius: a box's 8 corners; a cylinder's two rims as circumscribed 48-gons; a sphere,
/// ellipsoid or capsule cap as circumscribing rings of latitude.
/// `size` is MuJoCo's geom_size: box half-sizes; sphere radius; ellipsoid radii; cylinder and
/// capsule (radius, half-length of the axis).
std::vector<Vec3> HullPoints(ConvexShape shape, const Vec3& size);

/// The shadow on the plane z_W = z0 of the convex hull of `points_W`: the hull of their
/// projections along the light's rays, counter-clockwise seen from above, as (x, y) in W. Empty
/// when the light cannot cast it onto the plane: a point light at or below z0, or a point at or
/// above a point light's height; a directional light that does not travel downwards.
std::vector<Vec2> ShadowOnPlane(const std::vector<Vec3>& points_W, const ShadowLight& light,
                                double z0_m);

/// Sutherland–Hodgman: the part of the convex polygon `poly` where n · p + d ≥ 0.
std::vector<Vec3> ClipPolygon(const std::vector<Vec3>& poly, const Vec3& n, double d);

}  // namespace ibvs
