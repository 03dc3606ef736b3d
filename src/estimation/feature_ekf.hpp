// IMU-aided extended Kalman filter on the image-feature dynamics (observer.type: ekf): the
// velocity v^v from the moments (s1, s2, s3) of (2.27) and the accelerometer, with delayed
// measurements applied at their own time by re-propagation from a stored history.
//
// Model. State x = (s1, s2, s3, v1, v2, v3, b1, b2, b3): the virtual-plane moments
// (dimensionless), the velocity in V (m/s) and the accelerometer bias in B (m/s²). Image
// kinematics (2.28) and translational dynamics in V (3.2), with the thesis's f replaced by the
// measured acceleration:
//   ṡ1 = −v1/Z* + ψ̇ s2     v̇1 =  ψ̇ v2 + a1
//   ṡ2 = −v2/Z* − ψ̇ s1     v̇2 = −ψ̇ v1 + a2          (2.28), (3.2)
//   ṡ3 = −v3/Z*            v̇3 = a3                  ḃ = w_b (random walk)
// The accelerometer reads f_B = R_NBᵀ (a_N − g n3) + b + n_a (N is NED, R_NB = Rz(ψ) R_VB with
// R_VB = Ry(θ) Rx(φ) of (2.3)), so the acceleration expressed in V is
//   a_V = Rz(ψ)ᵀ a_N = R_VB (f_B − b − n_a) + g e3       (Rz(ψ)ᵀ n3 = e3).
// Inputs u = (ψ̇, φ, θ, f_B) come from the IMU sample (euler_rate.z, euler roll/pitch,
// specific_force_B), held over the inner step (zero-order hold of the sample at the step
// start). The commanded OuterCommand is NOT used: the accelerometer measures the acceleration
// actually achieved (thrust, drag and wind included), so the prediction does not run away with
// the unmodelled forces the way the commanded double integrator of the high-gain observer does.
// For a known u the model is linear in x (bilinear in (x, u)):
//   ẋ = A(u) x + c(u),  A = [ Ω  −I/Z*   0    ]   Ω = [ 0  ψ̇  0 ]   c = [ 0            ]
//                            [ 0   Ω    −R_VB ]       [ −ψ̇ 0  0 ]       [ R_VB f_B + g e3 ]
//                            [ 0   0     0    ]       [ 0  0  0 ]       [ 0            ]
// and the filter's Jacobians are exact (it is an EKF only in that A depends on u).
// Measurement y = (s1, s2, s3) + n_y, H = [I3 0 0].
//
// Discretisation (FeatureEkfTransition). Over a step h with u held, the exact solution: one
// 10x10 matrix exponential of the augmented system exp([A c; 0 0] h) = [Φ γ; 0 1], so
// x_next = Φ x + γ and F = ∂x_next/∂x = Φ. There is no truncation error w.r.t. the model with
// u held (measured against a fine RK4: ≤ 3e-14, the reference's own rounding, at h = 3 ms and
// at h = 0.2 s with |ψ̇| up to 2 rad/s), for any h, at the cost of one small exponential per
// step (≈ 3 µs). What remains is the ZOH of the IMU sample itself: against a continuously
// varying true acceleration the local error is ȧ h²/2 in v (and O(h³) in s), i.e. O(h) over
// a fixed time (≈ 1e-4 m/s in the unit tests, well below the noise).
// Process noise: Q_c = diag(0, q_a I3, q_b I3) with q_a = accel_noise_std² (the accelerometer
// noise enters v̇ as R_VB n_a, isotropic, so R_VB q_a I R_VBᵀ = q_a I) and q_b =
// accel_bias_walk_std². Q_d = ∫0^h e^{Aτ} Q_c e^{Aᵀτ} dτ by its Taylor series to h³:
//   Q_d = Q_c h + (A Q_c + Q_c Aᵀ) h²/2 + (A² Q_c + 2 A Q_c Aᵀ + Q_c A²ᵀ) h³/6,
// which holds the s–v (−q_a h²/2Z*), s–s (q_a h³/3Z*²) and v–b terms; against Van Loan's
// exact exponential the relative error is 2e-13 at h = 3 ms and 8e-12 at 10 ms (the s–s
// element 4e-10); longer intervals are split into steps of at most
// kFeatureEkfMaxCovarianceStep (the state transition is still exact over each).
// P ← Φ P Φᵀ + Q_d. Measurement: R = feature_noise_std² I3; Kalman gain from a 3x3 LDLT of
// S = H P Hᵀ + R; the Joseph form P ← (I − K H) P (I − K H)ᵀ + K R Kᵀ, then symmetrised.
//
// Timing (VelocityEstimator's contract). The filter's state refers to filter time t_f, equal to
// the last inner sample's time (or to a measurement time later than it). OnInnerSample(imu)
// propagates (x, P) from t_f to imu.t_s with the input of the previous sample (sample k's input
// applies over [t_k, t_{k+1})) and appends (t, x, P, u) to a history pruned to history_s. A
// measurement at t_m restores the latest history entry with t ≤ t_m, propagates the partial
// step to t_m with that entry's input, updates, stores the posterior as an entry at t_m
// (replacing an entry of the same time, else inserted), and re-propagates through the stored
// inputs to the present, rewriting the later entries. In exact arithmetic this is the filter
// that had processed every measurement in time order (the test finds the same state bit for
// bit). Cost: ≈ 7 µs per re-propagated inner step (≈ 22 µs per inner sample on average with
// three frames of latency). Rejected (counted in rejected_measurements()): t_m not newer than
// the last used one (the contract says strictly increasing), t_m older than the present −
// history_s, or older than every entry (the history keeps history_s plus the entry covering
// its start). t_m later than t_f: the filter propagates forward to t_m with the last input.
// Before the first valid measurement there is no state; the inputs are recorded, and
// Estimate returns v = the hint (SetVelocityHint, default 0) with s and the time NaN. The first
// valid measurement sets x(t_m) = (y, v_hint, 0), P = diag(R, σ_v0² I, σ_b0² I), then
// re-propagates to the present the same way.
//
// Gaps. stale() is true while the present (the latest inner-sample or Estimate time) is more
// than gap_reset_s after the arrival of the last valid measurement — the present at the
// Estimate that followed it, or its t_m before any Estimate — (0: never stale). Counted from
// the arrival, not from t_m, a constant latency does not shorten the tolerated gap. While
// stale the filter keeps predicting from the IMU (no freeze: the accelerometer-driven
// prediction drifts only with the bias error and the noise — v by ≈ δb·t — not with
// unmodelled forces). The first valid measurement while stale re-initialises the image part
// instead of updating: s = y, P_ss = R, P_sv = P_sb = 0 (the predicted s after a long gap is
// not to be trusted, and a Kalman update from it would pull v with the accumulated s error); v
// and b are kept (the IMU prediction is the best velocity there is), with P_vv += σ_v0² I (so
// at least the initial uncertainty: the velocity is re-learnt from the following
// measurements, the bias kept); counted in reinitialisations().
//
// Robustness. A non-finite IMU input (Euler angles, ψ̇ or f_B) is not used: the previous valid
// input is held and the sample counted in bad_inputs(); until a valid one arrives the input is
// hover (f_B = −g b3, level, ψ̇ = 0). Samples not later than t_f only replace the held input.
// No allocation per step beyond the history deque; deterministic.
//
// Knows nothing of MuJoCo, YAML or logging (Eigen and ibvs_common only).
#pragma once

