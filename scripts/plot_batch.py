#!/usr/bin/python3
"""Plots of one `ibvs batch` output folder (scenarios/sweeps/README.md).

    scripts/plot_batch.py BATCH_DIR [--out DIR] [--dpi N]

Reads BATCH_DIR/summary.csv (required), BATCH_DIR/batch.json (the swept keys; optional: without
it every column between `id` and `status` counts as swept) and BATCH_DIR/timing.csv (optional)
and writes PNGs into BATCH_DIR/plots/ (or --out):

    convergence_rate.png         converged fraction with 95 % Wilson intervals: overall and per
                                 value of each categorical swept key (e.g. controller.type)
    convergence_time_hist.png    convergence_time_s of the converged runs
    final_position_error_hist.png  final_position_error_m (log-spaced bins)
    fov_margin_hist.png          min_fov_margin_px, with the fractions of runs with the target
                                 lost (frames_target_lost > 0) and with a negative margin
    scatter_<key>.png            one per numeric swept parameter (vector keys per component,
                                 e.g. scatter_initial.position_ned_2.png): convergence time,
                                 final position error and FOV margin against the parameter
    timing.png                   wall time per run and real-time factor (timing.csv; skipped
                                 without it)

Swept keys: a key whose values are all numbers (or lists of numbers: one parameter per varying
component) is numeric (scatter plots); any other key (strings, booleans) is categorical (rates per value).
Runs with status `failed` (no metrics.json) count as not converged and are listed.

Output is deterministic for the same input: Agg backend, fixed DPI, no software tag in the PNGs.
Exit codes: 0 done, 2 missing or invalid input. Use Debian's /usr/bin/python3 (python3-matplotlib,
python3-numpy).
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

from ibvs_data import InputError, read_csv, to_float  # noqa: E402

PNG_METADATA = {"Software": None}
METRIC_COLUMNS = ("status", "converged", "convergence_time_s", "final_position_error_m",
                  "final_yaw_error_rad", "min_fov_margin_px", "frames_target_lost",
                  "solver_failures")
FLOAT_METRICS = ("convergence_time_s", "final_position_error_m", "final_yaw_error_rad",
                 "min_fov_margin_px", "frames_target_lost", "solver_failures")
Z95 = 1.959963984540054


# ---- Reading ---------------------------------------------------------------------------------

def parse_value(text):
    """A summary cell of a swept key (YAML flow text) as a number, a list, a bool or a string."""
    t = text.strip()
    try:
        return json.loads(t)
    except ValueError:
        pass
    try:
        return float(t)
    except ValueError:
        return t.strip("'\"")


def read_summary(batch_dir):
    """{'keys': [swept keys], 'runs': [{'id', 'values': {key: text}, metric...}], ...}."""
    path = os.path.join(batch_dir, "summary.csv")
    if not os.path.isdir(batch_dir):
        raise InputError(f"{batch_dir}: no such folder")
    header, rows = read_csv(path, METRIC_COLUMNS,
                            "is this an `ibvs batch` output folder, and did the batch finish?",
                            same_width=True)
    if header[0] != "id":
        raise InputError(f"{path}: first column is '{header[0]}', expected 'id'")
    columns_keys = header[1:header.index("status")]
    keys = columns_keys
    manifest = os.path.join(batch_dir, "batch.json")
    base = None
    if os.path.isfile(manifest):
        try:
            with open(manifest) as f:
                info = json.load(f)
        except ValueError as e:
            raise InputError(f"{manifest}: not valid JSON: {e}") from None
        base = info.get("base")
        varying = info.get("varying_keys")
        if isinstance(varying, list):
            absent = [k for k in varying if k not in header]
            if absent:
                raise InputError(f"{path}: batch.json's swept key(s) {', '.join(absent)} are "
                                 "not summary columns")
            keys = varying
    index = {name: i for i, name in enumerate(header)}
    runs = []
    for n, r in enumerate(rows, start=2):
        run = {"id": r[0], "values": {k: r[index[k]] for k in keys}, "status": r[index["status"]]}
        conv = r[index["converged"]].strip().lower()
        if conv not in ("true", "false", ""):
            raise InputError(f"{path}:{n}: converged is '{conv}', expected true, false or empty")
        run["converged"] = conv == "true"
        for m in FLOAT_METRICS:
            run[m] = to_float(r[index[m]])
        runs.append(run)
    return {"path": path, "dir": batch_dir, "keys": keys, "runs": runs, "base": base,
            "timing": read_timing(os.path.join(batch_dir, "timing.csv"))}


def read_timing(path):
    """{id: (wall_time_s, realtime_factor)} or None without timing.csv."""
    if not os.path.isfile(path):
        return None
    columns = ("id", "wall_time_s", "realtime_factor")
    header, rows = read_csv(path, columns, same_width=True)
    i, w, f = (header.index(c) for c in columns)
    return {r[i]: (to_float(r[w]), to_float(r[f])) for r in rows}


# ---- Swept parameters ------------------------------------------------------------------------

def _flatten_numbers(v):
    """A number or a (nested) list of numbers as a flat list of floats; None otherwise."""
    if isinstance(v, bool):
        return None
    if isinstance(v, (int, float)):
        return [float(v)]
    if isinstance(v, list):
        out = []
        for e in v:
            f = _flatten_numbers(e)
            if f is None:
                return None
            out.extend(f)
        return out
    return None


def classify_keys(batch):
    """(categorical keys, numeric parameters [(label, key, component or None, values array)])."""
    categorical, numeric = [], []
    runs = batch["runs"]
    for key in batch["keys"]:
        texts = [r["values"][key] for r in runs]
        flat = [_flatten_numbers(parse_value(t)) for t in texts]
        is_numeric = all(f is not None for f in flat) and len({len(f) for f in flat}) == 1
        if not is_numeric:
            categorical.append(key)
            continue
        width = len(flat[0])
        for c in range(width):
            values = np.array([f[c] for f in flat])
            if np.all(values == values[0]):
                continue  # a fixed element of a vector key (e.g. the roll of euler_rpy)
            label = key if width == 1 else f"{key}[{c}]"
            numeric.append((label, key, None if width == 1 else c, values))
    return categorical, numeric


def group_values(batch, key):
    """Distinct values of a categorical key in order of first appearance."""
    seen = []
    for r in batch["runs"]:
        v = r["values"][key]
        if v not in seen:
            seen.append(v)
    return seen


# ---- Statistics ------------------------------------------------------------------------------

def wilson(k, n, z=Z95):
    """95 % Wilson score interval of a binomial proportion k/n as (low, high)."""
    if n == 0:
        return (math.nan, math.nan)
    p = k / n
    denom = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z / denom * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return (max(0.0, centre - half), min(1.0, centre + half))


def metric(runs, name, only_converged=False):
    v = np.array([r[name] for r in runs if r["converged"] or not only_converged], dtype=float)
    return v[np.isfinite(v)]


# ---- Figures ---------------------------------------------------------------------------------

def save(fig, out_dir, name, dpi, written):
    path = os.path.join(out_dir, name)
    fig.savefig(path, dpi=dpi, metadata=PNG_METADATA, bbox_inches="tight", pad_inches=0.1)
    plt.close(fig)
    written.append(path)


def _rate_bars(ax, labels, groups, title):
    ks = [sum(r["converged"] for r in g) for g in groups]
    ns = [len(g) for g in groups]
    rates = [k / n if n else math.nan for k, n in zip(ks, ns)]
    lo_hi = [wilson(k, n) for k, n in zip(ks, ns)]
    x = np.arange(len(labels))
    err = np.array([[r - lo for r, (lo, hi) in zip(rates, lo_hi)],
                    [hi - r for r, (lo, hi) in zip(rates, lo_hi)]])
    ax.bar(x, rates, color="tab:blue", alpha=0.8)
    ax.errorbar(x, rates, yerr=err, fmt="none", ecolor="k", capsize=4, lw=1)
    for xi, k, n in zip(x, ks, ns):
        ax.text(xi, 1.03, f"{k}/{n}", ha="center", va="bottom", fontsize=8)
    ax.set_xticks(x, labels, rotation=20 if len(labels) > 3 else 0, ha="right" if len(labels) > 3
                  else "center")
    ax.set_ylim(0, 1.15)
    ax.set_ylabel("converged fraction")
    ax.set_title(title, fontsize=9)
    ax.grid(axis="y", alpha=0.3)


def plot_convergence_rate(batch, categorical):
    runs = batch["runs"]
    panels = [("overall", ["all runs"], [runs])]
    for key in categorical:
        values = group_values(batch, key)
        panels.append((key, values, [[r for r in runs if r["values"][key] == v] for v in values]))
    fig, axes = plt.subplots(1, len(panels), figsize=(3.2 + 2.6 * (len(panels) - 1), 3.4),
                             squeeze=False)
    for ax, (title, labels, groups) in zip(axes[0], panels):
        _rate_bars(ax, labels, groups, title if title == "overall" else f"per {title}")
    fig.suptitle("Convergence rate (bars: 95 % Wilson interval)")
    fig.tight_layout()
    return fig


def _empty_note(ax, text):
    ax.text(0.5, 0.5, text, transform=ax.transAxes, ha="center", va="center", fontsize=9,
            color="0.3")


def _group_colours(batch, categorical):
    """Per run a group label (values of the categorical keys) and a colour per label."""
    labels = []
    for r in batch["runs"]:
        labels.append(", ".join(f"{r['values'][k]}" for k in categorical) or "all runs")
    order = []
    for lab in labels:
        if lab not in order:
            order.append(lab)
    palette = plt.get_cmap("tab10").colors
    return labels, order, {lab: palette[i % len(palette)] for i, lab in enumerate(order)}


def _stacked_hist(ax, batch, categorical, name, bins, only_converged=False):
    labels, order, colours = _group_colours(batch, categorical)
    data, names, cols = [], [], []
    for lab in order:
        runs = [r for r, l in zip(batch["runs"], labels) if l == lab]
        data.append(metric(runs, name, only_converged))
        names.append(f"{lab} ({data[-1].size})")
        cols.append(colours[lab])
    if sum(d.size for d in data) == 0:
        _empty_note(ax, "no finite values")
        return
    ax.hist(data, bins=bins, stacked=True, color=cols, label=names, alpha=0.85)
    ax.legend(fontsize=7, loc="upper right")
    ax.grid(alpha=0.3)


def plot_convergence_time(batch, categorical):
    fig, ax = plt.subplots(figsize=(6, 3.4))
    v = metric(batch["runs"], "convergence_time_s", True)
    bins = np.linspace(0, max(1.0, float(v.max()) * 1.05) if v.size else 1.0, 21)
    _stacked_hist(ax, batch, categorical, "convergence_time_s", bins, True)
    n = len(batch["runs"])
    ax.set_title(f"Convergence time of the converged runs ({v.size} of {n})", fontsize=9)
    ax.set_xlabel("convergence_time_s (s)")
    ax.set_ylabel("runs")
    fig.tight_layout()
    return fig


def plot_final_error(batch, categorical):
    fig, ax = plt.subplots(figsize=(6, 3.4))
    v = metric(batch["runs"], "final_position_error_m")
    pos = v[v > 0]
    if pos.size:
        lo = 10 ** math.floor(math.log10(pos.min()))
        hi = 10 ** math.ceil(math.log10(pos.max()))
        bins = np.logspace(math.log10(lo), math.log10(max(hi, lo * 10)), 25)
        ax.set_xscale("log")
    else:
        bins = 20
    _stacked_hist(ax, batch, categorical, "final_position_error_m", bins)
    ax.set_title(f"Final position error (true COG vs 1 m above the target), {v.size} runs",
                 fontsize=9)
    ax.set_xlabel("final_position_error_m (m)")
    ax.set_ylabel("runs")
    fig.tight_layout()
    return fig


def plot_fov_margin(batch, categorical):
    runs = batch["runs"]
    fig, ax = plt.subplots(figsize=(6, 3.4))
    v = metric(runs, "min_fov_margin_px")
    bins = np.linspace(min(0.0, float(v.min())) if v.size else -1, float(v.max()) if v.size
                       else 1, 25) if v.size and v.max() > v.min() else 20
    _stacked_hist(ax, batch, categorical, "min_fov_margin_px", bins)
    ax.axvline(0, color="k", ls="--", lw=1, label="image border")
    n = len(runs)
    lost = sum(1 for r in runs if r["frames_target_lost"] > 0)
    neg = sum(1 for r in runs if r["min_fov_margin_px"] < 0)
    ax.set_title(f"Minimum FOV margin: target lost in {lost}/{n} runs ({lost / n:.1%}), "
                 f"margin < 0 in {neg}/{n} ({neg / n:.1%})", fontsize=9)
    ax.set_xlabel("min_fov_margin_px (px; < 0: a point left the image)")
    ax.set_ylabel("runs")
    fig.tight_layout()
    return fig


def plot_scatter(batch, categorical, param):
    label, _, _, x = param
    labels, order, colours = _group_colours(batch, categorical)
    runs = batch["runs"]
    panels = [("convergence_time_s", "convergence time (s)"),
              ("final_position_error_m", "final position error (m)"),
              ("min_fov_margin_px", "min FOV margin (px)")]
    fig, axes = plt.subplots(1, 3, figsize=(11, 3.3))
    conv = np.array([r["converged"] for r in runs])
    for ax, (name, ylabel) in zip(axes, panels):
        y = np.array([r[name] for r in runs])
        for lab in order:
            m = np.array([l == lab for l in labels]) & np.isfinite(y)
            for sel, marker, what in ((m & conv, "o", "converged"),
                                      (m & ~conv, "x", "not converged")):
                if sel.any():
                    ax.scatter(x[sel], y[sel], s=12, color=colours[lab], marker=marker,
                               label=f"{lab}, {what}")
        if name == "final_position_error_m" and np.any(y[np.isfinite(y)] > 0):
            ax.set_yscale("log")
        if name == "min_fov_margin_px":
            ax.axhline(0, color="k", ls="--", lw=0.8)
        if not np.isfinite(y).any():
            _empty_note(ax, "no finite values")
        ax.set_xlabel(label)
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
    h, lab = axes[1].get_legend_handles_labels()
    if h:
        fig.legend(h, lab, loc="lower center", ncol=min(4, len(h)), fontsize=7,
                   bbox_to_anchor=(0.5, -0.08))
    fig.suptitle(f"Metrics against {label} (o converged, x not)")
    fig.tight_layout()
    return fig


def plot_timing(batch, categorical):
    timing = batch["timing"]
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(9, 3.2))
    wall = np.array([timing.get(r["id"], (math.nan, math.nan))[0] for r in batch["runs"]])
    rtf = np.array([timing.get(r["id"], (math.nan, math.nan))[1] for r in batch["runs"]])
    for ax, v, xl in ((a1, wall, "wall_time_s per run (s)"), (a2, rtf, "realtime_factor")):
        v = v[np.isfinite(v)]
        if v.size:
            ax.hist(v, bins=20, color="tab:gray")
        else:
            _empty_note(ax, "no finite values")
        ax.set_xlabel(xl)
        ax.set_ylabel("runs")
        ax.grid(alpha=0.3)
    fig.suptitle("Run timing (timing.csv, wall clock: not deterministic)")
    fig.tight_layout()
    return fig


def file_safe(label):
    return re.sub(r"[^A-Za-z0-9._-]+", "_", label).strip("_")


def write_figures(batch, out_dir, dpi):
    os.makedirs(out_dir, exist_ok=True)
    plt.rcParams.update({"font.size": 9, "svg.hashsalt": "ibvs", "path.simplify": True})
    categorical, numeric = classify_keys(batch)
    plan = [("convergence_rate.png", plot_convergence_rate),
            ("convergence_time_hist.png", plot_convergence_time),
            ("final_position_error_hist.png", plot_final_error),
            ("fov_margin_hist.png", plot_fov_margin)]
    written = []
    for name, plot in plan:
        save(plot(batch, categorical), out_dir, name, dpi, written)
    for param in numeric:
        save(plot_scatter(batch, categorical, param), out_dir,
             f"scatter_{file_safe(param[0])}.png", dpi, written)
    if batch["timing"] is not None:
        save(plot_timing(batch, categorical), out_dir, "timing.png", dpi, written)
    else:
        print("note: skipping timing.png: no timing.csv")
    return written


def main(argv=None):
    parser = argparse.ArgumentParser(description="Plot an `ibvs batch` output folder.")
    parser.add_argument("batch_dir", metavar="BATCH_DIR", help="folder with summary.csv")
    parser.add_argument("--out", help="output folder (default BATCH_DIR/plots)")
    parser.add_argument("--dpi", type=int, default=90, help="PNG resolution (default 90)")
    args = parser.parse_args(argv)
    try:
        batch = read_summary(args.batch_dir)
    except InputError as e:
        print(f"plot_batch.py: error: {e}", file=sys.stderr)
        return 2
    failed = [r["id"] for r in batch["runs"] if r["status"] == "failed"]
    if failed:
        print(f"note: {len(failed)} run(s) failed (no metrics.json, counted as not converged): "
              f"{' '.join(failed)}")
    written = write_figures(batch, args.out or os.path.join(args.batch_dir, "plots"), args.dpi)
    print("wrote:")
    for path in written:
        print(f"  {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
