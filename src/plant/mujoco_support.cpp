#include "plant/mujoco_support.hpp"

#include <cstdio>

namespace ibvs {
namespace {

void ThrowingError(const char* msg) { throw MujocoError(std::string("MuJoCo error: ") + msg); }
void PrintingWarning(const char* msg) { std::fprintf(stderr, "MuJoCo warning: %s\n", msg); }

}  // namespace

void InstallMujocoErrorHandlers() {
  mju_user_error = ThrowingError;
  mju_user_warning = PrintingWarning;
}

ModelPtr LoadModel(const std::string& path) {
  InstallMujocoErrorHandlers();
  char error[1024] = "";
  ModelPtr m(mj_loadXML(path.c_str(), nullptr, error, sizeof(error)));
  if (!m) throw MujocoError("cannot load model '" + path + "': " + error);
  return m;
}

int RequireId(const mjModel* m, mjtObj type, const char* name) {
  const int id = mj_name2id(m, type, name);
  if (id < 0) {
    throw MujocoError(std::string("model has no ") + mju_type2Str(type) + " named '" + name + "'");
  }
  return id;
}

}  // namespace ibvs
