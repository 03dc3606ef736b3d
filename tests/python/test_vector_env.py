"""ibvs.VectorEnv: every env's trajectory is byte-identical to a single ibvs.Env with the same
scenario and seed, whatever the number of envs and of worker threads (one OSMesa context per
worker thread, the NMPC's Ipopt in several threads at once); NextStep autoreset (the final
observation and metrics on the last step, the new episode on the next, its seed the last + n);
per-env overrides; errors naming the env. 240 x 240 px, thesis field of view, < 1-s episodes."""
import os

import numpy as np
import pytest

import ibvs

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
THESIS = os.path.join(ROOT, "scenarios", "thesis", "nmpc.yaml")
SETS = ["camera.width=240", "camera.height=240", "camera.pixel_size_m=1.63333e-5",
        "imu.attitude_noise_std_rad=0.002"]
STARTS = [["initial.position_ned=[-1, -0.6, -3]"], ["initial.position_ned=[0.5, 0.4, -2.5]"],
          ["initial.position_ned=[-0.3, 0.8, -2]", "initial.euler_rpy=[0.05, 0, 0.3]"],
          ["initial.position_ned=[0.8, -0.5, -3.2]"], ["initial.position_ned=[0, 0, -1.8]"]]
WALL_CLOCK = ("wall_time_s", "realtime_factor", "controller_solve_ms", "wall_time_breakdown_s")


def flat(obs, prefix=""):
    """Observation leaves as {dotted key: array}."""
    out = {}
    for k, v in obs.items():
        if isinstance(v, dict):
            out.update(flat(v, prefix + k + "."))
        else:
            out[prefix + k] = np.array(v)
    return out


def row(batched, i):
    """Env i's entries of a stacked observation."""
    return {k: v[i] for k, v in flat(batched).items()}


def same_metrics(a, b):
    a = {k: v for k, v in a.items() if k not in WALL_CLOCK}
    b = {k: v for k, v in b.items() if k not in WALL_CLOCK}
    assert a == b


def single_episode(sets, seed, actions=None, steps=None):
    """A single Env's observations, rewards, commands and metrics."""
    env = ibvs.Env(THESIS, sets, external=actions is not None)
    obs, _ = env.reset(seed=seed)
    out = {"obs": [flat(obs)], "reward": [], "command": [], "metrics": None}
    k = 0
    while True:
        obs, reward, terminated, _, info = env.step(None if actions is None else actions[k])
        out["obs"].append(flat(obs))
        out["reward"].append(reward)
        out["command"].append(info["command"])
        k += 1
        if terminated:
            out["metrics"] = info["metrics"]
            break
        if steps and k == steps:
            break
    env.close()
    return out


def compare(single, i, observations):
    """Env i of a vector run against the single Env's episode, observation by observation."""
    assert len(observations) == len(single["obs"])
    for k, (batched, one) in enumerate(zip(observations, single["obs"])):
        got = row(batched, i)
        for key, value in one.items():
            if value.dtype == object:  # None: the stacked one is zeros / NaN
                continue
            np.testing.assert_array_equal(got[key], value, err_msg=f"env {i} step {k} {key}")


@pytest.mark.parametrize("n, threads", [(3, 2), (3, 1), (5, 3)])
def test_nmpc_envs_fly_the_single_env_trajectories(n, threads):
    sets = SETS + ["duration_s=0.45"]
    venv = ibvs.VectorEnv(THESIS, n, sets, per_env_overrides=STARTS[:n], external=False,
                          num_threads=threads)
    assert venv.num_threads == threads
    obs, infos = venv.reset(seed=40)
    observations, commands, rewards, metrics = [obs], [], [], [None] * n
    while True:
        obs, reward, terminated, truncated, infos = venv.step(None)
        observations.append(obs)
        commands.append(infos["command"])
        rewards.append(reward)
        if terminated.any():
            assert terminated.all() and infos["_metrics"].all()
            metrics = list(infos["metrics"])
            break
    venv.close()
    for i in range(n):
        one = single_episode(sets + STARTS[i], 40 + i)
        compare(one, i, observations)
        np.testing.assert_array_equal(np.array(commands)[:, i], np.array(one["command"]))
        np.testing.assert_array_equal(np.array(rewards)[:, i], one["reward"])
        same_metrics(metrics[i], one["metrics"])
        assert one["command"][0].any()  # the NMPC commanded something


