#include "vision/find_rectangle.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace ibvs::vision {

namespace {

double Cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

// Normal distance of p to the line through a and b (|p − a| when a == b).
double LineDistance(const cv::Point2f& p, const cv::Point2f& a, const cv::Point2f& b) {
  const double dx = b.x - a.x, dy = b.y - a.y;
  const double len = std::hypot(dx, dy);
  if (len <= 0.0) return std::hypot(p.x - a.x, p.y - a.y);
  return std::abs(dx * (p.y - a.y) - dy * (p.x - a.x)) / len;
}

}  // namespace

bool ReduceHullToQuad(const std::vector<cv::Point2f>& hull, std::array<cv::Point2d, 4>* quad) {
  const int n = static_cast<int>(hull.size());
  if (n < 4) return false;
  // Doubly linked ring of surviving vertices with their current distances.
  std::vector<int> prev(n), next(n);
  std::vector<double> dist(n);
  std::vector<char> alive(n, 1);
  for (int i = 0; i < n; ++i) {
    prev[i] = (i + n - 1) % n;
    next[i] = (i + 1) % n;
  }
  for (int i = 0; i < n; ++i) dist[i] = LineDistance(hull[i], hull[prev[i]], hull[next[i]]);
  // Remove the vertex of least normal distance until four remain (Alg. 3, lines 1–6).
  for (int remaining = n; remaining > 4; --remaining) {
    int best = -1;
    double best_d = std::numeric_limits<double>::infinity();
    for (int i = 0; i < n; ++i) {
      if (alive[i] && dist[i] < best_d) {
        best_d = dist[i];
        best = i;
      }
    }
    alive[best] = 0;
    const int p = prev[best], q = next[best];
    next[p] = q;
    prev[q] = p;
    // Only the two neighbours' distances change.
    dist[p] = LineDistance(hull[p], hull[prev[p]], hull[q]);
    dist[q] = LineDistance(hull[q], hull[p], hull[next[q]]);
  }
  // Collect the survivors in their cyclic order.
  int k = 0;
  for (int i = 0; i < n && k < 4; ++i) {
    if (alive[i]) (*quad)[k++] = cv::Point2d(hull[i].x, hull[i].y);
  }
  return k == 4;
}

bool SortCyclic(std::array<Vec2, 4>* pts) {
  auto& p = *pts;
  const Vec2 mean = 0.25 * (p[0] + p[1] + p[2] + p[3]);
  std::array<double, 4> ang{};
  for (int i = 0; i < 4; ++i) ang[i] = std::atan2(p[i].y() - mean.y(), p[i].x() - mean.x());
  std::array<int, 4> idx{0, 1, 2, 3};
  std::sort(idx.begin(), idx.end(), [&](int a, int b) { return ang[a] < ang[b]; });
  const std::array<Vec2, 4> in = p;
  for (int i = 0; i < 4; ++i) p[i] = in[idx[i]];
  // Strict convexity: every turn has the same (positive, in this orientation) sign.
  for (int i = 0; i < 4; ++i) {
    const Vec2 e0 = p[(i + 1) % 4] - p[i];
    const Vec2 e1 = p[(i + 2) % 4] - p[(i + 1) % 4];
    if (!(Cross(e0, e1) > 0.0)) return false;
  }
  return true;
}

bool LongEdgesFirst(const std::array<Vec2, 4>& q) {
  const double e02 = (q[1] - q[0]).norm() + (q[3] - q[2]).norm();
  const double e13 = (q[2] - q[1]).norm() + (q[0] - q[3]).norm();
  return e02 >= e13;
}

void LabelCyclicQuad(std::array<Vec2, 4>* pts, bool long_first, const Vec2& ref_dir_px,
                     std::array<int, 4>* perm) {
  // Layout edge 0→1 is long (along −x), so the start is q0 or q2 (long_first) or q1 or q3.
  int start = long_first ? 0 : 1;
  auto at = [&](int s, int i) { return (*pts)[(s + i) % 4]; };
  const Vec2 axis = 0.5 * (at(start, 0) + at(start, 3) - at(start, 1) - at(start, 2));
  const double d = axis.dot(ref_dir_px);
  // Resolve the 180° symmetry: the board +x axis points along ref_dir_px (ties: +row).
  if (d < 0.0 || (d == 0.0 && axis.y() < 0.0)) start += 2;
  const std::array<Vec2, 4> in = *pts;
  for (int i = 0; i < 4; ++i) {
    (*pts)[i] = in[(start + i) % 4];
    if (perm) (*perm)[i] = (start + i) % 4;
  }
}

}  // namespace ibvs::vision
