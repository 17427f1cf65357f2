"""The time-optimal run of a path: its confirmed motion, what sets its pace, the comparison.

:func:`optimize_path` is what ``hydrotraj optimize`` computes for one path: the time-optimal
profile (TOPP-RA, :mod:`hydrotraj.optimal.solve`), its dense re-check through the normal
verdict, the active limits along it, and, to compare, the shortest duration of the task's
own profile under uniform time scaling.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from hydrotraj.motion.path import JointPath
from hydrotraj.optimal.active import ActiveSpan, active_spans
from hydrotraj.optimal.solve import (
    SOLVER_METHODS,
    Optimal,
    Profile,
    Solver,
    confirmed,
    time_optimal_profile,
)
from hydrotraj.plant.params import Params
from hydrotraj.plant.plant import Plant
from hydrotraj.result import Result
from hydrotraj.shortest import scale_factor

if TYPE_CHECKING:
    import pandas

GRID_INTERVALS = 1000
"""Uniform grid steps of the time-optimal solve (plus the refinement at the ends): within
0.1 % of the converged optimum on the example and with a binding power limit
(tests/optimal/test_optimal.py)."""

REFINE_ABOVE = 1.01
"""A re-check that needs a stretch beyond this solves again on a 4× finer grid."""
REFINEMENTS = 1
"""Finer grids tried at most."""


@dataclass(frozen=True, eq=False)
class OptimalRun:
    """A path traversed as fast as every limit allows, confirmed, beside its uniform timing.

    Attributes:
        optimal: the confirmed time-optimal motion (its law, result, profile, stretch).
        uniform: the task's profile at the task's duration, with its uniformly scaled
            shortest duration in the verdict.
        active: where along the path which limit is at its capacity.
    """

    optimal: Optimal
    uniform: Result
    active: tuple[ActiveSpan, ...]

    def __repr__(self) -> str:
        """One line (the arrays behind it would fill a screen)."""
        found = "none" if self.duration_s is None else f"{self.duration_s:.3f} s"
        return f"<OptimalRun {found}: {'FEASIBLE' if self.feasible else self.reason}>"

    def to_pandas(self) -> pandas.DataFrame:
        """The time-optimal motion's time series (as :meth:`Result.to_pandas`, its dense
        re-check's samples) with the path parameter ``s`` and its rate ``s_dot`` (1/s) in
        front; the task's profile's where no time-optimal motion passed."""
        frame = self.result.to_pandas()
        law = self.optimal.law
        if self.optimal.result is not None and law is not None:
            s, speed, _ = law.at(self.result.t)
            frame.insert(1, "s", s)
            frame.insert(2, "s_dot", speed)
        return frame

    @property
    def duration_s(self) -> float | None:
        """The time-optimal duration that passed the dense re-check (s); None if none did."""
        return self.optimal.duration_s

    @property
    def result(self) -> Result:
        """The time-optimal motion's evaluation, or the task's if there is none."""
        return self.optimal.result if self.optimal.result is not None else self.uniform

    @property
    def feasible(self) -> bool:
        return self.duration_s is not None

    @property
    def reason(self) -> str:
        return self.optimal.reason

    @property
    def profile(self) -> Profile:
        return self.optimal.profile

    def to_dict(self) -> dict:
        """The JSON document of ``hydrotraj optimize --json``."""
        uniform = self.uniform.verdict
        doc = {
            "duration_s": self.duration_s,
            "feasible": self.feasible,
            "reason": self.reason,
            "active": [span.to_dict() for span in self.active],
            "uniform": {
                "profile": self.uniform.trajectory.label,
                "shortest_duration_s": uniform.shortest_duration_s,
                "shortest_reason": uniform.shortest_reason,
            },
            "method": {
                "solver": SOLVER_METHODS[self.profile.solver],
                "grid_points": len(self.profile.grid),
                "power_linearisations": self.profile.power_rounds,
                "recheck_samples": len(self.result.t) if self.optimal.result is not None else 0,
                "stretch": self.optimal.stretch,
            },
        }
        if self.optimal.result is not None:
            verdict = self.optimal.result.verdict.to_dict()
            verdict.pop("shortest_duration_s")
            verdict.pop("shortest_reason")
            doc["verdict"] = verdict
            doc["energy"] = self.optimal.result.energy.to_dict()
        return doc

    def _repr_html_(self) -> str:
        """The summary Jupyter shows for a run (see :mod:`hydrotraj.report.notebook`)."""
        from hydrotraj.report.notebook import optimal_html

        return optimal_html(self)


def optimize_path(
    plant: Plant,
    params: Params,
    path: JointPath,
    uniform: Result,
    sample_rate_hz: float,
    intervals: int = GRID_INTERVALS,
    limit_curve: bool = False,
    solver: Solver = "topp_ra",
) -> OptimalRun:
    """The time-optimal traversal of ``path``, confirmed, with ``uniform`` (the task's own
    timing, its shortest duration filled in) to compare with. ``limit_curve``: also compute
    the limit curve (for the path-speed figure); ``solver``: whose TOPP-RA (toppra's: the
    cross-check).

    Where no speed makes the path feasible (a stroke, a joint limit, a load the machine
    cannot hold), the run says so without solving; so it does where no limit depends on the
    speed (nothing bounds it).
    """
    k, why = scale_factor(uniform.limits)
    if math.isinf(k) or k == 0.0:
        reason = f"infeasible at any speed: {why}" if math.isinf(k) else why
        profile = Profile(np.array([0.0, 1.0]), None, reason, solver=solver)
        return OptimalRun(Optimal(None, None, profile, reason=reason), uniform, ())
    unit = uniform.verdict.shortest_duration_s or k * uniform.verdict.duration_s
    for _ in range(REFINEMENTS + 1):
        profile = time_optimal_profile(
            plant, params, path, unit, intervals, limit_curve, solver=solver
        )
        optimal = confirmed(plant, params, path, profile, sample_rate_hz)
        if optimal.law is None or optimal.stretch <= REFINE_ABOVE:
            break
        # The limits vary faster than the grid between its points: a finer grid, not a
        # slower motion.
        intervals *= 4
    active: tuple[ActiveSpan, ...] = ()
    if optimal.law is not None and optimal.result is not None:
        t = optimal.result.t
        s = optimal.law.at(t)[0]
        active = active_spans(optimal.result, s, optimal.law.segments(t))
    return OptimalRun(optimal, uniform, active)
