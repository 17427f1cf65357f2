"""The geometric joint path: q(s), q'(s), q''(s) for s in [0, 1] through the IK solutions.

A path says where the joints go, not when: a time law s(t) (:mod:`hydrotraj.motion.timelaw`)
says when. The task's profiles are paths whose parameter is the normalised time, so the
uniform time law s = t/T gives back exactly the profile built in time.

The IK at the path points depends only on the path points, the load's centre of mass, the
branch and the redundancy rules; :func:`plan_path` solves it once per thread and plant for
each such combination.

Shapes: s (N,); q, dq, ddq (N, n_ind); fractions (P,); waypoints (P, n_ind).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from hydrotraj.motion.ik import (
    PathPointError,
    branch_signs,
    held_columns,
    solve_path_with_notes,
)
from hydrotraj.motion.profiles import Trapezoid, cubic_via, quintic, s_curve
from hydrotraj.motion.task import PROFILES, Task
from hydrotraj.plant.params import LoadParams, load_point
from hydrotraj.plant.plant import Plant
from hydrotraj.splines import PiecewisePolynomial


@dataclass(frozen=True, eq=False)
class JointPath:
    """q(s) through (P, n_ind) ``waypoints`` at path parameters ``fractions`` (0 … 1).

    Attributes:
        fractions: (P,) values of s at the path points, 0 first and 1 last.
        waypoints: (P, n_ind) independent joint positions there (rad or m).
        profile: the shape between them (:data:`~hydrotraj.motion.task.PROFILES`).
        blend_fraction: trapezoidal and s-curve only.
        point_names: (P,) names of the path points.
        load_com_m: the load's centre of mass the IK was solved for (m, in the load link's
            frame); None for waypoints given from elsewhere.
        notes: choices the IK made that a verdict should mention.
        shape: a path shaped elsewhere (profile ``"planned"``: :mod:`hydrotraj.plan`), a C²
            piecewise polynomial in s through the waypoints; None: the profile's shape.
    """

    fractions: np.ndarray
    waypoints: np.ndarray
    profile: str = "cubic-via"
    blend_fraction: float = 1.0 / 3.0
    point_names: tuple[str, ...] = ()
    load_com_m: tuple[float, float, float] | None = None
    notes: tuple[str, ...] = ()
    shape: PiecewisePolynomial | None = field(default=None, repr=False)
    _shape: object = field(init=False, repr=False)

    def __post_init__(self) -> None:
        fractions = np.array(self.fractions, dtype=float)
        waypoints = np.array(self.waypoints, dtype=float)
        fractions.setflags(write=False)
        waypoints.setflags(write=False)
        if waypoints.ndim != 2 or len(waypoints) != len(fractions) or len(fractions) < 2:
            raise ValueError("a path needs (P, n) waypoints at P >= 2 fractions")
        if fractions[0] != 0.0 or fractions[-1] != 1.0 or np.any(np.diff(fractions) <= 0):
            raise ValueError("path fractions must increase strictly from 0 to 1")
        if self.shape is not None:
            shape: object = _planned(self.shape, fractions, waypoints, self.profile)
        elif self.profile == "cubic-via":
            shape = cubic_via(fractions, waypoints)
        elif self.profile == "quintic":
            shape = quintic(fractions, waypoints)
        elif self.profile == "trapezoidal":
            shape = Trapezoid(fractions, waypoints, self.blend_fraction)
        elif self.profile == "s-curve":
            shape = s_curve(fractions, waypoints, self.blend_fraction)
        else:
            raise ValueError(f"unknown profile {self.profile!r}; expected one of {PROFILES}")
        object.__setattr__(self, "fractions", fractions)
        object.__setattr__(self, "waypoints", waypoints)
        object.__setattr__(self, "_shape", shape)

    @property
    def jumps(self) -> np.ndarray:
        """(J,) interior values of s where q''(s) jumps (trapezoidal blend ends); else empty."""
        if isinstance(self._shape, Trapezoid):
            corners = np.unique(self._shape.corners)
            return corners[(corners > 0.0) & (corners < 1.0)]
        return np.empty(0)

    def evaluate(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """q(s), q'(s), q''(s), each (N, n_ind), at (N,) path parameters.

        A value of s given twice is a left limit first where q'' jumps (trapezoidal).
        """
        s = np.asarray(s, dtype=float)
        if isinstance(self._shape, Trapezoid):
            return self._shape(s)
        q, dq, ddq = self._shape.derivatives(s)  # type: ignore[attr-defined]
        return q, dq, ddq


PLANNED = "planned"
"""The profile name of a path shaped elsewhere (``JointPath.shape``)."""


def _planned(
    shape: PiecewisePolynomial, fractions: np.ndarray, waypoints: np.ndarray, profile: str
) -> PiecewisePolynomial:
    """A given shape, checked to be one: over [0, 1], through every waypoint (1e-9)."""
    if profile != PLANNED:
        raise ValueError(f"a path with a given shape has the profile {PLANNED!r}")
    if shape.knots[0] != 0.0 or shape.knots[-1] != 1.0:
        raise ValueError("a path's shape must span s = 0 … 1")
    miss = np.max(np.abs(shape(fractions) - waypoints))
    if not miss <= 1e-9 * max(1.0, float(np.max(np.abs(waypoints)))):
        raise ValueError(f"the shape misses its waypoints by {miss:.3g}")
    return shape


def _planned_for(load: LoadParams | None, task: Task) -> tuple[float, float, float] | None:
    """The load point the IK depends on: None where no path point gives a position (a path
    of joints, yaws and pitches holds for any load)."""
    if all(target.position is None for target in task.targets):
        return None
    return load_point(load)


def _solved(
    plant: Plant, load: LoadParams | None, task: Task
) -> tuple[np.ndarray, tuple[str, ...]]:
    """(P, n_ind) IK solutions at the task's path points and the notes of the choices made,
    solved once per thread for each (path points, load centre of mass, branch, redundancy):
    the load's mass and inertia do not move them. Failures (:class:`PathPointError`, field
    ``path[i]``) are remembered too."""
    key = ("ik", task.targets, _planned_for(load, task), task.branch, task.redundancy)

    def solve() -> tuple[np.ndarray, tuple[str, ...]]:
        signs = branch_signs(plant, task.branch)
        held = held_columns(plant, task.redundancy)
        waypoints, notes = solve_path_with_notes(
            plant, plant.loaded_model(load), task.targets, signs, held
        )
        waypoints.setflags(write=False)
        return waypoints, notes

    return plant.scratch.memo(key, solve, errors=(PathPointError,))


def plan_path(plant: Plant, load: LoadParams | None, task: Task) -> JointPath:
    """The task's joint path through the IK solutions, with the task's profile (memoised on
    the task and the load's centre of mass, like the IK)."""

    def plan() -> JointPath:
        waypoints, notes = _solved(plant, load, task)
        return JointPath(
            np.asarray(task.fractions, dtype=float),
            waypoints,
            task.profile,
            task.blend_fraction,
            tuple(t.name for t in task.targets),
            _planned_for(load, task),
            notes,
        )

    return plant.scratch.memo(("path", task, _planned_for(load, task)), plan)
