"""Observation and action spaces in the layout of Gymnasium's ``Box``, ``Discrete``, ``Text`` and
``Dict`` (the same attributes and methods: ``shape``, ``dtype``, ``low``, ``high``, ``n``,
``contains``, ``sample``, ``seed``, ``spaces``), without depending on gymnasium, plus the units
of every field (``units``) and what a missing value looks like:

- ``Box(..., nan_ok=True)``: entries may be NaN, meaning "not measured" (a point the extraction
  did not find, features before the first measurement); every other entry is within
  ``[low, high]``;
- ``optional=True``: the value may be ``None`` (no camera frame at this instant, no velocity
  sensor configured).

Gymnasium's own ``Box`` has neither: ``ibvs.gymnasium_env`` maps these fields for a real
``gymnasium.Env``. ``observation_space(facts)`` and ``action_space(facts)`` build the spaces of
a scenario from ``Env._facts()``.
"""
from __future__ import annotations

import math
from typing import Any, Dict as _DictT, Iterator, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

__all__ = ["Space", "Box", "Discrete", "Text", "Dict", "observation_space", "action_space",
           "batch_space"]


class Space:
    """Base of the spaces: ``contains``, ``sample`` (seeded with ``seed``) and ``units``."""

    def __init__(self, shape: Optional[Tuple[int, ...]], dtype: Any, units: str = "",
                 optional: bool = False, seed: Optional[int] = None) -> None:
        """shape and dtype as Gymnasium's; units: a human-readable unit; optional: None is a
        member."""
        self.shape = shape
        self.dtype = None if dtype is None else np.dtype(dtype)
        self.units = units
        self.optional = optional
        self._rng = np.random.default_rng(seed)

    def seed(self, seed: Optional[int] = None) -> list:
        """Re-seeds sample(); returns [seed] as Gymnasium does."""
        self._rng = np.random.default_rng(seed)
        return [seed]

    @property
    def np_random(self) -> np.random.Generator:
        """The generator sample() draws from."""
        return self._rng

    def contains(self, x: Any) -> bool:
        """Whether x is a member of the space."""
        raise NotImplementedError

    def __contains__(self, x: Any) -> bool:
        """``x in space`` (contains)."""
        return self.contains(x)

    def sample(self) -> Any:
        """A random member (never None for an optional space)."""
        raise NotImplementedError


class Box(Space):
    """An n-dimensional box ``[low, high]`` of ``dtype`` (Gymnasium's ``Box``), with units, and
    ``nan_ok``: NaN entries (not measured) are members too."""

    def __init__(self, low: Union[float, Sequence, np.ndarray], high: Union[float, Sequence, np.ndarray],
                 shape: Optional[Sequence[int]] = None, dtype: Any = np.float64, units: str = "",
                 nan_ok: bool = False, optional: bool = False, seed: Optional[int] = None) -> None:
        """low/high: scalars (broadcast to shape) or arrays of the shape; dtype float64 unless
        given (uint8 for images)."""
        if shape is None:
            shape = np.shape(low) if np.ndim(low) else np.shape(high)
        shape = tuple(int(d) for d in shape)
        super().__init__(shape, dtype, units, optional, seed)
        self.low = np.full(shape, low, dtype=self.dtype) if np.ndim(low) == 0 else np.asarray(low, self.dtype)
        self.high = np.full(shape, high, dtype=self.dtype) if np.ndim(high) == 0 else np.asarray(high, self.dtype)
        if self.low.shape != shape or self.high.shape != shape:
            raise ValueError(f"Box: low {self.low.shape} and high {self.high.shape} must have shape {shape}")
        if np.any(self.low > self.high):
            raise ValueError("Box: low must be <= high")
        self.nan_ok = nan_ok

    def is_bounded(self, manner: str = "both") -> bool:
        """Whether every entry is bounded below ("below"), above ("above") or both."""
        below = bool(np.all(np.isfinite(self.low))) if self.dtype.kind == "f" else True
        above = bool(np.all(np.isfinite(self.high))) if self.dtype.kind == "f" else True
        return {"both": below and above, "below": below, "above": above}[manner]

    def contains(self, x: Any) -> bool:
        """Member: an array (or a number for shape ()) of this shape, castable to dtype, within
        [low, high] (NaN allowed with nan_ok; None with optional)."""
        if x is None:
            return self.optional
        if isinstance(x, (bool, np.bool_)):
            return False
        a = np.asarray(x)
        if a.shape != self.shape:
            return False
        if not np.can_cast(a.dtype, self.dtype, casting="same_kind"):
            return False
        ok = (a >= self.low) & (a <= self.high)
        if self.nan_ok and a.dtype.kind == "f":
            ok |= np.isnan(a)
        return bool(np.all(ok))

    def sample(self) -> np.ndarray:
        """Uniform in a bounded box; normal (σ = 1) around a finite bound or 0 when unbounded."""
        lo, hi = self.low.astype(np.float64), self.high.astype(np.float64)
        out = self._rng.standard_normal(self.shape)
        both = np.isfinite(lo) & np.isfinite(hi)
        out[both] = self._rng.uniform(lo[both], hi[both])
        only_lo = np.isfinite(lo) & ~np.isfinite(hi)
        out[only_lo] = lo[only_lo] + self._rng.exponential(size=int(only_lo.sum()))
        only_hi = ~np.isfinite(lo) & np.isfinite(hi)
        out[only_hi] = hi[only_hi] - self._rng.exponential(size=int(only_hi.sum()))
        if self.dtype.kind in "iu":
            out = np.floor(out)
        return np.clip(out, lo, hi).astype(self.dtype)

    def __repr__(self) -> str:
        """Box(low, high, shape, dtype, units)."""
        lo = self.low.min() if self.low.size else 0
        hi = self.high.max() if self.high.size else 0
        return f"Box({lo}, {hi}, {self.shape}, {self.dtype}, units={self.units!r})"


