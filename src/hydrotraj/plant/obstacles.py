"""Obstacles in the base frame and how far a body is from one, batched over samples.

Three shapes: an axis-aligned :class:`Box` (a truck's cab and bed, a stack), a vertical
:class:`Cylinder` (a post, a tree) and the :class:`Ground` (everything below a height). Each
has a ``clearance``: the distance a body must keep from it.

Distances are signed (m, negative inside):

- a point (the load's centre of mass where the task gives no load box): exact;
- a capsule (a link with a collision radius: the segment between its joint and the next,
  swept by a ball): the least of the point distance along the segment, which is convex in
  the segment's parameter, found by golden-section search to 1e-9 of the segment, less the
  radius; against the ground, exact;
- the load's box (oriented with the load's link): by separating axes (for a box, the faces'
  normals of both and their edges' cross products; for a cylinder, the vertical, the box's
  three horizontal edge normals and the line between the centres): the largest gap between
  the two projections. It is never more than the true distance (so a body kept at a
  clearance by it is kept at least that far) and, where they overlap, the penetration depth
  along the best axis; against the ground, exact (the lowest corner).

Shapes: points (N, 3); segments a, b (N, 3); box centres (N, 3), rotations (N, 3, 3), half
sizes (3,); distances (N,).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

GOLDEN = (math.sqrt(5.0) - 1.0) / 2.0
SEARCH_STEPS = 30
"""Golden-section steps along a capsule's segment: the bracket shrinks to 0.618^30 ≈ 5e-7."""


@dataclass(frozen=True)
class Box:
    """An axis-aligned box from ``low`` to ``high`` (3,) (m)."""

    name: str
    low: tuple[float, float, float]
    high: tuple[float, float, float]
    clearance: float = 0.0

    def distance(self, p: np.ndarray) -> np.ndarray:
        """(N,) signed distance of (N, 3) points (m, negative inside)."""
        low, high = np.asarray(self.low), np.asarray(self.high)
        centre, half = 0.5 * (low + high), 0.5 * (high - low)
        d = np.abs(p - centre) - half
        outside = np.linalg.norm(np.maximum(d, 0.0), axis=-1)
        return outside + np.minimum(np.max(d, axis=-1), 0.0)

    def box_distance(
        self, centre: np.ndarray, rotation: np.ndarray, half: np.ndarray
    ) -> np.ndarray:
        """(N,) separation of an oriented box (see the module docstring): 15 axes."""
        low, high = np.asarray(self.low), np.asarray(self.high)
        mine, my_half = 0.5 * (low + high), 0.5 * (high - low)
        n = len(centre)
        world = np.broadcast_to(np.eye(3), (n, 3, 3))
        theirs = np.swapaxes(rotation, 1, 2)  # rows: the box's axes in the base frame
        axes = [world[:, i] for i in range(3)] + [theirs[:, i] for i in range(3)]
        axes += [np.cross(world[:, i], theirs[:, j]) for i in range(3) for j in range(3)]
        best = np.full(n, -np.inf)
        for axis in axes:
            length = np.linalg.norm(axis, axis=1)
            valid = length > 1e-9
            unit = axis / np.where(valid, length, 1.0)[:, None]
            gap = np.abs(np.einsum("nk,nk->n", centre - mine, unit))
            reach = np.abs(unit) @ my_half + np.abs(np.einsum("nik,nk->ni", theirs, unit)) @ half
            best = np.where(valid, np.maximum(best, gap - reach), best)
        return best

    def side_outline(self) -> np.ndarray:
        """(4, 2) the box in the side view (reach from the z axis, height)."""
        corners = np.array(
            [(x, y) for x in (self.low[0], self.high[0]) for y in (self.low[1], self.high[1])]
        )
        reach = np.hypot(corners[:, 0], corners[:, 1])
        inside = all(lo <= 0.0 <= hi for lo, hi in zip(self.low[:2], self.high[:2], strict=True))
        near = 0.0 if inside else float(_nearest_reach(self.low, self.high))
        far = float(reach.max())
        lo, hi = self.low[2], self.high[2]
        return np.array([(near, lo), (far, lo), (far, hi), (near, hi)])

    def top_outline(self) -> np.ndarray:
        """(4, 2) the box seen from above."""
        (x0, y0, _), (x1, y1, _) = self.low, self.high
        return np.array([(x0, y0), (x1, y0), (x1, y1), (x0, y1)])


def _nearest_reach(low, high) -> float:
    """The least horizontal distance from the z axis to a box's footprint."""
    x = min(max(0.0, low[0]), high[0])
    y = min(max(0.0, low[1]), high[1])
    return math.hypot(x, y)


