#!/usr/bin/python3
"""Throughput of ibvs.VectorEnv: env-steps per second of the thesis NMPC scenario
(scenarios/thesis/nmpc.yaml, the NMPC flying from the thesis start, rendered perception) at
reduced resolutions with the thesis field of view (pixel_size_m = 3.92e-3 / width), for n envs
in worker threads, against the single ibvs.Env and against n separate processes each stepping
one Env (the alternative to threads).

    scripts/examples/vector_env_bench.py [--widths 240 700] [--n 1 2 4 8] [--steps 150] [--repeats 5]

Each measurement builds the envs and resets them (not timed), then times `steps` steps of every
env; env-steps/s = n * steps / wall time. The median of `repeats` measurements is printed (min
and max beside it), with the load average before and after: numbers taken under load are not
comparable. Output: a Markdown table on stdout.
"""
import argparse
import os
import statistics
import subprocess
import sys
import time

import ibvs

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
THESIS = os.path.join(ROOT, "scenarios", "thesis", "nmpc.yaml")


def camera(width):
    """Overrides of a width x width camera with the thesis field of view."""
    return [f"camera.width={width}", f"camera.height={width}", f"camera.pixel_size_m={3.92e-3 / width:.6g}"]


def time_single(width, steps):
    """Seconds for `steps` steps of one ibvs.Env (the scenario's NMPC)."""
    env = ibvs.Env(THESIS, camera(width), external=False)
    env.reset(seed=1)
    t0, c0 = time.perf_counter(), time.process_time()
    for _ in range(steps):
        env.step(None)
    dt, dc = time.perf_counter() - t0, time.process_time() - c0
    env.close()
    return dt, dc


def time_vector(width, n, steps, threads=None):
    """Seconds for `steps` steps of n envs in a VectorEnv."""
    venv = ibvs.VectorEnv(THESIS, n, camera(width), external=False, num_threads=threads)
    venv.reset(seed=1)
    t0, c0 = time.perf_counter(), time.process_time()
    for _ in range(steps):
        venv.step(None)
    dt, dc = time.perf_counter() - t0, time.process_time() - c0
    venv.close()
    return dt, dc


def time_processes(width, n, steps):
    """Seconds for n processes each stepping one Env `steps` times, started together (their
    start-up and env construction excluded: each reports its own stepping time, the wall time
    is from the first start of stepping to the last end)."""
    procs = [subprocess.Popen([sys.executable, __file__, "--worker", str(width), str(steps)],
                              stdout=subprocess.PIPE, text=True) for _ in range(n)]
    spans = [tuple(map(float, p.communicate()[0].split())) for p in procs]
    return max(s[1] for s in spans) - min(s[0] for s in spans), sum(s[2] for s in spans)


def worker(width, steps):
    """--worker: one Env, prints the monotonic start and end of its stepping."""
    env = ibvs.Env(THESIS, camera(width), external=False)
    env.reset(seed=1)
    start, c0 = time.clock_gettime(time.CLOCK_MONOTONIC), time.process_time()
    for _ in range(steps):
        env.step(None)
    print(start, time.clock_gettime(time.CLOCK_MONOTONIC), time.process_time() - c0)


def measure(fn, n, steps, repeats):
    """Median, min and max env-steps/s over repeats, and the median CPU ms per env-step (all
    threads or processes: more than the single Env's means overhead, not load)."""
    runs = [fn() for _ in range(repeats)]
    rates = [n * steps / wall for wall, _ in runs]
    cpu = statistics.median(1e3 * c / (n * steps) for _, c in runs)
    return statistics.median(rates), min(rates), max(rates), cpu


def main():
    """Runs the grid and prints the table."""
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--widths", type=int, nargs="+", default=[240, 700])
    p.add_argument("--n", type=int, nargs="+", default=[1, 2, 4, 8])
    p.add_argument("--steps", type=int, default=150, help="steps per env per measurement")
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--processes", action="store_true", help="also n processes of one Env each")
    p.add_argument("--worker", nargs=2, type=int, help=argparse.SUPPRESS)
    args = p.parse_args()
    if args.worker:
        return worker(*args.worker)
    load0 = os.getloadavg()
    print(f"load average before: {load0[0]:.2f} {load0[1]:.2f} {load0[2]:.2f}; {os.cpu_count()} cores",
          file=sys.stderr)
    cols = ["Env"] + [f"VectorEnv n = {n}" for n in args.n]
    rows = []
    for w in args.widths:
        single = measure(lambda: time_single(w, args.steps), 1, args.steps, args.repeats)
        cells = [single]
        for n in args.n:
            cells.append(measure(lambda: time_vector(w, n, args.steps), n, args.steps, args.repeats))
        proc = []
        if args.processes:
            for n in args.n:
                if n > 1:
                    proc.append((n, measure(lambda: time_processes(w, n, args.steps), n, args.steps, args.repeats)))
        rows.append((w, cells, proc))
        print(f"{w}: done, load {os.getloadavg()[0]:.2f}", file=sys.stderr)
    load1 = os.getloadavg()
    print(f"| env-steps/s (median of {args.repeats}; min–max; × the single Env), thesis NMPC scenario | "
          + " | ".join(cols) + " |")
    print("|---" * (len(cols) + 1) + "|")
    for w, cells, proc in rows:
        base = cells[0][0]
        text = [f"{m:.0f} ({lo:.0f}–{hi:.0f})" + ("" if k == 0 else f", {m / base:.2f}×")
                for k, (m, lo, hi, _) in enumerate(cells)]
        print(f"| {w} × {w} px | " + " | ".join(text) + " |")
        print(f"| {w} × {w} px: CPU ms per env-step | " + " | ".join(f"{c[3]:.2f}" for c in cells) + " |")
        for n, (m, lo, hi, c) in proc:
            print(f"| {w} × {w} px, {n} processes of one Env | {m:.0f} ({lo:.0f}–{hi:.0f}), {m / base:.2f}×; "
                  f"CPU {c:.2f} ms per env-step |")
    print(f"\nload average before {load0[0]:.2f}, after {load1[0]:.2f} (1-min); {os.cpu_count()} cores")


if __name__ == "__main__":
    main()
