// Inner-loop attitude PD (3.33)–(3.43): Ṁ against finite differences, closed-loop response on
// an independently integrated rigid body (2.6)–(2.7), square-wave tracking (Fig. 3.14), and a
// grid of initial attitudes.
#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <cmath>

#include "control/attitude_pd.hpp"

namespace ibvs {
namespace {

// ---- Rigid-body rotational plant (2.6)–(2.7), RK4 on (R, Ω) --------------------------------
struct RotState {
  Mat3 R_NB = Mat3::Identity();
  Vec3 w_B = Vec3::Zero();
};

struct RotDeriv {
  Mat3 dR;
  Vec3 dw;
};

RotDeriv Deriv(const Mat3& I, const RotState& s, const Vec3& tau) {
  return {s.R_NB * Skew(s.w_B), I.inverse() * (tau - s.w_B.cross(I * s.w_B))};
}

RotState Add(const RotState& s, const RotDeriv& d, double h) {
  return {s.R_NB + h * d.dR, s.w_B + h * d.dw};
}

ImuReading Imu(const RotState& s);

// One RK4 step; tau_of(state) gives the torque (a constant for ZOH, the controller itself for a
// continuous-time loop).
template <class TauFn>
void Rk4StepFn(const Mat3& I, RotState& s, TauFn tau_of, double h) {
  auto deriv = [&](const RotState& x) { return Deriv(I, x, tau_of(x)); };
  const RotDeriv k1 = deriv(s);
  const RotDeriv k2 = deriv(Add(s, k1, h / 2));
  const RotDeriv k3 = deriv(Add(s, k2, h / 2));
  const RotDeriv k4 = deriv(Add(s, k3, h));
  s.R_NB += h / 6 * (k1.dR + 2 * k2.dR + 2 * k3.dR + k4.dR);
  s.w_B += h / 6 * (k1.dw + 2 * k2.dw + 2 * k3.dw + k4.dw);
  // Project back onto SO(3) (polar decomposition).
  Eigen::JacobiSVD<Mat3> svd(s.R_NB, Eigen::ComputeFullU | Eigen::ComputeFullV);
  s.R_NB = svd.matrixU() * svd.matrixV().transpose();
}

void Rk4Step(const Mat3& I, RotState& s, const Vec3& tau, double h) {
  Rk4StepFn(
      I, s, [&](const RotState&) { return tau; }, h);
}

ImuReading Imu(const RotState& s) {
  ImuReading imu;
  imu.euler = EulerFromRotation(s.R_NB);
  imu.w_NB_B = s.w_B;
  imu.euler_rate = BodyRateToEulerRate(imu.euler) * s.w_B;
  return imu;
}

RotState FromEuler(const EulerRPY& e, const Vec3& eta_dot) {
  return {RotationFromEuler(e), EulerRateToBodyRate(e) * eta_dot};
}

constexpr double kSubstep = 0.0005;  // plant integration step, s
constexpr double kInnerTs = 0.003;   // inner-loop period (Ts/10), s

// Closed loop for `duration`; the controller runs every `ctrl_period` (ZOH of τ in between), or
// continuously (evaluated inside every RK4 stage) when ctrl_period == 0.
// `setpoint(t)` gives the set-point, `record(t, imu)` observes every plant sub-step.
template <class SetpointFn, class RecordFn>
void RunClosedLoop(const AttitudePdParams& p, RotState& s, double duration, double ctrl_period,
                   SetpointFn setpoint, RecordFn record) {
  if (ctrl_period == 0.0) {
    const int n = static_cast<int>(std::lround(duration / kSubstep));
    for (int k = 0; k < n; ++k) {
      const double t = k * kSubstep;
      Rk4StepFn(
          p.inertia_B, s,
          [&](const RotState& x) { return AttitudePdTorque(p, setpoint(t), Imu(x)); }, kSubstep);
      record(t + kSubstep, Imu(s));
    }
    return;
  }
  const int n_sub = static_cast<int>(std::lround(ctrl_period / kSubstep));
  const int n_ctrl = static_cast<int>(std::lround(duration / ctrl_period));
  for (int k = 0; k < n_ctrl; ++k) {
    const double t = k * ctrl_period;
    const Vec3 tau = AttitudePdTorque(p, setpoint(t), Imu(s));
    for (int j = 0; j < n_sub; ++j) {
      Rk4Step(p.inertia_B, s, tau, kSubstep);
      record(t + (j + 1) * kSubstep, Imu(s));
    }
  }
}

// Analytic solution of ë = −Kp e − Kd ė (3.43), underdamped (Kd² < 4 Kp).
double AnalyticError(double kp, double kd, double e0, double de0, double t) {
  const double sigma = kd / 2, wd = std::sqrt(kp - sigma * sigma);
  return std::exp(-sigma * t) *
         (e0 * std::cos(wd * t) + (de0 + sigma * e0) / wd * std::sin(wd * t));
}

// ---- (a) Ṁ against central finite differences ----------------------------------------------
TEST(AttitudePd, MdotMatchesFiniteDifferences) {
  const double h = 1e-6;
  for (int i = 0; i < 50; ++i) {
    const Vec3 eta(1.2 * std::sin(1.3 * i), 1.2 * std::cos(0.9 * i), 3.0 * std::sin(0.4 * i));
    const Vec3 eta_dot(2.0 * std::cos(0.5 * i), -1.5 * std::sin(1.7 * i), 1.0 * std::cos(2.1 * i));
    const Mat3 fd = (EulerRateToBodyRate(EulerRPY::from(eta + h * eta_dot)) -
                     EulerRateToBodyRate(EulerRPY::from(eta - h * eta_dot))) /
                    (2 * h);
    EXPECT_LT((EulerRateToBodyRateDerivative(EulerRPY::from(eta), eta_dot) - fd).norm(), 1e-8);
  }
}

// The inversion is exact: with τ from (3.38) the rigid-body (2.7) gives η̈ = τ̃ (3.39).
TEST(AttitudePd, InversionGivesDoubleIntegrator339) {
  AttitudePdParams p;
  p.use_feedforward = true;
  const double h = 1e-6;
  for (int i = 0; i < 30; ++i) {
    const EulerRPY e{1.0 * std::sin(1.3 * i), 1.0 * std::cos(0.9 * i), 3.0 * std::sin(0.4 * i)};
    const Vec3 eta_dot(2.0 * std::cos(0.5 * i), -1.5 * std::sin(1.7 * i), std::cos(2.1 * i));
    AttitudeSetpoint sp;
    sp.euler_d = {0.1, -0.2, 0.3};
    sp.euler_accel_d = Vec3(0.5 * i, -3.0, 1.0);
    RotState s = FromEuler(e, eta_dot);
    const ImuReading imu0 = Imu(s);
    const Vec3 tau = AttitudePdTorque(p, sp, imu0);
    const Vec3 tau_virtual = AttitudePdVirtualInput(p, sp, imu0);
    // η̈ by central differences of η̇ along the exact flow (tiny RK4 steps forward and back).
    RotState fwd = s, bwd = s;
    Rk4Step(p.inertia_B, fwd, tau, h);
    Rk4Step(p.inertia_B, bwd, tau, -h);
    const Vec3 eta_ddot = (Imu(fwd).euler_rate - Imu(bwd).euler_rate) / (2 * h);
    EXPECT_LT((eta_ddot - tau_virtual).norm(), 1e-3 * (1.0 + tau_virtual.norm())) << i;
  }
}

// ---- (b) step response against the analytic second-order response (3.43) -------------------
// Continuous-time controller (τ evaluated inside every RK4 stage, 0.5 ms steps): max deviation
// < 1e-7 rad on a 0.2 rad step (i.e. the closed loop *is* (3.43) up to integration error). ZOH at
// the inner period 0.003 s: max deviation < 1e-2 rad, and converged to < 1e-6 rad after 0.5 s.
void StepResponse(double ctrl_period, double tol_follow, double* max_dev_out) {
  const AttitudePdParams p;
  AttitudeSetpoint sp;
  sp.euler_d = {0.2, -0.2, 0.2};  // steps on all three axes at once
  RotState s = FromEuler({0.0, 0.0, 0.0}, Vec3::Zero());
  double max_dev = 0.0;
  Vec3 final_err = Vec3::Zero();
  RunClosedLoop(
      p, s, 1.0, ctrl_period, [&](double) { return sp; },
      [&](double t, const ImuReading& imu) {
        const Vec3 e = imu.euler.vec() - sp.euler_d.vec();
        for (int i = 0; i < 3; ++i) {
          const double ref = AnalyticError(p.kp[i], p.kd[i], -0.2 * (i == 1 ? -1 : 1), 0.0, t);
          max_dev = std::max(max_dev, std::abs(e[i] - ref));
        }
        final_err = e;
      });
  EXPECT_LT(max_dev, tol_follow);
  EXPECT_LT(final_err.cwiseAbs().maxCoeff(), 1e-6);
  *max_dev_out = max_dev;
}

TEST(AttitudePd, StepFollowsAnalyticResponseContinuous) {
  double dev = 0;
  StepResponse(0.0, 1e-7, &dev);
  RecordProperty("max_deviation_rad", std::to_string(dev));
  std::printf("continuous controller: max |e - e_analytic| = %.3e rad\n", dev);
}

TEST(AttitudePd, StepFollowsAnalyticResponseZoh3ms) {
  double dev = 0;
  StepResponse(kInnerTs, 1e-2, &dev);
  std::printf("ZOH 3 ms controller:   max |e - e_analytic| = %.3e rad\n", dev);
}

// ---- (b) square-wave tracking like Fig. 3.14 ------------------------------------------------
// Same ±0.2 rad square wave (period 2 s) on roll, pitch and yaw, controller at 0.003 s (ZOH).
// Bounds: overshoot beyond the new level < 0.01 rad; |e| < 1e-3 rad from 0.2 s after each edge.
TEST(AttitudePd, SquareWaveTrackingFig314) {
  const AttitudePdParams p;
  const double amp = 0.2, period = 2.0;
  auto setpoint = [&](double t) {
    const double level = std::fmod(t, period) < period / 2 ? amp : -amp;
    AttitudeSetpoint sp;
    sp.euler_d = {level, level, level};
    return sp;
  };
  RotState s = FromEuler({0.0, 0.0, 0.0}, Vec3::Zero());
  double max_overshoot = 0.0, max_settled_err = 0.0;
  RunClosedLoop(p, s, 6.0, kInnerTs, setpoint, [&](double t, const ImuReading& imu) {
    // Set-point the controller currently holds (it changes on controller instants).
    const double t_ctrl = std::floor((t - 1e-9) / kInnerTs) * kInnerTs;
    const double level = setpoint(t_ctrl).euler_d.roll_rad;
    const double since_edge = std::fmod(t_ctrl, period / 2);
    for (int i = 0; i < 3; ++i) {
      const double y = imu.euler.vec()[i];
      max_overshoot = std::max(max_overshoot, level > 0 ? y - level : level - y);
      if (since_edge > 0.2) max_settled_err = std::max(max_settled_err, std::abs(y - level));
    }
  });
  std::printf("square wave: overshoot %.3e rad, settled error %.3e rad\n", max_overshoot,
              max_settled_err);
  EXPECT_LT(max_overshoot, 0.01);
  EXPECT_LT(max_settled_err, 1e-3);
}

// Feed-forward (3.40) with a smooth reference: tracking error stays tiny throughout.
TEST(AttitudePd, FeedforwardTracksSinusoid) {
  AttitudePdParams p;
  p.use_feedforward = true;
  const double w = 2.0 * M_PI / 2.0, amp = 0.2;
  auto setpoint = [&](double t) {
    AttitudeSetpoint sp;
    sp.euler_d = EulerRPY::from(Vec3::Constant(amp * std::sin(w * t)));
    sp.euler_rate_d = Vec3::Constant(amp * w * std::cos(w * t));
    sp.euler_accel_d = Vec3::Constant(-amp * w * w * std::sin(w * t));
    return sp;
  };
  RotState s = FromEuler({0.0, 0.0, 0.0}, Vec3::Constant(amp * w));
  double max_err = 0.0;
  RunClosedLoop(p, s, 4.0, kInnerTs, setpoint, [&](double t, const ImuReading& imu) {
    max_err =
        std::max(max_err, (imu.euler.vec() - setpoint(t).euler_d.vec()).cwiseAbs().maxCoeff());
  });
  std::printf("feed-forward sinusoid: max error %.3e rad\n", max_err);
  EXPECT_LT(max_err, 2e-3);
}

// ---- Yaw wrap: the short way round ---------------------------------------------------------
TEST(AttitudePd, YawErrorWrapped) {
  const AttitudePdParams p;
  AttitudeSetpoint sp;
  sp.euler_d = {0.0, 0.0, 3.0};
  ImuReading imu;
  imu.euler = {0.0, 0.0, -3.0};
  // Error η_d − η = 6 rad wraps to 6 − 2π ≈ −0.283 rad: negative yaw torque.
  const Vec3 tv = AttitudePdVirtualInput(p, sp, imu);
  EXPECT_NEAR(tv.z(), p.kp.z() * (6.0 - 2 * M_PI), 1e-9);
  EXPECT_LT(AttitudePdTorque(p, sp, imu).z(), 0.0);
}

// ---- (c) grid of initial attitudes and rates -------------------------------------------------
// roll, pitch ∈ {−1.2, −0.6, 0, 0.6, 1.2} rad, yaw ∈ {−3, 0, 3} rad, η̇ ∈ {−2, 0, 2}³ rad/s;
// set-point (0.1, −0.1, 3.0) (yaw −3 crosses ±π). Controller at 0.003 s with ZOH.
// After 1.5 s every case is within 1e-6 rad of the set-point, never NaN.
TEST(AttitudePd, GridOfInitialAttitudesConverges) {
  const AttitudePdParams p;
  AttitudeSetpoint sp;
  sp.euler_d = {0.1, -0.1, 3.0};
  const double rp[] = {-1.2, -0.6, 0.0, 0.6, 1.2};
  const double yaws[] = {-3.0, 0.0, 3.0};
  const double rates[] = {-2.0, 0.0, 2.0};
  int cases = 0;
  double worst = 0.0;
  for (double r : rp)
    for (double pt : rp)
      for (double y : yaws)
        for (double dr : rates)
          for (double dp : rates)
            for (double dy : rates) {
              RotState s = FromEuler({r, pt, y}, Vec3(dr, dp, dy));
              bool finite = true;
              RunClosedLoop(
                  p, s, 1.5, kInnerTs, [&](double) { return sp; },
                  [&](double, const ImuReading& imu) {
                    finite = finite && imu.euler.vec().allFinite() && imu.euler_rate.allFinite();
                  });
              ASSERT_TRUE(finite);
              const ImuReading imu = Imu(s);
              Vec3 err;
              for (int i = 0; i < 3; ++i)
                err[i] = WrapAngle(imu.euler.vec()[i] - sp.euler_d.vec()[i]);
              worst = std::max(worst, err.cwiseAbs().maxCoeff());
              EXPECT_LT(err.cwiseAbs().maxCoeff(), 1e-6) << r << " " << pt << " " << y;
              ++cases;
            }
  std::printf("grid: %d cases, worst final error %.3e rad\n", cases, worst);
}

}  // namespace
}  // namespace ibvs
