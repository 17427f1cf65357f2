"""Which limit sets the pace where: the active limits of a time-optimal motion.

Along a time-optimal motion some limit is at its capacity almost everywhere (it accelerates
as hard as one limit allows, or brakes as hard as another does, or runs at a speed limit).
At each sample of its re-check the limit with the highest ratio is the active one when that
ratio is within :data:`ACTIVE_WITHIN` of 1; consecutive samples with the same active limit
form a span.

Shapes: t, s, ratios (N,).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hydrotraj.result import Result

ACTIVE_WITHIN = 0.01
"""A limit at 99 % of its capacity or more counts as active."""


@dataclass(frozen=True)
class ActiveSpan:
    """A stretch of the path where one limit is active (s dimensionless, t in s)."""

    s_start: float
    s_end: float
    t_start: float
    t_end: float
    component: str
    limit: str

    def to_dict(self) -> dict[str, float | str]:
        return {
            "s_start": self.s_start,
            "s_end": self.s_end,
            "t_start": self.t_start,
            "t_end": self.t_end,
            "component": self.component,
            "limit": self.limit,
        }


def active_spans(result: Result, s: np.ndarray, segment: np.ndarray) -> tuple[ActiveSpan, ...]:
    """The spans of the active limits along a result sampled at path values (N,) ``s``.

    The constraints hold exactly at the grid points and a little below it between them, so
    each grid segment (``segment`` (N,), non-decreasing: the segment of each sample) is judged
    by each limit's peak in it; consecutive segments with the same active limit form a span.
    Geometric limits (stroke, joint range) never set the pace and are left out.
    """
    limits = [limit for limit in result.limits if not limit.geometric]
    if not limits:
        return ()
    ratios = np.array([np.nan_to_num(limit.ratio, nan=np.inf) for limit in limits])
    starts = np.flatnonzero(np.r_[True, np.diff(segment) != 0])
    peaks = np.maximum.reduceat(ratios, starts, axis=1)
    top = np.argmax(peaks, axis=0)
    active = peaks[top, np.arange(len(starts))] >= 1.0 - ACTIVE_WITHIN
    label = np.where(active, top, -1)
    ends = np.r_[starts[1:] - 1, len(segment) - 1]
    t = result.t
    spans = []
    first = 0
    for g in range(1, len(label) + 1):
        if g < len(label) and label[g] == label[first]:
            continue
        if label[first] >= 0:
            limit = limits[label[first]]
            i, j = starts[first], ends[g - 1]
            spans.append(
                ActiveSpan(
                    float(s[i]), float(s[j]), float(t[i]), float(t[j]), limit.component, limit.kind
                )
            )
        first = g
    return tuple(spans)
