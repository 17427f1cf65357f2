"""Time laws: when the path is where. s(t), ṡ(t), s̈(t) for t in [0, T].

A trajectory is a path q(s) traversed by a time law: qd = q'(s) ṡ and
qdd = q''(s) ṡ² + q'(s) s̈. The uniform law s = t/T is the task's own timing; a law from a
time-optimal parameterization is another. Every law can be stretched uniformly by a factor k
(t -> k t), which divides rates by k and accelerations by k².

Shapes: t (N,) in s; s (N,) dimensionless; ṡ (N,) in 1/s; s̈ (N,) in 1/s².
"""

from __future__ import annotations

import math
from dataclasses import dataclass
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
