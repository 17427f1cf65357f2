"""Each limit's worst ratio over a range of durations of one path and profile.

The same path timed by the task's profile, stretched uniformly to each duration and
evaluated at the task's sampling: how each limit's worst utilisation falls as the motion
slows, beside the shortest feasible duration (:mod:`hydrotraj.shortest`). Flows scale as
1/T and dynamic forces as 1/T², so a dense set of durations draws smooth curves for little
(one evaluation each, a few ms).

Shapes: durations_s (D,) s; worst_ratio (D, L) for L (limit, component) pairs.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from hydrotraj.motion.path import JointPath
from hydrotraj.motion.timelaw import UniformTimeLaw
from hydrotraj.motion.trajectory import MAX_SAMPLES, sample_count
from hydrotraj.plant.params import Params
from hydrotraj.plant.plant import Plant
from hydrotraj.shortest import check_path

if TYPE_CHECKING:
    import pandas
    from matplotlib.figure import Figure

SCAN_POINTS = 40
"""Durations evaluated between the ends of a scan (besides the ones asked for)."""


@dataclass(frozen=True, eq=False)
class DurationScan:
    """Worst ratios of every limit at D durations.

    Attributes:
        durations_s: (D,) increasing durations (s).
        limits: (L,) the (limit kind, component) pairs, in the order of the columns.
        worst_ratio: (D, L) each limit's worst demand / capacity at each duration.
        asked_s: the durations the user asked for (s), all among ``durations_s``.
        shortest_s: the shortest feasible duration (s), None if there is none or it was not
            computed; shortest_reason: what sets it, or why there is none.
    """

    durations_s: np.ndarray
    limits: tuple[tuple[str, str], ...]
    worst_ratio: np.ndarray
    asked_s: tuple[float, ...]
    shortest_s: float | None
    shortest_reason: str

    def __repr__(self) -> str:
        shortest = "none" if self.shortest_s is None else f"{self.shortest_s:.2f} s"
        return (
            f"<DurationScan {len(self.durations_s)} durations × {len(self.limits)} limits, "
            f"asked {', '.join(f'{d:g}' for d in self.asked_s)} s; shortest {shortest}>"
        )

    @property
    def feasible(self) -> np.ndarray:
        """(D,) True where no limit exceeds its capacity (1 + 1e-9, as the verdict)."""
        return np.all(self.worst_ratio <= 1.0 + 1e-9, axis=1)

    def plot(self) -> Figure:
        """The report's figure of the scan: each limit's worst ratio against the duration,
        the shortest feasible duration marked (a matplotlib Figure)."""
        from hydrotraj.report.figures import limits_vs_duration

        return limits_vs_duration(self).figure

    def to_pandas(self) -> pandas.DataFrame:
        """One row per duration: ``duration_s`` and a ``<kind>.<component>`` column each."""
        import pandas as pd

        columns = {"duration_s": self.durations_s}
        for j, (kind, component) in enumerate(self.limits):
            columns[f"{kind}.{component}"] = self.worst_ratio[:, j]
        return pd.DataFrame(columns)


def scan_grid(asked_s: Sequence[float], shortest_s: float | None) -> np.ndarray:
    """Durations from 15 % below the shortest of ``asked_s`` and ``shortest_s`` to 15 %
    above the longest, spaced evenly, with the asked ones and the shortest included."""
    marks = [*asked_s, *([] if shortest_s is None else [shortest_s])]
    low, high = 0.85 * min(marks), 1.15 * max(marks)
    grid = np.linspace(low, high, SCAN_POINTS)
    return np.unique(np.concatenate([grid, np.asarray(marks, dtype=float)]))


def scan_durations(
    plant: Plant,
    params: Params,
    path: JointPath,
    sample_rate_hz: float,
    asked_s: Sequence[float],
    shortest_s: float | None,
    shortest_reason: str,
    around: bool = False,
) -> DurationScan:
    """Evaluate ``path`` uniformly timed over the durations asked (increasing, each once),
    or with ``around`` over every duration of :func:`scan_grid`.

    Durations whose sampling would exceed the trajectory's sample bound are left out.
    """
    rows, kept, keys = [], [], None
    durations = scan_grid(asked_s, shortest_s) if around else np.unique(np.asarray(asked_s))
    for duration in durations:
        law = UniformTimeLaw(float(duration))
        if sample_count(law.instants(path.fractions), sample_rate_hz, len(path.jumps)) > (
            MAX_SAMPLES
        ):
            continue
        result = check_path(plant, params, path, law, sample_rate_hz, shortest=False)
        worst = {(m.limit, m.component): m.worst_ratio for m in result.verdict.limits}
        if keys is None:
            keys = tuple(sorted(worst))
        rows.append([worst.get(key, math.nan) for key in keys])
        kept.append(float(duration))
    return DurationScan(
        durations_s=np.array(kept),
        limits=keys or (),
        worst_ratio=np.array(rows, dtype=float).reshape(len(kept), len(keys or ())),
        asked_s=tuple(float(d) for d in asked_s),
        shortest_s=shortest_s,
        shortest_reason=shortest_reason,
    )
