#!/usr/bin/python3
"""Markdown report of Monte Carlo batches around the outcome taxonomy
(scenarios/sweeps/robustness_*.yaml; scenarios/sweeps/robustness/README.md).

    scripts/mc_report.py OUT_MD BATCH_DIR... [--dpi N] [--gallery N] [--no-run-plots]

Reads each BATCH_DIR's summary.csv and batch.json (as scripts/plot_batch.py does) and writes
OUT_MD plus its figures next to it (OUT_STEM_*.png) and the failure gallery's per-run plots
(OUT_STEM_gallery/<controller>_<id>/, by scripts/plot_run.py). A "controller" is one batch
folder, or — when the folder sweeps categorical keys such as controller.type — one value
combination of those keys inside it; its label is the folder name (plus `key=value`).

Outcome of a run: summary.csv's `outcome` (converged, settled, landed, not_settled,
target_lost, crashed, flyaway, numerical_error); `failed` when the run left no metrics.json
(status failed); when the column is absent or empty (metrics.json written before the outcome
taxonomy) `numerical_error` if status says so, else `unknown`. Success: the `success` column,
else outcome in {converged, settled, landed}; unknown for an unknown outcome. Rates are over the
runs whose success is known (failed runs count as failures); the number of unknown runs is
stated. Per controller:

- success rate k/n with the 95 % Wilson score interval: p = k/n, z = 1.959964,
  centre = (p + z²/2n) / (1 + z²/n), half = z/(1 + z²/n) · sqrt(p(1−p)/n + z²/4n²);
- count and rate of each outcome; crash rate (crashed); never re-acquired (outcome
  target_lost); re-acquired among the runs that lost the target (frames_target_lost > 0 or
  time_target_lost_s > 0): runs with reacquisitions > 0;
- settle time (settle_time_s of the successful runs), frames lost (runs with metrics) and final
  position error: median / p90 (numpy's linear interpolation) / max;
- failure gallery: the N worst runs (rank crashed > flyaway > target_lost > not_settled >
  numerical_error > failed > unknown-and-not-converged, then the larger final_position_error_m,
  then the id), each with its key numbers, the stop_reason of runs/<id>/metrics.json when
  present, plots of the run folder and the command that re-runs it (batch.json's base and the
  run's overrides, from the repository root).

When controllers share samples (the same values of the non-categorical swept keys, e.g. initial
state and seed), a paired table counts the samples with success for all, for none and for each
controller alone; a heat map per controller shows the success rate by start height (−z of
initial.position_ned) × horizontal offset (|(n, e)| of initial.position_ned), 0.5-m bins.

Output is deterministic for the same input (no dates, no wall-clock numbers; PNGs with the Agg
backend, fixed DPI, no software tag). Exit codes: 0 done, 2 missing or invalid input.
"""

import argparse
import json
import math
import os
import shlex
import subprocess
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import plot_batch as pb  # noqa: E402
from ibvs_data import InputError, to_float  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
OUTCOMES = ("converged", "settled", "landed", "no_servoing", "not_settled", "target_lost", "crashed",
            "flyaway", "numerical_error")
SUCCESS = ("converged", "settled", "landed", "no_servoing")
EXTRA = ("failed", "unknown")
# Gallery rank: lower is worse. Successful runs are never in the gallery.
GALLERY_RANK = {"crashed": 0, "flyaway": 1, "target_lost": 2, "not_settled": 3,
                "numerical_error": 4, "failed": 5, "unknown": 6}
OPTIONAL_FLOATS = ("impacts", "min_altitude_m", "max_speed_mps", "time_target_lost_s",
                   "reacquisitions", "settle_time_s")
GALLERY_PLOTS = ("trajectory_3d.png", "features.png", "status.png")
BIN_M = 0.5


# ---- Reading ---------------------------------------------------------------------------------

