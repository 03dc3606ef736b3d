#!/usr/bin/python3
"""scripts/latency_report.py on fabricated batch folders (no simulation): factor detection and
ordering, success counts with the Wilson interval, median / p90 settle times, the tolerable
value per controller and estimator, outcome counts, the observer error from run folders,
determinism and bad input.

    test_latency_report.py WORK_DIR

Folder "latency" (camera.latency_frames 0, 1, 2 x controller.type nmpc, empc x estimator
high_gain, ekf x 10 samples, in the sweep's order): successes out of 10 per latency

    nmpc high_gain  10  9  6   -> tolerable 1
    nmpc ekf        10 10  9   -> tolerable 2
    empc high_gain   8  9 10   -> none (+ 1, 2 also pass)
    empc ekf        10  7  9   -> 0 (+ 2 also passes); its first failure at latency 1 is a
                                  failed run (no metrics.json): a failure all the same

The first 10 − k samples of a cell fail (crashed, not_settled, target_lost, in turn); sample j
that succeeds settles at 4 + 0.5 j + latency s, so nmpc high_gain at latency 1 (j = 1..9) has
median 4 + 2.5 + 1 = 7.5 s and p90 (numpy linear, index 0.9 · 8 = 7.2) 9.0 + 0.2 · 0.5 = 9.1 s.
Wilson (z = 1.959964): 10/10 -> [72.2, 100.0]; 9/10 -> [59.6, 98.2]. runs/<id>/metrics.json
holds observer_error_rms_mps = 0.01 (latency + 1) for high_gain, 0.005 for ekf.

Folder "rate" (controller.delay.loop_rate_hz, rows written 10, 33, 1.8; one estimator, no
controller.type, no run folders): successes 33: 10/10, 10: 9/10, 1.8: 5/9 plus one run with an
unknown outcome -> values ordered 33, 10, 1.8 (a lower rate is harsher), tolerable 10.
"""

import json
import os
import shutil
import subprocess
import sys
import unittest

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", ".."))
SCRIPTS = os.path.join(ROOT, "scripts")
sys.path.insert(0, SCRIPTS)
import plot_batch  # noqa: E402
from report_test_util import is_png  # noqa: E402

WORK = None
METRICS = ["status", "converged", "convergence_time_s", "final_position_error_m",
           "final_yaw_error_rad", "min_fov_margin_px", "frames_target_lost", "solver_failures",
           "outcome", "success", "impacts", "min_altitude_m", "max_speed_mps",
           "time_target_lost_s", "reacquisitions", "settle_time_s"]
FAILURES = ("crashed", "not_settled", "target_lost")
LATENCY_SUCCESS = {("nmpc", "high_gain"): (10, 9, 6), ("nmpc", "ekf"): (10, 10, 9),
                   ("empc", "high_gain"): (8, 9, 10), ("empc", "ekf"): (10, 7, 9)}


def quote(v):
    text = "" if v is None else str(v)
    return '"' + text + '"' if "," in text else text


def metric_cells(outcome, settle):
    """The metric columns of one run: outcome '' = unknown, 'failed' = no metrics.json."""
    if outcome == "failed":
        return ["failed"] + [""] * (len(METRICS) - 1)
    ok = outcome in ("converged", "settled")
    success = "" if outcome == "" else ("true" if ok else "false")
    return ["completed", "true" if outcome == "converged" else "false",
            settle if outcome == "converged" else "", 0.01 if ok else 0.8, 0.0, 40.0,
            5 if outcome == "target_lost" else 0, 0, outcome, success,
            1 if outcome == "crashed" else 0, 0.9, 1.2, 0, 0, settle if ok else ""]


def write_batch(path, keys, rows, run_metrics=None):
    """rows: [(values list for keys, outcome, settle)]; run_metrics: {id: metrics.json dict}."""
    os.makedirs(path)
    lines = [",".join(["id"] + keys + METRICS)]
    ids = []
    for i, (values, outcome, settle) in enumerate(rows):
        rid = f"r{i:04d}"
        ids.append(rid)
        lines.append(",".join(quote(v) for v in [rid] + values + metric_cells(outcome, settle)))
    with open(os.path.join(path, "summary.csv"), "w") as f:
        f.write("\n".join(lines) + "\n")
    with open(os.path.join(path, "batch.json"), "w") as f:
        json.dump({"format": 1, "base": os.path.join(ROOT, "scenarios", "thesis", "nmpc.yaml"),
                   "shard": "0/1", "varying_keys": keys,
                   "runs": [{"id": rid, "overrides": []} for rid in ids]}, f, indent=2)
    for rid, m in (run_metrics or {}).items():
        os.makedirs(os.path.join(path, "runs", rid))
        with open(os.path.join(path, "runs", rid, "metrics.json"), "w") as f:
            json.dump(m, f)


