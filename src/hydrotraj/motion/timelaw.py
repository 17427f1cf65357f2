"""Time laws: when the path is where. s(t), ṡ(t), s̈(t) for t in [0, T].

A trajectory is a path q(s) traversed by a time law: qd = q'(s) ṡ and
qdd = q''(s) ṡ² + q'(s) s̈. The uniform law s = t/T is the task's own timing; a law from a
time-optimal parameterization is another. Every law can be stretched uniformly by a factor k
(t -> k t), which divides rates by k and accelerations by k².

Shapes: t (N,) in s; s (N,) dimensionless; ṡ (N,) in 1/s; s̈ (N,) in 1/s².
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from numbers import Real
from typing import Protocol

import numpy as np

from hydrotraj.errors import DomainError
from hydrotraj.text import shown


class DurationError(DomainError):
    """A duration that is not a positive finite number of seconds."""


class TimeLaw(Protocol):
    """What the sampling needs of a time law."""

    @property
    def duration_s(self) -> float: ...

    def at(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """s, ṡ, s̈ (N,) at (N,) instants t in [0, T]."""
        ...

    def instants(self, s: np.ndarray) -> np.ndarray:
        """(M,) instants at which the path parameter takes the (M,) values s."""
        ...

    def scaled(self, k: float) -> TimeLaw:
        """The same law stretched to k times the duration."""
        ...

    def jump_instants(self) -> np.ndarray:
        """(J,) interior instants where s̈ jumps (sampled on both sides); may be empty."""
        ...


@dataclass(frozen=True)
class UniformTimeLaw:
    """s = t / T: the path at constant parameter speed, the task's own timing."""

    duration_s: float

    def __post_init__(self) -> None:
        d = self.duration_s
        if isinstance(d, bool) or not isinstance(d, Real) or not (math.isfinite(d) and d > 0):
            raise DurationError(
                "duration_s", f"expected a positive finite number of seconds, found {shown(d)}"
            )

    def at(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        t = np.asarray(t, dtype=float)
        return t / self.duration_s, np.full(t.shape, 1.0 / self.duration_s), np.zeros(t.shape)

    def instants(self, s: np.ndarray) -> np.ndarray:
        return np.asarray(s, dtype=float) * self.duration_s

    def scaled(self, k: float) -> UniformTimeLaw:
        return UniformTimeLaw(self.duration_s * k)

    def jump_instants(self) -> np.ndarray:
        return np.empty(0)


class TimeLawError(DomainError):
    """A path-speed profile that is not a motion (negative, not finite, or at rest inside)."""


@dataclass(frozen=True, eq=False)
class GridTimeLaw:
    """s(t) from the squared path speed x = ṡ² at grid points, s̈ constant between them.

    This is the form a time-optimal parameterization gives (TOPP-RA's x_{i+1} = x_i + 2 Δ_i
    u_i): between grid points s and s̈ = u_i are exact, ṡ is linear in t, and segment i takes
    2 Δ_i / (ṡ_i + ṡ_{i+1}). s̈ jumps at the grid instants, which the sampling takes on both
    sides.

    Attributes:
        grid: (G,) path parameters, from 0 to 1, increasing.
        x: (G,) ṡ² there (1/s²); no two neighbours both zero.
    """

    grid: np.ndarray
    x: np.ndarray
    _speed: np.ndarray = field(init=False, repr=False)
    _u: np.ndarray = field(init=False, repr=False)
    _t: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        grid = np.array(self.grid, dtype=float)
        x = np.array(self.x, dtype=float)
        if grid.ndim != 1 or len(grid) < 2 or x.shape != grid.shape:
            raise TimeLawError("x", "expected (G,) squared path speeds at G >= 2 grid points")
        if grid[0] != 0.0 or grid[-1] != 1.0 or np.any(np.diff(grid) <= 0):
            raise TimeLawError("grid", "expected path parameters increasing from 0 to 1")
        if not np.all(np.isfinite(x)) or np.any(x < 0):
            raise TimeLawError("x", "squared path speeds must be finite and not negative")
        speed = np.sqrt(x)
        pair = speed[:-1] + speed[1:]
        if np.any(pair <= 0):
            i = int(np.argmax(pair <= 0))
            raise TimeLawError("x", f"the path stands still between s = {grid[i]:g} and the next")
        spans = np.diff(grid)
        for name, value in (
            ("grid", grid),
            ("x", x),
            ("_speed", speed),
            ("_u", np.diff(x) / (2.0 * spans)),
            ("_t", np.concatenate([[0.0], np.cumsum(2.0 * spans / pair)])),
        ):
            value.setflags(write=False)
            object.__setattr__(self, name, value)

    @property
    def duration_s(self) -> float:
        return float(self._t[-1])

    @property
    def grid_instants(self) -> np.ndarray:
        """(G,) instants of the grid points (s)."""
        return self._t

    def segments(self, t: np.ndarray) -> np.ndarray:
        """(N,) grid segment of each of (N,) instants; the first of an instant given twice is
        its left limit."""
        grid_t = self.grid_instants
        last = len(grid_t) - 2
        seg = np.clip(np.searchsorted(grid_t, t, side="right") - 1, 0, last)
        left = np.r_[t[1:] == t[:-1], False]
        before = np.clip(np.searchsorted(grid_t, t, side="left") - 1, 0, last)
        return np.where(left, before, seg)

    def at(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        t = np.asarray(t, dtype=float)
        seg = self.segments(t)
        u = self._u[seg]
        tau = t - self.grid_instants[seg]
        speed = np.maximum(self._speed[seg] + u * tau, 0.0)
        s = self.grid[seg] + self._speed[seg] * tau + 0.5 * u * tau * tau
        s = np.clip(s, self.grid[seg], self.grid[seg + 1])
        return s, speed, u

    def instants(self, s: np.ndarray) -> np.ndarray:
        s = np.asarray(s, dtype=float)
        seg = np.clip(np.searchsorted(self.grid, s, side="right") - 1, 0, len(self.grid) - 2)
        ds = s - self.grid[seg]
        x_at = np.maximum(self.x[seg] + 2.0 * self._u[seg] * ds, 0.0)
        pair = self._speed[seg] + np.sqrt(x_at)
        with np.errstate(divide="ignore", invalid="ignore"):
            tau = np.where(ds > 0, 2.0 * ds / pair, 0.0)
        return self.grid_instants[seg] + tau

    def scaled(self, k: float) -> GridTimeLaw:
        return GridTimeLaw(self.grid, self.x / (k * k))

    def jump_instants(self) -> np.ndarray:
        return self.grid_instants[1:-1]
