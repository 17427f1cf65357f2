"""``plan``: the motion through the task's points with the path's shape and timing free.

The shortest motion (objective ``time``):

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

The least energy in a duration T (objective ``energy``): the same programme from the task's
own profile at T (or, where that is not feasible, the shortest plan slowed to T), the
pumps' input energy minimised with the duration held (:class:`~hydrotraj.plan.objectives.Energy`);
the motion found judged by the verdict on the dense instants of ``optimize``'s re-check at
exactly T, rows tightened and solved again where it does not pass; where its energy is not
below the task's own profile's at T, the plan is that profile.

Shapes: as in :mod:`hydrotraj.plan.programme`.
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass

import numpy as np

from hydrotraj.evaluation import evaluate
from hydrotraj.limits import title_of
from hydrotraj.motion.ik import branch_signs, held_columns
from hydrotraj.motion.path import JointPath
from hydrotraj.motion.task import Task
from hydrotraj.motion.timelaw import GridTimeLaw, UniformTimeLaw
from hydrotraj.motion.trajectory import MAX_SAMPLES, Trajectory, sample
from hydrotraj.optimal.grid import path_grid
from hydrotraj.optimal.run import OptimalRun, optimize_path
from hydrotraj.optimal.solve import OFFSET_PER_SEGMENT, dense_trajectory, time_optimal_profile
from hydrotraj.plan.clearance import Clearance, recheck
from hydrotraj.plan.objectives import Clearing, Duration, Energy, duration
from hydrotraj.plan.points import LoosePoint
from hydrotraj.plan.programme import Programme
from hydrotraj.plan.scp import Outcome, Settings, improve
from hydrotraj.plan.shape import ShapeLayout
from hydrotraj.plant.params import Params
from hydrotraj.plant.plant import Plant
from hydrotraj.result import Result
from hydrotraj.shortest import check_path
from hydrotraj.verdict import RATIO_TOLERANCE

OBJECTIVES = ("time", "energy")
"""What a plan minimises."""
KNOTS_PER_SEGMENT = 2
"""Free knots between two path points: each adds a value, slope and curvature per joint."""
GRID_INTERVALS = 60
"""Uniform steps of the programme's grid (graded towards the ends, see ``GRID_END_RATIO``):
the shape varies on the knots' scale, ten times coarser, so it cannot hide between grid
points; the certified solve then uses the full grid."""
GRID_END_RATIO = 1.5
"""Growth of the programme grid's steps away from the rest-to-rest ends."""
SUB_PER_INTERVAL = 8
CHECKED_FINER = 10
"""How much finer than the sub-grid the geometry of a found shape is checked."""
"""Points of the geometric limits' sub-grid per uniform grid step."""
IMPROVED = 1e-4
"""How much shorter than the task's own path a plan must be to be a new motion (0.01 %):
below that the difference is the solvers' round-off, and the task's path is kept."""
BACK_OFFS = 2
"""Times a margin is tightened where the confirmed motion fails between the programme's
points."""
MARGIN_GROWTH = 3.0
"""Factor of each tightening of the geometric margin (at least; or twice the excess found
added)."""
REFINED = 4
"""How much finer than the programme's the grid of an energy plan's motion is."""
OBSTACLE_MARGIN = 0.005
"""The geometric margin where there are obstacles (their ratio's unit is a metre: 5 mm)."""
CLEARING_STEPS = 60
"""Steps at most that bring the task's path into the geometric limits (clear of obstacles)."""
ROW_MARGINS = (0.0, 0.002, 0.01, 0.03)
"""Share of its rest margin every row keeps (and of its bound every speed), in turn, where an
energy plan's motion fails its dense re-check (a time plan is stretched by the certified
solver instead)."""


