#!/usr/bin/python3
"""Markdown report of Monte Carlo batches (scenarios/sweeps/robustness_*.yaml).

    scripts/mc_report.py OUT_MD BATCH_DIR... [--dpi N]

Reads each BATCH_DIR's summary.csv and batch.json (as scripts/plot_batch.py does) and writes
OUT_MD plus its figures next to it (OUT_STEM_*.png). A "controller" is one batch folder, or
— when the folder sweeps categorical keys such as controller.type — one value combination of
those keys inside it; its label is the folder name (plus `key=value`).

Per controller: runs (rows of summary.csv), runs that failed (no metrics.json) or stopped on a
numerical error, converged runs and the convergence rate k/n with its 95 % Wilson score interval
(failed runs count as not converged), FOV violations (runs with frames_target_lost > 0 and runs
with min_fov_margin_px < 0), convergence time of the converged runs (median, p90, max) and the
final position error of the runs with metrics (median, p90, max); percentiles are numpy's
linear interpolation. When controllers share the same samples (the same values of the
non-categorical swept keys, e.g. initial pose and seed), a paired table counts the samples
converged by all, by none and by each alone.

Output is deterministic for the same input (no dates, no wall-clock numbers; PNGs with the Agg
backend, fixed DPI, no software tag). Exit codes: 0 done, 2 missing or invalid input.
"""

import argparse
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import plot_batch as pb  # noqa: E402
from ibvs_data import InputError  # noqa: E402

MAX_LISTED = 30


def groups_of(batch, name):
    """[(label, runs, sample keys)] of one batch: split by its categorical swept keys."""
    categorical, _ = pb.classify_keys(batch)
    others = [k for k in batch["keys"] if k not in categorical]
    out = {}
    order = []
    for r in batch["runs"]:
        label = name + "".join(f" {k}={r['values'][k]}" for k in categorical)
        if label not in out:
            out[label] = []
            order.append(label)
        out[label].append(r)
    result = []
    for label in order:
        runs = out[label]
        samples = [tuple(r["values"][k] for k in others) for r in runs]
        result.append({"label": label, "runs": runs, "samples": samples, "batch": batch,
                       "sample_keys": others})
    return result


def stats(values):
    if values.size == 0:
        return (math.nan, math.nan, math.nan)
    return (float(np.median(values)), float(np.percentile(values, 90)), float(values.max()))


def summarise(group):
    runs = group["runs"]
    n = len(runs)
    k = sum(1 for r in runs if r["converged"])
    lo, hi = pb.wilson(k, n)
    with_metrics = [r for r in runs if r["status"] != "failed"]
    return {
        "label": group["label"], "n": n, "k": k, "rate": k / n if n else math.nan,
        "lo": lo, "hi": hi,
        "failed": [r["id"] for r in runs if r["status"] == "failed"],
        "numerical": [r["id"] for r in runs if r["status"] == "numerical_error"],
        "lost": sum(1 for r in runs if r["frames_target_lost"] > 0),
        "negative": sum(1 for r in runs if r["min_fov_margin_px"] < 0),
        "lost_frames": pb.metric(with_metrics, "frames_target_lost"),
        "t": stats(pb.metric(runs, "convergence_time_s", True)),
        "e": stats(pb.metric(with_metrics, "final_position_error_m")),
        "margin": pb.metric(with_metrics, "min_fov_margin_px"),
        "not_converged": [r["id"] for r in runs if not r["converged"]],
        "solver_failures": int(np.nansum([r["solver_failures"] for r in with_metrics])),
    }


def fmt(v, spec):
    return "—" if v is None or (isinstance(v, float) and math.isnan(v)) else format(v, spec)


def pct(v):
    return fmt(100 * v, ".1f") if not math.isnan(v) else "—"


def listing(ids):
    if not ids:
        return "none"
    shown = " ".join(ids[:MAX_LISTED])
    return shown + (f" … (+{len(ids) - MAX_LISTED} more)" if len(ids) > MAX_LISTED else "")


def failure_reason(batch_dir, run_id):
    """The last non-empty line of a failed run's ibvs.log."""
    path = os.path.join(batch_dir, "runs", run_id, "ibvs.log")
    try:
        with open(path, errors="replace") as f:
            lines = [ln.strip() for ln in f if ln.strip()]
    except OSError:
        return "no ibvs.log"
    return lines[-1] if lines else "empty ibvs.log"


# ---- Figures ---------------------------------------------------------------------------------

def _save(fig, path, dpi):
    fig.savefig(path, dpi=dpi, metadata=pb.PNG_METADATA, bbox_inches="tight", pad_inches=0.1)
    plt.close(fig)


def _colours(n):
    palette = plt.get_cmap("tab10").colors
    return [palette[i % len(palette)] for i in range(n)]


