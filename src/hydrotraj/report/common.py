"""Formatting shared by the terminal view and the HTML report: demand and capacity at the
worst instant and the distance to the nearer end stop (asked of the limit), the shortest
duration as people read it. Computes nothing new and prints nothing."""

from __future__ import annotations

import math

from hydrotraj.limits.base import GeometricLimit, StopDistance
from hydrotraj.result import Result


def demand_and_capacity(result: Result, kind: str, component: str, sample: int) -> tuple[str, str]:
    """Demand at a sample and the capacity it is compared with, in display units."""
    limit = result.limit(kind, component)
    if limit is None:
        return "", ""
    return limit.demand_text(sample), limit.capacity_text(sample)


def end_stop(result: Result, kind: str, component: str, sample: int) -> StopDistance | None:
    """The distance to the nearer end stop at a sample (SI, and in words), or None for a limit
    that has no end stops (pressures, flows, power, speeds) or is not checked."""
    limit = result.limit(kind, component)
    if not isinstance(limit, GeometricLimit):
        return None
    return limit.stop(sample)


def end_stop_text(result: Result, kind: str, component: str, sample: int) -> str:
    """``"41.0 mm to the retracted end"``, ``"12.3 mm beyond the extended end"``,
    ``"5.0° to the upper end"``; empty for a limit without end stops."""
    stop = end_stop(result, kind, component, sample)
    return "" if stop is None else stop.text


def shortest_display(duration_s: float) -> str:
    """A shortest duration for people: rounded *up* to 0.01 s, so typing it back stays feasible."""
    return f"{math.ceil(duration_s * 100 - 1e-9) / 100:.2f} s"
