"""Obstacle passage: a point body that passes through an obstacle between two samples.

The verdict judges every limit at the samples; a body of no size (the load's centre of mass
where the load has no box, or the load link's point without a load) can cross an obstacle
thinner than its step between two samples, both samples outside. Here the chord between
consecutive samples is tested against each obstacle exactly (the slabs of a box; a vertical
cylinder's circle and heights; the ground needs none: a chord is below it only where a
sample is), and where a chord passes through with both its ends outside, both its samples
get the ratio 1 + depth/:data:`~hydrotraj.limits.obstacle.REACH` (the depth: how far inside
the chord goes, from 33 points along it; at least 1 µm). A box of a load and a link's
capsule (their size is more than a step) cannot pass unseen and are not tested here.

Not pointwise: the ratio of a sample depends on its neighbours, so it is judged on a motion's
samples (the verdict) and not at a set of unrelated positions (the planner's sub-grid, a load
chart's grid).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from hydrotraj.limits.base import GeometricLimit, Limit, ScaleBound
from hydrotraj.limits.obstacle import LOAD_POINT, REACH
from hydrotraj.physics.state import PlantState, load_body_point
from hydrotraj.plant.kinematics import placements
from hydrotraj.plant.obstacles import Box, Cylinder, Obstacle
from hydrotraj.plant.plant import Plant

ALONG = 33
"""Points along a crossing chord at which its depth is taken."""
LEAST_DEPTH = 1e-6
"""m: the depth given a crossing whose points along the chord all miss the obstacle."""


@dataclass(frozen=True, eq=False)
class ObstaclePassage(GeometricLimit):
    """ratio (N,): 0, or 1 + depth/REACH at both samples of a chord through the obstacle."""

    kind: ClassVar[str] = "obstacle_passage"
    title: ClassVar[str] = "obstacle passage"
    unresolved: ClassVar[str] = "the path passes through an obstacle at any speed: plan another"
    pointwise: ClassVar[bool] = False

    obstacle: str
    body: str
    depth: np.ndarray

    @classmethod
    def collect(cls, plant: Plant, state: PlantState) -> list[Limit]:
        obstacles = state.params.obstacles
        load = state.params.load
        if not obstacles or (load is not None and load.box_m is not None):
            return []
        frames = placements(plant.fixed_chain, state.q)
        point = load_body_point(plant, load)
        path = frames.point(point.joint, point.local)
        body = LOAD_POINT if load is None else load.name
        limits: list[Limit] = []
        for obstacle in obstacles:
            depth = crossing_depth(obstacle, path)
            ratio = np.where(depth > 0.0, 1.0 + depth / REACH, 0.0)
            limits.append(cls(f"{obstacle.name}/{body}", None, ratio, obstacle.name, body, depth))
        return limits

    def scale_bound(self, floor: float) -> ScaleBound:
        found = super().scale_bound(floor)
        if math.isinf(found.k):
            why = f"{self.body} passes through {self.obstacle} at any speed ({self.component})"
            return ScaleBound(math.inf, why)
        return found

    def demand_text(self, sample: int) -> str:
        depth = float(self.depth[sample])
        if depth <= 0.0:
            return "outside"
        return f"crossed, {depth * 1e3:.1f} mm deep"

    def capacity_text(self, sample: int) -> str:
        return "outside"

    @property
    def stop_quantity(self) -> str:
        return "prismatic"

    def stop_distance(self, sample: int) -> tuple[float, str]:
        """How deep (m, negative) the chord at the sample passes into the obstacle; 0 where
        none does."""
        return -float(self.depth[sample]), self.obstacle

    def stop_text(self, sample: int) -> str:
        depth = float(self.depth[sample])
        if depth <= 0.0:
            return f"no chord through {self.obstacle}"
        return f"{depth * 1e3:.1f} mm into {self.obstacle} between samples"


def crossing_depth(obstacle: Obstacle, path: np.ndarray) -> np.ndarray:
    """(N,) at both samples of every chord of ``path`` (N, 3) that passes through the
    obstacle with both its ends outside, how deep it goes (m, ≥ :data:`LEAST_DEPTH`); 0
    elsewhere."""
    depth = np.zeros(len(path))
    if len(path) < 2 or not isinstance(obstacle, Box | Cylinder):
        return depth
    a, b = path[:-1], path[1:]
    outside = (obstacle.distance(a) > 0.0) & (obstacle.distance(b) > 0.0)
    through = outside & _chord_meets(obstacle, a, b)
    for i in np.flatnonzero(through):
        along = a[i] + np.linspace(0.0, 1.0, ALONG)[:, None] * (b[i] - a[i])
        deepest = max(-float(np.min(obstacle.distance(along))), LEAST_DEPTH)
        depth[i] = max(depth[i], deepest)
        depth[i + 1] = max(depth[i + 1], deepest)
    return depth


def _chord_meets(obstacle: Box | Cylinder, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(K,) whether each chord a → b ((K, 3) each) has a point in the obstacle."""
    if isinstance(obstacle, Box):
        return _chord_meets_box(np.asarray(obstacle.low), np.asarray(obstacle.high), a, b)
    return _chord_meets_cylinder(obstacle, a, b)


def _chord_meets_box(low: np.ndarray, high: np.ndarray, a: np.ndarray, b: np.ndarray):
    """Slabs: the chord's parameters inside each axis' slab, intersected over the axes."""
    step = b - a
    with np.errstate(divide="ignore", invalid="ignore"):
        t_low = (low - a) / step
        t_high = (high - a) / step
    still = step == 0.0
    inside_still = (a >= low) & (a <= high)
    enter = np.where(still, np.where(inside_still, -np.inf, np.inf), np.minimum(t_low, t_high))
    leave = np.where(still, np.where(inside_still, np.inf, -np.inf), np.maximum(t_low, t_high))
    first = np.maximum(np.max(enter, axis=1), 0.0)
    last = np.minimum(np.min(leave, axis=1), 1.0)
    return first <= last


def _chord_meets_cylinder(cylinder: Cylinder, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The chord's parameters within the circle (a quadratic in t) and within the heights
    (linear in t), intersected with [0, 1]."""
    centre = np.asarray(cylinder.centre)
    p, d = a[:, :2] - centre, (b - a)[:, :2]
    qa = np.einsum("ij,ij->i", d, d)
    qb = 2.0 * np.einsum("ij,ij->i", p, d)
    qc = np.einsum("ij,ij->i", p, p) - cylinder.radius**2
    disc = qb**2 - 4.0 * qa * qc
    root = np.sqrt(np.maximum(disc, 0.0))
    with np.errstate(divide="ignore", invalid="ignore"):
        t1 = np.where(qa > 0.0, (-qb - root) / (2.0 * qa), np.where(qc <= 0.0, -np.inf, np.inf))
        t2 = np.where(qa > 0.0, (-qb + root) / (2.0 * qa), np.where(qc <= 0.0, np.inf, -np.inf))
    circle = (qa == 0.0) | (disc >= 0.0)
    z0, dz = a[:, 2], b[:, 2] - a[:, 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        z_low = (cylinder.bottom - z0) / dz
        z_high = (cylinder.top - z0) / dz
    level = dz == 0.0
    within = (z0 >= cylinder.bottom) & (z0 <= cylinder.top)
    h1 = np.where(level, np.where(within, -np.inf, np.inf), np.minimum(z_low, z_high))
    h2 = np.where(level, np.where(within, np.inf, -np.inf), np.maximum(z_low, z_high))
    first = np.maximum(np.maximum(t1, h1), 0.0)
    last = np.minimum(np.minimum(t2, h2), 1.0)
    return circle & (first <= last)
