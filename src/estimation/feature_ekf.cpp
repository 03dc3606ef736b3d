#include "estimation/feature_ekf.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <unsupported/Eigen/MatrixFunctions>

namespace ibvs {

namespace {

using Mat10 = Eigen::Matrix<double, 10, 10>;

void RequirePositive(const char* field, double value) {
  if (!(std::isfinite(value) && value > 0.0)) {
    std::ostringstream msg;
    msg << "FeatureEkfParams." << field << " must be finite and > 0 (got " << value << ")";
    throw std::invalid_argument(msg.str());
  }
}

// R_VB = Ry(θ) Rx(φ) (2.3).
Mat3 VirtualFromBody(const FeatureEkfInput& u) { return Ry(u.pitch_rad) * Rx(u.roll_rad); }

}  // namespace

void FeatureEkfParams::Validate() const {
  RequirePositive("z_star_m", z_star_m);
  RequirePositive("gravity_mps2", gravity_mps2);
  RequirePositive("accel_noise_std_mps2", accel_noise_std_mps2);
  RequirePositive("accel_bias_walk_std", accel_bias_walk_std);
  RequirePositive("feature_noise_std", feature_noise_std);
  RequirePositive("initial_velocity_std_mps", initial_velocity_std_mps);
  RequirePositive("initial_bias_std_mps2", initial_bias_std_mps2);
  RequirePositive("history_s", history_s);
  if (!(std::isfinite(gap_reset_s) && gap_reset_s >= 0.0)) {
    std::ostringstream msg;
    msg << "FeatureEkfParams.gap_reset_s must be finite and >= 0 (got " << gap_reset_s << ")";
    throw std::invalid_argument(msg.str());
  }
}

bool FeatureEkfInput::finite() const {
  return std::isfinite(psi_rate_radps) && std::isfinite(roll_rad) && std::isfinite(pitch_rad) &&
         f_B.allFinite() && std::isfinite(gravity_mps2);
}

FeatureEkfInput FeatureEkfInputFromImu(const ImuReading& imu, double gravity_mps2) {
  FeatureEkfInput u;
  u.psi_rate_radps = imu.euler_rate.z();
  u.roll_rad = imu.euler.roll_rad;
  u.pitch_rad = imu.euler.pitch_rad;
  u.f_B = imu.specific_force_B;
  u.gravity_mps2 = gravity_mps2;
  return u;
}

Mat9 FeatureEkfSystemMatrix(const FeatureEkfInput& u, double z_star_m) {
  const double w = u.psi_rate_radps;
  Mat3 omega = Mat3::Zero();
  omega(0, 1) = w;
  omega(1, 0) = -w;
  Mat9 A = Mat9::Zero();
  A.block<3, 3>(0, 0) = omega;
  A.block<3, 3>(0, 3) = -Mat3::Identity() / z_star_m;
  A.block<3, 3>(3, 3) = omega;
  A.block<3, 3>(3, 6) = -VirtualFromBody(u);
  return A;
}

Vec9 FeatureEkfDynamics(const Vec9& x, const FeatureEkfInput& u, double z_star_m) {
  const double w = u.psi_rate_radps;
  const Vec3 s = x.segment<3>(0), v = x.segment<3>(3), b = x.segment<3>(6);
  const Vec3 a_V = VirtualFromBody(u) * (u.f_B - b) + Vec3(0.0, 0.0, u.gravity_mps2);
  Vec9 dx;
  dx << -v.x() / z_star_m + w * s.y(), -v.y() / z_star_m - w * s.x(), -v.z() / z_star_m,
      w * v.y() + a_V.x(), -w * v.x() + a_V.y(), a_V.z(), 0.0, 0.0, 0.0;
  return dx;
}

void FeatureEkfTransition(const Vec9& x, const FeatureEkfInput& u, double h, double z_star_m,
                          Vec9* x_next, Mat9* F) {
  // exp([A c; 0 0] h) = [Φ γ; 0 1]: x(h) = Φ x + γ exactly for u held.
  Mat10 M = Mat10::Zero();
  M.topLeftCorner<9, 9>() = FeatureEkfSystemMatrix(u, z_star_m) * h;
  M.block<3, 1>(3, 9) = (VirtualFromBody(u) * u.f_B + Vec3(0.0, 0.0, u.gravity_mps2)) * h;
  const Mat10 E = M.exp();
  if (x_next != nullptr) *x_next = E.topLeftCorner<9, 9>() * x + E.block<9, 1>(0, 9);
  if (F != nullptr) *F = E.topLeftCorner<9, 9>();
}

Mat9 FeatureEkfProcessNoise(const FeatureEkfInput& u, double h, double z_star_m, double q_accel,
                            double q_bias) {
  const Mat9 A = FeatureEkfSystemMatrix(u, z_star_m);
  Mat9 Qc = Mat9::Zero();
  Qc.block<3, 3>(3, 3) = q_accel * Mat3::Identity();
  Qc.block<3, 3>(6, 6) = q_bias * Mat3::Identity();
  const Mat9 AQ = A * Qc;
  const Mat9 A2Q = A * AQ;
  Mat9 Q = Qc * h + (AQ + AQ.transpose()) * (h * h / 2.0) +
           (A2Q + A2Q.transpose() + 2.0 * AQ * A.transpose()) * (h * h * h / 6.0);
  return 0.5 * (Q + Q.transpose());
}

FeatureEkf::FeatureEkf(const FeatureEkfParams& params) : params_(params) {
  params_.Validate();
  R_ = params_.feature_noise_std * params_.feature_noise_std * Mat3::Identity();
  u_last_.f_B = Vec3(0.0, 0.0, -params_.gravity_mps2);
  u_last_.gravity_mps2 = params_.gravity_mps2;
}

void FeatureEkf::Propagate(const FeatureEkfInput& u, double h, Vec9* x, Mat9* P) const {
  if (!(h > 0.0)) return;
  const int n = std::max(1, static_cast<int>(std::ceil(h / kFeatureEkfMaxCovarianceStep - 1e-9)));
  const double hi = h / n;
  Mat10 M = Mat10::Zero();
  const Mat9 A = FeatureEkfSystemMatrix(u, params_.z_star_m);
  M.topLeftCorner<9, 9>() = A * hi;
  M.block<3, 1>(3, 9) = (VirtualFromBody(u) * u.f_B + Vec3(0.0, 0.0, u.gravity_mps2)) * hi;
  const Mat10 E = M.exp();
  const Mat9 Phi = E.topLeftCorner<9, 9>();
  const Vec9 gamma = E.block<9, 1>(0, 9);
  const double qa = params_.accel_noise_std_mps2 * params_.accel_noise_std_mps2;
  const double qb = params_.accel_bias_walk_std * params_.accel_bias_walk_std;
  const Mat9 Qd = FeatureEkfProcessNoise(u, hi, params_.z_star_m, qa, qb);
  for (int k = 0; k < n; ++k) {
    *x = Phi * *x + gamma;
    *P = Phi * *P * Phi.transpose() + Qd;
  }
  *P = 0.5 * (*P + P->transpose());
}

void FeatureEkf::Update(const Vec3& y, Vec9* x, Mat9* P) const {
  const Mat3 S = P->topLeftCorner<3, 3>() + R_;
  const Eigen::LDLT<Mat3> ldlt(S);
  if (ldlt.info() != Eigen::Success || !ldlt.isPositive()) return;
  // K = P Hᵀ S⁻¹, Kᵀ = S⁻¹ H P (P symmetric).
  const Eigen::Matrix<double, 3, 9> Kt = ldlt.solve(P->topRows<3>());
  const Eigen::Matrix<double, 9, 3> K = Kt.transpose();
  const Vec3 innovation = y - x->head<3>();
  *x += K * innovation;
  Mat9 IKH = Mat9::Identity();
  IKH.leftCols<3>() -= K;
  const Mat9 Pn = IKH * *P * IKH.transpose() + K * R_ * Kt;
  *P = 0.5 * (Pn + Pn.transpose());
}

void FeatureEkf::Initialise(const Vec3& y, Vec9* x, Mat9* P) const {
  x->setZero();
  x->head<3>() = y;
  x->segment<3>(3) = v_hint_;
  P->setZero();
  P->topLeftCorner<3, 3>() = R_;
  const double sv = params_.initial_velocity_std_mps, sb = params_.initial_bias_std_mps2;
  P->block<3, 3>(3, 3) = sv * sv * Mat3::Identity();
  P->block<3, 3>(6, 6) = sb * sb * Mat3::Identity();
}

void FeatureEkf::Reinitialise(const Vec3& y, Vec9* x, Mat9* P) const {
  x->head<3>() = y;
  P->topLeftCorner<3, 3>() = R_;
  P->block<3, 6>(0, 3).setZero();
  P->block<6, 3>(3, 0).setZero();
  const double sv = params_.initial_velocity_std_mps;
  P->block<3, 3>(3, 3) += sv * sv * Mat3::Identity();
}

void FeatureEkf::Prune() {
  const double cutoff = t_filter_ - params_.history_s;
  while (history_.size() >= 2 && history_[1].t_s <= cutoff) history_.pop_front();
}

void FeatureEkf::RepropagateFrom(std::size_t i) {
  for (std::size_t k = i + 1; k < history_.size(); ++k) {
    const Entry& prev = history_[k - 1];
    Entry& e = history_[k];
    e.x = prev.x;
    e.P = prev.P;
    Propagate(prev.u, e.t_s - prev.t_s, &e.x, &e.P);
    e.has_state = true;
  }
  x_ = history_.back().x;
  P_ = history_.back().P;
  t_filter_ = history_.back().t_s;
}

void FeatureEkf::OnInnerSample(const ImuReading& imu, const OuterCommand& /*u_applied*/) {
  const double t = imu.t_s;
  if (!std::isfinite(t)) {
    ++bad_inputs_;
    return;
  }
  FeatureEkfInput in = FeatureEkfInputFromImu(imu, params_.gravity_mps2);
  if (!in.finite()) {
    ++bad_inputs_;
    in = u_last_;
  }
  t_present_ = std::isnan(t_present_) ? t : std::max(t_present_, t);
  if (std::isnan(t_filter_)) {  // the very first call
    t_filter_ = t;
    u_last_ = in;
    history_.push_back({t, x_, P_, in, initialised_});
    return;
  }
  if (!(t > t_filter_)) {  // not later than the filter: only the held input changes
    u_last_ = in;
    if (!history_.empty() && history_.back().t_s == t_filter_) history_.back().u = in;
    return;
  }
  if (initialised_) Propagate(u_last_, t - t_filter_, &x_, &P_);
  t_filter_ = t;
  u_last_ = in;
  history_.push_back({t, x_, P_, in, initialised_});
  Prune();
}

void FeatureEkf::OnMeasurement(double /*dt_s*/, double t_m, const Vec3& y) {
  if (!y.allFinite() || !std::isfinite(t_m)) return;  // no measurement: stale() is by time
  const bool too_old = !std::isnan(t_present_) && t_m < t_present_ - params_.history_s - 1e-9;
  if ((initialised_ && !(t_m > t_last_meas_)) || too_old) {
    ++rejected_measurements_;
    return;
  }
  const bool reinit = initialised_ && stale();

  // The prior at t_m.
  Vec9 x = x_;
  Mat9 P = P_;
  const bool forward = std::isnan(t_filter_) || t_m >= t_filter_;
  std::size_t i = 0;
  if (forward) {
    if (initialised_) Propagate(u_last_, t_m - t_filter_, &x, &P);
  } else {
    // Latest entry with t ≤ t_m.
    const auto it = std::upper_bound(history_.begin(), history_.end(), t_m,
                                     [](double t, const Entry& e) { return t < e.t_s; });
    if (it == history_.begin()) {
      ++rejected_measurements_;
      return;
    }
    i = static_cast<std::size_t>(std::distance(history_.begin(), it)) - 1;
    if (initialised_) {
      x = history_[i].x;
      P = history_[i].P;
      Propagate(history_[i].u, t_m - history_[i].t_s, &x, &P);
    }
  }

  if (!initialised_) {
    Initialise(y, &x, &P);
  } else if (reinit) {
    Reinitialise(y, &x, &P);
    ++reinitialisations_;
  } else {
    Update(y, &x, &P);
  }
  initialised_ = true;
  t_last_meas_ = t_m;
  arrived_ = true;
  t_present_ = std::isnan(t_present_) ? t_m : std::max(t_present_, t_m);

  if (forward) {
    x_ = x;
    P_ = P;
    t_filter_ = t_m;
    if (!history_.empty() && history_.back().t_s == t_m) {
      history_.back().x = x;
      history_.back().P = P;
      history_.back().has_state = true;
    } else {
      history_.push_back({t_m, x, P, u_last_, true});
    }
    Prune();
    return;
  }
  // Store the posterior at t_m and re-propagate to the present through the stored inputs.
  Entry& e = history_[i];
  if (e.t_s == t_m) {
    e.x = x;
    e.P = P;
    e.has_state = true;
  } else {
    history_.insert(history_.begin() + static_cast<std::ptrdiff_t>(i) + 1,
                    Entry{t_m, x, P, e.u, true});
    ++i;
  }
  RepropagateFrom(i);
}

FeatureVelocityEstimate FeatureEkf::Estimate(double t_now_s) {
  if (std::isfinite(t_now_s)) {
    t_present_ = std::isnan(t_present_) ? t_now_s : std::max(t_present_, t_now_s);
  }
  if (arrived_) t_arrival_ = t_present_;
  arrived_ = false;
  FeatureVelocityEstimate est;
  if (!initialised_) {
    est.v_V = v_hint_;
    return est;
  }
  Vec9 x = x_;
  if (std::isfinite(t_now_s) && t_now_s > t_filter_) {
    FeatureEkfTransition(x_, u_last_, t_now_s - t_filter_, params_.z_star_m, &x, nullptr);
  }
  est.v_V = x.segment<3>(3);
  est.s123 = x.head<3>();
  est.measurement_t_s = t_last_meas_;
  return est;
}

bool FeatureEkf::stale() const {
  return initialised_ && params_.gap_reset_s > 0.0 &&
         t_present_ - (std::isnan(t_arrival_) ? t_last_meas_ : t_arrival_) >
             params_.gap_reset_s + 1e-9;
}

}  // namespace ibvs