def read_batch(batch_dir):
    """plot_batch.read_summary plus the outcome columns and batch.json's overrides per run."""
    b = pb.read_summary(batch_dir)
    path = b["path"]
    header, rows = pb.read_csv(path, (), same_width=True)
    index = {name: i for i, name in enumerate(header)}
    by_id = {r[0]: r for r in rows}
    for n, run in enumerate(b["runs"], start=2):
        r = by_id[run["id"]]
        outcome = r[index["outcome"]].strip() if "outcome" in index else ""
        if outcome and outcome not in OUTCOMES:
            raise InputError(f"{path}:{n}: outcome is '{outcome}', expected one of "
                             + ", ".join(OUTCOMES) + " or empty")
        if run["status"] == "failed":
            outcome = "failed"
        elif not outcome:
            outcome = "numerical_error" if run["status"] == "numerical_error" else "unknown"
        run["outcome"] = outcome
        succ = r[index["success"]].strip().lower() if "success" in index else ""
        if succ not in ("true", "false", ""):
            raise InputError(f"{path}:{n}: success is '{succ}', expected true, false or empty")
        if outcome == "failed":
            run["success"] = False
        elif succ:
            run["success"] = succ == "true"
        elif outcome == "unknown":
            run["success"] = None
        else:
            run["success"] = outcome in SUCCESS
        for m in OPTIONAL_FLOATS:
            run[m] = to_float(r[index[m]]) if m in index else math.nan
    b["overrides"] = {}
    manifest = os.path.join(batch_dir, "batch.json")
    if os.path.isfile(manifest):
        with open(manifest) as f:
            info = json.load(f)  # valid JSON: read_summary has parsed it
        for entry in info.get("runs", []) if isinstance(info.get("runs"), list) else []:
            if isinstance(entry, dict) and isinstance(entry.get("overrides"), list):
                b["overrides"][entry.get("id")] = [str(o) for o in entry["overrides"]]
    return b


def groups_of(batch, name):
    """[group] of one batch: split by its categorical swept keys."""
    categorical, _ = pb.classify_keys(batch)
    others = [k for k in batch["keys"] if k not in categorical]
    out, order = {}, []
    for r in batch["runs"]:
        label = name + "".join(f" {k}={r['values'][k]}" for k in categorical)
        if label not in out:
            out[label] = []
            order.append(label)
        out[label].append(r)
    return [{"label": label, "runs": out[label], "batch": batch, "sample_keys": others,
             "samples": [tuple(r["values"][k] for k in others) for r in out[label]]}
            for label in order]


# ---- Statistics ------------------------------------------------------------------------------

def quantiles(values):
    """(median, p90, max) of the finite values, NaNs when there are none."""
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if v.size == 0:
        return (math.nan, math.nan, math.nan)
    return (float(np.median(v)), float(np.percentile(v, 90)), float(v.max()))


def lost_target(r):
    return r["frames_target_lost"] > 0 or r["time_target_lost_s"] > 0


def summarise(group):
    runs = group["runs"]
    known = [r for r in runs if r["success"] is not None]
    n = len(known)
    k = sum(1 for r in known if r["success"])
    lo, hi = pb.wilson(k, n)
    counts = {o: sum(1 for r in runs if r["outcome"] == o) for o in OUTCOMES + EXTRA}
    with_metrics = [r for r in runs if r["status"] != "failed"]
    lost = [r for r in with_metrics if lost_target(r)]
    lost_known = [r for r in lost if not math.isnan(r["reacquisitions"])]
    reacq = sum(1 for r in lost_known if r["reacquisitions"] > 0)
    return {
        "label": group["label"], "runs": len(runs), "n": n, "k": k,
        "rate": k / n if n else math.nan, "lo": lo, "hi": hi, "counts": counts,
        "unknown": len(runs) - n,
        "converged": sum(1 for r in runs if r["converged"]),
        "crash_rate": counts["crashed"] / n if n else math.nan,
        "never_reacquired_rate": counts["target_lost"] / n if n else math.nan,
        "lost": len(lost), "lost_known": len(lost_known), "reacquired": reacq,
        "reacquired_rate": reacq / len(lost_known) if lost_known else math.nan,
        "negative": sum(1 for r in with_metrics if r["min_fov_margin_px"] < 0),
        "settle": quantiles([r["settle_time_s"] for r in known if r["success"]]),
        "frames_lost": quantiles([r["frames_target_lost"] for r in with_metrics]),
        "e": quantiles([r["final_position_error_m"] for r in with_metrics]),
        "solver_failures": int(np.nansum([r["solver_failures"] for r in with_metrics])),
    }


