// Dryden turbulence, low-altitude form of MIL-F-8785C §3.7.2 / MIL-HDBK-1797 §A.3.7.
//
// Spectra (one-sided in ω, rad/s, so that ∫_0^∞ Φ(ω) dω = σ²), with V the airspeed:
//   Φ_u(ω) = σ_u² (2 L_u / (π V)) / (1 + (L_u ω / V)²)
//   Φ_v(ω) = σ_v² (L_v / (π V)) (1 + 3 (L_v ω / V)²) / (1 + (L_v ω / V)²)²     (Φ_w likewise)
// Forming filters, driven by white noise η of intensity π (E[η(t) η(t')] = π δ(t − t'), the
// scaling for which |H(jω)|² is the one-sided Φ above):
//   H_u(s) = σ_u √(2 L_u / (π V)) / (1 + (L_u / V) s)
//   H_v(s) = σ_v √(L_v / (π V)) (1 + √3 (L_v / V) s) / (1 + (L_v / V) s)²       (H_w likewise)
// (MIL-HDBK-1797 writes the transverse forms with 2L_v, 2L_w and halves L_v, L_w: the same
// filters. This file uses the MIL-F-8785C scale lengths below.)
// Autocorrelations (used by the tests): R_u(τ) = σ_u² e^{−aτ},
// R_v(τ) = σ_v² (1 − aτ/2) e^{−aτ}, a = V / L.
//
// Low-altitude scales (h < 1000 ft), h in FEET (the formulas are not unit-free):
//   L_w = h,   L_u = L_v = h / (0.177 + 0.000823 h)^1.2            [ft; converted to m]
//   σ_w = 0.1 W20,   σ_u = σ_v = σ_w / (0.177 + 0.000823 h)^0.4       [any speed unit; m/s here]
// W20 is the mean wind speed at 20 ft (6.096 m); the standard's guide values are 15 kt light,
// 30 kt moderate, 45 kt severe (1 kt = 0.514444 m/s). Below 10 ft the formulas are evaluated at
// 10 ft (the lower end of the standard's range); h > 1000 ft is rejected (the medium/high-
// altitude forms are not implemented).
//
// State space of one axis, a = V / L, double pole at −a (the u axis uses x1 only):
//   ẋ1 = −a x1 + η,   ẋ2 = −a x2 + x1          ⇒ X1 = η/(s+a), X2 = η/(s+a)²
//   y_u = K_u a x1,                          K_u = σ_u √(2 L_u / (π V))
//   y_v = K_v a (√3 x1 + a (1 − √3) x2),     K_v = σ_v √(L_v / (π V))
// Exact discretisation over a step h (zero-order sampling of the continuous process: the
// sampled sequence has exactly the statistics of the continuous one at the sample times):
//   x_{k+1} = A_d x_k + w_k,  A_d = e^{−ah} [1 0; h 1],
//   w_k ~ N(0, Q_d),  Q_d = π ∫_0^h e^{−2as} [1 s; s s²] ds        (closed form / series)
// sampled as w_k = chol(Q_d) n_k with n_k ~ N(0, I) from GaussianRng. The stationary state
// covariance P = π [1/(2a) 1/(4a²); 1/(4a²) 1/(4a³)] satisfies P = A_d P A_dᵀ + Q_d exactly, so a
// start from x_0 ~ N(0, P) is stationary from t = 0.
//
// Axes in N: u along the horizontal projection of the mean wind direction (n1 when calm),
// v = n3 × u (to the right of the wind, looking downwind), w = n3 (down).
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "common/frames.hpp"
#include "disturbance/gaussian.hpp"

