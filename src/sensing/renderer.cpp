#include "sensing/renderer.hpp"

#include <GL/osmesa.h>  // with GL/gl.h and GL/glext.h (GL_PACK_INVERT_MESA)

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <mutex>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <thread>
#include <vector>

#include "sensing/planar_shadow.hpp"

namespace ibvs {
namespace {

// LP_NUM_THREADS chosen by the first renderer of the process (Mesa reads it only once), and
// the environment's value before the first renderer set it.
std::once_flag g_threads_once;
std::string g_threads_in_effect;
const char* const g_threads_env = std::getenv("LP_NUM_THREADS");
bool g_threads_strict = false;

/// What LP_NUM_THREADS a renderer with these options and this image size asks for ("" =
/// Mesa's default).
std::string WantedRenderThreads(const RenderOptions& o, long pixels) {
  if (o.threads >= 0) return std::to_string(o.threads);
  if (g_threads_env != nullptr) return g_threads_env;
  return pixels <= RenderOptions::kAutoThreadsMaxPixels ? "0" : "";
}

void ApplyRenderThreads(const RenderOptions& o, long pixels) {
  const std::string wanted = WantedRenderThreads(o, pixels);
  bool first = false;
  std::call_once(g_threads_once, [&] {
    first = true;
    g_threads_in_effect = wanted;
    if (!wanted.empty()) setenv("LP_NUM_THREADS", wanted.c_str(), 1);
  });
  if (!first && g_threads_strict && wanted != g_threads_in_effect) {
    throw RenderThreadsFixedError("this process renders with LP_NUM_THREADS='" +
                                  g_threads_in_effect + "', this camera asks for '" + wanted +
                                  "' (Mesa reads it once per process)");
  }
}

/// True when two render models are the same in everything mjr_makeContext and mjv_makeScene
/// can read: every size, option, visual and statistic field and every array (one buffer).
bool SameModel(const mjModel* a, const mjModel* b) {
  return a->nbuffer == b->nbuffer && std::memcmp(a, b, offsetof(mjModel, buffer)) == 0 &&
         std::memcmp(a->buffer, b->buffer, static_cast<size_t>(a->nbuffer)) == 0;
}

/// The OSMesa context, the buffer it is bound to and the MuJoCo render context made in it: the
/// part of a renderer that is costly to create (context, llvmpipe's shader JIT, buffers) and
/// that the process-wide cache keeps when a renderer is destroyed.
struct GlContext {
  OSMesaContext ctx = nullptr;
  std::unique_ptr<unsigned char[]> rgba;  // what OSMesa is bound to (W×H×4); read-back scratch
  int width = 0, height = 0;              // the image size W×H
  cv::Size bound;                         // the size the buffer is bound with (≤ W×H)
  std::thread::id thread;                 // the thread it was last made current in
  ModelPtr model;                         // the render model con was made for (null: none)
  mjrContext con;

  void MakeCurrent() {
    // Only another renderer's context can have replaced it.
    if (OSMesaGetCurrentContext() != ctx) Bind(bound);
  }
  /// Binds the buffer with `size` (Mesa reallocates its colour and depth buffers when the size
  /// changes).
  void Bind(cv::Size size) {
    if (!OSMesaMakeCurrent(ctx, rgba.get(), GL_UNSIGNED_BYTE, size.width, size.height)) {
      throw std::runtime_error("OSMesaMakeCurrent failed");
    }
    bound = size;
    thread = std::this_thread::get_id();
  }
  void FreeMujoco() {
    if (!model) return;
    MakeCurrent();
    mjr_freeContext(&con);
    model.reset();
  }
  ~GlContext() {
    if (!ctx) return;
    FreeMujoco();
    OSMesaDestroyContext(ctx);  // also unbinds it when current
  }
};

/// Released render contexts, newest first (see OffscreenRenderer's header doc). A context is
/// only handed to the thread it was last current in: it may still be current there, and
/// unbinding it first would make Mesa copy its whole colour buffer out (a release flush).
/// Entries of a thread that has ended stay until the process ends.
class ContextCache {
 public:
  using Entry = std::unique_ptr<GlContext>;
  static constexpr size_t kCapacityPerThread = 2;

  /// The newest context of this thread with this size, preferring one whose mjrContext was
  /// made for a model equal to `m`; null when there is none.
  Entry Take(int width, int height, const mjModel* m) {
    std::lock_guard<std::mutex> lock(mutex_);
    auto fits = [&](const Entry& e) {
      return e->thread == std::this_thread::get_id() && e->width == width && e->height == height;
    };
    auto it = std::find_if(entries_.begin(), entries_.end(), [&](const Entry& e) {
      return fits(e) && e->model && SameModel(e->model.get(), m);
    });
    if (it == entries_.end()) it = std::find_if(entries_.begin(), entries_.end(), fits);
    if (it == entries_.end()) return nullptr;
    Entry e = std::move(*it);
    entries_.erase(it);
    return e;
  }