@dataclass(frozen=True)
class Cylinder:
    """A vertical cylinder: axis at ``centre`` (2,) (m), ``radius`` (m), from ``bottom`` to
    ``top`` (m)."""

    name: str
    centre: tuple[float, float]
    radius: float
    bottom: float
    top: float
    clearance: float = 0.0

    def distance(self, p: np.ndarray) -> np.ndarray:
        """(N,) signed distance of (N, 3) points (m, negative inside)."""
        radial = np.hypot(p[..., 0] - self.centre[0], p[..., 1] - self.centre[1]) - self.radius
        middle, half = 0.5 * (self.bottom + self.top), 0.5 * (self.top - self.bottom)
        axial = np.abs(p[..., 2] - middle) - half
        outside = np.hypot(np.maximum(radial, 0.0), np.maximum(axial, 0.0))
        return outside + np.minimum(np.maximum(radial, axial), 0.0)

    def box_distance(
        self, centre: np.ndarray, rotation: np.ndarray, half: np.ndarray
    ) -> np.ndarray:
        """(N,) separation of an oriented box (see the module docstring): the vertical, the
        line between the axis and the box's centre, the normals of the box's edges about
        the vertical."""
        theirs = np.swapaxes(rotation, 1, 2)  # rows: the box's axes in the base frame
        middle, height = 0.5 * (self.bottom + self.top), 0.5 * (self.top - self.bottom)
        offset = centre - np.array([self.centre[0], self.centre[1], middle])
        n = len(centre)
        up = np.broadcast_to(np.array([0.0, 0.0, 1.0]), (n, 3))
        axes = [(up, height), (offset * np.array([1.0, 1.0, 0.0]), self.radius)]
        axes += [(np.cross(up, theirs[:, i]), self.radius) for i in range(3)]
        best = np.full(n, -np.inf)
        for axis, mine in axes:
            length = np.linalg.norm(axis, axis=1)
            valid = length > 1e-9
            unit = axis / np.where(valid, length, 1.0)[:, None]
            gap = np.abs(np.einsum("nk,nk->n", offset, unit))
            reach = mine + np.abs(np.einsum("nik,nk->ni", theirs, unit)) @ half
            best = np.where(valid, np.maximum(best, gap - reach), best)
        return best

    def side_outline(self) -> np.ndarray:
        """(4, 2) the cylinder in the side view (reach from the z axis, height)."""
        distance = math.hypot(*self.centre)
        near, far = max(0.0, distance - self.radius), distance + self.radius
        return np.array(
            [(near, self.bottom), (far, self.bottom), (far, self.top), (near, self.top)]
        )

    def top_outline(self) -> np.ndarray:
        """(48, 2) the cylinder seen from above."""
        angle = np.linspace(0.0, 2.0 * math.pi, 48, endpoint=False)
        return np.column_stack(
            [
                self.centre[0] + self.radius * np.cos(angle),
                self.centre[1] + self.radius * np.sin(angle),
            ]
        )


@dataclass(frozen=True)
class Ground:
    """Everything below the height ``z`` (m)."""

    name: str
    z: float
    clearance: float = 0.0

    def distance(self, p: np.ndarray) -> np.ndarray:
        return p[..., 2] - self.z

    def box_distance(
        self, centre: np.ndarray, rotation: np.ndarray, half: np.ndarray
    ) -> np.ndarray:
        """(N,) the lowest corner's height above the ground."""
        return centre[:, 2] - np.abs(rotation[:, 2, :]) @ half - self.z

    def side_outline(self) -> None:
        return None

    def top_outline(self) -> None:
        return None


Obstacle = Box | Cylinder | Ground


def segment_distance(
    obstacle: Obstacle, a: np.ndarray, b: np.ndarray, beyond: float = math.inf
) -> np.ndarray:
    """(N,) the least signed distance of the (N, 3) segments a–b from the obstacle: convex
    along each segment, so a golden-section search finds it (bracket 1e-6 of the segment);
    the segment's ends are tried too. Where even the lower bound d(midpoint) − half the
    segment's length is at least ``beyond``, that bound is returned (the caller needs no
    more)."""
    if isinstance(obstacle, Ground):
        return np.minimum(a[:, 2], b[:, 2]) - obstacle.z
    span = b - a
    bound = obstacle.distance(0.5 * (a + b)) - 0.5 * np.linalg.norm(span, axis=1)
    found = bound.copy()
    near = np.flatnonzero(bound < beyond)
    if not len(near):
        return found
    a, span = a[near], span[near]
    lo, hi = np.zeros(len(near)), np.ones(len(near))
    for _ in range(SEARCH_STEPS):
        left, right = hi - GOLDEN * (hi - lo), lo + GOLDEN * (hi - lo)
        f_left = obstacle.distance(a + left[:, None] * span)
        f_right = obstacle.distance(a + right[:, None] * span)
        lower = f_left <= f_right  # the minimum lies in [lo, right]
        hi = np.where(lower, right, hi)
        lo = np.where(lower, lo, left)
    middle = obstacle.distance(a + (0.5 * (lo + hi))[:, None] * span)
    ends = np.minimum(obstacle.distance(a), obstacle.distance(a + span))
    found[near] = np.minimum(ends, middle)
    return found
