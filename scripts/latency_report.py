#!/usr/bin/python3
"""Markdown report of the latency-tolerance study (scenarios/sweeps/latency/README.md): success
and settle time against one factor (camera latency, frame drops, loop rate), per controller and
per estimator.

    scripts/latency_report.py OUT_MD BATCH_DIR... [--factor KEY] [--threshold P] [--dpi N]

Reads each BATCH_DIR's summary.csv and batch.json with scripts/mc_report.py's read_batch (the
outcome and success rules are mc_report's: a failed run counts as a failure, a run whose success
is unknown is left out of the rates and counted). Columns:

- controller: `controller.type`, estimator: `estimator` (the sweep's cases: factor); a batch
  without one of them has a single controller or estimator "all";
- factor: --factor KEY, else the swept key (batch.json's varying_keys) other than
  controller.type and estimator with the fewest distinct values (at least 2) — the grid key, as
  random keys take one value per sample; a tie is an error (give --factor). Its values are
  ordered from the mildest to the harshest: ascending, except for a key ending in `rate_hz`
  (a lower loop rate is harsher), numbers numerically, other values in order of appearance.
  Batch folders with the same factor are pooled; each factor gets its own section.

Per factor value, controller and estimator: success k/n with the 95 % Wilson score interval
(mc_report / plot_batch.wilson), median and p90 (numpy's linear interpolation) of settle_time_s
over the successful runs, the count of each outcome, and the median observer velocity error
`observer_error_rms_mps` — from summary.csv when it has the column, else from the runs'
runs/<id>/metrics.json when the run folders are there (the table is left out when no run has
it; it is ‖v̂ − v‖ of the velocity the controller uses, so 0 with observer.velocity_source true). Tolerable value of a controller and estimator: the harshest factor value v such that the
success rate is at least the threshold (default 0.9) at v and at every milder value ("none" when
the mildest value already fails); a harsher value that passes again is listed after it
("+ 5 also passes") — with 20 starts a rate of 90 % is 18 of 20.

Writes OUT_MD and, next to it, OUT_STEM_<factor>_success.png (success rate with its Wilson
interval against the factor: one panel per controller, one line per estimator) and
OUT_STEM_<factor>_settle.png (median settle time, p90 dashed). Deterministic output (Agg, fixed
DPI, no software tag, no dates). Exit codes: 0 done, 2 missing or invalid input.
Debian's /usr/bin/python3 with python3-matplotlib, python3-numpy.
"""

import argparse
import json
import math
import os
import re
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import mc_report as mc  # noqa: E402
import plot_batch as pb  # noqa: E402
from ibvs_data import InputError, to_float  # noqa: E402

CONTROLLER = "controller.type"
ESTIMATOR = "estimator"
RMS = "observer_error_rms_mps"
ALL = "all"


# ---- Reading ---------------------------------------------------------------------------------

def observer_rms(batch_dir, run_id):
    """observer_error_rms_mps of runs/<id>/metrics.json, NaN when absent or unreadable."""
    path = os.path.join(batch_dir, "runs", run_id, "metrics.json")
    try:
        with open(path) as f:
            v = json.load(f).get(RMS)
    except (OSError, ValueError, AttributeError):
        return math.nan
    return float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else math.nan


def read(batch_dir):
    """mc_report.read_batch plus each run's observer velocity error (NaN when unknown)."""
    b = mc.read_batch(batch_dir)
    header, rows = pb.read_csv(b["path"], (), same_width=True)
    if RMS in header:
        i = header.index(RMS)
        by_id = {r[0]: to_float(r[i]) for r in rows}
        for run in b["runs"]:
            run[RMS] = by_id[run["id"]]
    else:
        for run in b["runs"]:
            run[RMS] = observer_rms(batch_dir, run["id"])
    return b


def _number(text):
    v = pb.parse_value(text)
    if isinstance(v, (int, float)) and not isinstance(v, bool):
        return float(v)
    return None


def detect_factor(batch):
    """The swept key that is not the controller or the estimator, with the fewest values."""
    counts = {}
    for k in batch["keys"]:
        if k in (CONTROLLER, ESTIMATOR):
            continue
        n = len({r["values"][k] for r in batch["runs"]})
        if n >= 2:
            counts[k] = n
    if not counts:
        raise InputError(f"{batch['path']}: no swept key besides {CONTROLLER} and {ESTIMATOR} "
                         "takes two or more values: give --factor KEY")
    fewest = min(counts.values())
    keys = [k for k in counts if counts[k] == fewest]
    if len(keys) > 1:
        raise InputError(f"{batch['path']}: cannot tell the factor from {', '.join(keys)} "
                         f"({fewest} values each): give --factor KEY")
    return keys[0]


def ordered_values(runs, factor):
    """The factor's distinct value texts from the mildest to the harshest (module docstring)."""
    seen = []
    for r in runs:
        if r["values"][factor] not in seen:
            seen.append(r["values"][factor])
    if all(_number(t) is not None for t in seen):
        seen.sort(key=_number, reverse=factor.endswith("rate_hz"))
    return seen


def in_order(values):
    out = []
    for v in values:
        if v not in out:
            out.append(v)
    return out


