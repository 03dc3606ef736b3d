#!/usr/bin/python3
"""Plots of one `ibvs run` output folder: analogues of the thesis figures of §3.8 and §4.4.

    scripts/plot_run.py RUN_DIR [--out DIR] [--dpi N] [--summary] [--no-plots]

Reads RUN_DIR/log.csv (columns looked up by header name) and RUN_DIR/scenario.yaml (camera
size, focal length, pixel size, target board) and writes PNGs into RUN_DIR/plots/:

    features.png        s1..s4 vs time, reference (0, 0, 1, 0) dashed   — Fig. 3.8(a), 3.12(a)
    trajectory_3d.png   3-D flight path in N (altitude −z up), board     — Fig. 3.8(b), 3.12(b)
    inputs.png          ψ̇_d and f1..f3 vs time                          — Fig. 3.8(c), 3.12(c)
    attitude.png        φ_d, θ_d, ψ_d vs actual roll/pitch/yaw + bounds  — Fig. 3.8(d), 3.12(d),
                                                                           3.14(a), 3.11(b)
    image_points.png    points in the real image (solid) and the virtual — Fig. 3.9, 3.10, 3.13,
                        image plane (dotted) with the FOV rectangle        4.12
    observer.png        observer estimate v̂ vs true v in V              — Fig. 3.6, 3.7
    scaling_factor.png  adjustment-law SF and roll/pitch bounds          — Fig. 3.11
                        (only when the log has finite scaling_factor values)
    status.png          extraction status / active controller timeline, lost frames marked
                        (no thesis counterpart)

Time plots shade the phases where the servo controller is not active (hold, hover, landing,
landed). Figures whose data are absent (no camera, no adjustment law) are skipped with a note.

--summary prints numbers computed from the log with the metrics.json definitions of
src/sim/metrics.hpp (servoing steps only, i.e. not landing/landed): final_feature_error (s − s_ref
at the last measured step), frames_target_lost (camera frames without a measurement),
max_abs_roll_cmd_rad / max_abs_pitch_cmd_rad (largest |φ_d|, |θ_d|). One `key value...` line
each; tests compare them with metrics.json.

Output is deterministic: Agg backend, fixed DPI, no timestamps/software tag in the PNGs.
Use Debian's /usr/bin/python3 (python3-matplotlib, python3-numpy, python3-yaml).
"""

import argparse
import math
import os
import re
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import yaml  # noqa: E402

from ibvs_data import InputError, read_csv, to_float  # noqa: E402

S_REF = (0.0, 0.0, 1.0, 0.0)
NON_SERVO_MODES = ("hold", "hover", "landing", "landed")
PHASE_COLOURS = {"hold": "#f4cccc", "hover": "#fff2cc", "landing": "#cfe2f3", "landed": "#d9d9d9"}
STATUS_COLOURS = {"found": "#6aa84f", "completed": "#f1c232", "not_found": "#cc0000",
                  "no_image": "#999999"}
POINT_COLOURS = ("tab:blue", "tab:orange", "tab:green", "tab:red")
PNG_METADATA = {"Software": None}

# Columns every figure set needs; the others are optional (a figure is skipped without them).
REQUIRED_COLUMNS = ("t", "x", "y", "z", "roll", "pitch", "yaw", "status", "controller",
                    "s1", "s2", "s3", "s4", "phi_d", "theta_d", "psi_d")
STRING_COLUMNS = ("status", "controller")


# ---- Reading ---------------------------------------------------------------------------------

def read_log(path):
    """log.csv as {column: array}; strings for status/controller, floats (NaN) otherwise."""
    header, rows = read_csv(path, REQUIRED_COLUMNS, "is this an `ibvs run` output folder?")
    log = {}
    for i, name in enumerate(header):
        values = [r[i] if i < len(r) else "nan" for r in rows]
        if name in STRING_COLUMNS:
            log[name] = np.array(values, dtype=object)
        else:
            log[name] = np.array([to_float(v) for v in values])
    return log


