// Target-point extraction of thesis §4.3.2, Algorithms 1–3, with OpenCV.
//
// Algorithm 1 (point coordinates extraction): grey image → Algorithm 2 (incremental
// thresholding until a convex white parent contour with 2–4 valid dark child contours is found)
// → convex hull of the parent → Algorithm 3 (reduce the hull to four corners, find_rectangle.hpp)
// → if fewer than four blobs were found, the missing ones from the corners by a homography.
//
// Implementation notes (deviations from / additions to the thesis are marked "+"):
//  - Coarse-to-fine: Alg. 2 runs on a 2^L-times downscaled copy (exact 2×2 box averaging,
//    cv::resize INTER_AREA per octave); blob centroids are then refined at full resolution in a
//    small window around each coarse blob (grey-level weighted centroid, sub-pixel), and the
//    board corners by fitting lines to sub-pixel edge points found at full resolution.
//  + Thresholds: 120, 130, … up to threshold_max as in Alg. 2; if that fails, downwards
//    110, 100, … to threshold_min (the thesis' loop never finds a board darker than 120).
//    Thresholds at which fewer pixels than the smallest admissible board are white, or at
//    which most of the image is edges (noise), are skipped.
//  + Among the parents of one threshold the one with the most valid children in
//    2..max_children is taken (the thesis takes the one with the most children and fails if
//    that is > 4). With more than four, each predicted disc of the corner homography takes the
//    nearest blob, and the blobs no disc takes are ignored.
//  + Sanity checks, so that a wrong point set is never reported: child area consistency
//    (largest/smallest, child/parent ratio vs the board layout), convex point quadrilateral,
//    refined blobs must be dark discs on a bright surround, and — whenever all four board
//    corners are inside the image — every blob must agree with the homography from the corners
//    (fewer than 2 consistent blobs → not found). Without usable corners (board cut by the
//    image border) only a complete set of four blobs is reported.
//  + Rules against cut evidence: an occluder or the image border that cuts the board's outline
//    moves its corners, and a homography from them puts the discs elsewhere. The evidence for a
//    point must be whole, or the point is not measured / the frame is lost. Each threshold is a
//    ratio (of a disc's area, of a side's length, of the board's image size √(board image
//    area)) plus, where it matters at low resolution, a pixel term for quantisation, so a rule
//    means the same at 240 × 240 and 2800 × 2800 with the same field of view.
//    - "straight outline": the sub-pixel edge points of each side of the Alg. 3 quad must lie on
//      its fitted line within edge_straightness_tol_frac (1 %) × side length +
//      edge_straightness_px (1 px, the mid-level crossing of an aliased edge), all but
//      edge_off_line_frac_max (1/4) of them; otherwise the side bends (a cut corner kept by
//      Alg. 3, something bright merged with the board) and the corners are not used. A few
//      points off the line (a shadow across a corner) leave the robust line fit on the edge.
//    - "disc area": each blob's coverage area (the refinement's weight sum, px) over its disc's
//      image area π r² |det J_H| under the homography, q, must be within disc_area_tol_frac
//      (30 %) + disc_area_edge_px (0.5 px) × perimeter / area of the blobs' median q (the
//      median cancels a homography of the wrong scale). A blob outside is a disc cut by a cover
//      or the border: not measured (completed if the rest allows it). 30 %: a centroid bias
//      that matters needs a cut of that order; the edge term is the pixel quantisation of a
//      disc's rim (≈ 10 % at r = 10 px, ≈ 35 % at r = 3 px).
//    - "rigid board": every whole blob must be within 2 × the reprojection tolerance of where
//      the corner homography puts its disc. One that is not means the outline is not the
//      board's (cut by an occluder) or the blob is not a disc: with exactly four blobs the
//      outline is set aside and the four blobs are reported by the four-blob rules below,
//      otherwise nothing is reported. (Before, disagreeing blobs were dropped and completed
//      from the cut outline: the wrong points of an occluder over the board's edge.)
//    - "completion geometry": a disc is completed from the corners only if every measured disc
//      is within completion_tol_frac (0.2 %) × √(board image area) + completion_tol_px
//      (0.8 px) of the corner homography. Derivation: an edge cut by d compresses the board's
//      image towards the opposite edge; the discs 1/6 of the board from that edge move by d/6,
//      those beside the cut (5/6) by 5d/6, so a completion error is ≈ 5 × the measured discs'
//      deviation; 0.2 % keeps completions within ≈ 1 % of the board (≈ 3 px for the board at
//      1 m at 700 × 700) plus 5 × the pixel term. Whole outlines deviate by 0.12 % (median)
//      and 0.34 % (p99) of the board at 700 × 700 (0.2–1 px), mostly within the tolerance; a
//      completion beyond it is lost rather than risked. 0.8 px: the corner and centroid
//      localisation floor of small discs (r ≈ 3 px) and aliased edges: up to 0.6 px measured
//      at 240 × 240 on whole 49-px boards with a disc not refined.
//    - "missing hole": a completed disc's image must lie inside the visible board by
//      missing_disc_clearance (1) × its image radius + one coarse px: a hole is only missing
//      (a cover, glare) where the whole disc would be on white board; a disc reaching the
//      outline is hidden by what cuts it.
//    - four blobs without the outline (cut by the border, or set aside by "rigid board"): the
//      blobs' homography H_b from the disc layout must pass "disc area" for all four, and
//      "outline inside the board": every hull point of the visible board must lie inside the
//      board H_b predicts, grown by outline_tol_frac (3 %) × √(board image area) + one coarse
//      px. The visible board is the board minus what covers or cuts it, never more; four blobs
//      that are not the discs (a mark on the board with a disc covered) predict a smaller or
//      shifted board that the visible one overhangs.
//
// Area limits are fractions of the image area (pixel count W·H), so they mean the same at any
// resolution and at any pyramid level; the thesis numbers were for 856×480 = 410 880 px. The
// level L is the smallest with W·H/4^L ≤ coarse_max_pixels, limited so that the smallest valid
// child keeps ≥ coarse_min_child_px coarse pixels (defaults: L = 1 at 640×480 and 700×700,
// L = 3 at 2800×2800).
//
// Measured blob points are area centroids of the dark blobs (= centres of the disc images,
// which under perspective differ from the projected disc centres by up to ≈ 0.3 px at 640×480
// for 1.2–3 m and 0.3 rad tilt); completed points are the centres of the predicted disc images
// (conic H⁻ᵀ C H⁻¹), so both kinds are the same quantity.
//
// Point order (TargetPointsPx::point_px[k]): the board discs at (+a,+b), (−a,+b), (−a,−b),
// (+a,−b) in board coordinates — the thesis list (0.25,0.2), (−0.25,0.2), (−0.25,−0.2),
// (0.25,−0.2) when the board's long axis is n1. The board's 180° symmetry leaves the labels
// ambiguous up to a half-turn; it is resolved by taking the board +x axis as the one pointing
// towards +column (camera c1) in the image, so the labels are the N-frame labels whenever the
// camera yaw is within ±90° of the board's and flip by two when it crosses ±90°
// (BlobTrackerParams::continuous_order keeps the previous frame's sense instead).
//
// Status: kFound = four blobs measured; kCompleted = 2–3 measured, the rest from the
// homography (measured[k] = false for those, and for a blob cut by the "disc area" rule);
// kNotFound = no consistent target.
#pragma once

