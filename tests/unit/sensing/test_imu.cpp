// The IMU (sensing/imu.hpp): the ideal sample, seeded noise, and the ImuSensor's faults and
// health fallback (non-finite or stale samples replaced by the last valid one, counted).
#include <gtest/gtest.h>

#include <cmath>

#include "sensing/imu.hpp"

namespace ibvs {
namespace {

PlantState StateAt(double t_s, double roll, double pitch, double yaw) {
  PlantState x;
  x.t_s = t_s;
  x.R_NB = RotationFromEuler(EulerRPY{roll, pitch, yaw});
  x.w_NB_B = Vec3(0.1, -0.2, 0.3);
  return x;
}

TEST(Imu, IdealSampleIsTheTrueAttitudeAndRates) {
  Imu imu(ImuParams{}, 1);
  const ImuReading r = imu.Measure(StateAt(0.5, 0.1, -0.2, 0.3));
  EXPECT_DOUBLE_EQ(r.t_s, 0.5);
  EXPECT_NEAR(r.euler.roll_rad, 0.1, 1e-12);
  EXPECT_NEAR(r.euler.pitch_rad, -0.2, 1e-12);
  EXPECT_NEAR(r.euler.yaw_rad, 0.3, 1e-12);
  EXPECT_EQ(r.w_NB_B, Vec3(0.1, -0.2, 0.3));
  EXPECT_LT((r.euler_rate - BodyRateToEulerRate(r.euler) * r.w_NB_B).norm(), 1e-15);
}

TEST(Imu, NoiseIsSeededAndHasTheConfiguredSpread) {
  ImuParams p;
  p.attitude_noise_std_rad = 0.01;
  p.gyro_bias_radps = Vec3(0.05, 0, 0);
  Imu a(p, 7), b(p, 7);
  double sum_sq = 0;
  const int n = 4000;
  for (int i = 0; i < n; ++i) {
    const PlantState x = StateAt(0.001 * i, 0.0, 0.0, 0.0);
    const ImuReading ra = a.Measure(x), rb = b.Measure(x);
    EXPECT_EQ(ra.euler.roll_rad, rb.euler.roll_rad);  // same seed, same draws
    EXPECT_DOUBLE_EQ(ra.w_NB_B.x(), 0.1 + 0.05);      // bias, no rate noise
    sum_sq += ra.euler.roll_rad * ra.euler.roll_rad;
  }
  EXPECT_NEAR(std::sqrt(sum_sq / n), 0.01, 0.0005);  // ±5 % (about 4 standard errors)
}

TEST(ImuSensor, NanFaultWindowFallsBackToTheLastValidSample) {
  ImuFaultParams f;
  f.mode = ImuFaultMode::kNan;
  f.window = {0.1, 0.05};
  ImuSensor imu(ImuParams{}, f, 1);
  const ImuReading before = imu.Measure(StateAt(0.099, 0.2, 0.0, 0.0));
  EXPECT_EQ(imu.fault_samples(), 0);
  for (double t : {0.1, 0.12, 0.149}) {
    const ImuReading r = imu.Measure(StateAt(t, -0.3, 0.0, 0.0));
    EXPECT_EQ(r.t_s, before.t_s) << t;  // the held sample, not a NaN
    EXPECT_EQ(r.euler.roll_rad, before.euler.roll_rad);
  }
  EXPECT_EQ(imu.fault_samples(), 3);
  const ImuReading after = imu.Measure(StateAt(0.151, -0.3, 0.0, 0.0));  // after [0.1, 0.15)
  EXPECT_NEAR(after.euler.roll_rad, -0.3, 1e-12);
  EXPECT_EQ(imu.fault_samples(), 3);
}

TEST(ImuSensor, StaleFaultFreezesTheSampleAndIsCounted) {
  ImuFaultParams f;
  f.mode = ImuFaultMode::kStale;
  f.window = {0.01, 0.02};
  ImuSensor imu(ImuParams{}, f, 1);
  imu.Measure(StateAt(0.0, 0.1, 0.0, 0.0));
  const ImuReading r = imu.Measure(StateAt(0.02, 0.4, 0.0, 0.0));
  EXPECT_EQ(r.t_s, 0.0);
  EXPECT_NEAR(r.euler.roll_rad, 0.1, 1e-12);
  EXPECT_EQ(imu.fault_samples(), 1);
}

TEST(ImuSensor, NoValidSampleYetGivesLevelAtRest) {
  ImuFaultParams f;
  f.mode = ImuFaultMode::kNan;
  f.window.duration_s = 1.0;
  ImuSensor imu(ImuParams{}, f, 1);
  const ImuReading r = imu.Measure(StateAt(0.25, 0.3, 0.2, 0.1));
  EXPECT_DOUBLE_EQ(r.t_s, 0.25);
  EXPECT_EQ(r.euler.vec(), Vec3::Zero());
  EXPECT_EQ(r.w_NB_B, Vec3::Zero());
  EXPECT_EQ(imu.fault_samples(), 1);
}

TEST(ImuSensor, NonFiniteStateIsNeverPassedOn) {
  ImuSensor imu(ImuParams{}, ImuFaultParams{}, 1);
  imu.Measure(StateAt(0.0, 0.1, 0.0, 0.0));
  PlantState bad = StateAt(0.001, 0.0, 0.0, 0.0);
  bad.w_NB_B.y() = std::nan("");
  const ImuReading r = imu.Measure(bad);
  EXPECT_TRUE(r.w_NB_B.allFinite());
  EXPECT_NEAR(r.euler.roll_rad, 0.1, 1e-12);
  EXPECT_EQ(imu.fault_samples(), 1);
}

}  // namespace
}  // namespace ibvs