class _ScenarioLoader(yaml.SafeLoader):
    """PyYAML's safe loader, also reading 1e-05 and 1.5e5 as numbers: PyYAML follows YAML 1.1,
    where a float needs a dot and a signed exponent; `ibvs run` writes numbers in their shortest
    form, which yaml-cpp (YAML 1.2) reads as numbers."""


_ScenarioLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)[eE][-+]?[0-9]+$"),
    list("-+.0123456789"))


def read_scenario(path):
    """The resolved scenario.yaml as {dotted.key: value} (nested mappings flattened); {} when
    the folder has none (then camera_context uses the thesis defaults)."""
    if not os.path.isfile(path):
        return {}
    try:
        with open(path) as f:
            doc = yaml.load(f, Loader=_ScenarioLoader)
    except (OSError, yaml.YAMLError) as e:
        raise InputError(f"{path}: cannot read it as YAML: {e}") from None
    if not isinstance(doc, dict):
        raise InputError(f"{path}: expected a mapping of scenario keys (as `ibvs run` writes)")
    values = {}

    def flatten(node, prefix):
        for key, value in node.items():
            name = f"{prefix}{key}"
            if isinstance(value, dict):
                flatten(value, name + ".")
            else:
                values[name] = value

    flatten(doc, "")
    return values


def col(log, name):
    """A float column, or None when the log lacks it or it holds no finite value."""
    v = log.get(name)
    if v is None or v.dtype == object or not np.isfinite(v).any():
        return None
    return v


# ---- Derived quantities ----------------------------------------------------------------------

def servoing_mask(log):
    """Steps of the servoing phase (the metrics of metrics.json exclude landing/landed)."""
    return ~np.isin(log["controller"], ("landing", "landed"))


def measured_mask(log):
    return np.all([np.isfinite(log[f"s{i}"]) for i in range(1, 5)], axis=0)


def lost_mask(log):
    """Camera frames (status other than no_image) without a valid measurement."""
    return (log["status"] != "no_image") & ~measured_mask(log)


def summary(log):
    """Numbers computed from the log with the metrics.json definitions (see module docstring)."""
    servo = servoing_mask(log)
    measured = np.flatnonzero(measured_mask(log) & servo)
    if measured.size:
        k = measured[-1]
        final_error = [log[f"s{i + 1}"][k] - S_REF[i] for i in range(4)]
    else:
        final_error = [math.nan] * 4

    def max_abs(name):
        v = np.abs(log[name][servo])
        v = v[np.isfinite(v)]
        return float(v.max()) if v.size else 0.0

    return {
        "final_feature_error": final_error,
        "frames_target_lost": int(np.count_nonzero(lost_mask(log) & servo)),
        "max_abs_roll_cmd_rad": max_abs("phi_d"),
        "max_abs_pitch_cmd_rad": max_abs("theta_d"),
        "outer_steps": int(log["t"].size),
        "duration_s": float(log["t"][-1]),
    }


def print_summary(s):
    for key, value in s.items():
        items = value if isinstance(value, list) else [value]
        print(key, " ".join(f"{v:.9g}" if isinstance(v, float) else str(v) for v in items))


def segments(labels):
    """Runs of equal labels: [(label, first_index, last_index_exclusive)]."""
    out, start = [], 0
    for i in range(1, len(labels) + 1):
        if i == len(labels) or labels[i] != labels[start]:
            out.append((labels[start], start, i))
            start = i
    return out


def spans(t, labels):
    """Like segments() but in time: each step covers [t_k, t_k+1) (last: one period)."""
    dt = float(np.median(np.diff(t))) if t.size > 1 else 0.03
    edges = np.append(t, t[-1] + dt)
    return [(lab, edges[a], edges[b]) for lab, a, b in segments(list(labels))]


# ---- Figure helpers --------------------------------------------------------------------------

