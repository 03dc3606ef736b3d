"""An optional thin adapter: ``make(scenario, overrides)`` returns a real ``gymnasium.Env`` where
gymnasium is importable (the package itself never needs it).

Gymnasium's ``Box`` has no "not measured" (NaN) entries and no absent (None) values, and its
environment checker wants only numeric spaces, so the adapter's observation keeps the fields a
policy may use, made total:

- ``image``: (H, W) uint8, zeros when no frame was delivered (``image_valid`` 0);
- ``features`` (4), ``velocity_estimate_V`` (3): 0 where NaN, with ``features_valid``;
- ``points_px`` (4, 2): -1 where the point was not found;
- ``euler_rpy_rad``, ``euler_rate_radps``, ``gyro_B_radps``, ``specific_force_B_mps2`` (3 each,
  the IMU);

as float64 Boxes (uint8 for the image) and Discrete(2) flags. The truth and the full ibvs
observation are in ``info["ibvs_obs"]``. The action space is ibvs's (float64 Box of (3.3)).
"""
from __future__ import annotations

from typing import Any, Optional, Sequence, Tuple

import numpy as np

from . import Env

__all__ = ["make", "policy_observation"]


def policy_observation(obs: dict, height: int, width: int) -> dict:
    """The adapter's observation from an ibvs observation (see the module doc)."""
    image = obs["image"]
    features = np.asarray(obs["features"], np.float64)
    velocity = np.asarray(obs["velocity_estimate_V"], np.float64)
    points = np.asarray(obs["points_px"], np.float64)
    imu = obs["imu"]
    return {
        "image": np.zeros((height, width), np.uint8) if image is None else np.array(image),
        "image_valid": np.int64(image is not None),
        "features": np.nan_to_num(features, nan=0.0),
        "features_valid": np.int64(bool(obs["features_valid"])),
        "velocity_estimate_V": np.nan_to_num(velocity, nan=0.0),
        "points_px": np.where(np.isnan(points), -1.0, points),
        "euler_rpy_rad": np.asarray(imu["euler_rpy_rad"], np.float64),
        "euler_rate_radps": np.asarray(imu["euler_rate_radps"], np.float64),
        "gyro_B_radps": np.asarray(imu["gyro_B_radps"], np.float64),
        "specific_force_B_mps2": np.asarray(imu["specific_force_B_mps2"], np.float64),
    }


def make(scenario: str, overrides: Sequence[str] = (), clip_actions: bool = False) -> Any:
    """A ``gymnasium.Env`` flying ``scenario`` with external commands (ImportError naming the
    alternative when gymnasium is not installed)."""
    try:
        import gymnasium
        from gymnasium import spaces as gs
    except ImportError as e:  # pragma: no cover - depends on the machine
        raise ImportError("ibvs.gymnasium_env needs gymnasium (not a dependency of ibvs); "
                          "ibvs.Env offers the same loop with ibvs.spaces") from e

    class IbvsGymnasiumEnv(gymnasium.Env):
        """ibvs.Env behind Gymnasium's Env interface (observation: see ibvs.gymnasium_env)."""

        metadata = {"render_modes": []}

        def __init__(self) -> None:
            """Loads the scenario and declares the spaces."""
            super().__init__()
            self._env = Env(scenario, overrides, external=True, clip_actions=clip_actions)
            facts = self._env._facts()
            self._h, self._w = int(facts["height_px"]), int(facts["width_px"])
            a = self._env.action_space
            self.action_space = gs.Box(a.low, a.high, a.shape, np.float64)
            inf = np.inf

            def vec(n: int) -> Any:
                """An unbounded float64 vector of n."""
                return gs.Box(-inf, inf, (n,), np.float64)

            self.observation_space = gs.Dict({
                "image": gs.Box(0, 255, (self._h, self._w), np.uint8),
                "image_valid": gs.Discrete(2),
                "features": vec(4),
                "features_valid": gs.Discrete(2),
                "velocity_estimate_V": vec(3),
                "points_px": gs.Box(-inf, inf, (4, 2), np.float64),
                "euler_rpy_rad": gs.Box(-np.pi, np.pi, (3,), np.float64),
                "euler_rate_radps": vec(3),
                "gyro_B_radps": vec(3),
                "specific_force_B_mps2": vec(3),
            })

        def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None) -> Tuple[dict, dict]:
            """gymnasium.Env.reset: seeds np_random too."""
            super().reset(seed=seed)
            obs, info = self._env.reset(seed=seed)
            info["ibvs_obs"] = obs
            return policy_observation(obs, self._h, self._w), info

        def step(self, action: Any) -> Tuple[dict, float, bool, bool, dict]:
            """gymnasium.Env.step."""
            obs, reward, terminated, truncated, info = self._env.step(np.asarray(action, np.float64))
            info["ibvs_obs"] = obs
            return policy_observation(obs, self._h, self._w), float(reward), bool(terminated), bool(truncated), info

        def close(self) -> None:
            """Ends the episode; idempotent."""
            self._env.close()

    return IbvsGymnasiumEnv()
