// Downward camera: off-screen OSMesa rendering of the MuJoCo scene (no display, no GPU).
//
// Pinhole model (2.15)–(2.16) from CameraIntrinsics: MuJoCo's fixed cameras only have a vertical
// field of view, so the ideal centred pinhole is rendered with fovy = 2 atan(H p_h / 2λ) and
// square pixels; a principal-point offset, Brown–Conrady distortion and non-square pixels
// (fx ≠ fy), when configured, are applied afterwards by one cv::remap (identity by default,
// and then skipped).
// Image axes follow (2.16): column along c1, row along c2, origin top-left.
//
// Speed (src/README.md): the scene is drawn straight into the OSMesa colour buffer (row 0 at the
// top, OSMESA_Y_UP = 0); only the rendered window is read back (glReadPixels, one copy per row)
// and converted to grey; multisampling, shadows, reflections, skybox, haze and fog are off by
// default. Three costs that the closed loop meets and a fixed pose does not (2-core VM;
// tests/bench/sim BM_RenderDescent replays a descent):
//   - binding the buffer with another size makes Mesa free and reallocate its colour and depth
//     buffers, zeroed and page-faulted in again (≈ 2 ms at 700×700, ≈ 30 ms for a 1.5 Mpx
//     window): bound with the largest window so far, a descent reallocated almost every frame
//     (224 times in the 666 frames of scenarios/thesis/nmpc.yaml at 2800×2800);
//   - glFinish makes OSMesa copy its whole colour buffer into ours; the read-back copies the
//     window;
//   - MuJoCo clears its viewport with a scissor, and Mesa draws a scissored clear that does not
//     cover the buffer as a quad, ≈ 3× the cost of a whole-buffer clear (≈ 0.15 ms of a hover
//     frame at 700×700, ≈ 5 ms of a 1.7 Mpx window at 2800×2800).
// So the buffer is bound with the whole image while the window changes size, and with
// exactly the window once that has kept its size for a second (ChooseBinding; at most two
// reallocations per 100 frames: 1 in that run at 2800×2800, 4 at 700×700). The window is
// drawn in the buffer's top-left corner: Mesa's viewport transform gives it the same pixel
// coordinates whatever the buffer size, so the pixels do not depend on the binding
// (tests/integration/camera checks it). MuJoCo's own off-screen buffer, unused without
// multisampling, is then 1×1 (8 bytes per pixel less to allocate).
//
// Content cropping (RenderOptions::crop_to_content): everything in view except the ground
// plane (the board, the discs, any other visible geom) projects into a bounding box computed
// from the geoms' bounding boxes; only that window is rasterised — through an off-centre
// sub-frustum of the same camera, so its pixels sample the same rays as a full render — and
// the rest of the image is filled with the ground's colour, which is uniform under the default
// lighting (a directional headlight, per-vertex lighting, no specular, shadows, reflections or
// fog; a model light or a textured ground turns it off). Rounding in the sub-frustum can flip a
// pixel lying exactly on an edge (measured: ≤ 2 pixels of 2.1 M at 2800×2800);
// tests/integration/camera compares both modes. Cropping is off automatically with model lights
// (and so their shadows), reflections, multisampling, a drawn airframe, a textured ground or a
// second plane (every scene preset but plain: tests/integration/camera).
//
// Shadows (RenderOptions::shadows, ShadowMethod): planar projected shadows by default — the
// frame is rendered without them, then the pixels that see a caster's shadow polygon on the
// board plane (planar_shadow.hpp; the frame's depth buffer tells receivers from higher
// surfaces) are rendered again, through the sub-frustum of their bounding box, with the
// shadowing light's direct light off (Camera.PlanarShadowsMatchMujocosShadowMaps checks them
// against MuJoCo's shadow maps).
//
// Context reuse (a process running scenarios one after another): a destroyed renderer leaves
// its OSMesa context — with the llvmpipe shaders it compiled, its bound buffers and its
// mjrContext — in a small process-wide cache (two per thread; a context is only handed to the
// thread it was last current in, where it may still be current). The next renderer of the
// same image size takes it instead of creating one; it also takes the mjrContext when its
// render model is identical (every size, option and array of the mjModel: SameModel in
// renderer.cpp), and otherwise makes a new one in the reused context. The mjvScene is made
// per renderer (a few µs, no GL state). Every frame clears and redraws its window and MuJoCo
// sets the GL state it uses, so the frames are byte-identical to a fresh renderer's
// (tests/integration/camera/test_renderer_reuse.cpp checks them against a fresh process).
// Construction with the first frame (BM_RendererConstruction, 2-core VM): 700×700 18 ms with
// a new context, 0.5 ms reused; 2800×2800 210–360 ms new, 4.5 ms reused (the very first
// renderer of a process also pays Mesa's and LLVM's start-up). A cached 2800×2800 context
// holds ≈ 95 MB (colour, depth and our buffer); ReleaseCachedContexts() frees them.
#pragma once

