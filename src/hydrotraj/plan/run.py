"""``plan``: the motion through the task's points with the path's shape and timing free.

1. The task's own path traversed time-optimally (:func:`~hydrotraj.optimal.run.optimize_path`,
   what ``optimize`` reports): the reference a plan must beat, and where it starts.
2. Sequential convex programming (:mod:`hydrotraj.plan.scp`) over the shape of the path
   (:mod:`hydrotraj.plan.shape`) and its timing together, on a coarse grid, under every
   limit kind's own rows and the geometric kinds' ratios (:mod:`hydrotraj.plan.programme`);
   each accepted step's shape is timed by the product's time-optimal solver on that grid.
3. The shape found, traversed by the same certified solver as ``optimize`` (its full grid,
   its dense re-checks through the verdict, its back-off): the plan's motion. Where the
   certified motion leaves a geometric limit between the programme's points, the margin is
   tightened and the programme solved again. Only a duration that passed is reported; where
   none is shorter than the task's own path's, the plan is that path (so a plan is never
   longer than ``optimize``), and says so.

Shapes: as in :mod:`hydrotraj.plan.programme`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from hydrotraj.motion.path import JointPath
from hydrotraj.motion.timelaw import UniformTimeLaw
from hydrotraj.optimal.grid import path_grid
from hydrotraj.optimal.run import OptimalRun, optimize_path
from hydrotraj.optimal.solve import time_optimal_profile
from hydrotraj.plan.objectives import Duration
from hydrotraj.plan.programme import Programme
from hydrotraj.plan.scp import Outcome, Settings, improve
from hydrotraj.plan.shape import ShapeLayout
from hydrotraj.plant.params import Params
from hydrotraj.plant.plant import Plant
from hydrotraj.result import Result
from hydrotraj.shortest import check_path
from hydrotraj.verdict import RATIO_TOLERANCE

KNOTS_PER_SEGMENT = 2
"""Free knots between two path points: each adds a value, slope and curvature per joint."""
GRID_INTERVALS = 60
"""Uniform steps of the programme's grid (graded towards the ends, see ``GRID_END_RATIO``):
the shape varies on the knots' scale, ten times coarser, so it cannot hide between grid
points; the certified solve then uses the full grid."""
GRID_END_RATIO = 1.5
"""Growth of the programme grid's steps away from the rest-to-rest ends."""
SUB_PER_INTERVAL = 8
"""Points of the geometric limits' sub-grid per uniform grid step."""
BACK_OFFS = 2
"""Times the geometric margin is tightened where the certified motion leaves a limit."""
MARGIN_GROWTH = 10.0
"""Factor of each tightening."""


@dataclass(frozen=True)
class Method:
    """How a plan was found: for the JSON and the report.

    Attributes:
        knots_per_segment, grid_points, unknowns: the programme's size.
        steps, taken: the loop's steps tried and taken; ended: why it ended.
        programme_duration_s: its duration on its grid (s); None without a programme.
        back_offs: tightenings of the geometric margin.
        seconds: processor time of the plan (s).
    """

    knots_per_segment: int
    grid_points: int
    unknowns: int
    steps: int
    taken: int
    ended: str
    programme_duration_s: float | None
    back_offs: int
    seconds: float

    def to_dict(self) -> dict:
        return {
            "solver": (
                "sequential convex programming with a trust region (PIQP through CasADi); "
                "shape: quintic Hermite in s; steps timed by toppra on the programme's grid"
            ),
            "knots_per_segment": self.knots_per_segment,
            "grid_points": self.grid_points,
            "unknowns": self.unknowns,
            "steps": self.steps,
            "steps_taken": self.taken,
            "ended": self.ended,
            "programme_duration_s": self.programme_duration_s,
            "back_offs": self.back_offs,
            "seconds": self.seconds,
        }


