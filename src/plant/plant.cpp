#include "plant/plant.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace ibvs {
namespace {

// Rotor positions in B (FRD) of (2.12) on a diagonal of half-length l/√2: 1 front-right,
// 2 rear-right, 3 rear-left, 4 front-left; yaw reaction sign about b3 per (2.12).
constexpr std::array<double, kNumRotors> kRotorX{+1, -1, -1, +1};
constexpr std::array<double, kNumRotors> kRotorY{+1, +1, -1, -1};
constexpr std::array<double, kNumRotors> kYawSignB3{-1, +1, -1, +1};

Mat3 RotationFromMjQuat(const mjtNum* q) {
  return Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
}

void CheckPositive(double v, const char* what) {
  if (!(v > 0.0) || !std::isfinite(v)) {
    throw std::invalid_argument(std::string(what) + " must be a positive finite number");
  }
}

}  // namespace

QuadrotorPlant::QuadrotorPlant(const PlantParams& params)
    : params_(params), model_(LoadModel(params.model_path)) {
  const mjModel* m = model_.get();
  body_id_ = RequireId(m, mjOBJ_BODY, "quadrotor");
  camera_id_ = RequireId(m, mjOBJ_CAMERA, "down");
  for (int i = 0; i < kNumRotors; ++i) {
    const std::string name = "rotor" + std::to_string(i + 1);
    actuator_id_[i] = RequireId(m, mjOBJ_ACTUATOR, name.c_str());
    RequireId(m, mjOBJ_SITE, name.c_str());
  }
  if (m->nq != 7 || m->nv != 6) {
    throw MujocoError("model '" + params.model_path + "' must have exactly one free joint");
  }
  ApplyParams();
  data_.reset(mj_makeData(m));
  Reset(InitialState{});
}