#include <array>
#include <limits>
#include <memory>
#include <opencv2/core.hpp>
#include <stdexcept>
#include <string>

#include "common/camera_model.hpp"
#include "plant/mujoco_support.hpp"

namespace ibvs {

/// Largest image side OSMesa's llvmpipe renders: its GL_MAX_RENDERBUFFER_SIZE (Mesa 22.3;
/// measured: 16385 px fails in mjr_makeContext with "Offscreen framebuffer is not complete").
/// The scenario loader rejects larger cameras before anything runs.
constexpr int kMaxRenderSidePx = 16384;

/// How shadows are drawn (RenderOptions::shadows).
enum class ShadowMethod {
  /// Planar projected shadows (planar_shadow.hpp): every light with castshadow darkens the
  /// pixels that see, on the plane z_W = 0, the projection along its rays of a geom reaching
  /// more than kShadowReceiverTop above it, by re-rendering them with that light off. Exact for
  /// receivers within kShadowReceiverTop of the plane (the presets' floor, board, discs and
  /// distractors); no shadow falls on anything higher (the occluder). +0.05–0.9 ms at 700×700
  /// (BM_RenderPreset: the lab at 3 m / 1 m).
  kPlanar,
  /// MuJoCo's shadow mapping: every surface receives, within the light's shadow-map extent
  /// (visual/map shadowscale); a second full-frame pass per light (≈ 3× the render time).
  kShadowMap,
};

/// Geoms wholly below this height above z_W = 0 receive planar shadows; higher ones cast them, m.
constexpr double kShadowReceiverTop = 0.002;

struct RenderOptions {
  int multisamples = 0;  ///< MSAA samples (0 = off; 4 = MuJoCo's default, ~2x slower)
  bool shadows = false;  ///< shadows of the model's lights that have castshadow
  ShadowMethod shadow_method = ShadowMethod::kPlanar;  ///< (planar needs multisamples 0)
  bool reflections = false;
  double light_scale = 1.0;  ///< scales the headlight's ambient and diffuse intensity
  /// The headlight's ambient intensity (grey, the scene's ambient light) before light_scale;
  /// NaN keeps the model's (visual/headlight ambient).
  double ambient = std::numeric_limits<double>::quiet_NaN();
  /// The model's lights (the presets' spotlights or sun; not the headlight): a factor on their
  /// diffuse and specular light, changing over time as
  /// scale (1 + change_amplitude sin(2π t / change_period_s)) at each render's time t (clouds
  /// passing the sun, a dimmed lamp).
  double model_light_scale = 1.0;
  double light_change_amplitude = 0.0;  ///< in [0, 1)
  double light_change_period_s = 1.0;
  /// Direction of the model's directional lights (the sun): elevation above the horizon and
  /// azimuth from north towards east, deg; NaN keeps the model's direction.
  double sun_elevation_deg = std::numeric_limits<double>::quiet_NaN();
  double sun_azimuth_deg = std::numeric_limits<double>::quiet_NaN();
  /// Draw the airframe (geom group 3) too, so that it casts its shadow (scene presets). The
  /// camera sits inside the hull and the arms' axis, whose faces it sees from behind (culled),
  /// and the arms lie at 90° from the optical axis: the airframe itself stays out of the image.
  bool draw_airframe = false;
  /// 2D textures (the presets' floors): false = point-sampled (GL_NEAREST), like every edge of
  /// the image without multisampling, for textures whose texels are no smaller than a pixel's
  /// footprint (the presets': models/scene_*.xml); true = MuJoCo's trilinear mipmapping (for
  /// finer textures; about 2× the render time of a preset at 700×700).
  bool smooth_textures = false;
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

/// Thrown by a strict process's renderer (OffscreenRenderer::SetStrictRenderThreads) whose
/// camera would render with another LP_NUM_THREADS than the process already uses.
class RenderThreadsFixedError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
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
  /// Strict: a later renderer whose options and size ask for another LP_NUM_THREADS than the
  /// one in effect throws RenderThreadsFixedError instead of rendering with it (a batch worker
  /// then hands the run to a fresh process, batch/worker.hpp). Default: not strict.
  static void SetStrictRenderThreads(bool strict);
  /// Destroys the render contexts this thread's destroyed renderers left in the cache.
  static void ReleaseCachedContexts();
  /// Whether this renderer took a cached OSMesa context, and its MuJoCo render context too.
  bool reused_context() const { return reused_context_; }
  bool reused_mujoco_context() const { return reused_mujoco_; }
  /// Renders the camera at the kinematic state of `d` (only positions are read).
  const CameraFrame& Render(const mjData* d);
  /// Moves a body without joints in the renderer's copy of the model (a kinematically driven
  /// target: the plant moves the same body in its model).
  void SetBodyPose(int body, const BodyPose& pose);
  /// Pixel window of the ideal image rasterised by the last Render (the whole image without
  /// cropping).
  const cv::Rect& last_render_window() const { return window_; }
  /// Size the OSMesa colour buffer is bound with: the whole image, or the window once it has
  /// kept its size (see the header doc); the pixels do not depend on it.
  cv::Size buffer_size() const;
  const CameraIntrinsics& intrinsics() const { return K_; }