def latency_rows():
    rows, rms = [], {}
    for lat in range(3):
        for c in ("nmpc", "empc"):
            for e in ("high_gain", "ekf"):
                k = LATENCY_SUCCESS[(c, e)][lat]
                for j in range(10):
                    pos = f"[{0.1 * j:.1f}, 0, -2.5]"
                    if j < 10 - k:
                        outcome = FAILURES[j % 3]
                        if (c, e, lat, j) == ("empc", "ekf", 1, 0):
                            outcome = "failed"
                        settle = None
                    else:
                        outcome = "converged" if j % 2 else "settled"
                        settle = 4 + 0.5 * j + lat
                    rid = f"r{len(rows):04d}"
                    if outcome != "failed":
                        rms[rid] = {"observer_error_rms_mps":
                                    0.01 * (lat + 1) if e == "high_gain" else 0.005}
                    rows.append(([lat, c, e, pos, 100000 + j], outcome, settle))
    return rows, rms


def rate_rows():
    rows = []
    for rate, k in ((10, 9), (33, 10), (1.8, 5)):
        for j in range(10):
            if j < 10 - k:
                outcome = "" if (rate, j) == (1.8, 0) else FAILURES[j % 3]
                settle = None
            else:
                outcome, settle = "settled", 6.0
            rows.append(([rate, "high_gain", 200000 + j], outcome, settle))
    return rows


def run_report(out_md, *args):
    return subprocess.run([sys.executable, os.path.join(SCRIPTS, "latency_report.py"), out_md,
                           *args], capture_output=True, text=True)


