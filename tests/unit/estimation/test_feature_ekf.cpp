// IMU-aided feature EKF (estimation/feature_ekf.hpp): the exact discretisation and its Jacobian,
// the process noise, and the filter on a simulated truth of (2.28) + (3.2) with a consistent
// accelerometer — convergence, latency (delayed updates by re-propagation), drops and gaps,
// accelerometer bias, noise consistency (NEES), and the parameter checks.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <unsupported/Eigen/MatrixFunctions>
#include <vector>

#include "estimation/feature_ekf.hpp"

namespace ibvs {
namespace {

constexpr double kZ = 1.0;       // Z*, m
constexpr double kG = 9.8;       // g, m/s²
constexpr double kH = 0.003;     // inner step, s
constexpr int kFrameSteps = 10;  // camera every 0.03 s

// ---- Model-level checks --------------------------------------------------------------------

FeatureEkfInput RandomInput(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  FeatureEkfInput u;
  u.psi_rate_radps = 0.5 + 1.5 * U(rng);  // ψ̇ ≠ 0
  u.roll_rad = 0.3 * U(rng);
  u.pitch_rad = 0.3 * U(rng);
  u.f_B = Vec3(2.0 * U(rng), 2.0 * U(rng), -kG + 2.0 * U(rng));
  u.gravity_mps2 = kG;
  return u;
}

Vec9 RandomState(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  Vec9 x;
  x << U(rng), U(rng), 3.0 + U(rng), U(rng), U(rng), 0.5 * U(rng), 0.2 * U(rng), 0.2 * U(rng),
      0.2 * U(rng);
  return x;
}

Vec9 Rk4Dynamics(Vec9 x, const FeatureEkfInput& u, double h, int steps) {
  const double d = h / steps;
  for (int k = 0; k < steps; ++k) {
    const Vec9 k1 = FeatureEkfDynamics(x, u, kZ), k2 = FeatureEkfDynamics(x + d / 2 * k1, u, kZ);
    const Vec9 k3 = FeatureEkfDynamics(x + d / 2 * k2, u, kZ),
               k4 = FeatureEkfDynamics(x + d * k3, u, kZ);
    x += d / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  return x;
}

// F of the transition against central finite differences (the transition is affine in x, so
// the differences are exact up to rounding: measured max relative error 1.1e-10 for F and
// 4.6e-10 for A; bound 1e-7).
TEST(FeatureEkfModel, TransitionJacobianMatchesFiniteDifferences) {
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 5; ++trial) {
    const Vec9 x = RandomState(rng);
    const FeatureEkfInput u = RandomInput(rng);
    for (double h : {0.003, 0.05}) {
      Vec9 xn;
      Mat9 F;
      FeatureEkfTransition(x, u, h, kZ, &xn, &F);
      Mat9 F_fd;
      const double d = 1e-6;
      for (int j = 0; j < 9; ++j) {
        Vec9 xp = x, xm = x, yp, ym;
        xp[j] += d;
        xm[j] -= d;
        FeatureEkfTransition(xp, u, h, kZ, &yp, nullptr);
        FeatureEkfTransition(xm, u, h, kZ, &ym, nullptr);
        F_fd.col(j) = (yp - ym) / (2 * d);
      }
      EXPECT_LT((F - F_fd).norm() / F.norm(), 1e-7) << "trial " << trial << " h " << h;
      // The continuous Jacobian too: ∂ẋ/∂x = A.
      const Mat9 A = FeatureEkfSystemMatrix(u, kZ);
      Mat9 A_fd;
      for (int j = 0; j < 9; ++j) {
        Vec9 xp = x, xm = x;
        xp[j] += d;
        xm[j] -= d;
        A_fd.col(j) = (FeatureEkfDynamics(xp, u, kZ) - FeatureEkfDynamics(xm, u, kZ)) / (2 * d);
      }
      EXPECT_LT((A - A_fd).norm() / A.norm(), 1e-7);
    }
  }
}

// x_next against a fine RK4 of the continuous dynamics with the input held: the transition is
// exact: measured max 3e-14 at h = 3 ms and at h = 0.2 s with |ψ̇| up to 2 rad/s, which is the
// reference's own rounding (200 RK4 steps give 1e-15 at 3 ms); bound 1e-12.
TEST(FeatureEkfModel, TransitionMatchesRk4) {
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 5; ++trial) {
    const Vec9 x = RandomState(rng);
    const FeatureEkfInput u = RandomInput(rng);
    for (double h : {0.003, 0.2}) {
      Vec9 xn;
      FeatureEkfTransition(x, u, h, kZ, &xn, nullptr);
      const Vec9 ref = Rk4Dynamics(x, u, h, 2000);
      EXPECT_LT((xn - ref).lpNorm<Eigen::Infinity>(), 1e-12) << "trial " << trial << " h " << h;
    }
  }
}

// The h³ series of Q_d against Van Loan's exact exponential: measured relative error (Frobenius)
// 2.1e-13 at 3 ms and 7.7e-12 at 10 ms (bound 1e-9); the s–s element, the smallest, 3.8e-10
// (bound 1e-8).
TEST(FeatureEkfModel, ProcessNoiseMatchesVanLoan) {
  std::mt19937_64 rng(13);
  const double qa = 0.04, qb = 1e-6;
  for (int trial = 0; trial < 3; ++trial) {
    const FeatureEkfInput u = RandomInput(rng);
    for (double h : {0.003, 0.01}) {
      const Mat9 A = FeatureEkfSystemMatrix(u, kZ);
      Mat9 Qc = Mat9::Zero();
      Qc.block<3, 3>(3, 3) = qa * Mat3::Identity();
      Qc.block<3, 3>(6, 6) = qb * Mat3::Identity();
      Eigen::Matrix<double, 18, 18> M = Eigen::Matrix<double, 18, 18>::Zero();
      M.topLeftCorner<9, 9>() = -A * h;
      M.topRightCorner<9, 9>() = Qc * h;
      M.bottomRightCorner<9, 9>() = A.transpose() * h;
      const Eigen::Matrix<double, 18, 18> E = M.exp();
      const Mat9 Phi = E.bottomRightCorner<9, 9>().transpose();
      const Mat9 Qd_ref = Phi * E.topRightCorner<9, 9>();
      const Mat9 Qd = FeatureEkfProcessNoise(u, h, kZ, qa, qb);
      EXPECT_LT((Qd - Qd_ref).norm() / Qd_ref.norm(), 1e-9) << "trial " << trial << " h " << h;
      // The smallest block (s–s, q_a h³/3Z*²) is right too.
      EXPECT_NEAR(Qd(0, 0), Qd_ref(0, 0), 1e-8 * Qd_ref(0, 0));
    }
  }
}

// ---- Simulated truth -----------------------------------------------------------------------
// Camera position O_N(t), yaw ψ(t) and roll/pitch analytic; s = Rz(ψ)ᵀ (P̄ − O_N)/Z* and
// v_V = Rz(ψ)ᵀ v_N satisfy (2.28) and (3.2) exactly (see the high-gain observer's erratum
// test); the accelerometer reads f_B = R_NBᵀ (a_N − g n3) with R_NB = Rz(ψ) Ry(θ) Rx(φ).

struct Truth {
  Vec3 s, v_V, f_B;
  double psi_rate;
  EulerRPY euler;
};

Truth TruthAt(double t) {
  const Vec3 Pbar_N(0.1, -0.2, 0.0);
  const Vec3 O_N(-1.0 + 0.4 * t + 0.15 * std::sin(1.5 * t), -0.6 + 0.35 * std::sin(1.2 * t),
                 -3.0 + 0.1 * std::sin(0.8 * t) + 0.05 * t);
  const Vec3 v_N(0.4 + 0.225 * std::cos(1.5 * t), 0.42 * std::cos(1.2 * t),
                 0.08 * std::cos(0.8 * t) + 0.05);
  const Vec3 a_N(-0.3375 * std::sin(1.5 * t), -0.504 * std::sin(1.2 * t),
                 -0.064 * std::sin(0.8 * t));
  Truth tr;
  tr.euler.yaw_rad = 0.5 + 0.3 * std::sin(0.7 * t) + 0.1 * t;
  tr.psi_rate = 0.21 * std::cos(0.7 * t) + 0.1;
  tr.euler.roll_rad = 0.1 * std::sin(2.0 * t);
  tr.euler.pitch_rad = -0.08 * std::cos(1.7 * t) + 0.02;
  const Mat3 Rz_t = Rz(tr.euler.yaw_rad);
  tr.s = Rz_t.transpose() * (Pbar_N - O_N) / kZ;
  tr.v_V = Rz_t.transpose() * v_N;
  const Mat3 R_NB = Rz_t * Ry(tr.euler.pitch_rad) * Rx(tr.euler.roll_rad);
  tr.f_B = R_NB.transpose() * (a_N - Vec3(0.0, 0.0, kG));
  return tr;
}

struct SimOptions {
  double duration_s = 5.0;
  int latency_frames = 0;            ///< measurement delivered this many frames late
  std::function<bool(int)> dropped;  ///< frame index → no measurement
  Vec3 accel_bias = Vec3::Zero();    ///< added to the accelerometer, m/s²
  double imu_accel_noise = 0.0;      ///< per-sample white noise, m/s²
  double feature_noise = 0.0;        ///< per s component
  Vec3 v_hint = Vec3::Zero();
  std::uint64_t seed = 1;
  FeatureEkfParams params;
  bool flush = false;  ///< deliver the measurements still in the delay line at the end
};

struct SimSample {
  double t;
  Vec3 v_err;  ///< estimate − truth, m/s
  Vec3 s_err;
  Mat3 P_vv;
  bool stale;
};

struct SimResult {
  std::vector<SimSample> samples;  ///< one per camera instant
  Vec9 final_state;
  Mat9 final_covariance;
  long reinitialisations = 0;
  long rejected = 0;
};

SimResult Simulate(const SimOptions& o) {
  FeatureEkf ekf(o.params);
  ekf.SetVelocityHint(o.v_hint);
  std::mt19937_64 rng_imu(o.seed), rng_feat(o.seed + 1000);
  std::normal_distribution<double> N01(0.0, 1.0);
  std::vector<Vec3> frames;  // y of each frame at capture
  SimResult r;
  const int n = static_cast<int>(std::lround(o.duration_s / kH));
  auto deliver = [&](int m) {
    ekf.OnMeasurement(kFrameSteps * kH, static_cast<double>(m * kFrameSteps) * kH, frames[m]);
  };
  for (int i = 0; i <= n; ++i) {
    const double t = static_cast<double>(i) * kH;
    const Truth tr = TruthAt(t);
    ImuReading imu;
    imu.t_s = t;
    imu.euler = tr.euler;
    imu.euler_rate = Vec3(0.0, 0.0, tr.psi_rate);
    imu.specific_force_B = tr.f_B + o.accel_bias;
    if (o.imu_accel_noise > 0) {
      for (int j = 0; j < 3; ++j) imu.specific_force_B[j] += o.imu_accel_noise * N01(rng_imu);
    }
    ekf.OnInnerSample(imu, OuterCommand{});
    if (i % kFrameSteps != 0) continue;
    const int k = i / kFrameSteps;
    Vec3 y = tr.s;
    if (o.feature_noise > 0) {
      for (int j = 0; j < 3; ++j) y[j] += o.feature_noise * N01(rng_feat);
    }
    if (o.dropped && o.dropped(k)) y = Vec3::Constant(kNaN);
    frames.push_back(y);
    const int m = k - o.latency_frames;
    if (m >= 0) {
      deliver(m);
    } else {
      ekf.OnMeasurement(kFrameSteps * kH, t, Vec3::Constant(kNaN));
    }
    const FeatureVelocityEstimate est = ekf.Estimate(t);
    SimSample s;
    s.t = t;
    s.v_err = est.v_V - tr.v_V;
    s.s_err = est.s123 - tr.s;
    s.P_vv = ekf.covariance().block<3, 3>(3, 3);
    s.stale = ekf.stale();
    r.samples.push_back(s);
  }
  if (o.flush) {
    for (int m = static_cast<int>(frames.size()) - o.latency_frames;
         m < static_cast<int>(frames.size()); ++m) {
      if (m >= 0) deliver(m);
    }
  }
  r.final_state = ekf.state();
  r.final_covariance = ekf.covariance();
  r.reinitialisations = ekf.reinitialisations();
  r.rejected = ekf.rejected_measurements();
  return r;
}

// Max over [t0, t1] of the per-axis |v error| (∞-norm), m/s.
double MaxVelocityError(const SimResult& r, double t0, double t1) {
  double e = 0.0;
  for (const SimSample& s : r.samples) {
    if (s.t >= t0 - 1e-9 && s.t <= t1 + 1e-9) e = std::max(e, s.v_err.lpNorm<Eigen::Infinity>());
  }
  return e;
}

Vec3 MeanVelocityError(const SimResult& r, double t0, double t1) {
  Vec3 sum = Vec3::Zero();
  int n = 0;
  for (const SimSample& s : r.samples) {
    if (s.t >= t0 - 1e-9 && s.t <= t1 + 1e-9) {
      sum += s.v_err;
      ++n;
    }
  }
  return sum / n;
}

// RMS of the velocity error norm over [t0, t1], m/s.
double RmsVelocityError(const SimResult& r, double t0, double t1) {
  double sum = 0.0;
  int n = 0;
  for (const SimSample& s : r.samples) {
    if (s.t >= t0 - 1e-9 && s.t <= t1 + 1e-9) {
      sum += s.v_err.squaredNorm();
      ++n;
    }
  }
  return std::sqrt(sum / n);
}

// ---- 3. Convergence ----------------------------------------------------------------------------

// Truth at |v| ≈ 0.75 m/s; ideal sensors, default parameters. Measured max error per axis over
// [1, 5] s: 1.45e-4 m/s (zero hint) and 1.15e-4 m/s (correct hint) — what remains is the ZOH of
// the moving acceleration and the slowly settling bias states; bound 3e-4.
TEST(FeatureEkf, ConvergesFromZeroAndCorrectHint) {
  SimOptions o;
  const SimResult zero = Simulate(o);
  o.v_hint = TruthAt(0.0).v_V;
  const SimResult correct = Simulate(o);
  const double e_zero = MaxVelocityError(zero, 1.0, 5.0);
  const double e_correct = MaxVelocityError(correct, 1.0, 5.0);
  std::printf("[measured] convergence: zero hint %.3g, correct hint %.3g m/s\n", e_zero, e_correct);
  EXPECT_LT(e_zero, 3e-4);
  EXPECT_LT(e_correct, 3e-4);
  // From a zero hint the first estimate is the hint itself (error = the truth's speed).
  EXPECT_NEAR(zero.samples[0].v_err.norm(), TruthAt(0.0).v_V.norm(), 1e-12);
  EXPECT_LT(correct.samples[0].v_err.norm(), 1e-12);
  EXPECT_EQ(zero.reinitialisations, 0);
  EXPECT_EQ(zero.rejected, 0);
}

// ---- 4. Latency ----------------------------------------------------------------------------

SimOptions NoisyOptions() {
  SimOptions o;
  o.duration_s = 5.0;
  o.imu_accel_noise = 0.3;  // per sample at 3 ms
  o.feature_noise = 2e-3;
  o.params.accel_noise_std_mps2 = 0.3 * std::sqrt(kH);
  o.params.feature_noise_std = 2e-3;
  o.seed = 42;
  return o;
}

// Three frames (0.09 s) late with their true t_m. Ideal sensors: measured max error per axis
// over [2, 5] s 3.2e-4 m/s late vs 1.45e-4 on time (bound 6e-4; the extra is the ZOH of the
// input over the 0.09-s prediction), mean per axis 2.0e-4 (bound 5e-3).
// Noisy sensors (NoisyOptions), five seeds: mean error per axis over [2, 5] s and the seeds
// 1.2e-3 m/s (bound 5e-3: one seed's 3-s mean scatters by ≈ 3 mm/s, the error being
// correlated over ≈ 0.3 s); RMS 1.65e-2 m/s late vs 1.34e-2 on time, ratio 1.23 (bound 1.5:
// the 0.09-s IMU prediction adds q_a·0.09 to each axis' variance, ≈ 1.2 expected; absolute
// bound 0.03).
TEST(FeatureEkf, DelayedMeasurementsUnbiasedAndAsAccurate) {
  {
    SimOptions o;
    const SimResult on_time = Simulate(o);
    o.latency_frames = 3;
    const SimResult late = Simulate(o);
    const double e_late = MaxVelocityError(late, 2.0, 5.0);
    const double e_on_time = MaxVelocityError(on_time, 2.0, 5.0);
    const Vec3 mean = MeanVelocityError(late, 2.0, 5.0);
    std::printf("[measured] latency ideal: max late %.3g on time %.3g mean %.3g m/s\n", e_late,
                e_on_time, mean.lpNorm<Eigen::Infinity>());
    EXPECT_LT(e_late, 6e-4);
    EXPECT_LT(mean.lpNorm<Eigen::Infinity>(), 5e-3);
    EXPECT_EQ(late.rejected, 0);
  }
  Vec3 mean = Vec3::Zero();
  double ms_late = 0.0, ms_on_time = 0.0;
  const int seeds = 5;
  for (int seed = 1; seed <= seeds; ++seed) {
    SimOptions o = NoisyOptions();
    o.seed = static_cast<std::uint64_t>(seed);
    const SimResult on_time = Simulate(o);
    o.latency_frames = 3;
    const SimResult late = Simulate(o);
    mean += MeanVelocityError(late, 2.0, 5.0) / seeds;
    ms_late += std::pow(RmsVelocityError(late, 2.0, 5.0), 2) / seeds;
    ms_on_time += std::pow(RmsVelocityError(on_time, 2.0, 5.0), 2) / seeds;
    EXPECT_EQ(late.rejected, 0);
  }
  const double rms_late = std::sqrt(ms_late), rms_on_time = std::sqrt(ms_on_time);
  std::printf("[measured] latency noisy: mean (%.3g %.3g %.3g), rms late %.3g, on time %.3g m/s\n",
              mean.x(), mean.y(), mean.z(), rms_late, rms_on_time);
  EXPECT_LT(mean.lpNorm<Eigen::Infinity>(), 5e-3);
  EXPECT_LT(rms_late, 1.5 * rms_on_time);
  EXPECT_LT(rms_late, 0.03);
}

// The delayed update by re-propagation is the in-order filter: with the last three measurements
// flushed at the end, the final state equals the zero-latency run's (measured 0: the same
// operations in the same order; bound 1e-10).
TEST(FeatureEkf, DelayedUpdatesEqualInOrderFilter) {
  SimOptions o = NoisyOptions();
  o.duration_s = 2.0;
  const SimResult on_time = Simulate(o);
  o.latency_frames = 3;
  o.flush = true;
  const SimResult late = Simulate(o);
  const double d = (late.final_state - on_time.final_state).lpNorm<Eigen::Infinity>();
  std::printf("[measured] in-order equivalence %.3g\n", d);
  EXPECT_LT(d, 1e-10);
}

// ---- 5. Drops and gaps -----------------------------------------------------------------------

// 30 % of the frames missing (k·7 mod 10 < 3), noisy sensors. Measured RMS over [1, 5] s:
// 1.38e-2 m/s (1.36e-2 without drops; bound 0.03).
TEST(FeatureEkf, ConvergesWithDrops) {
  SimOptions o = NoisyOptions();
  o.dropped = [](int k) { return (k * 7) % 10 < 3; };
  const SimResult r = Simulate(o);
  const double rms = RmsVelocityError(r, 1.0, 5.0);
  std::printf("[measured] drops: rms %.3g max %.3g m/s\n", rms, MaxVelocityError(r, 1.0, 5.0));
  EXPECT_LT(rms, 0.03);
  EXPECT_FALSE(r.samples.back().stale);
  EXPECT_EQ(r.reinitialisations, 0);
}

// A 1-s gap (frames in [2, 3) s missing): stale() after gap_reset_s = 0.2 s of it until the
// first frame after, one re-initialisation, then re-convergence. Noisy sensors. Measured: max
// error per axis during the gap 2.6e-2 m/s (the IMU prediction; bound 0.06), RMS over [4, 6] s
// 1.38e-2 m/s, the no-gap level (bound 0.03).
TEST(FeatureEkf, GapGoesStaleAndReinitialises) {
  SimOptions o = NoisyOptions();
  o.duration_s = 6.0;
  o.dropped = [](int k) {
    return k * kFrameSteps * kH >= 2.0 - 1e-9 && k * kFrameSteps * kH < 3.0 - 1e-9;
  };
  const SimResult r = Simulate(o);
  for (const SimSample& s : r.samples) {
    const double gap = s.t - 1.98;  // last frame before the gap at t = 1.98 s
    if (s.t < 2.0 || s.t >= 3.0 - 1e-9) {
      EXPECT_FALSE(s.stale) << "t " << s.t;
    } else if (gap > 0.2 + 1e-6) {
      EXPECT_TRUE(s.stale) << "t " << s.t;
    }
  }
  EXPECT_EQ(r.reinitialisations, 1);
  const double gap_err = MaxVelocityError(r, 2.0, 3.0);
  const double rms_after = RmsVelocityError(r, 4.0, 6.0);
  std::printf("[measured] gap: max during %.3g, rms after %.3g m/s\n", gap_err, rms_after);
  EXPECT_LT(gap_err, 0.06);
  EXPECT_LT(rms_after, 0.03);
}

// ---- 6. Accelerometer bias -----------------------------------------------------------------

// A constant bias (0.1, −0.1, 0.2) m/s² on the accelerometer, ideal otherwise. How fast the
// bias is learnt depends on how much white acceleration noise the filter is told of. With
// accel_noise_std 0.02 m/s²/√Hz (an IMU of 0.37 m/s² per 3-ms sample), measured after 10 s:
// bias error 2.6e-4 m/s² (bound 5e-4; the filter's σ_b 6.7e-3), velocity mean over [5, 10] s
// 1.2e-4 m/s per axis (bound 5e-4). With the default 0.2 (white + unmodelled): 1.8e-2 m/s²
// (bound 4e-2; σ_b 6.1e-2) and velocity mean 1.1e-3 m/s (bound 3e-3).
TEST(FeatureEkf, EstimatesAccelerometerBias) {
  struct Case {
    double accel_noise_std, b_bound, v_bound;
  };
  for (const Case& c : {Case{0.02, 5e-4, 5e-4}, Case{0.2, 4e-2, 3e-3}}) {
    SimOptions o;
    o.duration_s = 10.0;
    o.accel_bias = Vec3(0.1, -0.1, 0.2);
    o.params.accel_noise_std_mps2 = c.accel_noise_std;
    const SimResult r = Simulate(o);
    const double b_err = (r.final_state.segment<3>(6) - o.accel_bias).lpNorm<Eigen::Infinity>();
    const Vec3 mean = MeanVelocityError(r, 5.0, 10.0);
    std::printf("[measured] bias (sigma_a %g): b error %.3g m/s² (sigma_b %.3g), v mean %.3g\n",
                c.accel_noise_std, b_err, std::sqrt(r.final_covariance(6, 6)),
                mean.lpNorm<Eigen::Infinity>());
    EXPECT_LT(b_err, c.b_bound) << c.accel_noise_std;
    EXPECT_LT(mean.lpNorm<Eigen::Infinity>(), c.v_bound) << c.accel_noise_std;
  }
}

// ---- 7. Noise consistency ------------------------------------------------------------------

// Accelerometer white noise 0.3 m/s² per sample (density 0.3² · 3 ms, as the filter is told)
// and feature noise 2e-3: the velocity NEES averaged over [1, 10] s, measured 3.77, 3.74, 3.19
// for the seeds 1..3 (dof 3; band 0.3·3 – 3·3), and the RMS error over the filter's own RMS σ,
// measured 1.12, 1.11, 1.03 (band 0.5–2). RMS error 1.4e-2 m/s.
TEST(FeatureEkf, NoiseConsistency) {
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    SimOptions o = NoisyOptions();
    o.duration_s = 10.0;
    o.seed = seed;
    const SimResult r = Simulate(o);
    double nees = 0.0, var_err = 0.0, var_filter = 0.0;
    int n = 0;
    for (const SimSample& s : r.samples) {
      if (s.t < 1.0) continue;
      nees += s.v_err.dot(s.P_vv.ldlt().solve(s.v_err));
      var_err += s.v_err.squaredNorm();
      var_filter += s.P_vv.trace();
      ++n;
    }
    nees /= n;
    const double ratio = std::sqrt(var_err / var_filter);
    std::printf("[measured] seed %d: NEES %.3g, rms/sigma %.3g, rms %.3g m/s\n",
                static_cast<int>(seed), nees, ratio, std::sqrt(var_err / n));
    EXPECT_GT(nees, 0.9);
    EXPECT_LT(nees, 9.0);
    EXPECT_GT(ratio, 0.5);
    EXPECT_LT(ratio, 2.0);
  }
}

