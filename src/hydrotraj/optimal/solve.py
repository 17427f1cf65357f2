"""The time-optimal traversal of a joint path, confirmed by the normal verdict.

1. The path dynamics at the grid points in three batched RNEA passes
   (:func:`~hydrotraj.physics.phase.path_dynamics`), every limit kind's constraints as rows
   on (s̈, ṡ²) (:mod:`hydrotraj.limits.path`, :mod:`hydrotraj.optimal.rows`).
2. TOPP-RA (:mod:`hydrotraj.optimal.topp_ra`, or toppra with ``solver="toppra"``) without
   the linearised limits (the pumps' power); then with them, linearised at the last
   profile and solved again until the duration settles (each profile is feasible for the
   next linearisation, so the duration never rises; the power is exact at the fixed
   point).
3. The profile as a time law, sampled densely (every grid segment in
   :data:`DENSE_PER_SEGMENT` steps, both sides of each grid instant) and judged by
   :func:`~hydrotraj.evaluation.evaluate`. Where a limit is exceeded between grid points,
   the law is stretched uniformly by the factor the limits give on those samples
   (:func:`~hydrotraj.shortest.scale_factor`; a stretched law passes the same path points),
   and judged again. Only a duration that passed is reported.

Shapes: grid (G,); x (G,) in 1/s².
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from hydrotraj import limits
from hydrotraj.evaluation import evaluate
from hydrotraj.limits.path import AlongPath, Rows
from hydrotraj.motion.path import JointPath
from hydrotraj.motion.timelaw import GridTimeLaw
from hydrotraj.motion.trajectory import Trajectory, sample
from hydrotraj.optimal.grid import END_RATIO, path_grid
from hydrotraj.optimal.rows import limit_rows, midpoint_rows, stage_rows, tightened
from hydrotraj.optimal.topp_ra import Solved, solve_topp_ra
from hydrotraj.physics.phase import PathDynamics, path_dynamics, path_motion
from hydrotraj.plant.params import Params
from hydrotraj.plant.plant import Plant
from hydrotraj.result import Result
from hydrotraj.shortest import scale_factor

DENSE_PER_SEGMENT = 20
"""Samples per grid segment in the re-check (the issue asks for at least 20× the grid)."""

OFFSET_PER_SEGMENT = 10
"""Samples per grid segment of the second re-check, at instants the first has not."""

POWER_ROUNDS = 30
"""Re-linearisations of the power limits at most."""

POWER_SETTLED = 1e-6
"""Relative change of the duration below which the power linearisation has settled."""

END_ZONE = 1e-3
"""How near the ends (in s) the rows keep a margin."""
END_MARGIN = 0.01
"""Share of the rest margin the rows keep there: 1 % of the drive between static and
capacity."""

PRE_STRETCH = 1.0 + 1e-5
"""Uniform stretch of the solver's profile before its first re-check."""

BACK_OFFS = 6
"""Uniform stretches tried at most before the re-check gives up."""

Solver = Literal["topp_ra", "toppra"]
"""Which TOPP-RA solves the profile: hydrotraj's own with closed-form stage LPs
(:mod:`.topp_ra`), or toppra's (:mod:`.toppra_solve`, the cross-check in the tests; it
imports toppra, and with it scipy.interpolate and matplotlib.pyplot)."""

SOLVER_METHODS: dict[Solver, str] = {
    "topp_ra": "TOPP-RA (interpolation discretisation, closed-form stage LPs)",
    "toppra": "toppra (TOPP-RA, interpolation discretisation, seidel LP)",
}
"""How each solver is named in ``hydrotraj optimize --json``'s method."""


@dataclass(frozen=True, eq=False)
class Profile:
    """The time-optimal ṡ² on the grid before the re-check.

    Attributes:
        grid: (G,) path parameters; x: (G,) ṡ² (1/s²); None with ``reason`` on failure.
        limit_x: (G,) the largest ṡ² at which some s̈ satisfies every limit (the limit curve).
        power_rounds: linearisations of the power limits solved (0 without power limits).
        solver: which solver gave it (:data:`Solver`).
    """

    grid: np.ndarray
    x: np.ndarray | None
    reason: str
    limit_x: np.ndarray | None = None
    power_rounds: int = 0
    solver: Solver = "topp_ra"