def gallery(group, count):
    """The `count` worst runs of a group (see the module docstring for the ranking)."""
    def candidate(r):
        if r["outcome"] == "unknown":
            return not r["converged"]
        return r["success"] is False

    def key(r):
        e = r["final_position_error_m"]
        return (GALLERY_RANK.get(r["outcome"], len(GALLERY_RANK)),
                -e if not math.isnan(e) else math.inf, r["id"])
    return sorted((r for r in group["runs"] if candidate(r)), key=key)[:count]


def paired(groups):
    """Success counts over the samples every controller ran with a known success, or None."""
    if len(groups) < 2:
        return None
    keysets = [tuple(g["sample_keys"]) for g in groups]
    if len(set(keysets)) != 1 or not keysets[0]:
        return None
    maps = [{s: r["success"] for s, r in zip(g["samples"], g["runs"])} for g in groups]
    shared = set.intersection(*[set(m) for m in maps])
    common = sorted(s for s in shared if all(m[s] is not None for m in maps))
    out = {"shared": len(shared), "common": len(common), "all": 0, "none": 0,
           "alone": [0] * len(maps), "all_but": [0] * len(maps)}
    for s in common:
        ok = [m[s] for m in maps]
        out["all"] += all(ok)
        out["none"] += not any(ok)
        for i in range(len(ok)):
            if ok[i] and sum(ok) == 1:
                out["alone"][i] += 1
            if not ok[i] and sum(ok) == len(ok) - 1:
                out["all_but"][i] += 1
    return out


def start_position(run):
    """(height −z, horizontal offset |(n, e)|) of the run's initial.position_ned, or None."""
    text = run["values"].get("initial.position_ned")
    if text is None:
        return None
    v = pb.parse_value(text)
    if not isinstance(v, list) or len(v) != 3 or not all(
            isinstance(x, (int, float)) and not isinstance(x, bool) for x in v):
        return None
    return (-float(v[2]), math.hypot(float(v[0]), float(v[1])))


# ---- Formatting ------------------------------------------------------------------------------

def fmt(v, spec):
    return "—" if v is None or (isinstance(v, float) and math.isnan(v)) else format(v, spec)


def pct(v):
    return fmt(100 * v, ".1f") if not math.isnan(v) else "—"


def rate(v):
    """A fraction as "12.5 %", or "—" when undefined."""
    return "—" if math.isnan(v) else f"{100 * v:.1f} %"


def three(q, spec):
    return " / ".join(fmt(x, spec) for x in q)


def repo_relative(path):
    if path and os.path.isabs(path) and path.startswith(ROOT + os.sep):
        return os.path.relpath(path, ROOT)
    return path


def file_safe(label):
    return "".join(c if c.isalnum() or c in "._-" else "_" for c in label)


def rerun_command(batch, run, out_name):
    """The one-line command that re-runs a run, or None without its overrides."""
    overrides = batch["overrides"].get(run["id"])
    if overrides is None or not batch["base"]:
        return None
    parts = ["build/ibvs", "run", repo_relative(batch["base"])]
    for o in overrides:
        parts += ["--set", o]
    parts += ["--out", "/tmp/rerun/" + out_name]
    return " ".join(shlex.quote(p) for p in parts)


def stop_reason(batch_dir, run_id):
    """metrics.json's stop_reason of a run folder, or None."""
    path = os.path.join(batch_dir, "runs", run_id, "metrics.json")
    try:
        with open(path) as f:
            value = json.load(f).get("stop_reason")
    except (OSError, ValueError, AttributeError):
        return None
    return value if isinstance(value, str) and value else None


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


OUTCOME_COLOURS = {"converged": "#2e7d32", "settled": "#66bb6a", "landed": "#a5d6a7",
                   "not_settled": "#fbc02d", "target_lost": "#fb8c00", "crashed": "#c62828",
                   "flyaway": "#6a1b9a", "numerical_error": "#455a64", "failed": "#000000",
                   "unknown": "#bdbdbd"}


