#include "sim/empc_controller.hpp"

#include <chrono>
#include <filesystem>

namespace ibvs {

empc::EmpcForm EmpcFormOf(const Scenario& s) {
  return s.empc_form == "joint" ? empc::EmpcForm::kJoint : empc::EmpcForm::kSeparated;
}

EmpcProvision ProvideEmpcController(const Scenario& s) {
  EmpcProvision p;
  if (!s.empc_file.empty() && std::filesystem::is_regular_file(s.empc_file)) {
    try {
      p.controller = std::make_shared<empc::ExplicitController>(
          empc::LoadExplicitController(s.empc_file, s.empc));
    } catch (const std::exception& e) {  // corrupt, truncated or built with other settings
      throw ScenarioError("key 'controller.empc.file': " + std::string(e.what()));
    }
    if (p.controller->form() != EmpcFormOf(s)) {
      throw ScenarioError(
          s.empc_file +
          ": key 'controller.empc.file': the controller's form differs from controller.empc.form");
    }
    p.source = "loaded " + s.empc_file;
    return p;
  }
  const auto t0 = std::chrono::steady_clock::now();
  p.controller = std::make_shared<empc::ExplicitController>(
      empc::BuildExplicitController(s.empc, EmpcFormOf(s), &p.report));
  p.build_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  p.source = "built";
  if (!s.empc_file.empty() && s.empc_build_if_missing) {
    empc::SaveExplicitController(*p.controller, s.empc_file);
    p.source = "built and cached to " + s.empc_file;
  }
  return p;
}

}  // namespace ibvs