class Discrete(Space):
    """The integers ``start .. start + n - 1`` (Gymnasium's ``Discrete``); Python and numpy bools
    are members of ``Discrete(2)`` (False = 0, True = 1)."""

    def __init__(self, n: int, start: int = 0, units: str = "", seed: Optional[int] = None) -> None:
        """n values from start."""
        super().__init__((), np.int64, units, False, seed)
        self.n = int(n)
        self.start = int(start)

    def contains(self, x: Any) -> bool:
        """Member: an integer (or bool) in range."""
        if isinstance(x, (bool, int, np.integer, np.bool_)) or (isinstance(x, np.ndarray) and x.shape == ()
                                                                and x.dtype.kind in "biu"):
            v = int(x)
            return self.start <= v < self.start + self.n
        return False

    def sample(self) -> np.int64:
        """A uniform member."""
        return np.int64(self.start + self._rng.integers(self.n))

    def __repr__(self) -> str:
        """Discrete(n)."""
        return f"Discrete({self.n})"


class Text(Space):
    """Strings of at most ``max_length`` characters (Gymnasium's ``Text``); ``values`` lists the
    strings the field takes (documentation; contains() accepts any short string)."""

    def __init__(self, max_length: int = 32, values: Sequence[str] = (), units: str = "",
                 seed: Optional[int] = None) -> None:
        """max_length characters; values: the known strings."""
        super().__init__(None, None, units, False, seed)
        self.max_length = int(max_length)
        self.min_length = 0
        self.values = tuple(values)

    def contains(self, x: Any) -> bool:
        """Member: a str of at most max_length characters."""
        return isinstance(x, str) and len(x) <= self.max_length

    def sample(self) -> str:
        """One of values (or a random lowercase word)."""
        if self.values:
            return self.values[int(self._rng.integers(len(self.values)))]
        return "".join(chr(97 + int(c)) for c in self._rng.integers(26, size=8))

    def __repr__(self) -> str:
        """Text(max_length)."""
        return f"Text({self.max_length})"


class Dict(Space, Mapping):
    """A dict of spaces (Gymnasium's ``Dict``): ``spaces`` maps each key to its space."""

    def __init__(self, spaces: Mapping[str, Space], seed: Optional[int] = None) -> None:
        """spaces: key -> Space (order kept)."""
        super().__init__(None, None, "", False, seed)
        self.spaces: _DictT[str, Space] = dict(spaces)

    def seed(self, seed: Optional[int] = None) -> list:
        """Seeds every sub-space from one generator."""
        super().seed(seed)
        seeds = [seed]
        for s in self.spaces.values():
            seeds += s.seed(int(self._rng.integers(2**31)) if seed is not None else None)
        return seeds

    def contains(self, x: Any) -> bool:
        """Member: a dict with exactly these keys, each value a member of its space."""
        return (isinstance(x, Mapping) and set(x.keys()) == set(self.spaces)
                and all(s.contains(x[k]) for k, s in self.spaces.items()))

    def sample(self) -> dict:
        """A member (each field sampled)."""
        return {k: s.sample() for k, s in self.spaces.items()}

    def __getitem__(self, key: str) -> Space:
        """The space of a key."""
        return self.spaces[key]

    def __iter__(self) -> Iterator[str]:
        """The keys."""
        return iter(self.spaces)

    def __len__(self) -> int:
        """The number of keys."""
        return len(self.spaces)

    def __repr__(self) -> str:
        """Dict(key: space, ...)."""
        return "Dict(" + ", ".join(f"{k!r}: {s}" for k, s in self.spaces.items()) + ")"


# ---- The spaces of a scenario ----------------------------------------------------------------

INF = math.inf
PHASES = ("servoing", "landing", "landed")
POINT_STATUSES = ("found", "completed", "not_found", "no_image")


def _vec(units: str, n: int = 3, nan_ok: bool = False, optional: bool = False,
         low: float = -INF, high: float = INF) -> Box:
    """An unbounded (or bounded) float64 vector field."""
    return Box(low, high, (n,), np.float64, units, nan_ok=nan_ok, optional=optional)


