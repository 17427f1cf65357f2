"""Formatting shared by the terminal view and the HTML report: demand and capacity at the
worst instant (asked of the limit), the shortest duration as people read it. Computes nothing
new and prints nothing."""

from __future__ import annotations

import math

from hydrotraj.result import Result


def demand_and_capacity(result: Result, kind: str, component: str, sample: int) -> tuple[str, str]:
    """Demand at a sample and the capacity it is compared with, in display units."""
    limit = result.limit(kind, component)
    if limit is None:
        return "", ""
    return limit.demand_text(sample), limit.capacity_text(sample)


def shortest_display(duration_s: float) -> str:
    """A shortest duration for people: rounded *up* to 0.01 s, so typing it back stays feasible."""
    return f"{math.ceil(duration_s * 100 - 1e-9) / 100:.2f} s"
