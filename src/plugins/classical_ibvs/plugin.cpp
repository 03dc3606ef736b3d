// The classical IBVS baseline as a plug-in: `controller.type: classical_ibvs`, its gains in
// `controller.params` (README "Your own controller"; scenarios/README.md lists the keys).
#include "plugin/plugin.hpp"

#include "classical_ibvs.hpp"

IBVS_PLUGIN_REGISTER(registrar) {
  registrar.AddController("classical_ibvs", [](const ibvs::plugin::ControllerContext& c) {
    using ibvs::classical_ibvs::Params;
    const ibvs::plugin::ParamBlock& b = c.params;
    const Params d;
    Params p;
    p.gain_per_s = b.Number("gain_per_s", d.gain_per_s, 1e-9);
    p.height_gain_per_s = b.Number("height_gain_per_s", d.height_gain_per_s, 1e-9);
    p.yaw_gain_per_s = b.Number("yaw_gain_per_s", d.yaw_gain_per_s, 0.0);
    p.velocity_gain_per_s = b.Number("velocity_gain_per_s", d.velocity_gain_per_s, 1e-9);
    p.speed_max_mps = b.Number("speed_max_mps", d.speed_max_mps, 1e-9);
    p.tilt_max_rad = b.Number("tilt_max_rad", d.tilt_max_rad, 1e-9, 1.5);
    p.yaw_rate_max_radps = b.Number("yaw_rate_max_radps", d.yaw_rate_max_radps, 1e-9);
    const std::vector<double> r =
        b.Numbers("reference", {d.reference[0], d.reference[1], d.reference[2], d.reference[3]}, 4);
    p.reference = Eigen::Vector4d(r[0], r[1], r[2], r[3]);
    p.z_star_m = c.z_star_m;
    p.gravity_mps2 = c.gravity_mps2;
    p.mass_kg = c.mass_kg;
    p.thrust_min_N = c.thrust_min_N;
    p.thrust_max_N = c.thrust_max_N;
    p.lost_hold_s = c.lost_hold_s;
    return std::make_unique<ibvs::classical_ibvs::ClassicalIbvs>(p);
  });
}
