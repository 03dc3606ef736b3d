#include "sensing/renderer.hpp"

#include <GL/osmesa.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <mutex>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <vector>

namespace ibvs {
namespace {

// LP_NUM_THREADS chosen by the first renderer of the process (Mesa reads it only once).
std::once_flag g_threads_once;
std::string g_threads_in_effect;

void ApplyRenderThreads(const RenderOptions& o, long pixels) {
  std::call_once(g_threads_once, [&] {
    const char* env = std::getenv("LP_NUM_THREADS");
    if (o.threads >= 0) {
      g_threads_in_effect = std::to_string(o.threads);
    } else if (env) {
      g_threads_in_effect = env;
    } else if (pixels <= RenderOptions::kAutoThreadsMaxPixels) {
      g_threads_in_effect = "0";
    }
    if (!g_threads_in_effect.empty()) setenv("LP_NUM_THREADS", g_threads_in_effect.c_str(), 1);
  });
}

}  // namespace

struct OffscreenRenderer::Gl {
  OSMesaContext ctx = nullptr;
  std::vector<unsigned char> rgba;  // OSMesa colour buffer, row 0 = top of the image
  ModelPtr model;                   // render copy of the model (fovy, lighting, buffers)
  DataPtr data;                     // scratch kinematics copied from the plant
  mjvScene scn;
  mjvCamera cam;
  mjvOption opt;
  mjrContext con;
  mjrRect viewport{0, 0, 0, 0};
  int ground_geom = -1;  // the plane treated as uniform background when cropping
  cv::Size bound_size;   // size the OSMesa buffer is bound with (the largest window so far)
};

OffscreenRenderer::OffscreenRenderer(const mjModel* m, int camera_id, const CameraIntrinsics& K,
                                     const RenderOptions& options)
    : gl_(std::make_unique<Gl>()), K_(K), camera_id_(camera_id) {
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
    rm->vis.headlight.ambient[i] =
        static_cast<float>(rm->vis.headlight.ambient[i] * options.light_scale);
    rm->vis.headlight.diffuse[i] =
        static_cast<float>(rm->vis.headlight.diffuse[i] * options.light_scale);
  }
  gl_->data.reset(mj_makeData(rm));

  // OSMesa context current on our own RGBA buffer, before mjr_makeContext (DESIGN.md §5).
  ApplyRenderThreads(options, static_cast<long>(W) * H);
  gl_->ctx = OSMesaCreateContextExt(OSMESA_RGBA, 24, 8, 0, nullptr);
  if (!gl_->ctx) throw std::runtime_error("OSMesaCreateContextExt failed");
  gl_->rgba.assign(static_cast<size_t>(W) * H * 4, 0);
  if (!OSMesaMakeCurrent(gl_->ctx, gl_->rgba.data(), GL_UNSIGNED_BYTE, W, H)) {
    OSMesaDestroyContext(gl_->ctx);
    throw std::runtime_error("OSMesaMakeCurrent failed");
  }
  OSMesaPixelStore(OSMESA_Y_UP, 0);

  // MuJoCo visualisation state: fixed camera, airframe (group 3) hidden, costly effects off.
  mjv_defaultScene(&gl_->scn);
  mjv_defaultCamera(&gl_->cam);
  mjv_defaultOption(&gl_->opt);
  mjr_defaultContext(&gl_->con);
  mjv_makeScene(rm, &gl_->scn, 100);
  mjr_makeContext(rm, &gl_->con, mjFONTSCALE_100);
  gl_->cam.type = mjCAMERA_FIXED;
  gl_->cam.fixedcamid = camera_id;
  gl_->scn.flags[mjRND_SHADOW] = options.shadows;
  gl_->scn.flags[mjRND_REFLECTION] = options.reflections;
  gl_->scn.flags[mjRND_SKYBOX] = 0;
  gl_->scn.flags[mjRND_HAZE] = 0;
  gl_->scn.flags[mjRND_FOG] = 0;
  // Draw into the OSMesa buffer itself (the "window" framebuffer) when multisampling is off;
  // MSAA needs MuJoCo's off-screen buffer and a read-back.
  if (options.multisamples == 0 && gl_->con.windowAvailable) {
    mjr_setBuffer(mjFB_WINDOW, &gl_->con);
  } else {
    mjr_setBuffer(mjFB_OFFSCREEN, &gl_->con);
  }
  gl_->viewport = {0, 0, W, H};