  /// Keeps `e`; destroys the oldest context of its thread beyond the capacity (when that is
  /// this thread: another thread's context must not be made current here).
  void Put(Entry e) {
    std::vector<Entry> evicted;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      const std::thread::id owner = e->thread;
      entries_.push_front(std::move(e));
      size_t count = 0;
      for (auto it = entries_.begin(); it != entries_.end();) {
        if ((*it)->thread == owner && ++count > kCapacityPerThread &&
            owner == std::this_thread::get_id()) {
          evicted.push_back(std::move(*it));
          it = entries_.erase(it);
        } else {
          ++it;
        }
      }
    }
    // Destroyed outside the lock (it makes each context current once more).
  }

  /// Destroys this thread's cached contexts.
  void Clear() {
    std::vector<Entry> mine;
    std::lock_guard<std::mutex> lock(mutex_);
    for (auto it = entries_.begin(); it != entries_.end();) {
      if ((*it)->thread == std::this_thread::get_id()) {
        mine.push_back(std::move(*it));
        it = entries_.erase(it);
      } else {
        ++it;
      }
    }
  }

 private:
  std::mutex mutex_;
  std::deque<Entry> entries_;
};

/// Never destroyed: cached contexts live until the process ends (destroying OSMesa contexts
/// during static destruction could run after Mesa's own exit handlers).
ContextCache& Cache() {
  static ContextCache* cache = new ContextCache;
  return *cache;
}

/// Pose of MuJoCo camera `cam` in W at the kinematics of `d` (MuJoCo camera axes: x right,
/// y up, looking along −z).
struct CameraInW {
  Vec3 p_W;
  Mat3 R_WCam;
};
CameraInW CameraPoseW(const mjData* d, int cam) {
  return {Vec3(d->cam_xpos[3 * cam], d->cam_xpos[3 * cam + 1], d->cam_xpos[3 * cam + 2]),
          Eigen::Map<const Eigen::Matrix<mjtNum, 3, 3, Eigen::RowMajor>>(d->cam_xmat + 9 * cam)};
}

/// The drawn geoms that reach above the shadow receivers (kShadowReceiverTop), each as world
/// points whose convex hull contains it (planar_shadow.hpp); planes and height fields receive.
std::vector<std::vector<Vec3>> ShadowCasters(const mjModel* m, const mjData* d,
                                             const mjvScene& scn) {
  std::vector<std::vector<Vec3>> casters;
  for (int i = 0; i < scn.ngeom; ++i) {
    const mjvGeom& vg = scn.geoms[i];
    if (vg.objtype != mjOBJ_GEOM) continue;
    const int g = vg.objid;
    const Vec3 size(m->geom_size[3 * g], m->geom_size[3 * g + 1], m->geom_size[3 * g + 2]);
    std::vector<Vec3> pts;
    const int type = m->geom_type[g];
    if (type == mjGEOM_MESH) {
      const int mesh = m->geom_dataid[g];
      const float* v = m->mesh_vert + 3 * m->mesh_vertadr[mesh];
      for (int k = 0; k < m->mesh_vertnum[mesh]; ++k)
        pts.emplace_back(v[3 * k], v[3 * k + 1], v[3 * k + 2]);
    } else {
      static const std::array<std::pair<int, ConvexShape>, 5> kShapes{{
          {mjGEOM_BOX, ConvexShape::kBox},
          {mjGEOM_SPHERE, ConvexShape::kSphere},
          {mjGEOM_ELLIPSOID, ConvexShape::kEllipsoid},
          {mjGEOM_CYLINDER, ConvexShape::kCylinder},
          {mjGEOM_CAPSULE, ConvexShape::kCapsule},
      }};
      const auto it = std::find_if(kShapes.begin(), kShapes.end(),
                                   [type](const auto& e) { return e.first == type; });
      if (it == kShapes.end()) continue;  // planes, height fields: receivers
      pts = HullPoints(it->second, size);
    }
    const Eigen::Map<const Eigen::Matrix<mjtNum, 3, 3, Eigen::RowMajor>> R(d->geom_xmat + 9 * g);
    const Vec3 c(d->geom_xpos[3 * g], d->geom_xpos[3 * g + 1], d->geom_xpos[3 * g + 2]);
    double top = -1e300;
    for (Vec3& p : pts) {
      p = c + R * p;
      top = std::max(top, p.z());
    }
    if (top > kShadowReceiverTop) casters.push_back(std::move(pts));
  }
  return casters;
}

}  // namespace

struct OffscreenRenderer::Gl {
  Gl() { mjv_defaultScene(&scn); }
  ~Gl() { mjv_freeScene(&scn); }
  Gl(const Gl&) = delete;
  Gl& operator=(const Gl&) = delete;

  std::unique_ptr<GlContext> gc;  // OSMesa context, its buffer and mjrContext
  ModelPtr model;                 // render copy of the model (fovy, lighting, buffers)
  DataPtr data;                   // scratch kinematics copied from the plant
  mjvScene scn;                   // per renderer (made in µs; no GL state)
  mjvCamera cam;
  mjvOption opt;
  mjrRect viewport{0, 0, 0, 0};
  int ground_geom = -1;         // the plane treated as uniform background when cropping
  bool planar_shadows = false;  // RenderOptions::shadows with ShadowMethod::kPlanar
  mjvGLCamera camera[2];        // the scene's cameras as mjv_updateScene made them
};