def _note(ax, text):
    ax.text(0.5, 0.5, text, transform=ax.transAxes, ha="center", va="center")


def heat_edges(groups):
    """Common bin edges (height, offset) over every run with a start position, or None."""
    pos = [p for g in groups for p in (start_position(r) for r in g["runs"]) if p is not None]
    if not pos:
        return None
    h = np.array([p[0] for p in pos])
    d = np.array([p[1] for p in pos])
    h_lo, h_hi = math.floor(h.min() / BIN_M) * BIN_M, math.ceil(h.max() / BIN_M) * BIN_M
    d_hi = math.ceil(d.max() / BIN_M) * BIN_M
    h_edges = np.arange(h_lo, max(h_hi, h_lo + BIN_M) + 1e-9, BIN_M)
    d_edges = np.arange(0.0, max(d_hi, BIN_M) + 1e-9, BIN_M)
    return h_edges, d_edges


def success_grid(group, edges):
    """(successes, runs) per (height bin, offset bin) over the runs with known success."""
    h_edges, d_edges = edges
    k = np.zeros((len(h_edges) - 1, len(d_edges) - 1), dtype=int)
    n = np.zeros_like(k)
    for r in group["runs"]:
        p = start_position(r)
        if p is None or r["success"] is None:
            continue
        i = min(max(int(np.searchsorted(h_edges, p[0], side="right")) - 1, 0), k.shape[0] - 1)
        j = min(max(int(np.searchsorted(d_edges, p[1], side="right")) - 1, 0), k.shape[1] - 1)
        n[i, j] += 1
        k[i, j] += bool(r["success"])
    return k, n