def test_external_commands_and_next_step_autoreset():
    n, sets = 4, SETS + ["duration_s=0.09"]  # 3 steps per episode
    rng = np.random.default_rng(5)
    actions = [np.column_stack([0.05 * rng.standard_normal(n), 0.3 * rng.standard_normal((n, 3))])
               for _ in range(7)]
    venv = ibvs.VectorEnv(THESIS, n, sets, per_env_overrides=STARTS[:n], num_threads=2)
    obs0, infos = venv.reset(seed=100)
    first, second = [obs0], []
    for k in range(3):
        obs, reward, terminated, truncated, infos = venv.step(actions[k])
        first.append(obs)
    # the last step of the episode: the final observation and its metrics
    assert terminated.all() and not truncated.any() and infos["_metrics"].all()
    assert all(m["outcome"] and "success" in m for m in infos["metrics"])
    # the loop senses no instant at the end of the duration: the final observation is the last
    # sensed one (t = duration - Ts), which the previous step returned too
    np.testing.assert_allclose(obs["t_s"], 0.06)
    np.testing.assert_array_equal(obs["image"], first[-2]["image"])
    # the next step resets every env (their actions ignored): the new episode's first observation
    obs, reward, terminated, truncated, infos = venv.step(np.full((n, 4), 1e6))  # ignored, not checked
    assert venv.autoreset_envs.all() and infos["autoreset"].all()
    np.testing.assert_array_equal(obs["t_s"], 0.0)
    np.testing.assert_array_equal(reward, 0.0)
    assert not terminated.any() and not truncated.any()
    np.testing.assert_array_equal(infos["seed"], [104, 105, 106, 107])
    second.append(obs)
    for k in range(3, 6):
        obs, reward, terminated, truncated, infos = venv.step(actions[k])
        second.append(obs)
        assert not venv.autoreset_envs.any()
    assert terminated.all()
    venv.close()
    for i in range(n):
        compare(single_episode(sets + STARTS[i], 100 + i, [a[i] for a in actions[:3]]), i, first)
        compare(single_episode(sets + STARTS[i], 104 + i, [a[i] for a in actions[3:6]]), i, second)


def test_mixed_episode_ends_and_seed_lists():
    """Envs whose episodes end at different steps: only the finished one resets."""
    sets = SETS + ["perception.mode=ideal"]
    per_env = [["duration_s=0.06"], ["duration_s=0.12"]]
    venv = ibvs.VectorEnv(THESIS, 2, sets, per_env_overrides=per_env)
    venv.reset(seed=[7, 9])
    hover = np.zeros((2, 4))
    _, _, terminated, _, _ = venv.step(hover)
    assert not terminated.any()
    _, _, terminated, _, infos = venv.step(hover)
    np.testing.assert_array_equal(terminated, [True, False])
    np.testing.assert_array_equal(infos["_metrics"], [True, False])
    assert infos["metrics"][1] is None
    obs, _, terminated, _, infos = venv.step(hover)
    np.testing.assert_array_equal(venv.autoreset_envs, [True, False])
    np.testing.assert_allclose(obs["t_s"], [0.0, 0.09])
    np.testing.assert_array_equal(infos["_seed"], [True, False])
    assert infos["seed"][0] == 9  # 7 + n
    venv.close()


def test_bad_input_names_the_env():
    with pytest.raises(ibvs.ScenarioError, match=r"VectorEnv env 1: .*controller.nmpc.Np"):
        ibvs.VectorEnv(THESIS, 2, SETS, per_env_overrides=[[], ["controller.nmpc.Np=0"]])
    with pytest.raises(ValueError, match="one per env"):
        ibvs.VectorEnv(THESIS, 2, SETS, per_env_overrides=[[]])
    with pytest.raises(ValueError, match="camera size"):
        ibvs.VectorEnv(THESIS, 2, SETS, per_env_overrides=[[], ["camera.width=200"]])
    with pytest.raises(ValueError, match="n must be >= 1"):
        ibvs.VectorEnv(THESIS, 0, SETS)
    venv = ibvs.VectorEnv(THESIS, 2, SETS + ["perception.mode=ideal"], external=False)
    with pytest.raises(RuntimeError, match="call reset"):
        venv.step(None)
    venv.reset()
    with pytest.raises(ValueError, match="external=False"):
        venv.step(np.zeros((2, 4)))
    with pytest.raises(ValueError, match="2 seeds|3 seeds"):
        venv.reset(seed=[1, 2, 3])
    venv.close()
