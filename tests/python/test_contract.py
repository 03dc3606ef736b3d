"""The Gymnasium environment contract, checked without gymnasium (what its env checker checks,
on ibvs.Env and ibvs.VectorEnv): the spaces are declared with shape, dtype, bounds and units;
reset takes seed and options and returns (obs, info) inside the observation space; equal seeds
give equal first observations and equal steps; step returns the 5-tuple with a float reward
and bool flags, its observation inside the space; no truncation after one step; close() twice is
safe; an action outside the action space raises a ValueError naming the field and the bounds,
or is clipped with clip_actions=True (then the episode is the clipped action's). 240 x 240 px
with the thesis field of view, 0.3-s episodes."""
import inspect
import math
import os
import sys
import types

import numpy as np
import pytest

import ibvs
from ibvs import spaces

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
THESIS = os.path.join(ROOT, "scenarios", "thesis", "nmpc.yaml")
SETS = ["camera.width=240", "camera.height=240", "camera.pixel_size_m=1.63333e-5", "duration_s=0.3"]
HOVER = [0.0, 0.0, 0.0, 0.0]


def assert_obs_equal(a, b):
    assert a.keys() == b.keys()
    for k in a:
        if isinstance(a[k], dict):
            assert_obs_equal(a[k], b[k])
        elif isinstance(a[k], np.ndarray):
            np.testing.assert_array_equal(a[k], b[k], err_msg=k)
        else:
            assert a[k] == b[k] or (a[k] != a[k] and b[k] != b[k]), k


def leaves(space, prefix=""):
    if isinstance(space, spaces.Dict):
        for k, s in space.spaces.items():
            yield from leaves(s, prefix + k + ".")
    else:
        yield prefix[:-1], space


def test_spaces_declare_shape_dtype_bounds_and_units():
    env = ibvs.Env(THESIS, SETS)
    obs_space, act = env.observation_space, env.action_space
    assert isinstance(obs_space, spaces.Dict) and isinstance(act, spaces.Box)
    assert obs_space["image"].shape == (240, 240) and obs_space["image"].dtype == np.uint8
    assert obs_space["image"].low.min() == 0 and obs_space["image"].high.max() == 255
    assert obs_space["features"].shape == (4,) and obs_space["imu"]["euler_rpy_rad"].shape == (3,)
    for name, leaf in leaves(obs_space):
        assert leaf.units, f"{name} has no units"
    # the action box of the thesis vehicle (m = 1.2 kg, 4 x 5.88 N, Ts = 0.03 s)
    assert act.shape == (4,) and act.dtype == np.float64 and act.is_bounded()
    np.testing.assert_allclose(act.high, [math.pi / 0.03, 19.6, 19.6, 9.8])
    np.testing.assert_allclose(act.low, [-math.pi / 0.03, -19.6, -19.6, -9.8])
    assert "rad/s" in act.units and "m/s^2" in act.units
    assert act.contains(act.sample()) and obs_space.contains(obs_space.sample())
    assert not act.contains(np.array([0.0, 25.0, 0.0, 0.0])) and not act.contains([0.0, 0.0])


def test_reset_takes_seed_and_options_and_returns_obs_inside_the_space():
    for cls in (ibvs.Env, ibvs.VectorEnv):
        params = inspect.signature(cls.reset).parameters
        assert "seed" in params and "options" in params, cls
    env = ibvs.Env(THESIS, SETS)
    obs, info = env.reset(seed=7, options={})
    assert isinstance(info, dict) and info["seed"] == 7
    assert env.observation_space.contains(obs), obs
    assert obs["image"].shape == (240, 240) and obs["features_valid"]
    env.close()


def test_step_returns_the_five_tuple_inside_the_space_and_never_truncates():
    env = ibvs.Env(THESIS, SETS)
    env.reset(seed=1)
    obs, reward, terminated, truncated, info = env.step(HOVER)
    assert env.observation_space.contains(obs)
    assert isinstance(reward, float) and math.isfinite(reward)
    assert isinstance(terminated, bool) and isinstance(truncated, bool) and isinstance(info, dict)
    assert truncated is False and terminated is False  # no truncation after one step
    np.testing.assert_array_equal(info["command"], HOVER)
    assert info["command_mode"] == "python_step"
    steps = 1
    while not terminated:
        obs, reward, terminated, truncated, info = env.step(HOVER)
        assert env.observation_space.contains(obs) and not truncated
        steps += 1
    assert steps == 10 and info["metrics"]["outcome"] in ("not_settled", "converged", "settled")
    with pytest.raises(RuntimeError, match="episode has ended"):
        env.step(HOVER)


def test_equal_seeds_give_equal_first_observations_and_equal_steps():
    sets = SETS + ["imu.attitude_noise_std_rad=0.002"]
    rng = np.random.default_rng(0)
    actions = [[0.1 * rng.standard_normal(), *(0.3 * rng.standard_normal(3))] for _ in range(6)]

    def episode(env, seed):
        out = [env.reset(seed=seed)[0]]
        for a in actions:
            obs, reward, terminated, truncated, info = env.step(a)
            out.append((obs, reward, terminated, truncated))
        return out

    a, b = ibvs.Env(THESIS, sets), ibvs.Env(THESIS, sets)
    ea, eb = episode(a, 3), episode(b, 3)
    assert_obs_equal(ea[0], eb[0])
    for x, y in zip(ea[1:], eb[1:]):
        assert_obs_equal(x[0], y[0])
        assert x[1:] == y[1:]
    # the same env reset with the same seed again: the same episode
    again = episode(a, 3)
    for x, y in zip(ea[1:], again[1:]):
        assert_obs_equal(x[0], y[0])
    other = episode(b, 4)  # another seed: other IMU noise
    assert any(not np.array_equal(x[0]["imu"]["euler_rpy_rad"], y[0]["imu"]["euler_rpy_rad"])
               for x, y in zip(ea[1:], other[1:]))