def shade_phases(ax, log):
    """Light background spans for the non-servo controller phases (labelled once each)."""
    seen = set()
    for mode, t0, t1 in spans(log["t"], log["controller"]):
        if mode in NON_SERVO_MODES:
            ax.axvspan(t0, t1, color=PHASE_COLOURS[mode], alpha=0.6, lw=0,
                       label=None if mode in seen else f"phase: {mode}")
            seen.add(mode)


def save(fig, out_dir, name, dpi, written):
    path = os.path.join(out_dir, name)
    fig.savefig(path, dpi=dpi, metadata=PNG_METADATA, bbox_inches="tight", pad_inches=0.1)
    plt.close(fig)
    written.append(path)


def time_axes(n, title, height=2.2):
    fig, axes = plt.subplots(n, 1, sharex=True, figsize=(8, 1.0 + height * n), squeeze=False)
    fig.suptitle(title)
    axes[-1, 0].set_xlabel("time t (s)")
    return fig, axes[:, 0]


# ---- Figures ---------------------------------------------------------------------------------

def plot_features(log, ctx):
    t = log["t"]
    fig, axes = time_axes(4, "Image moment features s vs time (thesis Fig. 3.8a)", 1.6)
    for i, ax in enumerate(axes):
        shade_phases(ax, log)
        ax.plot(t, log[f"s{i + 1}"], color=POINT_COLOURS[i], label=f"$s_{i + 1}$")
        ax.axhline(S_REF[i], color="k", ls="--", lw=1, label=f"reference {S_REF[i]:g}")
        ax.set_ylabel(f"$s_{i + 1}$ (–)")
        ax.grid(alpha=0.3)
        ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    return fig


def plot_trajectory(log, ctx):
    x, y, up = log["x"], log["y"], -log["z"]
    fig = plt.figure(figsize=(7, 6))
    ax = fig.add_subplot(projection="3d")
    ax.plot(x, y, up, color="tab:blue", label="flight path")
    ax.scatter([x[0]], [y[0]], [up[0]], color="tab:green", marker="o", s=40, label="start")
    ax.scatter([x[-1]], [y[-1]], [up[-1]], color="tab:red", marker="x", s=50, label="end")
    length, width = ctx["board_size"]
    bx = np.array([1, -1, -1, 1, 1]) * length / 2
    by = np.array([1, 1, -1, -1, 1]) * width / 2
    ax.plot(bx, by, np.zeros(5), color="k", lw=1.5, label="target board (z = 0)")
    angle = np.linspace(0, 2 * np.pi, 33)
    for cn, ce in ctx["disc_centres"]:
        r = ctx["disc_radius"]
        ax.plot(cn + r * np.cos(angle), ce + r * np.sin(angle), np.zeros_like(angle), "k", lw=0.8)
    ax.set_xlabel("north x (m)")
    ax.set_ylabel("east y (m)")
    ax.set_zlabel("altitude −z (m)")
    _equal_xy(ax, np.concatenate([x, bx]), np.concatenate([y, by]))
    ax.set_zlim(0, max(1.0, float(np.nanmax(up)) * 1.05))
    ax.set_title("Flight path in frame N (thesis Fig. 3.8b)")
    ax.legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    return fig


def _equal_xy(ax, xs, ys):
    """Equal ranges on north and east; east reversed so that the N-E-up view is not mirrored."""
    xs, ys = xs[np.isfinite(xs)], ys[np.isfinite(ys)]
    cx, cy = (xs.max() + xs.min()) / 2, (ys.max() + ys.min()) / 2
    half = max(xs.max() - xs.min(), ys.max() - ys.min(), 0.5) / 2 * 1.1
    ax.set_xlim(cx - half, cx + half)
    ax.set_ylim(cy + half, cy - half)