#include <array>
#include <opencv2/core.hpp>
#include <vector>

#include "common/signals.hpp"
#include "common/target.hpp"

namespace ibvs::vision {

struct BlobExtractorParams {
  /// The board and disc layout to match (board coordinates: origin at the board centre, x
  /// along the long axis = n1, y along the short axis), m.
  TargetGeometry target;

  // ---- Algorithm 2: incremental thresholding (grey levels 0..255) ----
  int threshold_start = 120;  ///< thesis: 120
  int threshold_step = 10;    ///< thesis: 10
  int threshold_max = 250;    ///< last threshold of the ascending sweep
  int threshold_min = 20;     ///< + last threshold of the descending sweep (after the ascent)

  // ---- Contour validity; areas as fractions of the image area W·H ----
  double parent_area_max_frac = 0.9;    ///< thesis: 100000 px / 410880 px = 0.243
  double parent_area_min_frac = 1e-3;   ///< + a board is ≈ 60 disc areas
  double parent_convexity_min = 0.92;   ///< area / convex-hull area; thesis 0.92
  double child_area_min_frac = 7.3e-5;  ///< thesis: 30 px / 410880 px
  double child_area_max_frac = 0.02;    ///< thesis: 1000 px / 410880 px = 2.4e-3 (too small
                                        ///< below ~1.5 m with the testbed's field of view)
  double child_convexity_min = 0.7;     ///< + blobs are discs
  /// + Most valid children a parent may have (≥ 4; the thesis: 4). Beyond four (dark marks on
  /// the board that look like discs), the four that the board-corner homography predicts are
  /// taken and the others ignored; that needs usable board corners.
  int max_children = kMaxChildren;
  static constexpr int kMaxChildren = 8;
  double child_area_ratio_max = 3.0;  ///< + largest / smallest valid child
  /// + child/parent area ratio must be within [1/tol, tol] × the layout's πr²/(L·W).
  double child_parent_ratio_tol = 3.0;

