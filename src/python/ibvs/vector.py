"""``VectorEnv``: n rendered closed loops stepped together (Gymnasium's vector API).

The loops run in C++ worker threads with the GIL released (``ibvs._core.VectorEnv``); each env
is always served by the same thread, so its OSMesa context is only ever current there, and each
worker writes its env's row of the stacked observation arrays itself. Env i's trajectory is the
one a single ``Env`` with env i's scenario and seed flies, whatever n and num_threads
(tests/python/test_vector_env.py). This module adds the spaces.

Stacking: every observation field gains a first axis of n (``image``: (n, H, W) uint8, zeros
where no frame was delivered; ``image_t_s`` and ``velocity_sensor_V`` NaN where absent; strings
as numpy str arrays; bools as numpy bool arrays). Infos follow Gymnasium's vector layout: for a
key, an array of n values and ``_key``, the mask of the envs that have it (``position_error_m``,
``command``, ``command_mode`` for the envs that stepped; ``metrics``, an object array of
metrics.json dicts, for those whose episode ended; ``seed`` for those that began one;
``autoreset``).

Autoreset mode **NextStep** (Gymnasium >= 1.0's default): the step that ends env i's episode
returns its final observation, terminated[i] = True and, in infos, ``metrics`` (metrics.json as
a dict, the outcome and success included) with mask ``_metrics``; the next step() resets env i
instead of stepping it (its action is ignored), returns the new episode's first observation with
reward 0 and terminated False, and marks it in ``autoreset_envs`` and infos["autoreset"]. The
new episode's seed is the last one + n (so no two episodes of the envs share one) — or, after
``reset(seed=None)``, env i's scenario seed again.
"""
from __future__ import annotations

from typing import Any, Dict as _DictT, Optional, Sequence, Tuple, Union

import numpy as np

from . import _core, spaces

__all__ = ["VectorEnv"]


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
        obs, infos = super().reset(seed, options)
        self.autoreset_envs = np.zeros(self.num_envs, dtype=bool)
        return obs, infos

    def step(self, actions: Any) -> Tuple[dict, np.ndarray, np.ndarray, np.ndarray, _DictT[str, Any]]:
        """One outer period of every env: (obs, rewards, terminated, truncated, infos), each
        stacked along the first axis. actions: (n, 4) (None with external=False); a bad row
        raises ValueError naming the env before any env moves."""
        if self.external:
            actions = np.asarray(actions, dtype=np.float64)
            if actions.shape != (self.num_envs, 4):
                raise ValueError(f"VectorEnv.step: expected actions of shape ({self.num_envs}, 4), "
                                 f"got {actions.shape}")
        obs, rewards, terminated, truncated, infos = super().step(actions)
        self.autoreset_envs = infos["autoreset"].copy()
        return obs, rewards, terminated, truncated, infos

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
