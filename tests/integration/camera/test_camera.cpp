// Rendered geometry against the analytic pinhole projection (2.15)–(2.16).
//
// The discs' centroids in the rendered image (plain OpenCV thresholding + moments, not the
// perception pipeline) must agree with the projection of the disc centres within 0.5 px, at a
// resolution where every disc spans at least 20 px, for poses with roll and pitch up to
// ±0.3 rad, several yaws and heights 1–3 m.
#include <gtest/gtest.h>

#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <set>

#include "plant/plant.hpp"
#include "sensing/camera_sensor.hpp"
#include "sensing/renderer.hpp"

namespace ibvs {
namespace {

PlantParams Params() { return PlantParams{}; }  // models/quadrotor_scene.xml, thesis vehicle

/// The thesis camera's field of view at px × px.
CameraIntrinsics ThesisFovCamera(int px) { return ThesisFieldOfView(px, px); }

/// Exact centre of the image of a disc (centre c, radius r on z_N = 0): the disc maps to an
/// ellipse through the plane homography H = K [r1 r2 t]; its area centroid is the ellipse's
/// centre. Under perspective it differs from the projection of the disc centre by a bias of
/// order f (r/Z)² tan(tilt) — 0.7 px for a 0.05 m disc at 1.3 m with 0.4 rad tilt at f = 1000 px.
Vec2 ProjectedDiscCentroid(const CameraIntrinsics& K, const Mat3& R_NC, const Vec3& p_NC_N,
                           const Vec2& c, double r) {
  Mat3 Kp;
  Kp << K.fx_px(), 0, K.cx_px(), 0, K.fy_px(), K.cy_px(), 0, 0, 1;
  const Mat3 R_CN = R_NC.transpose();
  Mat3 Rt;
  Rt << R_CN.col(0), R_CN.col(1), -R_CN * p_NC_N;
  const Mat3 Hinv = (Kp * Rt).inverse();
  Mat3 Cp;  // (x − cx)² + (y − cy)² − r² = 0
  Cp << 1, 0, -c.x(), 0, 1, -c.y(), -c.x(), -c.y(), c.squaredNorm() - r * r;
  const Mat3 Ci = Hinv.transpose() * Cp * Hinv;
  return -Ci.topLeftCorner<2, 2>().inverse() * Ci.topRightCorner<2, 1>();
}

struct Blob {
  Vec2 centroid_px;
  double area_px;
};

/// Dark connected components (black discs; the grey ground and white board are brighter).
std::vector<Blob> DarkBlobs(const cv::Mat& gray) {
  cv::Mat mask, labels, stats, centroids;
  cv::threshold(gray, mask, 50, 255, cv::THRESH_BINARY_INV);
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  std::vector<Blob> blobs;
  for (int i = 1; i < n; ++i) {
    const double area = stats.at<int>(i, cv::CC_STAT_AREA);
    if (area >= 20)
      blobs.push_back({Vec2(centroids.at<double>(i, 0), centroids.at<double>(i, 1)), area});
  }
  return blobs;
}

/// A camera pose given by its height, its attitude and where its optical axis meets the
/// ground (so that tilted cameras still see the whole target).
struct Pose {
  double height_m;
  EulerRPY euler;
  Vec2 aim_N;  ///< ground point on the optical axis
  Vec3 position() const {
    const Vec3 axis_N = RotationFromEuler(euler) * Vec3::UnitZ();  // c3 in N
    return Vec3(aim_N.x(), aim_N.y(), 0.0) - (height_m / axis_N.z()) * axis_N;
  }
};

class CameraProjection : public ::testing::TestWithParam<Pose> {};

TEST_P(CameraProjection, DiscCentroidsMatchPinholeProjection) {
  const PlantParams pp = Params();
  QuadrotorPlant plant(pp);
  InitialState x0;
  x0.p_NB_N = GetParam().position();
  x0.euler = GetParam().euler;
  plant.Reset(x0);
  const CameraIntrinsics K = ThesisFovCamera(1400);
  OffscreenRenderer renderer(plant.model(), plant.camera_id(), K);
  const CameraFrame& frame = renderer.Render(plant.data());

  // The frame carries the true camera pose: B = C, camera at the COG.
  EXPECT_LT((frame.p_NC_N - x0.p_NB_N).norm(), 1e-9);
  EXPECT_LT((frame.R_NC - RotationFromEuler(x0.euler)).norm(), 1e-9);

  const std::vector<Blob> blobs = DarkBlobs(frame.gray);
  ASSERT_EQ(blobs.size(), 4u);
  for (const Vec2& c : pp.target.disc_centres_N) {
    // (2.15): P^c = R_NC^T (P^n − O_c); (2.16) + pixels.
    const Vec3 p_C = frame.R_NC.transpose() * (Vec3(c.x(), c.y(), 0.0) - frame.p_NC_N);
    const Vec2 projected_centre = ProjectToPixel(K, p_C);
    const Vec2 exact_centroid =
        ProjectedDiscCentroid(K, frame.R_NC, frame.p_NC_N, c, pp.target.disc_radius_m);
    const Blob* match = &blobs[0];
    for (const Blob& b : blobs) {
      if ((b.centroid_px - projected_centre).norm() <
          (match->centroid_px - projected_centre).norm()) {
        match = &b;
      }
    }
    const double diameter_px = 2.0 * std::sqrt(match->area_px / M_PI);
    EXPECT_GE(diameter_px, 20.0);
    // Rendering vs the exact image of the disc: 0.5 px.
    EXPECT_LT((match->centroid_px - exact_centroid).norm(), 0.5)
        << "disc (" << c.transpose() << "): centroid " << match->centroid_px.transpose()
        << ", exact " << exact_centroid.transpose();
    // vs the projection of the disc centre (2.16): 0.5 px plus the perspective bias.
    const double bias = (exact_centroid - projected_centre).norm();
    EXPECT_LT((match->centroid_px - projected_centre).norm(), 0.5 + bias);
    std::printf("[ measure ] disc (%+.2f, %+.2f): |centroid - exact| = %.3f px, bias = %.3f px\n",
                c.x(), c.y(), (match->centroid_px - exact_centroid).norm(), bias);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Poses, CameraProjection,
    ::testing::Values(Pose{1.0, {0.0, 0.0, 0.0}, Vec2(0.0, 0.0)},
                      Pose{3.0, {0.0, 0.0, -0.174}, Vec2(1.0, 0.6)},  // thesis §3.8.1 start
                      Pose{1.5, {0.3, 0.0, 1.0}, Vec2(0.1, -0.1)},
                      Pose{2.0, {0.0, -0.3, -2.0}, Vec2(-0.2, 0.1)},
                      Pose{2.5, {-0.25, 0.2, 2.8}, Vec2(0.3, 0.2)},
                      Pose{3.0, {0.3, -0.3, 0.5}, Vec2(-0.4, -0.3)},
                      Pose{1.2, {-0.3, 0.3, -0.8}, Vec2(0.05, 0.05)}));

// Image axes (2.16): column along c1 (forward), row along c2 (right). A target ahead of a level,
// north-facing vehicle appears right of the image centre; a target to its right appears below.
TEST(Camera, ImageAxesFollowC1C2) {
  QuadrotorPlant plant(Params());
  InitialState x0;
  x0.euler = {0, 0, 0};
  const CameraIntrinsics K = ThesisFovCamera(700);
  x0.p_NB_N = Vec3(-0.5, 0.0, -2.0);  // target 0.5 m ahead
  plant.Reset(x0);
  OffscreenRenderer renderer(plant.model(), plant.camera_id(), K);
  Vec2 mean = Vec2::Zero();
  for (const Blob& b : DarkBlobs(renderer.Render(plant.data()).gray)) mean += b.centroid_px / 4;
  EXPECT_NEAR(mean.x(), K.cx_px() + K.fx_px() * 0.5 / 2.0, 0.5);
  EXPECT_NEAR(mean.y(), K.cy_px(), 0.5);
  x0.p_NB_N = Vec3(0.0, -0.5, -2.0);  // target 0.5 m to the right (east)
  plant.Reset(x0);
  mean.setZero();
  for (const Blob& b : DarkBlobs(renderer.Render(plant.data()).gray)) mean += b.centroid_px / 4;
  EXPECT_NEAR(mean.x(), K.cx_px(), 0.5);
  EXPECT_NEAR(mean.y(), K.cy_px() + K.fy_px() * 0.5 / 2.0, 0.5);
}

// Rendering is deterministic: the same pose gives bit-identical images.
TEST(Camera, RenderingIsDeterministic) {
  QuadrotorPlant plant(Params());
  plant.Reset(InitialState{});
  OffscreenRenderer renderer(plant.model(), plant.camera_id(), ThesisFovCamera(640));
  const cv::Mat a = renderer.Render(plant.data()).gray.clone();
  const cv::Mat b = renderer.Render(plant.data()).gray.clone();
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
}

// Content cropping (the default) against a full render: the same image up to pixels lying
// exactly on an edge, and the same disc centroids, for poses near and far, tilted and level.
// One renderer renders the sequence, so each frame also checks that the pixels the previous
// (larger or smaller) window wrote were refilled with the ground.
TEST(Camera, CroppedRenderMatchesFullRender) {
  QuadrotorPlant plant(Params());
  const CameraIntrinsics K = ThesisFovCamera(1400);
  RenderOptions full_opt;
  full_opt.crop_to_content = false;
  OffscreenRenderer cropped(plant.model(), plant.camera_id(), K);
  OffscreenRenderer full(plant.model(), plant.camera_id(), K, full_opt);
  const std::vector<std::pair<Vec3, EulerRPY>> poses{
      {Vec3(-1.0, -0.6, -3.0), {0.0, 0.0, -0.174}},
      {Vec3(0.0, 0.0, -1.0), {0.0, 0.0, 0.0}},
      {Vec3(0.2, -0.1, -0.6), {0.2, -0.1, 0.7}},
      {Vec3(-0.4, 0.3, -2.0), {-0.3, 0.25, 2.0}},
      {Vec3(4.0, 4.0, -1.0), {0.0, 0.0, 0.0}}};  // target out of view: ground only
  for (const auto& [p, e] : poses) {
    InitialState x0;
    x0.p_NB_N = p;
    x0.euler = e;
    plant.Reset(x0);
    const cv::Mat a = cropped.Render(plant.data()).gray.clone();
    const cv::Mat b = full.Render(plant.data()).gray.clone();
    EXPECT_LT(cropped.last_render_window().area(), 1400 * 1400);
    cv::Mat diff;
    cv::absdiff(a, b, diff);
    EXPECT_LE(cv::countNonZero(diff), 4) << "pose " << p.transpose();
    const std::vector<Blob> ba = DarkBlobs(a), bb = DarkBlobs(b);
    ASSERT_EQ(ba.size(), bb.size());
    for (size_t i = 0; i < ba.size(); ++i) {
      EXPECT_LT((ba[i].centroid_px - bb[i].centroid_px).norm(), 0.01);
    }
  }
}

// Rolling shutter (issue 19): a camera 1.2 m above the board rolling at 2 rad/s and pitching at
// 1 rad/s (the initial tilt of the thesis start), rows read out over 30 ms. Each disc appears
// where the analytic projection (2.15)–(2.16) puts its centre at the read-out time of the row
// it lands on (the fixed point r = row(projection at t(r))), within 1 px — and the global
// shutter's projection at the capture instant is far from there.
TEST(Camera, RollingShutterRowsSeeThePoseAtTheirReadOutTime) {
  QuadrotorPlant plant(Params());
  const CameraIntrinsics K = ThesisFovCamera(700);
  CameraSensorParams cp;
  cp.intrinsics = K;
  cp.rolling_shutter_readout_s = 0.03;
  CameraSensor camera(plant.model(), plant.camera_id(), cp, 1);
  const double t_s = 0.05;
  auto state_at = [&](double t) {
    InitialState x;
    x.p_NB_N = Vec3(0.05, -0.03, -1.2);
    x.euler = {2.0 * (t - t_s) + 0.02, -1.0 * (t - t_s), 0.3};
    return x;
  };
  for (int i = 0; i <= 50; ++i) {  // the physics history, one pose per millisecond
    plant.Reset(state_at(0.001 * i));
    camera.RecordPose(plant.data());
  }
  const CameraFrame* frame = camera.Capture(plant.data(), 0, t_s);
  ASSERT_NE(frame, nullptr);
  EXPECT_DOUBLE_EQ(frame->measurement_time_s(), t_s - 0.015);
  // 0.06 rad of roll over the read-out at f = 500 px: ≈ 45 px of motion, bands of ≤ 1 px
  EXPECT_GE(camera.last_band_count(), 45);
  const std::vector<Blob> blobs = DarkBlobs(frame->gray);
  ASSERT_EQ(blobs.size(), 4u);
  double worst = 0.0, shift = 0.0;
  for (const Vec2& c : Params().target.disc_centres_N) {
    const Vec3 c_N(c.x(), c.y(), 0.0);
    auto project = [&](double t) {
      const InitialState x = state_at(t);
      return ProjectToPixel(K, RotationFromEuler(x.euler).transpose() * (c_N - x.p_NB_N));
    };
    Vec2 px = project(t_s);
    for (int it = 0; it < 30; ++it) px = project(camera.RowTime(px.y(), t_s));
    double nearest = HUGE_VAL;
    for (const Blob& b : blobs) nearest = std::min(nearest, (b.centroid_px - px).norm());
    worst = std::max(worst, nearest);
    shift = std::max(shift, (project(t_s) - px).norm());
    // The sensor's own account of where the disc is (log.csv tp columns): the same, per band
    EXPECT_LE((camera.ProjectInLastRollingFrame(c_N) - px).norm(), 1.0);
  }
  EXPECT_LE(worst, 1.0);
  EXPECT_GT(shift, 10.0);  // what a global shutter at the capture instant would show instead
  std::printf("rolling shutter: %d bands, worst %.3f px, global-shutter offset %.1f px\n",
              camera.last_band_count(), worst, shift);
}

// The fast path (cropping to the window that can show non-ground content) is off wherever the
// ground around the window is not the uniform plain ground: the scene presets (textured floors,
// model lights, their shadows and the drawn airframe). There the whole image is rasterised,
// exactly as a renderer asked not to crop. The plain scene crops, with shadows asked for too
// (its only light, the headlight, casts none).
TEST(Camera, CroppingIsOffWhereTheGroundIsNotUniform) {
  const CameraIntrinsics K = ThesisFovCamera(400);
  struct Case {
    const char* model;  // models/…
    bool shadows, airframe, crops;
  };
  for (const Case& c :
       {Case{"quadrotor_scene.xml", false, false, true},
        Case{"quadrotor_scene.xml", true, false, true},  // no model light: no shadow
        Case{"quadrotor_scene.xml", false, true, false}, Case{"scene_lab.xml", false, true, false},
        Case{"scene_lab.xml", true, true, false}, Case{"scene_outdoor.xml", true, true, false}}) {
    PlantParams pp = Params();
    pp.model_path = std::string(IBVS_SOURCE_DIR "/models/") + c.model;
    pp.distractors = pp.model_path.find("scene_") != std::string::npos ? 4 : 0;
    QuadrotorPlant plant(pp);
    InitialState x0;
    x0.p_NB_N = Vec3(0.2, -0.1, -1.2);
    x0.euler = {0.1, -0.05, 0.4};
    plant.Reset(x0);
    RenderOptions asked, full;
    asked.shadows = full.shadows = c.shadows;
    asked.draw_airframe = full.draw_airframe = c.airframe;
    full.crop_to_content = false;
    OffscreenRenderer a(plant.model(), plant.camera_id(), K, asked);
    OffscreenRenderer b(plant.model(), plant.camera_id(), K, full);
    const cv::Mat ia = a.Render(plant.data()).gray.clone();
    const cv::Mat ib = b.Render(plant.data()).gray.clone();
    const std::string what =
        std::string(c.model) + (c.shadows ? " shadows" : "") + (c.airframe ? " airframe" : "");
    if (c.crops) {
      EXPECT_LT(a.last_render_window().area(), 400 * 400) << what;
    } else {
      EXPECT_EQ(a.last_render_window(), cv::Rect(0, 0, 400, 400)) << what;
      EXPECT_EQ(cv::norm(ia, ib, cv::NORM_INF), 0.0) << what;
    }
    // The board's four discs are found in every scene (the distractors are dark discs too)
    EXPECT_GE(DarkBlobs(ia).size(), 4u) << what;
  }
  // The drawn airframe (for its shadow) is not in the image itself: the camera sits inside the
  // hull and the arms lie at 90° from the optical axis.
  QuadrotorPlant plant(Params());
  plant.Reset(InitialState{});
  RenderOptions with, without;
  with.draw_airframe = true;
  with.crop_to_content = without.crop_to_content = false;
  OffscreenRenderer a(plant.model(), plant.camera_id(), K, with);
  OffscreenRenderer b(plant.model(), plant.camera_id(), K, without);
  EXPECT_EQ(cv::norm(a.Render(plant.data()).gray, b.Render(plant.data()).gray, cv::NORM_INF), 0.0);
}

// The presets' floors are point-sampled textures (RenderOptions::smooth_textures = false) whose
// texels are no smaller than a pixel's footprint wherever the thesis-field-of-view camera at
// 700 px flies (up to 3.5 m: 2 mm per metre of depth), so point sampling does not alias; the
// collision ground under the floor is not drawn (it would be shaded and overdrawn in every
// pass). Across a grout line the point-sampled floor steps between texel levels; MuJoCo's
// trilinear filtering blends them.
TEST(Camera, PresetFloorsArePointSampledTexelsNoSmallerThanAPixel) {
  const double footprint_m = 3.5 * 5.6e-6 / 2.8e-3;  // 700 px across the thesis sensor
  for (const char* model : {"scene_lab.xml", "scene_outdoor.xml"}) {
    PlantParams pp = Params();
    pp.model_path = std::string(IBVS_SOURCE_DIR "/models/") + model;
    QuadrotorPlant plant(pp);
    const mjModel* m = plant.model();
    const int floor = mj_name2id(m, mjOBJ_GEOM, "floor_visual");
    ASSERT_GE(floor, 0) << model;
    EXPECT_EQ(m->geom_group[mj_name2id(m, mjOBJ_GEOM, "ground")], kHiddenGeomGroup) << model;
    // A plane's texture spans 2 size / texrepeat (MuJoCo 2.2's plane texture coordinates)
    const int mat = m->geom_matid[floor], tex = m->mat_texid[mat];
    ASSERT_GE(tex, 0) << model;
    const double texel_m =
        2.0 * m->geom_size[3 * floor] / m->mat_texrepeat[2 * mat] / m->tex_width[tex];
    EXPECT_GE(texel_m, footprint_m) << model;
  }
  PlantParams pp = Params();
  pp.model_path = IBVS_SOURCE_DIR "/models/scene_lab.xml";
  QuadrotorPlant plant(pp);
  const QuadrotorPlant plain(Params());
  EXPECT_EQ(plain.model()->geom_group[mj_name2id(plain.model(), mjOBJ_GEOM, "ground")], 0);
  // Level, 1 m above the floor at (0.5, 0.5): a grout line (the texture's edge, every metre)
  // crosses the image's middle, and the row at 6/7 of its height crosses it and two tile edges
  InitialState x0;
  x0.p_NB_N = Vec3(0.5, 0.5, -1.0);
  x0.euler = {0.0, 0.0, 0.0};
  plant.Reset(x0);
  auto distinct_levels = [&](bool smooth) {
    RenderOptions o;
    o.smooth_textures = smooth;
    OffscreenRenderer r(plant.model(), plant.camera_id(), ThesisFovCamera(700), o);
    const cv::Mat g = r.Render(plant.data()).gray;
    // The grey levels along that row, quantised to steps of 4 (the lighting varies slowly)
    std::set<int> levels;
    for (int c = 0; c < g.cols; ++c) levels.insert(g.at<uchar>(g.rows * 6 / 7, c) / 4);
    return levels.size();
  };
  const size_t sharp = distinct_levels(false), smooth = distinct_levels(true);
  EXPECT_LE(sharp, 4u);  // two tile greys and the grout (and a step of the lighting)
  EXPECT_GE(smooth, 2 * sharp);
  std::printf("grey levels along a row across the lab floor: point-sampled %zu, trilinear %zu\n",
              sharp, smooth);
}

// Planar shadows (ShadowMethod::kPlanar, the presets' default) against MuJoCo's shadow maps,
// the reference: over the lab floor and board at 1.2 m, with the vehicle's shadow (hull and
// arms) and the occluder's in view and inside the shadow map's extent. A pixel is in shadow
// where it is more than 6 grey levels darker than without shadows. The two shadows must overlap
// with an intersection over union ≥ 0.9 (the edges differ by a pixel: MuJoCo's 4.4-mm shadow
// texels and the hull polygons), and agree in their mean grey within 2 levels. The occluder
// itself, 0.5 m above the floor, is not darkened by the planar method (a higher surface
// receives no planar shadow), so its pixels are those of the frame without shadows.
TEST(Camera, PlanarShadowsMatchMujocosShadowMaps) {
  PlantParams pp = Params();
  pp.model_path = IBVS_SOURCE_DIR "/models/scene_lab.xml";
  QuadrotorPlant plant(pp);
  InitialState x0;
  x0.p_NB_N = Vec3(0.3, -0.2, -1.2);
  x0.euler = {0.05, -0.08, 0.3};
  plant.Reset(x0);
  const int occluder = mj_name2id(plant.model(), mjOBJ_BODY, "occluder");
  ASSERT_GE(occluder, 0);
  BodyPose bar;  // across the view between the vehicle and the floor (W: z up)
  bar.pos = {0.15, 0.05, 0.5};
  auto render = [&](bool shadows, ShadowMethod method, bool with_bar) {
    RenderOptions o;
    o.draw_airframe = true;
    o.shadows = shadows;
    o.shadow_method = method;
    OffscreenRenderer r(plant.model(), plant.camera_id(), ThesisFovCamera(500), o);
    BodyPose away;
    away.pos = {0, 0, -5};
    r.SetBodyPose(occluder, with_bar ? bar : away);
    return r.Render(plant.data()).gray.clone();
  };
  const cv::Mat none = render(false, ShadowMethod::kPlanar, true);
  const cv::Mat planar = render(true, ShadowMethod::kPlanar, true);
  const cv::Mat mapped = render(true, ShadowMethod::kShadowMap, true);
  const cv::Mat no_bar = render(false, ShadowMethod::kPlanar, false);
  cv::Mat bar_px, in_planar, in_mapped, both, either;
  cv::compare(none, no_bar, bar_px, cv::CMP_NE);
  cv::Mat dp, dm;
  cv::subtract(none, planar, dp);  // saturating: 0 where planar is not darker
  cv::subtract(none, mapped, dm);
  cv::compare(dp, 6, in_planar, cv::CMP_GT);
  cv::compare(dm, 6, in_mapped, cv::CMP_GT);
  cv::Mat not_bar;
  cv::bitwise_not(bar_px, not_bar);
  cv::bitwise_and(in_mapped, not_bar, in_mapped);  // the shadow map also darkens the bar
  cv::bitwise_and(in_planar, in_mapped, both);
  cv::bitwise_or(in_planar, in_mapped, either);
  const double iou = static_cast<double>(cv::countNonZero(both)) / cv::countNonZero(either);
  std::printf("shadow pixels: planar %d, shadow map %d, IoU %.3f; bar pixels %d\n",
              cv::countNonZero(in_planar), cv::countNonZero(in_mapped), iou,
              cv::countNonZero(bar_px));
  EXPECT_GE(cv::countNonZero(in_planar), 2000);  // the hull's, the arms' and the bar's shadows
  EXPECT_GE(cv::countNonZero(bar_px), 2000);
  EXPECT_GE(iou, 0.9);
  const double mean_p = cv::mean(planar, both)[0], mean_m = cv::mean(mapped, both)[0];
  std::printf("mean grey in shadow: planar %.2f, shadow map %.2f\n", mean_p, mean_m);
  EXPECT_NEAR(mean_p, mean_m, 2.0);
  EXPECT_EQ(cv::norm(planar, none, cv::NORM_INF, bar_px), 0.0);
}

// The sun's direction (RenderOptions::sun_elevation_deg / sun_azimuth_deg) against geometry:
// a level camera at height h over the outdoor floor (away from the board), the airframe symmetric
// about the camera's centre, so its shadow from a sun at elevation e and azimuth a (from north
// towards east) is centred h / tan e from the nadir, away from the sun. A level camera images the
// plane by a similarity, so the shadowed pixels' centroid is that point's projection: col along
// north, row along east (c1, c2 at yaw 0). Tolerance 1 px (measured: ≤ 0.32 px).
TEST(Camera, SunDirectionPlacesTheAirframesShadow) {
  PlantParams pp = Params();
  pp.model_path = IBVS_SOURCE_DIR "/models/scene_outdoor.xml";
  QuadrotorPlant plant(pp);
  InitialState x0;
  x0.p_NB_N = Vec3(2.0, 1.5, -1.0);  // over the grass only (a black disc stays black in shade)
  x0.euler = {0.0, 0.0, 0.0};
  plant.Reset(x0);
  const CameraIntrinsics K = ThesisFovCamera(700);
  struct Sun {
    double elevation_deg, azimuth_deg, north_m, east_m;  // shadow centre from the nadir per m
  };
  const double cot70 = 1.0 / std::tan(70.0 * M_PI / 180.0);
  for (const Sun& sun : {Sun{70, 0, -cot70, 0}, Sun{70, 90, 0, -cot70}, Sun{90, 0, 0, 0},
                         Sun{70, 225, cot70 * M_SQRT1_2, cot70 * M_SQRT1_2}}) {
    auto render = [&](bool shadows) {
      RenderOptions o;
      o.draw_airframe = true;
      o.shadows = shadows;
      o.sun_elevation_deg = sun.elevation_deg;
      o.sun_azimuth_deg = sun.azimuth_deg;
      OffscreenRenderer r(plant.model(), plant.camera_id(), K, o);
      return r.Render(plant.data());
    };
    const cv::Mat lit = render(false).gray.clone();
    const CameraFrame& f = render(true);
    cv::Mat dark, mask;
    cv::subtract(lit, f.gray, dark);
    cv::compare(dark, 6, mask, cv::CMP_GT);
    const cv::Moments m = cv::moments(mask, true);
    ASSERT_GT(m.m00, 1000) << sun.azimuth_deg;
    const double h = -f.p_NC_N.z();
    const Vec2 expected(K.cx_px() + K.fx_px() * sun.north_m, K.cy_px() + K.fy_px() * sun.east_m);
    EXPECT_NEAR(m.m10 / m.m00, expected.x(), 1.0) << sun.elevation_deg << " " << sun.azimuth_deg;
    EXPECT_NEAR(m.m01 / m.m00, expected.y(), 1.0) << sun.elevation_deg << " " << sun.azimuth_deg;
    EXPECT_NEAR(h, 1.0, 1e-9);
    std::printf("sun %.0f / %.0f deg: shadow centroid off by (%.2f, %.2f) px\n", sun.elevation_deg,
                sun.azimuth_deg, m.m10 / m.m00 - expected.x(), m.m01 / m.m00 - expected.y());
  }
}

// The presets' own lights (RenderOptions::model_light_scale and the light change over time):
// at t = 0 the change leaves the frame as it is; at a quarter and three quarters of its period
// the frame is the one with the lights scaled by 1 ± the amplitude; a scale of the presets'
// lights darkens the floor; the ambient light is the headlight's ambient.
TEST(Camera, PresetLightsScaleAndChangeOverTime) {
  PlantParams pp = Params();
  pp.model_path = IBVS_SOURCE_DIR "/models/scene_lab.xml";
  QuadrotorPlant plant(pp);
  plant.Reset(InitialState{});
  const CameraIntrinsics K = ThesisFovCamera(300);
  mjData* d = mj_copyData(nullptr, plant.model(), plant.data());
  auto render = [&](double scale, double amplitude, double t, double ambient = NAN) {
    RenderOptions o;
    o.ambient = ambient;
    o.model_light_scale = scale;
    o.light_change_amplitude = amplitude;
    o.light_change_period_s = 2.0;
    d->time = t;
    OffscreenRenderer r(plant.model(), plant.camera_id(), K, o);
    return r.Render(d).gray.clone();
  };
  const cv::Mat base = render(1.0, 0.0, 0.0);
  EXPECT_EQ(cv::norm(render(1.0, 0.4, 0.0), base, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(render(1.0, 0.4, 0.5), render(1.4, 0.0, 0.0), cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(render(1.0, 0.4, 1.5), render(0.6, 0.0, 0.0), cv::NORM_INF), 0.0);
  const cv::Mat dim = render(0.5, 0.0, 0.0);
  const double floor_base = cv::mean(base)[0], floor_dim = cv::mean(dim)[0];
  EXPECT_LT(floor_dim, floor_base - 10.0);
  std::printf("mean grey: lights x1 %.1f, x0.5 %.1f\n", floor_base, floor_dim);
  // The ambient light: the lab's own value (0.3) is its default; none darkens every pixel
  EXPECT_EQ(cv::norm(render(1.0, 0.0, 0.0, 0.3), base, cv::NORM_INF), 0.0);
  EXPECT_LT(cv::mean(render(1.0, 0.0, 0.0, 0.0))[0], floor_base - 10.0);
  mj_deleteData(d);
}

// The OSMesa buffer is bound with the whole image, with exactly the window once the window has
// kept its size (a smaller window is then drawn in a corner of it), and with the whole image
// again when a larger window grows out of it: the frames are those of a renderer whose buffer
// is bound with the whole image throughout. The settled frames alternate between two
// mirror-image yaws (different pixels, the same window size), so a frame that is not redrawn
// cannot pass for the right one.
TEST(Camera, BufferBindingDoesNotChangeThePixels) {
  QuadrotorPlant plant(Params());
  const CameraIntrinsics K = ThesisFovCamera(700);
  std::vector<InitialState> poses(4);
  poses[0].p_NB_N = poses[1].p_NB_N = Vec3(0.0, 0.0, -1.0);
  poses[0].euler = {0.0, 0.0, 0.3};
  poses[1].euler = {0.0, 0.0, -0.3};
  poses[2].p_NB_N = Vec3(0.05, 0.0, -0.8), poses[2].euler = {0.05, 0.0, 0.3};   // larger
  poses[3].p_NB_N = Vec3(-0.3, 0.2, -2.0), poses[3].euler = {-0.1, 0.2, -1.0};  // smaller
  // Fresh contexts for both: the reference renders each pose once, so it never settles.
  OffscreenRenderer::ReleaseCachedContexts();
  OffscreenRenderer reference(plant.model(), plant.camera_id(), K);
  OffscreenRenderer r(plant.model(), plant.camera_id(), K);
  std::vector<cv::Mat> expected;
  std::vector<cv::Size> windows;
  for (const InitialState& x : poses) {
    plant.Reset(x);
    expected.push_back(reference.Render(plant.data()).gray.clone());
    windows.push_back(reference.last_render_window().size());
    EXPECT_EQ(reference.buffer_size(), cv::Size(700, 700));
  }
  ASSERT_EQ(windows[0], windows[1]);
  ASSERT_GT(cv::countNonZero(expected[0] != expected[1]), 100);
  auto render = [&](size_t i) {
    plant.Reset(poses[i]);
    const cv::Mat& frame = r.Render(plant.data()).gray;
    EXPECT_EQ(cv::norm(frame, expected[i], cv::NORM_INF), 0.0)
        << "pose " << i << ": " << cv::countNonZero(frame != expected[i]) << " pixels differ";
  };
  for (int k = 0; k < 40; ++k) render(k % 2);
  EXPECT_EQ(r.buffer_size(), windows[0]);  // settled
  render(3);                               // a smaller window in the settled buffer
  EXPECT_EQ(r.buffer_size(), windows[0]);
  render(2);
  EXPECT_EQ(r.buffer_size(), cv::Size(700, 700));  // grown out of it
  for (int k = 0; k < 40; ++k) render(k % 2);
  EXPECT_EQ(r.buffer_size(), cv::Size(700, 700));  // at most one settle per 100 frames
}

// A principal-point offset shifts the image by exactly that many pixels.
TEST(Camera, PrincipalPointOffsetShiftsTheImage) {
  QuadrotorPlant plant(Params());
  InitialState x0;
  x0.p_NB_N = Vec3(0.0, 0.0, -1.5);
  x0.euler = {0, 0, 0.3};
  plant.Reset(x0);
  CameraIntrinsics K = ThesisFovCamera(700);
  OffscreenRenderer ideal(plant.model(), plant.camera_id(), K);
  K.principal_offset_col_px = 12.0;
  K.principal_offset_row_px = -7.0;
  OffscreenRenderer shifted(plant.model(), plant.camera_id(), K);
  Vec2 a = Vec2::Zero(), b = Vec2::Zero();
  for (const Blob& bl : DarkBlobs(ideal.Render(plant.data()).gray)) a += bl.centroid_px / 4;
  for (const Blob& bl : DarkBlobs(shifted.Render(plant.data()).gray)) b += bl.centroid_px / 4;
  EXPECT_NEAR(b.x() - a.x(), 12.0, 0.1);
  EXPECT_NEAR(b.y() - a.y(), -7.0, 0.1);
}

// Non-square pixels and an offset principal point (the Bebop 2 intrinsics (4.3): fx = 535.32,
// fy = 525.75, (cx, cy) = (434.46, 238.34) at 856×480): rendered discs match (2.16) with
// those intrinsics.
TEST(Camera, BebopIntrinsicsNonSquarePixels) {
  QuadrotorPlant plant(Params());
  InitialState x0;
  x0.p_NB_N = Vec3(0.05, -0.02, -1.35);
  x0.euler = {0.05, -0.04, 0.2};
  plant.Reset(x0);
  CameraIntrinsics K;
  K.width_px = 856;
  K.height_px = 480;
  K.focal_length_m = 2.8e-3;
  K.pixel_size_m = K.focal_length_m / 535.32;
  K.pixel_height_m = K.focal_length_m / 525.75;
  K.principal_offset_col_px = 434.46 - 0.5 * (856 - 1);
  K.principal_offset_row_px = 238.34 - 0.5 * (480 - 1);
  OffscreenRenderer renderer(plant.model(), plant.camera_id(), K);
  const CameraFrame& f = renderer.Render(plant.data());
  const std::vector<Blob> blobs = DarkBlobs(f.gray);
  ASSERT_EQ(blobs.size(), 4u);
  for (const Vec2& c : plant.params().target.disc_centres_N) {
    const Vec2 expected =
        ProjectToPixel(K, f.R_NC.transpose() * (Vec3(c.x(), c.y(), 0) - f.p_NC_N));
    double best = 1e9;
    for (const Blob& b : blobs) best = std::min(best, (b.centroid_px - expected).norm());
    EXPECT_LT(best, 0.5);
  }
}

}  // namespace
}  // namespace ibvs
