"""Every kind of limit, one class per file (see :mod:`.base`).

:data:`LIMIT_KINDS` is the one list of them: the verdict (:func:`collect_limits`), the time
scaling, the time-optimal solver (:func:`path_constraints`, :func:`speed_limit`), sizing and
the reports (:func:`title_of`) take them from it, read when they are called.
"""

from __future__ import annotations

import numpy as np

from hydrotraj.limits.actuator_pressure import ActuatorPressure
from hydrotraj.limits.base import Limit, ScaleBound
from hydrotraj.limits.joint_acceleration import JointAcceleration
from hydrotraj.limits.joint_range import JointRange
from hydrotraj.limits.joint_speed import JointSpeed
from hydrotraj.limits.needs import Need, SizingError
from hydrotraj.limits.obstacle import ObstacleClearance
from hydrotraj.limits.obstacle_passage import ObstaclePassage
from hydrotraj.limits.path import NO_BOUND, AlongPath, PathConstraints, Rows
from hydrotraj.limits.pump_flow import PumpFlow
from hydrotraj.limits.pump_power import PumpPower
from hydrotraj.limits.pump_pressure import PumpPressure
from hydrotraj.limits.stroke import Stroke
from hydrotraj.limits.table_range import TableRange
from hydrotraj.physics.state import PlantState
from hydrotraj.plant.params import Params
from hydrotraj.plant.plant import Plant

LIMIT_KINDS: tuple[type[Limit], ...] = (
    ActuatorPressure,
    Stroke,
    TableRange,
    PumpFlow,
    PumpPressure,
    PumpPower,
    JointRange,
    JointSpeed,
    JointAcceleration,
    ObstacleClearance,
    ObstaclePassage,
)
"""In the order their limits are listed when they are equally used."""


def title_of(kind: str) -> str:
    """How people call a kind of limit, by its name in JSON (``pump_flow`` -> ``pump flow``)."""
    for limit_kind in LIMIT_KINDS:
        if limit_kind.kind == kind:
            return limit_kind.title
    return kind.replace("_", " ")


def limit_name(kind: str, component: str) -> str:
    """A limit's one name in every output: ``lift_cylinder pressure``, ``main_pump flow``,
    ``boom speed`` (its component, then its kind's title)."""
    return f"{component} {title_of(kind)}"


def collect_limits(
    plant: Plant, state: PlantState, pointwise_only: bool = False
) -> tuple[Limit, ...]:
    """Every limit of every kind for a plant state; with ``pointwise_only`` those of the
    :attr:`~hydrotraj.limits.base.Limit.pointwise` kinds (a state of unrelated positions)."""
    return tuple(
        limit
        for kind in LIMIT_KINDS
        if kind.pointwise or not pointwise_only
        for limit in kind.collect(plant, state)
    )


def speed_limit(along: AlongPath) -> np.ndarray:
    """(G,) the largest ṡ² (solver units) every kind allows at each point of a path
    (:data:`NO_BOUND` where none bounds it)."""
    x_max = np.full(along.points, NO_BOUND)
    for kind in LIMIT_KINDS:
        bound = kind.speed_limit(along)
        if bound is not None:
            x_max = np.minimum(x_max, bound)
    return x_max


def path_constraints(along: AlongPath) -> tuple[dict[str, tuple[np.ndarray, np.ndarray]], Rows]:
    """The kinds' constraints at the points of a path: per actuator the intersection of
    their drive bands (lo, hi) (G,), and their further rows, in kind order.

    Without ``along.linearised_at``, those of every kind that is not linearised; with it,
    those of the linearised kinds alone (the solver adds them to the others at each round).
    """
    bands: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    rows = Rows.empty(along.points)
    plant, params = along.plant, along.params
    for kind in LIMIT_KINDS:
        if kind.linearised(plant, params) != (along.linearised_at is not None):
            continue
        found = kind.path_constraints(along)
        for name, (lo, hi) in found.bands.items():
            if name in bands:
                lo, hi = np.maximum(bands[name][0], lo), np.minimum(bands[name][1], hi)
            bands[name] = (lo, hi)
        if found.rows is not None:
            rows += found.rows
    return bands, rows


def linearised(plant: Plant, params: Params) -> bool:
    """True where some kind's constraints along a path are linearised at a profile."""
    return any(kind.linearised(plant, params) for kind in LIMIT_KINDS)


__all__ = [
    "LIMIT_KINDS",
    "NO_BOUND",
    "ActuatorPressure",
    "AlongPath",
    "JointAcceleration",
    "JointRange",
    "JointSpeed",
    "Limit",
    "Need",
    "ObstacleClearance",
    "ObstaclePassage",
    "PathConstraints",
    "PumpFlow",
    "PumpPower",
    "PumpPressure",
    "Rows",
    "ScaleBound",
    "SizingError",
    "Stroke",
    "TableRange",
    "collect_limits",
    "limit_name",
    "linearised",
    "path_constraints",
    "speed_limit",
    "title_of",
]