OffscreenRenderer::OffscreenRenderer(const mjModel* m, int camera_id, const CameraIntrinsics& K,
                                     const RenderOptions& options)
    : gl_(std::make_unique<Gl>()),
      K_(K),
      camera_id_(camera_id),
      model_light_scale_(options.model_light_scale),
      light_change_amplitude_(options.light_change_amplitude),
      light_change_period_s_(options.light_change_period_s) {
  if (K.width_px <= 0 || K.height_px <= 0) throw std::invalid_argument("camera size must be > 0");
  const int W = K.width_px, H = K.height_px;

  // Render copy of the model: the camera's fovy from the intrinsics, buffers, quality, lights.
  InstallMujocoErrorHandlers();
  gl_->model.reset(mj_copyModel(nullptr, m));
  mjModel* rm = gl_->model.get();
  rm->cam_fovy[camera_id] = K.fovy_rad() * 180.0 / M_PI;
  rm->vis.global.offwidth = W;
  rm->vis.global.offheight = H;
  rm->vis.quality.offsamples = options.multisamples;
  for (int i = 0; i < 3; ++i) {
    if (!std::isnan(options.ambient)) rm->vis.headlight.ambient[i] = options.ambient;
    rm->vis.headlight.ambient[i] =
        static_cast<float>(rm->vis.headlight.ambient[i] * options.light_scale);
    rm->vis.headlight.diffuse[i] =
        static_cast<float>(rm->vis.headlight.diffuse[i] * options.light_scale);
  }
  if (!std::isnan(options.sun_elevation_deg) || !std::isnan(options.sun_azimuth_deg)) {
    // W is x north, y west, z up: the sun at azimuth a (from north towards east) and elevation
    // e lies along (cos e cos a, −cos e sin a, sin e); its light travels the opposite way. An
    // angle not given keeps the model's.
    int suns = 0;
    for (int i = 0; i < rm->nlight; ++i) {
      if (!rm->light_directional[i]) continue;
      mjtNum* dir = rm->light_dir + 3 * i;
      const Vec3 sun = -Vec3(dir[0], dir[1], dir[2]).normalized();
      const double e = std::isnan(options.sun_elevation_deg)
                           ? std::asin(sun.z())
                           : options.sun_elevation_deg * M_PI / 180.0;
      const double a = std::isnan(options.sun_azimuth_deg) ? std::atan2(-sun.y(), sun.x())
                                                           : options.sun_azimuth_deg * M_PI / 180.0;
      const Vec3 travel = -Vec3(std::cos(e) * std::cos(a), -std::cos(e) * std::sin(a), std::sin(e));
      for (int k = 0; k < 3; ++k) dir[k] = travel[k];
      ++suns;
    }
    if (suns == 0) throw std::invalid_argument("a sun direction needs a directional model light");
  }
  gl_->data.reset(mj_makeData(rm));
  // Drawing into the OSMesa buffer itself (the window framebuffer, no multisampling) never
  // touches MuJoCo's off-screen buffer: a 1×1 one saves allocating 8 bytes per pixel for it.
  const bool want_window = options.multisamples == 0;
  if (want_window) rm->vis.global.offwidth = rm->vis.global.offheight = 1;

  // The OSMesa context bound to a W×H RGBA buffer, before mjr_makeContext (src/README.md):
  // a released one of this size from the cache, else a new one bound with the whole image
  // (Render rebinds it only rarely: ChooseBinding).
  ApplyRenderThreads(options, static_cast<long>(W) * H);
  gl_->gc = Cache().Take(W, H, rm);
  reused_context_ = gl_->gc != nullptr;
  if (!gl_->gc) {
    gl_->gc = std::make_unique<GlContext>();
    GlContext& gc = *gl_->gc;
    gc.ctx = OSMesaCreateContextExt(OSMESA_RGBA, 24, 8, 0, nullptr);
    if (!gc.ctx) throw std::runtime_error("OSMesaCreateContextExt failed");
    gc.width = W, gc.height = H;
    gc.bound = cv::Size(W, H);
    // Left uninitialised: OSMesa writes it only on glFlush/glFinish (which Render avoids) and
    // when another context is made current.
    gc.rgba.reset(new unsigned char[static_cast<size_t>(W) * H * 4]);
  }
  GlContext& gc = *gl_->gc;
  gc.MakeCurrent();
  OSMesaPixelStore(OSMESA_Y_UP, 0);

  // MuJoCo render context: the cached one when it was made for an identical render model.
  reused_mujoco_ = gc.model && SameModel(gc.model.get(), rm);
  if (!reused_mujoco_) {
    gc.FreeMujoco();
    mjr_defaultContext(&gc.con);
    mjr_makeContext(rm, &gc.con, mjFONTSCALE_100);
    if (want_window && !gc.con.windowAvailable) {
      // No window framebuffer after all: MuJoCo's off-screen buffer at the image size.
      mjr_freeContext(&gc.con);
      rm->vis.global.offwidth = W;
      rm->vis.global.offheight = H;
      mjr_makeContext(rm, &gc.con, mjFONTSCALE_100);
    }
    gc.model.reset(mj_copyModel(nullptr, rm));
  }

  // Texture filtering, set on every construction (a reused mjrContext keeps the last
  // renderer's): point sampling unless smooth_textures asks for MuJoCo's trilinear mipmaps.
  const GLint min_filter = options.smooth_textures ? GL_LINEAR_MIPMAP_LINEAR : GL_NEAREST;
  const GLint mag_filter = options.smooth_textures ? GL_LINEAR : GL_NEAREST;
  for (int i = 0; i < gc.con.ntexture; ++i) {
    if (gc.con.textureType[i] != mjTEXTURE_2D) continue;
    glBindTexture(GL_TEXTURE_2D, gc.con.texture[i]);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, min_filter);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, mag_filter);
  }
  glBindTexture(GL_TEXTURE_2D, 0);

  // MuJoCo visualisation state: fixed camera, airframe (group 3) hidden, costly effects off.
  mjv_defaultCamera(&gl_->cam);
  mjv_defaultOption(&gl_->opt);
  mjv_makeScene(rm, &gl_->scn, 100);
  gl_->cam.type = mjCAMERA_FIXED;
  gl_->cam.fixedcamid = camera_id;
  if (options.draw_airframe) gl_->opt.geomgroup[3] = 1;
  // Shadows come only from the model's lights that cast them (not the headlight).
  bool casting_light = false;
  for (int i = 0; i < rm->nlight; ++i) casting_light |= rm->light_castshadow[i] != 0;
  gl_->planar_shadows =
      options.shadows && casting_light && options.shadow_method == ShadowMethod::kPlanar;
  if (gl_->planar_shadows && !want_window) {
    throw std::invalid_argument(
        "planar shadows need the window framebuffer: multisamples 0 (or the shadow_map method)");
  }
  gl_->scn.flags[mjRND_SHADOW] = options.shadows && !gl_->planar_shadows;
  gl_->scn.flags[mjRND_REFLECTION] = options.reflections;
  gl_->scn.flags[mjRND_SKYBOX] = 0;
  gl_->scn.flags[mjRND_HAZE] = 0;
  gl_->scn.flags[mjRND_FOG] = 0;
  // Draw into the OSMesa buffer itself (the "window" framebuffer) when multisampling is off;
  // MSAA needs MuJoCo's off-screen buffer and a read-back.
  mjr_setBuffer(want_window && gc.con.windowAvailable ? mjFB_WINDOW : mjFB_OFFSCREEN, &gc.con);
  gl_->viewport = {0, 0, W, H};

  // Cropping needs the plain lighting model (uniform ground: the headlight alone, no model
  // light, no texture on the ground) and the window framebuffer, and a single ground plane;
  // any other plane would be background we cannot predict. Without model lights there are no
  // shadows (the headlight casts none); the drawn airframe's would fall outside the window.
  crop_ = options.crop_to_content && !options.reflections && !options.draw_airframe &&
          rm->nlight == 0 && gc.con.currentBuffer == mjFB_WINDOW;
  for (int g = 0; g < rm->ngeom; ++g) {
    if (rm->geom_type[g] != mjGEOM_PLANE) continue;
    if (gl_->ground_geom >= 0) crop_ = false;
    gl_->ground_geom = g;
    const int mat = rm->geom_matid[g];
    if (mat >= 0 && rm->mat_texid[mat] >= 0) crop_ = false;
  }

  // Principal-point offset, distortion, non-square pixels: output pixel → ideal pixel.
  remap_ = K.needs_remap();
  if (remap_) {
    // The ideal image MuJoCo renders: centred, square pixels of the configured height.
    CameraIntrinsics ideal = K;
    ideal.principal_offset_col_px = ideal.principal_offset_row_px = 0;
    ideal.pixel_size_m = ideal.pixel_height_m = K.pixel_h();
    map1_.create(H, W, CV_32FC1);
    map2_.create(H, W, CV_32FC1);
    for (int r = 0; r < H; ++r) {
      for (int c = 0; c < W; ++c) {
        const Vec2 xd((c - K.cx_px()) / K.fx_px(), (r - K.cy_px()) / K.fy_px());
        const Vec2 xn = K.has_distortion() ? Undistort(K, xd) : xd;
        map1_.at<float>(r, c) = static_cast<float>(ideal.cx_px() + ideal.fx_px() * xn.x());
        map2_.at<float>(r, c) = static_cast<float>(ideal.cy_px() + ideal.fy_px() * xn.y());
      }
    }
  }
  gray_ideal_.create(H, W, CV_8UC1);
  frame_.index = -1;
}

