#include "plant/mujoco_support.hpp"

#include <cstdio>
#include <deque>
#include <fstream>
#include <mutex>
#include <sstream>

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
  // Parsing and compiling the MJCF costs milliseconds and every run of a batch worker loads the
  // same file: keep the compiled model of the last few (path, file text) pairs and hand out
  // copies (mj_copyModel: the same model, bit for bit).
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  const std::string key = path + '\n' + text.str();
  static std::mutex mutex;
  static std::deque<std::pair<std::string, ModelPtr>> cache;  // most recent first
  constexpr size_t kCapacity = 4;
  std::lock_guard<std::mutex> lock(mutex);
  for (const auto& [k, model] : cache) {
    if (k == key) return ModelPtr(mj_copyModel(nullptr, model.get()));
  }
  char error[1024] = "";
  ModelPtr m(mj_loadXML(path.c_str(), nullptr, error, sizeof(error)));
  if (!m) throw MujocoError("cannot load model '" + path + "': " + error);
  if (in) {
    cache.emplace_front(key, ModelPtr(mj_copyModel(nullptr, m.get())));
    if (cache.size() > kCapacity) cache.pop_back();
  }
  return m;
}

void SetBodyPose(mjModel* m, int body, const BodyPose& pose) {
  for (int i = 0; i < 3; ++i) m->body_pos[3 * body + i] = pose.pos[i];
  for (int i = 0; i < 4; ++i) m->body_quat[4 * body + i] = pose.quat[i];
}

int RequireId(const mjModel* m, mjtObj type, const char* name) {
  const int id = mj_name2id(m, type, name);
  if (id < 0) {
    throw MujocoError(std::string("model has no ") + mju_type2Str(type) + " named '" + name + "'");
  }
  return id;
}

}  // namespace ibvs
