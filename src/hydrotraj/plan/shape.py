"""The free path of a plan: a piecewise quintic in s through the task's path points.

The path q(s), s in [0, 1], is a quintic Hermite polynomial between consecutive knots: the
task's path points at their fractions and ``per_segment`` more knots evenly spaced between
each two. At every knot its value, slope and curvature are the unknowns, except the values at
the path points, which are the IK's solutions (fixed). The path is C² in s, so the drives
along it are continuous in time for any C¹ time law; and a knot's unknowns change the path
only on the two intervals beside it, which keeps the planner's derivatives sparse.

Given the task's own path, :meth:`ShapeLayout.from_path` takes its values, slopes and
curvatures at the knots: the quintics through them reproduce a cubic or quintic profile
exactly, so the plan starts from the task's path.

Shapes: knots (K,); values, slopes, curvatures (K, n_ind); θ (V,) the unknowns.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hydrotraj.motion.path import PLANNED, JointPath
from hydrotraj.splines import hermite_quintic


@dataclass(frozen=True, eq=False)
class ShapeLayout:
    """Where the knots are and which numbers are unknowns.

    Attributes:
        knots: (K,) increasing values of s, 0 first and 1 last.
        points: (P,) indices of the path points among the knots.
        waypoints: (P, n) the path points' joint positions (fixed values).
        point_names: (P,) their names.
        fractions: (P,) their values of s.
    """

    knots: np.ndarray
    points: np.ndarray
    waypoints: np.ndarray
    point_names: tuple[str, ...]

    @classmethod
    def around(cls, path: JointPath, per_segment: int) -> ShapeLayout:
        """Knots at the path's points and ``per_segment`` more between each two."""
        pieces, points = [], []
        for a, b in zip(path.fractions[:-1], path.fractions[1:], strict=True):
            points.append(sum(len(p) for p in pieces))
            pieces.append(a + (b - a) * np.arange(per_segment + 1) / (per_segment + 1))
        points.append(sum(len(p) for p in pieces))
        knots = np.concatenate([*pieces, [1.0]])
        return cls(knots, np.array(points), np.asarray(path.waypoints), path.point_names)

    @property
    def fractions(self) -> np.ndarray:
        return self.knots[self.points]

    @property
    def n(self) -> int:
        return self.waypoints.shape[1]

    @property
    def free_values(self) -> np.ndarray:
        """(F,) indices of the knots whose values are unknowns (all but the path points)."""
        return np.setdiff1d(np.arange(len(self.knots)), self.points)

    @property
    def size(self) -> int:
        """V: the number of unknowns."""
        return (len(self.free_values) + 2 * len(self.knots)) * self.n

    def split(self, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """θ (V,) -> values, slopes, curvatures, each (K, n)."""
        k, n, free = len(self.knots), self.n, self.free_values
        values = np.empty((k, n))
        values[self.points] = self.waypoints
        cut = len(free) * n
        values[free] = theta[:cut].reshape(-1, n)
        slopes = theta[cut : cut + k * n].reshape(k, n)
        curvatures = theta[cut + k * n :].reshape(k, n)
        return values, slopes, curvatures

    def knot_of(self) -> tuple[np.ndarray, np.ndarray]:
        """(V,) the knot of each unknown and (V,) its kind: 0 value, 1 slope, 2 curvature,
        times n plus its joint (so that unknowns of one kind and joint share a number)."""
        k, n, free = len(self.knots), self.n, self.free_values
        knot = np.concatenate(
            [np.repeat(free, n), np.repeat(np.arange(k), n), np.repeat(np.arange(k), n)]
        )
        joint = np.tile(np.arange(n), len(free) + 2 * k)
        kind = np.concatenate(
            [np.zeros(len(free) * n, int), np.ones(k * n, int), np.full(k * n, 2)]
        )
        return knot, kind * n + joint

    def from_path(self, path: JointPath) -> np.ndarray:
        """θ of ``path`` at the knots (exact where the path is a cubic or a quintic)."""
        values, slopes, curvatures = path.evaluate(self.knots)
        free = self.free_values
        return np.concatenate([values[free].ravel(), slopes.ravel(), curvatures.ravel()])

    def path(self, theta: np.ndarray, template: JointPath) -> JointPath:
        """The path of θ, with ``template``'s names and notes."""
        values, slopes, curvatures = self.split(theta)
        shape = hermite_quintic(self.knots, values, slopes, curvatures)
        return JointPath(
            self.fractions,
            self.waypoints,
            PLANNED,
            point_names=template.point_names,
            load_com_m=template.load_com_m,
            notes=template.notes,
            shape=shape,
        )

    def evaluate(self, theta: np.ndarray, s: np.ndarray) -> tuple[np.ndarray, ...]:
        """q(s), q'(s), q''(s) (N, n) of θ at (N,) s."""
        values, slopes, curvatures = self.split(theta)
        shape = hermite_quintic(self.knots, values, slopes, curvatures)
        q, dq, ddq = shape.derivatives(s)
        return q, dq, ddq