#include <Eigen/Core>
#include <deque>

#include "estimation/velocity_estimator.hpp"

namespace ibvs {

using Vec9 = Eigen::Matrix<double, 9, 1>;
using Mat9 = Eigen::Matrix<double, 9, 9>;

/// Longest interval one covariance step covers, s (longer ones are split; the state's
/// transition is exact for any step).
constexpr double kFeatureEkfMaxCovarianceStep = 0.01;

struct FeatureEkfParams {
  double z_star_m = 1.0;      ///< Z*, desired height, m (copied from controller.z_star_m)
  double gravity_mps2 = 9.8;  ///< g, m/s²
  /// Accelerometer white noise plus unmodelled acceleration, as the root of the continuous-time
  /// spectral density: Q_c,vv = σ² I, (m/s²)²·s, i.e. σ in m/s²/√Hz (velocity random walk
  /// σ m/s per √s). An IMU with per-sample white noise σ_s at sample period h_s has
  /// σ = σ_s √h_s (e.g. 0.3 m/s² at 3 ms: 0.016).
  double accel_noise_std_mps2 = 0.2;
  double accel_bias_walk_std = 1e-3;      ///< bias random walk, m/s²/√s (Q_c,bb = σ² I)
  double feature_noise_std = 2e-3;        ///< per s component and measurement, dimensionless
  double initial_velocity_std_mps = 0.5;  ///< σ_v0 of P at the first measurement, m/s
  double initial_bias_std_mps2 = 0.2;     ///< σ_b0 of P at the first measurement, m/s²
  double history_s = 0.5;                 ///< how far back a delayed measurement may reach, s
  double gap_reset_s = 0.2;  ///< stale() after this long without a valid measurement, s (0: never)