@dataclass(frozen=True)
class Method:
    """How a plan was found: for the JSON and the report.

    Attributes:
        knots_per_segment, grid_points, unknowns: the programme's size.
        steps, taken: the loop's steps tried and taken; ended: why it ended.
        programme_value: its objective on its grid (s, or J for energy); None without one.
        back_offs: tightenings of a margin.
        seconds: processor time of the plan (s).
    """

    knots_per_segment: int
    grid_points: int
    unknowns: int
    steps: int
    taken: int
    ended: str
    programme_value: float | None
    back_offs: int
    seconds: float

    def to_dict(self) -> dict:
        return {
            "solver": (
                "sequential convex programming with a trust region (PIQP through CasADi) "
                "over a quintic Hermite path shape in s and the squared path speed on a "
                "grid; every limit kind's time-optimal solver rows; confirmed by the verdict"
            ),
            "knots_per_segment": self.knots_per_segment,
            "grid_points": self.grid_points,
            "unknowns": self.unknowns,
            "steps": self.steps,
            "steps_taken": self.taken,
            "ended": self.ended,
            "programme_value": self.programme_value,
            "back_offs": self.back_offs,
            "seconds": self.seconds,
        }


@dataclass(frozen=True, eq=False)
class PlanRun:
    """A planned motion, confirmed, beside the task's own path traversed time-optimally.

    Attributes:
        objective: ``"time"`` or ``"energy"``.
        path: the planned joint path (the task's where the plan kept it).
        law: its time law (None: no confirmed plan); result: its verdict on the dense
            re-check's instants, FEASIBLE where ``law`` is given.
        fixed: the task's path traversed time-optimally (``optimize``).
        improved: True where the plan is a new motion, better than the task's.
        method: how the programme went (None where none ran); reason: why the plan kept
            the task's path or profile, or why there is none.
        energy_j: the pumps' input energy of the plan's motion (J), ∫ Σ power dt over its
            samples (trapezoidal).
        reference: for ``energy``, the task's own profile at the duration (its verdict and
            samples), with its energy ``reference_energy_j``.
        optimal: for ``time``, the confirmed time-optimal run along the planned path.
    """

    objective: str
    path: JointPath
    law: GridTimeLaw | UniformTimeLaw | None
    result: Result | None
    fixed: OptimalRun
    improved: bool
    method: Method | None
    reason: str = ""
    energy_j: float | None = None
    reference: Result | None = None
    reference_energy_j: float | None = None
    optimal: OptimalRun | None = None
    targets: tuple = ()
    clearance: Clearance | None = None

    def __repr__(self) -> str:
        """One line: the plan's duration beside the task's path's, and whether it passed."""
        found, fixed = (
            "none" if d is None else f"{d:.3f} s"
            for d in (self.duration_s, self.fixed_path_duration_s)
        )
        verdict = "FEASIBLE" if self.feasible else "no confirmed plan"
        energy = "" if self.energy_j is None else f", {self.energy_j / 1e3:.1f} kJ"
        return f"<PlanRun {self.objective}: {found}{energy} (optimize: {fixed}): {verdict}>"

    @property
    def duration_s(self) -> float | None:
        return None if self.law is None else self.law.duration_s

    @property
    def fixed_path_duration_s(self) -> float | None:
        return self.fixed.duration_s

    @property
    def feasible(self) -> bool:
        return self.law is not None

    @property
    def near_points(self) -> list[dict]:
        """For each via point with a ``within``: its name, that distance and how far from
        its position the plan's load passes it (m; at the plan's instant of the point)."""
        if self.result is None:
            return []
        trajectory, found = self.result.trajectory, []
        for target, instant in zip(self.targets, trajectory.knots, strict=True):
            if target.within is None:
                continue
            sample = self.result.sample_at(float(instant))
            miss = self.result.load_position[sample] - np.asarray(target.position)
            found.append(
                {
                    "name": target.name,
                    "within_m": target.within,
                    "distance_m": float(np.linalg.norm(miss)),
                }
            )
        return found

    @property
    def fixed_energy_j(self) -> float | None:
        """The pumps' input energy (J) of ``optimize``'s motion on the task's path."""
        result = self.fixed.optimal.result
        return None if result is None else pump_energy(result)

    def to_dict(self) -> dict:
        """The JSON document of ``hydrotraj plan --json`` (without provenance)."""
        verdict = None
        if self.result is not None:
            verdict = self.result.verdict.to_dict()
            verdict.pop("shortest_duration_s")
            verdict.pop("shortest_reason")
        doc = {
            "duration_s": self.duration_s,
            "objective": self.objective,
            "energy_j": self.energy_j if self.feasible else None,
            "feasible": self.feasible,
            "clearance_m": None if self.clearance is None else self.clearance.least_m,
            "fixed_path_duration_s": self.fixed_path_duration_s,
            "improved": self.improved,
            "reason": self.reason,
            "method": None if self.method is None else self.method.to_dict(),
            "verdict": verdict,
        }
        if any(target.within is not None for target in self.targets):
            doc["near_points"] = self.near_points
        if self.objective == "energy":
            doc["reference"] = {
                "profile": None if self.reference is None else self.reference.trajectory.label,
                "feasible": self.reference is not None and self.reference.verdict.feasible,
                "energy_j": self.reference_energy_j,
            }
        return doc

    def trajectory_at(self, rate_hz: float) -> Trajectory:
        """The plan's motion sampled every 1/``rate_hz`` s from 0, and at its end: a
        controller's set-points (q, q̇, q̈ from the path and the time law exactly).

        Raises:
            ValueError: there is no plan's motion, or it would take more than
                :data:`~hydrotraj.motion.trajectory.MAX_SAMPLES` samples.
        """
        if self.law is None:
            raise ValueError(f"no planned motion: {self.reason}")
        duration = self.law.duration_s
        count = math.floor(duration * rate_hz + 1e-9) + 1
        if count + 1 > MAX_SAMPLES:
            raise ValueError(
                f"{duration:.3f} s at {rate_hz:g} Hz makes {count + 1} samples, more than "
                f"{MAX_SAMPLES}"
            )
        t = np.arange(count) / rate_hz
        if duration - t[-1] > 1e-9 * duration:
            t = np.r_[t, duration]
        t[-1] = min(t[-1], duration)
        return sample(self.path, self.law, rate_hz, t=t, label="planned", min_segment_s=0.0)

    def to_pandas(self):
        """The plan's time series, one row per sample (the columns of ``timeseries.csv``).

        Raises:
            ValueError: there is no plan's motion (see :attr:`reason`).
        """
        if self.result is None:
            raise ValueError(f"no planned motion: {self.reason}")
        return self.result.to_pandas()