std::string OffscreenRenderer::threads_in_effect() { return g_threads_in_effect; }

void OffscreenRenderer::SetStrictRenderThreads(bool strict) { g_threads_strict = strict; }

void OffscreenRenderer::ReleaseCachedContexts() { Cache().Clear(); }

cv::Size OffscreenRenderer::buffer_size() const { return gl_->gc->bound; }

OffscreenRenderer::~OffscreenRenderer() {
  // The context (and its mjrContext) for the next renderer of this size in this thread.
  if (gl_->gc) Cache().Put(std::move(gl_->gc));
}

void OffscreenRenderer::SetBodyPose(int body, const BodyPose& pose) {
  ibvs::SetBodyPose(gl_->model.get(), body, pose);
}

const CameraFrame& OffscreenRenderer::Render(const mjData* d) {
  const mjModel* rm = gl_->model.get();
  mjData* rd = gl_->data.get();
  // Kinematics of the plant's state in the scratch data (the plant's mjData stays untouched).
  mju_copy(rd->qpos, d->qpos, rm->nq);
  rd->time = d->time;
  mj_kinematics(rm, rd);
  mj_camlight(rm, rd);

  // The window to rasterise: the content's bounding box, or everything.
  const int W = K_.width_px, H = K_.height_px;
  window_ = cv::Rect(0, 0, W, H);
  if (crop_ && ContentWindow(&window_)) {
    if (window_.empty()) window_ = cv::Rect(W / 2, H / 2, 1, 1);  // only ground in view
  } else {
    window_ = cv::Rect(0, 0, W, H);
  }
  const bool cropped = window_.area() < static_cast<long>(W) * H;

  // Draw the window into the top-left corner of the OSMesa buffer (or the whole image into
  // MuJoCo's off-screen buffer). Mesa's viewport transform places it at the same pixel
  // coordinates whatever the buffer size, so the pixels are those of a window-sized buffer.
  GlContext& gc = *gl_->gc;
  mjrContext& con = gc.con;
  gc.MakeCurrent();
  if (con.currentBuffer == mjFB_WINDOW) ChooseBinding();  // (the off-screen buffer is W×H)
  mjv_updateScene(rm, rd, &gl_->opt, nullptr, &gl_->cam, mjCAT_ALL, &gl_->scn);
  // Opaque geoms are drawn in scene order: the ground plane last lets the depth test reject
  // its fragments under the target instead of shading them first (the same image).
  std::stable_partition(gl_->scn.geoms, gl_->scn.geoms + gl_->scn.ngeom,
                        [](const mjvGeom& g) { return g.type != mjGEOM_PLANE; });
  // The model lights' intensity at this instant (RenderOptions::model_light_scale).
  const double light =
      model_light_scale_ *
      (1.0 + light_change_amplitude_ * std::sin(2.0 * M_PI * d->time / light_change_period_s_));
  if (light != 1.0) {
    for (int l = 0; l < gl_->scn.nlight; ++l) {
      mjvLight& vl = gl_->scn.lights[l];
      if (vl.headlight) continue;
      for (int k = 0; k < 3; ++k) {
        vl.diffuse[k] = static_cast<float>(vl.diffuse[k] * light);
        vl.specular[k] = static_cast<float>(vl.specular[k] * light);
      }
    }
  }
  std::copy(gl_->scn.camera, gl_->scn.camera + 2, gl_->camera);
  const bool to_window = con.currentBuffer == mjFB_WINDOW;
  if (to_window) {
    DrawWindow(window_, gray_ideal_(window_));
    if (cropped) {
      // Outside the window the image is the uniform ground: refill only what the previous
      // frames wrote there (everything when the level changes).
      const uchar level = GroundLevel(gray_ideal_, window_);
      const cv::Rect all(0, 0, W, H);
      FillOutside(gray_ideal_, level == ground_level_ ? dirty_ : all, window_, level);
      ground_level_ = level;
    }
    dirty_ = window_;
    if (gl_->planar_shadows) ApplyPlanarShadows();
  } else {
    std::vector<unsigned char> rgb(static_cast<size_t>(K_.width_px) * K_.height_px * 3);
    mjr_render(gl_->viewport, &gl_->scn, &con);
    mjr_readPixels(rgb.data(), nullptr, gl_->viewport, &con);
    cv::Mat rgb_up(K_.height_px, K_.width_px, CV_8UC3, rgb.data());
    cv::Mat flipped;
    cv::flip(rgb_up, flipped, 0);  // GL rows are bottom-up
    cv::cvtColor(flipped, gray_ideal_, cv::COLOR_RGB2GRAY);
  }

  // Principal-point offset and distortion (identity by default: no copy).
  if (remap_) {
    cv::remap(gray_ideal_, frame_.gray, map1_, map2_, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  } else {
    frame_.gray = gray_ideal_;
  }

  // Timestamp and the true camera pose (MuJoCo camera axes → C) at this render.
  ++frame_.index;
  frame_.t_s = d->time;
  frame_.exposure_start_s = frame_.exposure_end_s = d->time;
  const CameraInW cam = CameraPoseW(rd, camera_id_);
  frame_.R_NC = RotationNBFromWF(cam.R_WCam);
  frame_.p_NC_N = PositionNFromW(cam.p_W);
  return frame_;
}

void OffscreenRenderer::DrawWindow(const cv::Rect& w, cv::Mat dst) {
  GlContext& gc = *gl_->gc;
  const int W = K_.width_px, H = K_.height_px;
  const bool whole = w.area() == static_cast<long>(W) * H;
  for (int i = 0; i < 2; ++i) {
    mjvGLCamera& c = gl_->scn.camera[i];
    c = gl_->camera[i];
    if (whole) continue;
    // Off-centre sub-frustum: the near-plane rectangle of the window's pixels.
    const double top = c.frustum_top, pix = (top - c.frustum_bottom) / H;
    const double left = c.frustum_center - 0.5 * W * pix;
    c.frustum_top = static_cast<float>(top - w.y * pix);
    c.frustum_bottom = static_cast<float>(top - (w.y + w.height) * pix);
    c.frustum_center = static_cast<float>(left + (w.x + 0.5 * w.width) * pix);
  }
  const mjrRect viewport{0, gc.bound.height - w.height, w.width, w.height};
  mjr_render(viewport, &gl_->scn, &gc.con);
  // Read back only the window, top row first (GL rows are bottom-up): glFinish would make
  // OSMesa copy its whole colour buffer into ours instead.
  glPixelStorei(GL_PACK_INVERT_MESA, GL_TRUE);
  glReadPixels(viewport.left, viewport.bottom, viewport.width, viewport.height, GL_RGBA,
               GL_UNSIGNED_BYTE, gc.rgba.get());
  glPixelStorei(GL_PACK_INVERT_MESA, GL_FALSE);
  const cv::Mat rgba(w.height, w.width, CV_8UC4, gc.rgba.get());
  cv::cvtColor(rgba, dst, cv::COLOR_RGBA2GRAY);
}

void OffscreenRenderer::ApplyPlanarShadows() {
  const mjModel* rm = gl_->model.get();
  const mjData* rd = gl_->data.get();
  mjvScene& scn = gl_->scn;
  const int W = K_.width_px, H = K_.height_px;
  if (window_.area() != static_cast<long>(W) * H) {
    throw std::logic_error("planar shadows need the whole frame rendered (no cropping)");
  }

  const std::vector<std::vector<Vec3>> casters = ShadowCasters(rm, rd, scn);

  // Each shadow polygon on z_W = 0, clipped to the camera's near plane and to the image (plus
  // a margin), in the ideal image (MuJoCo camera axes: x right, y up, looking along −z).
  const auto [cam_p, R_WCam] = CameraPoseW(rd, camera_id_);
  const double f = K_.fy_px(), cx = 0.5 * (W - 1), cy = 0.5 * (H - 1);
  const double near = gl_->camera[0].frustum_near, far = gl_->camera[0].frustum_far;
  constexpr double kMargin = 2.0;  // px
  const std::array<std::pair<Vec3, double>, 5> view{{
      {Vec3(0, 0, -1), -near},                      // depth = −z ≥ near
      {Vec3(f, 0, -(cx + kMargin)), 0.0},           // col ≥ −margin
      {Vec3(-f, 0, -(W - 1 + kMargin - cx)), 0.0},  // col ≤ W − 1 + margin
      {Vec3(0, -f, -(cy + kMargin)), 0.0},          // row ≥ −margin
      {Vec3(0, f, -(H - 1 + kMargin - cy)), 0.0},   // row ≤ H − 1 + margin
  }};
  struct Polygon {
    int light_bit;
    std::vector<cv::Point2d> px;
  };
  std::vector<Polygon> polygons;
  std::array<int, 8> lights{};  // scene light index of each bit
  int nbits = 0;
  for (int l = 0; l < scn.nlight && nbits < 8; ++l) {
    const mjvLight& vl = scn.lights[l];
    if (!vl.castshadow || vl.headlight) continue;
    ShadowLight light;
    light.directional = vl.directional;
    light.position_W = Vec3(vl.pos[0], vl.pos[1], vl.pos[2]);
    light.direction_W = Vec3(vl.dir[0], vl.dir[1], vl.dir[2]);
    lights[nbits] = l;
    for (const std::vector<Vec3>& pts : casters) {
      std::vector<Vec3> poly;
      for (const Vec2& q : ShadowOnPlane(pts, light, 0.0)) {
        poly.push_back(R_WCam.transpose() * (Vec3(q.x(), q.y(), 0.0) - cam_p));
      }
      for (const auto& [n, d] : view) poly = ClipPolygon(poly, n, d);
      if (poly.size() < 3) continue;
      Polygon out{1 << nbits, {}};
      for (const Vec3& p : poly)
        out.px.emplace_back(cx + f * p.x() / -p.z(), cy - f * p.y() / -p.z());
      polygons.push_back(std::move(out));
    }
    ++nbits;
  }
  if (polygons.empty()) return;

  // The pixels each light's polygons cover (a bit per light) within their bounding box.
  double c0 = 1e300, c1 = -1e300, r0 = 1e300, r1 = -1e300;
  for (const Polygon& p : polygons) {
    for (const cv::Point2d& q : p.px) {
      c0 = std::min(c0, q.x), c1 = std::max(c1, q.x), r0 = std::min(r0, q.y),
      r1 = std::max(r1, q.y);
    }
  }
  const cv::Rect box =
      cv::Rect(
          cv::Point(static_cast<int>(std::floor(c0)), static_cast<int>(std::floor(r0))),
          cv::Point(static_cast<int>(std::ceil(c1)) + 1, static_cast<int>(std::ceil(r1)) + 1)) &
      cv::Rect(0, 0, W, H);
  if (box.empty()) return;
  cv::Mat mask(box.size(), CV_8UC1, cv::Scalar(0)), one(box.size(), CV_8UC1);
  constexpr int kShift = 8;  // sub-pixel bits of cv::fillConvexPoly
  for (int bit = 1; bit < (1 << nbits); bit <<= 1) {
    one.setTo(0);
    bool any = false;
    for (const Polygon& p : polygons) {
      if (p.light_bit != bit) continue;
      std::vector<cv::Point> pts;
      for (const cv::Point2d& q : p.px) {
        pts.emplace_back(static_cast<int>(std::lround((q.x - box.x) * (1 << kShift))),
                         static_cast<int>(std::lround((q.y - box.y) * (1 << kShift))));
      }
      cv::fillConvexPoly(one, pts, cv::Scalar(255), cv::LINE_8, kShift);
      any = true;
    }
    if (any) cv::bitwise_or(mask, cv::Scalar(bit), mask, one);
  }

  // Only pixels whose visible surface lies on the receivers (not nearer than the plane
  // z_W = kShadowReceiverTop along their ray) are in shadow; depth from the frame's own depth
  // buffer (GL rows bottom-up; window depth → eye depth through glFrustum's near and far).
  GlContext& gc = *gl_->gc;
  std::vector<float> depth(static_cast<size_t>(box.area()));
  glReadPixels(box.x, gc.bound.height - box.y - box.height, box.width, box.height,
               GL_DEPTH_COMPONENT, GL_FLOAT, depth.data());
  for (int r = 0; r < box.height; ++r) {
    uchar* m = mask.ptr<uchar>(r);
    const float* z = depth.data() + static_cast<size_t>(box.height - 1 - r) * box.width;
    for (int c = 0; c < box.width; ++c) {
      if (!m[c]) continue;
      const Vec3 ray = R_WCam * Vec3((box.x + c - cx) / f, -(box.y + r - cy) / f, -1.0);
      const double t = (kShadowReceiverTop - cam_p.z()) / ray.z();  // eye depth of the plane
      const double ndc = 2.0 * z[c] - 1.0;
      const double surface = 2.0 * far * near / ((far + near) - ndc * (far - near));
      if (!(ray.z() < 0 && t > 0 && surface >= t)) m[c] = 0;
    }
  }

  // Re-render each combination of shadowing lights with those lights' direct light off.
  std::array<bool, 256> present{};
  for (int r = 0; r < box.height; ++r) {
    const uchar* m = mask.ptr<uchar>(r);
    for (int c = 0; c < box.width; ++c) present[m[c]] = true;
  }
  cv::Mat shadowed, where;
  for (int code = 1; code < 256; ++code) {
    if (!present[code]) continue;
    cv::compare(mask, code, where, cv::CMP_EQ);
    const cv::Rect sub = cv::boundingRect(where);
    std::array<mjvLight, 8> saved;
    for (int b = 0; b < nbits; ++b) {
      if (!(code & (1 << b))) continue;
      mjvLight& vl = scn.lights[lights[b]];
      saved[b] = vl;
      std::fill(vl.diffuse, vl.diffuse + 3, 0.0f);
      std::fill(vl.specular, vl.specular + 3, 0.0f);
    }
    shadowed.create(sub.size(), CV_8UC1);
    DrawWindow(sub + box.tl(), shadowed);
    shadowed.copyTo(gray_ideal_(sub + box.tl()), where(sub));
    for (int b = 0; b < nbits; ++b) {
      if (code & (1 << b)) scn.lights[lights[b]] = saved[b];
    }
  }
}

void OffscreenRenderer::ChooseBinding() {
  // The buffer is bound with the whole image, so that a window that changes size every frame
  // (a descent) never makes Mesa reallocate; MuJoCo's scissored clear of a window smaller than
  // the buffer is then drawn as a quad. Once the largest window of the last kSettleFrames
  // frames has stayed the same for kSettleFrames (a hover, also one whose window flickers by a
  // pixel), the buffer is bound with exactly that window (one reallocation): the clear of a
  // window of that size is then a whole-buffer clear, ≈ 3× cheaper. A window that grows out
  // of it rebinds the whole image. At most two reallocations per kMinFramesBetweenSettles
  // frames, whatever the window does.
  GlContext& gc = *gl_->gc;
  const cv::Size ws = window_.size();
  recent_windows_[frames_rendered_++ % kSettleFrames] = ws;
  cv::Size envelope;
  for (const cv::Size& s : recent_windows_) {
    envelope = cv::Size(std::max(envelope.width, s.width), std::max(envelope.height, s.height));
  }
  stable_frames_ = envelope == last_envelope_ ? stable_frames_ + 1 : 0;
  last_envelope_ = envelope;
  ++frames_since_settle_;
  if (ws.width > gc.bound.width || ws.height > gc.bound.height) {
    gc.Bind(cv::Size(gc.width, gc.height));
  } else if (envelope != gc.bound && stable_frames_ >= kSettleFrames &&
             frames_since_settle_ >= kMinFramesBetweenSettles) {
    gc.Bind(envelope);
    frames_since_settle_ = 0;
  }
}

bool OffscreenRenderer::ContentWindow(cv::Rect* window) const {
  const mjModel* rm = gl_->model.get();
  const mjData* rd = gl_->data.get();
  // MuJoCo camera axes: x right, y up, looking along −z; the ideal image has square pixels.
  const auto [cam_p, R_WCam] = CameraPoseW(rd, camera_id_);
  const double f = K_.fy_px(), cx = 0.5 * (K_.width_px - 1), cy = 0.5 * (K_.height_px - 1);
  const double near = rm->vis.map.znear * rm->stat.extent;
  double c_min = 1e300, c_max = -1e300, r_min = 1e300, r_max = -1e300;
  bool any = false;
  for (int g = 0; g < rm->ngeom; ++g) {
    if (g == gl_->ground_geom ||
        !gl_->opt.geomgroup[std::clamp(rm->geom_group[g], 0, mjNGROUP - 1)]) {
      continue;
    }
    if (rm->geom_rgba[4 * g + 3] == 0) continue;  // invisible
    // Half-extents of an oriented box around the geom (its bounding sphere for other shapes).
    const mjtNum* sz = rm->geom_size + 3 * g;
    Vec3 half = Vec3::Constant(rm->geom_rbound[g]);
    if (rm->geom_type[g] == mjGEOM_BOX) half = Vec3(sz[0], sz[1], sz[2]);
    if (rm->geom_type[g] == mjGEOM_CYLINDER) half = Vec3(sz[0], sz[0], sz[1]);
    const Eigen::Map<const Eigen::Matrix<mjtNum, 3, 3, Eigen::RowMajor>> R(rd->geom_xmat + 9 * g);
    const Vec3 c(rd->geom_xpos[3 * g], rd->geom_xpos[3 * g + 1], rd->geom_xpos[3 * g + 2]);
    for (int k = 0; k < 8; ++k) {
      const Vec3 corner = c + R * Vec3((k & 1 ? 1 : -1) * half.x(), (k & 2 ? 1 : -1) * half.y(),
                                       (k & 4 ? 1 : -1) * half.z());
      const Vec3 q = R_WCam.transpose() * (corner - cam_p);
      const double depth = -q.z();
      if (depth <= near) return false;  // reaches behind the near plane: render everything
      const double col = cx + f * q.x() / depth, row = cy - f * q.y() / depth;
      c_min = std::min(c_min, col), c_max = std::max(c_max, col);
      r_min = std::min(r_min, row), r_max = std::max(r_max, row);
      any = true;
    }
  }
  // Expand by a margin of ground pixels (also used to sample the ground colour) and clip.
  constexpr int kMargin = 3;
  const cv::Rect image(0, 0, K_.width_px, K_.height_px);
  if (!any || c_max < 0 || r_max < 0 || c_min > K_.width_px || r_min > K_.height_px) {
    *window = cv::Rect();
    return true;
  }
  const int c0 = static_cast<int>(std::floor(std::max(c_min, -1e6))) - kMargin;
  const int r0 = static_cast<int>(std::floor(std::max(r_min, -1e6))) - kMargin;
  const int c1 = static_cast<int>(std::ceil(std::min(c_max, 1e6))) + kMargin + 1;
  const int r1 = static_cast<int>(std::ceil(std::min(r_max, 1e6))) + kMargin + 1;
  *window = cv::Rect(c0, r0, c1 - c0, r1 - r0) & image;
  return true;
}

uchar OffscreenRenderer::GroundLevel(const cv::Mat& gray, const cv::Rect& w) {
  // A pixel of the window's margin on a side that was not clipped by the image border; the
  // margin lies outside every geom's bounding box, so it shows the ground.
  if (w.y > 0) return gray.at<uchar>(w.y, w.x + w.width / 2);
  if (w.x > 0) return gray.at<uchar>(w.y + w.height / 2, w.x);
  if (w.y + w.height < gray.rows) return gray.at<uchar>(w.y + w.height - 1, w.x + w.width / 2);
  return gray.at<uchar>(w.y + w.height / 2, w.x + w.width - 1);
}

void OffscreenRenderer::FillOutside(cv::Mat& gray, const cv::Rect& region, const cv::Rect& w,
                                    uchar level) {
  // Four bands of `region` around w: above, below, left and right of it.
  const int x0 = region.x, x1 = region.x + region.width;
  const int y0 = region.y, y1 = region.y + region.height;
  const int wy0 = std::clamp(w.y, y0, y1), wy1 = std::clamp(w.y + w.height, wy0, y1);
  const int wx0 = std::clamp(w.x, x0, x1), wx1 = std::clamp(w.x + w.width, wx0, x1);
  gray(cv::Rect(x0, y0, x1 - x0, wy0 - y0)).setTo(level);
  gray(cv::Rect(x0, wy1, x1 - x0, y1 - wy1)).setTo(level);
  gray(cv::Rect(x0, wy0, wx0 - x0, wy1 - wy0)).setTo(level);
  gray(cv::Rect(wx1, wy0, x1 - wx1, wy1 - wy0)).setTo(level);
}

}  // namespace ibvs