def plot_inputs(log, ctx):
    names = [("psi_rate_d", r"$\dot\psi_d$ (rad/s)"), ("f1_d", "$f_1$ (m/s²)"),
             ("f2_d", "$f_2$ (m/s²)"), ("f3_d", "$f_3$ (m/s²)")]
    fig, axes = time_axes(4, "Outer-loop control inputs (thesis Fig. 3.8c)", 1.6)
    for ax, (name, label) in zip(axes, names):
        shade_phases(ax, log)
        ax.plot(log["t"], log[name], color="tab:blue", label=label.split(" (")[0])
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
        ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    return fig


def plot_attitude(log, ctx):
    t = log["t"]
    rows = [("phi_d", "roll", "roll_max", r"roll $\phi$"),
            ("theta_d", "pitch", "pitch_max", r"pitch $\theta$"),
            ("psi_d", "yaw", None, r"yaw $\psi$")]
    fig, axes = time_axes(3, "Attitude set-points vs actual attitude (thesis Fig. 3.8d, 3.14a)")
    for ax, (desired, actual, bound, label) in zip(axes, rows):
        shade_phases(ax, log)
        ax.plot(t, unwrap(log[desired]), color="tab:red", ls="--", label="set-point")
        ax.plot(t, unwrap(log[actual]), color="tab:blue", label="actual")
        b = col(log, bound) if bound else None
        if b is not None:
            ax.plot(t, b, color="k", lw=0.8, ls=":", label="bound ±")
            ax.plot(t, -b, color="k", lw=0.8, ls=":")
        ax.set_ylabel(f"{label} (rad)")
        ax.grid(alpha=0.3)
        ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    return fig


def unwrap(angle):
    """Angles without 2π jumps (NaN entries kept), so a yaw near ±π plots as one curve."""
    out = angle.copy()
    ok = np.isfinite(angle)
    out[ok] = np.unwrap(angle[ok])
    return out


def plot_image_points(log, ctx):
    W, H = ctx["width"], ctx["height"]
    fig, ax = plt.subplots(figsize=(7, 7 * H / W + 0.6))
    ax.add_patch(plt.Rectangle((-0.5, -0.5), W, H, fill=False, color="k", lw=1.5,
                               label=f"FOV boundary ({W}×{H} px)"))
    for k in range(4):
        c = POINT_COLOURS[k]
        _image_track(ax, log.get(f"pt{k + 1}_col"), log.get(f"pt{k + 1}_row"), c, "-",
                     f"point {k + 1} real image")
        vu, vn = log.get(f"vp{k + 1}_u"), log.get(f"vp{k + 1}_n")
        if vu is not None and vn is not None:
            _image_track(ax, ctx["c_col"] + vu / ctx["pixel_w"], ctx["c_row"] + vn / ctx["pixel_h"],
                         c, ":", f"point {k + 1} virtual plane")
    ax.plot([], [], "ko", mfc="none", label="start")
    ax.plot([], [], "k.", label="end")
    ax.set_xlabel("column (px)")
    ax.set_ylabel("row (px)")
    ax.set_aspect("equal")
    margin = 0.05 * max(W, H)
    ax.set_xlim(-margin, W + margin)
    ax.set_ylim(H + margin, -margin)  # image axes: origin top-left
    ax.set_title("Point trajectories: real image (solid), virtual plane (dotted)\n"
                 "(thesis Fig. 3.9, 3.10, 3.13, 4.12)")
    ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1), fontsize=8)
    fig.tight_layout()
    return fig


def _image_track(ax, u, v, colour, style, label):
    if u is None or v is None:
        return
    ok = np.flatnonzero(np.isfinite(u) & np.isfinite(v))
    if not ok.size:
        return
    ax.plot(u, v, color=colour, ls=style, lw=1.2, label=label)
    ax.plot(u[ok[0]], v[ok[0]], "o", mfc="none", mec=colour, ms=7)
    ax.plot(u[ok[-1]], v[ok[-1]], ".", color=colour, ms=9)


