#!/usr/bin/python3
"""The README's ten-minute tour runs: its commands, at a reduced resolution, in order.

    test_readme_tour.py SOURCE_DIR BINARY_DIR WORK_DIR

Reads the section "## Ten-minute tour" of SOURCE_DIR/README.md and takes every line of its
```sh blocks as a command (a trailing backslash continues it; # comments are skipped). The
commands run in order with bash in WORK_DIR/tour, which holds a symbolic link to each top-level
entry of the source tree and `build` → BINARY_DIR, so that they run as written from the
repository root and write their out/ folders there. One rule reduces them: a `build/ibvs run`
command gets `--set camera.width=240 --set camera.height=240 --set camera.pixel_size_m=1.63333e-5
--set duration_s=2` appended (the same field of view; a later --set wins). The other commands
run as written (the smoke sweep is already 240 px and 2 s; the golden and the Python example
run at 700 px).

Each command must exit 0 and leave its outputs, non-empty:
  build/ibvs run ... --out D        D/scenario.yaml, D/log.csv, D/metrics.json (+ D/frames/*.png
                                    with --frames)
  build/ibvs batch ... --out D      D/summary.csv, D/runs/*/metrics.json
  build/ibvs regress ... --out D    D/**/metrics.json
  scripts/plot_run.py D             D/plots/*.png
  scripts/frame_points.py D         D/plots/frame_points.png (or its --out)
  scripts/plot_batch.py D           D/plots/*.png
  scripts/mc_report.py R.md ...     R.md
  scripts/examples/classical_ibvs.py D   D/metrics.json
A command of another kind fails the test (give it an expectation here), and so does a tour
without one of each kind above and the plug-in scenario (scenarios/thesis/classical_ibvs.yaml).
"""
import glob
import os
import re
import shlex
import shutil
import subprocess
import sys
import time

SRC, BIN, WORK = (os.path.abspath(a) for a in sys.argv[1:4])
LOWRES = ("--set camera.width=240 --set camera.height=240 --set camera.pixel_size_m=1.63333e-5 "
          "--set duration_s=2")


def tour_commands():
    with open(os.path.join(SRC, "README.md"), encoding="utf-8") as f:
        text = f.read()
    m = re.search(r"^## Ten-minute tour\n(.*?)(?=^## )", text, re.S | re.M)
    if not m:
        raise SystemExit("FAIL: README.md has no section '## Ten-minute tour'")
    commands = []
    for block in re.findall(r"^```sh\n(.*?)^```", m.group(1), re.S | re.M):
        pending = ""
        for line in block.split("\n"):
            line = line.split(" # ")[0].rstrip() if not line.lstrip().startswith("#") else ""
            if not line and not pending:
                continue
            if line.endswith("\\"):
                pending += line[:-1] + " "
                continue
            commands.append((pending + line).strip())
            pending = ""
    return commands


def nonempty(pattern, what):
    files = [f for f in glob.glob(pattern, recursive=True) if os.path.getsize(f) > 0]
    if not files:
        raise AssertionError(f"expected {what} ({os.path.relpath(pattern, WORK)}), found none "
                             "or only empty files")


def arg_after(words, flag):
    return words[words.index(flag) + 1] if flag in words else None


def expectations(cmd, words):
    """(kind, check function) of a tour command."""
    tool = next((w for w in words if not re.match(r"^\w+=", w)), "")
    args = words[words.index(tool) + 1:] if tool else []
    if tool.endswith("python3"):
        tool, args = args[0], args[1:]
    if tool == "build/ibvs" and args[:1] == ["run"]:
        out = arg_after(args, "--out")
        assert out, f"the tour's run command has no --out: {cmd}"

        def check():
            for f in ("scenario.yaml", "log.csv", "metrics.json"):
                nonempty(os.path.join(out, f), f"the run's {f}")
            if "--frames" in args:
                nonempty(os.path.join(out, "frames", "*.png"), "frames")
        kind = "plugin" if any(a.endswith("classical_ibvs.yaml") for a in args) else "run"
        return kind, check
    if tool == "build/ibvs" and args[:1] == ["batch"]:
        out = arg_after(args, "--out")
        return "batch", lambda: (nonempty(os.path.join(out, "summary.csv"), "summary.csv"),
                                 nonempty(os.path.join(out, "runs", "*", "metrics.json"),
                                          "the runs' metrics.json"))
    if tool == "build/ibvs" and args[:1] == ["regress"]:
        out = arg_after(args, "--out") or "out/regress"
        return "regress", lambda: nonempty(os.path.join(out, "**", "metrics.json"),
                                           "the golden runs' metrics.json")
    if tool == "scripts/plot_run.py":
        return "plot_run", lambda: nonempty(os.path.join(args[0], "plots", "*.png"), "plots")
    if tool == "scripts/frame_points.py":
        png = arg_after(args, "--out") or os.path.join(args[0], "plots", "frame_points.png")
        return "frame_points", lambda: nonempty(png, "the frame with its points")
    if tool == "scripts/plot_batch.py":
        return "plot_batch", lambda: nonempty(os.path.join(args[0], "plots", "*.png"),
                                              "batch plots")
    if tool == "scripts/mc_report.py":
        return "report", lambda: nonempty(args[0], "the report")
    if tool == "scripts/examples/classical_ibvs.py":
        assert "PYTHONPATH=build/python" in words, f"the Python command needs PYTHONPATH: {cmd}"
        return "python", lambda: nonempty(os.path.join(args[0], "metrics.json"),
                                          "the Python run's metrics.json")
    raise AssertionError(f"no expectation for the tour command `{cmd}`: add one to {__file__}")


def main():
    root = os.path.join(WORK, "tour")
    shutil.rmtree(root, ignore_errors=True)
    os.makedirs(root)
    for entry in os.listdir(SRC):
        if entry not in ("build", "out") and not entry.startswith("build-"):
            os.symlink(os.path.join(SRC, entry), os.path.join(root, entry))
    os.symlink(BIN, os.path.join(root, "build"))

    commands = tour_commands()
    kinds = []
    for cmd in commands:
        words = shlex.split(cmd)
        kind, check = expectations(cmd, words)
        kinds.append(kind)
        run = cmd + " " + LOWRES if kind in ("run", "plugin") else cmd
        t0 = time.monotonic()
        r = subprocess.run(["bash", "-c", run], cwd=root, capture_output=True, text=True)
        print(f"{time.monotonic() - t0:6.1f} s  {run}")
        if r.returncode != 0:
            print(f"FAIL: exit {r.returncode}\n--- stdout\n{r.stdout[-3000:]}\n--- stderr\n"
                  f"{r.stderr[-3000:]}")
            return 1
        os.chdir(root)
        try:
            check()
        except AssertionError as e:
            print(f"FAIL: {e}")
            return 1
    wanted = {"run", "plot_run", "frame_points", "batch", "plot_batch", "report", "regress",
              "python", "plugin"}
    if not wanted <= set(kinds):
        print(f"FAIL: the tour lacks a command of kind {sorted(wanted - set(kinds))}")
        return 1
    print(f"ok: the tour's {len(commands)} commands ran and wrote their outputs")
    return 0


if __name__ == "__main__":
    sys.exit(main())
