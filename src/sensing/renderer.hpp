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
#pragma once

#include <memory>
#include <opencv2/core.hpp>

#include "common/camera_model.hpp"
#include "plant/mujoco_support.hpp"

namespace ibvs {

struct RenderOptions {
  int multisamples = 0;        ///< MSAA samples (0 = off; 4 = MuJoCo's default, ~2x slower)
  bool shadows = false;        ///< shadow mapping (~3x slower with reflections)
  bool reflections = false;
  double light_scale = 1.0;    ///< scales the headlight's ambient and diffuse intensity
};

/// One camera image with the instant and the true camera pose it was rendered at.
struct CameraFrame {
  long index = 0;               ///< frame counter from 0
  double t_s = 0.0;
  cv::Mat gray;                 ///< CV_8UC1, height × width; owned by the renderer until the next frame
  Vec3 p_NC_N = Vec3::Zero();   ///< camera origin in N, m
  Mat3 R_NC = Mat3::Identity(); ///< camera orientation in N
};

class OffscreenRenderer {
 public:
  /// `m` is the plant's model (geometry already set); the renderer keeps its own copy.
  OffscreenRenderer(const mjModel* m, int camera_id, const CameraIntrinsics& K,
                    const RenderOptions& options = {});
  ~OffscreenRenderer();
  OffscreenRenderer(const OffscreenRenderer&) = delete;
  OffscreenRenderer& operator=(const OffscreenRenderer&) = delete;

  /// Renders the camera at the kinematic state of `d` (only positions are read).
  const CameraFrame& Render(const mjData* d);
  /// RGBA view of the last render (before the post-render remap), for overlays and videos.
  cv::Mat last_rgba() const;
  const CameraIntrinsics& intrinsics() const { return K_; }

 private:
  struct Gl;  // OSMesa and MuJoCo render state (kept out of this header)
  std::unique_ptr<Gl> gl_;
  CameraIntrinsics K_;
  int camera_id_;
  cv::Mat gray_ideal_, map1_, map2_;
  bool remap_ = false;
  CameraFrame frame_;
};

}  // namespace ibvs
