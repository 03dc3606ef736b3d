#!/usr/bin/env python3
"""What stepping from Python costs (issue 18's goal: <= 5 % of the 700 x 700 loop's wall time).
One mode per call, for farm-bench to time whole processes in pairs:

    PYTHONPATH=build/python scripts/examples/python_overhead.py step   # Env.step(None) to the end
    PYTHONPATH=build/python scripts/examples/python_overhead.py run    # ibvs.run, the same run
    PYTHONPATH=build/python scripts/examples/python_overhead.py py_law # ibvs.run, the Python law
    PYTHONPATH=build/python scripts/examples/python_overhead.py cpp_law  # ibvs.run, the C++ law

`step` builds every observation (the image view, points, features, IMU, truth) and the info of
each step; `run` is the loop alone. numpy is imported in every mode (the first observation
needs it; a Python user has it loaded anyway), so its import time is not counted as overhead. The thesis NMPC scenario at 700 x 700 px, 20 s simulated.
"""
import os
import sys
import tempfile

import ibvs
import numpy  # noqa: F401  loaded in every mode (the observations need it), not timed as overhead

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
SETS = ["camera.width=700", "camera.height=700", "camera.pixel_size_m=5.6e-6"]


def main(mode):
    scenario = os.path.join(ROOT, "scenarios", "thesis", "nmpc.yaml")
    out = tempfile.mkdtemp(prefix="ibvs_overhead_")
    if mode == "step":
        env = ibvs.Env(scenario, SETS, out_dir=os.path.join(out, "run"), external=False)
        env.reset()
        terminated = False
        while not terminated:
            _, _, terminated, _, _ = env.step(None)
    elif mode == "run":
        ibvs.run(scenario, os.path.join(out, "run"), SETS)
    elif mode in ("py_law", "cpp_law"):
        import classical_ibvs
        law = classical_ibvs.register() if mode == "py_law" else "classical_ibvs"
        ibvs.run(scenario, os.path.join(out, "run"), SETS + ["controller.type=" + law])
    else:
        sys.exit(f"unknown mode {mode!r}: step, run, py_law or cpp_law")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "step")