def figures(summaries, groups, stem, dpi):
    plt.rcParams.update({"font.size": 8, "path.simplify": True})
    labels = [s["label"] for s in summaries]
    cols = _colours(len(labels))
    written = []
    x = np.arange(len(labels))

    # Success rate with Wilson intervals.
    fig, ax = plt.subplots(figsize=(5.5, 2.8))
    rates = np.array([s["rate"] for s in summaries])
    if np.isfinite(rates).any():
        err = np.array([[s["rate"] - s["lo"] for s in summaries],
                        [s["hi"] - s["rate"] for s in summaries]])
        ax.bar(x, np.nan_to_num(rates), color=cols, alpha=0.85)
        ax.errorbar(x, rates, yerr=np.nan_to_num(err), fmt="none", ecolor="k", capsize=4, lw=1)
    else:
        _note(ax, "no run has a known outcome")
    for xi, s in zip(x, summaries):
        ax.text(xi, 1.03, f"{s['k']}/{s['n']}", ha="center", fontsize=7)
    ax.set_xticks(x, labels, fontsize=7)
    ax.set_ylim(0, 1.15)
    ax.set_ylabel("success fraction")
    ax.set_title("Success rate (converged, settled or landed; 95 % Wilson interval)")
    ax.grid(axis="y", alpha=0.3)
    written.append(stem + "_success_rate.png")
    _save(fig, written[-1], dpi)

    # Outcome fractions, stacked.
    fig, ax = plt.subplots(figsize=(5.5, 0.6 + 0.45 * len(labels)))
    left = np.zeros(len(labels))
    for o in OUTCOMES + EXTRA:
        frac = np.array([s["counts"][o] / s["runs"] if s["runs"] else 0 for s in summaries])
        if frac.any():
            ax.barh(x, frac, left=left, color=OUTCOME_COLOURS[o], label=o, height=0.6)
            left += frac
    ax.set_yticks(x, labels, fontsize=7)
    ax.invert_yaxis()
    ax.set_xlim(0, 1)
    ax.set_xlabel("fraction of runs")
    ax.set_title("Outcomes")
    ax.legend(fontsize=6, ncol=5, loc="upper center", bbox_to_anchor=(0.5, -0.35 - 0.05 *
                                                                      len(labels)))
    written.append(stem + "_outcomes.png")
    _save(fig, written[-1], dpi)

    def ecdf(name, select, title, xlabel, log, fname):
        fig, ax = plt.subplots(figsize=(5.5, 2.8))
        any_data = False
        for g, c in zip(groups, cols):
            v = np.sort(np.array([r[name] for r in g["runs"] if select(r)], dtype=float))
            v = v[np.isfinite(v)]
            if log:
                v = v[v > 0]
            if v.size:
                any_data = True
                y = np.arange(1, v.size + 1) / len(g["runs"])  # of all runs: ends at the rate
                ax.step(np.concatenate([[v[0]], v]), np.concatenate([[0], y]), where="post",
                        color=c, label=g["label"])
        if log and any_data:
            ax.set_xscale("log")
        if name == "min_fov_margin_px":
            ax.axvline(0, color="k", ls="--", lw=0.8)
        if any_data:
            ax.legend(fontsize=7, loc="lower right")
        else:
            _note(ax, "no finite values")
        ax.set_ylim(0, 1.02)
        ax.set_xlabel(xlabel)
        ax.set_ylabel("fraction of runs")
        ax.set_title(title)
        ax.grid(alpha=0.3)
        written.append(f"{stem}_{fname}.png")
        _save(fig, written[-1], dpi)

    ecdf("settle_time_s", lambda r: r["success"] is True,
         "Settle time of the successful runs (cumulative; ends at the rate)", "settle_time_s (s)",
         False, "settle_time")
    ecdf("final_position_error_m", lambda r: r["status"] != "failed",
         "Final position error (cumulative)", "final_position_error_m (m)", True,
         "final_position_error")
    ecdf("min_fov_margin_px", lambda r: r["status"] != "failed",
         "Minimum FOV margin (cumulative; < 0: left the image)", "min_fov_margin_px (px)", False,
         "fov_margin")

    # Success by start height x horizontal offset, one panel per controller.
    edges = heat_edges(groups)
    fig, axes = plt.subplots(1, len(groups), figsize=(3.3 * len(groups) + 0.8, 3.2),
                             squeeze=False, sharey=True)
    for col, (ax, g) in enumerate(zip(axes[0], groups)):
        ax.set_title(g["label"], fontsize=8)
        if edges is None:
            _note(ax, "initial.position_ned\nnot swept")
            continue
        k, n = success_grid(g, edges)
        frac = np.where(n > 0, k / np.maximum(n, 1), np.nan)
        h_edges, d_edges = edges
        mesh = ax.pcolormesh(d_edges, h_edges, np.ma.masked_invalid(frac), cmap="RdYlGn",
                             vmin=0, vmax=1, shading="flat")
        for i in range(n.shape[0]):
            for j in range(n.shape[1]):
                if n[i, j]:
                    ax.text(0.5 * (d_edges[j] + d_edges[j + 1]),
                            0.5 * (h_edges[i] + h_edges[i + 1]),
                            f"{100 * frac[i, j]:.0f}\n{n[i, j]}", ha="center", va="center",
                            fontsize=6)
        ax.set_xlabel("horizontal offset |(n, e)| (m)")
        if col == 0:
            ax.set_ylabel("start height −z (m)")
        if not n.any():
            _note(ax, "no run with a known outcome")
    if edges is not None:
        fig.colorbar(mesh, ax=list(axes[0]), shrink=0.85, label="success rate (cell: % / runs)")
    fig.suptitle("Success rate by start height × horizontal offset", fontsize=9)
    written.append(stem + "_success_map.png")
    _save(fig, written[-1], dpi)
    return written


def gallery_plots(batch, run, out_dir, dpi):
    """Runs plot_run.py on the run folder into out_dir; (list of PNG names, note)."""
    run_dir = os.path.join(batch["dir"], "runs", run["id"])
    if not os.path.isfile(os.path.join(run_dir, "log.csv")):
        return [], f"no run folder with a log.csv (`{run_dir}`)"
    proc = subprocess.run([sys.executable, os.path.join(ROOT, "scripts", "plot_run.py"), run_dir,
                           "--out", out_dir, "--dpi", str(dpi)], capture_output=True, text=True)
    if proc.returncode != 0:
        last = (proc.stderr.strip().splitlines() or ["?"])[-1]
        return [], f"plot_run.py failed: {last}"
    return [p for p in GALLERY_PLOTS if os.path.isfile(os.path.join(out_dir, p))], None


