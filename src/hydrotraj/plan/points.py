"""Via points a plan may pass near (``within: 0.3 m``): their joint values free on a chart.

At such a point the load's position may move by an offset δ (3,) of at most the point's
``within``; its yaw, pitch and given joints stay as the task gives them. The joint values
there are the IK's solution for the moved position, q(δ), so every iterate meets the point's
other components exactly. A step moves δ, the joint values to first order along the chart
dq/dδ (the IK's Jacobian's pseudo-inverse, position columns), then solves the IK at the new
δ from there (the product's IK, seeded with that guess: the same branch, limits and rules).

Shapes: δ (3,) m; q (n_ind,); the chart (n_ind, 3).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from hydrotraj.motion.ik import PathPointError, load_poses, solve_point, wrap_angle
from hydrotraj.motion.task import Target
from hydrotraj.plant.chain import LoadedModel
from hydrotraj.plant.plant import Plant

STEP = 1e-7
"""Forward-difference step of the chart (rad or m)."""

DIRECTIONS = np.array(
    [v for v in ((i, j, k) for i in (-1, 0, 1) for j in (-1, 0, 1) for k in (-1, 0, 1)) if any(v)],
    dtype=float,
)
DIRECTIONS /= np.linalg.norm(DIRECTIONS, axis=1, keepdims=True)
"""(26, 3) unit normals of the polytope a step keeps δ in (each face at ``within`` from the
point: a ball's tangent faces); a step beyond the ball is brought back onto it radially."""


@dataclass(frozen=True, eq=False)
class LoosePoint:
    """One via point a plan may pass within ``within`` (m) of.

    Attributes:
        index: the path point's index; target: the task's point.
        values: (n_ind,) indices in θ of its joint values.
        held: column -> value of the joints the task's redundancy rules hold there.
    """

    plant: Plant
    loaded: LoadedModel
    index: int
    target: Target
    values: np.ndarray
    branch_sign: np.ndarray
    held: dict[int, float]

    @property
    def within(self) -> float:
        assert self.target.within is not None
        return self.target.within

    def _pose(self, q: np.ndarray) -> np.ndarray:
        """(m,) what the point fixes, at (K, n_ind) joint values: (K, m): the load's
        position, then its given angles and joints."""
        full = self.plant.coupling.full(np.atleast_2d(q))
        position, angles = load_poses(self.loaded, full)
        parts = [position]
        if self.target.yaw is not None:
            parts.append(angles[:, :1])
        if self.target.pitch is not None:
            parts.append(angles[:, 1:])
        names = self.plant.independent_names
        for joint, _ in self.target.joints or ():
            parts.append(np.atleast_2d(q)[:, [names.index(joint)]])
        return np.hstack(parts)

    def chart(self, q: np.ndarray) -> np.ndarray:
        """(n_ind, 3) dq/dδ at joint values q: the least-squares change of the joints that
        moves the load's position by δ and keeps the point's other components (the joints
        held by the task's rules do not move)."""
        n = len(q)
        moved = q[None, :] + STEP * np.eye(n)
        poses = self._pose(np.vstack([q, moved]))
        jacobian = (poses[1:] - poses[0]).T / STEP  # (m, n)
        if poses.shape[1] > 3:
            angles = jacobian[3:]
            jacobian[3:] = wrap_angle(angles * STEP) / STEP
        free = np.array([j not in self.held for j in range(n)])
        chart = np.zeros((n, 3))
        target = np.zeros((jacobian.shape[0], 3))
        target[:3] = np.eye(3)
        chart[free] = np.linalg.pinv(jacobian[:, free]) @ target
        return chart

    def solve(self, offset: np.ndarray, guess: np.ndarray) -> np.ndarray | None:
        """(n_ind,) the joints at the point moved by ``offset`` (3,), from ``guess``; None
        where the IK finds no solution within the limits on the task's branch."""
        position = tuple(float(c) for c in np.asarray(self.target.position) + offset)
        moved = replace(self.target, position=position, within=None)
        try:
            return solve_point(
                self.plant,
                self.loaded,
                self.index,
                moved,
                self.branch_sign,
                previous=guess,
                seeds=1,
                held=self.held,
            )
        except PathPointError:
            return None


INSIDE = 1e-9
"""Share of the distance an offset brought onto its ball stays inside it (round-off)."""


def onto_ball(offset: np.ndarray, radius: float) -> np.ndarray:
    """``offset`` (3,) brought radially into the ball of ``radius`` where it lies outside
    (just inside its surface)."""
    length = float(np.linalg.norm(offset))
    inner = radius * (1.0 - INSIDE)
    return offset if length <= inner else offset * (inner / length)