  // Cropping needs the plain lighting model (uniform ground) and the window framebuffer, and a
  // single ground plane; any other plane would be background we cannot predict.
  crop_ = options.crop_to_content && !options.shadows && !options.reflections &&
          gl_->con.currentBuffer == mjFB_WINDOW;
  for (int g = 0; g < rm->ngeom; ++g) {
    if (rm->geom_type[g] != mjGEOM_PLANE) continue;
    if (gl_->ground_geom >= 0) crop_ = false;
    gl_->ground_geom = g;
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

OffscreenRenderer::~OffscreenRenderer() {
  OSMesaMakeCurrent(gl_->ctx, gl_->rgba.data(), GL_UNSIGNED_BYTE, K_.width_px, K_.height_px);
  mjr_freeContext(&gl_->con);
  mjv_freeScene(&gl_->scn);
  OSMesaDestroyContext(gl_->ctx);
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

  // Draw into the OSMesa buffer (or MuJoCo's off-screen buffer plus a read-back). The buffer is
  // bound at the largest window so far and the window drawn in its top-left corner: binding
  // another size makes Mesa reallocate its colour and depth buffers (≈ 50 ms at 2800×2800, when
  // a hovering vehicle's window flickers by a pixel), and the pixels are the same.
  cv::Size& bs = gl_->bound_size;
  bs = cv::Size(std::max(bs.width, window_.width), std::max(bs.height, window_.height));
  OSMesaMakeCurrent(gl_->ctx, gl_->rgba.data(), GL_UNSIGNED_BYTE, bs.width, bs.height);
  mjv_updateScene(rm, rd, &gl_->opt, nullptr, &gl_->cam, mjCAT_ALL, &gl_->scn);
  // Opaque geoms are drawn in scene order: the ground plane last lets the depth test reject
  // its fragments under the target instead of shading them first (the same image).
  std::stable_partition(gl_->scn.geoms, gl_->scn.geoms + gl_->scn.ngeom,
                        [](const mjvGeom& g) { return g.type != mjGEOM_PLANE; });
  if (cropped) {
    // Off-centre sub-frustum: the near-plane rectangle of the window's pixels.
    for (int i = 0; i < 2; ++i) {
      mjvGLCamera& c = gl_->scn.camera[i];
      const double top = c.frustum_top, pix = (top - c.frustum_bottom) / H;
      const double left = c.frustum_center - 0.5 * W * pix;
      c.frustum_top = static_cast<float>(top - window_.y * pix);
      c.frustum_bottom = static_cast<float>(top - (window_.y + window_.height) * pix);
      c.frustum_center = static_cast<float>(left + (window_.x + 0.5 * window_.width) * pix);
    }
  }
  const mjrRect viewport{0, bs.height - window_.height, window_.width, window_.height};
  mjr_render(viewport, &gl_->scn, &gl_->con);
  if (gl_->con.currentBuffer == mjFB_WINDOW) {
    glFinish();
    const cv::Mat rgba(window_.height, window_.width, CV_8UC4, gl_->rgba.data(),
                       static_cast<size_t>(bs.width) * 4);
    cv::Mat dst = gray_ideal_(window_);
    cv::cvtColor(rgba, dst, cv::COLOR_RGBA2GRAY);
    if (cropped) {
      // Outside the window the image is the uniform ground: refill only what the previous
      // frames wrote there (everything when the level changes).
      const uchar level = GroundLevel(gray_ideal_, window_);
      const cv::Rect all(0, 0, W, H);
      FillOutside(gray_ideal_, level == ground_level_ ? dirty_ : all, window_, level);
      ground_level_ = level;
    }
    dirty_ = window_;
  } else {
    std::vector<unsigned char> rgb(static_cast<size_t>(K_.width_px) * K_.height_px * 3);
    mjr_readPixels(rgb.data(), nullptr, gl_->viewport, &gl_->con);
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
  const Eigen::Map<const Eigen::Matrix<mjtNum, 3, 3, Eigen::RowMajor>> R_WCam(rd->cam_xmat +
                                                                              9 * camera_id_);
  frame_.R_NC = RotationNBFromWF(R_WCam);
  frame_.p_NC_N =
      PositionNFromW(Vec3(rd->cam_xpos[3 * camera_id_], rd->cam_xpos[3 * camera_id_ + 1],
                          rd->cam_xpos[3 * camera_id_ + 2]));
  return frame_;
}

bool OffscreenRenderer::ContentWindow(cv::Rect* window) const {
  const mjModel* rm = gl_->model.get();
  const mjData* rd = gl_->data.get();
  // MuJoCo camera axes: x right, y up, looking along −z; the ideal image has square pixels.
  const Vec3 cam_p(rd->cam_xpos[3 * camera_id_], rd->cam_xpos[3 * camera_id_ + 1],
                   rd->cam_xpos[3 * camera_id_ + 2]);
  const Eigen::Map<const Eigen::Matrix<mjtNum, 3, 3, Eigen::RowMajor>> R_WCam(rd->cam_xmat +
                                                                              9 * camera_id_);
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