# ---- Report ----------------------------------------------------------------------------------

def write_report(out_md, batches, summaries, groups, figs, args):
    lines = ["# Monte Carlo robustness report", "",
             "Generated by `scripts/mc_report.py` from " +
             ", ".join(f"`{b['dir']}`" for b in batches) + ".", ""]
    for b in batches:
        lines.append(f"- `{os.path.basename(os.path.normpath(b['dir']))}`: base "
                     f"`{repo_relative(b['base']) or '?'}`, {len(b['runs'])} runs, swept keys: " +
                     (", ".join(f"`{k}`" for k in b["keys"]) or "none"))
    unknown = sum(s["unknown"] for s in summaries)
    lines += ["", "Outcome: metrics.json `outcome` (`failed`: the run left no metrics.json; "
              "`unknown`: metrics.json has no outcome — written before the outcome taxonomy). "
              "Success = converged, settled, landed or no_servoing; rates over the runs with a known outcome "
              "(failed runs count as failures) with a 95 % Wilson score interval. "
              "Crash rate: crashed; never re-acquired: outcome target_lost; re-acquired: runs "
              "with reacquisitions > 0 among those that lost the target (frames_target_lost > 0 "
              "or time_target_lost_s > 0). Settle time over the successful runs; frames lost and "
              "final position error over the runs with metrics; median / p90 (linear "
              "interpolation) / max. `converged (last step)` is metrics.json `converged` "
              "(|s − s_ref|∞ < 0.02 at the last step)."]
    if unknown:
        lines += ["", f"**{unknown} run(s) have no outcome** (summary.csv without the outcome "
                  "columns, or empty): they are left out of the rates and counted as `unknown`."]
    lines += ["", "## Outcomes", "",
              "| controller | runs | success | rate (95 % CI) | " + " | ".join(OUTCOMES + EXTRA) +
              " |", "|---" * (4 + len(OUTCOMES + EXTRA)) + "|"]
    for s in summaries:
        ci = "—" if s["n"] == 0 else f"{rate(s['rate'])} [{pct(s['lo'])}, {pct(s['hi'])}]"
        lines.append(f"| {s['label']} | {s['runs']} | {s['k']}/{s['n']} | {ci} | " +
                     " | ".join(str(s["counts"][o]) for o in OUTCOMES + EXTRA) + " |")
    lines += ["", "## Rates and times", "",
              "| controller | crash rate | never re-acquired | re-acquired / lost "
              "| settle time median / p90 (s) | frames lost median / p90 / max "
              "| final pos. err median / p90 / max (m) | margin < 0 | converged (last step) |",
              "|---|---|---|---|---|---|---|---|---|"]
    for s in summaries:
        lines.append(
            f"| {s['label']} | {rate(s['crash_rate'])} | {rate(s['never_reacquired_rate'])} | "
            f"{s['reacquired']}/{s['lost_known']} ({rate(s['reacquired_rate'])}; lost: "
            f"{s['lost']}) | {fmt(s['settle'][0], '.2f')} / {fmt(s['settle'][1], '.2f')} | "
            f"{three(s['frames_lost'], '.0f')} | {three(s['e'], '.3g')} | {s['negative']} | "
            f"{s['converged']} |")
    p = paired(groups)
    if p and p["common"] == 0:
        lines += ["", "## Paired comparison", "",
                  f"{p['shared']} samples are shared, but none has a known outcome for every "
                  "controller."]
    elif p:
        lines += ["", "## Paired comparison", "",
                  f"Over the {p['common']} samples every controller ran with a known outcome "
                  f"({p['shared']} shared; same values of " +
                  ", ".join(f"`{k}`" for k in groups[0]["sample_keys"]) + "):", "",
                  "| success with | samples |", "|---|---|",
                  f"| all | {p['all']} |", f"| none | {p['none']} |"]
        for g, a in zip(groups, p["alone"]):
            lines.append(f"| {g['label']} alone | {a} |")
        for g, a in zip(groups, p["all_but"]):
            lines.append(f"| all but {g['label']} | {a} |")
    lines += ["", "## Figures", ""]
    for f in figs:
        lines.append(f"![{os.path.basename(f)}]({os.path.basename(f)})")
    lines += ["", "## Failure gallery", "",
              f"The {args.gallery} worst runs per controller (crashed > flyaway > target_lost > "
              "not_settled > numerical_error > failed > unknown and not converged; then the "
              "larger final position error). Re-run commands from the repository root.", ""]
    stem = os.path.splitext(os.path.abspath(out_md))[0]
    gallery_dir = stem + "_gallery"
    for s, g in zip(summaries, groups):
        worst = gallery(g, args.gallery)
        lines += [f"### {s['label']}", ""]
        if not worst:
            lines += ["No failed run.", ""]
        batch_name = file_safe(os.path.basename(os.path.normpath(g["batch"]["dir"])))
        for rank, r in enumerate(worst, start=1):
            name = f"{batch_name}_{r['id']}"
            lines.append(f"{rank}. **{r['id']}** — {r['outcome']}"
                         + (" (not converged)" if r["outcome"] == "unknown" else "") +
                         f": final pos. err {fmt(r['final_position_error_m'], '.3g')} m, "
                         f"impacts {fmt(r['impacts'], '.0f')}, min altitude "
                         f"{fmt(r['min_altitude_m'], '.3g')} m, max speed "
                         f"{fmt(r['max_speed_mps'], '.3g')} m/s, frames lost "
                         f"{fmt(r['frames_target_lost'], '.0f')}, time lost "
                         f"{fmt(r['time_target_lost_s'], '.3g')} s, min FOV margin "
                         f"{fmt(r['min_fov_margin_px'], '.1f')} px")
            lines.append("   - start: " + ", ".join(f"`{k}` = {r['values'][k]}"
                                                   for k in g["sample_keys"]))
            reason = stop_reason(g["batch"]["dir"], r["id"])
            if reason:
                lines.append(f"   - stop reason: {reason}")
            if r["outcome"] == "failed":
                lines.append(f"   - failed: {failure_reason(g['batch']['dir'], r['id'])}")
            if args.no_run_plots:
                pngs, note = [], "run plots off (--no-run-plots)"
            else:
                pngs, note = gallery_plots(g["batch"], r, os.path.join(gallery_dir, name),
                                           args.dpi)
            if pngs:
                rel = os.path.basename(gallery_dir) + "/" + name
                lines.append("   - plots: " + ", ".join(f"[{p}]({rel}/{p})" for p in pngs))
            else:
                lines.append(f"   - plots: {note}")
            cmd = rerun_command(g["batch"], r, name)
            lines.append(f"   - re-run: `{cmd}`" if cmd else
                         "   - re-run: no overrides for it in batch.json")
        lines.append("")
    with open(out_md + ".partial", "w") as f:
        f.write("\n".join(lines).rstrip() + "\n")
    os.replace(out_md + ".partial", out_md)


def main(argv=None):
    parser = argparse.ArgumentParser(description="Markdown report of Monte Carlo batches.")
    parser.add_argument("out_md", metavar="OUT_MD", help="report file (figures next to it)")
    parser.add_argument("batch_dirs", metavar="BATCH_DIR", nargs="+", help="`ibvs batch` folders")
    parser.add_argument("--dpi", type=int, default=80, help="PNG resolution (default 80)")
    parser.add_argument("--gallery", type=int, default=5, metavar="N",
                        help="worst runs per controller in the failure gallery (default 5)")
    parser.add_argument("--no-run-plots", action="store_true",
                        help="do not call plot_run.py for the gallery runs")
    args = parser.parse_args(argv)
    batches, groups = [], []
    try:
        for d in args.batch_dirs:
            b = read_batch(d)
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
    os.makedirs(os.path.dirname(os.path.abspath(args.out_md)), exist_ok=True)
    stem = os.path.splitext(os.path.abspath(args.out_md))[0]
    summaries = [summarise(g) for g in groups]
    figs = figures(summaries, groups, stem, args.dpi)
    write_report(args.out_md, batches, summaries, groups, figs, args)
    print("wrote:")
    for path in [args.out_md] + figs:
        print(f"  {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
