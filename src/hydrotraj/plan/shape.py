"""The free path of a plan: a piecewise quintic in s through the task's path points.

The path q(s), s in [0, 1], is a quintic Hermite polynomial between consecutive knots: the
task's path points at their fractions and ``per_segment`` more knots evenly spaced between
each two. At every knot its value, slope and curvature are the unknowns θ, except the values
at the path points, which are the IK's solutions (fixed). The path is C² in s, so the drives
along it are continuous in time for any C¹ time law; and a knot's unknowns change the path
only on the two intervals beside it.

q, q' and q'' at any point are affine in θ (:meth:`ShapeLayout.basis`): the planner's
derivatives in θ are those in the path's local state (q, q', q'') at each point, chained
with this basis, so they cost 3 n perturbations whatever the number of knots.

Given the task's own path, :meth:`ShapeLayout.from_path` takes its values, slopes and
curvatures at the knots: the quintics through them reproduce a cubic or quintic profile
exactly, so the plan starts from the task's path.

Shapes: knots (K,); values, slopes, curvatures (K, n_ind); θ (V,) the unknowns; a basis at
N points (3, N, n_ind) and (3, N, n_ind, V).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hydrotraj.motion.path import PLANNED, JointPath
from hydrotraj.splines import hermite_quintic

VALUE, SLOPE, CURVATURE = 0, 1, 2
"""The kinds of unknown at a knot."""


@dataclass(frozen=True, eq=False)
class ShapeBasis:
    """(q, q', q'') = base + matrix θ at N points: ``base`` (3, N, n), ``matrix`` (3, N, n, V).

    Each point depends on the unknowns of the two knots around it only, so ``matrix`` is
    mostly zeros (exact zeros: the planner keeps its derivatives sparse by them)."""

    base: np.ndarray
    matrix: np.ndarray

    def at(self, theta: np.ndarray) -> np.ndarray:
        """(3, N, n) q, q', q'' of θ (V,)."""
        return self.base + self.matrix @ theta

    def components(self) -> np.ndarray:
        """(3 n, N, V): ∂(q, q', q'')_c / ∂θ per local component c = 3-index · n + joint."""
        kinds, points, n, size = self.matrix.shape
        return self.matrix.transpose(0, 2, 1, 3).reshape(kinds * n, points, size)


@dataclass(frozen=True, eq=False)
class ShapeLayout:
    """Where the knots are and which numbers are unknowns.

    Attributes:
        knots: (K,) increasing values of s, 0 first and 1 last.
        points: (P,) indices of the path points among the knots.
        waypoints: (P, n) the path points' joint positions (fixed values but at ``loose``).
        point_names: (P,) their names.
        loose: path points whose joint values are unknowns too (a plan may pass near them:
            :mod:`hydrotraj.plan.points`).
    """

    knots: np.ndarray
    points: np.ndarray
    waypoints: np.ndarray
    point_names: tuple[str, ...]
    loose: tuple[int, ...] = ()

    @classmethod
    def around(cls, path: JointPath, per_segment: int, loose: tuple[int, ...] = ()) -> ShapeLayout:
        """Knots at the path's points and ``per_segment`` more between each two; the values
        at the ``loose`` path points unknowns too."""
        pieces, points = [], []
        for a, b in zip(path.fractions[:-1], path.fractions[1:], strict=True):
            points.append(sum(len(p) for p in pieces))
            pieces.append(a + (b - a) * np.arange(per_segment + 1) / (per_segment + 1))
        points.append(sum(len(p) for p in pieces))
        knots = np.concatenate([*pieces, [1.0]])
        waypoints = np.asarray(path.waypoints)
        return cls(knots, np.array(points), waypoints, path.point_names, tuple(loose))

    @property
    def fractions(self) -> np.ndarray:
        """(P,) the path points' values of s."""
        return self.knots[self.points]

    @property
    def n(self) -> int:
        """The number of independent joints."""
        return self.waypoints.shape[1]

    @property
    def fixed(self) -> np.ndarray:
        """(P − L,) indices among the path points of those whose values are fixed."""
        return np.setdiff1d(np.arange(len(self.points)), np.asarray(self.loose, dtype=int))

    @property
    def free_values(self) -> np.ndarray:
        """(F,) indices of the knots whose values are unknowns (all but the fixed path
        points)."""
        return np.setdiff1d(np.arange(len(self.knots)), self.points[self.fixed])

    def values_of(self, point: int) -> np.ndarray:
        """(n,) indices in θ of the joint values at path point ``point`` (a loose one)."""
        position = int(np.searchsorted(self.free_values, self.points[point]))
        if self.free_values[position] != self.points[point]:
            raise ValueError(f"path point {point} is not loose")
        return position * self.n + np.arange(self.n)

    @property
    def size(self) -> int:
        """V: the number of unknowns."""
        return (len(self.free_values) + 2 * len(self.knots)) * self.n

    def split(self, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """θ (V,) -> values, slopes, curvatures, each (K, n)."""
        k, n, free = len(self.knots), self.n, self.free_values
        values = np.empty((k, n))
        fixed = self.fixed
        values[self.points[fixed]] = self.waypoints[fixed]
        cut = len(free) * n
        values[free] = theta[:cut].reshape(-1, n)
        slopes = theta[cut : cut + k * n].reshape(k, n)
        curvatures = theta[cut + k * n :].reshape(k, n)
        return values, slopes, curvatures

    def unknowns(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(V,) each unknown's knot, kind (VALUE, SLOPE, CURVATURE) and joint."""
        k, n, free = len(self.knots), self.n, self.free_values
        knot = np.concatenate(
            [np.repeat(free, n), np.repeat(np.arange(k), n), np.repeat(np.arange(k), n)]
        )
        kind = np.concatenate(
            [np.full(len(free) * n, VALUE), np.full(k * n, SLOPE), np.full(k * n, CURVATURE)]
        )
        joint = np.tile(np.arange(n), len(free) + 2 * k)
        return knot, kind, joint

    def scale(self) -> np.ndarray:
        """(V,) each unknown per unit of the joint's displacement it makes (rad or m): 1 for
        a value, 1/h for a slope, 1/h² for a curvature, h the knot intervals beside it. The
        planner's steps are in these units, so a trust region of 0.1 rad means the same for
        every kind."""
        knot, kind, _ = self.unknowns()
        spans = np.diff(self.knots)
        beside = np.array([np.mean(spans[max(0, k - 1) : k + 1]) for k in range(len(self.knots))])
        h = beside[knot]
        return np.where(kind == VALUE, 1.0, np.where(kind == SLOPE, 1.0 / h, 1.0 / h**2))

    def end_slopes(self) -> np.ndarray:
        """Indices of the unknowns that are the slopes at s = 0 and s = 1."""
        knot, kind, _ = self.unknowns()
        last = len(self.knots) - 1
        return np.flatnonzero((kind == SLOPE) & ((knot == 0) | (knot == last)))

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
            values[self.points],
            PLANNED,
            point_names=template.point_names,
            load_com_m=template.load_com_m,
            notes=template.notes,
            shape=shape,
        )

    def evaluate(self, theta: np.ndarray, s: np.ndarray) -> np.ndarray:
        """(3, N, n) q(s), q'(s), q''(s) of θ at (N,) s."""
        values, slopes, curvatures = self.split(theta)
        shape = hermite_quintic(self.knots, values, slopes, curvatures)
        return np.stack(shape.derivatives(s))

    def basis(self, s: np.ndarray) -> ShapeBasis:
        """The affine map θ -> (q, q', q'') at (N,) ``s``. The quintics are linear in the
        knots' values, slopes and curvatures, so each unknown's column is the path of a unit
        θ less the path of none (exact, zeros where the unknown does not reach)."""
        zero = np.zeros(self.size)
        base = self.evaluate(zero, s)
        columns = np.empty((*base.shape, self.size))
        for j in range(self.size):
            unit = zero.copy()
            unit[j] = 1.0
            columns[..., j] = self.evaluate(unit, s) - base
        return ShapeBasis(base, columns)