def plot_observer(log, ctx):
    fig, axes = time_axes(3, "High-gain observer: estimated vs true velocity in V "
                             "(thesis Fig. 3.6, 3.7)")
    for i, ax in enumerate(axes):
        shade_phases(ax, log)
        ax.plot(log["t"], log[f"v{i + 1}"], color="tab:blue", label=f"true $v_{i + 1}$")
        ax.plot(log["t"], log[f"v{i + 1}_hat"], color="tab:red", ls="--",
                label=f"estimate $\\hat v_{i + 1}$")
        ax.set_ylabel(f"$v_{i + 1}$ (m/s)")
        ax.grid(alpha=0.3)
        ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    return fig


def plot_scaling_factor(log, ctx):
    t = log["t"]
    fig, (a1, a2) = time_axes(2, "Roll/pitch constraint adjustment law (thesis Fig. 3.11)")
    shade_phases(a1, log)
    a1.plot(t, log["scaling_factor"], color="tab:purple", label="scaling factor SF")
    a1.set_ylabel("SF (–)")
    shade_phases(a2, log)
    for name, c, label in (("roll_max", "tab:blue", r"$\phi_{max}$"),
                           ("pitch_max", "tab:orange", r"$\theta_{max}$")):
        if col(log, name) is not None:
            a2.plot(t, log[name], color=c, label=f"bound {label}")
    a2.plot(t, np.abs(log["phi_d"]), color="tab:blue", lw=0.8, ls="--", label=r"$|\phi_d|$")
    a2.plot(t, np.abs(log["theta_d"]), color="tab:orange", lw=0.8, ls="--", label=r"$|\theta_d|$")
    a2.set_ylabel("angle (rad)")
    for ax in (a1, a2):
        ax.grid(alpha=0.3)
        ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    return fig


def plot_status(log, ctx):
    t = log["t"]
    fig, ax = plt.subplots(figsize=(9, 3.2))
    rows = [("extraction status", log["status"], STATUS_COLOURS),
            ("controller", log["controller"], _controller_colours(log["controller"]))]
    handles = {}
    for y, (name, labels, colours) in enumerate(rows):
        for lab, t0, t1 in spans(t, labels):
            handles[lab] = ax.barh(y, t1 - t0, left=t0, height=0.6, color=colours[lab],
                                   label=lab)
    lost = lost_mask(log)
    failed = log.get("solver_failed")
    yticks = [r[0] for r in rows]
    ax.vlines(t[lost], 1.7, 2.3, color="#cc0000", lw=1, label="target lost")
    yticks.append(f"target lost ({int(lost.sum())})")
    if failed is not None and np.nansum(failed) > 0:
        f = failed > 0.5
        ax.vlines(t[f], 2.7, 3.3, color="k", lw=1, label="solver failed")
        yticks.append(f"solver failed ({int(f.sum())})")
    ax.set_yticks(range(len(yticks)), yticks)
    ax.set_ylim(-0.6, len(yticks) - 0.4)
    ax.set_xlabel("time t (s)")
    ax.set_title("Extraction status and active controller")
    h, lab = ax.get_legend_handles_labels()
    unique = dict(zip(lab, h))
    ax.legend(unique.values(), unique.keys(), loc="upper left", bbox_to_anchor=(1.01, 1),
              fontsize=8)
    fig.tight_layout()
    return fig


def _controller_colours(modes):
    palette = plt.get_cmap("tab10").colors
    colours = dict(PHASE_COLOURS)
    servo = sorted(set(modes) - set(NON_SERVO_MODES))
    colours.update({m: palette[i % len(palette)] for i, m in enumerate(servo)})
    return colours


# ---- Driver ----------------------------------------------------------------------------------