  // ---- Coarse-to-fine ----
  int coarse_max_pixels = 250000;    ///< downscale by 2^L until W·H/4^L ≤ this …
  double coarse_min_child_px = 5.0;  ///< … but keep the smallest valid child ≥ this many px
  int max_pyramid_level = 4;
  /// Refinement window: a disc of radius scale × blob radius (+1.5 px) around the coarse blob;
  /// the layout leaves ≥ 1 radius of board around each disc, so scale < 2.
  double refine_window_scale = 1.5;
  int min_contrast = 20;
  /// + skip a threshold when more than this fraction of horizontal pixel pairs straddle it
  /// (uniform noise: ≈ 0.5; a board scene: < 0.02).
  double max_edge_fraction = 0.1;  ///< grey levels between blob/board or board/ground

  // ---- Homography checks ----
  bool verify_with_board_corners = true;  ///< check found blobs against the corner homography
  double reprojection_tol_frac = 0.01;    ///< of sqrt(parent area in px)
  double reprojection_tol_min_px = 1.5;
  int border_margin_px = 2;  ///< corners closer to the image border (coarse px) are unusable

  // ---- Rules against cut evidence (see the header comment) ----
  /// "disc area": |q / median(q) − 1| ≤ disc_area_tol_frac + disc_area_edge_px · P / A for each
  /// blob, q = blob coverage area / its disc's image area A (perimeter P) under the homography
  double disc_area_tol_frac = 0.3;
  double disc_area_edge_px = 0.5;  ///< px of area per px of perimeter (edge quantisation)
  /// "straight outline": edge points of a side ≤ this × side length + edge_straightness_px from
  /// the side's fitted line
  double edge_straightness_tol_frac = 0.01;
  double edge_straightness_px = 1.0;  ///< px (sub-pixel edge location of an aliased edge)
  /// … and at most this fraction of a side's edge points may lie farther than that
  double edge_off_line_frac_max = 0.25;
  /// "missing hole": a completed disc's image must lie inside the visible board by this × its
  /// radius (+ one coarse px)
  double missing_disc_clearance = 1.0;
  /// "completion geometry": to complete a disc, every measured disc must be within
  /// completion_tol_frac × √(board image area) + completion_tol_px of the corner homography
  double completion_tol_frac = 0.002;
  double completion_tol_px = 0.8;  ///< px (corner and centroid localisation)
  /// "outline inside the board" (four blobs without corners): the visible board may overhang
  /// the board the blobs predict by this × √(board image area) (+ one coarse px)
  double outline_tol_frac = 0.03;
};

/// What the last extraction did (for logging, tests and tuning).
struct ExtractionDiagnostics {
  int threshold = -1;  ///< threshold of the accepted parent contour
  int thresholds_tried = 0;
  int pyramid_level = 0;  ///< L: Alg. 2 ran at 1/2^L resolution
  int num_children = 0;   ///< valid child contours of the accepted parent
  int num_measured = 0;
  cv::Rect search_region_px;               ///< full-resolution region that was searched
  cv::Rect board_bbox_px;                  ///< bounding box of the accepted parent contour
  bool corners_valid = false;              ///< board_corners_px are sub-pixel board corners
  std::array<Vec2, 4> board_corners_px{};  ///< (+x,+y), (−x,+y), (−x,−y), (+x,−y) corners
  double max_residual_px = kNaN;           ///< homography residual (when corners were used)
  double max_edge_deviation_px = 0.0;      ///< largest edge-point distance from its side's line
  /// largest distance of a whole disc's blob from where the corner homography puts it
  double max_disc_deviation_px = 0.0;
  double board_size_px = 0.0;         ///< √(area of the board's image under the homography used)
  Vec2 board_axis_px = Vec2::Zero();  ///< image direction of the board's +x axis
  const char* reject_reason = "";
};

/// Stateless (with respect to results) extractor holding reusable buffers.
class BlobExtractor {
 public:
  explicit BlobExtractor(const BlobExtractorParams& params = {});

