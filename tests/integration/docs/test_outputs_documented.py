#!/usr/bin/python3
"""Every log.csv column and every metrics.json key a run writes is documented in src/README.md.

    test_outputs_documented.py IBVS_BINARY SOURCE_DIR WORK_DIR

Runs four short low-resolution runs that between them write every optional column and key: the
thesis NMPC (the default set), the thesis EMPC (empc_regions), a moving board (the target_*
columns, tracking_error_*) and a vehicle thrown at the ground (impact_events with their keys,
stop_reason). Each column of each log.csv header, and each metrics.json key — nested keys as
dotted paths (controller_solve_ms.median), the keys of objects inside lists with [] after the
list's name (impact_events[].kind) — must appear in backticks in a table row (a line starting
with '|') of src/README.md. Prints the missing names and exits 1. Fails too when the runs did
not write the keys the check relies on (so that it cannot pass vacuously).
"""
import csv
import json
import os
import subprocess
import sys

IBVS, SRC, WORK = sys.argv[1], sys.argv[2], sys.argv[3]
LOWRES = ["--set", "camera.width=240", "--set", "camera.height=240",
          "--set", "camera.pixel_size_m=1.63333e-5"]
RUNS = {
    "nmpc": ["scenarios/thesis/nmpc.yaml", "--set", "duration_s=0.3"],
    "empc": ["scenarios/thesis/empc.yaml", "--set", "duration_s=0.3"],
    "moving": ["scenarios/moving/nmpc_line.yaml", "--set", "duration_s=0.3"],
    "crash": ["scenarios/thesis/nmpc.yaml", "--set", "duration_s=1",
              "--set", "initial.velocity_ned=[0,0,8]"],
}


def key_paths(value, prefix=""):
    """Dotted paths of the keys of a JSON value; objects in lists as name[].key."""
    if isinstance(value, dict):
        for k, v in value.items():
            path = f"{prefix}.{k}" if prefix else k
            yield path
            yield from key_paths(v, path)
    elif isinstance(value, list):
        for v in value:
            if isinstance(v, dict):
                yield from key_paths(v, prefix + "[]")


def main():
    columns, keys = set(), set()
    for name, args in RUNS.items():
        out = os.path.join(WORK, name)
        cmd = [IBVS, "run", os.path.join(SRC, args[0]), *args[1:], *LOWRES, "--out", out]
        r = subprocess.run(cmd, capture_output=True, text=True)
        if r.returncode != 0:
            print(f"FAIL: {' '.join(cmd)} exited {r.returncode}:\n{r.stderr}")
            return 1
        with open(os.path.join(out, "log.csv"), newline="") as f:
            columns.update(next(csv.reader(f)))
        with open(os.path.join(out, "metrics.json")) as f:
            keys.update(key_paths(json.load(f)))

    # The runs must have written what the check is about.
    for k in ("t", "tp4_row", "target_pitch", "meas_age"):
        if k not in columns:
            print(f"FAIL: no run wrote the log.csv column '{k}'")
            return 1
    for k in ("outcome", "controller_solve_ms.p99", "wall_time_breakdown_s.render",
              "impact_events[].kind", "empc_regions", "tracking_error_rms_m", "landed"):
        if k not in keys:
            print(f"FAIL: no run wrote the metrics.json key '{k}'")
            return 1

    with open(os.path.join(SRC, "src", "README.md"), encoding="utf-8") as f:
        table = "\n".join(line for line in f if line.startswith("|"))
    missing = [("log.csv column", c) for c in sorted(columns) if f"`{c}`" not in table]
    missing += [("metrics.json key", k) for k in sorted(keys) if f"`{k}`" not in table]
    for what, name in missing:
        print(f"FAIL: {what} `{name}` is not documented in a table row of src/README.md")
    print(f"checked {len(columns)} log.csv columns and {len(keys)} metrics.json keys")
    return 1 if missing else 0


if __name__ == "__main__":
    sys.exit(main())