void QuadrotorPlant::ApplyParams() {
  mjModel* m = model_.get();
  const PlantParams& p = params_;
  CheckPositive(p.physics_dt_s, "physics_dt_s");
  CheckPositive(p.mass_kg, "mass_kg");
  for (int i = 0; i < 3; ++i) CheckPositive(p.inertia_diag_kgm2[i], "inertia_diag_kgm2");
  CheckPositive(p.arm_length_m, "arm_length_m");
  if (!(p.rotor_thrust_max_N > p.rotor_thrust_min_N)) {
    throw std::invalid_argument("rotor thrust range must satisfy min < max");
  }
  if (!(p.motor_time_constant_s >= 0)) {
    throw std::invalid_argument("motor_time_constant_s must be >= 0");
  }

  // Physics step and gravity (thesis g = 9.8 m/s²).
  m->opt.timestep = p.physics_dt_s;
  m->opt.gravity[0] = m->opt.gravity[1] = 0.0;
  m->opt.gravity[2] = -p.gravity_mps2;

  // Mass and principal inertia; B's axes are principal (FLU and FRD share diagonal inertia).
  m->body_mass[body_id_] = p.mass_kg;
  for (int i = 0; i < 3; ++i) m->body_inertia[3 * body_id_ + i] = p.inertia_diag_kgm2[i];

  // Rotor sites, reaction-torque ratio (gear) and thrust range; MuJoCo sites are in FLU.
  const double a = p.arm_length_m / std::sqrt(2.0);
  for (int i = 0; i < kNumRotors; ++i) {
    const int site = m->actuator_trnid[2 * actuator_id_[i]];
    const Vec3 r_F = VectorFFromB(Vec3(kRotorX[i] * a, kRotorY[i] * a, 0.0));
    m->site_pos[3 * site + 0] = r_F.x();
    m->site_pos[3 * site + 1] = r_F.y();
    mjtNum* gear = m->actuator_gear + 6 * actuator_id_[i];
    gear[0] = gear[1] = gear[3] = gear[4] = 0.0;
    gear[2] = 1.0;                                         // thrust along +z_F = −b3
    gear[5] = -kYawSignB3[i] * p.yaw_moment_per_thrust_m;  // about z_F = −b3
    m->actuator_ctrllimited[actuator_id_[i]] = 1;
    m->actuator_ctrlrange[2 * actuator_id_[i]] = p.rotor_thrust_min_N;
    m->actuator_ctrlrange[2 * actuator_id_[i] + 1] = p.rotor_thrust_max_N;
  }

  // Camera mounting offset d (§4.3.3), B = C orientation.
  const Vec3 d_F = VectorFFromB(p.camera_offset_B_m);
  for (int i = 0; i < 3; ++i) m->cam_pos[3 * camera_id_ + i] = d_F[i];

  // Target geometry: board and disc sizes and disc centres.
  const TargetGeometry& t = p.target;
  CheckPositive(t.board_length_m, "board_length_m");
  CheckPositive(t.board_width_m, "board_width_m");
  CheckPositive(t.disc_radius_m, "disc_radius_m");
  const int board = RequireId(m, mjOBJ_GEOM, "board");
  m->geom_size[3 * board + 0] = 0.5 * t.board_length_m;
  m->geom_size[3 * board + 1] = 0.5 * t.board_width_m;
  m->geom_rbound[board] = Eigen::Map<const Eigen::Vector3d>(m->geom_size + 3 * board).norm();
  for (int k = 0; k < kNumTargetPoints; ++k) {
    const std::string name = "disc" + std::to_string(k + 1);
    const int g = RequireId(m, mjOBJ_GEOM, name.c_str());
    const Vec3 c_W = PositionWFromN(Vec3(t.disc_centres_N[k].x(), t.disc_centres_N[k].y(), 0.0));
    m->geom_pos[3 * g + 0] = c_W.x();
    m->geom_pos[3 * g + 1] = c_W.y();
    m->geom_size[3 * g + 0] = t.disc_radius_m;
    m->geom_rbound[g] = std::hypot(t.disc_radius_m, m->geom_size[3 * g + 1]);
  }

  // Scene presets: distractors beside the board's edges, a glossy board.
  const double r = t.disc_radius_m, d = p.distractor_distance_m;
  const Vec2 at[4] = {
      Vec2(0.5 * t.board_length_m + d + r, 0), Vec2(-0.5 * t.board_length_m - d - r, 0),
      Vec2(0, 0.5 * t.board_width_m + d + r), Vec2(0, -0.5 * t.board_width_m - d - r)};
  for (int k = 0; k < 4; ++k) {
    const std::string name = "distractor" + std::to_string(k + 1);
    const int g = mj_name2id(m, mjOBJ_GEOM, name.c_str());
    if (g < 0 && k < p.distractors) {
      throw MujocoError("model '" + p.model_path + "' has no geom '" + name +
                        "' (scene.distractors needs a scene preset)");
    }
    if (g < 0 || k >= p.distractors) continue;
    const Vec3 c_W = PositionWFromN(Vec3(at[k].x(), at[k].y(), -0.0005));
    for (int i = 0; i < 3; ++i) m->geom_pos[3 * g + i] = c_W[i];
    m->geom_size[3 * g + 0] = r;
    m->geom_rbound[g] = std::hypot(r, m->geom_size[3 * g + 1]);
  }
  // A preset's own floor plane (floor_visual) covers the collision ground in the image: the
  // ground goes to a geom group the renderer does not draw, so the floor is shaded once.
  if (mj_name2id(m, mjOBJ_GEOM, "floor_visual") >= 0) {
    m->geom_group[RequireId(m, mjOBJ_GEOM, "ground")] = kHiddenGeomGroup;
  }
  if (p.glossy_board) {                            // a laminated print: the board and its discs
    for (const char* name : {"board", "disc1"}) {  // the discs share one material
      const int mat = m->geom_matid[RequireId(m, mjOBJ_GEOM, name)];
      if (mat < 0) throw MujocoError("model '" + p.model_path + "': " + name + " has no material");
      m->mat_specular[mat] = 1.0f;
      m->mat_shininess[mat] = 0.8f;
    }
  }

  // Motor lag as an exact first-order discretisation over one physics step.
  lag_alpha_ =
      p.motor_time_constant_s > 0 ? 1.0 - std::exp(-p.physics_dt_s / p.motor_time_constant_s) : 1.0;
}

void QuadrotorPlant::Reset(const InitialState& x0) {
  const mjModel* m = model_.get();
  mjData* d = data_.get();
  mj_resetData(m, d);
  mj_setConst(model_.get(), d);

  // Pose and velocity from N / B into MuJoCo's W / FLU coordinates.
  const Vec3 p_W = PositionWFromN(x0.p_NB_N);
  const Eigen::Quaterniond q_WF(RotationWFFromNB(RotationFromEuler(x0.euler)));
  const Vec3 v_W = FlipYZ() * x0.v_NB_N;
  const Vec3 w_F = VectorFFromB(x0.w_NB_B);
  for (int i = 0; i < 3; ++i) {
    d->qpos[i] = p_W[i];
    d->qvel[i] = v_W[i];
    d->qvel[3 + i] = w_F[i];
  }
  d->qpos[3] = q_WF.w();
  d->qpos[4] = q_WF.x();
  d->qpos[5] = q_WF.y();
  d->qpos[6] = q_WF.z();

  // Rotors start at the hover thrust (as if the vehicle had been hovering).
  thrust_N_.fill(params_.mass_kg * params_.gravity_mps2 / kNumRotors);
  for (int i = 0; i < kNumRotors; ++i) d->ctrl[actuator_id_[i]] = thrust_N_[i];
  mj_forward(m, d);
}