# ---- Statistics ------------------------------------------------------------------------------

def cell(runs):
    known = [r for r in runs if r["success"] is not None]
    n, k = len(known), sum(1 for r in known if r["success"])
    lo, hi = pb.wilson(k, n)
    median, p90, _ = mc.quantiles([r["settle_time_s"] for r in known if r["success"]])
    rms, _, _ = mc.quantiles([r[RMS] for r in runs])
    return {"runs": len(runs), "n": n, "k": k, "rate": k / n if n else math.nan, "lo": lo,
            "hi": hi, "settle": median, "settle_p90": p90, "rms": rms,
            "unknown": len(runs) - n,
            "counts": {o: sum(1 for r in runs if r["outcome"] == o)
                       for o in mc.OUTCOMES + mc.EXTRA}}


def tolerable(cells, values, threshold):
    """(the harshest value passing at every milder one or None, [harsher values passing])."""
    best, broken, later = None, False, []
    for v in values:
        c = cells.get(v)
        ok = c is not None and c["n"] > 0 and c["rate"] >= threshold - 1e-12
        if ok and not broken:
            best = v
        elif ok:
            later.append(v)
        else:
            broken = True
    return best, later


def analyse(batches, factor_arg):
    """[{factor, dirs, values, controllers, estimators, cells{(c, e, v)}}], in input order."""
    sections = {}
    for b in batches:
        factor = factor_arg or detect_factor(b)
        if factor not in b["keys"]:
            raise InputError(f"{b['path']}: '{factor}' is not a swept key (swept: "
                             + ", ".join(b["keys"]) + ")")
        s = sections.setdefault(factor, {"factor": factor, "dirs": [], "runs": []})
        s["dirs"].append(b["dir"])
        s["runs"].extend(b["runs"])
    out = []
    for s in sections.values():
        runs = s["runs"]
        ctrl = [r["values"].get(CONTROLLER, ALL) for r in runs]
        est = [r["values"].get(ESTIMATOR, ALL) for r in runs]
        s["values"] = ordered_values(runs, s["factor"])
        s["controllers"], s["estimators"] = in_order(ctrl), in_order(est)
        groups = {}
        for r, c, e in zip(runs, ctrl, est):
            groups.setdefault((c, e, r["values"][s["factor"]]), []).append(r)
        s["cells"] = {key: cell(g) for key, g in groups.items()}
        s["has_rms"] = any(not math.isnan(r[RMS]) for r in runs)
        out.append(s)
    return out


# ---- Formatting ------------------------------------------------------------------------------

def percent(v):
    return "—" if math.isnan(v) else f"{100 * v:.1f}"


def seconds(v):
    return "—" if math.isnan(v) else f"{v:.2f} s"


def summary_cell(c):
    """'success% [lo–hi] · median settle s', e.g. '90.0 % [59.6–98.2] · 5.25 s'."""
    if c is None or c["n"] == 0:
        return "—"
    return (f"{percent(c['rate'])} % [{percent(c['lo'])}–{percent(c['hi'])}] · "
            f"{seconds(c['settle'])}")


def table(head, rows):
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return lines + [""]


def file_safe(text):
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", text)


def write_section(s, threshold, stem, dpi, rel):
    f, values, cells = s["factor"], s["values"], s["cells"]
    lines = [f"## Factor `{f}`", "",
             "Batch folders: " + ", ".join(f"`{d}`" for d in s["dirs"]) + f" ({len(s['runs'])} "
             "runs). Values from the mildest to the harshest: "
             + ", ".join(values) + ".", ""]
    for c in s["controllers"]:
        lines += [f"### {CONTROLLER} = {c}: success [95 % Wilson] · median settle time", ""]
        lines += table([f] + s["estimators"],
                       [[v] + [summary_cell(cells.get((c, e, v))) for e in s["estimators"]]
                        for v in values])
    pct = f"{100 * threshold:g} %"
    lines += [f"### Tolerable `{f}` (success ≥ {pct} at it and at every milder value)", ""]
    rows, sentences = [], []
    for c in s["controllers"]:
        row = [c]
        for e in s["estimators"]:
            best, later = tolerable({v: cells.get((c, e, v)) for v in values}, values, threshold)
            text = best if best is not None else "none"
            if later:
                text += " (+ " + ", ".join(later) + " also pass" + ("es" if len(later) == 1
                                                                     else "") + ")"
            row.append(text)
            sentences.append(f"- tolerable {f}: {CONTROLLER}={c}, {ESTIMATOR}={e}: {text}")
        rows.append(row)
    lines += table([CONTROLLER] + s["estimators"], rows) + sentences + [""]

    lines += ["### Settle time of the successful runs: median / p90 (s)", ""]
    head = [CONTROLLER, ESTIMATOR] + values
    rows = []
    for c in s["controllers"]:
        for e in s["estimators"]:
            rows.append([c, e] + [
                "—" if cells.get((c, e, v)) is None else
                f"{mc.fmt(cells[(c, e, v)]['settle'], '.2f')} / "
                f"{mc.fmt(cells[(c, e, v)]['settle_p90'], '.2f')}" for v in values])
    lines += table(head, rows)

    present = [o for o in mc.OUTCOMES + mc.EXTRA
               if any(x["counts"][o] for x in cells.values())]
    lines += ["### Outcomes (runs)", ""]
    rows = []
    for c in s["controllers"]:
        for e in s["estimators"]:
            for v in values:
                x = cells.get((c, e, v))
                if x is not None:
                    rows.append([c, e, v, f"{x['k']}/{x['n']}"]
                                + [str(x["counts"][o]) for o in present])
    lines += table([CONTROLLER, ESTIMATOR, f, "success"] + present, rows)
    unknown = sum(x["unknown"] for x in cells.values())
    if unknown:
        lines += [f"{unknown} run(s) with an unknown success are left out of the rates.", ""]

    if s["has_rms"]:
        lines += ["### Observer velocity error `observer_error_rms_mps`: median (m/s)", ""]
        lines += table(head, [[c, e] + ["—" if cells.get((c, e, v)) is None else
                                        mc.fmt(cells[(c, e, v)]["rms"], ".3f") for v in values]
                              for c in s["controllers"] for e in s["estimators"]])

    figs = figures(s, threshold, stem, dpi)
    lines += [f"![success rate vs {f}]({rel(figs[0])})", "",
              f"![settle time vs {f}]({rel(figs[1])})", ""]
    return lines