  /// Throws std::invalid_argument naming the field for a non-finite or non-positive value
  /// (gap_reset_s may be 0).
  void Validate() const;
};

/// One inner sample's input to the model, held over the step.
struct FeatureEkfInput {
  double psi_rate_radps = 0.0;      ///< ψ̇ = imu.euler_rate.z(), rad/s
  double roll_rad = 0.0;            ///< φ, rad
  double pitch_rad = 0.0;           ///< θ, rad
  Vec3 f_B = Vec3(0.0, 0.0, -9.8);  ///< accelerometer specific force in B, m/s² (bias included)
  double gravity_mps2 = 9.8;        ///< g, m/s² (the filter copies it from its params)
  bool finite() const;
};

/// The model input of an IMU sample (ψ̇, φ, θ, f_B) with gravity g.
FeatureEkfInput FeatureEkfInputFromImu(const ImuReading& imu, double gravity_mps2);

/// Continuous dynamics ẋ = A(u) x + c(u) of the model above.
Vec9 FeatureEkfDynamics(const Vec9& x, const FeatureEkfInput& u, double z_star_m);
/// The continuous system matrix A(u) (= ∂ẋ/∂x).
Mat9 FeatureEkfSystemMatrix(const FeatureEkfInput& u, double z_star_m);
/// Exact transition over h (s) with u held: x_next = Φ x + γ; F = ∂x_next/∂x = Φ (may be null).
void FeatureEkfTransition(const Vec9& x, const FeatureEkfInput& u, double h, double z_star_m,
                          Vec9* x_next, Mat9* F);
/// Discrete process noise Q_d over h (s) for densities q_a ((m/s²)²·s) and q_b ((m/s²)²/s),
/// series to h³ (see the header comment; meant for h ≤ kFeatureEkfMaxCovarianceStep).
Mat9 FeatureEkfProcessNoise(const FeatureEkfInput& u, double h, double z_star_m, double q_accel,
                            double q_bias);

class FeatureEkf final : public VelocityEstimator {
 public:
  /// Validates params (throws std::invalid_argument).
  explicit FeatureEkf(const FeatureEkfParams& params = {});

  const char* name() const override { return "ekf"; }
  void OnInnerSample(const ImuReading& imu, const OuterCommand& u_applied) override;
  void OnMeasurement(double dt_s, double t_meas_s, const Vec3& y_s123) override;
  FeatureVelocityEstimate Estimate(double t_now_s) override;
  bool stale() const override;
  void SetVelocityHint(const Vec3& v_V) override { v_hint_ = v_V; }
  long reinitialisations() const override { return reinitialisations_; }

  /// Valid measurements not used (too old, or not newer than the last one used).
  long rejected_measurements() const { return rejected_measurements_; }
  /// IMU samples with a non-finite input (the previous valid input was held).
  long bad_inputs() const { return bad_inputs_; }
  bool initialised() const { return initialised_; }
  /// State x and covariance P at filter_time_s() (zero before the first measurement).
  const Vec9& state() const { return x_; }
  const Mat9& covariance() const { return P_; }
  double filter_time_s() const { return t_filter_; }
  std::size_t history_size() const { return history_.size(); }
  const FeatureEkfParams& params() const { return params_; }

 private:
  struct Entry {
    double t_s;
    Vec9 x;
    Mat9 P;
    FeatureEkfInput u;  ///< applied over [t_s, next entry's t_s)
    bool has_state;     ///< false before the first measurement
  };

  /// (x, P) ← over h with u (covariance in steps ≤ kFeatureEkfMaxCovarianceStep).
  void Propagate(const FeatureEkfInput& u, double h, Vec9* x, Mat9* P) const;
  /// Kalman update of (x, P) with y (Joseph form).
  void Update(const Vec3& y, Vec9* x, Mat9* P) const;
  void Reinitialise(const Vec3& y, Vec9* x, Mat9* P) const;
  void Initialise(const Vec3& y, Vec9* x, Mat9* P) const;
  /// Re-propagate from entry i (kept) through the later entries to the last; x_, P_, t_filter_.
  void RepropagateFrom(std::size_t i);
  void Prune();

  FeatureEkfParams params_;
  Mat3 R_;  ///< measurement covariance
  bool initialised_ = false;
  Vec9 x_ = Vec9::Zero();
  Mat9 P_ = Mat9::Zero();
  double t_filter_ = kNaN;     ///< time x_ refers to (NaN: nothing yet)
  double t_present_ = kNaN;    ///< latest inner-sample or Estimate time
  double t_last_meas_ = kNaN;  ///< t_m of the last valid measurement used
  bool arrived_ = false;       ///< a valid measurement was used since the last Estimate
  double t_arrival_ = kNaN;    ///< the present at the Estimate that followed it
  FeatureEkfInput u_last_;     ///< input applied from t_filter_ on
  std::deque<Entry> history_;  ///< time-ordered; its last entry is at t_filter_ (once sampled)
  Vec3 v_hint_ = Vec3::Zero();
  long reinitialisations_ = 0;
  long rejected_measurements_ = 0;
  long bad_inputs_ = 0;
};

}  // namespace ibvs