void QuadrotorPlant::Step(const RotorCommand& cmd) {
  mjData* d = data_.get();
  for (int i = 0; i < kNumRotors; ++i) {
    // Clamp to the rotor's range, then the first-order motor lag.
    const double c = std::clamp(std::isfinite(cmd.thrust_N[i]) ? cmd.thrust_N[i] : 0.0,
                                params_.rotor_thrust_min_N, params_.rotor_thrust_max_N);
    thrust_N_[i] += lag_alpha_ * (c - thrust_N_[i]);
    d->ctrl[actuator_id_[i]] = thrust_N_[i];
  }
  mj_step(model_.get(), d);
}

BodyPose QuadrotorPlant::TargetBodyPose(const Vec3& p_NT_N, const Mat3& R_NT) {
  // The body's axes are W's at rest (z up), T's are N's: R_W,body = R_WN R_NT R_NW.
  BodyPose b;
  const Vec3 p_W = PositionWFromN(p_NT_N);
  const Eigen::Quaterniond q(FlipYZ() * R_NT * FlipYZ());
  for (int i = 0; i < 3; ++i) b.pos[i] = p_W[i];
  b.quat = {q.w(), q.x(), q.y(), q.z()};
  return b;
}

void QuadrotorPlant::SetTargetPose(const BodyPose& pose) {
  if (target_body_id_ < 0) target_body_id_ = RequireId(model_.get(), mjOBJ_BODY, "target");
  SetBodyPose(model_.get(), target_body_id_, pose);
}

void QuadrotorPlant::SetExternalWrench(const Vec3& force_N, const Vec3& torque_B) {
  mjData* d = data_.get();
  const Vec3 f_W = FlipYZ() * force_N;
  const Vec3 t_W = RotationFromMjQuat(d->qpos + 3) * VectorFFromB(torque_B);
  for (int i = 0; i < 3; ++i) {
    d->xfrc_applied[6 * body_id_ + i] = f_W[i];
    d->xfrc_applied[6 * body_id_ + 3 + i] = t_W[i];
  }
}

PlantState QuadrotorPlant::state() const {
  const mjData* d = data_.get();
  PlantState s;
  s.t_s = d->time;
  s.p_NB_N = PositionNFromW(Vec3(d->qpos[0], d->qpos[1], d->qpos[2]));
  s.R_NB = RotationNBFromWF(RotationFromMjQuat(d->qpos + 3));
  s.v_NB_N = FlipYZ() * Vec3(d->qvel[0], d->qvel[1], d->qvel[2]);
  s.w_NB_B = VectorBFromF(Vec3(d->qvel[3], d->qvel[4], d->qvel[5]));
  // qacc of a free joint: the derivative of its world-frame linear velocity (from mj_forward
  // at the start of the last step, contact forces included).
  s.a_NB_N = FlipYZ() * Vec3(d->qacc[0], d->qacc[1], d->qacc[2]);
  s.rotor_thrust_N = thrust_N_;
  return s;
}

void QuadrotorPlant::VehicleContacts(std::vector<VehicleContact>* out) const {
  out->clear();
  const mjModel* m = model_.get();
  const mjData* d = data_.get();
  for (int i = 0; i < d->ncon; ++i) {
    const mjContact& c = d->contact[i];
    const bool v1 = m->geom_bodyid[c.geom1] == body_id_, v2 = m->geom_bodyid[c.geom2] == body_id_;
    if (v1 == v2) continue;  // not the vehicle's (or a self-contact)
    const int other = v1 ? c.geom2 : c.geom1;
    const char* name = mj_id2name(m, mjOBJ_GEOM, other);
    VehicleContact vc;
    vc.surface = name ? name : "geom" + std::to_string(other);
    vc.p_N = PositionNFromW(Vec3(c.pos[0], c.pos[1], c.pos[2]));
    out->push_back(vc);
  }
}

}  // namespace ibvs
