"""The IBVS quadrotor MPC testbed from Python (user guide: src/python/README.md).

- ``run(scenario, out_dir, overrides)``: a whole run with the outputs of ``ibvs run``;
  ``run_sweep`` a sweep in this process; ``sweep_runs`` a sweep's runs without running them.
- ``Env``: one rendered closed loop stepped one outer period (Ts) at a time, Gymnasium-style
  (``reset(seed) -> (obs, info)``, ``step(u) -> (obs, reward, terminated, truncated, info)``),
  with ``observation_space`` and ``action_space`` (``ibvs.spaces``).
- ``VectorEnv``: n loops stepped together in worker threads (``ibvs.vector``), Gymnasium's
  vector API with autoreset mode NextStep.
- ``register_controller``: an outer-loop law written in Python, flown as ``controller.type``.
- ``gymnasium_env.make``: a real ``gymnasium.Env`` where gymnasium is installed (optional).
"""
from __future__ import annotations

from typing import Any, Dict as _DictT, Optional, Sequence, Tuple

from . import _core
from . import spaces
from ._core import (PLUGIN_ABI_VERSION, Params, PluginError, ScenarioError, controllers,
                    register_controller, run, run_sweep, sweep_runs)
from .vector import VectorEnv

__all__ = ["Env", "VectorEnv", "Params", "PluginError", "ScenarioError", "PLUGIN_ABI_VERSION",
           "controllers", "register_controller", "run", "run_sweep", "sweep_runs", "spaces"]
__version__ = "0.1.0"


class Env(_core.Env):
    """One scenario's rendered closed loop, stepped one outer period Ts at a time.

    ``Env(scenario, overrides=[], out_dir="", external=True, clip_actions=False)``: the scenario
    file with ``key=value`` overrides (as ``ibvs run --set``; a bad key raises ScenarioError
    now). external=True: each step applies the given command u = [psi_rate_radps, f1_mps2,
    f2_mps2, f3_mps2] (f in V, (3.3)) under the scenario's Supervisor; external=False: the
    scenario's own controller decides and step takes None. out_dir: the episode writes the
    files of ``ibvs run`` there. An action outside ``action_space`` raises ValueError naming the
    field and the bounds, or is clipped to them with clip_actions=True.

    reward = -(distance of the COG from the goal pose, m); terminated is True at the episode's
    last step (its duration, a safety stop or a numerical failure: the outcome is decided
    then, info["metrics"] holds metrics.json); truncated is always False. An Env is stepped
    from one thread at a time; it releases the GIL while the loop runs.
    """

    metadata: _DictT[str, Any] = {"render_modes": []}
    render_mode = None
    spec = None

    def __init__(self, scenario: str, overrides: Sequence[str] = (), out_dir: str = "",
                 external: bool = True, clip_actions: bool = False) -> None:
        """Loads the scenario (ScenarioError on a bad file or key) and builds the spaces."""
        super().__init__(str(scenario), [str(o) for o in overrides], str(out_dir), bool(external),
                         bool(clip_actions))
        facts = self._facts()
        self.external = bool(external)
        self.clip_actions = bool(clip_actions)
        self.observation_space: spaces.Dict = spaces.observation_space(facts)
        self.action_space: spaces.Box = spaces.action_space(facts)

    def reset(self, seed: Optional[int] = None, options: Optional[dict] = None) -> Tuple[dict, dict]:
        """A new episode (the previous one ends and writes its outputs): (obs, info), info["seed"]
        the episode's seed (None: the scenario's). options is accepted and unused."""
        return super().reset(seed, options)

    def step(self, action: Any) -> Tuple[dict, float, bool, bool, dict]:
        """One outer period: (obs, reward, terminated, truncated, info). info: position_error_m,
        command (the u applied over the period, after the Supervisor), command_mode (the law
        that was active: python_step, nmpc, hold, landing, ...), and at the last step metrics
        (and out_dir). RuntimeError before reset() or after the last step."""
        return super().step(action)

    def close(self) -> None:
        """Ends the episode (writing its outputs with out_dir); safe to call again."""
        super().close()

    @property
    def unwrapped(self) -> "Env":
        """This env (Gymnasium's wrapper protocol)."""
        return self

    def __enter__(self) -> "Env":
        """Context manager: closes on exit."""
        return self

    def __exit__(self, *exc: Any) -> None:
        """Closes the env."""
        self.close()