def figures(summaries, groups, stem, dpi):
    plt.rcParams.update({"font.size": 8, "path.simplify": True})
    labels = [s["label"] for s in summaries]
    cols = _colours(len(labels))
    written = []

    fig, ax = plt.subplots(figsize=(5.5, 2.8))
    x = np.arange(len(labels))
    rates = np.array([s["rate"] for s in summaries])
    err = np.array([[s["rate"] - s["lo"] for s in summaries], [s["hi"] - s["rate"] for s in summaries]])
    ax.bar(x, rates, color=cols, alpha=0.85)
    ax.errorbar(x, rates, yerr=err, fmt="none", ecolor="k", capsize=4, lw=1)
    for xi, s in zip(x, summaries):
        ax.text(xi, 1.03, f"{s['k']}/{s['n']}", ha="center", fontsize=7)
    ax.set_xticks(x, labels, fontsize=7)
    ax.set_ylim(0, 1.15)
    ax.set_ylabel("converged fraction")
    ax.set_title("Convergence rate (95 % Wilson interval)")
    ax.grid(axis="y", alpha=0.3)
    written.append(stem + "_convergence_rate.png")
    _save(fig, written[-1], dpi)

    def ecdf(name, only_converged, title, xlabel, log, fname):
        fig, ax = plt.subplots(figsize=(5.5, 2.8))
        any_data = False
        for g, c in zip(groups, cols):
            runs = g["runs"] if not only_converged else [r for r in g["runs"] if r["converged"]]
            v = np.sort(pb.metric(runs, name))
            if log:
                v = v[v > 0]
            if v.size:
                any_data = True
                # Fraction of all runs of the controller, so the curve ends at the rate.
                y = np.arange(1, v.size + 1) / len(g["runs"])
                ax.step(np.concatenate([[v[0]], v]), np.concatenate([[0], y]), where="post",
                        color=c, label=g["label"])
        if log and any_data:
            ax.set_xscale("log")
        if name == "min_fov_margin_px":
            ax.axvline(0, color="k", ls="--", lw=0.8)
        if any_data:
            ax.legend(fontsize=7, loc="lower right")
        else:
            ax.text(0.5, 0.5, "no finite values", transform=ax.transAxes, ha="center")
        ax.set_ylim(0, 1.02)
        ax.set_xlabel(xlabel)
        ax.set_ylabel("fraction of runs")
        ax.set_title(title)
        ax.grid(alpha=0.3)
        written.append(f"{stem}_{fname}.png")
        _save(fig, written[-1], dpi)

    ecdf("convergence_time_s", True, "Convergence time (cumulative; ends at the rate)",
         "convergence_time_s (s)", False, "convergence_time")
    ecdf("final_position_error_m", False, "Final position error (cumulative)",
         "final_position_error_m (m)", True, "final_position_error")
    ecdf("min_fov_margin_px", False, "Minimum FOV margin (cumulative; < 0: left the image)",
         "min_fov_margin_px (px)", False, "fov_margin")
    return written


# ---- Report ----------------------------------------------------------------------------------

def paired(groups):
    """Counts over the samples shared by every controller, or None if they share none."""
    if len(groups) < 2:
        return None
    keysets = [tuple(g["sample_keys"]) for g in groups]
    if len(set(keysets)) != 1 or not keysets[0]:
        return None
    maps = [{s: r["converged"] for s, r in zip(g["samples"], g["runs"])} for g in groups]
    common = sorted(set.intersection(*[set(m) for m in maps]))
    if not common:
        return None
    all_ = sum(1 for s in common if all(m[s] for m in maps))
    none = sum(1 for s in common if not any(m[s] for m in maps))
    alone = [sum(1 for s in common if m[s] and not any(o[s] for o in maps if o is not m))
             for m in maps]
    return {"common": len(common), "all": all_, "none": none, "alone": alone}