class LatencyReport(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        shutil.rmtree(WORK, ignore_errors=True)
        cls.lat = os.path.join(WORK, "latency")
        cls.rate = os.path.join(WORK, "rate")
        rows, rms = latency_rows()
        write_batch(cls.lat, ["camera.latency_frames", "controller.type", "estimator",
                              "initial.position_ned", "seed"], rows, rms)
        write_batch(cls.rate, ["controller.delay.loop_rate_hz", "estimator", "seed"],
                    rate_rows())
        cls.md = os.path.join(WORK, "rep", "report.md")
        cls.proc = run_report(cls.md, cls.lat, cls.rate)
        with open(cls.md) as f:
            cls.text = f.read()
        parts = cls.text.split("\n## Factor ")
        cls.sections = {p.split("`")[1]: p for p in parts[1:]}

    def row(self, section, table_head, label, width=1):
        """Cells of the row whose first `width` cells are `label` in the table under the
        heading (or header row) starting with table_head, in the given factor's section."""
        lines = self.sections[section].splitlines()
        start = next(i for i, ln in enumerate(lines) if ln.startswith(table_head))
        while not lines[start].startswith("|"):
            start += 1
        for ln in lines[start + 2:]:
            if not ln.startswith("|"):
                break
            cells = [c.strip() for c in ln.strip("|").split("|")]
            if cells[:width] == (list(label) if width > 1 else [label]):
                return cells
        self.fail(f"no row {label} under {table_head} in {section}")

    def test_exit_code_sections_and_figures(self):
        self.assertEqual(self.proc.returncode, 0, self.proc.stderr)
        self.assertEqual(sorted(self.sections),
                         ["camera.latency_frames", "controller.delay.loop_rate_hz"])
        for f in self.sections:
            for kind in ("success", "settle"):
                png = os.path.join(WORK, "rep", f"report_{f}_{kind}.png")
                self.assertTrue(is_png(png), png)
                self.assertIn(f"(report_{f}_{kind}.png)", self.text)
        self.assertIn("(120 runs)", self.sections["camera.latency_frames"])
        self.assertIn("Values from the mildest to the harshest: 0, 1, 2.",
                      self.sections["camera.latency_frames"])

    def test_wilson_reference(self):
        lo, hi = plot_batch.wilson(9, 10)
        self.assertAlmostEqual(lo, 0.5958, places=4)
        self.assertAlmostEqual(hi, 0.9821, places=4)
        self.assertAlmostEqual(plot_batch.wilson(10, 10)[0], 0.7225, places=4)

    def test_success_table_cells(self):
        s, head = "camera.latency_frames", "### controller.type = nmpc"
        self.assertEqual(self.row(s, head, "0"),
                         ["0", "100.0 % [72.2–100.0] · 6.25 s", "100.0 % [72.2–100.0] · 6.25 s"])
        self.assertEqual(self.row(s, head, "1")[1], "90.0 % [59.6–98.2] · 7.50 s")
        # nmpc high_gain, latency 2: samples 4..9 succeed, settle 8, 8.5, ..., 10.5 -> 9.25.
        lo, hi = plot_batch.wilson(6, 10)
        self.assertEqual(self.row(s, head, "2")[1],
                         f"60.0 % [{100 * lo:.1f}–{100 * hi:.1f}] · 9.25 s")
        # empc ekf, latency 1: 7/10 (its failed run counts), samples 3..9 settle 6.5..9.5 -> 8.
        empc = self.row(s, "### controller.type = empc", "1")
        self.assertEqual(empc[2], "70.0 % [39.7–89.2] · 8.00 s")
        self.assertEqual(empc[1], "90.0 % [59.6–98.2] · 7.50 s")

    def test_tolerable_values(self):
        s = "camera.latency_frames"
        self.assertEqual(self.row(s, "### Tolerable", "nmpc"), ["nmpc", "1", "2"])
        self.assertEqual(self.row(s, "### Tolerable", "empc"),
                         ["empc", "none (+ 1, 2 also pass)", "0 (+ 2 also passes)"])
        for line in ("- tolerable camera.latency_frames: controller.type=nmpc, "
                     "estimator=high_gain: 1",
                     "- tolerable camera.latency_frames: controller.type=nmpc, estimator=ekf: 2"):
            self.assertIn(line + "\n", self.sections[s])
        # A lower loop rate is harsher: 33 (10/10), 10 (9/10) pass, 1.8 (5/9) does not.
        r = "controller.delay.loop_rate_hz"
        self.assertIn("Values from the mildest to the harshest: 33, 10, 1.8.", self.sections[r])
        self.assertEqual(self.row(r, "### Tolerable", "all"), ["all", "10"])

    def test_settle_quantiles(self):
        s = "camera.latency_frames"
        cells = self.row(s, "### Settle time", ("nmpc", "high_gain"), width=2)
        self.assertEqual(cells[2:], ["6.25 / 8.05", "7.50 / 9.10", "9.25 / 10.25"])

    def test_outcome_counts(self):
        s = "camera.latency_frames"
        head = next(ln for ln in self.sections[s].splitlines()
                    if ln.startswith("| controller.type | estimator | camera.latency_frames"))
        cols = [c.strip() for c in head.strip("|").split("|")]
        self.assertEqual(cols[3:], ["success", "converged", "settled", "not_settled",
                                    "target_lost", "crashed", "failed"])
        # empc ekf latency 1: 7 successes (j = 3..9: 4 converged, 3 settled); failures j = 0
        # failed, 1 not_settled, 2 target_lost.
        cells = self.row(s, "### Outcomes", ("empc", "ekf", "1"), width=3)
        self.assertEqual(cells[3:], ["7/10", "4", "3", "1", "1", "0", "1"])
        cells = self.row(s, "### Outcomes", ("nmpc", "high_gain", "2"), width=3)
        self.assertEqual(cells[3:], ["6/10", "3", "3", "1", "1", "2", "0"])
        # The unknown run of the rate folder is left out of 1.8's rate and stated.
        r = "controller.delay.loop_rate_hz"
        self.assertEqual(self.row(r, "### Outcomes", ("all", "high_gain", "1.8"), width=3)[3],
                         "5/9")
        self.assertIn("1 run(s) with an unknown success are left out", self.sections[r])

    def test_observer_error_from_run_folders(self):
        s = "camera.latency_frames"
        cells = self.row(s, "### Observer velocity error", ("nmpc", "high_gain"), width=2)
        self.assertEqual(cells[2:], ["0.010", "0.020", "0.030"])
        cells = self.row(s, "### Observer velocity error", ("empc", "ekf"), width=2)
        self.assertEqual(cells[2:], ["0.005", "0.005", "0.005"])
        self.assertNotIn("Observer velocity error", self.sections["controller.delay.loop_rate_hz"])

    def test_deterministic(self):
        md2 = os.path.join(WORK, "rep2", "report.md")
        proc = run_report(md2, self.lat, self.rate)
        self.assertEqual(proc.returncode, 0, proc.stderr)
        with open(md2) as f:
            self.assertEqual(f.read(), self.text)
        for name in ("camera.latency_frames_success", "controller.delay.loop_rate_hz_settle"):
            with open(os.path.join(WORK, "rep", f"report_{name}.png"), "rb") as a, \
                    open(os.path.join(WORK, "rep2", f"report_{name}.png"), "rb") as b:
                self.assertEqual(a.read(), b.read(), name)

    def test_explicit_factor_and_bad_input(self):
        md = os.path.join(WORK, "rep3", "r.md")
        proc = run_report(md, self.lat, "--factor", "camera.latency_frames")
        self.assertEqual(proc.returncode, 0, proc.stderr)
        proc = run_report(md, self.lat, "--factor", "camera.drop_probability")
        self.assertEqual(proc.returncode, 2)
        self.assertIn("'camera.drop_probability' is not a swept key", proc.stderr)
        proc = run_report(md, os.path.join(WORK, "nowhere"))
        self.assertEqual(proc.returncode, 2)
        self.assertIn("no such folder", proc.stderr)
        # Two candidate keys with as many values: ambiguous without --factor.
        tie = os.path.join(WORK, "tie")
        write_batch(tie, ["a", "b"], [([i, 10 + i], "settled", 5.0) for i in range(3)])
        proc = run_report(md, tie)
        self.assertEqual(proc.returncode, 2)
        self.assertIn("give --factor", proc.stderr)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: test_latency_report.py WORK_DIR")
    WORK = os.path.abspath(sys.argv.pop(1))
    unittest.main(verbosity=2)
