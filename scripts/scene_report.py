#!/usr/bin/env python3
"""The scene-realism table (issue 19) of `ibvs batch` folders of scenarios/sweeps/scene/*.yaml:
per run (a `scene` level), the outcome, frames with the target lost, wrong point sets reported
as found, the feature error against the ideal features (RMS / max of |s - s_ideal|inf), the
settle time and the render time per frame (metrics.json wall_time_breakdown_s.render over the
camera frames), as markdown rows.

    scripts/scene_report.py OUT_BATCH [OUT_BATCH ...]
"""
import csv
import json
import os
import sys


def fmt(x, digits):
    return "—" if x is None else f"{x:.{digits}f}"


def main(batches):
    print("| controller | scene | outcome | frames lost | wrong point sets | feature error RMS / max "
          "| settle (s) | render (ms / frame) |")
    print("|---|---|---|---|---|---|---|---|")
    for b in batches:
        with open(os.path.join(b, "summary.csv")) as f:
            rows = list(csv.DictReader(f))
        with open(os.path.join(b, "batch.json")) as f:
            name = os.path.splitext(os.path.basename(json.load(f)["base"]))[0]  # nmpc, empc
        for r in rows:
            with open(os.path.join(b, "runs", r["id"], "metrics.json")) as f:
                m = json.load(f)
            render = m["wall_time_breakdown_s"]["render"]
            n = m["outer_steps"]  # one camera frame per outer step
            print(f"| {name} | {r['scene']} | {m['outcome']} | {m['frames_target_lost']} | "
                  f"{m['frames_wrong_points']} | {fmt(m['feature_error_vs_ideal_rms'], 4)} / "
                  f"{fmt(m['feature_error_vs_ideal_max'], 4)} | {fmt(m['settle_time_s'], 2)} | "
                  f"{1000 * render / n:.1f} |")


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main(sys.argv[1:])
