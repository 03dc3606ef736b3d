#include "disturbance/dryden.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace ibvs {

namespace {
constexpr double kPi = 3.14159265358979323846;
const double kSqrt3 = std::sqrt(3.0);

void Require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("Dryden: " + what);
}

bool Positive(double x) { return std::isfinite(x) && x > 0.0; }

// I_k = ∫_0^h s^k e^{−b s} ds for k = 0, 1, 2. For x = b h < 1 the closed forms cancel badly
// (I_2 ≈ h³/3 from 2 − e^{−x}(2 + 2x + x²)), so use the series
// I_k = h^{k+1} Σ_n (−x)^n / (n! (n + k + 1)), which converges fast there.
void ExpMoments(double b, double h, double* I0, double* I1, double* I2) {
  const double x = b * h;
  if (x < 1.0) {
    double s0 = 0.0, s1 = 0.0, s2 = 0.0, term = 1.0;  // term = (−x)^n / n!
    for (int n = 0; n < 30; ++n) {
      s0 += term / (n + 1);
      s1 += term / (n + 2);
      s2 += term / (n + 3);
      term *= -x / (n + 1);
    }
    *I0 = h * s0;
    *I1 = h * h * s1;
    *I2 = h * h * h * s2;
    return;
  }
  const double e = std::exp(-x);
  *I0 = -std::expm1(-x) / b;
  *I1 = (1.0 - e * (1.0 + x)) / (b * b);
  *I2 = (2.0 - e * (2.0 + 2.0 * x + x * x)) / (b * b * b);
}

Eigen::Matrix2d Chol2(const Eigen::Matrix2d& M) {
  Eigen::Matrix2d Lc = Eigen::Matrix2d::Zero();
  Lc(0, 0) = std::sqrt(M(0, 0));
  Lc(1, 0) = Lc(0, 0) > 0.0 ? M(1, 0) / Lc(0, 0) : 0.0;
  Lc(1, 1) = std::sqrt(std::max(0.0, M(1, 1) - Lc(1, 0) * Lc(1, 0)));
  return Lc;
}
}  // namespace

DrydenScales DrydenLowAltitudeScales(double altitude_m, double wind_speed_20ft_mps) {
  Require(std::isfinite(altitude_m), "altitude_m must be finite");
  Require(std::isfinite(wind_speed_20ft_mps) && wind_speed_20ft_mps >= 0.0,
          "wind_speed_20ft_mps must be >= 0");
  // The formulas take h in feet; below 10 ft the 10-ft values apply.
  const double h_ft = std::max(altitude_m / kFeetToMetres, 10.0);
  Require(h_ft <= 1000.0, "low-altitude model is valid for h <= 1000 ft (304.8 m)");
  const double d = 0.177 + 0.000823 * h_ft;
  DrydenScales s;
  s.L_w_m = h_ft * kFeetToMetres;
  s.L_u_m = h_ft / std::pow(d, 1.2) * kFeetToMetres;
  s.L_v_m = s.L_u_m;
  s.sigma_w_mps = 0.1 * wind_speed_20ft_mps;
  s.sigma_u_mps = s.sigma_w_mps / std::pow(d, 0.4);
  s.sigma_v_mps = s.sigma_u_mps;
  return s;
}

double DrydenPsdLongitudinal(double omega, double L, double sigma, double V) {
  const double x = L * omega / V;
  return sigma * sigma * 2.0 * L / (kPi * V) / (1.0 + x * x);
}

double DrydenPsdTransverse(double omega, double L, double sigma, double V) {
  const double x2 = (L * omega / V) * (L * omega / V);
  return sigma * sigma * L / (kPi * V) * (1.0 + 3.0 * x2) / ((1.0 + x2) * (1.0 + x2));
}

double DrydenAutocorrLongitudinal(double lag, double L, double sigma, double V) {
  return sigma * sigma * std::exp(-V * std::abs(lag) / L);
}

double DrydenAutocorrTransverse(double lag, double L, double sigma, double V) {
  const double x = V * std::abs(lag) / L;
  return sigma * sigma * (1.0 - 0.5 * x) * std::exp(-x);
}