def pump_energy(result: Result) -> float:
    """The pumps' input energy (J) of a run: ∫ Σ power dt over its samples, trapezoidal (an
    instant given twice, both sides of a jump, adds nothing)."""
    power = np.zeros(len(result.t))
    for demand in result.pumps.values():
        power = power + demand.power
    return float(np.trapezoid(power, result.t))


def plan_motion(
    plant: Plant,
    params: Params,
    path: JointPath,
    fixed: OptimalRun,
    sample_rate_hz: float,
    objective: str = "time",
    duration_s: float | None = None,
    task: Task | None = None,
    knots_per_segment: int = KNOTS_PER_SEGMENT,
    grid_intervals: int = GRID_INTERVALS,
    settings: Settings | None = None,
) -> PlanRun:
    """The plan (see the module docstring); ``fixed`` is ``path`` traversed time-optimally.
    ``task``: the task the path is for, where its via points may be passed near (their
    ``within``); without it the path points are passed exactly.

    Raises:
        ValueError: an unknown objective, or ``energy`` without a positive duration.
    """
    if objective not in OBJECTIVES:
        raise ValueError(f"objective {objective!r}: expected one of {OBJECTIVES}")
    plan = _Planner(plant, params, path, fixed, sample_rate_hz, knots_per_segment, task)
    plan.grid_intervals = grid_intervals
    plan.settings = settings or Settings()
    if objective == "time":
        return plan.shortest()
    if duration_s is None or not (math.isfinite(duration_s) and duration_s > 0):
        raise ValueError("an energy plan needs a positive duration")
    return plan.least_energy(duration_s)


