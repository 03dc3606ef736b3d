#!/usr/bin/env python3
"""Touchdown statistics of deck-landing batches (issue 17): for each run of `ibvs batch` folders,
the first contact's speed relative to the deck (metrics.json impact_events, normal_speed_mps)
and its lateral error from the board centre at that instant (lateral_error_m; for outputs older
than it, the contact position against the board's target_n/target_e in log.csv at the last row
at or before it), and how many runs touch down within the limits (default 0.10 m and 0.5 m/s,
the issue's goal; the scenarios/moving landings set the same safety.touchdown_* limits, so
their outcome `landed` counts the same runs).

    scripts/deck_landing_report.py OUT_BATCH [OUT_BATCH ...] [--max-error-m 0.1] [--max-speed-mps 0.5]
"""
import argparse
import bisect
import csv
import json
import os
import sys


def quantile(values, f):
    return values[min(len(values) - 1, int(f * len(values)))] if values else float("nan")


def run_stats(run_dir):
    """The outcome, and the first contact of the landing (a touchdown, or a crash when it broke a
    safety.touchdown_* limit): its lateral error (m) and relative vertical speed (m/s)."""
    with open(os.path.join(run_dir, "metrics.json")) as f:
        m = json.load(f)
    td = [e for e in m.get("impact_events") or [] if e["kind"] in ("touchdown", "crash")]
    if not td:
        return m["outcome"], None, None
    if "lateral_error_m" in td[0]:
        return m["outcome"], td[0]["lateral_error_m"], td[0]["normal_speed_mps"]
    # older outputs: the board centre from log.csv at the last row at or before the contact
    t, p = td[0]["t_s"], td[0]["position_ned_m"]
    with open(os.path.join(run_dir, "log.csv")) as f:
        rows = list(csv.DictReader(f))
    if "target_n" not in rows[0]:
        sys.exit(f"{run_dir}: log.csv has no target columns (not a moving target)")
    times = [float(r["t"]) for r in rows]
    i = max(0, bisect.bisect_right(times, t) - 1)
    err = ((p[0] - float(rows[i]["target_n"])) ** 2 + (p[1] - float(rows[i]["target_e"])) ** 2) ** 0.5
    return m["outcome"], err, td[0]["normal_speed_mps"]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("batches", nargs="+")
    ap.add_argument("--max-error-m", type=float, default=0.10)
    ap.add_argument("--max-speed-mps", type=float, default=0.5)
    a = ap.parse_args()
    for b in a.batches:
        with open(os.path.join(b, "summary.csv")) as f:
            ids = [r["id"] for r in csv.DictReader(f)]
        res = [run_stats(os.path.join(b, "runs", i)) for i in ids]
        ok = sum(1 for o, e, v in res if e is not None and e <= a.max_error_m and v <= a.max_speed_mps)
        errs = sorted(e for _, e, _ in res if e is not None)
        speeds = sorted(v for _, _, v in res if v is not None)
        outcomes = {}
        for o, _, _ in res:
            outcomes[o] = outcomes.get(o, 0) + 1
        print(f"{b}: {ok}/{len(res)} touch down within {a.max_error_m * 100:g} cm and "
              f"{a.max_speed_mps:g} m/s; lateral error median / p90 / max "
              f"{quantile(errs, .5) * 100:.1f} / {quantile(errs, .9) * 100:.1f} / "
              f"{(errs[-1] if errs else float('nan')) * 100:.1f} cm; relative vertical speed "
              f"median / p90 / max {quantile(speeds, .5):.2f} / {quantile(speeds, .9):.2f} / "
              f"{(speeds[-1] if speeds else float('nan')):.2f} m/s; outcomes {outcomes}")


if __name__ == "__main__":
    main()
