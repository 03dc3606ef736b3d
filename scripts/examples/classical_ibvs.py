#!/usr/bin/env python3
"""The classical moment-based IBVS law in Python: the same law as the C++ plug-in
src/plugins/classical_ibvs (see its header for the derivation from (2.28) and (3.2)), registered
as `py_classical_ibvs` and flown from the thesis start.

    PYTHONPATH=build/python scripts/examples/classical_ibvs.py [OUT_DIR]

A factory gets the scenario's `controller.params` block (typed reads with ranges, like the C++
ParamBlock: a key it does not read is an error) and a context dict (mass_kg, gravity_mps2,
z_star_m, outer_period_s, thrust_min_N, thrust_max_N, lost_hold_s). compute() gets the
controller input (features s1..s4 and their validity, velocity estimate in V, IMU, points,
height) and returns [psi_rate_radps, f1_mps2, f2_mps2, f3_mps2].
"""
import math
import os
import sys

import ibvs


class ClassicalIbvs:
    def __init__(self, params, context):
        self.lam = params.number("gain_per_s", 0.6, 1e-9)
        self.lam_z = params.number("height_gain_per_s", 0.6, 1e-9)
        self.lam_psi = params.number("yaw_gain_per_s", 0.6, 0.0)
        self.k_v = params.number("velocity_gain_per_s", 3.0, 1e-9)
        self.speed_max = params.number("speed_max_mps", 1.0, 1e-9)
        self.tilt_max = params.number("tilt_max_rad", 0.1, 1e-9, 1.5)
        self.yaw_rate_max = params.number("yaw_rate_max_radps", 0.4, 1e-9)
        self.ref = params.numbers("reference", [0.0, 0.0, 1.0, 0.0], 4)
        self.z_star = context["z_star_m"]
        self.g = context["gravity_mps2"]
        self.f3_min = self.g - context["thrust_max_N"] / context["mass_kg"]
        self.f3_max = self.g - context["thrust_min_N"] / context["mass_kg"]
        self.hold_s = context["lost_hold_s"]
        self.last = [0.0, 0.0, 0.0, 0.0]
        self.last_valid_t = -1e300

    def compute(self, inp):
        s, v = inp["features"], inp["velocity_estimate_V"]
        if not (inp["features_valid"] and all(map(math.isfinite, s)) and all(map(math.isfinite, v))):
            if inp["t_s"] - self.last_valid_t > self.hold_s:  # hold, then hover
                self.last = [0.0, 0.0, 0.0, 0.0]
            return self.last
        self.last_valid_t = inp["t_s"]
        e4 = math.remainder(s[3] - self.ref[3], 2.0 * math.pi)
        w = min(max(self.lam_psi * e4, -self.yaw_rate_max), self.yaw_rate_max)
        vd = [self.z_star * (self.lam * (s[0] - self.ref[0]) + s[1] * w),
              self.z_star * (self.lam * (s[1] - self.ref[1]) - s[0] * w),
              self.z_star * (self.lam_z * (s[2] - self.ref[2]))]
        vd[0], vd[1] = limited(vd[0], vd[1], self.speed_max)
        vd[2] = min(max(vd[2], -self.speed_max), self.speed_max)
        f = [self.k_v * (vd[0] - v[0]) - w * v[1],
             self.k_v * (vd[1] - v[1]) + w * v[0],
             self.k_v * (vd[2] - v[2])]
        f[2] = min(max(f[2], self.f3_min), self.f3_max)
        f[0], f[1] = limited(f[0], f[1], (self.g - f[2]) * math.tan(self.tilt_max))
        self.last = [w, f[0], f[1], f[2]]
        return self.last


def limited(x, y, bound):
    n = math.sqrt(x * x + y * y)  # as Eigen's norm (math.hypot rounds differently)
    return (x * (bound / n), y * (bound / n)) if n > bound else (x, y)


def register(name="py_classical_ibvs"):
    """Registers the law once per process (a second registration of a name is an error)."""
    if name not in ibvs.controllers():
        ibvs.register_controller(name, ClassicalIbvs)
    return name


if __name__ == "__main__":
    out = sys.argv[1] if len(sys.argv) > 1 else "out/py_classical_ibvs"
    root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
    m = ibvs.run(os.path.join(root, "scenarios", "thesis", "nmpc.yaml"), out,
                 ["controller.type=" + register(), "camera.width=700", "camera.height=700",
                  "camera.pixel_size_m=5.6e-6"])
    print(f"{out}: {m['outcome']}, convergence {m['convergence_time_s']} s, "
          f"{m['frames_target_lost']} frames lost")
