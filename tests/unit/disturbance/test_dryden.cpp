// Dryden turbulence: low-altitude scales, analytic spectra, exact discretisation, and the
// statistics (variance, PSD by Welch's method, autocorrelation) of long seeded samples.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <stdexcept>
#include <vector>

#include "disturbance/dryden.hpp"
#include "support/welch.hpp"

namespace ibvs {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Reference values computed by hand (Python) from the MIL-F-8785C formulas, h in ft.
TEST(DrydenScales, LowAltitudeFormulas) {
  // h = 3 m (9.84 ft → clamped to 10 ft), W20 = 15 kt.
  const DrydenScales a = DrydenLowAltitudeScales(3.0, 15.0 * kKnotsToMps);
  EXPECT_NEAR(a.L_u_m, 23.054800611602, 1e-9);
  EXPECT_NEAR(a.L_v_m, a.L_u_m, 1e-12);
  EXPECT_NEAR(a.L_w_m, 3.048, 1e-12);
  EXPECT_NEAR(a.sigma_w_mps, 0.771666666667, 1e-9);
  EXPECT_NEAR(a.sigma_u_mps, 1.514764819123, 1e-9);
  EXPECT_NEAR(a.sigma_v_mps, a.sigma_u_mps, 1e-12);
  // h = 100 ft, W20 = 30 kt.
  const DrydenScales b = DrydenLowAltitudeScales(30.48, 30.0 * kKnotsToMps);
  EXPECT_NEAR(b.L_u_m, 153.975613279083, 1e-8);
  EXPECT_NEAR(b.L_w_m, 30.48, 1e-12);
  EXPECT_NEAR(b.sigma_w_mps, 1.543333333333, 1e-9);
  EXPECT_NEAR(b.sigma_u_mps, 2.648126513686, 1e-9);
  // h = 1000 ft: the low-altitude model meets the medium-altitude one (L = 1000 ft, σ_u = σ_w).
  const DrydenScales c = DrydenLowAltitudeScales(304.8, 10.0);
  EXPECT_NEAR(c.L_u_m, 304.8, 1e-9);
  EXPECT_NEAR(c.L_w_m, 304.8, 1e-9);
  EXPECT_NEAR(c.sigma_u_mps, c.sigma_w_mps, 1e-12);
  // Below 10 ft the 10-ft values apply; above 1000 ft and bad inputs are rejected.
  const DrydenScales d = DrydenLowAltitudeScales(0.5, 15.0 * kKnotsToMps);
  EXPECT_DOUBLE_EQ(d.L_u_m, a.L_u_m);
  EXPECT_THROW(DrydenLowAltitudeScales(305.0, 5.0), std::invalid_argument);
  EXPECT_THROW(DrydenLowAltitudeScales(3.0, -1.0), std::invalid_argument);
  EXPECT_THROW(DrydenLowAltitudeScales(NAN, 1.0), std::invalid_argument);
}

// ∫_0^∞ Φ dω = σ² (trapezoid on ω = (V/L) tan θ, θ ∈ [0, π/2)), tolerance 1e-6 relative.
TEST(DrydenSpectra, IntegrateToVariance) {
  const double L = 23.0, sigma = 1.3, V = 4.0;
  double su = 0.0, sv = 0.0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double th = (i + 0.5) * (kPi / 2) / n;
    const double w = V / L * std::tan(th),
                 dw = V / L / (std::cos(th) * std::cos(th)) * (kPi / 2) / n;
    su += DrydenPsdLongitudinal(w, L, sigma, V) * dw;
    sv += DrydenPsdTransverse(w, L, sigma, V) * dw;
  }
  EXPECT_NEAR(su / (sigma * sigma), 1.0, 1e-6);
  EXPECT_NEAR(sv / (sigma * sigma), 1.0, 1e-6);
}