@dataclass(frozen=True, eq=False)
class PlanRun:
    """A planned motion beside the task's own path traversed time-optimally.

    Attributes:
        planned: the plan's motion (a time-optimal run along the planned path, confirmed);
            the task's path's own run where no shorter plan passed.
        fixed: the task's path traversed time-optimally (``optimize``).
        improved: True where ``planned`` is along a new path, shorter than ``fixed``.
        method: how the programme went; reason: why the plan kept the task's path.
        path: the planned joint path (the task's where not improved).
    """

    planned: OptimalRun
    fixed: OptimalRun
    improved: bool
    method: Method | None
    path: JointPath
    reason: str = ""
    objective: str = field(default="time")

    def __repr__(self) -> str:
        """One line: the plan's duration beside the task's path's, and whether it passed."""
        found, fixed = (
            "none" if d is None else f"{d:.3f} s"
            for d in (self.duration_s, self.fixed_path_duration_s)
        )
        verdict = "FEASIBLE" if self.feasible else "no confirmed plan"
        return f"<PlanRun {found} (the task's path: {fixed}): {verdict}>"

    @property
    def duration_s(self) -> float | None:
        return self.planned.duration_s

    @property
    def fixed_path_duration_s(self) -> float | None:
        return self.fixed.duration_s

    @property
    def feasible(self) -> bool:
        return self.duration_s is not None

    @property
    def result(self) -> Result:
        return self.planned.result


def plan_motion(
    plant: Plant,
    params: Params,
    path: JointPath,
    fixed: OptimalRun,
    sample_rate_hz: float,
    knots_per_segment: int = KNOTS_PER_SEGMENT,
    grid_intervals: int = GRID_INTERVALS,
    settings: Settings | None = None,
) -> PlanRun:
    """The shortest motion through ``path``'s points with its shape free (see the module
    docstring); ``fixed`` is ``path`` traversed time-optimally."""
    started = time.process_time()
    settings = settings or Settings()
    if fixed.duration_s is None:
        why = f"the task's own path has no confirmed motion to start from: {fixed.reason}"
        return PlanRun(fixed, fixed, False, None, path, why)
    unit = fixed.duration_s
    layout = ShapeLayout.around(path, knots_per_segment)
    grid = path_grid(path, grid_intervals, GRID_END_RATIO)
    sub = np.union1d(np.linspace(0.0, 1.0, SUB_PER_INTERVAL * grid_intervals + 1), path.fractions)
    programme = Programme(plant, params, layout, unit, grid, sub)
    theta0 = layout.from_path(path)

    def profile(theta: np.ndarray) -> np.ndarray | None:
        found = time_optimal_profile(plant, params, layout.path(theta, path), unit, grid=grid)
        return None if found.x is None else found.x * unit**2

    objective = Duration(layout, profile)
    x0 = profile(theta0)
    if x0 is None:
        why = "the time-optimal solver found no motion along the task's path on the planner's grid"
        return PlanRun(fixed, fixed, False, None, path, f"kept the task's path: {why}")
    value0 = objective.settle(programme, theta0, x0)[1]
    margin, back_offs = settings.margin, 0
    planned, outcome, reason = None, None, ""
    while True:
        tried = Settings(**{**settings.__dict__, "margin": margin})
        outcome = improve(programme, objective, theta0, x0, value0, tried)
        planned_path = layout.path(outcome.best.theta, path)
        planned = _certified(plant, params, planned_path, outcome, unit, sample_rate_hz)
        geometric = planned.duration_s is None and _left_geometry(planned)
        if not geometric or back_offs >= BACK_OFFS:
            reason = planned.reason
            break
        margin *= MARGIN_GROWTH
        back_offs += 1
    method = Method(
        knots_per_segment,
        len(grid),
        layout.size,
        outcome.steps,
        outcome.taken,
        outcome.reason,
        outcome.best.value * unit,
        back_offs,
        time.process_time() - started,
    )
    if planned.duration_s is not None and planned.duration_s < fixed.duration_s:
        return PlanRun(planned, fixed, True, method, planned_path)
    why = reason or "the planned path was not shorter than the task's own"
    return PlanRun(fixed, fixed, False, method, path, f"kept the task's path: {why}")


def _certified(
    plant: Plant,
    params: Params,
    path: JointPath,
    outcome: Outcome,
    unit: float,
    sample_rate_hz: float,
) -> OptimalRun:
    """The planned path traversed time-optimally and confirmed, as ``optimize`` does."""
    uniform = check_path(
        plant, params, path, UniformTimeLaw(outcome.best.value * unit), sample_rate_hz
    )
    return optimize_path(plant, params, path, uniform, sample_rate_hz)


def _left_geometry(run: OptimalRun) -> bool:
    """True where a run failed because its path leaves a geometric limit somewhere."""
    return any(
        limit.geometric and not np.all(limit.ratio <= 1.0 + RATIO_TOLERANCE)
        for limit in run.result.limits
    )
