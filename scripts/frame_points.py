#!/usr/bin/python3
"""One camera frame of a run with its detected and its true points.

    scripts/frame_points.py RUN_DIR [--t SECONDS] [--out PNG] [--dpi N]

RUN_DIR is the folder of an `ibvs run ... --frames` (frames/NNNNNN.png, log.csv,
scenario.yaml). Draws the frame of the outer step nearest to --t (default 0; among the steps
whose frame was written, every output.frames_every-th) with the points the extractor reported
(log.csv pt1..pt4: green circles, orange where the homography completed them) and the true
projections of the disc centres in that frame (tp1..tp4: red crosses), full frame on the left,
the board enlarged on the right. Writes RUN_DIR/plots/frame_points.png unless --out is given.
Exit 2 on an unreadable run folder (the message names the file).
"""
import argparse
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.image as mpimg  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import yaml  # noqa: E402

import ibvs_data  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run_dir")
    ap.add_argument("--t", type=float, default=0.0, help="simulated time of the frame, s")
    ap.add_argument("--out", help="PNG to write (default RUN_DIR/plots/frame_points.png)")
    ap.add_argument("--dpi", type=int, default=100)
    a = ap.parse_args()
    header, rows = ibvs_data.read_csv(os.path.join(a.run_dir, "log.csv"),
                                      required=["t", "status", "pt1_col", "tp1_col"])
    col = {name: i for i, name in enumerate(header)}
    with open(os.path.join(a.run_dir, "scenario.yaml")) as f:
        every = int(((yaml.safe_load(f) or {}).get("output") or {}).get("frames_every", 1))
    steps = [k for k in range(0, len(rows), every)
             if os.path.isfile(os.path.join(a.run_dir, "frames", f"{k // every:06d}.png"))]
    if not steps:
        raise ibvs_data.InputError(f"{a.run_dir}/frames: no frames (run with --frames)")
    k = min(steps, key=lambda s: abs(ibvs_data.to_float(rows[s][col["t"]]) - a.t))
    row = rows[k]
    image = mpimg.imread(os.path.join(a.run_dir, "frames", f"{k // every:06d}.png"))

    def points(prefix):
        return [(ibvs_data.to_float(row[col[f"{prefix}{i}_col"]]),
                 ibvs_data.to_float(row[col[f"{prefix}{i}_row"]])) for i in range(1, 5)]

    found, true = points("pt"), points("tp")
    colour = "orange" if row[col["status"]] == "completed" else "lime"
    fig, axes = plt.subplots(1, 2, figsize=(10, 5.4))
    finite = [p for p in found + true if all(map(math.isfinite, p))]
    for ax, zoom in zip(axes, (False, True)):
        ax.imshow(image, cmap="gray", vmin=0, vmax=1 if image.max() <= 1 else 255)
        ax.plot(*zip(*found), "o", mfc="none", mec=colour, ms=12 if zoom else 6,
                label="detected (log.csv pt1..pt4)") if finite else None
        ax.plot(*zip(*true), "x", color="red", ms=10 if zoom else 5,
                label="true projection (tp1..tp4)")
        if zoom and finite:
            cs, rs = [p[0] for p in finite], [p[1] for p in finite]
            pad = 0.35 * max(max(cs) - min(cs), max(rs) - min(rs)) + 10
            ax.set_xlim(min(cs) - pad, max(cs) + pad)
            ax.set_ylim(max(rs) + pad, min(rs) - pad)
        ax.set_xticks([])
        ax.set_yticks([])
    h, w = image.shape[:2]
    axes[0].set_title(f"t = {ibvs_data.to_float(row[col['t']]):.2f} s, {w} x {h} px, "
                      f"status {row[col['status']]}")
    axes[1].set_title("the board, enlarged")
    axes[1].legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    out = a.out or os.path.join(a.run_dir, "plots", "frame_points.png")
    os.makedirs(os.path.dirname(os.path.abspath(out)), exist_ok=True)
    fig.savefig(out, dpi=a.dpi)
    print(out)


if __name__ == "__main__":
    try:
        main()
    except (ibvs_data.InputError, OSError, yaml.YAMLError) as e:
        print(f"frame_points.py: {e}", file=sys.stderr)
        sys.exit(2)
