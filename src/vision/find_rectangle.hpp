// Geometry helpers of the blob extractor (thesis §4.3.2):
//   - Algorithm 3 "Find Rectangle": reduce the convex hull of the board contour to four corners
//     by repeatedly removing the hull point of least normal distance to the line through its two
//     neighbours;
//   - the point order of the four target points (see OrderTargetPoints).
// Pixel coordinates follow OpenCV: x = column (c1), y = row (c2), origin at the centre of the
// top-left pixel.
#pragma once

#include <array>
#include <opencv2/core.hpp>
#include <vector>

#include "common/frames.hpp"

namespace ibvs::vision {

/// Algorithm 3: reduce a convex polygon given in cyclic order (e.g. the output of
/// cv::convexHull) to four of its vertices. At each step the vertex P with the smallest normal
/// distance to the line through its predecessor and successor is removed, until four remain.
/// The four survivors keep the cyclic order of the input. Returns false when the input has
/// fewer than four points.
bool ReduceHullToQuad(const std::vector<cv::Point2f>& hull, std::array<cv::Point2d, 4>* quad);

/// Sort four points cyclically by the angle atan2(row − row_mean, col − col_mean), ascending.
/// In image coordinates (col right, row down) this is the same orientation as the board-frame
/// angle atan2(y_N, x_N), because the image of a plane seen from its front is orientation
/// preserving (columns ∝ c1, rows ∝ c2). Returns false when the four points are not the
/// vertices of a strictly convex quadrilateral.
bool SortCyclic(std::array<Vec2, 4>* pts);

/// The point order used for ibvs::TargetPointsPx (see blob_extractor.hpp):
///   index 0..3 = board discs at (+a, +b), (−a, +b), (−a, −b), (+a, −b) in board coordinates
///   (a = 0.25 m along the board's long axis, b = 0.2 m), i.e. the thesis list
///   (0.25, 0.2), (−0.25, 0.2), (−0.25, −0.2), (0.25, −0.2) when the board's x axis is n1.
/// The board is symmetric under a 180° rotation, so the image fixes the labels only up to that
/// rotation; it is resolved by requiring the board's +x axis (from the midpoint of points 1, 2
/// to the midpoint of points 0, 3) to make a positive dot product with `ref_dir_px`
/// (default +column = camera c1, i.e. "board north is image right" when the vehicle's yaw is
/// within ±90° of the board's). `long_first` tells which pair of opposite edges of the
/// cyclically sorted quad is the long (0.5 m) one: edges (q0,q1),(q2,q3) when true.
/// Input: cyclically sorted points (SortCyclic). Output: reordered in place.
void LabelCyclicQuad(std::array<Vec2, 4>* pts, bool long_first, const Vec2& ref_dir_px,
                     std::array<int, 4>* perm = nullptr);

/// Long-edge decision from the quad itself (sum of opposite edge lengths). Used when the board
/// corners cannot be used; reliable for tilts of the board w.r.t. the image plane up to ~0.5 rad.
bool LongEdgesFirst(const std::array<Vec2, 4>& sorted);

}  // namespace ibvs::vision
