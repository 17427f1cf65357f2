"""Obstacles: the load and every link with a collision radius keep clear of each obstacle.

One limit per (obstacle, body): the body is the load (its box where the task gives one,
oriented with the load's link, else its centre of mass) or a link's capsule (from its joint's
origin to the next joint's, the last joint's to the load point, swept by its radius). Its
signed distance d from the obstacle comes from :mod:`hydrotraj.plant.obstacles` at every
sample (for a capsule more than :data:`REACH` beyond its clearance, a lower bound of it);
the ratio is 1 − (d − clearance)/:data:`REACH`, at least 0: 100 % where the body comes to
its clearance, above where it comes nearer or into the obstacle, falling to 0 a metre away.
Geometric: no duration changes it; a violation's demand is the distance (or how deep
inside), its end stop how far from the clearance it is.

Without a load the tracked point is the load link's point the path points are for.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from hydrotraj.limits.base import GeometricLimit, Limit, ScaleBound, stop_amount
from hydrotraj.physics.state import PlantState, load_body_point
from hydrotraj.plant.kinematics import placements
from hydrotraj.plant.obstacles import Obstacle, segment_distance
from hydrotraj.plant.plant import Plant

REACH = 1.0
"""m: how far from its clearance a body's ratio falls to 0."""


@dataclass(frozen=True, eq=False)
class ObstacleClearance(GeometricLimit):
    """ratio = max(0, 1 − (d − clearance)/REACH) (N,) of one body against one obstacle."""

    kind: ClassVar[str] = "obstacle"
    title: ClassVar[str] = "obstacle"
    unresolved: ClassVar[str] = "the path meets an obstacle at any speed: plan another"

    obstacle: str
    body: str
    distance: np.ndarray
    clearance: float

    @classmethod
    def collect(cls, plant: Plant, state: PlantState) -> list[Limit]:
        obstacles = state.params.obstacles
        if not obstacles:
            return []
        bodies = _bodies(plant, state)
        limits: list[Limit] = []
        for obstacle in obstacles:
            for body, distance_of in bodies:
                distance = distance_of(obstacle)
                ratio = np.maximum(0.0, 1.0 - (distance - obstacle.clearance) / REACH)
                component = f"{obstacle.name}/{body}"
                limits.append(
                    cls(component, None, ratio, obstacle.name, body, distance, obstacle.clearance)
                )
        return limits

    def scale_bound(self, floor: float) -> ScaleBound:
        found = super().scale_bound(floor)
        if math.isinf(found.k):
            why = f"{self.body} comes too near {self.obstacle} at any speed ({self.component})"
            return ScaleBound(math.inf, why)
        return found

    def demand_text(self, sample: int) -> str:
        d = float(self.distance[sample])
        return f"{d * 1e3:.0f} mm away" if d >= 0 else f"{-d * 1e3:.0f} mm inside"

    def capacity_text(self, sample: int) -> str:
        return f"≥ {self.clearance * 1e3:.0f} mm away"

    @property
    def stop_quantity(self) -> str:
        return "prismatic"

    def stop_distance(self, sample: int) -> tuple[float, str]:
        """How far (m) the body is from its clearance to the obstacle, negative nearer."""
        return float(self.distance[sample]) - self.clearance, self.obstacle

    def stop_text(self, sample: int) -> str:
        margin, _ = self.stop_distance(sample)
        where = "clear of" if margin >= 0 else "too near"
        return f"{stop_amount('prismatic', margin)} {where} {self.obstacle}"


LOAD_POINT = "load point"
"""The body tracked where the task has no load: the load link's point."""


def _bodies(plant: Plant, state: PlantState):
    """[(body name, obstacle -> (N,) signed distance)]: the load (or without one the load
    link's point), then each capsule."""
    chain = plant.fixed_chain
    frames = placements(chain, state.q)
    load = state.params.load
    point = load_body_point(plant, load)
    load_position = frames.point(point.joint, point.local)
    found = []
    if load is not None and load.box_m is not None:
        link = plant.chain.links[plant.load_link]
        rotation = frames.rotation[:, point.joint] @ np.asarray(link.placement.rotation)
        half = 0.5 * np.asarray(load.box_m)
        found.append((load.name, lambda o: o.box_distance(load_position, rotation, half)))
    else:
        name = LOAD_POINT if load is None else load.name
        found.append((name, lambda o: o.distance(load_position)))
    names = plant.chain.joint_names
    for joint, radius in plant.collisions:
        k = names.index(joint)
        children = np.flatnonzero(chain.parent == k)
        start = frames.origin[:, k]
        end = frames.origin[:, children[0]] if len(children) else load_position
        found.append((joint, _capsule(start, end, radius)))
    return found


def _capsule(start: np.ndarray, end: np.ndarray, radius: float):
    def distance(obstacle: Obstacle) -> np.ndarray:
        # Beyond REACH of its clearance a body's ratio is 0: a bound suffices there.
        beyond = obstacle.clearance + REACH + radius
        return segment_distance(obstacle, start, end, beyond) - radius

    return distance
