"""Every kind of limit the verdict checks, one class per file (see :mod:`.base`).

:data:`LIMIT_KINDS` is the one list of them: the verdict, the time scaling and the reports
take their limits from :func:`collect_limits`.
"""

from __future__ import annotations

from hydrotraj.limits.actuator_pressure import ActuatorPressure
from hydrotraj.limits.base import Limit, ScaleBound
from hydrotraj.limits.joint_range import JointRange
from hydrotraj.limits.joint_speed import JointSpeed
from hydrotraj.limits.pump_flow import PumpFlow
from hydrotraj.limits.pump_power import PumpPower
from hydrotraj.limits.pump_pressure import PumpPressure
from hydrotraj.limits.stroke import Stroke
from hydrotraj.limits.table_range import TableRange
from hydrotraj.physics.state import PlantState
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
)
"""In the order their limits are listed when they are equally used."""

TITLES: dict[str, str] = {kind.kind: kind.title for kind in LIMIT_KINDS}
"""How people call each kind of limit, by its name in JSON (``pump_flow`` -> ``pump flow``)."""


def collect_limits(plant: Plant, state: PlantState) -> tuple[Limit, ...]:
    """Every limit of every kind for a plant state."""
    return tuple(limit for kind in LIMIT_KINDS for limit in kind.collect(plant, state))


__all__ = [
    "LIMIT_KINDS",
    "TITLES",
    "ActuatorPressure",
    "JointRange",
    "JointSpeed",
    "Limit",
    "PumpFlow",
    "PumpPower",
    "PumpPressure",
    "ScaleBound",
    "Stroke",
    "TableRange",
    "collect_limits",
]
