"""Actuator pressure: the loaded side of a cylinder, or a motor's pressure difference, against
its relief pressure (its own, else its pump's)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from hydrotraj.limits.base import Limit, ScaleBound, drive_split, force_scale_bound
from hydrotraj.physics.actuators import ActuatorDemand, ActuatorModel
from hydrotraj.physics.state import PlantState
from hydrotraj.plant.plant import Plant
from hydrotraj.units import display


@dataclass(frozen=True, eq=False)
class ActuatorPressure(Limit):
    """ratio = pressure / relief pressure (N,).

    Within relief is the drive force within the band the actuator delivers at relief, so under
    time scaling the bound is the closed form of :func:`force_scale_bound`.
    """

    kind: ClassVar[str] = "actuator_pressure"
    title: ClassVar[str] = "pressure"

    model: ActuatorModel
    demand: ActuatorDemand
    state: PlantState

    @classmethod
    def collect(cls, plant: Plant, state: PlantState) -> list[Limit]:
        limits: list[Limit] = []
        for model in state.models:
            demand = state.actuators[model.name]
            ratio = demand.pressure / model.p_relief_pa
            limits.append(cls(model.name, model.layout.joint, ratio, model, demand, state))
        return limits

    def scale_bound(self, floor: float) -> ScaleBound:
        static, dynamic = drive_split(self.state, self.model.layout.column)
        bound = force_scale_bound(
            self.component,
            self.state.t,
            static,
            dynamic,
            self.demand.drive_min,
            self.demand.drive_max,
        )
        drive = "torque" if self.model.layout.kind == "motor" else "force"
        return bound if bound.reason else ScaleBound(bound.k, f"{self.component} {drive}")

    def demand_text(self, sample: int) -> str:
        return display("pressure", float(self.demand.pressure[sample]))

    def capacity_text(self, sample: int) -> str:
        return display("pressure", self.model.p_relief_pa)
