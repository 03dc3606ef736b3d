// Building the outer loop a scenario asks for (the one factory): the servoing law — NMPC
// (with the optional adjustment law), EMPC + yaw law (its explicit controller loaded from a
// file, built, or built and cached), or hover — under the Supervisor (termination, landing,
// the §3.8.5 square-wave study).
#pragma once

#include <memory>
#include <string>

#include "control/empc/explicit_mpc.hpp"
#include "control/supervisor.hpp"
#include "sim/scenario.hpp"

namespace ibvs {

struct EmpcProvision {
  std::shared_ptr<const empc::ExplicitController> controller;
  std::string source;        ///< "loaded FILE", "built", "built and cached to FILE"
  double build_seconds = 0;  ///< 0 when loaded
  empc::BuildReport report;  ///< filled when built
};

/// The explicit controller of the scenario's controller.empc settings. Throws ScenarioError
/// naming the file for corrupt / mismatched controller files.
EmpcProvision ProvideEmpcController(const Scenario& s);

struct OuterLoop {
  std::unique_ptr<Supervisor> supervisor;
  long long empc_regions = 0;  ///< regions of the explicit controller (0 unless EMPC)
};

/// The supervised outer loop of the scenario. Throws ScenarioError for a bad EMPC file. The
/// explicit controller is built or loaded once per process for the same settings and file
/// (shared, immutable) and reused by later runs, e.g. in a batch worker.
/// `servo`, when given, replaces the scenario's servoing law (under the same Supervisor).
OuterLoop MakeOuterLoop(const Scenario& s, std::unique_ptr<OuterLoopController> servo = nullptr);

}  // namespace ibvs
