"""TOPP-RA by toppra on rows built by :mod:`hydrotraj.optimal.rows`: the cross-check of
:mod:`hydrotraj.optimal.topp_ra` (``solver="toppra"``).

toppra's reachability algorithm computes, backwards from the end at rest, the controllable
set of ṡ² at each grid point and then goes forwards greedily with the largest admissible
path acceleration, each stage's LP by its seidel solver in a Python loop over the stages.
hydrotraj gives it the rows in toppra's canonical linear form (a u + b x + c = v, F v ≤ g
with F = I, g = 0) already in the interpolation discretisation, and the speed bounds as
toppra's x bounds. ``import toppra`` imports ``scipy.interpolate`` and
``matplotlib.pyplot``: this module imports it only when it solves.

Shapes: grid (G,); rows (G, m); x_max (G,); the profile x (G,).
"""

from __future__ import annotations

import numpy as np

from hydrotraj.motion.path import JointPath
from hydrotraj.optimal.rows import Rows
from hydrotraj.optimal.topp_ra import Solved


def solve_toppra(
    path: JointPath, grid: np.ndarray, rows: Rows, x_max: np.ndarray, limit_curve: bool = False
) -> Solved:
    """The time-optimal rest-to-rest profile on ``grid`` under ``rows`` and ``x_max``."""
    import toppra
    import toppra.algorithm

    algorithm = toppra.algorithm.TOPPRA(
        [_constraint(toppra, rows, x_max)], _geometric_path(toppra, path), grid, "seidel"
    )
    feasible = algorithm.compute_feasible_sets() if limit_curve else None
    # With return_data toppra hands back its controllable sets even when they fail.
    _, sd, _, controllable = algorithm.compute_parameterization(0.0, 0.0, return_data=True)
    if sd is None or not np.all(np.isfinite(sd)):
        return Solved(None, _why(algorithm, controllable), feasible)
    return Solved(np.asarray(sd, dtype=float) ** 2, "", feasible)


def _why(algorithm, controllable: np.ndarray | None) -> str:
    code = algorithm.problem_data.return_code
    if controllable is not None and np.isnan(controllable).any():
        stuck = int(np.flatnonzero(np.isnan(controllable).any(axis=1)).max())
        s = float(algorithm.gridpoints[stuck])
        return f"no speed along the path satisfies every limit near s = {s:.3f} ({code.value})"
    return f"toppra found no parameterization ({code.value})"


def _constraint(toppra, rows: Rows, x_max: np.ndarray):
    m = rows.a.shape[1]

    class _Rows(toppra.constraint.LinearConstraint):
        """The precomputed rows; toppra asks for them once per solve."""

        def __init__(self) -> None:
            super().__init__()
            self.identical = True
            self.discretization_type = toppra.constraint.DiscretizationType.Collocation

        def compute_constraint_params(self, path, gridpoints, *args, **kwargs):
            xbound = np.column_stack([np.zeros(len(gridpoints)), x_max])
            return rows.a, rows.b, rows.c, np.eye(m), np.zeros(m), None, xbound

    return _Rows()


def _geometric_path(toppra, path: JointPath):
    """toppra's view of the joint path (it asks only its interval and size here)."""

    class _Path(toppra.interpolator.AbstractGeometricPath):
        def __call__(self, s, order: int = 0) -> np.ndarray:
            values = path.evaluate(np.atleast_1d(np.asarray(s, dtype=float)))[order]
            return values if np.ndim(s) else values[0]

        @property
        def dof(self) -> int:
            return path.waypoints.shape[1]

        @property
        def path_interval(self) -> np.ndarray:
            return np.array([0.0, 1.0])

    return _Path()
