"""``plan``: the motion through the task's points with the path's shape and timing free.

1. The task's own path traversed time-optimally (:func:`~hydrotraj.optimal.run.optimize_path`):
   the reference a plan must beat, and where the programme starts (its shape exactly, its
   profile on the programme's grid).
2. The programme (:mod:`hydrotraj.plan.problem`) solved by IPOPT
   (:mod:`hydrotraj.plan.ipopt`): a shape and a timing that meet every limit at its grid.
3. The shape found, traversed time-optimally by the same certified solver as ``optimize``
   (full grid, dense re-checks, back-off): the plan's motion. Only a duration that passed is
   reported; where it is not shorter than the task's own path's, the plan is the task's path
   (so a plan is never longer than ``optimize``), and says so.

Shapes: as in :mod:`hydrotraj.plan.problem`.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from hydrotraj.motion.path import JointPath
from hydrotraj.motion.timelaw import UniformTimeLaw
from hydrotraj.optimal.run import OptimalRun, optimize_path
from hydrotraj.plan.ipopt import Programme, Solution, solve
from hydrotraj.plan.problem import PlanProblem
from hydrotraj.plan.shape import ShapeLayout
from hydrotraj.plant.params import Params
from hydrotraj.plant.plant import Plant
from hydrotraj.result import Result
from hydrotraj.shortest import check_path

KNOTS_PER_SEGMENT = 2
"""Free knots between two path points: each adds a value, slope and curvature per joint."""
GRID_STEPS = 6
"""Grid steps of the programme per knot interval."""
MAX_ITERATIONS = 150
"""IPOPT iterations at most (each costs a batched pass of the path dynamics)."""
START_SHARE = 0.98
"""The start's squared path speed: the task's time-optimal profile's, slightly below it."""


@dataclass(frozen=True)
class Method:
    """How a plan was found: for the JSON and the report."""

    knots_per_segment: int
    grid_points: int
    unknowns: int
    constraints: int
    iterations: int
    status: str
    programme_duration_s: float | None
    seconds: float

    def to_dict(self) -> dict:
        return {
            "solver": "IPOPT (CasADi), limited-memory Hessian; shape: quintic Hermite in s",
            "knots_per_segment": self.knots_per_segment,
            "grid_points": self.grid_points,
            "unknowns": self.unknowns,
            "constraints": self.constraints,
            "iterations": self.iterations,
            "status": self.status,
            "programme_duration_s": self.programme_duration_s,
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
    """

    planned: OptimalRun
    fixed: OptimalRun
    improved: bool
    method: Method
    reason: str = ""

    def __repr__(self) -> str:
        found = "none" if self.duration_s is None else f"{self.duration_s:.3f} s"
        return f"<PlanRun {found} (the task's path: {self.fixed_path_duration_s})>"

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

    def to_dict(self) -> dict:
        verdict = None
        if self.planned.optimal.result is not None:
            verdict = self.planned.optimal.result.verdict.to_dict()
            verdict.pop("shortest_duration_s")
            verdict.pop("shortest_reason")
        return {
            "duration_s": self.duration_s,
            "objective": "time",
            "feasible": self.feasible,
            "improved": self.improved,
            "reason": self.reason or self.planned.reason,
            "fixed_path_duration_s": self.fixed_path_duration_s,
            "method": self.method.to_dict(),
            "verdict": verdict,
        }


def plan_motion(
    plant: Plant,
    params: Params,
    path: JointPath,
    fixed: OptimalRun,
    sample_rate_hz: float,
    knots_per_segment: int = KNOTS_PER_SEGMENT,
    grid_steps: int = GRID_STEPS,
    max_iterations: int = MAX_ITERATIONS,
) -> PlanRun:
    """The shortest motion through ``path``'s points with its shape free (see the module
    docstring); ``fixed`` is ``path`` traversed time-optimally."""
    started = time.perf_counter()
    unit = fixed.duration_s or fixed.uniform.verdict.shortest_duration_s or fixed.uniform.duration_s
    layout = ShapeLayout.around(path, knots_per_segment)
    theta0 = layout.from_path(path)
    problem = PlanProblem(plant, params, layout, unit, theta0, grid_steps)
    z0 = problem.join(theta0, _start_speed(plant, params, path, problem, fixed, unit))
    lower, upper = problem.bounds()
    programme = Programme(
        problem.objective,
        problem.objective_gradient,
        problem.constraints,
        problem.jacobian,
        problem.rows,
        problem.cols,
        problem.count,
        lower,
        upper,
    )
    solution = solve(programme, np.clip(z0, lower, upper), max_iterations)
    planned_path = layout.path(problem.split(solution.z)[0], path)
    planned = _traversed(plant, params, planned_path, solution, unit, sample_rate_hz)
    method = Method(
        knots_per_segment,
        len(problem.grid),
        problem.size,
        problem.count,
        solution.iterations,
        solution.status,
        solution.objective * unit if math.isfinite(solution.objective) else None,
        time.perf_counter() - started,
    )
    shorter = planned.duration_s is not None and (
        fixed.duration_s is None or planned.duration_s < fixed.duration_s
    )
    if shorter:
        return PlanRun(planned, fixed, True, method)
    why = planned.reason or "the planned path was not shorter than the task's own"
    return PlanRun(fixed, fixed, False, method, f"kept the task's path: {why}")


def _start_speed(
    plant: Plant,
    params: Params,
    path: JointPath,
    problem: PlanProblem,
    fixed: OptimalRun,
    unit: float,
) -> np.ndarray:
    """(G,) x to start from (solver units): the task's path traversed time-optimally on the
    programme's own grid (the optimum of its discretisation for the start's shape), a little
    slower; the task's full profile interpolated, or a crawl, where that has no motion."""
    from hydrotraj.optimal.solve import time_optimal_profile

    own = time_optimal_profile(plant, params, path, unit, grid=problem.grid)
    if own.x is not None:
        x = START_SHARE * own.x * unit**2
    elif fixed.profile.x is not None:
        x = START_SHARE * np.interp(problem.grid, fixed.profile.grid, fixed.profile.x * unit**2)
    else:
        x = np.full(len(problem.grid), 0.25)
    x[0] = x[-1] = 0.0
    return x


def _traversed(
    plant: Plant,
    params: Params,
    path: JointPath,
    solution: Solution,
    unit: float,
    sample_rate_hz: float,
) -> OptimalRun:
    """The planned path traversed time-optimally, confirmed (as ``optimize`` does)."""
    duration = solution.objective * unit
    if not (math.isfinite(duration) and duration > 0):
        duration = unit
    uniform = check_path(plant, params, path, UniformTimeLaw(duration), sample_rate_hz)
    return optimize_path(plant, params, path, uniform, sample_rate_hz)
