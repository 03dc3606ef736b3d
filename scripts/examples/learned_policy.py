#!/usr/bin/python3
"""A learned-policy baseline, the template to copy: demonstrations from the NMPC flown by the
vectorised env, a policy fitted with numpy only, and its evaluation next to the NMPC and the
classical IBVS law on the same held-out starts, with the testbed's outcome taxonomy
(metrics.json `outcome` / `success`).

    scripts/examples/learned_policy.py [--train N] [--test N] [--duration S] [--out FILE.json]

1. Starts: the sweeps scenarios/sweeps/learned_policy_{train,test}.yaml (random starts at rest
   whose whole board is seen by the start camera and by a level camera at the start position:
   `require: target_in_image {margin: 0.02, level: true}`), drawn by ibvs.sweep_runs exactly as
   `ibvs batch` draws them; the test starts are held out (another sampler seed).
2. Demonstrations: ibvs.VectorEnv(thesis/nmpc.yaml, external=False) over the training starts;
   each pair is the observation a step was given and the command the NMPC applied over it
   (info["command"], kept when info["command_mode"] is "nmpc").
3. Policy: u = clip(W x + b) with x = (s1, s2, s3, s4, v̂_V, roll, pitch) of the observation
   (features, velocity_estimate_V, imu.euler_rpy_rad), fitted by ridge least squares, clipped to
   the range of the demonstrated commands; a target-lost observation (features_valid false)
   hovers (u = 0; the Supervisor's lost-target law acts first anyway).
4. Evaluation: the NMPC (thesis/nmpc.yaml), the classical IBVS law (thesis/classical_ibvs.yaml)
   and the policy (thesis/nmpc.yaml with external commands) from every test start, in
   VectorEnvs; success and outcomes tabulated (Markdown on stdout, everything in --out).

Options scale it down for the test (tests/python/test_learned_policy.py): fewer starts, shorter
episodes. Runs on Debian's /usr/bin/python3 with the package installed (pip install ./src/python)
or PYTHONPATH=build/python.
"""
import argparse
import collections
import json
import os
import sys
import time

import numpy as np

import ibvs

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
NMPC = os.path.join(ROOT, "scenarios", "thesis", "nmpc.yaml")
CLASSICAL = os.path.join(ROOT, "scenarios", "thesis", "classical_ibvs.yaml")
TRAIN = os.path.join(ROOT, "scenarios", "sweeps", "learned_policy_train.yaml")
TEST = os.path.join(ROOT, "scenarios", "sweeps", "learned_policy_test.yaml")


def starts(sweep, count):
    """The first `count` runs' overrides of a sweep (its set: and its random start)."""
    runs = ibvs.sweep_runs(sweep)["runs"]
    if count > len(runs):
        sys.exit(f"{sweep} has {len(runs)} runs, {count} asked for")
    return [r["overrides"] for r in runs[:count]]


def features_of(obs):
    """The policy's input x (one row per env) from a stacked observation."""
    return np.column_stack([obs["features"], obs["velocity_estimate_V"], obs["imu"]["euler_rpy_rad"][:, :2]])


def collect(per_env, sets, threads):
    """NMPC demonstrations over the starts: (x, u) pairs of every decided step."""
    xs, us = [], []
    with ibvs.VectorEnv(NMPC, len(per_env), sets, per_env_overrides=per_env, external=False,
                        num_threads=threads) as venv:
        obs, _ = venv.reset(seed=0)
        done = np.zeros(len(per_env), bool)
        while not done.all():
            x = features_of(obs)
            valid = obs["features_valid"] & ~done
            obs, _, terminated, _, infos = venv.step(None)
            keep = valid & (infos["command_mode"] == "nmpc") & np.isfinite(x).all(axis=1)
            xs.append(x[keep])
            us.append(infos["command"][keep])
            done |= terminated
    return np.concatenate(xs), np.concatenate(us)


class LinearPolicy:
    """u = clip(W x + b, lo, hi): ridge least squares on the demonstrations."""

    def __init__(self, x, u, ridge=1e-6):
        """Fits W, b and the clip range to the (x, u) pairs."""
        self.mean, self.scale = x.mean(axis=0), x.std(axis=0) + 1e-9
        z = np.column_stack([(x - self.mean) / self.scale, np.ones(len(x))])
        self.coef = np.linalg.solve(z.T @ z + ridge * len(z) * np.eye(z.shape[1]), z.T @ u)
        self.lo, self.hi = u.min(axis=0), u.max(axis=0)
        self.rms = np.sqrt(np.mean((z @ self.coef - u) ** 2, axis=0))

    def __call__(self, obs):
        """Commands (n, 4) for a stacked observation."""
        x = features_of(obs)
        valid = obs["features_valid"] & np.isfinite(x).all(axis=1)
        z = np.column_stack([(np.nan_to_num(x) - self.mean) / self.scale, np.ones(len(x))])
        u = np.clip(z @ self.coef, self.lo, self.hi)
        u[~valid] = 0.0
        return u


