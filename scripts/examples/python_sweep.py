#!/usr/bin/env python3
"""A small sweep from Python with a Python controller: the classical IBVS law of
classical_ibvs.py from 9 start offsets around the thesis start (ideal features, so it takes
seconds), run in this process by ibvs.run_sweep, then settle time against the start offset.

    PYTHONPATH=build/python:scripts/examples scripts/examples/python_sweep.py [OUT_DIR]

Writes OUT_DIR/sweep.yaml, OUT_DIR/runs/<id>/ and OUT_DIR/summary.csv (as `ibvs batch`), and
OUT_DIR/settle_vs_offset.png.
"""
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import classical_ibvs  # noqa: E402
import ibvs  # noqa: E402

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))


def main(out):
    os.makedirs(out, exist_ok=True)
    law = classical_ibvs.register()
    sweep = os.path.join(out, "sweep.yaml")
    starts = [[n, e, -3] for n in (-1.2, -0.6, 0.0) for e in (-0.8, -0.2, 0.4)]
    with open(sweep, "w") as f:
        f.write(f"name: python_sweep\nbase: {os.path.join(ROOT, 'scenarios', 'thesis', 'nmpc.yaml')}\n"
                f"set: {{controller.type: {law}, perception.mode: ideal, duration_s: 15}}\n"
                f"grid:\n  initial.position_ned: {starts}\n")
    with open(ibvs.run_sweep(sweep, out)) as f:
        rows = list(csv.DictReader(f))
    offsets, settle = [], []
    for r in rows:
        n, e, _ = [float(x) for x in r["initial.position_ned"].strip("[]").split(",")]
        offsets.append(math.hypot(n, e))
        settle.append(float(r["settle_time_s"]) if r["settle_time_s"] else float("nan"))
        print(f"{r['id']}: start ({n:+.1f}, {e:+.1f}) m, {r['outcome']}, settle {r['settle_time_s']} s")
    plt.figure(figsize=(5, 3.5))
    plt.plot(offsets, settle, "o")
    plt.xlabel("horizontal start offset from the target (m)")
    plt.ylabel("settle time (s)")
    plt.title(f"{law}, 3 m above the target, ideal features")
    plt.tight_layout()
    plt.savefig(os.path.join(out, "settle_vs_offset.png"), dpi=100)
    print(f"{out}/summary.csv, {out}/settle_vs_offset.png")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "out/python_sweep")