// ---- Interface behaviour -------------------------------------------------------------------

ImuReading Hover(double t) {
  ImuReading imu;
  imu.t_s = t;
  imu.specific_force_B = Vec3(0.0, 0.0, -kG);
  return imu;
}

TEST(FeatureEkf, BeforeFirstMeasurementReportsTheHint) {
  FeatureEkf ekf;
  EXPECT_STREQ(ekf.name(), "ekf");
  ekf.OnInnerSample(Hover(0.0), OuterCommand{});
  ekf.OnInnerSample(Hover(0.003), OuterCommand{});
  FeatureVelocityEstimate e = ekf.Estimate(0.003);
  EXPECT_EQ(e.v_V, Vec3::Zero());
  EXPECT_TRUE(std::isnan(e.s123.x()));
  EXPECT_TRUE(std::isnan(e.measurement_t_s));
  ekf.SetVelocityHint(Vec3(0.1, -0.2, 0.3));
  ekf.OnMeasurement(0.03, 0.003, Vec3::Constant(kNaN));
  e = ekf.Estimate(0.003);
  EXPECT_EQ(e.v_V, Vec3(0.1, -0.2, 0.3));
  EXPECT_FALSE(ekf.initialised());
  EXPECT_FALSE(ekf.stale());
  // The first measurement (at an earlier time, within the history) initialises at its time and
  // is propagated to the present with the hover input: v stays the hint.
  ekf.OnMeasurement(0.03, 0.0015, Vec3(0.5, 0.4, 3.0));
  EXPECT_TRUE(ekf.initialised());
  EXPECT_DOUBLE_EQ(ekf.filter_time_s(), 0.003);
  e = ekf.Estimate(0.003);
  EXPECT_LT((e.v_V - Vec3(0.1, -0.2, 0.3)).norm(), 1e-12);
  EXPECT_DOUBLE_EQ(e.measurement_t_s, 0.0015);
  // s moved by −v Δt / Z* over the 1.5 ms.
  EXPECT_NEAR(e.s123.x(), 0.5 - 0.1 * 0.0015, 1e-12);
  EXPECT_NEAR(ekf.covariance()(0, 0), 4e-6 + 0.25 * 0.0015 * 0.0015, 1e-9);
}

