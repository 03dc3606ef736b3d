#include "sim/outer_loop_factory.hpp"

#include <algorithm>
#include <chrono>
#include <deque>
#include <filesystem>
#include <mutex>

#include "control/empc/empc_outer_loop.hpp"
#include "control/nmpc/nmpc_outer_loop.hpp"
#include "features/image_moments.hpp"
#include "plugin/registry.hpp"

namespace ibvs {

EmpcProvision ProvideEmpcController(const Scenario& s) {
  EmpcProvision p;
  if (!s.empc_file.empty() && std::filesystem::is_regular_file(s.empc_file)) {
    try {
      p.controller = std::make_shared<empc::ExplicitController>(
          empc::LoadExplicitController(s.empc_file, s.empc));
    } catch (const std::exception& e) {  // corrupt, truncated or built with other settings
      throw ScenarioError("key 'controller.empc.file': " + std::string(e.what()));
    }
    if (p.controller->form() != s.empc_form) {
      throw ScenarioError(
          s.empc_file +
          ": key 'controller.empc.file': the controller's form differs from controller.empc.form");
    }
    p.source = "loaded " + s.empc_file;
    return p;
  }
  const auto t0 = std::chrono::steady_clock::now();
  p.controller = std::make_shared<empc::ExplicitController>(
      empc::BuildExplicitController(s.empc, s.empc_form, &p.report));
  p.build_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  p.source = "built";
  if (!s.empc_file.empty() && s.empc_build_if_missing) {
    empc::SaveExplicitController(*p.controller, s.empc_file);
    p.source = "built and cached to " + s.empc_file;
  }
  return p;
}

namespace {

NmpcOuterLoopParams NmpcLoopParams(const Scenario& s) {
  NmpcOuterLoopParams np;
  np.nmpc = s.nmpc;
  np.nmpc.mass_kg = s.mass_kg;
  np.nmpc.g = s.gravity_mps2;
  np.nmpc.z_star_m = s.z_star_m;
  np.nmpc.T_pred_s = s.nmpc_prediction_step_s > 0 ? s.nmpc_prediction_step_s : s.outer_period_s;
  np.nmpc.thrust_min_N = s.nmpc_thrust_min_mg * s.mass_kg * s.gravity_mps2;
  np.nmpc.thrust_max_N = s.nmpc_thrust_max_mg * s.mass_kg * s.gravity_mps2;
  np.fov_adjustment = s.fov_adjustment;
  np.fov = s.fov;
  np.fov.image_centre_px = Vec2(s.camera.cx_px(), s.camera.cy_px());
  np.fov.fx_px = s.camera.fx_px();
  if (np.fov.boundary <= 0) np.fov.boundary = ImageHalfSideNormalised(s.camera);
  np.lost_hold_s = s.lost_hold_s;
  NmpcParams::Visibility& vis = np.nmpc.visibility;
  if (vis.enabled) {
    vis.width_px = s.camera.width_px;
    vis.height_px = s.camera.height_px;
    const TargetPointsN target = s.target.points_N();
    // The features describe O_c without offset compensation, the COG with it (closed_loop.cpp)
    const Vec3 d_C = s.offset_compensation == OffsetCompensation::kNone
                         ? Vec3::Zero()
                         : Vec3(s.camera_offset_body_m);
    vis.geometry = nmpc::VisibilityGeometry::From(
        s.camera, target, TargetPrincipalAxisAngle(target), s.z_star_m, s.gravity_mps2, d_C);
  }
  return np;
}

/// The explicit controller for a run, shared with the earlier runs of this process that asked
/// for the same one (a batch worker runs many: building takes seconds, loading a file tens of
/// milliseconds). ExplicitController is immutable after construction (Evaluate is const and
/// keeps no state), so sharing it cannot couple runs. The key is everything the controller
/// depends on: the settings, the form and, for a file, its path, size and modification time
/// (a file rebuilt between runs is loaded again).
std::shared_ptr<const empc::ExplicitController> SharedEmpcController(const Scenario& s) {
  std::string key = s.empc.ToText() + "\nform " + NameOf(s.empc_form) + "\nfile " + s.empc_file;
  std::error_code ec;
  if (!s.empc_file.empty() && std::filesystem::is_regular_file(s.empc_file, ec)) {
    key += " " + std::to_string(std::filesystem::file_size(s.empc_file, ec)) + " " +
           std::to_string(
               std::filesystem::last_write_time(s.empc_file, ec).time_since_epoch().count());
  }
  static std::mutex mutex;
  static std::deque<std::pair<std::string, std::shared_ptr<const empc::ExplicitController>>>
      cache;  // most recent first; a few entries (a joint controller can be large)
  constexpr size_t kCapacity = 3;
  std::lock_guard<std::mutex> lock(mutex);
  for (const auto& [k, controller] : cache) {
    if (k == key) return controller;
  }
  std::shared_ptr<const empc::ExplicitController> controller = ProvideEmpcController(s).controller;
  cache.emplace_front(key, controller);
  if (cache.size() > kCapacity) cache.pop_back();
  return controller;
}

/// The servoing law of controller.type (and the explicit controller's region count).
std::unique_ptr<OuterLoopController> MakeServo(const Scenario& s, long long* empc_regions) {
  switch (s.controller_type) {
    case ControllerType::kNmpc:
      return std::make_unique<NmpcOuterLoop>(NmpcLoopParams(s));
    case ControllerType::kEmpc: {
      std::shared_ptr<const empc::ExplicitController> controller = SharedEmpcController(s);
      *empc_regions = controller->region_count();
      return std::make_unique<EmpcOuterLoop>(controller, s.empc_loop);
    }
    case ControllerType::kPlugin:  // its library was loaded when the scenario was
      return plugin::MakeController(s.controller_plugin.name, ControllerContextOf(s));
    case ControllerType::kHover:
    case ControllerType::kAttitudeSquareWave:
      break;
  }
  return std::make_unique<HoverHold>();
}

}  // namespace

OuterLoop MakeOuterLoop(const Scenario& s, std::unique_ptr<OuterLoopController> servo) {
  OuterLoop loop;
  if (!servo) servo = MakeServo(s, &loop.empc_regions);
  SupervisorParams sp;
  sp.termination_weighted_error = s.termination_weighted_error;
  sp.q_diag = s.nmpc.q_diag;
  sp.x_ref = s.nmpc.x_ref;
  sp.landing = s.landing;
  sp.z_star_m = s.z_star_m;
  sp.lost_target = s.lost_target;
  sp.lost_target.image_width_px = s.camera.width_px;
  sp.lost_target.image_height_px = s.camera.height_px;
  sp.lost_target.fx_px = s.camera.fx_px();
  if (sp.lost_target.handover_margin < 0) {  // 0.3 of the half side: 0.15 min(W, H) px
    sp.lost_target.handover_margin =
        0.15 * std::min(s.camera.width_px, s.camera.height_px) / s.camera.fx_px();
  }
  // Hover never uses the measurement: no lost-target law under it.
  if (s.controller_type == ControllerType::kHover)
    sp.lost_target.policy = LostTargetPolicyKind::kThesis;
  sp.square_wave_study = s.controller_type == ControllerType::kAttitudeSquareWave;
  sp.square_wave = s.square_wave;
  sp.mass_kg = s.mass_kg;
  sp.gravity_mps2 = s.gravity_mps2;
  sp.outer_period_s = s.outer_period_s;
  loop.supervisor = std::make_unique<Supervisor>(sp, std::move(servo));
  return loop;
}

}  // namespace ibvs