def observation_space(facts: Mapping[str, Any]) -> Dict:
    """The space of Env's observation dict for a scenario (facts from Env._facts()): every key
    step() and reset() return, its shape, dtype, bounds and units. Frames: N north-east-down
    inertial, V the virtual camera (yaw of the camera, c3 down), B body; image axes (2.16)."""
    h, w = int(facts["height_px"]), int(facts["width_px"])
    camera = bool(facts["camera_enabled"])
    image = (Box(0, 255, (h, w), np.uint8, "grey level (row, column), top-left origin", optional=True)
             if camera else Box(0, 255, (0, 0), np.uint8, "no camera: always None", optional=True))
    euler = Box(-math.pi, math.pi, (3,), np.float64, "rad (roll, pitch, yaw; ZYX)")
    return Dict({
        "t_s": Box(0.0, float(facts["duration_s"]) + 1e-9, (), np.float64, "s (simulated time)"),
        "image": image,
        "image_t_s": Box(-INF, INF, (), np.float64, "s (measurement time of the frame)", optional=True),
        "points_px": Box(-INF, INF, (4, 2), np.float64, "px (column, row) of the 4 disc centres",
                         nan_ok=True),
        "points_status": Text(32, POINT_STATUSES, "extraction status"),
        "features": Box(-INF, INF, (4,), np.float64, "s1, s2, s3 (1), s4 (rad): image moments (2.27)",
                        nan_ok=True),
        "features_valid": Discrete(2, units="bool"),
        "features_t_s": Box(-INF, INF, (), np.float64, "s (measurement time of the features)", nan_ok=True),
        "features_predicted": Discrete(2, units="bool"),
        "velocity_estimate_V": _vec("m/s in V (observer estimate)", nan_ok=True),
        "imu": Dict({
            "euler_rpy_rad": euler,
            "euler_rate_radps": _vec("rad/s (Euler angle rates)"),
            "gyro_B_radps": _vec("rad/s in B"),
            "specific_force_B_mps2": _vec("m/s^2 in B"),
        }),
        "velocity_sensor_V": _vec("m/s in V (velocity sensor)", optional=True),
        "truth": Dict({
            "position_N_m": _vec("m in N"),
            "velocity_N_mps": _vec("m/s in N"),
            "euler_rpy_rad": euler,
            "body_rates_B_radps": _vec("rad/s in B"),
            "velocity_V_relative_mps": _vec("m/s in V, relative to the board"),
            "points_px": Box(-INF, INF, (4, 2), np.float64, "px, true disc centres (NaN behind the camera)",
                             nan_ok=True),
            "target_position_N_m": _vec("m in N (board frame origin)"),
        }),
        "phase": Text(32, PHASES, "mission phase"),
    })


def action_space(facts: Mapping[str, Any]) -> Box:
    """The command box u = (psi_rate_radps, f1_mps2, f2_mps2, f3_mps2) of (3.3), f in V:
    |psi_rate| Ts <= pi (the yaw reference (3.24) wraps beyond), |f1|, |f2| <= T_max/m, f3 in
    [g - T_max/m, g - T_min/m] with T the collective rotor thrust range. Outside: ValueError,
    or clipped with clip_actions=True."""
    return Box(np.array(facts["action_low"]), np.array(facts["action_high"]), (4,), np.float64,
               "rad/s, m/s^2, m/s^2, m/s^2 (psi_rate, f1, f2, f3 in V)")


def batch_space(space: Space, n: int) -> Space:
    """The space of n stacked members (VectorEnv): a Box gains a leading axis n (an absent
    optional image is zeros, an absent optional number or vector NaN); Discrete becomes an
    int64 Box of shape (n,) (bools as np.bool_ arrays); Text a numpy str array of shape (n,);
    Dict the Dict of the batched fields."""
    if isinstance(space, Dict):
        return Dict({k: batch_space(s, n) for k, s in space.spaces.items()})
    if isinstance(space, Box):
        nan_ok = space.nan_ok or (space.optional and space.dtype.kind == "f")
        return Box(np.broadcast_to(space.low, (n,) + space.shape), np.broadcast_to(space.high, (n,) + space.shape),
                   (n,) + space.shape, space.dtype, space.units, nan_ok=nan_ok)
    if isinstance(space, Discrete):
        return Box(space.start, space.start + space.n - 1, (n,), np.int64, space.units)
    if isinstance(space, Text):
        return _TextBatch(n, space)
    raise TypeError(f"batch_space: unsupported space {space!r}")


class _TextBatch(Space):
    """n strings as a numpy array of str (VectorEnv's points_status and phase)."""

    def __init__(self, n: int, text: Text) -> None:
        """n members of text."""
        super().__init__((n,), None, text.units)
        self.text = text

    def contains(self, x: Any) -> bool:
        """Member: an array of n str, each a member of the Text space."""
        a = np.asarray(x)
        return a.shape == self.shape and a.dtype.kind == "U" and all(self.text.contains(str(v)) for v in a)

    def sample(self) -> np.ndarray:
        """n sampled strings."""
        return np.array([self.text.sample() for _ in range(self.shape[0])])
