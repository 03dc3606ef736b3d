#include "vision/blob_extractor.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>

#include "vision/find_rectangle.hpp"

namespace ibvs::vision {

namespace {

constexpr double kPi = 3.14159265358979323846;

// Value below which `frac` of the histogram's n samples lie.
int HistPercentile(const std::array<int, 256>& h, int lo, int hi, double frac) {
  int n = 0;
  for (int v = lo; v <= hi; ++v) n += h[v];
  const double target = frac * n;
  int acc = 0;
  for (int v = lo; v <= hi; ++v) {
    acc += h[v];
    if (acc > target) return v;
  }
  return hi;
}

// Bilinear grey value at (x, y); false outside `valid` (minus one pixel).
bool Bilinear(const cv::Mat& g, const cv::Rect& valid, double x, double y, double* v) {
  const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
  if (x0 < valid.x || y0 < valid.y || x0 + 1 >= valid.x + valid.width ||
      y0 + 1 >= valid.y + valid.height) {
    return false;
  }
  const double fx = x - x0, fy = y - y0;
  const uchar* r0 = g.ptr<uchar>(y0) + x0;
  const uchar* r1 = g.ptr<uchar>(y0 + 1) + x0;
  *v = (1 - fy) * ((1 - fx) * r0[0] + fx * r0[1]) + fy * ((1 - fx) * r1[0] + fx * r1[1]);
  return true;
}

// Sub-pixel centroid of a dark blob on a bright surround in a disc-shaped window of radius
// `radius` around c0: weights w = clamp((hi − I) / (hi − lo), 0, 1) are the blob's coverage of
// each pixel for a linear (anti-aliased) edge; hi / lo are the medians of the bright / dark
// halves of the window's histogram. Fails when the window's rim is not bright (the blob is cut
// or touches something dark) or the contrast is too low.
bool RefineBlob(const cv::Mat& g, const cv::Rect& valid, const Vec2& c0, double radius,
                int min_contrast, Vec2* c, double* mass) {
  const int cx = static_cast<int>(std::lround(c0.x())), cy = static_cast<int>(std::lround(c0.y()));
  const int R = static_cast<int>(std::floor(radius));
  if (R < 2 || cx - R < valid.x || cy - R < valid.y || cx + R >= valid.x + valid.width ||
      cy + R >= valid.y + valid.height) {
    return false;
  }
  // Row extents of the disc window.
  std::array<int, 1024> ext{};
  if (R >= static_cast<int>(ext.size())) return false;
  for (int dy = 0; dy <= R; ++dy) {
    ext[dy] = static_cast<int>(std::floor(std::sqrt(radius * radius - double(dy) * dy)));
  }
  // Histogram of the window.
  std::array<int, 256> h{};
  for (int dy = -R; dy <= R; ++dy) {
    const uchar* row = g.ptr<uchar>(cy + dy);
    const int e = ext[std::abs(dy)];
    for (int x = cx - e; x <= cx + e; ++x) ++h[row[x]];
  }
  const int p_lo = HistPercentile(h, 0, 255, 0.02), p_hi = HistPercentile(h, 0, 255, 0.98);
  if (p_hi - p_lo < min_contrast) return false;
  const int mid = (p_lo + p_hi) / 2;
  const double lo = HistPercentile(h, 0, mid, 0.5), hi = HistPercentile(h, mid + 1, 255, 0.5);
  if (hi - lo < min_contrast) return false;
  // The rim of the window must lie on the bright board.
  int dark_rim = 0, rim = 0;
  for (int dy = -R; dy <= R; ++dy) {
    const uchar* row = g.ptr<uchar>(cy + dy);
    const int e = ext[std::abs(dy)];
    dark_rim += (row[cx - e] <= mid) + (row[cx + e] <= mid);
    rim += 2;
  }
  if (dark_rim * 50 > rim) return false;
  // Coverage-weighted centroid.
  std::array<float, 256> w{};
  for (int v = 0; v < 256; ++v) {
    w[v] = static_cast<float>(std::clamp((hi - v) / (hi - lo), 0.0, 1.0));
  }
  double s = 0.0, sx = 0.0, sy = 0.0;
  for (int dy = -R; dy <= R; ++dy) {
    const uchar* row = g.ptr<uchar>(cy + dy);
    const int e = ext[std::abs(dy)];
    double rs = 0.0, rsx = 0.0;
    for (int dx = -e; dx <= e; ++dx) {
      const double wi = w[row[cx + dx]];
      rs += wi;
      rsx += wi * dx;
    }
    s += rs;
    sx += rsx;
    sy += rs * dy;
  }
  if (s <= 0.0) return false;
  *c = Vec2(cx + sx / s, cy + sy / s);
  *mass = s;
  return true;
}

// Intersection of the lines (p + t d) and (q + u e); false when (nearly) parallel.
bool Intersect(const Vec2& p, const Vec2& d, const Vec2& q, const Vec2& e, Vec2* x) {
  const double den = d.x() * e.y() - d.y() * e.x();
  if (std::abs(den) < 1e-9) return false;
  const Vec2 w = q - p;
  const double t = (w.x() * e.y() - w.y() * e.x()) / den;
  *x = p + t * d;
  return true;
}

Vec2 ApplyH(const cv::Matx33d& H, const Vec2& p) {
  const double x = H(0, 0) * p.x() + H(0, 1) * p.y() + H(0, 2);
  const double y = H(1, 0) * p.x() + H(1, 1) * p.y() + H(1, 2);
  const double z = H(2, 0) * p.x() + H(2, 1) * p.y() + H(2, 2);
  return Vec2(x / z, y / z);
}

// Centre of the image of the board disc (centre c, radius r) under the homography H: the disc's
// conic C maps to H^-T C H^-1, whose centre is −A⁻¹ d for the conic [[A, d], [dᵀ, f]]. Under
// perspective this ellipse centre (= the blob's area centroid) is not H·c.
Vec2 EllipseCentre(const cv::Matx33d& H, const Vec2& c, double r) {
  const cv::Matx33d C(1, 0, -c.x(), 0, 1, -c.y(), -c.x(), -c.y(), c.squaredNorm() - r * r);
  const cv::Matx33d Hi = H.inv();
  const cv::Matx33d Ci = Hi.t() * C * Hi;
  const cv::Matx22d A(Ci(0, 0), Ci(0, 1), Ci(1, 0), Ci(1, 1));
  const cv::Vec2d x = -(A.inv() * cv::Vec2d(Ci(0, 2), Ci(1, 2)));
  return Vec2(x[0], x[1]);
}

// Area scale of the homography at board point p: |det J| = |det H| / w³, w = (H p)₃.
double AreaScale(const cv::Matx33d& H, const Vec2& p) {
  const double w = H(2, 0) * p.x() + H(2, 1) * p.y() + H(2, 2);
  return std::abs(cv::determinant(H) / (w * w * w));
}

// Median of the first n values (n ≥ 1; the mean of the middle two for even n).
double Median(std::array<double, BlobExtractorParams::kMaxChildren> v, int n) {
  for (int i = 1; i < n; ++i) {  // insertion sort of the first n
    for (int j = i; j > 0 && v[j] < v[j - 1]; --j) std::swap(v[j], v[j - 1]);
  }
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

TargetPointsPx NotFound() {
  TargetPointsPx t;
  t.status = ExtractionStatus::kNotFound;
  return t;
}

}  // namespace

BlobExtractor::BlobExtractor(const BlobExtractorParams& params) : params_(params) {
  if (params.max_children < 4 || params.max_children > BlobExtractorParams::kMaxChildren) {
    throw std::invalid_argument("BlobExtractorParams::max_children must be in [4, " +
                                std::to_string(BlobExtractorParams::kMaxChildren) + "]");
  }
}

Vec2 BlobExtractor::ToFull(const cv::Point2d& c) const {
  // Coarse pixel i covers full pixels [s i, s i + s − 1]; its centre is s i + (s − 1) / 2.
  return Vec2(scale_ * (coarse_origin_.x + c.x) + 0.5 * (scale_ - 1),
              scale_ * (coarse_origin_.y + c.y) + 0.5 * (scale_ - 1));
}

TargetPointsPx BlobExtractor::Extract(const cv::Mat& image) {
  return ExtractInRegion(image, cv::Rect(0, 0, image.cols, image.rows));
}

TargetPointsPx BlobExtractor::ExtractInRegion(const cv::Mat& image, const cv::Rect& region_px,
                                              const Vec2& ref_dir_px) {
  diag_ = ExtractionDiagnostics{};
  if (image.empty()) {
    TargetPointsPx t;
    t.status = ExtractionStatus::kNoImage;
    diag_.reject_reason = "empty image";
    return t;
  }
  if (image.depth() != CV_8U ||
      (image.channels() != 1 && image.channels() != 3 && image.channels() != 4)) {
    diag_.reject_reason = "unsupported image type";
    return NotFound();
  }
  const BlobExtractorParams& P = params_;
  image_size_ = image.size();
  image_area_ = static_cast<double>(image.cols) * image.rows;
  region_ = region_px & cv::Rect(0, 0, image.cols, image.rows);

  // Pyramid level: coarse image ≤ coarse_max_pixels, smallest child still ≥ coarse_min_child_px.
  level_ = 0;
  while (level_ < P.max_pyramid_level &&
         image_area_ / std::pow(4.0, level_) > P.coarse_max_pixels &&
         P.child_area_min_frac * image_area_ / std::pow(4.0, level_ + 1) >= P.coarse_min_child_px) {
    ++level_;
  }
  scale_ = 1 << level_;
  diag_.pyramid_level = level_;
  const int s = scale_;
  const int coarse_w = image.cols >> level_, coarse_h = image.rows >> level_;
  const int cx0 = region_.x >> level_, cy0 = region_.y >> level_;
  const int cx1 = std::min((region_.x + region_.width + s - 1) >> level_, coarse_w);
  const int cy1 = std::min((region_.y + region_.height + s - 1) >> level_, coarse_h);
  if (cx1 - cx0 < 8 || cy1 - cy0 < 8) {
    diag_.reject_reason = "search region too small";
    return NotFound();
  }
  coarse_origin_ = cv::Point(cx0, cy0);
  const cv::Rect full_region(cx0 * s, cy0 * s, (cx1 - cx0) * s, (cy1 - cy0) * s);
  diag_.search_region_px = full_region;

  // Grey image: the input itself, or the converted search region (plus the edge-profile margin).
  cv::Mat gray;
  cv::Rect valid(0, 0, image.cols, image.rows);
  if (image.channels() == 1) {
    gray = image;
  } else {
    const int m = 2 * s + 8;
    valid = cv::Rect(full_region.x - m, full_region.y - m, full_region.width + 2 * m,
                     full_region.height + 2 * m) &
            valid;
    gray_.create(image.size(), CV_8UC1);
    cv::Mat dst = gray_(valid);
    cv::cvtColor(image(valid), dst,
                 image.channels() == 3 ? cv::COLOR_BGR2GRAY : cv::COLOR_BGRA2GRAY);
    gray = gray_;
  }
  valid_ = valid;

  // Coarse levels by exact 2×2 averaging (identical for any region aligned to the 2^L grid).
  if (pyramid_.size() < static_cast<size_t>(level_ + 1)) pyramid_.resize(level_ + 1);
  pyramid_[0] = gray(full_region);
  for (int l = 1; l <= level_; ++l) {
    cv::resize(pyramid_[l - 1], pyramid_[l],
               cv::Size(pyramid_[l - 1].cols / 2, pyramid_[l - 1].rows / 2), 0, 0, cv::INTER_AREA);
  }
  const cv::Mat& coarse = pyramid_[level_];

  // Histogram of the coarse region (every second row and column), and how many horizontal
  // neighbours straddle each threshold: thresholds at which the image is mostly edges (noise,
  // fine texture) are skipped, since contour tracing there costs tens of ms and finds no board.
  std::array<int, 256> hist{};
  std::array<int, 257> straddle{};  // difference array over thresholds
  int pairs = 0;
  for (int y = 0; y < coarse.rows; y += 2) {
    const uchar* row = coarse.ptr<uchar>(y);
    for (int x = 0; x < coarse.cols; x += 2) ++hist[row[x]];
    for (int x = 1; x < coarse.cols; ++x) {
      const int a = row[x - 1], b = row[x];
      if (a == b) continue;  // +1 and −1 on the same bin (most pairs: uniform areas)
      ++straddle[std::min(a, b)];
      --straddle[std::max(a, b)];
    }
    pairs += coarse.cols - 1;
  }
  for (int v = 1; v < 257; ++v) straddle[v] += straddle[v - 1];  // #pairs with min ≤ T < max
  std::array<int, 257> above{};                                  // above[t] ≈ #pixels > t / 4
  for (int v = 255; v >= 0; --v) above[v] = above[v + 1] + (v < 255 ? hist[v + 1] : 0);

  const double a_img = image_area_ / (static_cast<double>(s) * s);  // image area in coarse px
  const double parent_min = P.parent_area_min_frac * a_img;
  const double parent_max = P.parent_area_max_frac * a_img;
  const double child_min = P.child_area_min_frac * a_img;
  const double child_max = P.child_area_max_frac * a_img;
  const bool open_l = cx0 > 0, open_t = cy0 > 0, open_r = cx1 < coarse_w, open_b = cy1 < coarse_h;

  // Algorithm 2: threshold, contours, best parent; ascending from threshold_start, then down.
  const int n_up = P.threshold_step > 0
                       ? std::max(0, (P.threshold_max - P.threshold_start) / P.threshold_step + 1)
                       : 1;
  const int n_down = P.threshold_step > 0
                         ? std::max(0, (P.threshold_start - P.threshold_min) / P.threshold_step)
                         : 0;
  bool ascending_done = false;
  for (int it = 0; it < n_up + n_down; ++it) {
    const bool up = it < n_up;
    if (up && ascending_done) continue;
    const int T = up ? P.threshold_start + it * P.threshold_step
                     : P.threshold_start - (it - n_up + 1) * P.threshold_step;
    const int white = 4 * above[std::clamp(T, 0, 255)];
    if (white < 0.5 * parent_min) {
      if (up) ascending_done = true;
      continue;
    }
    if (straddle[std::clamp(T, 0, 255)] > P.max_edge_fraction * pairs) continue;
    ++diag_.thresholds_tried;

    cv::threshold(coarse, binary_, T, 255, cv::THRESH_BINARY);
    cv::findContours(binary_, contours_, hierarchy_, cv::RETR_CCOMP, cv::CHAIN_APPROX_SIMPLE);

    // Search the hierarchy for the parent with the most (2..max_children) valid children.
    int best = -1, best_count = 0;
    double best_area = 0.0;
    for (int i = 0; i < static_cast<int>(contours_.size()); ++i) {
      if (hierarchy_[i][3] >= 0 || hierarchy_[i][2] < 0) continue;  // outer contours with holes
      const cv::Rect bb = cv::boundingRect(contours_[i]);
      if (bb.area() < parent_min) continue;
      if ((open_l && bb.x == 0) || (open_t && bb.y == 0) ||
          (open_r && bb.x + bb.width == coarse.cols) ||
          (open_b && bb.y + bb.height == coarse.rows)) {
        continue;  // cut by the search window: decide on a larger window
      }
      const double area = cv::contourArea(contours_[i]);
      if (area < parent_min || area > parent_max) continue;
      children_.clear();
      bool too_many = false;
      for (int c = hierarchy_[i][2]; c >= 0; c = hierarchy_[c][0]) {
        const double ca = cv::contourArea(contours_[c]);
        if (ca < child_min || ca > child_max) continue;
        cv::convexHull(contours_[c], hull_idx_pts_);
        const double hull_area = cv::contourArea(hull_idx_pts_);
        if (hull_area <= 0.0 || ca / hull_area < P.child_convexity_min) continue;
        if (static_cast<int>(children_.size()) == P.max_children) {
          too_many = true;
          break;
        }
        children_.push_back({c, ca});
      }
      const int count = static_cast<int>(children_.size());
      if (too_many || count < 2 || count < best_count ||
          (count == best_count && area <= best_area)) {
        continue;
      }
      cv::convexHull(contours_[i], hull_idx_pts_);
      const double hull_area = cv::contourArea(hull_idx_pts_);
      if (hull_area <= 0.0 || area / hull_area < P.parent_convexity_min) continue;
      best = i;
      best_count = count;
      best_area = area;
      best_children_ = children_;
    }
    if (best < 0) continue;

    // Algorithm 1 steps 3–7 on the accepted parent; on a failed check, keep thresholding.
    TargetPointsPx out;
    if (TryParent(gray, best, best_children_, ref_dir_px, &out)) {
      diag_.threshold = T;
      diag_.num_children = best_count;
      return out;
    }
  }
  if (!*diag_.reject_reason) diag_.reject_reason = "no valid parent contour";
  return NotFound();
}

bool BlobExtractor::TryParent(const cv::Mat& gray, int parent, const std::vector<Child>& kids,
                              const Vec2& ref_dir_px, TargetPointsPx* out) {
  const BlobExtractorParams& P = params_;
  const TargetGeometry& B = P.target;
  const std::vector<cv::Point>& pc = contours_[parent];
  const double parent_area = cv::contourArea(pc);
  const int s = scale_;

  // Child sizes: mutually consistent and consistent with the board layout.
  double a_min = std::numeric_limits<double>::infinity(), a_max = 0.0;
  for (const Child& k : kids) {
    a_min = std::min(a_min, k.area_coarse);
    a_max = std::max(a_max, k.area_coarse);
  }
  const double expected =
      kPi * B.disc_radius_m * B.disc_radius_m / (B.board_length_m * B.board_width_m);
  if (a_max > P.child_area_ratio_max * a_min ||
      a_max / parent_area > expected * P.child_parent_ratio_tol ||
      a_min / parent_area < expected / P.child_parent_ratio_tol) {
    diag_.reject_reason = "blob sizes inconsistent with the board";
    return false;
  }

  // Refine every blob at full resolution (a second pass when the first one moved the centre).
  std::array<Vec2, BlobExtractorParams::kMaxChildren> blob{};
  std::array<double, BlobExtractorParams::kMaxChildren> blob_area{};  // coverage area, px
  int m = 0;
  for (const Child& k : kids) {
    const cv::Moments mo = cv::moments(contours_[k.contour]);
    if (std::abs(mo.m00) < 1e-9) continue;
    Vec2 c0 = ToFull(cv::Point2d(mo.m10 / mo.m00, mo.m01 / mo.m00));
    // Window radius from the hole area (the hole contour runs ½ coarse px outside the disc).
    const double r_est = std::max(1.0, std::sqrt(k.area_coarse / kPi) - 0.5) * s;
    const double half = P.refine_window_scale * r_est + 1.5;
    Vec2 c;
    double mass = 0.0;
    if (!RefineBlob(gray, valid_, c0, half, P.min_contrast, &c, &mass)) continue;
    if ((c - c0).norm() > 1.0 + 0.1 * r_est &&
        !RefineBlob(gray, valid_, c, half, P.min_contrast, &c, &mass)) {
      continue;
    }
    const double coarse_area_full = k.area_coarse * s * s;
    if (mass < 0.25 * coarse_area_full || mass > 2.0 * coarse_area_full + 4.0 * s * s) continue;
    blob_area[m] = mass;
    blob[m++] = c;
  }
  diag_.num_measured = m;
  if (m < 2) {
    diag_.reject_reason = "fewer than two blobs refined";
    return false;
  }

  // Board bounding box (full resolution) for the tracker and diagnostics.
  const cv::Rect pb = cv::boundingRect(pc);
  diag_.board_bbox_px = cv::Rect((coarse_origin_.x + pb.x) * s, (coarse_origin_.y + pb.y) * s,
                                 pb.width * s, pb.height * s);

  // Algorithm 3 on the parent's hull; corners near the image border are not board corners.
  std::array<Vec2, 4> corner{};
  bool corners_ok = false;
  if (m != 4 || P.verify_with_board_corners) {
    cv::convexHull(pc, hull_idx_pts_);
    hull_.clear();
    for (const cv::Point& p : hull_idx_pts_)
      hull_.emplace_back(static_cast<float>(p.x), static_cast<float>(p.y));
    std::array<cv::Point2d, 4> quad;
    if (ReduceHullToQuad(hull_, &quad)) {
      corners_ok = true;
      const int cw = image_size_.width >> level_, ch = image_size_.height >> level_;
      for (int i = 0; i < 4; ++i) {
        const double gx = coarse_origin_.x + quad[i].x, gy = coarse_origin_.y + quad[i].y;
        if (gx < P.border_margin_px || gy < P.border_margin_px ||
            gx > cw - 1 - P.border_margin_px || gy > ch - 1 - P.border_margin_px) {
          corners_ok = false;
        }
        corner[i] = ToFull(quad[i]);
      }
      corners_ok = corners_ok && RefineCorners(gray, &corner);
    }
  }

  // Without usable corners only a complete, convex, rigid set of four blobs is reported.
  if (!corners_ok) {
    if (m != 4) {
      diag_.reject_reason = m < 4 ? "blobs missing and board corners unusable"
                                  : "more than four blobs and board corners unusable";
      return false;
    }
    return FourBlobs(blob, blob_area, parent, ref_dir_px, out);
  }

  // Homography board → image from the corners, for both long-edge hypotheses.
  const double hl = 0.5 * B.board_length_m, hw = 0.5 * B.board_width_m;
  const std::array<Vec2, 4> board_corner{Vec2(hl, hw), Vec2(-hl, hw), Vec2(-hl, -hw),
                                         Vec2(hl, -hw)};
  const double tol =
      std::max(P.reprojection_tol_min_px, P.reprojection_tol_frac * std::sqrt(parent_area) * s);
  // best_disc[a]: the disc measured blob a is assigned to (−1: none).
  std::array<int, BlobExtractorParams::kMaxChildren> best_disc{};
  int best_k = -1;
  double best_cost = std::numeric_limits<double>::infinity();
  cv::Matx33d best_H;
  for (int k = 0; k < 2; ++k) {
    cv::Point2f src[4], dst[4];
    for (int i = 0; i < 4; ++i) {
      const Vec2& b = board_corner[(i + k) % 4];
      src[i] = cv::Point2f(static_cast<float>(b.x()), static_cast<float>(b.y()));
      dst[i] = cv::Point2f(static_cast<float>(corner[i].x()), static_cast<float>(corner[i].y()));
    }
    const cv::Matx33d H = cv::getPerspectiveTransform(src, dst);
    std::array<Vec2, 4> pred;
    for (int j = 0; j < 4; ++j) pred[j] = EllipseCentre(H, B.disc_centres_N[j], B.disc_radius_m);
    const double cap = 9.0 * tol * tol;
    if (m <= 4) {
      // Robust assignment of the measured blobs to the four predicted discs (brute force).
      std::array<int, 4> perm{0, 1, 2, 3};
      do {
        double cost = 0.0;
        for (int a = 0; a < m; ++a) cost += std::min((blob[a] - pred[perm[a]]).squaredNorm(), cap);
        if (cost < best_cost) {
          best_cost = cost;
          for (int a = 0; a < m; ++a) best_disc[a] = perm[a];
          best_k = k;
          best_H = H;
        }
      } while (std::next_permutation(perm.begin(), perm.end()));
    } else {
      // More blobs than discs: each predicted disc takes its nearest blob (the discs lie a
      // disc spacing apart, far more than the tolerance); the other blobs are not the target's.
      std::array<int, BlobExtractorParams::kMaxChildren> disc;
      disc.fill(-1);
      double cost = 0.0;
      for (int j = 0; j < 4; ++j) {
        int nearest = 0;
        for (int a = 1; a < m; ++a) {
          if ((blob[a] - pred[j]).squaredNorm() < (blob[nearest] - pred[j]).squaredNorm()) {
            nearest = a;
          }
        }
        cost += std::min((blob[nearest] - pred[j]).squaredNorm(), cap);
        if (disc[nearest] < 0) disc[nearest] = j;  // a blob nearest to two discs keeps one
      }
      if (cost < best_cost) {
        best_cost = cost;
        best_disc = disc;
        best_k = k;
        best_H = H;
      }
    }
  }

  diag_.board_size_px =
      std::sqrt(B.board_length_m * B.board_width_m * AreaScale(best_H, Vec2::Zero()));
  diag_.max_disc_deviation_px = 0.0;

  // Rule "disc area": a blob whose area is not its disc's is cut (partly covered): it is not a
  // measurement of the disc centre and is completed instead.
  std::array<Vec2, BlobExtractorParams::kMaxChildren> assigned_centre{};
  std::array<int, BlobExtractorParams::kMaxChildren> assigned_disc{};
  std::array<double, BlobExtractorParams::kMaxChildren> assigned_area{};
  int n_assigned = 0;
  for (int a = 0; a < m; ++a) {
    if (best_disc[a] < 0) continue;
    assigned_centre[n_assigned] = blob[a];
    assigned_disc[n_assigned] = best_disc[a];
    assigned_area[n_assigned] = blob_area[a];
    ++n_assigned;
  }
  std::array<bool, BlobExtractorParams::kMaxChildren> full{};
  DiscAreasAgree(best_H, assigned_disc, assigned_area, n_assigned, &full);

  // Rule "rigid board": every whole disc must be where the corner homography puts it. One
  // that is not means the outline is not the board's (an occluder or the border cuts it) or the
  // blob is not a disc: with four whole blobs the outline is not used, otherwise nothing is
  // reported.
  std::array<bool, 4> measured{};
  std::array<Vec2, 4> pts{};
  int inliers = 0;
  bool rigid = true;
  for (int a = 0; a < n_assigned; ++a) {
    if (!full[a]) continue;
    const int j = assigned_disc[a];
    const double dev =
        (assigned_centre[a] - EllipseCentre(best_H, B.disc_centres_N[j], B.disc_radius_m)).norm();
    diag_.max_disc_deviation_px = std::max(diag_.max_disc_deviation_px, dev);
    if (dev <= 2.0 * tol) {
      measured[j] = true;
      pts[j] = assigned_centre[a];
      ++inliers;
    } else {
      rigid = false;
    }
  }
  if (!rigid) {
    if (m == 4) return FourBlobs(blob, blob_area, parent, ref_dir_px, out);
    diag_.reject_reason = "blobs inconsistent with the board outline";
    return false;
  }
  if (inliers < 2) {
    diag_.reject_reason = "fewer than two whole discs where the board corners put them";
    return false;
  }
  // Rule "completion geometry": completion extrapolates the corner homography from the discs
  // beside an edge the outline is cut at to those beyond, and an outline error grows about
  // five-fold on the way (the layout's discs lie 1/6 of the board from its edges, 4/6 apart).
  // With a disc to complete, every measured disc must be within completion_tol_frac ×
  // √(board image area) + completion_tol_px of where the corners put it.
  if (inliers < 4 && diag_.max_disc_deviation_px >
                         P.completion_tol_frac * diag_.board_size_px + P.completion_tol_px) {
    diag_.reject_reason = "discs not where the outline puts them: no completion";
    return false;
  }

  // Least-squares homography from corners + consistent blobs (their centroids moved by the
  // perspective bias of the corner homography onto the disc centres); residuals within tol.
  std::vector<cv::Point2d> src, dst;
  src.reserve(8);
  dst.reserve(8);
  for (int i = 0; i < 4; ++i) {
    const Vec2& b = board_corner[(i + best_k) % 4];
    src.emplace_back(b.x(), b.y());
    dst.emplace_back(corner[i].x(), corner[i].y());
  }
  for (int j = 0; j < 4; ++j) {
    if (!measured[j]) continue;
    const Vec2& c = B.disc_centres_N[j];
    const Vec2 bias = EllipseCentre(best_H, c, B.disc_radius_m) - ApplyH(best_H, c);
    src.emplace_back(c.x(), c.y());
    dst.emplace_back(pts[j].x() - bias.x(), pts[j].y() - bias.y());
  }
  const cv::Mat Hm = cv::findHomography(src, dst, 0);
  if (Hm.empty()) {
    diag_.reject_reason = "homography failed";
    return false;
  }
  const cv::Matx33d H(Hm);
  double max_res = 0.0;
  for (size_t i = 0; i < src.size(); ++i) {
    max_res =
        std::max(max_res, (ApplyH(H, Vec2(src[i].x, src[i].y)) - Vec2(dst[i].x, dst[i].y)).norm());
  }
  diag_.max_residual_px = max_res;
  if (max_res > tol) {
    diag_.reject_reason = "homography residual too large";
    return false;
  }

  // Complete the missing blobs. Rule "missing hole": a disc is only known to be where the
  // homography puts it when its whole image lies on the visible board (its hole is then missing
  // from white board: a cover, glare); one that reaches the board's outline is hidden by what
  // cuts the outline (an occluder, the image border), and that outline is not evidence.
  for (int j = 0; j < 4; ++j) {
    if (measured[j]) continue;
    pts[j] = EllipseCentre(H, B.disc_centres_N[j], B.disc_radius_m);
    const cv::Point2d cc((pts[j].x() - 0.5 * (s - 1)) / s - coarse_origin_.x,
                         (pts[j].y() - 0.5 * (s - 1)) / s - coarse_origin_.y);
    const double r_coarse = B.disc_radius_m * std::sqrt(AreaScale(H, B.disc_centres_N[j])) / s;
    if (pts[j].x() < 0 || pts[j].y() < 0 || pts[j].x() > image_size_.width - 1 ||
        pts[j].y() > image_size_.height - 1 ||
        cv::pointPolygonTest(pc, cc, true) < P.missing_disc_clearance * r_coarse + 1.0) {
      diag_.reject_reason = "completed disc not on the visible board";
      return false;
    }
  }

  // Point order: the hypothesis' labels are cyclic with a long first edge; fix the half-turn.
  std::array<int, 4> perm;
  LabelCyclicQuad(&pts, true, ref_dir_px, &perm);
  out->point_px = pts;
  for (int i = 0; i < 4; ++i) out->measured[i] = measured[perm[i]];
  out->status = inliers == 4 ? ExtractionStatus::kFound : ExtractionStatus::kCompleted;
  diag_.num_measured = inliers;
  diag_.board_axis_px = 0.5 * (pts[0] + pts[3] - pts[1] - pts[2]);
  diag_.corners_valid = true;
  for (int i = 0; i < 4; ++i) diag_.board_corners_px[i] = corner[(perm[i] + 4 - best_k) % 4];
  return true;
}

// Rule "disc area": the coverage area of blob a (disc assigned_disc[a]) against the area of that
// disc's image under H, π r² |det J_H|, as a ratio q_a. The ratios are compared with their median
// (a homography of the wrong scale moves them all alike): |q_a / median − 1| ≤ disc_area_tol_frac
// + disc_area_edge_px · perimeter / area (the pixel quantisation of an edge). full[a] = agrees.
void BlobExtractor::DiscAreasAgree(
    const cv::Matx33d& H, const std::array<int, BlobExtractorParams::kMaxChildren>& disc,
    const std::array<double, BlobExtractorParams::kMaxChildren>& area, int n,
    std::array<bool, BlobExtractorParams::kMaxChildren>* full) const {
  const TargetGeometry& B = params_.target;
  std::array<double, BlobExtractorParams::kMaxChildren> q{}, expected{};
  for (int a = 0; a < n; ++a) {
    expected[a] = kPi * B.disc_radius_m * B.disc_radius_m * AreaScale(H, B.disc_centres_N[disc[a]]);
    q[a] = area[a] / expected[a];
  }
  full->fill(false);
  if (n == 0) return;
  const double q_med = Median(q, n);
  for (int a = 0; a < n; ++a) {
    const double perimeter = 2.0 * std::sqrt(kPi * expected[a]);
    const double tol =
        params_.disc_area_tol_frac + params_.disc_area_edge_px * perimeter / expected[a];
    (*full)[a] = std::abs(q[a] / q_med - 1.0) <= tol;
  }
}

// Four blobs without the board outline (cut by the image border, or inconsistent with the discs):
// a convex quadrilateral whose homography H_b (disc layout → blobs) passes the rule "disc area"
// for all four and the rule "outline inside the board": every point of the visible board (the
// parent's hull) lies inside the board H_b predicts, grown by outline_tol_frac × √(board image
// area) + one coarse pixel (the contour's quantisation). The visible board is the board minus
// what covers or cuts it, never more; four blobs that are not the four discs predict another
// board, which the visible one overhangs.
bool BlobExtractor::FourBlobs(const std::array<Vec2, BlobExtractorParams::kMaxChildren>& blob,
                              const std::array<double, BlobExtractorParams::kMaxChildren>& area,
                              int parent, const Vec2& ref_dir_px, TargetPointsPx* out) {
  const BlobExtractorParams& P = params_;
  const TargetGeometry& B = P.target;
  std::array<Vec2, 4> quad{blob[0], blob[1], blob[2], blob[3]};
  if (!SortCyclic(&quad)) {
    diag_.reject_reason = "blobs do not form a convex quadrilateral";
    return false;
  }
  std::array<int, 4> perm;
  LabelCyclicQuad(&quad, LongEdgesFirst(quad), ref_dir_px, &perm);
  // H_b: disc k of the layout → labelled point k (the half-turn ambiguity is a symmetry).
  cv::Point2f src[4], dst[4];
  for (int k = 0; k < 4; ++k) {
    src[k] = cv::Point2f(static_cast<float>(B.disc_centres_N[k].x()),
                         static_cast<float>(B.disc_centres_N[k].y()));
    dst[k] = cv::Point2f(static_cast<float>(quad[k].x()), static_cast<float>(quad[k].y()));
  }
  const cv::Matx33d Hb = cv::getPerspectiveTransform(src, dst);
  // Areas: blob k of the labelled quad is input blob a with quad[k] == blob[a].
  std::array<int, BlobExtractorParams::kMaxChildren> disc{};
  std::array<double, BlobExtractorParams::kMaxChildren> a4{};
  for (int k = 0; k < 4; ++k) {
    int a = 0;
    while (a < 3 && !(blob[a] == quad[k])) ++a;
    disc[k] = k;
    a4[k] = area[a];
  }
  std::array<bool, BlobExtractorParams::kMaxChildren> full{};
  DiscAreasAgree(Hb, disc, a4, 4, &full);
  for (int k = 0; k < 4; ++k) {
    if (!full[k]) {
      diag_.reject_reason = "a disc's area is not its disc's (without the board outline)";
      return false;
    }
  }
  // The visible board inside the predicted one (board coordinates, the margin converted at
  // each point by the local scale of H_b).
  const cv::Matx33d Hi = Hb.inv();
  const double hl = 0.5 * B.board_length_m, hw = 0.5 * B.board_width_m;
  const double board_px = std::sqrt(B.board_length_m * B.board_width_m *
                                    AreaScale(Hb, Vec2::Zero()));  // √(board image area)
  cv::convexHull(contours_[parent], hull_idx_pts_);
  for (const cv::Point& c : hull_idx_pts_) {
    const Vec2 x = ApplyH(Hi, ToFull(cv::Point2d(c.x, c.y)));
    const double px_per_m = std::sqrt(AreaScale(Hb, x));
    const double margin_m = (P.outline_tol_frac * board_px + scale_) / px_per_m;
    if (std::abs(x.x()) > hl + margin_m || std::abs(x.y()) > hw + margin_m) {
      diag_.reject_reason = "visible board outside the board the blobs predict";
      return false;
    }
  }
  out->status = ExtractionStatus::kFound;
  out->point_px = quad;
  out->measured.fill(true);
  diag_.board_axis_px = 0.5 * (quad[0] + quad[3] - quad[1] - quad[2]);
  return true;
}

// Sub-pixel board corners: along each side of the Alg. 3 quad, points where the grey profile
// across the edge (at full resolution) crosses the board/ground mid level, a robust line fit per
// side, and the intersections of adjacent lines.
bool BlobExtractor::RefineCorners(const cv::Mat& gray, std::array<Vec2, 4>* corners) {
  const int s = scale_;
  std::array<Vec2, 4> q = *corners;
  if (!SortCyclic(&q)) return false;
  const Vec2 centre = 0.25 * (q[0] + q[1] + q[2] + q[3]);
  const int R = 2 * s + 4;     // the profile's half-length grows with the pyramid scale
  std::array<Vec2, 4> lp, ld;  // line point and direction of side i (q_i → q_{i+1})
  profile_.assign(2 * R + 1, 0.0);
  std::vector<double>& prof = profile_;
  for (int i = 0; i < 4; ++i) {
    const Vec2 a = q[i], b = q[(i + 1) % 4];
    const double len = (b - a).norm();
    if (len < 4.0) return false;
    const Vec2 d = (b - a) / len;
    Vec2 n(d.y(), -d.x());
    if (n.dot(0.5 * (a + b) - centre) < 0) n = -n;  // outward normal
    const int N = std::clamp(static_cast<int>(len / 3.0), 6, 24);
    edge_pts_.clear();
    for (int k = 0; k < N; ++k) {
      const Vec2 p = a + (0.15 + 0.7 * k / (N - 1)) * len * d;
      // Profile across the edge, inside (−R) to outside (+R).
      bool ok = true;
      double vmin = 255.0, vmax = 0.0;
      for (int t = -R; t <= R && ok; ++t) {
        const Vec2 x = p + t * n;
        ok = Bilinear(gray, valid_, x.x(), x.y(), &prof[t + R]);
        vmin = std::min(vmin, prof[t + R]);
        vmax = std::max(vmax, prof[t + R]);
      }
      if (!ok || vmax - vmin < params_.min_contrast) continue;
      const double mid = 0.5 * (vmin + vmax);
      if (prof[2 * R] >= mid) continue;  // must start on the dark ground
      // First crossing of the mid level coming from outside.
      for (int t = R - 1; t >= -R; --t) {
        const double g0 = prof[t + R], g1 = prof[t + R + 1];
        if (g0 >= mid) {
          const double tt = t + (g0 - mid) / (g0 - g1);
          const Vec2 e = p + tt * n;
          edge_pts_.emplace_back(static_cast<float>(e.x()), static_cast<float>(e.y()));
          break;
        }
      }
    }
    if (edge_pts_.size() < 4) return false;
    cv::Vec4f line;
    cv::fitLine(edge_pts_, line, cv::DIST_HUBER, 0, 0.01, 0.01);
    ld[i] = Vec2(line[0], line[1]);
    lp[i] = Vec2(line[2], line[3]);
    // Rule "straight outline": a side whose edge points mostly lie off its fitted line bends
    // (Alg. 3 kept a vertex of a cut corner) and is not a board edge. A few off the line (a
    // shadow or a bar touching the side near a corner) leave the robust fit on the board edge.
    const Vec2 nrm(-ld[i].y(), ld[i].x());
    const double tol = params_.edge_straightness_tol_frac * len + params_.edge_straightness_px;
    double worst = 0.0;
    int off_line = 0;
    for (const cv::Point2f& e : edge_pts_) {
      const double dev = std::abs(nrm.dot(Vec2(e.x, e.y) - lp[i]));
      worst = std::max(worst, dev);
      off_line += dev > tol;
    }
    diag_.max_edge_deviation_px = std::max(diag_.max_edge_deviation_px, worst);
    if (off_line > params_.edge_off_line_frac_max * static_cast<double>(edge_pts_.size())) {
      return false;
    }
  }
  // Corner i is where side i − 1 meets side i.
  for (int i = 0; i < 4; ++i) {
    Vec2 x;
    const int h = (i + 3) % 4;
    if (!Intersect(lp[h], ld[h], lp[i], ld[i], &x)) return false;
    if ((x - q[i]).norm() > 2.0 * s + 3.0) return false;
    (*corners)[i] = x;
  }
  return true;
}

TargetPointsPx ExtractTargetPoints(const cv::Mat& image, const BlobExtractorParams& params,
                                   ExtractionDiagnostics* diagnostics) {
  BlobExtractor ex(params);
  const TargetPointsPx t = ex.Extract(image);
  if (diagnostics) *diagnostics = ex.diagnostics();
  return t;
}

BlobTracker::BlobTracker(const BlobExtractorParams& params, const BlobTrackerParams& tracker)
    : extractor_(params), tp_(tracker) {}

TargetPointsPx BlobTracker::Update(const cv::Mat& image) {
  const Vec2 ref = tp_.continuous_order ? axis_ : Vec2(1.0, 0.0);
  TargetPointsPx t;
  last_used_roi_ = false;
  // Window around the last board first.
  if (have_roi_) {
    const int mx =
        std::max(tp_.roi_margin_min_px, static_cast<int>(tp_.roi_margin_frac * roi_.width));
    const int my =
        std::max(tp_.roi_margin_min_px, static_cast<int>(tp_.roi_margin_frac * roi_.height));
    const cv::Rect win(roi_.x - mx, roi_.y - my, roi_.width + 2 * mx, roi_.height + 2 * my);
    t = extractor_.ExtractInRegion(image, win, ref);
    last_used_roi_ = t.valid();
  }
  // Fall back to the whole image.
  if (!t.valid())
    t = extractor_.ExtractInRegion(image, cv::Rect(0, 0, image.cols, image.rows), ref);
  have_roi_ = t.valid();
  if (have_roi_) {
    roi_ = extractor_.diagnostics().board_bbox_px;
    axis_ = extractor_.diagnostics().board_axis_px.normalized();
  } else {
    axis_ = Vec2(1.0, 0.0);
  }
  return t;
}

}  // namespace ibvs::vision