  /// Alg. 1 on the whole image. Accepts CV_8UC1, CV_8UC3 (BGR) or CV_8UC4 (BGRA).
  TargetPointsPx Extract(const cv::Mat& image);
  /// Alg. 1 restricted to `region_px` (clipped to the image). A parent contour touching the
  /// region's border (where that is not the image border) is rejected, so any result equals
  /// the full-image result for a target that lies inside the region. `ref_dir_px` resolves
  /// the 180° ambiguity of the point order (see the header comment).
  TargetPointsPx ExtractInRegion(const cv::Mat& image, const cv::Rect& region_px,
                                 const Vec2& ref_dir_px = Vec2(1.0, 0.0));

  const ExtractionDiagnostics& diagnostics() const { return diag_; }
  const BlobExtractorParams& params() const { return params_; }

 private:
  struct Child {
    int contour = -1;
    double area_coarse = 0.0;
  };
  bool TryParent(const cv::Mat& gray, int parent, const std::vector<Child>& kids,
                 const Vec2& ref_dir_px, TargetPointsPx* out);
  bool RefineCorners(const cv::Mat& gray, std::array<Vec2, 4>* corners);
  void DiscAreasAgree(const cv::Matx33d& H,
                      const std::array<int, BlobExtractorParams::kMaxChildren>& disc,
                      const std::array<double, BlobExtractorParams::kMaxChildren>& area, int n,
                      std::array<bool, BlobExtractorParams::kMaxChildren>* full) const;
  bool FourBlobs(const std::array<Vec2, BlobExtractorParams::kMaxChildren>& blob,
                 const std::array<double, BlobExtractorParams::kMaxChildren>& area, int parent,
                 const Vec2& ref_dir_px, TargetPointsPx* out);
  Vec2 ToFull(const cv::Point2d& coarse) const;

  BlobExtractorParams params_;
  ExtractionDiagnostics diag_;
  // Per-frame scratch, reused across calls.
  cv::Mat gray_;                  // grey copy (only for colour input)
  std::vector<cv::Mat> pyramid_;  // coarse levels of the search region
  cv::Mat binary_;
  std::vector<std::vector<cv::Point>> contours_;
  std::vector<cv::Vec4i> hierarchy_;
  std::vector<Child> children_, best_children_;
  std::vector<cv::Point> hull_idx_pts_;
  std::vector<cv::Point2f> hull_;
  std::vector<cv::Point2f> edge_pts_;
  std::vector<double> profile_;  // grey levels across an edge, 2R + 1 samples (RefineCorners)
  // Geometry of the current search.
  int level_ = 0;
  int scale_ = 1;
  cv::Point coarse_origin_;  // coarse-grid offset of the search region
  cv::Size image_size_;
  cv::Rect region_;
  cv::Rect valid_;  // where `gray` holds valid pixels
  double image_area_ = 0.0;
};

/// Stateless entry point: Alg. 1 on the whole image (allocates its buffers per call).
TargetPointsPx ExtractTargetPoints(const cv::Mat& image, const BlobExtractorParams& params = {},
                                   ExtractionDiagnostics* diagnostics = nullptr);

struct BlobTrackerParams {
  double roi_margin_frac = 0.3;  ///< search margin around the last board box, × its size
  int roi_margin_min_px = 16;
  /// Keep the previous frame's sense of the board axis instead of "+x towards +column"
  /// (labels stay continuous through ±90° relative yaw; then they may differ from
  /// ExtractTargetPoints by a half-turn).
  bool continuous_order = false;
};

/// Frame-to-frame extractor: searches a window around the last detection first and falls back
/// to the whole image. For a target inside the window the points equal ExtractTargetPoints'.
class BlobTracker {
 public:
  explicit BlobTracker(const BlobExtractorParams& params = {},
                       const BlobTrackerParams& tracker = {});
  TargetPointsPx Update(const cv::Mat& image);
  void Reset() { have_roi_ = false; }
  bool last_used_roi() const { return last_used_roi_; }
  const ExtractionDiagnostics& diagnostics() const { return extractor_.diagnostics(); }

 private:
  BlobExtractor extractor_;
  BlobTrackerParams tp_;
  bool have_roi_ = false;
  bool last_used_roi_ = false;
  cv::Rect roi_;
  Vec2 axis_ = Vec2(1.0, 0.0);
};

}  // namespace ibvs::vision