def evaluate(scenario, per_env, sets, threads, policy=None, batch=50):
    """metrics.json of every start's episode (the scenario's controller, or the policy)."""
    metrics = []
    for k in range(0, len(per_env), batch):
        chunk = per_env[k:k + batch]
        with ibvs.VectorEnv(scenario, len(chunk), sets, per_env_overrides=chunk,
                            external=policy is not None, num_threads=threads) as venv:
            obs, _ = venv.reset(seed=0)
            got = [None] * len(chunk)
            while any(m is None for m in got):
                obs, _, terminated, _, infos = venv.step(None if policy is None else policy(obs))
                for i in np.flatnonzero(terminated):
                    got[i] = got[i] or infos["metrics"][i]
            metrics += got
    return metrics


def summary(metrics):
    """Success count, outcomes and the median settle time of the successes."""
    ok = [m for m in metrics if m["success"]]
    settle = [m["settle_time_s"] for m in ok if m.get("settle_time_s") is not None]
    return {"runs": len(metrics), "success": len(ok),
            "outcomes": dict(collections.Counter(m["outcome"] for m in metrics)),
            "settle_time_median_s": float(np.median(settle)) if settle else None,
            "final_position_error_median_m": float(np.median([m["final_position_error_m"] for m in metrics]))}


def main(argv=None):
    """Demonstrations, fit, evaluation; prints the table, writes --out."""
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--train", type=int, default=64, help="demonstration starts (<= 64)")
    p.add_argument("--test", type=int, default=100, help="held-out starts (<= 100)")
    p.add_argument("--duration", type=float, default=20.0, help="evaluation episode, s")
    p.add_argument("--demo-duration", type=float, default=12.0, help="demonstration episode, s")
    p.add_argument("--threads", type=int, default=None, help="VectorEnv worker threads")
    p.add_argument("--out", default=None, help="JSON file for the results")
    args = p.parse_args(argv)
    t0 = time.time()
    train, test = starts(TRAIN, args.train), starts(TEST, args.test)
    x, u = collect(train, [f"duration_s={args.demo_duration}"], args.threads)
    policy = LinearPolicy(x, u)
    print(f"{len(x)} demonstration pairs from {len(train)} starts; fit rms per command "
          f"{np.round(policy.rms, 4).tolist()} ({time.time() - t0:.0f} s)", file=sys.stderr)
    sets = [f"duration_s={args.duration}"]
    results = {}
    for name, scenario, pol in (("NMPC", NMPC, None), ("classical IBVS", CLASSICAL, None),
                                ("learned linear policy", NMPC, policy)):
        results[name] = summary(evaluate(scenario, test, sets, args.threads, pol))
        print(f"{name}: {results[name]['success']}/{len(test)} ({time.time() - t0:.0f} s)", file=sys.stderr)
    print(f"| {len(test)} held-out level-view starts ({args.duration:g} s) | success | outcomes | "
          "settle time median (s) | final position error median (m) |")
    print("|---|---|---|---|---|")
    for name, r in results.items():
        outcomes = ", ".join(f"{k} {v}" for k, v in sorted(r["outcomes"].items()))
        settle = "—" if r["settle_time_median_s"] is None else f"{r['settle_time_median_s']:.2f}"
        print(f"| {name} | {r['success']} / {r['runs']} | {outcomes} | {settle} | "
              f"{r['final_position_error_median_m']:.3f} |")
    out = {"train_starts": len(train), "test_starts": len(test), "pairs": int(len(x)),
           "duration_s": args.duration, "demo_duration_s": args.demo_duration,
           "policy": {"coef": policy.coef.tolist(), "mean": policy.mean.tolist(), "scale": policy.scale.tolist(),
                      "lo": policy.lo.tolist(), "hi": policy.hi.tolist(), "fit_rms": policy.rms.tolist()},
           "results": results, "wall_time_s": time.time() - t0}
    if args.out:
        with open(args.out, "w") as f:
            json.dump(out, f, indent=2)
    return out


if __name__ == "__main__":
    main()
