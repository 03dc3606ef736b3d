#!/usr/bin/python3
"""scripts/mc_report.py on fabricated batch folders (no simulation): the Wilson interval, the
outcome counts and rates, the paired table, the failure gallery's ranking and re-run commands,
unknown outcomes, determinism and bad input.

    test_mc_report.py WORK_DIR

Two controllers ("nmpc", "empc") ran the same 8 samples (initial.position_ned, seed):

    id     nmpc                          empc
    r0000  converged (time lost 0.2 s)   converged
    r0001  settled                       crashed
    r0002  crashed, e 0.5                converged
    r0003  crashed, e 2.0 (stop_reason)  failed (no metrics.json)
    r0004  flyaway, e 3.0, 3 frames lost outcome empty (unknown)
    r0005  target_lost, e 1.0            not_settled
    r0006  not_settled, e 0.2            settled
    r0007  landed                        converged

Wilson score interval (z = 1.959964, z² = 3.841459) for nmpc, k = 3 of n = 8, p = 0.375:
    denominator 1 + z²/n = 1.480182
    centre (p + z²/2n) / 1.480182 = (0.375 + 0.240091) / 1.480182 = 0.415551
    half z / 1.480182 · sqrt(p(1 − p)/n + z²/4n²) = 1.324137 · sqrt(0.029297 + 0.015006)
         = 1.324137 · 0.210482 = 0.278707
    interval [0.136844, 0.694258] → "37.5 % [13.7, 69.4]".
empc: r0004 unknown is left out, r0003 (failed) counts as a failure: k = 4 of n = 7.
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
HEADER = ["id", "initial.position_ned", "seed", "status", "converged", "convergence_time_s",
          "final_position_error_m", "final_yaw_error_rad", "min_fov_margin_px",
          "frames_target_lost", "solver_failures", "outcome", "success", "impacts",
          "min_altitude_m", "max_speed_mps", "time_target_lost_s", "reacquisitions",
          "settle_time_s"]
POSITIONS = ["[0.5, -0.25, -2]", "[1.2, 0.3, -3.1]", "[-0.4, 0.9, -1.6]", "[2.1, -1.4, -3.4]",
             "[0.1, 0.1, -2.2]", "[-1.8, -0.6, -2.9]", "[0.7, 1.9, -3.3]", "[-0.2, -0.3, -1.9]"]
SEEDS = [111111, 222222, 333333, 444444, 555555, 666666, 777777, 888888]

# (status, outcome, success, final error, frames lost, time lost, reacquisitions, settle, impacts)
NMPC = [("completed", "converged", "true", 0.01, 0, 0.2, 1, 5.0, 0),
        ("completed", "settled", "true", 0.03, 0, 0, 0, 7.0, 0),
        ("completed", "crashed", "false", 0.5, 0, 0, 0, None, 1),
        ("completed", "crashed", "false", 2.0, 0, 0, 0, None, 3),
        ("completed", "flyaway", "false", 3.0, 3, 0.1, 1, None, 0),
        ("completed", "target_lost", "false", 1.0, 40, 1.3, 0, None, 0),
        ("completed", "not_settled", "false", 0.2, 0, 0, 0, None, 0),
        ("completed", "landed", "true", 0.02, 0, 0, 0, 9.0, 0)]
EMPC = [("completed", "converged", "true", 0.01, 0, 0, 0, 6.0, 0),
        ("completed", "crashed", "false", 1.5, 0, 0, 0, None, 2),
        ("completed", "converged", "true", 0.02, 0, 0, 0, 8.0, 0),
        ("failed", "", "", None, None, None, None, None, None),
        ("completed", "", "", 0.4, 0, None, None, None, None),
        ("completed", "not_settled", "false", 0.3, 0, 0, 0, None, 0),
        ("completed", "settled", "true", 0.05, 0, 0, 0, 12.0, 0),
        ("completed", "converged", "true", 0.01, 0, 0, 0, 10.0, 0)]


def cell(v):
    if v is None:
        return ""
    text = str(v)
    return '"' + text + '"' if "," in text else text


def write_batch(path, rows, base):
    os.makedirs(path)
    lines = [",".join(HEADER)]
    for i, (status, outcome, success, e, frames, tlost, reacq, settle, impacts) in enumerate(rows):
        rid = f"r{i:04d}"
        done = status != "failed"
        conv = ("true" if outcome == "converged" else "false") if done else ""
        vals = [rid, POSITIONS[i], SEEDS[i], status, conv, settle if conv == "true" else None, e,
                0.0 if done else None, 50.0 if done else None, frames, 0 if done else None,
                outcome, success, impacts, 0.9 if done else None, 1.1 if done else None, tlost,
                reacq, settle]
        lines.append(",".join(cell(v) for v in vals))
    with open(os.path.join(path, "summary.csv"), "w") as f:
        f.write("\n".join(lines) + "\n")
    manifest = {"format": 1, "base": base, "shard": "0/1",
                "varying_keys": ["initial.position_ned", "seed"],
                "runs": [{"id": f"r{i:04d}",
                          "overrides": ["duration_s=20", f"initial.position_ned={POSITIONS[i]}",
                                        f"seed={SEEDS[i]}"]} for i in range(len(rows))]}
    with open(os.path.join(path, "batch.json"), "w") as f:
        json.dump(manifest, f, indent=2)


def run_report(out_md, *dirs):
    return subprocess.run([sys.executable, os.path.join(SCRIPTS, "mc_report.py"), out_md, *dirs],
                          capture_output=True, text=True)


class McReport(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        shutil.rmtree(WORK, ignore_errors=True)
        cls.nmpc = os.path.join(WORK, "nmpc")
        cls.empc = os.path.join(WORK, "empc")
        write_batch(cls.nmpc, NMPC, os.path.join(ROOT, "scenarios", "thesis", "nmpc.yaml"))
        write_batch(cls.empc, EMPC, os.path.join(ROOT, "scenarios", "thesis", "empc.yaml"))
        # A run folder with metrics.json only (no log.csv): stop_reason, no plots.
        os.makedirs(os.path.join(cls.nmpc, "runs", "r0003"))
        with open(os.path.join(cls.nmpc, "runs", "r0003", "metrics.json"), "w") as f:
            json.dump({"stop_reason": "crash: ground contact at t=1.23 s"}, f)
        cls.md = os.path.join(WORK, "rep", "report.md")
        cls.proc = run_report(cls.md, cls.nmpc, cls.empc)
        with open(cls.md) as f:
            cls.text = f.read()
        cls.lines = cls.text.splitlines()

    def row(self, table_head, label):
        """Cells of the row of `label` in the table whose header starts with table_head."""
        start = next(i for i, ln in enumerate(self.lines) if ln.startswith(table_head))
        for ln in self.lines[start + 2:]:
            if not ln.startswith("|"):
                break
            cells = [c.strip() for c in ln.strip("|").split("|")]
            if cells[0] == label:
                return cells
        self.fail(f"no row {label} under {table_head}")

    def test_exit_code_and_files(self):
        self.assertEqual(self.proc.returncode, 0, self.proc.stderr)
        for name in ("success_rate", "outcomes", "settle_time", "final_position_error",
                     "fov_margin", "success_map"):
            png = os.path.join(WORK, "rep", f"report_{name}.png")
            self.assertTrue(is_png(png), png)
            self.assertIn(f"(report_{name}.png)", self.text)

    def test_wilson_interval(self):
        lo, hi = plot_batch.wilson(3, 8)
        self.assertAlmostEqual(lo, 0.136844, places=6)
        self.assertAlmostEqual(hi, 0.694258, places=6)
        self.assertEqual(self.row("| controller | runs | success", "nmpc")[2:4],
                         ["3/8", "37.5 % [13.7, 69.4]"])
        lo, hi = plot_batch.wilson(4, 7)
        self.assertEqual(self.row("| controller | runs | success", "empc")[2:4],
                         ["4/7", f"57.1 % [{100 * lo:.1f}, {100 * hi:.1f}]"])

    def test_outcome_counts(self):
        # converged settled landed no_servoing not_settled target_lost crashed flyaway numerical_error
        # failed unknown
        self.assertEqual(self.row("| controller | runs | success", "nmpc")[4:],
                         ["1", "1", "1", "0", "1", "1", "2", "1", "0", "0", "0"])
        self.assertEqual(self.row("| controller | runs | success", "empc")[4:],
                         ["3", "1", "0", "0", "1", "0", "1", "0", "0", "1", "1"])
        self.assertIn("**1 run(s) have no outcome**", self.text)

    def test_rates_and_times(self):
        cells = self.row("| controller | crash rate", "nmpc")
        self.assertEqual(cells[1], "25.0 %")   # 2 crashed of 8
        self.assertEqual(cells[2], "12.5 %")   # 1 target_lost of 8
        # Lost: r0000 (time only), r0004, r0005; re-acquired r0000, r0004.
        self.assertEqual(cells[3], "2/3 (66.7 %; lost: 3)")
        self.assertEqual(cells[4], "7.00 / 8.60")  # settle 5, 7, 9: median, p90
        # Frames lost 0 0 0 0 3 40 0 0: p90 at rank 6.3 of the sorted list = 3 + 0.3 · 37 = 14.1.
        self.assertEqual(cells[5], "0 / 14 / 40")

    def test_paired_table(self):
        self.assertIn("Over the 7 samples every controller ran with a known outcome (8 shared",
                      self.text)
        expect = {"all": "2", "none": "2", "nmpc alone": "1", "empc alone": "2",
                  "all but nmpc": "2", "all but empc": "1"}
        for label, n in expect.items():
            self.assertEqual(self.row("| success with |", label)[1], n, label)

    def test_gallery_ranking_and_rerun(self):
        start = self.lines.index("### nmpc", self.lines.index("## Failure gallery"))
        entries = [ln for ln in self.lines[start:self.lines.index("### empc", start)]
                   if ln[:1].isdigit()]
        ids = [ln.split("**")[1] for ln in entries]
        # crashed (e 2.0, then 0.5) > flyaway > target_lost > not_settled.
        self.assertEqual(ids, ["r0003", "r0002", "r0004", "r0005", "r0006"])
        self.assertIn("stop reason: crash: ground contact at t=1.23 s", self.text)
        cmd = ("build/ibvs run scenarios/thesis/nmpc.yaml --set duration_s=20 --set "
               "'initial.position_ned=[2.1, -1.4, -3.4]' --set seed=444444 "
               "--out /tmp/rerun/nmpc_r0003")
        self.assertIn(f"   - re-run: `{cmd}`", self.lines)
        self.assertIn("no run folder with a log.csv", self.text)
        # empc: crashed > not_settled > failed > unknown-and-not-converged.
        start = self.lines.index("### empc", start)
        ids = [ln.split("**")[1] for ln in self.lines[start:] if ln[:1].isdigit()]
        self.assertEqual(ids, ["r0001", "r0005", "r0003", "r0004"])

    def test_deterministic(self):
        md2 = os.path.join(WORK, "rep2", "report.md")
        self.assertEqual(run_report(md2, self.nmpc, self.empc).returncode, 0)
        for name in sorted(os.listdir(os.path.join(WORK, "rep"))):
            with open(os.path.join(WORK, "rep", name), "rb") as a, \
                    open(os.path.join(WORK, "rep2", name), "rb") as b:
                self.assertEqual(a.read(), b.read(), name)

    def test_bad_input(self):
        bad = os.path.join(WORK, "bad")
        write_batch(bad, NMPC, "/x.yaml")
        path = os.path.join(bad, "summary.csv")
        with open(path) as f:
            text = f.read()
        with open(path, "w") as f:
            f.write(text.replace(",flyaway,", ",fly_away,"))
        p = run_report(os.path.join(WORK, "r.md"), bad)
        self.assertEqual(p.returncode, 2)
        self.assertIn("summary.csv:6: outcome is 'fly_away'", p.stderr)
        p = run_report(os.path.join(WORK, "r.md"), os.path.join(WORK, "nothing"))
        self.assertEqual(p.returncode, 2)
        self.assertIn("no such folder", p.stderr)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        print("usage: test_mc_report.py WORK_DIR", file=sys.stderr)
        sys.exit(2)
    WORK = os.path.abspath(sys.argv.pop())
    unittest.main(verbosity=2)