 private:
  struct Gl;  // OSMesa and MuJoCo render state (kept out of this header)
  std::unique_ptr<Gl> gl_;
  CameraIntrinsics K_;
  int camera_id_;
  double model_light_scale_, light_change_amplitude_, light_change_period_s_;
  cv::Mat gray_ideal_, map1_, map2_;
  bool remap_ = false;
  bool crop_ = false;
  bool reused_context_ = false, reused_mujoco_ = false;
  /// Binding of the OSMesa buffer (ChooseBinding): the last windows' sizes, frames their
  /// largest has stayed the same, and frames since the buffer was bound with it.
  static constexpr int kSettleFrames = 32;
  static constexpr long kMinFramesBetweenSettles = 100;
  std::array<cv::Size, kSettleFrames> recent_windows_{};
  long frames_rendered_ = 0;
  cv::Size last_envelope_;
  int stable_frames_ = 0;
  long frames_since_settle_ = kMinFramesBetweenSettles;
  cv::Rect window_;
  /// Pixels of gray_ideal_ that may differ from the uniform ground level `ground_level_`
  /// (the previous window): only those are refilled outside the next window.
  cv::Rect dirty_;
  int ground_level_ = -1;  ///< −1: not filled yet
  CameraFrame frame_;

  /// Renders `window` of the ideal image (an off-centre sub-frustum of the scene's cameras as
  /// mjv_updateScene made them) into the buffer's top-left corner and converts it into `dst`.
  void DrawWindow(const cv::Rect& window, cv::Mat dst);
  /// Planar shadows (ShadowMethod::kPlanar) into the whole frame just drawn in gray_ideal_.
  void ApplyPlanarShadows();
  /// Binds the OSMesa buffer with the whole image or, once the window has settled, with it.
  void ChooseBinding();
  /// Bounding window of every visible non-ground geom in the ideal image (empty: none in
  /// view); false when a geom reaches behind the near plane (then render everything).
  bool ContentWindow(cv::Rect* window) const;
  static uchar GroundLevel(const cv::Mat& gray, const cv::Rect& window);
  /// Sets the pixels of `region` that lie outside `window` to `level`.
  static void FillOutside(cv::Mat& gray, const cv::Rect& region, const cv::Rect& window,
                          uchar level);
};

}  // namespace ibvs
