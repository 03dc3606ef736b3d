// Velocity estimators of the outer loop (observer.type), one interface for three methods:
//   high_gain                    the thesis's observer (3.8)–(3.11), fed each measurement as if
//                                it were current (HighGainObserver);
//   high_gain_delay_compensated  the same observer run at the measurement time, its state then
//                                predicted to the present through the model (3.2), (2.28) with
//                                the commands actually applied in between (DelayCompensatedHgo);
//   ekf                          a Kalman filter on the feature dynamics (2.28) and (3.2) driven
//                                by the accelerometer and the gyro, with delayed-measurement
//                                updates by re-propagation from a stored history (FeatureEkf).
//
// Timing contract (what the closed loop guarantees):
//   - OnInnerSample is called once per inner-loop step, in time order, with the IMU sample of
//     that instant and the outer-loop command applied from that instant on;
//   - OnMeasurement is called once per camera instant, after the inner samples up to that
//     instant; t_meas_s is the time the measurement refers to (mid-exposure, ≤ the present),
//     strictly increasing over valid measurements; y = (s1, s2, s3) with a NaN: no measurement;
//     dt_s is the time since the previous camera instant (the thesis observer's step);
//   - Estimate(t_now_s) is called after OnMeasurement, for the present camera instant.
// Frames: v in V (the yaw frame of §2.1), m/s; s dimensionless (2.27).
#pragma once

#include <memory>

#include "common/signals.hpp"

namespace ibvs {

/// What an estimator reports for the present.
struct FeatureVelocityEstimate {
  Vec3 v_V = Vec3::Zero();           ///< velocity in V at the query time, m/s
  Vec3 s123 = Vec3::Constant(kNaN);  ///< (s1, s2, s3) predicted at the query time (NaN: none)
  double measurement_t_s = kNaN;     ///< time of the last measurement used, s (NaN: none yet)
};

class VelocityEstimator {
 public:
  virtual ~VelocityEstimator() = default;
  virtual const char* name() const = 0;
  /// Inner-rate sample at imu.t_s: the IMU reading and the command applied from then on.
  virtual void OnInnerSample(const ImuReading& imu, const OuterCommand& u_applied) = 0;
  /// A camera instant: dt_s since the previous one; y measured at t_meas_s (NaN: none).
  virtual void OnMeasurement(double dt_s, double t_meas_s, const Vec3& y_s123) = 0;
  /// The estimate at the present time t_now_s (≥ the last sample's time).
  virtual FeatureVelocityEstimate Estimate(double t_now_s) = 0;
  /// True while the measurement gap exceeds the estimator's limit (observer.gap_reset_s).
  virtual bool stale() const = 0;
  /// Velocity (V, m/s) to start from at an initialisation after a gap (the velocity sensor).
  virtual void SetVelocityHint(const Vec3& v_V) = 0;
  /// Re-initialisations after gaps so far.
  virtual long reinitialisations() const = 0;
};

}  // namespace ibvs
