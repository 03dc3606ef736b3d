// The classical IBVS law as an out-of-tree plug-in library (what a user builds): the same law
// as the in-tree plug-in, registered as external_classical_ibvs, with its default gains.
#include "plugin/plugin.hpp"
#include "plugins/classical_ibvs/classical_ibvs.hpp"

IBVS_PLUGIN_REGISTER(registrar) {
  registrar.AddController("external_classical_ibvs", [](const ibvs::plugin::ControllerContext& c) {
    ibvs::classical_ibvs::Params p;
    p.gain_per_s = c.params.Number("gain_per_s", p.gain_per_s, 1e-9);
    p.z_star_m = c.z_star_m;
    p.gravity_mps2 = c.gravity_mps2;
    p.mass_kg = c.mass_kg;
    p.thrust_min_N = c.thrust_min_N;
    p.thrust_max_N = c.thrust_max_N;
    p.lost_hold_s = c.lost_hold_s;
    return std::make_unique<ibvs::classical_ibvs::ClassicalIbvs>(p);
  });
}