// |H(jω)|² = |C (jωI − A)^{-1} B|² of the state-space realisation equals the analytic
// one-sided PSD (noise of intensity q gives the variance (q/π)∫_0^∞ |H|² dω; here q = π),
// tolerance 1e-12 relative.
TEST(DrydenFilter, RealisationMatchesSpectrum) {
  const double L = 7.0, sigma = 0.8, V = 3.0, a = V / L;
  for (auto form : {DrydenAxisForm::kLongitudinal, DrydenAxisForm::kTransverse}) {
    const DrydenAxisFilter f = DiscretizeDrydenAxis(form, L, sigma, V, 0.001);
    for (double w : {0.0, 0.01, 0.3, 1.0, 5.0, 80.0}) {
      const std::complex<double> s(0.0, w);
      // (sI − A)^{-1} B with A = [−a 0; 1 −a], B = [1; 0]: [1/(s+a); 1/(s+a)²].
      const std::complex<double> g = f.C(0) / (s + a) + f.C(1) / ((s + a) * (s + a));
      const double phi_ss = std::norm(g);
      const double phi = form == DrydenAxisForm::kLongitudinal
                             ? DrydenPsdLongitudinal(w, L, sigma, V)
                             : DrydenPsdTransverse(w, L, sigma, V);
      EXPECT_NEAR(phi_ss / phi, 1.0, 1e-12) << "ω = " << w;
    }
  }
}

// Exact discretisation: A_d = e^{Ah} (Taylor series to 40 terms), Q_d = π∫e^{As}BBᵀe^{Aᵀs}ds
// (composite Simpson, 2000 panels), and the stationary covariance is invariant:
// P = A_d P A_dᵀ + Q_d. Checked on both sides of the series/closed-form switch (2ah = 1).
TEST(DrydenFilter, ExactDiscretisation) {
  const double L = 10.0;
  for (double V : {0.5, 3.0, 10.0}) {
    for (double h : {1e-4, 1e-3, 0.02, 10.0 / 6.0 - 1e-9, 10.0 / 6.0 + 1e-9, 0.5, 3.0}) {
      const DrydenAxisFilter f = DiscretizeDrydenAxis(DrydenAxisForm::kTransverse, L, 1.0, V, h);
      const double a = V / L;
      Eigen::Matrix2d A;
      A << -a, 0.0, 1.0, -a;
      Eigen::Matrix2d expA = Eigen::Matrix2d::Identity(), term = Eigen::Matrix2d::Identity();
      for (int k = 1; k < 40; ++k) {
        term = term * A * h / k;
        expA += term;
      }
      EXPECT_LT((f.A_d - expA).norm() / expA.norm(), 1e-12) << "V=" << V << " h=" << h;
      // Simpson on q(s) = π e^{-2as} [1 s; s s²].
      const int m = 2000;
      Eigen::Matrix2d Q = Eigen::Matrix2d::Zero();
      for (int i = 0; i <= m; ++i) {
        const double s = h * i / m;
        const double wgt = (i == 0 || i == m) ? 1.0 : (i % 2 ? 4.0 : 2.0);
        Eigen::Matrix2d q;
        q << 1.0, s, s, s * s;
        Q += wgt * kPi * std::exp(-2 * a * s) * q;
      }
      Q *= h / (3.0 * m);
      EXPECT_LT((f.Q_d - Q).norm() / Q.norm(), 1e-10) << "V=" << V << " h=" << h;
      EXPECT_LT((f.Q_chol * f.Q_chol.transpose() - f.Q_d).norm() / f.Q_d.norm(), 1e-12);
      const Eigen::Matrix2d P1 = f.A_d * f.P_stat * f.A_d.transpose() + f.Q_d;
      EXPECT_LT((P1 - f.P_stat).norm() / f.P_stat.norm(), 1e-12) << "V=" << V << " h=" << h;
      // Output variance of the stationary state = σ².
      EXPECT_NEAR(f.C * f.P_stat * f.C.transpose(), 1.0, 1e-12);
    }
  }
}

