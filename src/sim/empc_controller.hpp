// Obtaining the explicit controller a scenario asks for: load its file (checked against the
// scenario's settings), or build it — and, as a cache, write the file when asked to.
#pragma once

#include <memory>
#include <string>

#include "control/empc/explicit_mpc.hpp"
#include "sim/scenario.hpp"

namespace ibvs {

struct EmpcProvision {
  std::shared_ptr<const empc::ExplicitController> controller;
  std::string source;        ///< "loaded FILE", "built", "built and cached to FILE"
  double build_seconds = 0;  ///< 0 when loaded
  empc::BuildReport report;  ///< filled when built
};

empc::EmpcForm EmpcFormOf(const Scenario& s);
/// Throws std::runtime_error naming the file for corrupt / mismatched controller files.
EmpcProvision ProvideEmpcController(const Scenario& s);

}  // namespace ibvs