def write_report(out_md, batches, summaries, groups, figs):
    lines = ["# Monte Carlo robustness report", "",
             "Generated by `scripts/mc_report.py` from " +
             ", ".join(f"`{b['dir']}`" for b in batches) + ".", ""]
    for b in batches:
        base = b["base"] or "?"
        root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
        if base.startswith(root + os.sep):
            base = os.path.relpath(base, root)
        lines.append(f"- `{os.path.basename(os.path.normpath(b['dir']))}`: base `{base}`, "
                     f"{len(b['runs'])} runs, swept keys: " +
                     (", ".join(f"`{k}`" for k in b["keys"]) or "none"))
    lines += ["", "Convergence: metrics.json `converged` (|s − s_ref|∞ < 0.02 at the last step); "
              "rate k/n over all runs with a 95 % Wilson score interval (failed runs count as not "
              "converged). Lost: runs with frames_target_lost > 0; margin < 0: runs with "
              "min_fov_margin_px < 0. Convergence time over the converged runs, final position "
              "error over the runs with metrics; p90 by linear interpolation.", "",
              "## Comparison", "",
              "| controller | runs | converged | rate (95 % CI) | target lost | margin < 0 "
              "| t_conv median / p90 / max (s) | final pos. err median / p90 / max (m) "
              "| failed | numerical error |",
              "|---|---|---|---|---|---|---|---|---|---|"]
    for s in summaries:
        t, e = s["t"], s["e"]
        lines.append(
            f"| {s['label']} | {s['n']} | {s['k']} | {pct(s['rate'])} % "
            f"[{pct(s['lo'])}, {pct(s['hi'])}] | {s['lost']} | {s['negative']} | "
            f"{fmt(t[0], '.2f')} / {fmt(t[1], '.2f')} / {fmt(t[2], '.2f')} | "
            f"{fmt(e[0], '.3g')} / {fmt(e[1], '.3g')} / {fmt(e[2], '.3g')} | "
            f"{len(s['failed'])} | {len(s['numerical'])} |")
    p = paired(groups)
    if p:
        lines += ["", f"Paired outcomes over the {p['common']} samples every controller ran "
                  "(same values of " + ", ".join(f"`{k}`" for k in groups[0]["sample_keys"]) +
                  f"): converged with all: {p['all']}, with none: {p['none']}; only with " +
                  ", ".join(f"{g['label']}: {a}" for g, a in zip(groups, p["alone"])) + "."]
    lines += ["", "## Figures", ""]
    for f in figs:
        lines.append(f"![{os.path.basename(f)}]({os.path.basename(f)})")
    lines += ["", "## Per controller", ""]
    for s, g in zip(summaries, groups):
        lf = s["lost_frames"]
        lost_runs = lf[lf > 0]
        lines += [f"### {s['label']}", "",
                  f"- runs: {s['n']}; converged: {s['k']} = {pct(s['rate'])} % "
                  f"(95 % Wilson interval {pct(s['lo'])}–{pct(s['hi'])} %)",
                  f"- target lost: {s['lost']} runs"
                  + (f" (frames lost per such run: median {np.median(lost_runs):.0f}, max "
                     f"{lost_runs.max():.0f})" if lost_runs.size else "")
                  + f"; min FOV margin < 0: {s['negative']} runs; min FOV margin over the runs: "
                  + (f"median {np.median(s['margin']):.1f} px, min {s['margin'].min():.1f} px"
                     if s["margin"].size else "—"),
                  f"- convergence time (s): median {fmt(s['t'][0], '.2f')}, p90 "
                  f"{fmt(s['t'][1], '.2f')}, max {fmt(s['t'][2], '.2f')}",
                  f"- final position error (m): median {fmt(s['e'][0], '.3g')}, p90 "
                  f"{fmt(s['e'][1], '.3g')}, max {fmt(s['e'][2], '.3g')}",
                  f"- solver failures (sum over runs): {s['solver_failures']}",
                  f"- not converged: {listing(s['not_converged'])}"]
        if s["numerical"]:
            lines.append(f"- stopped on a numerical error: {listing(s['numerical'])}")
        for rid in s["failed"]:
            lines.append(f"- failed `{rid}`: {failure_reason(g['batch']['dir'], rid)}")
        lines.append("")
    with open(out_md + ".partial", "w") as f:
        f.write("\n".join(lines).rstrip() + "\n")
    os.replace(out_md + ".partial", out_md)


def main(argv=None):
    parser = argparse.ArgumentParser(description="Markdown report of Monte Carlo batches.")
    parser.add_argument("out_md", metavar="OUT_MD", help="report file (figures next to it)")
    parser.add_argument("batch_dirs", metavar="BATCH_DIR", nargs="+", help="`ibvs batch` folders")
    parser.add_argument("--dpi", type=int, default=80, help="PNG resolution (default 80)")
    args = parser.parse_args(argv)
    batches, groups = [], []
    try:
        for d in args.batch_dirs:
            b = pb.read_summary(d)
            batches.append(b)
            groups += groups_of(b, os.path.basename(os.path.normpath(d)))
    except InputError as e:
        print(f"mc_report.py: error: {e}", file=sys.stderr)
        return 2
    labels = [g["label"] for g in groups]
    if len(set(labels)) != len(labels):
        print("mc_report.py: error: two batch folders have the same name: " + " ".join(labels),
              file=sys.stderr)
        return 2
    out_dir = os.path.dirname(os.path.abspath(args.out_md))
    os.makedirs(out_dir, exist_ok=True)
    stem = os.path.splitext(os.path.abspath(args.out_md))[0]
    summaries = [summarise(g) for g in groups]
    figs = figures(summaries, groups, stem, args.dpi)
    write_report(args.out_md, batches, summaries, groups, figs)
    print("wrote:")
    for path in [args.out_md] + figs:
        print(f"  {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
