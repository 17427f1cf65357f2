"""Demand against capacity, instant by instant: violations with their spans, and margins.

Every limit (:mod:`hydrotraj.limits`) is a utilisation ratio series (N,): demand / capacity,
so that a ratio above 1 is a violation. A :class:`Violation` is a (limit, component) whose
ratio exceeds 1 somewhere, with its time spans (crossings interpolated between samples), the
worst ratio and where that happens; a :class:`Margin` is the worst ratio of every limit.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import TYPE_CHECKING, Protocol

import numpy as np

if TYPE_CHECKING:
    import pandas

RATIO_TOLERANCE = 1e-9
"""A ratio counts as above 1 only beyond 1 + this: round-off at a limit met exactly is fine."""


class Judged(Protocol):
    """What the verdict needs of a limit: its kind, component, joint and (N,) ratio series."""

    kind: str
    component: str
    joint: str | None
    ratio: np.ndarray


@dataclass(frozen=True)
class Violation:
    """A limit exceeded somewhere along the trajectory.

    Attributes:
        spans: [(t_start, t_end)] in s where the ratio is above 1.
        worst_ratio: the largest demand / capacity; t_worst: when (s); sample: its index.
        q_worst: joint positions at t_worst (rad or m), by joint name.
        load_position: (3,) the load point at t_worst, base frame (m): the load's centre of
            mass, or the load link's origin for the bare machine.
    """

    limit: str
    component: str
    joint: str | None
    spans: tuple[tuple[float, float], ...]
    worst_ratio: float
    t_worst: float
    sample: int
    q_worst: dict[str, float] = field(default_factory=dict)
    load_position: tuple[float, float, float] = (math.nan, math.nan, math.nan)

    def to_dict(self) -> dict:
        return {
            "limit": self.limit,
            "component": self.component,
            "joint": self.joint,
            "t_start": self.spans[0][0],
            "t_end": self.spans[-1][1],
            "spans": [list(s) for s in self.spans],
            "worst_ratio": _finite_or_none(self.worst_ratio),
            "t_worst": self.t_worst,
            "q_worst": self.q_worst,
            "load_position": list(self.load_position),
        }


@dataclass(frozen=True)
class Margin:
    """The worst utilisation of one (limit, component) over the whole trajectory.

    ``sample`` is the index of the worst instant ``t_worst``.
    """

    limit: str
    component: str
    joint: str | None
    worst_ratio: float
    t_worst: float
    sample: int = 0


class Violations(tuple):
    """The violations of a verdict (a tuple of :class:`Violation`, worst first)."""

    __slots__ = ()

    def to_pandas(self) -> pandas.DataFrame:
        """One row per time span where a limit is exceeded: limit, component, joint,
        t_start, t_end (s), worst_ratio and t_worst (s) of its violation, worst first."""
        import pandas as pd

        rows = [
            (v.limit, v.component, v.joint, t0, t1, v.worst_ratio, v.t_worst)
            for v in self
            for t0, t1 in v.spans
        ]
        columns = ["limit", "component", "joint", "t_start", "t_end", "worst_ratio", "t_worst"]
        return pd.DataFrame(rows, columns=columns)


class Limits(tuple):
    """Every (limit, component) of a verdict with its worst ratio (a tuple of
    :class:`Margin`, worst first: the JSON's ``limits``)."""

    __slots__ = ()

    def to_pandas(self) -> pandas.DataFrame:
        """One row per limit: limit, component, joint, worst_ratio, t_worst (s)."""
        import pandas as pd

        rows = [(m.limit, m.component, m.joint, m.worst_ratio, m.t_worst) for m in self]
        return pd.DataFrame(rows, columns=["limit", "component", "joint", "worst_ratio", "t_worst"])


class Margins(Mapping):
    """Component -> its worst ratio over all its limits (read-only, worst first)."""

    def __init__(self, worst: dict[str, float]) -> None:
        self._worst = MappingProxyType(dict(sorted(worst.items(), key=lambda kv: -kv[1])))

    def __getitem__(self, component: str) -> float:
        return self._worst[component]

    def __iter__(self):
        return iter(self._worst)

    def __len__(self) -> int:
        return len(self._worst)

    def __repr__(self) -> str:
        return f"Margins({dict(self._worst)!r})"

    def to_pandas(self) -> pandas.DataFrame:
        """One row per component: component, worst_ratio."""
        import pandas as pd

        return pd.DataFrame(list(self._worst.items()), columns=["component", "worst_ratio"])


@dataclass(frozen=True)
class Verdict:
    """Feasible or not, why, and with what margins.

    Attributes:
        duration_s: total duration of the run (s).
        violations: exceeded limits, worst first.
        limits: every (limit, component) with its worst ratio, worst first (the JSON's
            ``limits``); :attr:`margins` the worst ratio of each component (its ``margins``).
        shortest_duration_s: the shortest duration feasible under uniform time scaling of this
            path and profile (s), from which every longer one is feasible too. None when

            - it was not computed (``shortest_reason`` empty): ``check(..., shortest=False)``,
              ``evaluate`` (the core judges one trajectory), a time-optimal run's re-check;
            - no duration is feasible: the path leaves a cylinder's stroke, a length table or
              a joint's range (no speed helps), or an actuator or pump is overloaded even at
              rest (the load's weight alone; a lever arm that vanishes);
            - no limit depends on the speed along the path (a path that does not move):
              every duration is feasible;
            - no stretched duration passed the re-check at the task's sampling (8 rounds).

            ``shortest_reason`` says which.
        shortest_reason: what sets the shortest duration (``"main_pump flow"``), or why there
            is none (``"the path leaves the stroke of lift_cylinder at any speed"``); empty
            when it was not computed.
        notes: what a reader must know to read the verdict right: limits that were not
            checked (no pump), a path point that had several solutions.
    """

    duration_s: float
    violations: tuple[Violation, ...]
    limits: tuple[Margin, ...]
    shortest_duration_s: float | None = None
    shortest_reason: str = ""
    notes: tuple[str, ...] = ()

    @property
    def feasible(self) -> bool:
        return not self.violations

    def __repr__(self) -> str:
        """One line: the verdict, what is exceeded, the shortest duration."""
        if self.feasible:
            head = "FEASIBLE"
        else:
            worst = ", ".join(
                f"{v.component} {v.limit} {v.worst_ratio:.0%}" for v in self.violations[:3]
            )
            more = f" and {len(self.violations) - 3} more" if len(self.violations) > 3 else ""
            head = f"NOT FEASIBLE ({worst}{more})"
        shortest = (
            f"; shortest {self.shortest_duration_s:.2f} s"
            if self.shortest_duration_s is not None
            else ""
        )
        return f"<Verdict {self.duration_s:g} s: {head}{shortest}>"

    def with_shortest(self, duration_s: float | None, reason: str) -> Verdict:
        """The same verdict with the shortest feasible duration filled in."""
        return dataclasses.replace(self, shortest_duration_s=duration_s, shortest_reason=reason)

    def __post_init__(self) -> None:
        # The collections the JSON has, each with its table (to_pandas), however made.
        object.__setattr__(self, "violations", Violations(self.violations))
        object.__setattr__(self, "limits", Limits(self.limits))

    @property
    def margins(self) -> Margins:
        """Component -> its worst ratio over all its limits, worst first: a read-only
        mapping, the JSON's ``margins`` (``to_pandas()``: one row per component)."""
        return Margins(self.component_margins())

    def component_margins(self) -> dict[str, float]:
        """Worst ratio of each component over all its limits."""
        worst: dict[str, float] = {}
        for m in self.limits:
            worst[m.component] = max(worst.get(m.component, -math.inf), m.worst_ratio)
        return worst

    def to_dict(self) -> dict:
        return {
            "duration_s": self.duration_s,
            "feasible": self.feasible,
            "violations": [v.to_dict() for v in self.violations],
            "margins": {k: _finite_or_none(v) for k, v in self.component_margins().items()},
            "limits": [
                {
                    "limit": m.limit,
                    "component": m.component,
                    "joint": m.joint,
                    "worst_ratio": _finite_or_none(m.worst_ratio),
                    "t_worst": m.t_worst,
                }
                for m in self.limits
            ],
            "shortest_duration_s": self.shortest_duration_s,
            "shortest_reason": self.shortest_reason,
            "notes": list(self.notes),
        }


def _finite_or_none(value: float) -> float | None:
    return float(value) if math.isfinite(value) else None


def spans_above_one(t: np.ndarray, ratio: np.ndarray) -> tuple[tuple[float, float], ...]:
    """Time spans (s) where ``ratio`` > 1, with the crossings interpolated linearly."""
    above = ratio > 1.0 + RATIO_TOLERANCE
    if not above.any():
        return ()
    edges = np.diff(above.astype(np.int8))
    starts = list(np.flatnonzero(edges == 1) + 1)
    ends = list(np.flatnonzero(edges == -1))
    if above[0]:
        starts.insert(0, 0)
    if above[-1]:
        ends.append(len(t) - 1)
    return tuple(
        (
            _crossing(t, ratio, s - 1, s) if s > 0 else float(t[0]),
            _crossing(t, ratio, e, e + 1) if e < len(t) - 1 else float(t[-1]),
        )
        for s, e in zip(starts, ends, strict=True)
    )


def _crossing(t: np.ndarray, ratio: np.ndarray, i: int, j: int) -> float:
    """Instant between samples i and j where the ratio passes 1 (a sample's own instant when
    within round-off of it)."""
    ri, rj = ratio[i], ratio[j]
    if not (math.isfinite(ri) and math.isfinite(rj)) or ri == rj:
        return float(t[j] if ri <= 1 else t[i])
    crossing = float(t[i] + (1.0 - ri) / (rj - ri) * (t[j] - t[i]))
    for end in (t[i], t[j]):
        if abs(crossing - end) <= 1e-9 * max(1.0, abs(float(t[-1]))):
            return float(end)
    return crossing


def judge(t: np.ndarray, limits: Sequence[Judged]) -> tuple[list[Violation], list[Margin]]:
    """Violations (worst first, without pose details) and margins of every limit.

    A NaN ratio (demand undefined) counts as infinitely exceeded, never as fine.
    """
    if not limits:
        return [], []
    ratios = np.array([limit.ratio for limit in limits])  # (L, N): one pass for every limit
    ratios[np.isnan(ratios)] = np.inf
    worst = np.argmax(ratios, axis=1)
    worst_ratios = ratios[np.arange(len(limits)), worst]
    violations, margins = [], []
    for limit, ratio, i, worst_ratio in zip(limits, ratios, worst, worst_ratios, strict=True):
        sample, value, t_worst = int(i), float(worst_ratio), float(t[i])
        margins.append(Margin(limit.kind, limit.component, limit.joint, value, t_worst, sample))
        if value > 1.0 + RATIO_TOLERANCE:
            spans = spans_above_one(t, ratio)
            violations.append(
                Violation(limit.kind, limit.component, limit.joint, spans, value, t_worst, sample)
            )
    violations.sort(key=lambda v: -v.worst_ratio)
    margins.sort(key=lambda m: -m.worst_ratio)
    return violations, margins