@dataclass(frozen=True, eq=False)
class Optimal:
    """A confirmed time-optimal traversal, or why there is none.

    Attributes:
        law: the time law (None on failure); result: its dense re-check, FEASIBLE.
        profile: what the solver gave before the re-check.
        stretch: the uniform factor the re-check needed (1.0: none).
        reason: why there is no traversal (empty on success).
    """

    law: GridTimeLaw | None
    result: Result | None
    profile: Profile
    stretch: float = 1.0
    reason: str = ""
    rechecks: int = field(default=0)

    @property
    def duration_s(self) -> float | None:
        return None if self.law is None else self.law.duration_s


def _with_sides(grid: np.ndarray, jumps: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(E,) evaluation points with each jump of q'' twice (left limit first), and (G,) indices
    of each grid point's right and left limits among them."""
    inner = jumps[(jumps > 0) & (jumps < 1)]
    points = np.sort(np.concatenate([grid, inner]))
    left = np.searchsorted(points, grid, side="left")
    right = np.searchsorted(points, grid, side="right") - 1
    return points, right, left


@dataclass(frozen=True, eq=False)
class _Problem:
    """One path's limits on its grid as the solver's rows (solver units), and how to solve
    them.

    Attributes:
        grid: (G,); points: (E,) the grid with each q'' jump twice; right, left: (G,) indices
            of each grid point's right and left limits in ``points``.
        pd: the path dynamics at ``points``; base: the pressure rows there.
        x_max: (G,) speed bounds; mid_rows: the speed bounds at the stage midpoints (unit
            normals);
        margin: (E,) the share of its rest margin each point's rows keep.
        solver: which TOPP-RA solves them.
    """

    plant: Plant
    params: Params
    path: JointPath
    unit_s: float
    grid: np.ndarray
    points: np.ndarray
    right: np.ndarray
    left: np.ndarray
    pd: PathDynamics
    base: Rows
    x_max: np.ndarray
    mid_rows: Rows
    margin: np.ndarray
    solver: Solver = "topp_ra"

    def solve(self, rows: Rows, curve: bool = False) -> Solved:
        """TOPP-RA on ``rows`` (at ``points``), with the speed bounds."""
        rows = tightened(rows, self.margin)
        spans = np.diff(self.grid)
        # stage_rows gives unit normals, and so does mid_rows.
        rows = stage_rows(rows.take(self.right), rows.take(self.left), spans) + self.mid_rows
        if self.solver == "toppra":
            # Only here: importing toppra costs some 0.7 s (scipy.interpolate, pyplot).
            from hydrotraj.optimal.toppra_solve import solve_toppra

            return solve_toppra(self.path, self.grid, rows, self.x_max, curve)
        return solve_topp_ra(self.grid, rows, self.x_max, curve)

    def with_power(self, x_lin: np.ndarray, x_top: np.ndarray | None = None) -> Rows:
        """The rows of every limit, those that are linearised (the pumps' power) at (G,)
        ``x_lin``; where even ``x_top`` (G,) leaves them slack they may be left out."""
        at = np.interp(self.points, self.grid, x_lin)
        top = None if x_top is None else np.interp(self.points, self.grid, x_top)
        along = AlongPath(self.plant, self.params, self.unit_s, self.pd, at, top)
        return self.base + limit_rows(along)

    def duration(self, x: np.ndarray) -> float:
        """The duration of a profile (G,), in solver units."""
        return GridTimeLaw(self.grid, x).duration_s


def _problem(
    plant: Plant,
    params: Params,
    path: JointPath,
    unit_s: float,
    intervals: int,
    end_ratio: float,
    solver: Solver,
    grid: np.ndarray | None = None,
) -> _Problem:
    grid = path_grid(path, intervals, end_ratio) if grid is None else grid
    points, right, left = _with_sides(grid, path.jumps)
    q, dq, ddq = path.evaluate(points)
    pd = path_dynamics(plant, params, points, q, dq, ddq)
    along = AlongPath(plant, params, unit_s, pd)
    base = limit_rows(along)
    x_all = limits.speed_limit(along)
    mids = 0.5 * (grid[:-1] + grid[1:])
    q_mid, dq_mid, _ = path.evaluate(mids)
    x_mid = limits.speed_limit(
        AlongPath(plant, params, unit_s, path_motion(plant, params, mids, q_mid, dq_mid))
    )
    # Within END_ZONE of the rest-to-rest ends the coefficients change by some 5 % from one
    # grid point to the next, and a limit can be exceeded by ~0.2 % between them; there the
    # rows leave a margin (the motion spends a small share of its time there).
    margin = np.where((points <= END_ZONE) | (points >= 1.0 - END_ZONE), END_MARGIN, 0.0)
    return _Problem(
        plant,
        params,
        path,
        unit_s,
        grid,
        points,
        right,
        left,
        pd,
        base,
        np.minimum(x_all[right], x_all[left]),
        midpoint_rows(np.diff(grid), x_mid).normalized(),
        margin,
        solver,
    )


def time_optimal_profile(
    plant: Plant,
    params: Params,
    path: JointPath,
    unit_s: float,
    intervals: int = 300,
    limit_curve: bool = False,
    end_ratio: float = END_RATIO,
    solver: Solver = "topp_ra",
    grid: np.ndarray | None = None,
) -> Profile:
    """The time-optimal rest-to-rest ṡ² along ``path`` under every speed-dependent limit.

    Args:
        unit_s: the time unit of the solver: the uniformly scaled shortest duration (so
            that its numbers are of order one, and the power limits are first linearised at
            a speed known to meet them), or another duration of the order of the answer.
        intervals: uniform grid steps (refined towards the ends, see :func:`path_grid`).
        limit_curve: also compute the limit curve (the feasible ṡ² at each grid point).
        end_ratio: growth of the grid's steps away from the ends (coarser: faster, less
            accurate near the ends).
        solver: hydrotraj's TOPP-RA, or toppra's (the cross-check).
        grid: (G,) the grid itself, from 0 to 1 (with the path points in it), instead of
            ``intervals`` and ``end_ratio``: the planner's, so that its start is the optimum
            of its own discretisation.
    """
    problem = _problem(plant, params, path, unit_s, intervals, end_ratio, solver, grid)
    grid = problem.grid
    power = limits.linearised(plant, params)
    solved = problem.solve(problem.base, limit_curve and not power)
    if solved.x is None:
        return Profile(grid, None, solved.reason, _limit(solved.feasible, unit_s), 0, solver)
    x, feasible, rounds = solved.x, solved.feasible, 0
    if power:
        x, feasible, rounds, reason = _relinearised(problem, x, limit_curve)
        if x is None:
            return Profile(grid, None, reason, _limit(feasible, unit_s), rounds, solver)
    return Profile(grid, x / unit_s**2, "", _limit(feasible, unit_s), rounds, solver)


def _limit(feasible: np.ndarray | None, unit_s: float) -> np.ndarray | None:
    return None if feasible is None else feasible[:, 1] / unit_s**2


def _relinearised(
    problem: _Problem, free: np.ndarray, curve: bool
) -> tuple[np.ndarray | None, np.ndarray | None, int, str]:
    """Solve again with the power limits linearised at the last profile until it settles.

    The first linearisation is at the profile without power limits, ``free`` (which lies
    above the optimum: from there it converges in the fewest rounds); should its tangents
    leave no motion, at ``free`` but no higher than ṡ² = 1 in solver units: the constant
    path speed of the uniformly scaled shortest duration, which meets every limit at every
    grid point, so its tangents leave that motion feasible. Should they leave none all the
    same (a unit that is not that duration), they are taken at a quarter of it, and so on.

    Each profile is feasible for the next linearisation, so in exact arithmetic the
    duration only falls. In floating point a round can refuse, or do worse than, a profile
    that touches every tangent (toppra's seidel solver works with absolute tolerances; the
    closed-form solver is exact to round-off but keeps toppra's margin inside the
    controllable sets, and the tangents move by round-off): such a round is solved again
    with power rows only where the power can bind (where even ``free``, an upper bound of
    every solution, leaves a cap below the pump's relief); a round that still fails or is
    slower ends the iteration with the best profile found.

    Returns (x on the grid or None, the limit curve or None, rounds, reason)."""
    starts = [free, np.minimum(free, 1.0)]
    x0, best, best_s, rounds, shrink = starts.pop(0), None, math.inf, 0, 1.0
    for rounds in range(1, POWER_ROUNDS + 1):
        solved = problem.solve(problem.with_power(x0 * shrink))
        if solved.x is None and best is None and starts:
            x0 = starts.pop(0)
            solved = problem.solve(problem.with_power(x0))
        if solved.x is None:
            solved = problem.solve(problem.with_power(x0 * shrink, free))
        if solved.x is None:
            if best is not None:
                break
            if shrink < 1e-6:
                return None, None, rounds, solved.reason
            shrink /= 4.0
            continue
        duration = problem.duration(solved.x)
        if duration > best_s * (1 + 1e-9):
            break
        settled = best is not None and best_s - duration <= POWER_SETTLED * duration
        best, best_s, x0, shrink = solved.x, duration, solved.x, 1.0
        if settled:
            break
    feasible = problem.solve(problem.with_power(best), curve=True).feasible if curve else None
    return best, feasible, rounds, ""


def dense_times(
    law: GridTimeLaw, per_segment: int = DENSE_PER_SEGMENT, offset: float = 0.0
) -> np.ndarray:
    """(N,) instants: each grid segment in ``per_segment`` equal steps (shifted by ``offset``
    of a step), both ends of the motion, and with no offset every interior grid instant
    twice (its left and right limits)."""
    t = law.grid_instants
    steps = (np.arange(per_segment) + offset) / per_segment
    inner = (t[:-1, None] + np.diff(t)[:, None] * steps[None, :]).ravel()
    if offset == 0.0:  # inner holds each segment's start: add its end, the left limit
        return np.sort(np.concatenate([inner, t[1:-1], t[-1:]]))
    return np.concatenate([t[:1], inner, t[-1:]])


def dense_trajectory(
    path: JointPath,
    law: GridTimeLaw,
    sample_rate_hz: float,
    offset: float = 0.0,
    per_segment: int = DENSE_PER_SEGMENT,
) -> Trajectory:
    """The path traversed by ``law`` at its dense re-check instants."""
    # The optimum may pass path points closer than the 1 ms a task's timing may give them.
    t = dense_times(law, per_segment, offset)
    return sample(path, law, sample_rate_hz, t=t, label="time-optimal", min_segment_s=0.0)


def confirmed(
    plant: Plant, params: Params, path: JointPath, profile: Profile, sample_rate_hz: float
) -> Optimal:
    """The profile's time law judged by the verdict at two sets of instants, stretched
    uniformly until both pass: :data:`DENSE_PER_SEGMENT` per grid segment with both sides of
    every grid instant (the result reported), and :data:`OFFSET_PER_SEGMENT` per segment at
    other instants (a quarter of their step later)."""
    if profile.x is None:
        return Optimal(None, None, profile, reason=profile.reason)
    # The solver leaves its limits at equality at the grid points; the samples between them
    # sit within ~1e-6 of it either way: a 1e-5 stretch spares most runs a second round.
    law = GridTimeLaw(profile.grid, profile.x).scaled(PRE_STRETCH)
    stretch, rechecks = PRE_STRETCH, 0
    for _ in range(BACK_OFFS):
        result = evaluate(plant, params, dense_trajectory(path, law, sample_rate_hz))
        rechecks += 1
        judged = result
        if result.verdict.feasible:
            second = dense_trajectory(path, law, sample_rate_hz, 0.25, OFFSET_PER_SEGMENT)
            judged = evaluate(plant, params, second)
            rechecks += 1
            if judged.verdict.feasible:
                return Optimal(law, result, profile, stretch, rechecks=rechecks)
        k, reason = scale_factor(judged.limits)
        if math.isinf(k):
            return Optimal(None, result, profile, reason=f"infeasible at any speed: {reason}")
        k = max(k, 1.0 + 1e-9) * (1.0 + 1e-9 * rechecks)
        law, stretch = law.scaled(k), stretch * k
    return Optimal(
        None, result, profile, reason="the time-optimal motion did not pass its dense re-check"
    )
