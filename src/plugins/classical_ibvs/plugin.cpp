// The classical IBVS baseline as a plug-in: `controller.type: classical_ibvs`, its gains in
// `controller.params` (README "Your own controller"; scenarios/README.md lists the keys).
#include "plugin/plugin.hpp"

#include "classical_ibvs.hpp"

IBVS_PLUGIN_REGISTER(registrar) {
  registrar.AddController("classical_ibvs", [](const ibvs::plugin::ControllerContext& c) {
    return std::make_unique<ibvs::classical_ibvs::ClassicalIbvs>(
        ibvs::classical_ibvs::ParamsFrom(c));
  });
}
