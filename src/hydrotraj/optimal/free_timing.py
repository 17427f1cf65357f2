"""Free via-point timing: when the motion should pass its via points.

The joint path through the IK solutions depends on the fractions of the duration at which it
passes the via points (the cubic's knots): moving M from 40 % to 60 % of the duration changes
the curve itself. Two searches over the interior fractions, each within
[:data:`LOWEST`, :data:`HIGHEST`] and :data:`MIN_GAP` apart:

(a) the shortest duration of the task's profile under uniform time scaling: one evaluation and
    the closed-form scale factor per candidate (:func:`~hydrotraj.shortest.scale_factor`);
(b) the shortest time-optimal traversal: the TOPP-RA profile on a coarser grid per candidate
    (:data:`SEARCH_INTERVALS`), seeded from (a) and from the task's own fractions.

With a single via point each search scans its range on a grid, then refines by bounded
Brent minimisation; with several (at most :data:`MAX_VIA_POINTS`), (a) evaluates evenly
spaced and seeded random fractions besides the task's and refines one via point at a time
from its three best until a sweep improves by less than 1e-5, and (b) evaluates (a)'s best
ones, the task's and ten evenly spaced and random ones and refines from the best in two
sweeps: local searches from several starts, not a global optimum. The best of
each is then confirmed like any run: (a) by :func:`~hydrotraj.shortest.shortest_duration`'s
re-check, (b) by the full time-optimal solve and its dense re-check.

Shapes: fractions (P,), 0 first and 1 last.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from hydrotraj.errors import DomainError
from hydrotraj.motion.path import JointPath
from hydrotraj.motion.timelaw import GridTimeLaw, UniformTimeLaw
from hydrotraj.motion.trajectory import SamplingError
from hydrotraj.optimal.run import OptimalRun, optimize_path
from hydrotraj.optimal.solve import time_optimal_profile
from hydrotraj.plant.params import Params
from hydrotraj.plant.plant import Plant
from hydrotraj.result import Result
from hydrotraj.shortest import check_path, scale_factor

LOWEST, HIGHEST = 0.05, 0.95
"""Bounds of every interior fraction."""
MIN_GAP = 0.02
"""Least distance between two consecutive fractions."""
SCAN_POINTS = 19
"""Grid of the first scan of a single via point (5 % steps over 5 %–95 %)."""
SEARCH_INTERVALS = 300
"""Grid steps of the TOPP-RA profile while searching (the confirmed run uses the full grid)."""
SEARCH_END_RATIO = 1.3
"""Growth of the search grid's steps near the ends (the confirmed run's: 1.05)."""
SETTLED = 1e-5
"""Relative improvement of a sweep below which the search stops."""
SWEEPS = 6
"""Sweeps over the via points at most."""
PENALTY = 1e12
"""Duration standing for none (a fraction where no speed works)."""
MAX_VIA_POINTS = 8
"""Via points the search times at most (its cost grows with their number)."""


class FreeTimingError(DomainError):
    """A task the via-point search does not take (too many via points)."""


@dataclass(frozen=True)
class Timing:
    """Fractions (P,) and the duration they give (s), or None with the reason."""

    fractions: tuple[float, ...]
    duration_s: float | None
    reason: str


@dataclass(frozen=True, eq=False)
class FreeTiming:
    """The task's own timing and the two searched ones.

    Attributes:
        task: the task's fractions with its uniformly scaled shortest duration.
        uniform: (a) the fractions whose uniformly scaled shortest duration is least,
            confirmed by its re-check.
        optimal: (b) the time-optimal run at the fractions whose time-optimal traversal is
            shortest, confirmed by its dense re-check.
        optimal_fractions: the fractions of (b).
        evaluations: candidates evaluated in (a) and in (b).
        task_optimal: the time-optimal run at the task's own fractions.
    """

    task: Timing
    uniform: Timing
    optimal: OptimalRun
    optimal_fractions: tuple[float, ...]
    evaluations: tuple[int, int]
    task_optimal: OptimalRun

    def to_dict(self) -> dict:
        def timing(t: Timing) -> dict:
            return {"fractions": list(t.fractions), "duration_s": t.duration_s, "reason": t.reason}

        return {
            "task": timing(self.task) | {"time_optimal_s": self.task_optimal.duration_s},
            "uniform": timing(self.uniform),
            "time_optimal": {
                "fractions": list(self.optimal_fractions),
                "duration_s": self.optimal.duration_s,
                "reason": self.optimal.reason,
            },
            "bounds": [LOWEST, HIGHEST],
            "evaluations": {"uniform": self.evaluations[0], "time_optimal": self.evaluations[1]},
        }


def _with(path: JointPath, interior: np.ndarray) -> JointPath:
    return dataclasses.replace(path, fractions=np.r_[0.0, interior, 1.0])


def _uniform_objective(
    plant: Plant, params: Params, path: JointPath, rate: float, reference_s: float
) -> Callable[[np.ndarray], float]:
    """Interior fractions -> the uniformly scaled shortest duration (s), unconfirmed."""

    def objective(interior: np.ndarray) -> float:
        law = UniformTimeLaw(reference_s)
        try:
            result = check_path(plant, params, _with(path, interior), law, rate, shortest=False)
        except SamplingError:
            return PENALTY
        k, _ = scale_factor(result.limits)
        return k * reference_s if 0 < k < math.inf else PENALTY

    return objective


def _optimal_objective(
    plant: Plant,
    params: Params,
    path: JointPath,
    unit_s: float,
    uniform: Callable[[np.ndarray], float],
) -> Callable[[np.ndarray], float]:
    """Interior fractions -> the time-optimal duration on the search grid (s).

    ``uniform`` (the objective of (a)) first: a path that leaves a stroke or a joint range
    (which the solver does not see: no speed changes them) or cannot be held is no
    candidate."""

    def objective(interior: np.ndarray) -> float:
        if uniform(interior) >= PENALTY:
            return PENALTY
        profile = time_optimal_profile(
            plant, params, _with(path, interior), unit_s, SEARCH_INTERVALS,
            end_ratio=SEARCH_END_RATIO,
        )  # fmt: skip
        if profile.x is None:
            return PENALTY
        return GridTimeLaw(profile.grid, profile.x).duration_s

    return objective


class _Counted:
    """An objective that remembers every value it gave (fractions rounded to 1e-9)."""

    def __init__(self, objective: Callable[[np.ndarray], float]) -> None:
        self.objective = objective
        self.seen: dict[tuple[float, ...], float] = {}

    def __call__(self, interior: np.ndarray) -> float:
        key = tuple(round(float(f), 9) for f in interior)
        if key not in self.seen:
            self.seen[key] = self.objective(np.asarray(key))
        return self.seen[key]

    def best(self) -> tuple[np.ndarray, float]:
        key = min(self.seen, key=self.seen.__getitem__)
        return np.asarray(key), self.seen[key]

    def best_k(self, k: int) -> list[np.ndarray]:
        """The k candidates with the shortest durations so far, shortest first."""
        keys = sorted(self.seen, key=self.seen.__getitem__)[:k]
        return [np.asarray(key) for key in keys]


def spread(interior: np.ndarray) -> np.ndarray:
    """Interior fractions moved into [LOWEST, HIGHEST] and at least MIN_GAP apart (the
    task's own may lie closer to the ends or to each other than the search allows)."""
    n = len(interior)
    room = LOWEST + MIN_GAP * np.arange(n), HIGHEST - MIN_GAP * np.arange(n)[::-1]
    fractions = np.clip(np.asarray(interior, dtype=float), *room)
    for i in range(1, n):
        fractions[i] = max(fractions[i], fractions[i - 1] + MIN_GAP)
    return fractions


def _candidates(count: int, points: int) -> list[np.ndarray]:
    """Evenly spaced fractions and ``count`` more drawn at random (seeded), all spread."""
    rng = np.random.default_rng(0)
    even = np.linspace(LOWEST, HIGHEST, points + 2)[1:-1]
    drawn = [spread(np.sort(rng.uniform(LOWEST, HIGHEST, points))) for _ in range(count)]
    return [spread(even), *drawn]


def _scan(objective: _Counted, points: int) -> None:
    """A single via point: its whole range on a grid."""
    for f in np.linspace(LOWEST, HIGHEST, points):
        objective(np.array([f]))


def _refine(objective: _Counted, start: np.ndarray, xatol: float, sweeps: int) -> None:
    """Bounded Brent minimisation of one via point at a time, neighbours held, in sweeps."""
    from scipy.optimize import minimize_scalar

    interior = start.copy()
    value = objective(interior)
    for _ in range(sweeps):
        before = value
        for i in range(len(interior)):
            lo = max(LOWEST, interior[i - 1] + MIN_GAP) if i > 0 else LOWEST
            hi = min(HIGHEST, interior[i + 1] - MIN_GAP) if i + 1 < len(interior) else HIGHEST
            if hi <= lo:
                continue

            def along(f: float, i: int = i) -> float:
                trial = interior.copy()
                trial[i] = f
                return objective(trial)

            found = minimize_scalar(
                along, bounds=(lo, hi), method="bounded", options={"xatol": xatol}
            )
            if found.fun < value:
                interior[i], value = float(found.x), float(found.fun)
        if before - value <= SETTLED * value:
            break


def _search(
    objective: _Counted,
    seeds: list[np.ndarray],
    points: int,
    xatol: float,
    starts: int,
    sweeps: int = SWEEPS,
) -> np.ndarray:
    """A single via point: a scan of ``points``, then Brent from the best. Several: the
    seeds and ``points`` evenly spaced and random fractions, then sweeps of Brent from the
    ``starts`` best: a local search from several starts."""
    if len(seeds[0]) == 1:
        _scan(objective, points)
    else:
        for candidate in _candidates(points, len(seeds[0])):
            objective(candidate)
    for seed in seeds:
        objective(seed)
    for start in objective.best_k(1 if len(seeds[0]) == 1 else starts):
        _refine(objective, start, xatol, sweeps)
    return objective.best()[0]


def free_timing(
    plant: Plant,
    params: Params,
    path: JointPath,
    uniform: Result,
    sample_rate_hz: float,
    limit_curve: bool = False,
) -> FreeTiming:
    """Search the via fractions of ``path`` for (a) the shortest uniformly scaled duration of
    its profile and (b) the shortest time-optimal traversal; confirm both.

    Args:
        uniform: the task's own profile at one of its durations, its shortest duration
            filled in (the reference duration of the search and the task's own timing).
        limit_curve: also compute the limit curve of (b)'s path speed (for the figure).
    """
    task_fractions = tuple(float(f) for f in path.fractions)
    verdict = uniform.verdict
    task = Timing(task_fractions, verdict.shortest_duration_s, verdict.shortest_reason)
    interior = np.asarray(path.fractions[1:-1], dtype=float)
    own = optimize_path(plant, params, path, uniform, sample_rate_hz)
    if len(interior) == 0:
        return FreeTiming(task, task, own, task_fractions, (0, 0), own)
    if len(interior) > MAX_VIA_POINTS:
        raise FreeTimingError(
            "path",
            f"the free timing searches at most {MAX_VIA_POINTS} via points; this task has "
            f"{len(interior)}",
        )
    reference = verdict.duration_s
    seeds = [spread(interior)]
    by_uniform = _Counted(_uniform_objective(plant, params, path, sample_rate_hz, reference))
    best_uniform = _search(by_uniform, seeds, SCAN_POINTS, 1e-4, starts=3)
    uniform_path = _with(path, best_uniform)
    law = UniformTimeLaw(reference)
    found = check_path(plant, params, uniform_path, law, sample_rate_hz).verdict
    uniform_timing = Timing(
        _plain(uniform_path.fractions), found.shortest_duration_s, found.shortest_reason
    )

    unit = found.shortest_duration_s or verdict.shortest_duration_s or reference
    by_optimal = _Counted(_optimal_objective(plant, params, path, unit, by_uniform))
    seeds = [best_uniform, *seeds, *by_uniform.best_k(4)]
    # A time-optimal candidate costs ~0.1 s: fewer random starts and sweeps than (a).
    best_optimal = _search(by_optimal, seeds, 10, 2e-3, starts=1, sweeps=2)
    optimal_path = _with(path, best_optimal)
    comparison = check_path(plant, params, optimal_path, law, sample_rate_hz)
    run = optimize_path(
        plant, params, optimal_path, comparison, sample_rate_hz, limit_curve=limit_curve
    )
    evaluations = (len(by_uniform.seen), len(by_optimal.seen))
    return FreeTiming(task, uniform_timing, run, _plain(optimal_path.fractions), evaluations, own)


def _plain(fractions: np.ndarray) -> tuple[float, ...]:
    return tuple(float(f) for f in fractions)
