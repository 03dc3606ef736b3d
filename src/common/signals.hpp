// Every signal that crosses a module boundary, in the order of the data flow (src/README.md).
// SI units inside (m, s, rad, N, kg); pixels only at the image boundary (suffix _px).
// Frame names follow src/README.md: p_NB_N = position of B in N expressed in N, R_NB maps
// B-vectors to N, v_V = velocity expressed in V.
#pragma once

#include <array>
#include <cmath>
#include <limits>
#include <string>

#include "common/frames.hpp"

namespace ibvs {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr int kNumRotors = 4;
constexpr int kNumTargetPoints = 4;

/// A window of simulated time [start_s, start_s + duration_s), s (fault windows).
struct TimeWindow {
  double start_s = 0.0;
  double duration_s = 0.0;
  bool Contains(double t_s) const { return t_s >= start_s && t_s < start_s + duration_s; }
};

// ---- Plant ----------------------------------------------------------------------------------

/// Rotor thrust commands f_i of (2.12)–(2.14), N, rotor order of (2.12):
/// 1 front-right, 2 rear-right, 3 rear-left, 4 front-left (X configuration, B frame).
struct RotorCommand {
  std::array<double, kNumRotors> thrust_N{};
};

/// True rigid-body state of the vehicle (COG = origin of B), from the plant.
struct PlantState {
  double t_s = 0.0;
  Vec3 p_NB_N = Vec3::Zero();    ///< position of the COG in N, m
  Mat3 R_NB = Mat3::Identity();  ///< orientation of B in N
  Vec3 v_NB_N = Vec3::Zero();    ///< linear velocity in N, m/s
  Vec3 w_NB_B = Vec3::Zero();    ///< angular velocity Ω^c of B w.r.t. N expressed in B, rad/s
  Vec3 a_NB_N = Vec3::Zero();    ///< linear acceleration of the COG in N, m/s² (of the last step)
  std::array<double, kNumRotors> rotor_thrust_N{};  ///< thrust each rotor produces now, N
};

/// One contact of the vehicle's geoms with another geom in a physics step (plant output).
struct VehicleContact {
  std::string surface;      ///< the other geom's name (ground, board, …)
  Vec3 p_N = Vec3::Zero();  ///< contact point in N, m
};

// ---- Sensing --------------------------------------------------------------------------------

/// IMU output (§3.7: η and η̇ are measurable from the IMU).
struct ImuReading {
  double t_s = 0.0;
  EulerRPY euler;                  ///< η = (φ, θ, ψ), rad
  Vec3 euler_rate = Vec3::Zero();  ///< η̇ = W(η) Ω^c, rad/s
  Vec3 w_NB_B = Vec3::Zero();      ///< gyro: Ω^c, rad/s
  /// Accelerometer: specific force R_NBᵀ (a − g n3) in B, m/s² (−g along b3 at hover).
  Vec3 specific_force_B = Vec3::Zero();
};

// ---- Perception (pixels → features) ---------------------------------------------------------

/// Outcome of blob extraction on one image (thesis Alg. 1–3).
enum class ExtractionStatus {
  kFound = 0,      ///< all four blobs detected directly
  kCompleted = 1,  ///< some blobs recovered from the board corners by a homography
  kNotFound = 2,   ///< no valid target: no points are reported
  kNoImage = 3,    ///< no frame was available at this step
};
const char* ToString(ExtractionStatus s);

/// The four target points in the real image, px, in the order documented by the extractor.
struct TargetPointsPx {
  ExtractionStatus status = ExtractionStatus::kNoImage;
  std::array<Vec2, kNumTargetPoints> point_px{};
  std::array<bool, kNumTargetPoints> measured{};  ///< false where a point was completed
  bool valid() const {
    return status == ExtractionStatus::kFound || status == ExtractionStatus::kCompleted;
  }
};

/// Image moments s = (s1, s2, s3, s4) of (2.27), dimensionless (s4 in rad).
struct ImageMoments {
  double s1 = kNaN, s2 = kNaN, s3 = kNaN, s4 = kNaN;
  bool finite() const {
    return std::isfinite(s1) && std::isfinite(s2) && std::isfinite(s3) && std::isfinite(s4);
  }
};

/// What the outer loop receives from perception at a camera instant.
struct FeatureMeasurement {
  double t_s = 0.0;    ///< measurement time (mid-exposure of the frame), s
  bool valid = false;  ///< false: target not measured at this instant (s is NaN)
  ImageMoments s;
  /// s extrapolated from the measurement at t_s to the present by the velocity estimator
  /// (observer.type high_gain_delay_compensated, ekf); false: s is the measurement itself.
  bool predicted = false;
};

// ---- Estimation -----------------------------------------------------------------------------

/// Linear-velocity estimate of the high-gain observer (3.11), expressed in V, m/s.
struct VelocityEstimate {
  Vec3 v_V = Vec3::Zero();
};

/// Onboard velocity sensor sample (optical flow / odometry), m/s in V.
struct VelocityMeasurement {
  double t_s = 0.0;  ///< sample time, s
  Vec3 v_V = Vec3::Zero();
  bool valid = false;
};

// ---- Outer loop -----------------------------------------------------------------------------

/// Outer-loop input u = (ψ̇, f1, f2, f3) of (3.3), with f = g E3 − R_VC E3 T/m (3.1), m/s².
struct OuterCommand {
  double psi_rate_d = 0.0;  ///< ψ̇_d, rad/s
  Vec3 f_V = Vec3::Zero();  ///< (f1d, f2d, f3d), m/s², in V
};

/// Thrust and attitude set-point for the inner loop, from (3.23)–(3.24).
struct AttitudeSetpoint {
  double thrust_N = 0.0;              ///< T_d
  EulerRPY euler_d;                   ///< η_d = (φ_d, θ_d, ψ_d), rad
  Vec3 euler_rate_d = Vec3::Zero();   ///< η̇_d feed-forward (zero unless a reference gives it)
  Vec3 euler_accel_d = Vec3::Zero();  ///< η̈_d feed-forward
};

// ---- Inner loop -----------------------------------------------------------------------------

/// Collective thrust and body torque τ^c demanded from the mixer (2.14).
struct BodyWrenchCommand {
  double thrust_N = 0.0;      ///< T along −b3
  Vec3 tau_B = Vec3::Zero();  ///< τ^c in B, N·m
};

}  // namespace ibvs
