// Downward camera: off-screen OSMesa rendering of the MuJoCo scene (no display, no GPU).
//
// Pinhole model (2.15)–(2.16) from CameraIntrinsics: MuJoCo's fixed cameras only have a vertical
// field of view, so the ideal centred pinhole is rendered with fovy = 2 atan(H p_h / 2λ) and
// square pixels; a principal-point offset, Brown–Conrady distortion and non-square pixels
// (fx ≠ fy), when configured, are applied afterwards by one cv::remap (identity by default,
// and then skipped).
// Image axes follow (2.16): column along c1, row along c2, origin top-left.
//
// Speed (DESIGN.md §5): the scene is drawn straight into memory we own — the OSMesa colour
// buffer with row 0 at the top (OSMESA_Y_UP = 0) — so there is no framebuffer read-back and no
// vertical flip; multisampling, shadows, reflections, skybox, haze and fog are off by default.
// Content cropping (RenderOptions::crop_to_content): everything in view except the ground
// plane (the board, the discs, any other visible geom) projects into a bounding box computed
// from the geoms' bounding boxes; only that window is rasterised — through an off-centre
// sub-frustum of the same camera, so its pixels sample the same rays as a full render — and
// the rest of the image is filled with the ground's colour, which is uniform under the default
// lighting (a directional headlight, per-vertex lighting, no specular, shadows, reflections or
// fog). Rounding in the sub-frustum can flip a pixel lying exactly on an edge (measured: ≤ 2
// pixels of 2.1 M at 2800×2800); tests/integration/camera compares both modes. Cropping is
// off automatically with shadows, reflections or multisampling.
#pragma once

#include <memory>
#include <opencv2/core.hpp>
#include <string>

#include "common/camera_model.hpp"
#include "plant/mujoco_support.hpp"

namespace ibvs {

/// Largest image side OSMesa's llvmpipe renders: its GL_MAX_RENDERBUFFER_SIZE (Mesa 22.3;
/// measured: 16385 px fails in mjr_makeContext with "Offscreen framebuffer is not complete").
/// The scenario loader rejects larger cameras before anything runs.
constexpr int kMaxRenderSidePx = 16384;

struct RenderOptions {
  int multisamples = 0;  ///< MSAA samples (0 = off; 4 = MuJoCo's default, ~2x slower)
  bool shadows = false;  ///< shadow mapping (~3x slower with reflections)
  bool reflections = false;
  double light_scale = 1.0;     ///< scales the headlight's ambient and diffuse intensity
  bool crop_to_content = true;  ///< rasterise only the window that can show non-ground geoms
  /// llvmpipe rasteriser threads (LP_NUM_THREADS): 0 renders in the calling thread; −1 (auto):
  /// LP_NUM_THREADS from the environment if set, else 0 for images up to kAutoThreadsMaxPixels
  /// (handing the small cropped windows to worker threads costs more than it saves) and Mesa's
  /// default (one per core) above. Process-wide: Mesa reads it once, when the first renderer
  /// of the process creates its context; later renderers get the same (threads_in_effect()).
  int threads = -1;
  static constexpr long kAutoThreadsMaxPixels = 1000000;
};

/// One camera image with the instant and the true camera pose it was captured at.
struct CameraFrame {
  long index = 0;    ///< frame counter from 0
  double t_s = 0.0;  ///< capture time (end of the exposure), s
  /// Exposure window, s (start = end without motion blur); set by the CameraSensor.
  double exposure_start_s = 0.0, exposure_end_s = 0.0;
  double t_delivery_s = 0.0;  ///< when the frame reaches the perception (≥ t_s), s
  /// The time the image's content refers to: mid-exposure (a blurred centroid is the mean
  /// over the exposure), s.
  double measurement_time_s() const { return 0.5 * (exposure_start_s + exposure_end_s); }
  cv::Mat gray;  ///< CV_8UC1, height × width; owned by the renderer until the next frame
  Vec3 p_NC_N = Vec3::Zero();    ///< camera origin in N, m
  Mat3 R_NC = Mat3::Identity();  ///< camera orientation in N
};

class OffscreenRenderer {
 public:
  /// `m` is the plant's model (geometry already set); the renderer keeps its own copy.
  OffscreenRenderer(const mjModel* m, int camera_id, const CameraIntrinsics& K,
                    const RenderOptions& options = {});
  ~OffscreenRenderer();
  OffscreenRenderer(const OffscreenRenderer&) = delete;
  OffscreenRenderer& operator=(const OffscreenRenderer&) = delete;

  /// LP_NUM_THREADS as set for this process by the first renderer (empty: Mesa's default).
  static std::string threads_in_effect();
  /// Renders the camera at the kinematic state of `d` (only positions are read).
  const CameraFrame& Render(const mjData* d);
  /// Pixel window of the ideal image rasterised by the last Render (the whole image without
  /// cropping).
  const cv::Rect& last_render_window() const { return window_; }
  const CameraIntrinsics& intrinsics() const { return K_; }

 private:
  struct Gl;  // OSMesa and MuJoCo render state (kept out of this header)
  std::unique_ptr<Gl> gl_;
  CameraIntrinsics K_;
  int camera_id_;
  cv::Mat gray_ideal_, map1_, map2_;
  bool remap_ = false;
  bool crop_ = false;
  cv::Rect window_;
  /// Pixels of gray_ideal_ that may differ from the uniform ground level `ground_level_`
  /// (the previous window): only those are refilled outside the next window.
  cv::Rect dirty_;
  int ground_level_ = -1;  ///< −1: not filled yet
  CameraFrame frame_;

  /// Bounding window of every visible non-ground geom in the ideal image (empty: none in
  /// view); false when a geom reaches behind the near plane (then render everything).
  bool ContentWindow(cv::Rect* window) const;
  static uchar GroundLevel(const cv::Mat& gray, const cv::Rect& window);
  /// Sets the pixels of `region` that lie outside `window` to `level`.
  static void FillOutside(cv::Mat& gray, const cv::Rect& region, const cv::Rect& window,
                          uchar level);
};

}  // namespace ibvs