class _Planner:
    """One plan's inputs and the steps both objectives share."""

    grid_intervals = GRID_INTERVALS
    settings = Settings()

    def __init__(
        self,
        plant: Plant,
        params: Params,
        path: JointPath,
        fixed: OptimalRun,
        sample_rate_hz: float,
        knots_per_segment: int,
        task: Task | None = None,
    ) -> None:
        self.plant, self.params, self.path, self.fixed = plant, params, path, fixed
        self.rate, self.knots = sample_rate_hz, knots_per_segment
        self.targets = targets = task.targets if task is not None else ()
        loose = tuple(i for i, target in enumerate(targets) if target.within is not None)
        self.layout = ShapeLayout.around(path, knots_per_segment, loose)
        self.loose = tuple(self._loose(task, i) for i in loose)
        self.started = time.process_time()
        # The shortest plan slowed to an energy plan's duration, where its start came from
        # that (path, law): the fallback where the programme finds nothing that passes.
        self._slowed: tuple[JointPath, GridTimeLaw] | None = None

    def _loose(self, task: Task, index: int) -> LoosePoint:
        """A via point the plan may pass near, on the task's IK rules."""
        plant, target = self.plant, task.targets[index]
        given = {name for name, _ in target.joints or ()}
        names = plant.independent_names
        held = {
            column: float(self.path.waypoints[index][column])
            for column in held_columns(plant, task.redundancy)
            if names[column] not in given
        }
        return LoosePoint(
            plant,
            plant.loaded_model(self.params.load),
            index,
            target,
            self.layout.values_of(index),
            branch_signs(plant, task.branch),
            held,
        )

    def programme(
        self,
        unit_s: float,
        end_margin: bool,
        margin: float = 0.0,
        refined: int = 1,
        sub: np.ndarray | None = None,
    ) -> Programme:
        """The programme on the planner's grid (``refined`` times finer), its geometric
        limits at ``sub`` (default: :data:`SUB_PER_INTERVAL` points per grid step)."""
        intervals = self.grid_intervals * refined
        grid = path_grid(self.path, intervals, GRID_END_RATIO)
        if sub is None:
            fine = np.linspace(0.0, 1.0, SUB_PER_INTERVAL * intervals + 1)
            sub = np.union1d(fine, self.path.fractions)
        return Programme(
            self.plant,
            self.params,
            self.layout,
            unit_s,
            grid,
            sub,
            end_margin,
            margin,
            self.loose,
        )

    def method(
        self, programme: Programme, outcome: Outcome, value: float, back_offs: int
    ) -> Method:
        return Method(
            self.knots,
            len(programme.grid),
            self.layout.size,
            outcome.steps,
            outcome.taken,
            outcome.reason,
            value,
            back_offs,
            time.process_time() - self.started,
        )

    def kept(self, why: str, method: Method | None = None) -> PlanRun:
        """The task's path traversed time-optimally, as the plan (``optimize``'s motion)."""
        fixed = self.fixed
        return PlanRun(
            "time",
            self.path,
            fixed.optimal.law,
            fixed.optimal.result,
            fixed,
            False,
            method,
            why,
            None if fixed.optimal.result is None else pump_energy(fixed.optimal.result),
            optimal=fixed,
            clearance=None
            if fixed.optimal.result is None
            else recheck(self.plant, fixed.optimal.result),
            targets=self.targets,
        )

    # --- the shortest motion ---------------------------------------------------------------

    def shortest(self) -> PlanRun:
        fixed = self.fixed
        unit = fixed.duration_s or self._unit_apart_from_geometry()
        if unit is None:
            return self.kept(f"the task's own path has no confirmed motion: {fixed.reason}")
        programme = self.programme(unit, end_margin=True)
        grid, layout, path = programme.grid, self.layout, self.path

        def profile(theta: np.ndarray) -> np.ndarray | None:
            found = time_optimal_profile(
                self.plant, self.params, layout.path(theta, path), unit, grid=grid
            )
            return None if found.x is None else found.x * unit**2

        objective = Duration(layout, profile)
        theta0 = layout.from_path(path)
        x0 = profile(theta0)
        if x0 is None:
            return self.kept(
                "kept the task's path: the time-optimal solver found no motion along it on "
                "the planner's grid"
            )
        margin, back_offs = self.settings.margin, 0
        if self.params.obstacles:
            # A body passes an obstacle at a kink of its distance (the closest approach), so
            # between the sub-grid's points it can come some millimetres nearer.
            margin = max(margin, OBSTACLE_MARGIN)
        theta, x, offsets = theta0, x0, None
        while True:
            tried = Settings(**{**self.settings.__dict__, "margin": margin})
            start = self._cleared(programme, profile, theta, x, tried, offsets)
            if isinstance(start, str):
                return self.kept(start)
            theta, x, offsets = start
            value = duration(x, programme.spans)
            outcome = improve(programme, objective, theta, x, value, tried, offsets)
            missed = self._missed(programme, outcome.best.theta, tried.margin)
            if len(missed) and back_offs < BACK_OFFS:
                # The geometry left between the sub-grid's points: those points added.
                programme = self.programme(unit, True, sub=np.union1d(programme.sub, missed))
                objective = Duration(layout, profile)
                theta, x, offsets = outcome.best.theta, outcome.best.x, outcome.best.offsets
                back_offs += 1
                continue
            planned_path = layout.path(outcome.best.theta, path)
            planned = self._certified(planned_path, outcome.best.value * unit)
            excess = _geometric_excess(planned)
            clearance = None
            if planned.duration_s is not None:
                clearance = recheck(self.plant, planned.result)
                if not clearance.clear:
                    # The verdict's distance bound passed, the re-check did not: kept further.
                    excess = max(b[3] - b[2] for b in clearance.breached)
                    planned = _unconfirmed(planned, clearance)
            if planned.duration_s is not None or back_offs >= BACK_OFFS or excess <= 0.0:
                break
            # Left between the sub-grid's points: kept further inside, from where it was.
            margin = max(MARGIN_GROWTH * margin, margin + 2.0 * excess)
            theta, x, offsets = outcome.best.theta, outcome.best.x, outcome.best.offsets
            back_offs += 1
        method = self.method(programme, outcome, outcome.best.value * unit, back_offs)
        shorter = planned.duration_s is not None and (
            fixed.duration_s is None or planned.duration_s < fixed.duration_s * (1 - IMPROVED)
        )
        if shorter:
            return PlanRun(
                "time",
                planned_path,
                planned.optimal.law,
                planned.optimal.result,
                fixed,
                True,
                method,
                "",
                pump_energy(planned.result),
                optimal=planned,
                targets=self.targets,
                clearance=clearance,
            )
        why = planned.reason or "the planned path was not shorter than the task's own (by 0.01 %)"
        if fixed.duration_s is None:
            return self.kept(f"no confirmed motion: the planned path's: {why}", method)
        return self.kept(f"kept the task's path; the planned path's: {why}", method)

    def _missed(self, programme: Programme, theta: np.ndarray, margin: float) -> np.ndarray:
        """(K,) values of s, on a grid :data:`CHECKED_FINER` times the sub-grid's, where a
        geometric ratio of θ's path is above 1 less half the margin (between the sub-grid's
        points), with a point either side."""
        count = CHECKED_FINER * (len(programme.sub) - 1) + 1
        fine = np.linspace(0.0, 1.0, count)
        q = self.layout.evaluate(theta, fine)[0]
        ratio, _ = programme._ratios(q)
        over = np.flatnonzero(np.max(ratio, axis=1, initial=0.0) > 1.0 - 0.5 * margin)
        around = np.clip(np.concatenate([over - 1, over, over + 1]), 0, count - 1)
        return np.unique(fine[around])

    def _unit_apart_from_geometry(self) -> float | None:
        """A duration of the order of the plan's where the task's own path has none because
        it leaves a geometric limit (an obstacle in its way): its time-optimal traversal on a
        coarse grid, which does not see the geometry; None where there is none."""
        if not _left_geometry(self.fixed):
            return None
        unit = self.fixed.uniform.duration_s
        found = time_optimal_profile(
            self.plant, self.params, self.path, unit, intervals=100, end_ratio=GRID_END_RATIO
        )
        return None if found.x is None else GridTimeLaw(found.grid, found.x).duration_s

    def _cleared(
        self,
        programme: Programme,
        profile,
        theta: np.ndarray,
        x: np.ndarray,
        settings: Settings,
        offsets: np.ndarray | None = None,
    ):
        """(θ, x, offsets) inside every geometric limit: the shape given where it is, else
        the shape :class:`~hydrotraj.plan.objectives.Clearing` brings into them; or why
        none was found."""
        geometry = programme.geometry(theta, gradient=False)
        if offsets is None:
            offsets = np.zeros((len(self.loose), 3))
        if geometry.worst <= 1.0 - 0.5 * settings.margin:
            return theta, x, offsets
        clearing = Clearing(self.layout, profile, settings.margin)
        longer = Settings(**{**settings.__dict__, "iterations": CLEARING_STEPS})
        excess = clearing.excess(geometry.ratio)
        found = improve(programme, clearing, theta, x, excess, longer, offsets)
        best = found.best
        if best.geometry.worst > 1.0 - 0.5 * settings.margin:
            kind, component = best.geometry.names[int(np.argmax(best.geometry.ratio.max(axis=0)))]
            return (
                f"no path was found that keeps within every geometric limit: {component} "
                f"({title_of(kind)}) stays exceeded"
            )
        return best.theta, best.x, best.offsets

    def _certified(self, path: JointPath, duration_s: float) -> OptimalRun:
        """``path`` traversed time-optimally and confirmed, as ``optimize`` does."""
        uniform = check_path(self.plant, self.params, path, UniformTimeLaw(duration_s), self.rate)
        return optimize_path(self.plant, self.params, path, uniform, self.rate)

    # --- the least energy ------------------------------------------------------------------

    def least_energy(self, duration_s: float) -> PlanRun:
        plant, params, path, layout = self.plant, self.params, self.path, self.layout
        reference = check_path(plant, params, path, UniformTimeLaw(duration_s), self.rate)
        reference_j = pump_energy(reference)
        start = self._energy_start(reference, duration_s)
        if isinstance(start, str):
            return self._energy_kept(reference, reference_j, start, None)
        theta0, x_law = start
        programme = self.programme(duration_s, end_margin=False)
        x0 = x_law(programme.grid)
        scale = reference_j if reference_j > 0 else 1.0
        objective = Energy(layout, duration_s, 1.0, scale)
        if not objective.meets(programme, theta0, x0):
            why = "its start does not meet the limits at the planner's grid"
            return self._energy_kept(reference, reference_j, why, None)
        value0 = objective.value(programme, theta0, x0)
        outcome = improve(programme, objective, theta0, x0, value0, self.settings)
        best = outcome.best
        planned_path = layout.path(best.theta, path)
        found, back_offs = None, 0
        for share in ROW_MARGINS:
            # On a grid REFINED times finer (the limits between the programme's points), the
            # nearest profile that meets every row with this margin, stretched to the
            # duration.
            fine = self.programme(duration_s, end_margin=False, margin=share, refined=REFINED)
            guess = np.interp(fine.grid, programme.grid, best.x)
            settled = objective.settle(fine, best.theta, guess)
            if settled is None:
                continue
            law = GridTimeLaw(fine.grid, settled[0] / duration_s**2)
            law = law.scaled(duration_s / law.duration_s)
            result = self._dense_check(planned_path, law)
            if result is not None:
                found = (law, result)
                break
            back_offs += 1
        method = self.method(programme, outcome, best.value * scale, back_offs)
        if found is None:
            why = "no planned motion passed the dense re-check"
            return self._energy_kept(reference, reference_j, why, method)
        law, result = found
        clearance = recheck(self.plant, result)
        if not clearance.clear:
            why = f"the planned motion failed the collision re-check ({_breach_text(clearance)})"
            return self._energy_kept(reference, reference_j, why, method)
        energy_j = pump_energy(result)
        if reference.verdict.feasible and energy_j >= reference_j:
            why = "the planned motion took no less energy than the task's own profile"
            return self._energy_kept(reference, reference_j, why, method)
        return PlanRun(
            "energy",
            planned_path,
            law,
            result,
            self.fixed,
            True,
            method,
            "",
            energy_j,
            reference,
            reference_j,
            targets=self.targets,
            clearance=clearance,
        )

    def _energy_start(self, reference: Result, duration_s: float):
        """(θ, x on a grid) to start from: the task's own profile at the duration where it
        is feasible; else the shortest plan slowed uniformly to it; or why there is none."""
        layout = self.layout
        if reference.verdict.feasible:
            theta = layout.from_path(self.path)
            return theta, lambda grid: np.ones(len(grid))
        shortest = self.shortest()
        if shortest.duration_s is None:
            return f"no motion through the points was found at all: {shortest.reason}"
        if shortest.duration_s > duration_s:
            return (
                f"no motion through the points was found that takes as little as "
                f"{duration_s:g} s (the shortest plan takes {shortest.duration_s:.3f} s)"
            )
        theta = (
            layout.from_path(self.path) if not shortest.improved else self._theta_of(shortest.path)
        )
        law = shortest.law.scaled(duration_s / shortest.duration_s)
        self._slowed = (shortest.path, law)

        def x_on(grid: np.ndarray) -> np.ndarray:
            # The slowed law's ṡ² at the grid points, in units of 1/duration².
            _, speed, _ = law.at(law.instants(grid))
            return (speed * duration_s) ** 2

        return theta, x_on

    def _theta_of(self, path: JointPath) -> np.ndarray:
        return self.layout.from_path(path)

    def _dense_check(self, path: JointPath, law: GridTimeLaw) -> Result | None:
        """The verdict at the re-check's two sets of instants; the first's Result where
        both pass."""
        plant, params = self.plant, self.params
        result = evaluate(plant, params, dense_trajectory(path, law, self.rate))
        if not result.verdict.feasible:
            return None
        offset = dense_trajectory(path, law, self.rate, 0.25, OFFSET_PER_SEGMENT)
        if not evaluate(plant, params, offset).verdict.feasible:
            return None
        return result

    def _energy_kept(
        self, reference: Result, reference_j: float, why: str, method: Method | None
    ) -> PlanRun:
        """The task's own profile at the duration as the plan, where it is feasible; else the
        shortest plan slowed uniformly to the duration where that passes the dense re-check
        and the collision re-check (a motion in the duration, if not the least energy's);
        else no plan."""
        feasible = reference.verdict.feasible
        if not feasible and self._slowed is not None:
            path, law = self._slowed
            result = self._dense_check(path, law)
            clearance = None if result is None else recheck(self.plant, result)
            if result is not None and clearance is not None and clearance.clear:
                return PlanRun(
                    "energy",
                    path,
                    law,
                    result,
                    self.fixed,
                    True,
                    method,
                    f"the shortest plan slowed to the duration ({why})",
                    pump_energy(result),
                    reference,
                    reference_j,
                    targets=self.targets,
                    clearance=clearance,
                )
        clearance = recheck(self.plant, reference) if feasible else None
        if clearance is not None and not clearance.clear:
            feasible, why = False, f"{why}; the task's own profile fails the collision re-check"
        law = UniformTimeLaw(reference.duration_s) if feasible else None
        return PlanRun(
            "energy",
            self.path,
            law,
            reference,
            self.fixed,
            False,
            method,
            f"kept the task's profile: {why}" if feasible else why,
            reference_j,
            reference,
            reference_j,
            targets=self.targets,
            clearance=clearance,
        )


def _breach_text(clearance: Clearance) -> str:
    obstacle, body, distance, needed = clearance.breached[0]
    return f"{body} {distance * 1e3:.1f} mm from {obstacle}, {needed * 1e3:.0f} mm needed"


def _unconfirmed(run: OptimalRun, clearance: Clearance) -> OptimalRun:
    """``run`` as not confirmed: its re-check found a body too near an obstacle."""
    why = f"the collision re-check found {_breach_text(clearance)}"
    optimal = dataclasses.replace(run.optimal, law=None, reason=why)
    return dataclasses.replace(run, optimal=optimal)


def _geometric_excess(run: OptimalRun) -> float:
    """How far (in ratio) the run's worst geometric limit is above 1 (0 where none is)."""
    worst = 0.0
    for limit in run.result.limits:
        if limit.geometric:
            top = float(np.max(np.where(np.isnan(limit.ratio), np.inf, limit.ratio)))
            worst = max(worst, top - 1.0)
    return worst


def _left_geometry(run: OptimalRun) -> bool:
    """True where a run failed because its path leaves a geometric limit somewhere."""
    return any(
        limit.geometric and not np.all(limit.ratio <= 1.0 + RATIO_TOLERANCE)
        for limit in run.result.limits
    )