DrydenAxisFilter DiscretizeDrydenAxis(DrydenAxisForm form, double L, double sigma, double V,
                                      double h) {
  Require(Positive(L), "scale length must be > 0");
  Require(std::isfinite(sigma) && sigma >= 0.0, "sigma must be >= 0");
  Require(Positive(V), "airspeed must be > 0");
  Require(Positive(h), "dt must be > 0");
  const double a = V / L;
  DrydenAxisFilter f;
  // A_d = e^{A h}, A = [−a 0; 1 −a].
  const double e = std::exp(-a * h);
  f.A_d << e, 0.0, h * e, e;
  // Q_d = π ∫_0^h e^{−2as} [1 s; s s²] ds.
  double I0, I1, I2;
  ExpMoments(2.0 * a, h, &I0, &I1, &I2);
  f.Q_d << kPi * I0, kPi * I1, kPi * I1, kPi * I2;
  f.Q_chol = Chol2(f.Q_d);
  // Stationary covariance of x for intensity π.
  f.P_stat << kPi / (2 * a), kPi / (4 * a * a), kPi / (4 * a * a), kPi / (4 * a * a * a);
  f.P_chol = Chol2(f.P_stat);
  // Output row.
  if (form == DrydenAxisForm::kLongitudinal) {
    const double K = sigma * std::sqrt(2.0 * L / (kPi * V));
    f.C << K * a, 0.0;
  } else {
    const double K = sigma * std::sqrt(L / (kPi * V));
    f.C << K * a * kSqrt3, K * a * a * (1.0 - kSqrt3);
  }
  return f;
}

DrydenTurbulence::DrydenTurbulence(const DrydenScales& scales, double airspeed_mps,
                                   const Vec3& u_axis_N, double dt_s, std::uint64_t seed,
                                   bool start_stationary)
    : scales_(scales),
      airspeed_mps_(airspeed_mps),
      dt_s_(dt_s),
      start_stationary_(start_stationary),
      rng_(seed) {
  Require(u_axis_N.allFinite(), "u_axis_N must be finite");
  // Axes: u = horizontal mean-wind direction (n1 when calm), v = n3 × u, w = n3.
  Vec3 u(u_axis_N.x(), u_axis_N.y(), 0.0);
  u = u.norm() > 1e-9 ? Vec3(u.normalized()) : Vec3::UnitX();
  const Vec3 w = Vec3::UnitZ();
  R_N_uvw_.col(0) = u;
  R_N_uvw_.col(1) = w.cross(u);
  R_N_uvw_.col(2) = w;
  SetFlightCondition(scales, airspeed_mps);
  Reset(seed);
}

void DrydenTurbulence::SetFlightCondition(const DrydenScales& s, double airspeed_mps) {
  f_u_ = DiscretizeDrydenAxis(DrydenAxisForm::kLongitudinal, s.L_u_m, s.sigma_u_mps, airspeed_mps,
                              dt_s_);
  f_v_ = DiscretizeDrydenAxis(DrydenAxisForm::kTransverse, s.L_v_m, s.sigma_v_mps, airspeed_mps,
                              dt_s_);
  f_w_ = DiscretizeDrydenAxis(DrydenAxisForm::kTransverse, s.L_w_m, s.sigma_w_mps, airspeed_mps,
                              dt_s_);
  scales_ = s;
  airspeed_mps_ = airspeed_mps;
}

void DrydenTurbulence::Reset(std::uint64_t seed) {
  rng_.Reset(seed);
  x_u_.setZero();
  x_v_.setZero();
  x_w_.setZero();
  if (!start_stationary_) return;
  // x_0 ~ N(0, P_stat) per axis.
  const auto draw = [this](Eigen::Vector2d& x, const DrydenAxisFilter& f) {
    const double n0 = rng_.Normal();
    const double n1 = rng_.Normal();
    x = f.P_chol * Eigen::Vector2d(n0, n1);
  };
  draw(x_u_, f_u_);
  draw(x_v_, f_v_);
  draw(x_w_, f_w_);
}

void DrydenTurbulence::Step() {
  // x ← A_d x + chol(Q_d) n, n ~ N(0, I), per axis (lower-triangular products written out).
  const auto advance = [this](Eigen::Vector2d& x, const DrydenAxisFilter& f) {
    const double n0 = rng_.Normal();
    const double n1 = rng_.Normal();
    const double x0 = f.A_d(0, 0) * x(0) + f.Q_chol(0, 0) * n0;
    const double x1 =
        f.A_d(1, 0) * x(0) + f.A_d(1, 1) * x(1) + f.Q_chol(1, 0) * n0 + f.Q_chol(1, 1) * n1;
    x << x0, x1;
  };
  advance(x_u_, f_u_);
  advance(x_v_, f_v_);
  advance(x_w_, f_w_);
}

DrydenUvw DrydenTurbulence::velocity_uvw() const {
  return {f_u_.C * x_u_, f_v_.C * x_v_, f_w_.C * x_w_};
}

Vec3 DrydenTurbulence::velocity_N() const {
  const DrydenUvw t = velocity_uvw();
  return R_N_uvw_ * Vec3(t.u_mps, t.v_mps, t.w_mps);
}

}  // namespace ibvs