TEST(FeatureEkf, RejectsOldAndRepeatedMeasurements) {
  FeatureEkfParams p;
  p.history_s = 0.1;
  FeatureEkf ekf(p);
  for (int i = 0; i <= 100; ++i) ekf.OnInnerSample(Hover(i * kH), OuterCommand{});
  const double now = 100 * kH;
  ekf.OnMeasurement(0.03, now - 0.05, Vec3(0.1, 0.2, 3.0));
  EXPECT_EQ(ekf.rejected_measurements(), 0);
  ekf.OnMeasurement(0.03, now - 0.05, Vec3(0.1, 0.2, 3.0));  // not newer
  EXPECT_EQ(ekf.rejected_measurements(), 1);
  ekf.OnMeasurement(0.03, now - 0.06, Vec3(0.1, 0.2, 3.0));  // older
  EXPECT_EQ(ekf.rejected_measurements(), 2);
  FeatureEkf fresh(p);
  for (int i = 0; i <= 100; ++i) fresh.OnInnerSample(Hover(i * kH), OuterCommand{});
  fresh.OnMeasurement(0.03, now - 0.2, Vec3(0.1, 0.2, 3.0));  // beyond history_s
  EXPECT_EQ(fresh.rejected_measurements(), 1);
  EXPECT_FALSE(fresh.initialised());
  // The history holds history_s plus the entry covering its start.
  EXPECT_LE(fresh.history_size(), static_cast<std::size_t>(0.1 / kH) + 2);
}

