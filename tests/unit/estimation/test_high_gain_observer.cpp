// High-gain observer (3.1)–(3.11): the corrected model against point geometry, the transformed
// dynamics (3.5) against the original equations, convergence on simulated trajectories, camera
// ZOH, and the discrete error dynamics.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>

#include "estimation/high_gain_observer.hpp"
#include "feature_truth.hpp"

namespace ibvs {
namespace {

using test::kZ;

// ---- Truth model: (2.28) + (3.2), x = (s1, s2, s3, v1, v2, v3) (feature_truth.hpp) ----------
using test::Vec6d;

using test::Rk4;
using test::TrueDynamics;

// Outer-loop command, held over each Ts = 0.03 s period, with ψ̇ ≠ 0.
OuterCommand Command(double t) {
  const double tk = std::floor(t / 0.03 + 1e-9) * 0.03;
  OuterCommand u;
  u.psi_rate_d = 0.3 * std::sin(2.0 * tk) + 0.1;
  u.f_V = Vec3(0.5 * std::sin(3.0 * tk), 0.4 * std::cos(2.0 * tk), 0.2 * std::sin(tk));
  return u;
}

Vec6d InitialTruth() {
  Vec6d x;
  x << 0.881, 0.764, 3.0, 0.5, -0.3, 0.2;  // §3.8.1 moments, non-zero velocity
  return x;
}

// ---- Erratum: sign of s1 ψ̇ in ṡ2, from the point geometry (independent of (2.28)) ----------
// s1 = p̄x^v/Z*, s2 = p̄y^v/Z*, s3 = Z/Z* with p̄^v = Rz(ψ)ᵀ (P̄ − O) (2.22), (2.27), (2.30).
TEST(HighGainObserver, ErratumSignOfS1PsiDotInS2Dot) {
  const Vec3 Pbar_N(0.1, -0.2, 0.0);  // target barycentre in N
  const Vec3 v_N(0.3, -0.4, 0.25);    // camera velocity in N (constant)
  const double psi0 = 0.7, w = 0.5;   // yaw and yaw rate
  auto moments = [&](double t) {
    const Vec3 O_N = Vec3(-1.0, -0.6, -3.0) + v_N * t;
    const Vec3 p_V = Rz(psi0 + w * t).transpose() * (Pbar_N - O_N);
    return Vec3(p_V.x() / kZ, p_V.y() / kZ, p_V.z() / kZ);
  };
  const double t = 0.4, h = 1e-6;
  const Vec3 s = moments(t);
  const Vec3 sdot_fd = (moments(t + h) - moments(t - h)) / (2 * h);
  const Vec3 v_V = Rz(psi0 + w * t).transpose() * v_N;
  const double s2dot_228 = -v_V.y() / kZ - s.x() * w;       // (2.28)
  const double s2dot_thesis33 = -v_V.y() / kZ + s.x() * w;  // thesis (3.3), ẋ2
  EXPECT_NEAR(sdot_fd.y(), s2dot_228, 1e-8);
  EXPECT_GT(std::abs(sdot_fd.y() - s2dot_thesis33), 0.1);
  EXPECT_NEAR(sdot_fd.x(), -v_V.x() / kZ + s.y() * w, 1e-8);  // ẋ1 of (3.3) is right
  EXPECT_NEAR(sdot_fd.z(), -v_V.z() / kZ, 1e-8);
}

// The thesis's own (3.4) ξ4 = −v2/Z* + s1 ψ̇ is not inverted by its (3.11); the corrected map is.
TEST(HighGainObserver, CorrectedMap34IsInvertedBy311) {
  const Vec3 s(0.881, 0.764, 3.0), v(0.5, -0.3, 0.2);
  const double w = 0.4;
  const Vec6 xi = ObserverXiFromState(s, v, w, kZ);
  EXPECT_LT((ObserverVelocityFromXi(xi, w, kZ) - v).norm(), 1e-15);
  Vec6 xi_thesis = xi;
  xi_thesis[3] = -v.y() / kZ + s.x() * w;
  EXPECT_NEAR((ObserverVelocityFromXi(xi_thesis, w, kZ) - v).y(), -2.0 * kZ * s.x() * w, 1e-15);
}

// ---- (a) transformed dynamics (3.5) against the original equations --------------------------
// Along an RK4 trajectory of (2.28)+(3.2) with u held per 0.03 s period, the central difference
// of ξ(t) = 𝓗(x(t), u) equals A ξ + B Δ(ξ, u) to 1e-6.
TEST(HighGainObserver, TransformedDynamicsMatchOriginal) {
  Vec6d x = InitialTruth();
  const double h = 1e-4;
  double worst = 0.0;
  for (int k = 0; k < 20000; ++k) {  // 2 s
    const double t = k * h;
    const OuterCommand u = Command(t);
    if (k % 50 == 25) {  // mid-period, away from command switches
      auto xi_of = [&](const Vec6d& xs) {
        return ObserverXiFromState(xs.head<3>(), xs.tail<3>(), u.psi_rate_d, kZ);
      };
      Vec6d xf = x, xb = x;
      Rk4(xf, u, 1e-5);
      Rk4(xb, u, -1e-5);
      const Vec6 fd = (xi_of(xf) - xi_of(xb)) / 2e-5;
      const Vec6 model = ObserverTransformedDynamics(xi_of(x), u, kZ);
      worst = std::max(worst, (fd - model).cwiseAbs().maxCoeff());
    }
    Rk4(x, u, h);
  }
  std::printf("max |dξ/dt_fd − (Aξ + BΔ)| = %.3e\n", worst);
  EXPECT_LT(worst, 1e-6);
}

// ---- Closed simulation harness ----------------------------------------------------------------
struct RunResult {
  double max_err_after_0p1 = 0.0;
  double max_err_after_0p2 = 0.0;
  double max_err_transient = 0.0;
  bool finite = true;
};

// Truth at 0.5 ms; observer every obs_dt; camera sample every cam_dt (the last frame is held
// in between); optional target loss window (y = NaN). Each Update gets the measurement taken at
// the end of its step and the command applied over the step (the observer's contract). The
// observer is first called at t = 0 (initialisation), then every obs_dt.
RunResult RunObserver(HighGainObserverParams prm, double obs_dt, double cam_dt, double duration,
                      double loss_from = -1.0, double loss_to = -1.0,
                      bool nan_between_frames = false) {
  HighGainObserver obs(prm);
  Vec6d x = InitialTruth();
  const double h = 0.0005;
  const int n_obs = static_cast<int>(std::lround(obs_dt / h));
  const int n_cam = static_cast<int>(std::lround(cam_dt / h));
  const int n = static_cast<int>(std::lround(duration / h));
  Vec3 frame = x.head<3>();
  RunResult r;
  obs.Update(obs_dt, frame, Command(0.0));
  for (int k = 0; k < n; k += n_obs) {
    const OuterCommand u = Command(k * h);
    bool new_frame = false;
    for (int j = 0; j < n_obs; ++j) {
      Rk4(x, Command((k + j) * h), h);
      if ((k + j + 1) % n_cam == 0) {
        frame = x.head<3>();
        new_frame = true;
      }
    }
    const double t_next = (k + n_obs) * h;
    Vec3 y = frame;
    if (nan_between_frames && !new_frame) y = Vec3::Constant(kNaN);
    if (t_next >= loss_from && t_next < loss_to) y = Vec3::Constant(kNaN);
    obs.Update(obs_dt, y, u);
    const double err = (obs.estimate().v_V - x.tail<3>()).cwiseAbs().maxCoeff();
    r.finite = r.finite && obs.xi().allFinite();
    r.max_err_transient = std::max(r.max_err_transient, err);
    if (loss_to > 0 && t_next >= loss_from && t_next < loss_to + 0.3) continue;
    if (t_next > 0.1) r.max_err_after_0p1 = std::max(r.max_err_after_0p1, err);
    if (t_next > 0.2) r.max_err_after_0p2 = std::max(r.max_err_after_0p2, err);
  }
  return r;
}

// ---- (b) convergence with exact measurements at every observer step --------------------------
// Observer at 0.003 s, y exact each step, ψ̇ ≠ 0 and time-varying. Bounds (m/s, max over axes):
//   first-measurement init: < 2e-3 after 0.1 s;  zero init: < 5e-2 after 0.1 s, < 2e-3 after 0.2 s.
TEST(HighGainObserver, ConvergesBothInits) {
  HighGainObserverParams prm;
  prm.init = HighGainObserverParams::Init::kFirstMeasurement;
  const RunResult a = RunObserver(prm, 0.003, 0.003, 3.0);
  prm.init = HighGainObserverParams::Init::kZero;
  const RunResult b = RunObserver(prm, 0.003, 0.003, 3.0);
  std::printf("first-measurement init: peak %.3g, after 0.1 s %.3e, after 0.2 s %.3e m/s\n",
              a.max_err_transient, a.max_err_after_0p1, a.max_err_after_0p2);
  std::printf("zero init:              peak %.3g, after 0.1 s %.3e, after 0.2 s %.3e m/s\n",
              b.max_err_transient, b.max_err_after_0p1, b.max_err_after_0p2);
  EXPECT_TRUE(a.finite && b.finite);
  EXPECT_LT(a.max_err_after_0p1, 2e-3);
  EXPECT_LT(b.max_err_after_0p1, 5e-2);
  EXPECT_LT(b.max_err_after_0p2, 2e-3);
  // Peaking: the zero init transient is far larger (thesis Fig. 3.6 vs 3.7).
  EXPECT_GT(b.max_err_transient, 10.0 * a.max_err_transient);
}

// Sub-stepping changes little at 0.003 s but is consistent.
TEST(HighGainObserver, SubstepsConsistent) {
  HighGainObserverParams prm;
  prm.substeps = 6;
  const RunResult r = RunObserver(prm, 0.003, 0.003, 2.0);
  std::printf("substeps=6: after 0.1 s %.3e m/s\n", r.max_err_after_0p1);
  EXPECT_LT(r.max_err_after_0p1, 2e-3);
}

// Without the re-mapping on ψ̇ jumps, every command switch kicks v̂ by Z* s ∆ψ̇.
TEST(HighGainObserver, RemapOnYawRateJumpsKeepsEstimateContinuous) {
  HighGainObserverParams prm;
  const RunResult with = RunObserver(prm, 0.003, 0.003, 3.0);
  prm.remap_on_input_change = false;
  const RunResult without = RunObserver(prm, 0.003, 0.003, 3.0);
  std::printf("after 0.2 s: remap %.3e, no remap %.3e m/s\n", with.max_err_after_0p2,
              without.max_err_after_0p2);
  EXPECT_LT(with.max_err_after_0p2, 0.5 * without.max_err_after_0p2);
}

// ---- (c) camera frames every 0.03 s -------------------------------------------------------
// (i) observer once per frame, dt = 0.03 s (FOH between frames) — the recommended use;
// (ii) observer at the inner rate 0.003 s, y = NaN between frames (prediction) and the frame at
// its instant — a misuse, shown to diverge: per frame the error map is Φ(3 ms)·P(27 ms), whose
// spectral radius is ≈ 1.196 > 1; (iii) observer at 0.003 s fed the held frame (staircase y:
// stable but inaccurate); (iv) = (i) with a 0.3 s target loss (prediction only); (v) = (i) with
// 10 substeps. Bounds after 0.2 s (excluding 0.3 s after the loss): (i), (iv), (v) < 1e-2 m/s,
// (iii) < 1.5 m/s, all finite except (ii), which exceeds 1 m/s.
TEST(HighGainObserver, StableWithCameraFrames) {
  const HighGainObserverParams prm;
  const RunResult frame = RunObserver(prm, 0.03, 0.03, 4.0);
  const RunResult predict = RunObserver(prm, 0.003, 0.03, 4.0, -1, -1, true);
  const RunResult stair = RunObserver(prm, 0.003, 0.03, 4.0);
  const RunResult lost = RunObserver(prm, 0.03, 0.03, 4.0, 1.0, 1.3);
  HighGainObserverParams prm10 = prm;
  prm10.substeps = 10;
  const RunResult sub = RunObserver(prm10, 0.03, 0.03, 4.0);
  std::printf("(i)   observer per frame (30 ms):      after 0.2 s %.3e m/s\n",
              frame.max_err_after_0p2);
  std::printf("(ii)  3 ms, NaN between frames:        after 0.2 s %.3e m/s\n",
              predict.max_err_after_0p2);
  std::printf("(iii) 3 ms, held frame (staircase):    after 0.2 s %.3e m/s\n",
              stair.max_err_after_0p2);
  std::printf("(iv)  per frame, 0.3 s target loss:    after 0.2 s %.3e m/s, peak %.3g\n",
              lost.max_err_after_0p2, lost.max_err_transient);
  std::printf("(v)   per frame, 10 substeps:          after 0.2 s %.3e m/s\n",
              sub.max_err_after_0p2);
  EXPECT_TRUE(frame.finite && stair.finite && lost.finite && sub.finite);
  EXPECT_LT(frame.max_err_after_0p2, 1e-2);
  EXPECT_LT(sub.max_err_after_0p2, 1e-2);
  EXPECT_GT(predict.max_err_after_0p2, 1.0);
  EXPECT_LT(stair.max_err_after_0p2, 1.5);
  EXPECT_LT(lost.max_err_after_0p2, 1e-2);
}

// ---- (c') gaps: bounded prediction, frozen estimate, re-initialisation -----------------------
// Camera every 0.03 s; no measurement over [1, 4) s while an unmodelled acceleration of
// 0.5 m/s² (a gust through drag, say) acts on v1 — the observer's model cannot know it.
// gap_reset_s = 0 (the thesis): the prediction integrates the model for the whole gap and
// ends it with at least the 3 s × 0.5 m/s² = 1.5 m/s of the unmodelled acceleration (more
// through the ψ̇ coupling of the drifting ŝ): > 1 m/s. Default 0.2 s: the prediction stops
// at the 7th missing frame (0.21 s > 0.2 s), the estimate is frozen, and the first frame after
// the gap re-initialises ξ̂ from the velocity hint (here the true velocity, as an ideal onboard
// velocity sensor would give): v̂ equals the hint there and the error is < 1e-2 m/s 0.2 s later.
struct GapRun {
  double err_end_of_gap = 0.0;  ///< at the last frame of the gap
  double err_after_0p2 = 0.0;
  double frozen_drift = 0.0;  ///< largest change of v̂ while stale
  int stale_from_frame = -1;  ///< first missing frame (1-based) reported stale
  long reinitialisations = 0;
  double hint_mismatch = 0.0;  ///< |v̂ − hint| at the first frame after the gap
};

GapRun RunGap(double gap_reset_s) {
  HighGainObserverParams prm;
  prm.gap_reset_s = gap_reset_s;
  HighGainObserver obs(prm);
  Vec6d x = InitialTruth();
  const double h = 0.0005, ts = 0.03;
  obs.Update(ts, x.head<3>(), Command(0.0));
  GapRun g;
  Vec3 frozen = Vec3::Constant(kNaN);
  int missing = 0;
  for (int k = 1; k * ts <= 5.0 + 1e-9; ++k) {
    const double t0 = (k - 1) * ts, t1 = k * ts;
    const OuterCommand u = Command(t0);
    const bool lost = t1 >= 1.0 && t1 < 4.0;
    for (int j = 0; j < 60; ++j) {
      Rk4(x, u, h);
      if (lost) x[3] += 0.5 * h;  // unmodelled acceleration on v1
    }
    obs.SetVelocityHint(x.tail<3>());
    obs.Update(ts, lost ? Vec3::Constant(kNaN) : Vec3(x.head<3>()), u);
    const Vec3 v_hat = obs.estimate().v_V;
    const double err = (v_hat - x.tail<3>()).norm();
    if (lost) {
      ++missing;
      if (obs.stale() && g.stale_from_frame < 0) {
        g.stale_from_frame = missing;
        frozen = v_hat;
      }
      if (obs.stale()) g.frozen_drift = std::max(g.frozen_drift, (v_hat - frozen).norm());
      g.err_end_of_gap = err;
    } else if (t1 >= 4.0 && t1 < 4.0 + ts) {
      g.hint_mismatch = err;  // the hint is the truth
    } else if (t1 > 4.2) {
      g.err_after_0p2 = std::max(g.err_after_0p2, err);
    }
  }
  g.reinitialisations = obs.reinitialisations();
  return g;
}

TEST(HighGainObserver, GapsStopThePredictionAndReinitialiseFromTheHint) {
  const GapRun thesis = RunGap(0.0), reset = RunGap(0.2);
  std::printf(
      "3-s gap, 0.5 m/s^2 unmodelled: thesis error at the end of the gap %.3f m/s; "
      "reset: stale from frame %d, frozen drift %.1e, error at return %.1e, after 0.2 s "
      "%.1e m/s\n",
      thesis.err_end_of_gap, reset.stale_from_frame, reset.frozen_drift, reset.hint_mismatch,
      reset.err_after_0p2);
  EXPECT_EQ(thesis.stale_from_frame, -1);
  EXPECT_EQ(thesis.reinitialisations, 0);
  EXPECT_GT(thesis.err_end_of_gap, 1.0);
  EXPECT_EQ(reset.stale_from_frame, 7);
  EXPECT_EQ(reset.frozen_drift, 0.0);
  EXPECT_EQ(reset.reinitialisations, 1);
  EXPECT_LT(reset.hint_mismatch, 1e-12);
  EXPECT_LT(reset.err_after_0p2, 1e-2);
}

// ---- (d) discrete error dynamics ---------------------------------------------------------------
// Spectral radius of the one-update error transition < 1 for dt up to 0.03 s, ψ̇ up to 2 rad/s,
// 1 or 10 substeps. At ψ̇ = 0 the eigenvalues are exactly e^{−100 dt} and e^{−900 dt}; forward
// Euler (1 + λ dt) would already be unstable at dt = 0.003 (|1 − 2.7| > 1).
TEST(HighGainObserver, DiscreteErrorDynamicsStable) {
  for (int substeps : {1, 10}) {
    HighGainObserverParams prm;
    prm.substeps = substeps;
    HighGainObserver obs(prm);
    for (double dt : {0.0005, 0.001, 0.003, 0.01, 0.03}) {
      for (double w : {0.0, 0.4, 2.0}) {
        const Mat6 T = obs.ErrorTransition(dt, w);
        const double rho = T.eigenvalues().cwiseAbs().maxCoeff();
        EXPECT_LT(rho, 1.0) << "dt " << dt << " w " << w << " substeps " << substeps;
        if (w == 0.0) {
          EXPECT_NEAR(rho, std::exp(-100.0 * dt), 1e-9);
        }
      }
    }
  }
  EXPECT_GT(std::abs(1.0 - 900.0 * 0.003), 1.0);
}

// Error transition predicts the actual error propagation exactly (Δ is affine in ξ).
TEST(HighGainObserver, ErrorTransitionMatchesObserver) {
  HighGainObserverParams prm;
  prm.substeps = 3;
  const double dt = 0.01, w = 0.4;
  OuterCommand u;
  u.psi_rate_d = w;
  u.f_V = Vec3(0.3, -0.2, 0.1);
  // A true trajectory of the transformed system needs the exact ξ flow: use ξ with Δ held over
  // sub-steps — compare two observers started at different ξ̂ with the same y: their difference
  // evolves with the error transition's linear part at y fixed (difference of two estimates).
  HighGainObserver a(prm), b(prm);
  Vec6 xa, xb;
  xa << 0.8, 0.1, 0.7, -0.2, 3.0, 0.05;
  xb = xa + (Vec6() << 0.01, -0.2, 0.02, 0.3, -0.01, 0.1).finished();
  a.Reset(xa, w);
  b.Reset(xb, w);
  const Vec3 y(0.81, 0.69, 2.99);
  a.Update(dt, y, u);
  b.Update(dt, y, u);
  // For two estimates with the same y: d ← (Φ + Γ_B J_Δ) d per sub-step.
  const Mat6 T = a.ErrorTransition(dt, w);
  EXPECT_LT(((b.xi() - a.xi()) - T * (xb - xa)).norm(), 1e-12);
}

}  // namespace
}  // namespace ibvs