namespace ibvs {

constexpr double kFeetToMetres = 0.3048;
constexpr double kKnotsToMps = 0.514444444444444444;

/// Turbulence scale lengths (m) and intensities (m/s) per turbulence axis u, v, w.
/// Defaults: DrydenLowAltitudeScales(h = 3 m → 10 ft, W20 = 15 kt "light"), rounded.
struct DrydenScales {
  double L_u_m = 23.05;
  double L_v_m = 23.05;
  double L_w_m = 3.048;
  double sigma_u_mps = 1.515;
  double sigma_v_mps = 1.515;
  double sigma_w_mps = 0.7717;
};

/// Low-altitude MIL-F-8785C / MIL-HDBK-1797 scales at altitude h above ground (m) for the wind
/// speed at 20 ft W20 (m/s). h is clamped to ≥ 10 ft; throws std::invalid_argument for
/// h > 1000 ft, W20 < 0 or non-finite input.
DrydenScales DrydenLowAltitudeScales(double altitude_m, double wind_speed_20ft_mps);

/// Analytic one-sided PSDs in (m/s)² / (rad/s); ω in rad/s.
double DrydenPsdLongitudinal(double omega_radps, double L_m, double sigma_mps, double V_mps);
double DrydenPsdTransverse(double omega_radps, double L_m, double sigma_mps, double V_mps);
/// Analytic autocorrelations, (m/s)²; lag τ in s.
double DrydenAutocorrLongitudinal(double lag_s, double L_m, double sigma_mps, double V_mps);
double DrydenAutocorrTransverse(double lag_s, double L_m, double sigma_mps, double V_mps);

/// One forming filter discretised exactly at step h (see the header comment).
struct DrydenAxisFilter {
  Eigen::Matrix2d A_d = Eigen::Matrix2d::Identity();  ///< state transition over h
  Eigen::Matrix2d Q_d = Eigen::Matrix2d::Zero();      ///< process-noise covariance over h
  Eigen::Matrix2d Q_chol = Eigen::Matrix2d::Zero();   ///< lower Cholesky factor of Q_d
  Eigen::Matrix2d P_stat = Eigen::Matrix2d::Zero();   ///< stationary covariance of x
  Eigen::Matrix2d P_chol = Eigen::Matrix2d::Zero();   ///< lower Cholesky factor of P_stat
  Eigen::RowVector2d C = Eigen::RowVector2d::Zero();  ///< output y = C x, m/s
};
enum class DrydenAxisForm { kLongitudinal, kTransverse };
/// Throws std::invalid_argument unless L, V, h > 0 and σ ≥ 0 (all finite).
DrydenAxisFilter DiscretizeDrydenAxis(DrydenAxisForm form, double L_m, double sigma_mps,
                                      double V_mps, double dt_s);

/// Turbulence velocity in its own axes (u along the mean wind, v lateral, w down), m/s.
struct DrydenUvw {
  double u_mps = 0.0;
  double v_mps = 0.0;
  double w_mps = 0.0;
};

/// Three forming filters (u, v, w) stepped at a fixed dt from one seeded generator.
/// Step() advances by exactly dt; no allocation after construction.
class DrydenTurbulence {
 public:
  /// u_axis_N: mean-wind direction in N (its horizontal part is used; n1 if it has none).
  DrydenTurbulence(const DrydenScales& scales, double airspeed_mps, const Vec3& u_axis_N,
                   double dt_s, std::uint64_t seed, bool start_stationary = true);

  /// Back to step 0 with the given seed (state drawn again from the stationary distribution,
  /// or zero).
  void Reset(std::uint64_t seed);
  /// Advances the filters by dt (6 normal samples per call).
  void Step();
  /// Re-discretises for new scales / airspeed (e.g. a new altitude); keeps the filter state,
  /// so a large change gives a short transient towards the new statistics.
  void SetFlightCondition(const DrydenScales& scales, double airspeed_mps);

  DrydenUvw velocity_uvw() const;
  /// Turbulence velocity in N, m/s.
  Vec3 velocity_N() const;

  const DrydenScales& scales() const { return scales_; }
  double airspeed_mps() const { return airspeed_mps_; }
  double dt_s() const { return dt_s_; }
  /// Columns: unit u, v, w axes expressed in N.
  const Mat3& R_N_uvw() const { return R_N_uvw_; }
  const DrydenAxisFilter& filter_u() const { return f_u_; }
  const DrydenAxisFilter& filter_v() const { return f_v_; }
  const DrydenAxisFilter& filter_w() const { return f_w_; }

 private:
  DrydenScales scales_;
  double airspeed_mps_;
  double dt_s_;
  bool start_stationary_;
  Mat3 R_N_uvw_;
  DrydenAxisFilter f_u_, f_v_, f_w_;
  Eigen::Vector2d x_u_, x_v_, x_w_;
  GaussianRng rng_;
};

}  // namespace ibvs