TEST(FeatureEkf, NonFiniteImuDoesNotPoisonTheState) {
  FeatureEkf ekf;
  ekf.OnInnerSample(Hover(0.0), OuterCommand{});
  ekf.OnMeasurement(0.03, 0.0, Vec3(0.1, 0.2, 3.0));
  for (int i = 1; i <= 100; ++i) {
    ImuReading imu = Hover(i * kH);
    if (i % 3 == 0) imu.specific_force_B.x() = kNaN;
    if (i % 7 == 0) imu.euler.roll_rad = std::numeric_limits<double>::infinity();
    ekf.OnInnerSample(imu, OuterCommand{});
    if (i % 10 == 0) ekf.OnMeasurement(0.03, i * kH, Vec3(0.1, 0.2, 3.0));
  }
  EXPECT_EQ(ekf.bad_inputs(), 33 + 14 - 4);  // multiples of 3 or 7 in 1..100
  EXPECT_TRUE(ekf.state().allFinite());
  EXPECT_TRUE(ekf.covariance().allFinite());
  EXPECT_LT(ekf.Estimate(100 * kH).v_V.norm(), 1e-3);  // hovering still
}

// ---- 8. Parameters ---------------------------------------------------------------------------

TEST(FeatureEkfParams, ValidateNamesTheField) {
  EXPECT_NO_THROW(FeatureEkfParams{}.Validate());
  FeatureEkfParams p;
  p.accel_noise_std_mps2 = -0.1;
  try {
    p.Validate();
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("accel_noise_std_mps2"), std::string::npos) << e.what();
  }
  p = FeatureEkfParams{};
  p.feature_noise_std = std::nan("");
  EXPECT_THROW(p.Validate(), std::invalid_argument);
  p = FeatureEkfParams{};
  p.history_s = 0.0;
  EXPECT_THROW(FeatureEkf{p}, std::invalid_argument);
  p = FeatureEkfParams{};
  p.gap_reset_s = 0.0;  // never stale: allowed
  EXPECT_NO_THROW(p.Validate());
  p.gap_reset_s = -1.0;
  try {
    p.Validate();
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("gap_reset_s"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace ibvs
