"""Type stubs of the compiled core ``ibvs._core`` (src/python/ibvs_module.cpp). Import ``ibvs``,
whose Env and VectorEnv subclass these and add the spaces and the batching."""
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple, Union

PLUGIN_ABI_VERSION: int

class ScenarioError(ValueError):
    """An invalid scenario: the message names the file, the key and the expectation."""

class PluginError(ValueError):
    """A plug-in that cannot be loaded or registered (name taken, no compute(), ...)."""

class Params:
    """A controller's params block (controller.params): typed reads with ranges; a key the
    factory does not read is an error."""
    def number(self, key: str, default: float, lo: float = ..., hi: float = ...) -> float:
        """A number in [lo, hi] (default when the key is absent); ScenarioError otherwise."""
    def numbers(self, key: str, default: List[float], n: int = 0, lo: float = ...,
                hi: float = ...) -> List[float]:
        """A list of numbers in [lo, hi], of length n when n > 0."""
    def flag(self, key: str, default: bool) -> bool:
        """A boolean."""
    def text(self, key: str, default: str) -> str:
        """A string."""

def run(scenario: str, out_dir: str, overrides: Sequence[str] = ..., frames: bool = False) -> Dict[str, Any]:
    """Runs a scenario to the end with the outputs of `ibvs run`; returns metrics.json."""
def run_sweep(sweep: str, out_dir: str) -> str:
    """Runs a sweep's runs in this process, one after the other; returns summary.csv's path."""
def sweep_runs(sweep: str) -> Dict[str, Any]:
    """The runs of a sweep file without running them: {'base': scenario path, 'runs':
    [{'id': str, 'overrides': [str], 'varying': {key: value text}}]}."""
def register_controller(name: str, factory: Callable[[Params, Dict[str, float]], Any]) -> None:
    """factory(params, context) -> object with compute(input: dict) -> [psi_rate_radps,
    f1_mps2, f2_mps2, f3_mps2]; then controller.type: NAME."""
def controllers() -> List[str]:
    """Registered plug-in controller names."""

class Env:
    """One rendered closed loop stepped one outer period at a time."""
    def __init__(self, scenario: str, overrides: Sequence[str] = ..., out_dir: str = "",
                 external: bool = True, clip_actions: bool = False) -> None:
        """Loads the scenario with the overrides (ScenarioError now, not at reset)."""
    def reset(self, seed: Optional[int] = None, options: Optional[dict] = None) -> Tuple[Dict[str, Any], Dict[str, Any]]:
        """A new episode: (obs, info); seed None keeps the scenario's."""
    def step(self, action: Optional[Sequence[float]]) -> Tuple[Dict[str, Any], float, bool, bool, Dict[str, Any]]:
        """One outer period: (obs, reward, terminated, truncated, info)."""
    def close(self) -> None:
        """Ends the episode (writes its outputs with out_dir); idempotent."""
    def _facts(self) -> Dict[str, Any]:
        """The scenario facts the spaces are built from."""

class VectorEnv:
    """n closed loops stepped together in worker threads."""
    num_envs: int
    num_threads: int
    def __init__(self, scenario: str, n: int, overrides: Sequence[str] = ...,
                 per_env_overrides: Optional[Sequence[Sequence[str]]] = None, external: bool = True,
                 clip_actions: bool = False, num_threads: Optional[int] = None) -> None:
        """Loads n scenarios (overrides, then per_env_overrides[i]) and starts the workers."""
    def reset(self, seed: Union[None, int, Sequence[int]] = None, options: Optional[dict] = None) -> Tuple[Dict[str, Any], Dict[str, Any]]:
        """(stacked obs, infos)."""
    def step(self, actions: Any) -> Tuple[Dict[str, Any], Any, Any, Any, Dict[str, Any]]:
        """(stacked obs, rewards, terminated, truncated, infos in Gymnasium's vector layout)."""
    def close(self) -> None:
        """Ends every episode and stops the workers; idempotent."""
    def _facts(self) -> Dict[str, Any]:
        """Env 0's scenario facts (the spaces)."""
    def _env_facts(self) -> List[Dict[str, Any]]:
        """Each env's scenario facts."""
