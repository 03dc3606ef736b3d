#include "sensing/renderer.hpp"

#include <GL/osmesa.h>

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <vector>

namespace ibvs {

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
    rm->vis.headlight.ambient[i] = static_cast<float>(rm->vis.headlight.ambient[i] * options.light_scale);
    rm->vis.headlight.diffuse[i] = static_cast<float>(rm->vis.headlight.diffuse[i] * options.light_scale);
  }
  gl_->data.reset(mj_makeData(rm));

  // OSMesa context current on our own RGBA buffer, before mjr_makeContext (DESIGN.md §5).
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

  // Draw into the OSMesa buffer (or MuJoCo's off-screen buffer plus a read-back).
  OSMesaMakeCurrent(gl_->ctx, gl_->rgba.data(), GL_UNSIGNED_BYTE, K_.width_px, K_.height_px);
  mjv_updateScene(rm, rd, &gl_->opt, nullptr, &gl_->cam, mjCAT_ALL, &gl_->scn);
  mjr_render(gl_->viewport, &gl_->scn, &gl_->con);
  cv::Mat rgba(K_.height_px, K_.width_px, CV_8UC4, gl_->rgba.data());
  if (gl_->con.currentBuffer == mjFB_WINDOW) {
    glFinish();
    cv::cvtColor(rgba, gray_ideal_, cv::COLOR_RGBA2GRAY);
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
  const Eigen::Map<const Eigen::Matrix<mjtNum, 3, 3, Eigen::RowMajor>> R_WCam(rd->cam_xmat +
                                                                                9 * camera_id_);
  frame_.R_NC = RotationNBFromWF(R_WCam);
  frame_.p_NC_N = PositionNFromW(Vec3(rd->cam_xpos[3 * camera_id_], rd->cam_xpos[3 * camera_id_ + 1],
                                      rd->cam_xpos[3 * camera_id_ + 2]));
  return frame_;
}

cv::Mat OffscreenRenderer::last_rgba() const {
  return cv::Mat(K_.height_px, K_.width_px, CV_8UC4, gl_->rgba.data());
}

}  // namespace ibvs
