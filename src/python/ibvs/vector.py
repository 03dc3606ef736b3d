"""``VectorEnv``: n rendered closed loops stepped together (Gymnasium's vector API).

The loops run in C++ worker threads with the GIL released (``ibvs._core.VectorEnv``); each env
is always served by the same thread, so its OSMesa context is only ever current there. Env i's
trajectory is the one a single ``Env`` with env i's scenario and seed flies, whatever n and
num_threads (tests/python/test_vector_env.py). This module stacks the per-env results.

Autoreset mode **NextStep** (Gymnasium >= 1.0's default): the step that ends env i's episode
returns its final observation, terminated[i] = True and, in infos, ``metrics`` (metrics.json as
a dict, the outcome and success included) with mask ``_metrics``; the next step() resets env i
instead of stepping it (its action is ignored), returns the new episode's first observation with
reward 0 and terminated False, and marks it in ``autoreset_envs`` and infos["autoreset"]. The
new episode's seed is the last one + n (so no two episodes of the envs share one) — or, after
``reset(seed=None)``, env i's scenario seed again.
"""
from __future__ import annotations

from typing import Any, Dict as _DictT, List, Optional, Sequence, Tuple, Union

import numpy as np

from . import _core, spaces

__all__ = ["VectorEnv", "stack_observations", "merge_infos"]


def stack_observations(observations: Sequence[dict], space: spaces.Space) -> Any:
    """Stacks per-env observation dicts along a new first axis, following the single-env space:
    an absent (None) image becomes zeros, an absent number or vector NaN, strings a numpy str
    array, bools a numpy bool array."""
    if isinstance(space, spaces.Dict):
        return {k: stack_observations([o[k] for o in observations], s) for k, s in space.spaces.items()}
    if isinstance(space, spaces.Text):
        return np.array([str(o) for o in observations])
    if isinstance(space, spaces.Discrete):
        return np.array([bool(o) for o in observations]) if space.n == 2 else np.array(observations, np.int64)
    fill = np.zeros(space.shape, space.dtype) if space.dtype.kind in "iu" else np.full(space.shape, np.nan)
    return np.stack([fill if o is None else np.asarray(o, space.dtype) for o in observations])


def merge_infos(infos: Sequence[dict]) -> _DictT[str, Any]:
    """Gymnasium's vector info layout: for every key any env has, an array of the n values
    (numbers and bools: a numeric array with 0 where absent; anything else, e.g. the metrics
    dicts: an object array with None) and ``_key``, the bool mask of the envs that have it."""
    n = len(infos)
    out: _DictT[str, Any] = {}
    keys: List[str] = []
    for info in infos:
        keys += [k for k in info if k not in keys]
    for k in keys:
        mask = np.array([k in info for info in infos])
        values = [info.get(k) for info in infos]
        present = [v for v in values if v is not None]
        if present and all(isinstance(v, (bool, np.bool_)) for v in present):
            arr = np.array([bool(v) if v is not None else False for v in values])
        elif present and all(isinstance(v, (int, float, np.number)) and not isinstance(v, bool) for v in present):
            arr = np.array([v if v is not None else 0 for v in values])
        elif present and all(isinstance(v, np.ndarray) and v.shape == present[0].shape for v in present):
            arr = np.stack([v if v is not None else np.zeros_like(present[0]) for v in values])
        else:
            arr = np.empty(n, dtype=object)
            for i, v in enumerate(values):
                arr[i] = v
        out[k] = arr
        out["_" + k] = mask
    return out


class VectorEnv(_core.VectorEnv):
    """n closed loops of one scenario stepped together (Gymnasium's vector API, autoreset mode
    NextStep; see the module doc).

    ``VectorEnv(scenario, n, overrides=[], per_env_overrides=None, external=True,
    clip_actions=False, num_threads=None)``: every env loads the scenario with ``overrides``
    then ``per_env_overrides[i]`` (e.g. its start: ``initial.position_ned=[...]``); every env
    must have the same camera size. num_threads: worker threads (default: the cores; at most n).
    external=False: each env's own controller flies and step() takes None (the demonstrations
    of a learned policy: infos["command"] is the command it applied).
    """

    metadata: _DictT[str, Any] = {"autoreset_mode": "NextStep", "render_modes": []}
    render_mode = None
    spec = None

    def __init__(self, scenario: str, n: int, overrides: Sequence[str] = (),
                 per_env_overrides: Optional[Sequence[Sequence[str]]] = None, external: bool = True,
                 clip_actions: bool = False, num_threads: Optional[int] = None) -> None:
        """Loads the n scenarios (ScenarioError naming the env) and starts the workers."""
        per_env = None if per_env_overrides is None else [[str(o) for o in sets] for sets in per_env_overrides]
        super().__init__(str(scenario), int(n), [str(o) for o in overrides], per_env, bool(external),
                         bool(clip_actions), num_threads)
        self.external = bool(external)
        self.clip_actions = bool(clip_actions)
        facts = self._facts()
        self.single_observation_space: spaces.Dict = spaces.observation_space(facts)
        self.single_action_space: spaces.Box = spaces.action_space(facts)
        self.observation_space: spaces.Dict = spaces.batch_space(self.single_observation_space, self.num_envs)
        rows = self._env_facts()
        self.action_space: spaces.Box = spaces.Box(
            np.array([r["action_low"] for r in rows]), np.array([r["action_high"] for r in rows]),
            (self.num_envs, 4), np.float64, self.single_action_space.units)
        self.autoreset_envs = np.zeros(self.num_envs, dtype=bool)

    def reset(self, seed: Union[None, int, Sequence[int]] = None,
              options: Optional[dict] = None) -> Tuple[dict, _DictT[str, Any]]:
        """Resets every env: (stacked obs, infos). seed: an int s (env i gets s + i), one per env,
        or None (each env's scenario seed); infos["seed"] holds them. options: unused."""
        results = super().reset(seed, options)
        self.autoreset_envs = np.zeros(self.num_envs, dtype=bool)
        return (stack_observations([o for o, _ in results], self.single_observation_space),
                merge_infos([i for _, i in results]))

    def step(self, actions: Any) -> Tuple[dict, np.ndarray, np.ndarray, np.ndarray, _DictT[str, Any]]:
        """One outer period of every env: (obs, rewards, terminated, truncated, infos), each
        stacked along the first axis. actions: (n, 4) (None with external=False); a bad row
        raises ValueError naming the env before any env moves."""
        if self.external:
            actions = np.asarray(actions, dtype=np.float64)
            if actions.shape != (self.num_envs, 4):
                raise ValueError(f"VectorEnv.step: expected actions of shape ({self.num_envs}, 4), "
                                 f"got {actions.shape}")
        results = super().step(actions)
        self.autoreset_envs = np.array([r[5] for r in results])
        infos = merge_infos([r[4] for r in results])
        infos["autoreset"] = self.autoreset_envs.copy()
        return (stack_observations([r[0] for r in results], self.single_observation_space),
                np.array([r[1] for r in results], dtype=np.float64),
                np.array([r[2] for r in results], dtype=bool),
                np.array([r[3] for r in results], dtype=bool),
                infos)

    def close(self) -> None:
        """Ends every episode, frees the workers and their render contexts; safe to call again."""
        super().close()

    @property
    def unwrapped(self) -> "VectorEnv":
        """This env (Gymnasium's wrapper protocol)."""
        return self

    def __enter__(self) -> "VectorEnv":
        """Context manager: closes on exit."""
        return self

    def __exit__(self, *exc: Any) -> None:
        """Closes the envs."""
        self.close()
