"""What a plan minimises: the duration, or the pump energy in a given duration.

The duration of a profile x (G,) on a grid is Σ 2 Δ_i / (√x_i + √x_{i+1}) (s̈ constant on
each stage): convex in x, with an exact gradient and Hessian (each stage's term depends on
two neighbours, so the Hessian is tridiagonal).

Shapes: x (G,); spans Δ (S,) = (G − 1,).
"""

from __future__ import annotations

import numpy as np

from hydrotraj.plan.programme import Programme
from hydrotraj.plan.scp import Iterate, Model, Objective
from hydrotraj.plan.shape import ShapeLayout


def duration(x: np.ndarray, spans: np.ndarray) -> float:
    """The duration (solver units) of squared path speeds x (G,) on stages ``spans`` (S,)."""
    speed = np.sqrt(np.maximum(x, 0.0))
    return float(np.sum(2.0 * spans / (speed[:-1] + speed[1:])))


def duration_model(x: np.ndarray, spans: np.ndarray, free: np.ndarray) -> tuple[np.ndarray, object]:
    """The duration's gradient (X,) and Hessian (X, X) (scipy sparse, positive semidefinite:
    the duration is convex in x) in the free x (indices ``free``, (X,)); a point at rest
    (x = 0) contributes none, its derivatives being unbounded there."""
    import scipy.sparse as sparse

    speed = np.sqrt(np.maximum(x, 0.0))
    total = speed[:-1] + speed[1:]
    f = 2.0 * spans
    with np.errstate(divide="ignore"):
        half = np.where(speed > 0, 0.5 / speed, 0.0)  # d√x/dx
        quarter = np.where(speed > 0, 0.25 / speed**3, 0.0)  # −d²√x/dx²
    grad = np.zeros(len(x))
    grad[:-1] -= f / total**2 * half[:-1]
    grad[1:] -= f / total**2 * half[1:]
    # d²(f/S)/dx_j dx_k = 2 f/S³ S_j S_k − f/S² S_jk with S_j = d√x_j/dx_j.
    first = 2.0 * f / total**3
    diagonal = np.zeros(len(x))
    diagonal[:-1] += first * half[:-1] ** 2 + f / total**2 * quarter[:-1]
    diagonal[1:] += first * half[1:] ** 2 + f / total**2 * quarter[1:]
    off = first * half[:-1] * half[1:]
    full = sparse.diags([diagonal, off, off], [0, 1, -1], format="csc")
    return grad[free], full[free][:, free]


class Duration(Objective):
    """The shortest motion: rest to rest (x = 0 at both ends), every unknown of the shape
    free; a step's shape is settled by the time-optimal solver on the programme's grid."""

    free_ends = False

    def __init__(self, layout: ShapeLayout, profile_on_grid) -> None:
        self.moving = np.arange(layout.size)
        self._profile = profile_on_grid

    def model(self, programme: Programme, iterate: Iterate) -> Model:
        free = np.arange(1, len(programme.grid) - 1)
        g_x, h_x = duration_model(iterate.x, programme.spans, free)
        empty = np.zeros((0, programme.layout.size + len(programme.grid)))
        return Model(g_x, h_x, np.zeros(programme.layout.size), empty, np.zeros(0))

    def predicted(
        self, programme: Programme, iterate: Iterate, delta: np.ndarray, x: np.ndarray
    ) -> float:
        return duration(x, programme.spans)

    def settle(
        self, programme: Programme, theta: np.ndarray, x: np.ndarray
    ) -> tuple[np.ndarray, float] | None:
        found = self._profile(theta)
        if found is None:
            return None
        return found, duration(found, programme.spans)
