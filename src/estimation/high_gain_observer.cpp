#include "estimation/high_gain_observer.hpp"

#include <algorithm>
#include <cmath>
#include <unsupported/Eigen/MatrixFunctions>

namespace ibvs {

Vec6 ObserverXiFromState(const Vec3& s, const Vec3& v, double psi_rate, double z) {
  Vec6 xi;
  xi << s.x(), -v.x() / z + s.y() * psi_rate, s.y(), -v.y() / z - s.x() * psi_rate, s.z(),
      -v.z() / z;
  return xi;
}

Vec3 ObserverVelocityFromXi(const Vec6& xi, double psi_rate, double z) {
  return {-z * (xi[1] - xi[2] * psi_rate), -z * (xi[3] + xi[0] * psi_rate), -z * xi[5]};
}

Vec3 ObserverDelta(const Vec6& xi, const OuterCommand& u, double z) {
  const double w = u.psi_rate_d;
  return {-u.f_V.x() / z + 2.0 * w * xi[3] + w * w * xi[0],
          -u.f_V.y() / z - 2.0 * w * xi[1] + w * w * xi[2], -u.f_V.z() / z};
}

Vec6 ObserverTransformedDynamics(const Vec6& xi, const OuterCommand& u, double z) {
  const Vec3 d = ObserverDelta(xi, u, z);
  Vec6 dxi;
  dxi << xi[1], d[0], xi[3], d[1], xi[5], d[2];
  return dxi;
}

Eigen::Matrix<double, 3, 6> ObserverDeltaJacobian(double w) {
  Eigen::Matrix<double, 3, 6> J = Eigen::Matrix<double, 3, 6>::Zero();
  J(0, 0) = w * w;
  J(0, 3) = 2.0 * w;
  J(1, 1) = -2.0 * w;
  J(1, 2) = w * w;
  return J;
}

Vec6 ObserverPredict(const Vec6& xi_in, double* psi_rate, double dt, const OuterCommand& u,
                     double z, double max_step_s) {
  Vec6 xi = xi_in;
  const double dw = u.psi_rate_d - *psi_rate;
  xi[1] += xi[2] * dw;
  xi[3] -= xi[0] * dw;
  *psi_rate = u.psi_rate_d;
  if (!(dt > 0.0)) return xi;
  const int n = std::max(1, static_cast<int>(std::ceil(dt / max_step_s - 1e-9)));
  const double h = dt / n;
  for (int k = 0; k < n; ++k) {
    const Vec3 d = ObserverDelta(xi, u, z);
    for (int i = 0; i < 3; ++i) {
      xi[2 * i] += h * xi[2 * i + 1] + 0.5 * h * h * d[i];
      xi[2 * i + 1] += h * d[i];
    }
  }
  return xi;
}

HighGainObserver::HighGainObserver(const HighGainObserverParams& params) : params_(params) {
  if (params_.substeps < 1) params_.substeps = 1;
}

void HighGainObserver::Reset() {
  xi_.setZero();
  initialised_ = false;
  last_psi_rate_ = 0.0;
  has_prev_y_ = false;
  gap_s_ = 0.0;
  stale_ = false;
}

void HighGainObserver::Reset(const Vec6& xi0, double psi_rate) {
  xi_ = xi0;
  initialised_ = true;
  last_psi_rate_ = psi_rate;
  has_prev_y_ = false;
  gap_s_ = 0.0;
  stale_ = false;
}

void HighGainObserver::CacheDiscretisation(double h) {
  if (h == h_) return;
  h_ = h;
  const double eps = params_.epsilon;
  for (int i = 0; i < 3; ++i) {
    // Augmented state (ξ_a, ξ_b, Δ, y, ẏ): ξ̇ = F ξ + B Δ + H y, ẏ = ẏ, Δ̇ = ẏ̇ = 0, with
    // F = A_i − H_i C_i; exp(aug h) = [Φ Γ; 0 ·].
    const double h1 = params_.alpha1[i] / eps, h2 = params_.alpha2[i] / (eps * eps);
    Eigen::Matrix<double, 5, 5> aug = Eigen::Matrix<double, 5, 5>::Zero();
    aug(0, 0) = -h1;
    aug(0, 1) = 1.0;
    aug(1, 0) = -h2;
    aug(1, 2) = 1.0;  // B Δ
    aug(0, 3) = h1;   // H y
    aug(1, 3) = h2;
    aug(3, 4) = 1.0;  // y ramps with slope ẏ
    const Eigen::Matrix<double, 5, 5> e = (aug * h).exp();
    phi_[i] = e.topLeftCorner<2, 2>();
    gamma_[i] = e.topRightCorner<2, 3>();
  }
}

void HighGainObserver::Update(double dt, const Vec3& y, const OuterCommand& u) {
  if (!(dt > 0.0)) return;
  const bool measured = y.allFinite();
  const double z = params_.z_star_m;

  // Initialisation at the first update. From a measurement, ξ̂ is set at the time of y and
  // not propagated (the estimate refers to that instant); from zero, it is propagated with y.
  if (!initialised_) {
    xi_.setZero();
    initialised_ = true;
    last_psi_rate_ = u.psi_rate_d;
    if (params_.init == HighGainObserverParams::Init::kFirstMeasurement && measured) {
      xi_ << y.x(), 0.0, y.y(), 0.0, y.z(), 0.0;
      has_prev_y_ = true;
      prev_y_ = y;
      return;
    }
  }

  // Gaps: predict at most gap_reset_s, then freeze; re-initialise at the next measurement.
  if (!measured) {
    gap_s_ += dt;
    if (params_.gap_reset_s > 0 && gap_s_ > params_.gap_reset_s + 1e-12) {
      stale_ = true;
      has_prev_y_ = false;
      return;
    }
  } else {
    gap_s_ = 0.0;
    if (stale_) {
      stale_ = false;
      ++reinitialisations_;
      Reset(ObserverXiFromState(y, v_hint_, u.psi_rate_d, z), u.psi_rate_d);
      has_prev_y_ = true;
      prev_y_ = y;
      return;
    }
  }

  // Re-express ξ̂ when ψ̇ changed so that ŝ and v̂ stay continuous.
  const double dw = u.psi_rate_d - last_psi_rate_;
  if (params_.remap_on_input_change && dw != 0.0) {
    xi_[1] += xi_[2] * dw;
    xi_[3] -= xi_[0] * dw;
  }
  last_psi_rate_ = u.psi_rate_d;

  // Output over the step: y(τ) = y_start + ẏ τ (first-order hold) or constant.
  const bool foh = measured && has_prev_y_ &&
                   params_.hold == HighGainObserverParams::MeasurementHold::kFirstOrder;
  const Vec3 y_start = foh ? prev_y_ : y;
  const Vec3 y_slope = foh ? Vec3((y - prev_y_) / dt) : Vec3::Zero();

  // Sub-steps of the exact discretisation with Δ0 held.
  const double h = dt / params_.substeps;
  CacheDiscretisation(h);
  for (int k = 0; k < params_.substeps; ++k) {
    const Vec3 d = ObserverDelta(xi_, u, z);
    for (int i = 0; i < 3; ++i) {
      const Eigen::Vector2d x = xi_.segment<2>(2 * i);
      Eigen::Vector2d xn;
      if (measured) {
        const double yi = y_start[i] + y_slope[i] * (k * h);
        xn = phi_[i] * x + gamma_[i] * Eigen::Vector3d(d[i], yi, y_slope[i]);
      } else {
        // Open-loop double integrator with Δ0 held.
        xn << x[0] + h * x[1] + 0.5 * h * h * d[i], x[1] + h * d[i];
      }
      xi_.segment<2>(2 * i) = xn;
    }
  }
  has_prev_y_ = measured;
  if (measured) prev_y_ = y;
}

VelocityEstimate HighGainObserver::estimate() const {
  VelocityEstimate v;
  if (initialised_) v.v_V = ObserverVelocityFromXi(xi_, last_psi_rate_, params_.z_star_m);
  return v;
}

Mat6 HighGainObserver::ErrorTransition(double dt, double psi_rate) {
  const double h = dt / params_.substeps;
  CacheDiscretisation(h);
  // One sub-step: e ← Φ e + Γ_Δ (Δ(ξ) − Δ0(ξ̂)) = (Φ + Γ_Δ J_Δ) e.
  Mat6 phi = Mat6::Zero();
  Eigen::Matrix<double, 6, 3> gb = Eigen::Matrix<double, 6, 3>::Zero();
  for (int i = 0; i < 3; ++i) {
    phi.block<2, 2>(2 * i, 2 * i) = phi_[i];
    gb.block<2, 1>(2 * i, i) = gamma_[i].col(0);
  }
  const Mat6 step = phi + gb * ObserverDeltaJacobian(psi_rate);
  Mat6 T = Mat6::Identity();
  for (int k = 0; k < params_.substeps; ++k) T = step * T;
  return T;
}

void HighGainEstimator::OnMeasurement(double dt_s, double t_meas_s, const Vec3& y) {
  observer_.Update(dt_s, y, u_);
  if (y.allFinite()) t_meas_s_ = t_meas_s;
}

FeatureVelocityEstimate HighGainEstimator::Estimate(double) {
  FeatureVelocityEstimate e;
  e.v_V = observer_.estimate().v_V;
  e.measurement_t_s = t_meas_s_;
  return e;
}

}  // namespace ibvs
