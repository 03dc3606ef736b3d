// MuJoCo quadrotor plant: rigid body (2.4)–(2.7) actuated by four rotors (2.11)–(2.14).
//
// Inputs: rotor thrust commands f_i (N, order of (2.12)); optional external wrench (wind).
// Output: the true state in N (PlantState). Each rotor produces thrust f_i along −b3 at its
// arm and a reaction torque (K_τ/K_T)·f_i about its axis with the alternating signs of (2.12);
// commands are clamped to the rotor's thrust range and pass through an optional first-order
// motor lag τ_m ḟ = f_cmd − f (exact discretisation per physics step).
// This is the only module that writes mjData for dynamics.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "common/signals.hpp"
#include "common/target.hpp"
#include "plant/mujoco_support.hpp"

namespace ibvs {

/// Geom group the renderer never draws (MuJoCo's default visualisation hides groups 3–5; the
/// renderer shows group 3, the airframe, for the presets): the collision ground under a
/// preset's floor.
constexpr int kHiddenGeomGroup = 5;

struct PlantParams {
  /// MJCF with the names used in models/quadrotor_scene.xml (default: that file).
  std::string model_path = IBVS_SOURCE_DIR "/models/quadrotor_scene.xml";
  double physics_dt_s = 0.001;                  ///< MuJoCo timestep
  double gravity_mps2 = 9.8;                    ///< thesis §3.8.1
  double mass_kg = 1.2;                         ///< §3.8.1
  Vec3 inertia_diag_kgm2{0.013, 0.013, 0.023};  ///< §3.8.1, principal axes = B
  double arm_length_m = 0.225;                  ///< l of (2.12): COG to rotor axis
  double yaw_moment_per_thrust_m = 0.016;       ///< K_τ / K_T of (2.13)
  double rotor_thrust_min_N = 0.0;              ///< < 0 only for idealised (reversible) rotors
  double rotor_thrust_max_N = 5.88;             ///< per rotor: thrust-to-weight 2 at 1.2 kg
  double motor_time_constant_s = 0.0;           ///< 0 = thrust follows the command instantly
  Vec3 camera_offset_B_m = Vec3::Zero();  ///< d: camera origin relative to the COG, in B (§4.3.3)
  TargetGeometry target;                  ///< where the board and discs geoms are placed
  /// Scene presets (models/scene_*.xml, issue 19): how many of the geoms distractor1..4 to show,
  /// as dark discs of the target's disc radius beside the board's four edges (+n1, −n1, +n2,
  /// −n2 in that order), this far from the edge (edge to disc edge), m; the rest stay hidden.
  int distractors = 0;
  double distractor_distance_m = 0.3;
  /// Specular, shiny board and disc materials (a laminated print: glare under the lights).
  bool glossy_board = false;
};

/// Initial condition in N.
struct InitialState {
  Vec3 p_NB_N{-1.0, -0.6, -3.0};
  EulerRPY euler{0.0, 0.0, -0.174};
  Vec3 v_NB_N = Vec3::Zero();
  Vec3 w_NB_B = Vec3::Zero();
};

class QuadrotorPlant {
 public:
  /// Loads the model and applies the parameters; throws MujocoError / std::invalid_argument.
  explicit QuadrotorPlant(const PlantParams& params);

  /// Resets time to 0 and the rotors to the hover thrust of each rotor (m g / 4).
  void Reset(const InitialState& x0);
  /// Advances one physics step with the commanded rotor thrusts held.
  void Step(const RotorCommand& cmd);
  /// External force (in N) and torque (in B) at the COG, held until changed (wind, faults).
  void SetExternalWrench(const Vec3& force_N, const Vec3& torque_B);
  /// Moves the target body kinematically to `pose` (TargetBodyPose of its frame T), from the
  /// next step on. The board has no velocity in MuJoCo: contacts with it see a board at rest.
  /// Throws MujocoError if the model has no "target" body.
  void SetTargetPose(const BodyPose& pose);
  /// The MuJoCo body pose (W) of the target frame T at (p_NT_N, R_NT) in N (see
  /// target/target_motion.hpp); the renderer's copy of the model takes the same pose.
  static BodyPose TargetBodyPose(const Vec3& p_NT_N, const Mat3& R_NT);

  PlantState state() const;
  /// Contacts of the vehicle's geoms in the last Step (computed at the pose before that step's
  /// integration): the other geom's name ("geom<id>" when unnamed) and the contact point in N.
  /// Nothing is allocated when there is no contact.
  void VehicleContacts(std::vector<VehicleContact>* out) const;
  double time_s() const { return data_->time; }
  const PlantParams& params() const { return params_; }
  /// Read-only access for the renderer (it only reads kinematics).
  const mjModel* model() const { return model_.get(); }
  const mjData* data() const { return data_.get(); }
  int camera_id() const { return camera_id_; }

 private:
  void ApplyParams();

  PlantParams params_;
  ModelPtr model_;
  DataPtr data_;
  int body_id_ = -1, camera_id_ = -1, target_body_id_ = -1;
  std::array<int, kNumRotors> actuator_id_{};
  std::array<double, kNumRotors> thrust_N_{};  ///< motor-lag state: thrust produced now
  double lag_alpha_ = 1.0;                     ///< 1 − exp(−dt/τ_m)
};

}  // namespace ibvs