def test_close_twice_is_safe():
    env = ibvs.Env(THESIS, SETS)
    env.close()  # before any reset
    env.reset(seed=1)
    env.step(HOVER)
    env.close()
    env.close()
    with pytest.raises(RuntimeError, match="call reset"):
        env.step(HOVER)
    venv = ibvs.VectorEnv(THESIS, 2, SETS)
    venv.reset(seed=1)
    venv.close()
    venv.close()
    with pytest.raises(RuntimeError, match="closed"):
        venv.reset(seed=1)
    with ibvs.Env(THESIS, SETS) as e:  # a context manager closes too
        e.reset(seed=1)


def test_out_of_bounds_actions_raise_naming_the_field_or_are_clipped():
    env = ibvs.Env(THESIS, SETS)
    env.reset(seed=1)
    with pytest.raises(ValueError, match=r"command\[1\] \(f1_mps2\) is 25, outside the action space "
                                         r"\[-19.6, 19.6\].*clip_actions=True"):
        env.step([0.0, 25.0, 0.0, 0.0])
    with pytest.raises(ValueError, match=r"command\[3\] \(f3_mps2\) is 12.*\[-9.8, 9.8\]"):
        env.step([0.0, 0.0, 0.0, 12.0])
    obs_err, *_ = env.step(HOVER)  # still usable, nothing was applied
    assert env.observation_space.contains(obs_err)

    clipped, exact = ibvs.Env(THESIS, SETS, clip_actions=True), ibvs.Env(THESIS, SETS)
    clipped.reset(seed=2)
    exact.reset(seed=2)
    for _ in range(3):
        a, *_, ia = clipped.step([500.0, 25.0, -30.0, 0.5])
        b, *_, ib = exact.step([math.pi / 0.03, 19.6, -19.6, 0.5])
        assert_obs_equal(a, b)
        np.testing.assert_array_equal(ia["command"], ib["command"])
    # the vector env checks every row before any env moves
    venv = ibvs.VectorEnv(THESIS, 2, SETS)
    venv.reset(seed=1)
    with pytest.raises(ValueError, match=r"env 1: command\[2\] \(f2_mps2\) is -30"):
        venv.step([HOVER, [0.0, 0.0, -30.0, 0.0]])
    with pytest.raises(ValueError, match=r"shape \(2, 4\)"):
        venv.step([HOVER])
    obs, *_ = venv.step([HOVER, HOVER])
    np.testing.assert_array_equal(obs["t_s"], [0.03, 0.03])
    venv.close()


def test_vector_env_spaces_batch_the_single_ones():
    venv = ibvs.VectorEnv(THESIS, 3, SETS, num_threads=2)
    assert venv.num_envs == 3 and venv.num_threads == 2
    assert venv.metadata["autoreset_mode"] == "NextStep"
    assert venv.single_action_space.shape == (4,) and venv.action_space.shape == (3, 4)
    assert venv.observation_space["image"].shape == (3, 240, 240)
    obs, infos = venv.reset(seed=10)
    assert venv.observation_space.contains(obs)
    np.testing.assert_array_equal(infos["seed"], [10, 11, 12])
    obs, rewards, terminated, truncated, infos = venv.step(np.zeros((3, 4)))
    assert venv.observation_space.contains(obs)
    assert rewards.shape == (3,) and rewards.dtype == np.float64
    assert terminated.dtype == bool and not truncated.any() and not terminated.any()
    assert infos["command"].shape == (3, 4) and infos["_command"].all()
    venv.close()


def test_gymnasium_adapter_wires_a_gymnasium_env(monkeypatch):
    """The adapter against a minimal stand-in of gymnasium's Env and spaces (gymnasium is not
    a dependency; where it is installed this checks the adapter's wiring, not gymnasium)."""
    try:
        import gymnasium  # noqa: F401
        real = True
    except ImportError:
        real = False
        gym = types.ModuleType("gymnasium")
        gs = types.ModuleType("gymnasium.spaces")

        class Env:
            def reset(self, *, seed=None, options=None):
                self.np_random = np.random.default_rng(seed)

        gs.Box = lambda low, high, shape, dtype: spaces.Box(low, high, shape, dtype, "x")
        gs.Discrete = spaces.Discrete
        gs.Dict = spaces.Dict
        gym.Env, gym.spaces = Env, gs
        monkeypatch.setitem(sys.modules, "gymnasium", gym)
        monkeypatch.setitem(sys.modules, "gymnasium.spaces", gs)
    from ibvs import gymnasium_env
    env = gymnasium_env.make(THESIS, SETS)
    obs, info = env.reset(seed=1)
    assert env.observation_space.contains(obs) and "ibvs_obs" in info
    obs, reward, terminated, truncated, info = env.step(np.zeros(4))
    assert env.observation_space.contains(obs) and isinstance(reward, float) and not truncated
    env.close()
    env.close()
    if real:  # pragma: no cover - only where gymnasium is installed
        from gymnasium.utils.env_checker import check_env
        check_env(gymnasium_env.make(THESIS, SETS), skip_render_check=True)