# ---- Figures ---------------------------------------------------------------------------------

def figures(s, threshold, stem, dpi):
    f, values, cells = s["factor"], s["values"], s["cells"]
    x = np.arange(len(values))
    colours = mc._colours(len(s["estimators"]))
    paths = []
    for kind in ("success", "settle"):
        fig, axes = plt.subplots(1, len(s["controllers"]), squeeze=False, sharey=True,
                                 figsize=(5.0 * len(s["controllers"]), 3.6))
        for ax, c in zip(axes[0], s["controllers"]):
            for i, e in enumerate(s["estimators"]):
                got = [cells.get((c, e, v)) for v in values]
                off = (i - (len(s["estimators"]) - 1) / 2) * 0.06
                if kind == "success":
                    y = np.array([100 * g["rate"] if g else math.nan for g in got])
                    lo = np.array([100 * g["lo"] if g else math.nan for g in got])
                    hi = np.array([100 * g["hi"] if g else math.nan for g in got])
                    ax.errorbar(x + off, y, yerr=[np.clip(y - lo, 0, None), np.clip(hi - y, 0, None)], color=colours[i], marker="o",
                                ms=4, capsize=3, lw=1.3, label=e)
                else:
                    med = [g["settle"] if g else math.nan for g in got]
                    p90 = [g["settle_p90"] if g else math.nan for g in got]
                    ax.plot(x + off, med, color=colours[i], marker="o", ms=4, lw=1.3,
                            label=f"{e} median")
                    ax.plot(x + off, p90, color=colours[i], ls="--", lw=1.0,
                            label=f"{e} p90")
            if kind == "success":
                ax.axhline(100 * threshold, color="0.5", lw=0.8, ls=":")
                ax.set_ylim(-3, 103)
                ax.set_ylabel("success (%)")
            else:
                ax.set_ylabel("settle time (s)")
            ax.set_xticks(x)
            ax.set_xticklabels(values)
            ax.set_xlabel(f)
            ax.set_title(f"{CONTROLLER} = {c}")
            ax.grid(alpha=0.3)
        axes[0][0].legend(fontsize=7)
        path = f"{stem}_{file_safe(f)}_{kind}.png"
        mc._save(fig, path, dpi)
        paths.append(path)
    return paths


# ---- Main ------------------------------------------------------------------------------------

def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("out_md")
    p.add_argument("batch_dirs", nargs="+")
    p.add_argument("--factor", help="the factor column (default: detected per folder)")
    p.add_argument("--threshold", type=float, default=0.9,
                   help="success rate of a tolerable value (default 0.9)")
    p.add_argument("--dpi", type=int, default=110)
    args = p.parse_args(argv)
    try:
        if not 0 < args.threshold <= 1:
            raise InputError(f"--threshold {args.threshold}: expected 0 < P <= 1")
        sections = analyse([read(d) for d in args.batch_dirs], args.factor)
        out_dir = os.path.dirname(os.path.abspath(args.out_md))
        os.makedirs(out_dir, exist_ok=True)
        stem = os.path.splitext(os.path.abspath(args.out_md))[0]

        def rel(path):
            return os.path.relpath(path, out_dir)
        lines = ["# Latency-tolerance report", "",
                 "Generated by `scripts/latency_report.py` (definitions in its docstring). Cells: "
                 "success rate [95 % Wilson interval] · median settle time of the successful "
                 "runs; rates over the runs with a known success (a failed run is a failure).", ""]
        for s in sections:
            lines += write_section(s, args.threshold, stem, args.dpi, rel)
        with open(args.out_md, "w") as f:
            f.write("\n".join(lines).rstrip("\n") + "\n")
    except InputError as e:
        print(f"latency_report.py: {e}", file=sys.stderr)
        return 2
    print(f"latency_report.py: wrote {args.out_md}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
