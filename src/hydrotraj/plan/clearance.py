"""The plan's collision re-check, independent of the verdict's distances.

The verdict judges obstacles by separating axes (:mod:`hydrotraj.plant.obstacles`), a
lower bound of the distance. Here, at every sample of a confirmed motion where that bound
comes within :data:`NEAR` of an obstacle's clearance, the distance is computed again another
way, as the least distance between the two convex sets:

- the load's box or a capsule's segment against a box obstacle: a bounded least-squares
  problem, min ‖c + R y − o‖ over the body's local coordinates y within its box (or the
  segment's parameter within [0, 1]) and o within the obstacle (scipy's ``lsq_linear``);
- against a vertical cylinder: alternating projections between the two sets, which
  converge to the closest pair of disjoint convex sets;
- a point: its distance to the obstacle directly; the ground: the lowest point.

At most :data:`SAMPLES` samples a pair: the nearest by the verdict's bound and an even
spread of the others near (the verdict's bound never exceeds the distance, so where it keeps
the clearance the motion does; the re-check catches an error in the bound itself).

Where the sets overlap the distance is 0 (no depth): the re-check says whether every body
keeps its clearance, not how deep it would go.

Shapes: (N, 3) positions, (N, 3, 3) rotations; distances (N,).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hydrotraj.limits.obstacle import LOAD_POINT, ObstacleClearance
from hydrotraj.physics.state import load_body_point
from hydrotraj.plant.kinematics import placements
from hydrotraj.plant.obstacles import Box, Cylinder, Ground, Obstacle
from hydrotraj.plant.plant import Plant
from hydrotraj.result import Result

NEAR = 0.1
"""m: samples whose verdict distance is within this of the clearance are re-checked."""
SAMPLES = 60
"""Samples re-checked per (obstacle, body) at most."""
PROJECTIONS = 400
"""Alternating projections per cylinder re-check."""


@dataclass(frozen=True)
class Clearance:
    """The re-check's finding: the least distance (m) of any body from any obstacle over the
    motion (None without obstacles) and the (obstacle, body, distance, clearance) of every
    pair that came nearer than its clearance (1e-6 m tolerance)."""

    least_m: float | None
    breached: tuple[tuple[str, str, float, float], ...]

    @property
    def clear(self) -> bool:
        return not self.breached


def recheck(plant: Plant, result: Result) -> Clearance:
    """The motion's clearance re-checked (see the module docstring)."""
    obstacles = {o.name: o for o in result.params.obstacles}
    limits = [limit for limit in result.limits if isinstance(limit, ObstacleClearance)]
    if not limits:
        return Clearance(None, ())
    bodies = _bodies(plant, result)
    least, breached = np.inf, []
    for limit in limits:
        obstacle = obstacles[limit.obstacle]
        distance = limit.distance.copy()
        near = np.flatnonzero(distance < obstacle.clearance + NEAR)
        if len(near) > SAMPLES:
            # The nearest by the verdict's bound and an even spread of the others near.
            nearest = near[np.argsort(distance[near])[: SAMPLES // 2]]
            spread = near[np.linspace(0, len(near) - 1, SAMPLES // 2).astype(int)]
            near = np.union1d(nearest, spread)
        if len(near):
            distance[near] = bodies[limit.body](obstacle, near)
        worst = float(np.min(distance))
        least = min(least, worst)
        if worst < obstacle.clearance - 1e-6:
            breached.append((limit.obstacle, limit.body, worst, obstacle.clearance))
    return Clearance(float(least), tuple(breached))


def _bodies(plant: Plant, result: Result) -> dict:
    """body name -> (obstacle, sample indices) -> distances, as the verdict names them."""
    chain = plant.fixed_chain
    frames = placements(chain, result.q)
    load = result.params.load
    point = load_body_point(plant, load)
    centre = frames.point(point.joint, point.local)
    found = {}
    if load is not None and load.box_m is not None:
        link = plant.chain.links[plant.load_link]
        rotation = frames.rotation[:, point.joint] @ np.asarray(link.placement.rotation)
        half = 0.5 * np.asarray(load.box_m)
        found[load.name] = lambda o, i: _box_body(o, centre[i], rotation[i], half)
    else:
        found[LOAD_POINT if load is None else load.name] = lambda o, i: _point(o, centre[i])
    names = plant.chain.joint_names
    for joint, radius in plant.collisions:
        k = names.index(joint)
        children = np.flatnonzero(chain.parent == k)
        start = frames.origin[:, k]
        end = frames.origin[:, children[0]] if len(children) else centre
        found[joint] = _capsule(start, end, radius)
    return found


def _capsule(start: np.ndarray, end: np.ndarray, radius: float):
    def distance(obstacle: Obstacle, index: np.ndarray) -> np.ndarray:
        return _segment(obstacle, start[index], end[index]) - radius

    return distance


def _point(obstacle: Obstacle, p: np.ndarray) -> np.ndarray:
    if isinstance(obstacle, Ground):
        return p[:, 2] - obstacle.z
    if isinstance(obstacle, Box):
        nearest = np.clip(p, obstacle.low, obstacle.high)
        return np.linalg.norm(p - nearest, axis=1)
    nearest = _into_cylinder(obstacle, p)
    return np.linalg.norm(p - nearest, axis=1)


def _box_body(obstacle: Obstacle, centre, rotation, half) -> np.ndarray:
    """The load's box (N samples) against the obstacle."""
    if isinstance(obstacle, Ground):
        return centre[:, 2] - np.abs(rotation[:, 2, :]) @ half - obstacle.z
    if isinstance(obstacle, Box):
        return np.array(
            [_bounded(c, r, -half, half, obstacle) for c, r in zip(centre, rotation, strict=True)]
        )
    return _projections(obstacle, centre, rotation, half)


def _segment(obstacle: Obstacle, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    if isinstance(obstacle, Ground):
        return np.minimum(a[:, 2], b[:, 2]) - obstacle.z
    if isinstance(obstacle, Box):
        return np.array(
            [
                _bounded(a_i, (b_i - a_i)[:, None], np.zeros(1), np.ones(1), obstacle)
                for a_i, b_i in zip(a, b, strict=True)
            ]
        )
    return np.array([_segment_cylinder(obstacle, a_i, b_i) for a_i, b_i in zip(a, b, strict=True)])


def _bounded(origin, columns, low, high, box: Box) -> float:
    """min ‖origin + columns y − o‖ over y in [low, high] and o in the box: bounded least
    squares in (y, o)."""
    from scipy.optimize import lsq_linear

    matrix = np.hstack([columns, -np.eye(3)])
    lower = np.r_[low, box.low]
    upper = np.r_[high, box.high]
    found = lsq_linear(matrix, -origin, bounds=(lower, upper), tol=1e-12)
    return float(np.linalg.norm(matrix @ found.x + origin))


def _projections(cylinder: Cylinder, centre, rotation, half) -> np.ndarray:
    """Alternating projections between (N,) oriented boxes (centres (N, 3), rotations
    (N, 3, 3), half edges (3,)) and the cylinder: the distance of the last pair."""
    p = centre.copy()
    for _ in range(PROJECTIONS):
        o = _into_cylinder(cylinder, p)
        local = np.einsum("nji,nj->ni", rotation, o - centre)
        p = centre + np.einsum("nij,nj->ni", rotation, np.clip(local, -half, half))
    return np.linalg.norm(p - _into_cylinder(cylinder, p), axis=1)


def _into_cylinder(cylinder: Cylinder, p: np.ndarray) -> np.ndarray:
    """The nearest points of the cylinder to (N, 3) points."""
    axis = np.array(cylinder.centre)
    radial = p[:, :2] - axis
    length = np.linalg.norm(radial, axis=1, keepdims=True)
    scale = np.minimum(1.0, cylinder.radius / np.maximum(length, 1e-300))
    xy = axis + radial * scale
    z = np.clip(p[:, 2], cylinder.bottom, cylinder.top)
    return np.column_stack([xy, z])


def _segment_cylinder(cylinder: Cylinder, a: np.ndarray, b: np.ndarray) -> float:
    """Alternating projections between a segment and the cylinder."""
    span = b - a
    length2 = float(span @ span)
    p = 0.5 * (a + b)
    for _ in range(PROJECTIONS):
        o = _into_cylinder(cylinder, p[None, :])[0]
        t = 0.0 if length2 == 0.0 else float(np.clip((o - a) @ span / length2, 0.0, 1.0))
        p = a + t * span
    o = _into_cylinder(cylinder, p[None, :])[0]
    return float(np.linalg.norm(p - o))
