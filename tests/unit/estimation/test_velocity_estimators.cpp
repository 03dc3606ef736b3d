// The velocity estimators behind one interface (observer.type), on a simulated (2.28)+(3.2)
// trajectory where the command changes at the inner rate: the same tests for the delay-aware
// ones (convergence from both initialisations, a known constant latency, drops), and the
// delay-compensated high-gain observer against the thesis observer. The IMU of the harness is
// level (R_VB = I) with the specific force f_B = a_V − g e3 and ψ̇ of the command, so the
// Kalman filter's accelerometer model and the observer's commanded model see the same motion.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <deque>
#include <memory>
#include <random>

#include "estimation/delay_compensated_hgo.hpp"
#include "estimation/feature_ekf.hpp"
#include "estimation/high_gain_observer.hpp"
#include "feature_truth.hpp"

namespace ibvs {
namespace {

using test::kZ;
constexpr double kTi = 0.003;  // inner period (command and IMU samples)
constexpr double kTs = 0.03;   // camera period
constexpr double kH = 0.0005;  // truth integration step
using test::Vec6d;

using test::Rk4;
using test::TrueDynamics;

// Command held per inner step (it changes inside a camera period, as a delayed command does).
OuterCommand Command(long inner_step) {
  const double t = inner_step * kTi;
  OuterCommand u;
  u.psi_rate_d = 0.3 * std::sin(2.0 * t) + 0.1;
  u.f_V = Vec3(0.5 * std::sin(3.0 * t), 0.4 * std::cos(2.0 * t), 0.2 * std::sin(t));
  return u;
}

struct Stats {
  double rms_v = 0.0, max_v = 0.0, rms_s = 0.0;
  Vec3 mean_v = Vec3::Zero();
  long stale_frames = 0;
};

// The loop of ClosedLoop in miniature: inner samples every Ti, a camera instant every Ts whose
// measurement was taken `latency` periods earlier (dropped where `dropped(i)` for capture i),
// then Estimate(now). Errors are collected over [t_from, t_end].
template <typename Dropped>
Stats Simulate(VelocityEstimator& est, int latency, Dropped dropped, double t_end = 4.0,
               double t_from = 1.0) {
  Vec6d x;
  x << 0.881, 0.764, 3.0, 0.5, -0.3, 0.2;
  std::deque<std::pair<double, Vec3>> captured;  // (capture time, s) of the last frames
  Stats st;
  long n = 0;
  const long inner_per_cam = std::lround(kTs / kTi), sub = std::lround(kTi / kH);
  const long cams = std::lround(t_end / kTs);
  long inner = 0;
  for (long k = 0; k <= cams; ++k) {
    const double t = k * kTs;
    captured.emplace_back(t, x.head<3>());
    Vec3 y = Vec3::Constant(kNaN);
    double t_m = t;
    if (k >= latency) {
      const auto& c = captured[captured.size() - 1 - latency];
      if (!dropped(k - latency)) {
        y = c.second;
        t_m = c.first;
      }
    }
    while (static_cast<int>(captured.size()) > latency + 1) captured.pop_front();
    est.OnMeasurement(kTs, t_m, y);
    const FeatureVelocityEstimate e = est.Estimate(t);
    if (est.stale()) ++st.stale_frames;
    if (t >= t_from - 1e-9) {
      const Vec3 ev = e.v_V - x.tail<3>();
      st.rms_v += ev.squaredNorm();
      st.max_v = std::max(st.max_v, ev.cwiseAbs().maxCoeff());
      st.mean_v += ev;
      if (e.s123.allFinite()) st.rms_s += (e.s123 - x.head<3>()).squaredNorm();
      ++n;
    }
    for (long i = 0; i < inner_per_cam; ++i, ++inner) {
      ImuReading imu;
      imu.t_s = inner * kTi;
      const OuterCommand u = Command(inner);
      imu.euler_rate = Vec3(0.0, 0.0, u.psi_rate_d);
      imu.specific_force_B = u.f_V - Vec3(0.0, 0.0, 9.8);
      est.OnInnerSample(imu, u);
      for (long j = 0; j < sub; ++j) Rk4(x, u, kH);
    }
  }
  st.rms_v = std::sqrt(st.rms_v / (3.0 * n));
  st.rms_s = std::sqrt(st.rms_s / (3.0 * n));
  st.mean_v /= static_cast<double>(n);
  return st;
}

auto kNoDrops = [](long) { return false; };

// ---- The same tests for both delay-aware estimators ------------------------------------------
enum class Kind { kDelayCompensated, kEkf };
struct Case {
  Kind kind;
  bool alternative_init;  ///< HGO: ξ̂(0) = 0 instead of the first measurement; EKF: the true v0
  const char* label;
};

std::unique_ptr<VelocityEstimator> Make(const Case& c) {
  if (c.kind == Kind::kEkf) {
    auto ekf = std::make_unique<FeatureEkf>(FeatureEkfParams{});
    if (c.alternative_init) ekf->SetVelocityHint(Vec3(0.5, -0.3, 0.2));
    return ekf;
  }
  HighGainObserverParams p;
  if (c.alternative_init) p.init = HighGainObserverParams::Init::kZero;
  return std::make_unique<DelayCompensatedHgo>(p);
}

class DelayAware : public ::testing::TestWithParam<Case> {};

// Converges after 1 s without latency, and is unbiased with 3 frames (90 ms) of latency and as
// accurate as without (measured RMS: delay-compensated 3.4e-3 / 3.4e-3 m/s, zero init the same;
// EKF 4e-5 / 1.2e-4 — its model is exact here, the noise-free accelerometer reads the truth —
// and 1e-14 from the true initial velocity).
TEST_P(DelayAware, UnbiasedUnderAKnownConstantLatency) {
  auto on_time = Make(GetParam()), late = Make(GetParam());
  const Stats a = Simulate(*on_time, 0, kNoDrops), b = Simulate(*late, 3, kNoDrops);
  std::printf("%s: on time rms %.2e, 3 frames late rms %.2e mean (%.1e %.1e %.1e), s rms %.1e\n",
              GetParam().label, a.rms_v, b.rms_v, b.mean_v.x(), b.mean_v.y(), b.mean_v.z(),
              b.rms_s);
  EXPECT_LT(a.rms_v, 1e-2);
  EXPECT_LT(b.rms_v, 1.5 * a.rms_v + 1e-3);
  EXPECT_LT(b.mean_v.cwiseAbs().maxCoeff(), 5e-3);
  EXPECT_LT(b.rms_s, 1e-3);
}

// 30 % random drops at 3 frames of latency (measured: delay-compensated 7.7e-3 m/s RMS, EKF
// 1.5e-4).
TEST_P(DelayAware, DropsAreMissingUpdates) {
  auto est = Make(GetParam());
  std::mt19937_64 rng(11);
  std::vector<bool> drop(400);
  for (size_t i = 0; i < drop.size(); ++i)
    drop[i] = std::uniform_real_distribution<>(0, 1)(rng) < 0.3;
  const Stats c = Simulate(*est, 3, [&](long i) { return drop[static_cast<size_t>(i)]; });
  std::printf("%s: 30%% drops, 3 frames: rms %.2e max %.2e, stale frames %ld\n", GetParam().label,
              c.rms_v, c.max_v, c.stale_frames);
  EXPECT_LT(c.rms_v, 2e-2);
  EXPECT_EQ(c.stale_frames, 0);
}

INSTANTIATE_TEST_SUITE_P(
    Estimators, DelayAware,
    ::testing::Values(Case{Kind::kDelayCompensated, false, "hgo_dc_first_measurement"},
                      Case{Kind::kDelayCompensated, true, "hgo_dc_zero"},
                      Case{Kind::kEkf, false, "ekf_zero_hint"},
                      Case{Kind::kEkf, true, "ekf_true_hint"}),
    [](const ::testing::TestParamInfo<Case>& i) { return std::string(i.param.label); });

// ---- The delay-compensated observer against the thesis observer ------------------------------
// Without latency the compensated observer is the thesis observer (its Δ0 is held per inner
// step instead of per camera period, which helps here where the command changes inside the
// period: measured 3.4e-3 m/s RMS against the thesis observer's 6.3e-3).
TEST(DelayCompensatedHgo, MatchesTheThesisObserverWithoutDelay) {
  HighGainEstimator plain{HighGainObserverParams{}};
  DelayCompensatedHgo comp{HighGainObserverParams{}};
  const Stats a = Simulate(plain, 0, kNoDrops), b = Simulate(comp, 0, kNoDrops);
  std::printf("no latency: plain rms %.2e max %.2e, compensated rms %.2e max %.2e\n", a.rms_v,
              a.max_v, b.rms_v, b.max_v);
  EXPECT_LT(b.rms_v, 2.0 * a.rms_v + 1e-4);
  EXPECT_LT(b.max_v, 0.02);
}

// Three frames (90 ms) late: the thesis observer fed the old measurement as if current is off
// by the velocity change over the delay (measured 5.3e-2 m/s RMS); the compensated one is
// unbiased and as accurate as without delay (3.4e-3 m/s, mean ≤ 2e-3 per axis).
TEST(DelayCompensatedHgo, ConstantLatencyIsCompensated) {
  HighGainEstimator plain{HighGainObserverParams{}};
  DelayCompensatedHgo comp{HighGainObserverParams{}}, ref{HighGainObserverParams{}};
  const Stats p = Simulate(plain, 3, kNoDrops), c = Simulate(comp, 3, kNoDrops),
              r = Simulate(ref, 0, kNoDrops);
  std::printf(
      "3 frames: plain rms %.3e, compensated rms %.3e (mean %.1e %.1e %.1e), s rms %.2e;"
      " no-latency rms %.3e\n",
      p.rms_v, c.rms_v, c.mean_v.x(), c.mean_v.y(), c.mean_v.z(), c.rms_s, r.rms_v);
  EXPECT_GT(p.rms_v, 10.0 * c.rms_v);
  EXPECT_LT(c.rms_v, 1.5 * r.rms_v + 1e-3);
  EXPECT_LT(c.mean_v.cwiseAbs().maxCoeff(), 5e-3);
  EXPECT_LT(c.rms_s, 1e-3);  // the features predicted to now
}

// 20 % random drops at 3 frames of latency (measured 7.5e-3 m/s RMS; the thesis observer with
// the same drops and no latency: 0.24 m/s, its held output after a missing frame).
TEST(DelayCompensatedHgo, DropsAreMissingUpdates) {
  DelayCompensatedHgo comp{HighGainObserverParams{}};
  HighGainEstimator plain{HighGainObserverParams{}};
  std::mt19937_64 rng(7);
  std::vector<bool> drop(400);
  for (size_t i = 0; i < drop.size(); ++i)
    drop[i] = std::uniform_real_distribution<>(0, 1)(rng) < 0.2;
  auto dropped = [&](long i) { return drop[static_cast<size_t>(i)]; };
  const Stats c = Simulate(comp, 3, dropped), p = Simulate(plain, 0, dropped);
  std::printf(
      "20%% drops: compensated (3 frames) rms %.3e max %.3e, stale frames %ld; plain (no"
      " latency) rms %.3e\n",
      c.rms_v, c.max_v, c.stale_frames, p.rms_v);
  EXPECT_LT(c.rms_v, 1.5e-2);
  EXPECT_LT(c.rms_v, 0.2 * p.rms_v);
  EXPECT_EQ(c.stale_frames, 0);
}

// A 0.6-s gap (longer than gap_reset_s = 0.2): stale during it, one re-initialisation, and the
// estimate converges again.
TEST(DelayCompensatedHgo, LongGapIsStaleThenReinitialised) {
  DelayCompensatedHgo comp{HighGainObserverParams{}};
  const Stats c = Simulate(
      comp, 2, [](long i) { return i >= 40 && i < 60; }, 4.0, 3.0);
  std::printf("gap: stale frames %ld, reinit %ld, rms after %.3e\n", c.stale_frames,
              comp.reinitialisations(), c.rms_v);
  EXPECT_GE(c.stale_frames, 10);
  EXPECT_LE(c.stale_frames, 16);
  EXPECT_EQ(comp.reinitialisations(), 1);
  EXPECT_LT(c.rms_v, 5e-3);
}

}  // namespace
}  // namespace ibvs
