// The classical IBVS law as an out-of-tree plug-in library (what a user builds): the same law
// as the in-tree plug-in, registered as external_classical_ibvs.
#include "plugin/plugin.hpp"
#include "plugins/classical_ibvs/classical_ibvs.hpp"

IBVS_PLUGIN_REGISTER(registrar) {
  registrar.AddController("external_classical_ibvs", [](const ibvs::plugin::ControllerContext& c) {
    return std::make_unique<ibvs::classical_ibvs::ClassicalIbvs>(
        ibvs::classical_ibvs::ParamsFrom(c));
  });
}
