// Small MuJoCo helpers shared by the plant and the renderer: error handling and RAII owners.
//
// MuJoCo 2.2.2's default error handler waits on stdin and writes MUJOCO_LOG.TXT (src/README.md);
// InstallMujocoErrorHandlers() replaces it with one that throws ibvs::MujocoError, so a MuJoCo
// error becomes an ordinary, located C++ error instead of a hang.
#pragma once

#include <mujoco/mujoco.h>

#include <array>
#include <memory>
#include <stdexcept>
#include <string>

namespace ibvs {

struct MujocoError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Idempotent; call before any other MuJoCo function.
void InstallMujocoErrorHandlers();

struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct DataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};
using ModelPtr = std::unique_ptr<mjModel, ModelDeleter>;
using DataPtr = std::unique_ptr<mjData, DataDeleter>;

/// Load an MJCF file; throws MujocoError naming the file and MuJoCo's message on failure.
/// A file loaded before in this process (same path and text) is not compiled again: the result
/// is a copy of the model compiled then (files it includes are not part of that key).
ModelPtr LoadModel(const std::string& path);

/// Id of a named object; throws MujocoError naming the object when the model lacks it.
/// Pose of a body without joints relative to its parent (m and MuJoCo's (w, x, y, z) quaternion,
/// in W), for a model whose body is moved kinematically (body_pos / body_quat).
struct BodyPose {
  std::array<double, 3> pos{0.0, 0.0, 0.0};
  std::array<double, 4> quat{1.0, 0.0, 0.0, 0.0};
};
/// Writes the pose into m's body `body` (the next mj_kinematics / mj_step uses it).
void SetBodyPose(mjModel* m, int body, const BodyPose& pose);

int RequireId(const mjModel* m, mjtObj type, const char* name);

}  // namespace ibvs