// Long sample at the physics rate dt = 1 ms (8000 s, 8e6 steps): per-axis sample variance vs
// σ² (tolerance 5 %; expected 1-sigma scatter ≈ 1.6 % for u with τ = L/V = 1 s) and the Welch
// PSD (segments 2^16 = 65.5 s, Hann, 50 % overlap, ≈ 243 averages) against the analytic PSD,
// averaged over octave bands from 0.1 to 25.6 Hz (tolerance 10 % per band; expected scatter
// ≈ 3.5 % in the lowest band, less above).
TEST(DrydenStatistics, VarianceAndWelchPsdAtPhysicsRate) {
  DrydenScales s;
  s.L_u_m = 10.0;
  s.L_v_m = 10.0;
  s.L_w_m = 3.0;
  s.sigma_u_mps = 1.5;
  s.sigma_v_mps = 1.2;
  s.sigma_w_mps = 0.7;
  const double V = 10.0, dt = 0.001, fs = 1.0 / dt;
  DrydenTurbulence turb(s, V, Vec3::UnitX(), dt, 12345);
  const std::size_t seg = 1 << 16;
  test::WelchPsd pu(seg, fs), pv(seg, fs), pw(seg, fs);
  const long n = 8000000;
  double su2 = 0, sv2 = 0, sw2 = 0, su = 0, sv = 0, sw = 0;
  for (long k = 0; k < n; ++k) {
    turb.Step();
    const DrydenUvw t = turb.velocity_uvw();
    su += t.u_mps, sv += t.v_mps, sw += t.w_mps;
    su2 += t.u_mps * t.u_mps, sv2 += t.v_mps * t.v_mps, sw2 += t.w_mps * t.w_mps;
    pu.Add(t.u_mps), pv.Add(t.v_mps), pw.Add(t.w_mps);
  }
  const double var_u = su2 / n - (su / n) * (su / n);
  const double var_v = sv2 / n - (sv / n) * (sv / n);
  const double var_w = sw2 / n - (sw / n) * (sw / n);
  std::printf("variance ratios u %.4f v %.4f w %.4f (segments %zu)\n",
              var_u / (s.sigma_u_mps * s.sigma_u_mps), var_v / (s.sigma_v_mps * s.sigma_v_mps),
              var_w / (s.sigma_w_mps * s.sigma_w_mps), pu.segments());
  EXPECT_NEAR(var_u / (s.sigma_u_mps * s.sigma_u_mps), 1.0, 0.05);
  EXPECT_NEAR(var_v / (s.sigma_v_mps * s.sigma_v_mps), 1.0, 0.05);
  EXPECT_NEAR(var_w / (s.sigma_w_mps * s.sigma_w_mps), 1.0, 0.05);

  // Band-averaged ratio of estimate to analytic: P_Hz(f) / (2π) vs Φ(ω = 2π f).
  struct Axis {
    const test::WelchPsd* psd;
    bool longitudinal;
    double L, sigma;
    const char* name;
  };
  for (const Axis& ax :
       {Axis{&pu, true, s.L_u_m, s.sigma_u_mps, "u"}, Axis{&pv, false, s.L_v_m, s.sigma_v_mps, "v"},
        Axis{&pw, false, s.L_w_m, s.sigma_w_mps, "w"}}) {
    for (double f_lo = 0.1; f_lo < 25.0; f_lo *= 2.0) {
      double est = 0.0, ana = 0.0;
      for (std::size_t k = 1; k + 1 < ax.psd->bins(); ++k) {
        const double f = ax.psd->frequency_hz(k);
        if (f < f_lo || f >= 2.0 * f_lo) continue;
        est += ax.psd->psd_per_hz(k) / (2.0 * kPi);
        ana += ax.longitudinal ? DrydenPsdLongitudinal(2 * kPi * f, ax.L, ax.sigma, V)
                               : DrydenPsdTransverse(2 * kPi * f, ax.L, ax.sigma, V);
      }
      std::printf("PSD %s band [%.2f, %.2f) Hz: estimate/analytic = %.4f\n", ax.name, f_lo,
                  2 * f_lo, est / ana);
      EXPECT_NEAR(est / ana, 1.0, 0.10) << ax.name << " band from " << f_lo << " Hz";
    }
  }
}

