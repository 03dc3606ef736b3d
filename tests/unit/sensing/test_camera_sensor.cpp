// The camera sensor (sensing/camera_sensor.hpp) on real renders of the thesis scene at a small
// resolution: time stamps and poses of delivered frames (with latency, the frame and the pose
// captured earlier), faults over their window, and the exposure window of motion blur.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include "plant/plant.hpp"
#include "sensing/camera_sensor.hpp"

namespace ibvs {
namespace {

constexpr int kPx = 96;

struct Rig {
  explicit Rig(const CameraSensorParams& p, std::uint64_t seed = 3)
      : plant(PlantParams{}), sensor(plant.model(), plant.camera_id(), p, seed) {}
  /// Puts the vehicle level at height h over (x, y) and captures at time t.
  const CameraFrame* CaptureAt(double x, double y, double h, long k, double t) {
    InitialState s;
    s.p_NB_N = Vec3(x, y, -h);
    s.euler = EulerRPY{0, 0, 0};
    plant.Reset(s);
    return sensor.Capture(plant.data(), k, t);
  }
  QuadrotorPlant plant;
  CameraSensor sensor;
};

CameraSensorParams SmallCamera() {
  CameraSensorParams p;
  p.intrinsics = ThesisFieldOfView(kPx, kPx);
  return p;
}

TEST(CameraSensor, WithoutEffectsTheRenderIsDeliveredWithItsPoseAndTime) {
  Rig rig(SmallCamera());
  const CameraFrame* f = rig.CaptureAt(0.1, -0.2, 2.0, 0, 0.0);
  ASSERT_NE(f, nullptr);
  EXPECT_EQ(f->gray.rows, kPx);
  EXPECT_EQ(f->gray.cols, kPx);
  EXPECT_EQ(f->exposure_start_s, f->exposure_end_s);
  EXPECT_NEAR(f->p_NC_N.x(), 0.1, 1e-9);
  EXPECT_NEAR(f->p_NC_N.z(), -2.0, 1e-9);
  double lo = 0, hi = 0;
  cv::minMaxLoc(f->gray, &lo, &hi);
  EXPECT_LT(lo, 60);   // the black discs
  EXPECT_GT(hi, 200);  // the white board
}

TEST(CameraSensor, LatencyDeliversTheFrameAndPoseCapturedEarlier) {
  CameraSensorParams p = SmallCamera();
  p.effects.latency_frames = 2;
  Rig rig(p);
  EXPECT_EQ(rig.CaptureAt(0.3, 0.0, 2.0, 0, 0.00), nullptr);  // warming up
  EXPECT_EQ(rig.CaptureAt(0.0, 0.0, 2.5, 1, 0.03), nullptr);
  const CameraFrame* f = rig.CaptureAt(-0.3, 0.0, 3.0, 2, 0.06);
  ASSERT_NE(f, nullptr);
  EXPECT_DOUBLE_EQ(f->t_s, 0.0);  // captured at frame 0
  EXPECT_DOUBLE_EQ(f->exposure_end_s, 0.0);
  EXPECT_NEAR(f->p_NC_N.x(), 0.3, 1e-9);  // with the pose of frame 0, not of now
  EXPECT_NEAR(f->p_NC_N.z(), -2.0, 1e-9);
  const CameraFrame* g = rig.CaptureAt(-0.3, 0.0, 3.0, 3, 0.09);
  ASSERT_NE(g, nullptr);
  EXPECT_DOUBLE_EQ(g->t_s, 0.03);
  EXPECT_NEAR(g->p_NC_N.z(), -2.5, 1e-9);
}

TEST(CameraSensor, FaultsApplyOnlyInsideTheirWindow) {
  for (CameraFaultMode mode :
       {CameraFaultMode::kBlack, CameraFaultMode::kSaturated, CameraFaultMode::kGarbage}) {
    CameraSensorParams p = SmallCamera();
    p.fault.mode = mode;
    p.fault.window = {0.03, 0.03};  // [0.03, 0.06)
    Rig rig(p);
    const double clean_mean = cv::mean(rig.CaptureAt(0, 0, 2.0, 0, 0.0)->gray)[0];
    const cv::Mat& faulty = rig.CaptureAt(0, 0, 2.0, 1, 0.03)->gray;
    const double m = cv::mean(faulty)[0];
    if (mode == CameraFaultMode::kBlack) {
      EXPECT_EQ(m, 0.0);
    }
    if (mode == CameraFaultMode::kSaturated) {
      EXPECT_EQ(m, 255.0);
    }
    if (mode == CameraFaultMode::kGarbage) {  // uniform bytes: mean 127.5, σ of the mean 0.77
      EXPECT_NEAR(m, 127.5, 4.0);
    }
    const double after = cv::mean(rig.CaptureAt(0, 0, 2.0, 2, 0.06)->gray)[0];
    EXPECT_DOUBLE_EQ(after, clean_mean) << static_cast<int>(mode);
  }
}

TEST(CameraSensor, BlurStampsTheExposureWindow) {
  CameraSensorParams p = SmallCamera();
  p.effects.exposure_time_s = 0.005;
  p.effects.blur_subframes = 4;
  Rig rig(p);
  ASSERT_TRUE(rig.sensor.records_poses());
  const CameraFrame* f = rig.CaptureAt(0, 0, 2.0, 0, 0.03);
  ASSERT_NE(f, nullptr);
  EXPECT_DOUBLE_EQ(f->exposure_end_s, 0.03);
  EXPECT_NEAR(f->exposure_start_s, 0.025, 1e-12);
  // At rest the blurred frame equals the sharp one (sub-frames at the same pose).
  CameraSensorParams sharp = SmallCamera();
  Rig still(sharp);
  const cv::Mat a = f->gray.clone();
  const cv::Mat b = still.CaptureAt(0, 0, 2.0, 0, 0.03)->gray;
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
}

}  // namespace
}  // namespace ibvs
