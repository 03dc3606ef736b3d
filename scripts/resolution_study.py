#!/usr/bin/python3
"""Does a scenario keep its outcome when the camera's resolution changes and its field of view
does not? Runs scenarios at scaled resolutions and tabulates the outcomes.

    scripts/resolution_study.py [--ibvs build/ibvs] [--scales 1,0.5,0.25,2] [--reference 1]
                                [--jobs 2] [--out DIR] [--report FILE.md] [--resume]
                                [SCENARIO.yaml ...]

Without scenario files: every scenario under scenarios/ except the sweep files. For each scale
k the camera becomes round(k W) x round(k H) pixels of size pixel_size / k (pixel_height and the
principal-point offset scaled alike), so the field of view, the intrinsics in metres and every
normalised image length stay as they are; scale 1 is the scenario's own camera, the reference
whose outcome the others must keep unless --reference names another scale (a cheaper one whose
outcome a golden file checks: the tests run the 2800-px scenarios against 700 px). The run's
outcome and success come from its metrics.json; "not seen" marks a run whose first ten outer
steps do not measure the target (the extractor's size limits: too few pixels per disc), which says
nothing about the controller. Prints a Markdown table (and writes it to --report); exits 1 when
a seen run's outcome differs from the reference's, 2 on bad arguments or a failed run.
"""

import argparse
import concurrent.futures
import json
import math
import os
import subprocess
import sys

import yaml

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def camera_of(ibvs, scenario):
    """The resolved camera section of a scenario."""
    text = subprocess.run([ibvs, "resolve", scenario], check=True, capture_output=True,
                          text=True).stdout
    return yaml.safe_load(text)["camera"]


def scaled_overrides(cam, k):
    """--set arguments for the camera at scale k (the same field of view)."""
    sets = {
        "camera.width": round(cam["width"] * k),
        "camera.height": round(cam["height"] * k),
        "camera.pixel_size_m": cam["pixel_size_m"] / k,
    }
    if cam.get("pixel_height_m", 0):
        sets["camera.pixel_height_m"] = cam["pixel_height_m"] / k
    for key in ("principal_offset_col_px", "principal_offset_row_px"):
        if cam.get(key, 0):
            sets["camera." + key] = cam[key] * k
    return [a for key, v in sets.items() for a in ("--set", f"{key}={v!r}")]


def target_seen_at_start(log_csv, rows=10):
    """True when one of the first `rows` outer steps of log.csv has measured features (a few,
    not only the first: camera latency leaves the first steps without a measurement)."""
    with open(log_csv) as f:
        header = f.readline().strip().split(",")
        col = header.index("s1")
        for _ in range(rows):
            row = f.readline().strip().split(",")
            try:
                if math.isfinite(float(row[col])):
                    return True
            except (ValueError, IndexError):
                pass
    return False


def run_one(ibvs, scenario, k, cam, out, resume):
    """(outcome, success, seen, width) of one run; ('error', ...) when ibvs failed. With
    `resume`, a folder that already holds a metrics.json is read, not run again."""
    width = round(cam["width"] * k)
    if not (resume and os.path.isfile(os.path.join(out, "metrics.json"))):
        os.makedirs(out, exist_ok=True)
        cmd = [ibvs, "run", scenario, "--out", out] + ([] if k == 1 else scaled_overrides(cam, k))
        r = subprocess.run(cmd, capture_output=True, text=True)
        if r.returncode != 0:
            return ("error: " + (r.stderr.strip().splitlines() or ["?"])[-1], False, True, width)
    with open(os.path.join(out, "metrics.json")) as f:
        m = json.load(f)
    return (m["outcome"], m["success"], target_seen_at_start(os.path.join(out, "log.csv")), width)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("scenarios", nargs="*")
    ap.add_argument("--ibvs", default=os.path.join(ROOT, "build", "ibvs"))
    ap.add_argument("--scales", default="1,0.5,0.25,2")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--out", default="/tmp/resolution_study")
    ap.add_argument("--report", default="")
    ap.add_argument("--reference", type=float, default=1.0)
    ap.add_argument("--resume", action="store_true",
                    help="reuse run folders under --out that hold a metrics.json (same binary)")
    a = ap.parse_args()
    try:
        scales = [float(x) for x in a.scales.split(",")]
    except ValueError:
        ap.error(f"--scales: expected comma-separated numbers, got '{a.scales}'")
    if any(not k > 0 for k in scales + [a.reference]):
        ap.error("--scales and --reference: expected numbers > 0")
    if a.reference not in scales:
        scales.insert(0, a.reference)
    files = a.scenarios
    if not files:
        base = os.path.join(ROOT, "scenarios")
        for d, subdirs, names in os.walk(base):
            subdirs[:] = sorted(s for s in subdirs if s != "sweeps")
            files += [os.path.join(d, n) for n in sorted(names) if n.endswith(".yaml")]
    cams = {f: camera_of(a.ibvs, f) for f in files}
    jobs = {}
    with concurrent.futures.ThreadPoolExecutor(a.jobs) as pool:
        for f in files:
            name = os.path.relpath(f, ROOT).replace(os.sep, "_")[:-5]
            for k in scales:
                out = os.path.join(a.out, f"{name}_x{k:g}")
                jobs[(f, k)] = pool.submit(run_one, a.ibvs, f, k, cams[f], out, a.resume)
    lines = ["| scenario | " + " | ".join(f"x{k:g}" for k in scales) + " |",
             "|---|" + "---|" * len(scales)]
    differ = failed = 0
    for f in files:
        own = jobs[(f, a.reference)].result()
        cells = []
        for k in scales:
            outcome, _, seen, width = jobs[(f, k)].result()
            failed += outcome.startswith("error")
            if not seen:
                cells.append(f"not seen ({width} px)")
                continue
            same = outcome == own[0]
            differ += 0 if same else 1
            cells.append(f"{outcome} ({width} px)" if same else f"**{outcome}** ({width} px)")
        lines.append(f"| {os.path.relpath(f, ROOT)} | " + " | ".join(cells) + " |")
    table = "\n".join(lines) + "\n"
    print(table)
    print(f"{differ} runs whose outcome differs from the reference x{a.reference:g}, "
          f"{failed} failed runs")
    if a.report:
        with open(a.report, "w") as out:
            out.write(table)
    return 2 if failed else 1 if differ else 0


if __name__ == "__main__":
    sys.exit(main())