def camera_context(scenario):
    """Camera and target geometry from scenario.yaml (thesis defaults when absent)."""
    g = scenario.get
    W = int(g("camera.width", 2800))
    H = int(g("camera.height", 2800))
    pixel_w = float(g("camera.pixel_size_m", 1.4e-6))
    pixel_h = float(g("camera.pixel_height_m", 0) or 0) or pixel_w
    return {
        "camera": bool(g("camera.enabled", True)),
        "width": W, "height": H, "pixel_w": pixel_w, "pixel_h": pixel_h,
        "focal_length": float(g("camera.focal_length_m", 2.8e-3)),
        # Principal point (index coordinates): the centre plus the scenario's offset.
        "c_col": (W - 1) / 2 + float(g("camera.principal_offset_col_px", 0)),
        "c_row": (H - 1) / 2 + float(g("camera.principal_offset_row_px", 0)),
        "board_size": g("target.board_size_m", [0.8, 0.6]),
        "disc_radius": float(g("target.disc_radius_m", 0.05)),
        "disc_centres": g("target.disc_centres_ned",
                          [[0.25, 0.2], [-0.25, 0.2], [-0.25, -0.2], [0.25, -0.2]]),
    }


def figure_plan(log, ctx):
    """[(file name, plot function, reason to skip or None)] in the order they are written."""
    def need(*names):
        absent = [n for n in names if col(log, n) is None]
        return f"no data in column(s) {', '.join(absent)}" if absent else None

    points = [f"pt{k}_{a}" for k in range(1, 5) for a in ("col", "row")]
    image_skip = "the run has no camera" if not ctx["camera"] else (
        None if any(col(log, n) is not None for n in points) else "no extracted image points")
    return [
        ("features.png", plot_features, need("s1", "s2", "s3", "s4")),
        ("trajectory_3d.png", plot_trajectory, None),
        ("inputs.png", plot_inputs, need("psi_rate_d", "f1_d", "f2_d", "f3_d")),
        ("attitude.png", plot_attitude, None),
        ("image_points.png", plot_image_points, image_skip),
        ("observer.png", plot_observer, need("v1", "v2", "v3", "v1_hat", "v2_hat", "v3_hat")),
        ("scaling_factor.png", plot_scaling_factor,
         need("scaling_factor") and "the adjustment law is off (no finite scaling_factor)"),
        ("status.png", plot_status, None),
    ]


def write_figures(log, ctx, out_dir, dpi):
    os.makedirs(out_dir, exist_ok=True)
    written = []
    plt.rcParams.update({"font.size": 9, "svg.hashsalt": "ibvs", "path.simplify": True})
    for name, plot, skip in figure_plan(log, ctx):
        if skip:
            print(f"note: skipping {name}: {skip}")
            continue
        save(plot(log, ctx), out_dir, name, dpi, written)
    return written


def main(argv=None):
    parser = argparse.ArgumentParser(
        description="Plot an `ibvs run` output folder (thesis Fig. 3.6-3.14 analogues).")
    parser.add_argument("run_dir", metavar="RUN_DIR", help="folder with log.csv, scenario.yaml")
    parser.add_argument("--out", help="output folder (default RUN_DIR/plots)")
    parser.add_argument("--dpi", type=int, default=110, help="PNG resolution (default 110)")
    parser.add_argument("--summary", action="store_true",
                        help="print numbers computed from the log (metrics.json definitions)")
    parser.add_argument("--no-plots", action="store_true", help="write no figures")
    args = parser.parse_args(argv)

    try:
        log = read_log(os.path.join(args.run_dir, "log.csv"))
        ctx = camera_context(read_scenario(os.path.join(args.run_dir, "scenario.yaml")))
    except InputError as e:
        print(f"plot_run.py: error: {e}", file=sys.stderr)
        return 2
    if not args.no_plots:
        written = write_figures(log, ctx, args.out or os.path.join(args.run_dir, "plots"),
                                args.dpi)
        print("wrote:")
        for path in written:
            print(f"  {path}")
    if args.summary:
        print_summary(summary(log))
    return 0


if __name__ == "__main__":
    sys.exit(main())