// Stepping at a coarse dt (0.05 s, 40 000 s) reproduces the continuous-time autocorrelation
// R(τ) at lags 0–3 s (tolerance 0.03 σ²; expected scatter ≈ 0.01 σ²), i.e. the discretisation
// is exact, not merely consistent as dt → 0. Zero-start (non-stationary) filters converge to
// the same variance after the transient.
TEST(DrydenStatistics, CoarseStepReproducesContinuousAutocorrelation) {
  DrydenScales s;
  s.L_u_m = 10.0;
  s.L_v_m = 10.0;
  s.L_w_m = 5.0;
  s.sigma_u_mps = 1.0;
  s.sigma_v_mps = 1.0;
  s.sigma_w_mps = 1.0;
  const double V = 5.0, dt = 0.05;
  const int max_lag = 60;
  const long n = 800000;
  DrydenTurbulence turb(s, V, Vec3::UnitX(), dt, 7);
  std::vector<double> u(n), v(n), w(n);
  for (long k = 0; k < n; ++k) {
    turb.Step();
    const DrydenUvw t = turb.velocity_uvw();
    u[k] = t.u_mps, v[k] = t.v_mps, w[k] = t.w_mps;
  }
  double worst = 0.0;
  for (int lag : {0, 5, 10, 20, 40, 60}) {
    double ru = 0, rv = 0, rw = 0;
    for (long k = 0; k + max_lag < n; ++k) {
      ru += u[k] * u[k + lag], rv += v[k] * v[k + lag], rw += w[k] * w[k + lag];
    }
    const double m = static_cast<double>(n - max_lag);
    const double tau = lag * dt;
    const double eu = ru / m - DrydenAutocorrLongitudinal(tau, s.L_u_m, 1.0, V);
    const double ev = rv / m - DrydenAutocorrTransverse(tau, s.L_v_m, 1.0, V);
    const double ew = rw / m - DrydenAutocorrTransverse(tau, s.L_w_m, 1.0, V);
    EXPECT_NEAR(eu, 0.0, 0.03) << "u lag " << tau;
    EXPECT_NEAR(ev, 0.0, 0.03) << "v lag " << tau;
    EXPECT_NEAR(ew, 0.0, 0.03) << "w lag " << tau;
    worst = std::max({worst, std::abs(eu), std::abs(ev), std::abs(ew)});
  }
  std::printf("worst autocorrelation error (σ² = 1): %.4f\n", worst);

  // Zero start: after 20 L_u/V the variance over the rest is σ² (tolerance 5 %).
  DrydenTurbulence cold(s, V, Vec3::UnitX(), dt, 8, /*start_stationary=*/false);
  EXPECT_EQ(cold.velocity_uvw().u_mps, 0.0);
  double acc = 0.0;
  long cnt = 0;
  for (long k = 0; k < 400000; ++k) {
    cold.Step();
    if (k * dt < 20.0 * s.L_u_m / V) continue;
    acc += cold.velocity_uvw().u_mps * cold.velocity_uvw().u_mps;
    ++cnt;
  }
  EXPECT_NEAR(acc / cnt, 1.0, 0.05);
}

// Axis mapping: u along the horizontal mean wind, v = n3 × u, w = n3.
TEST(DrydenTurbulence, AxesInN) {
  DrydenTurbulence t(DrydenScales{}, 5.0, Vec3(0.0, -3.0, 1.0), 0.001, 1);
  EXPECT_LT((t.R_N_uvw().col(0) - Vec3(0, -1, 0)).norm(), 1e-15);
  EXPECT_LT((t.R_N_uvw().col(1) - Vec3(1, 0, 0)).norm(), 1e-15);  // right of a westward wind
  EXPECT_LT((t.R_N_uvw().col(2) - Vec3(0, 0, 1)).norm(), 1e-15);
  const DrydenUvw uvw = t.velocity_uvw();
  EXPECT_LT((t.velocity_N() - Vec3(uvw.v_mps, -uvw.u_mps, uvw.w_mps)).norm(), 1e-15);
  DrydenTurbulence calm(DrydenScales{}, 1.0, Vec3::Zero(), 0.001, 1);
  EXPECT_LT((calm.R_N_uvw() - Mat3::Identity()).norm(), 1e-15);
  EXPECT_THROW(DrydenTurbulence(DrydenScales{}, 0.0, Vec3::UnitX(), 0.001, 1),
               std::invalid_argument);
}

}  // namespace
}  // namespace ibvs
