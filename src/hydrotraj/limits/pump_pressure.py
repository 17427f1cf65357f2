"""Pump pressure: what the most loaded fed actuator needs, plus the load-sensing margin,
against the pump's relief pressure."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

from hydrotraj.limits.base import Limit, ScaleBound, drive_split, force_scale_bound
from hydrotraj.physics.pumps import PumpDemand
from hydrotraj.physics.state import PlantState
from hydrotraj.plant.params import PumpParams
from hydrotraj.plant.plant import Plant
from hydrotraj.units import display


@dataclass(frozen=True, eq=False)
class PumpPressure(Limit):
    """ratio = pump pressure / relief pressure (N,).

    The pump pressure is within relief exactly when every fed actuator's pressure is within
    relief − margin, that is, its drive force within the band it delivers at that pressure: a
    closed-form bound per actuator (:func:`force_scale_bound`), the largest of which holds.
    """

    kind: ClassVar[str] = "pump_pressure"
    title: ClassVar[str] = "pump pressure"

    pump: PumpParams
    demand: PumpDemand
    state: PlantState

    @classmethod
    def collect(cls, plant: Plant, state: PlantState) -> list[Limit]:
        limits: list[Limit] = []
        for layout in plant.pumps:
            pump, demand = state.params.pump(layout.name), state.pumps[layout.name]
            ratio = demand.pressure / pump.p_relief_pa
            limits.append(cls(layout.name, None, ratio, pump, demand, state))
        return limits

    def scale_bound(self, floor: float) -> ScaleBound:
        available = self.pump.p_relief_pa - self.pump.margin_pa
        k = 0.0
        if available <= 0:
            return ScaleBound(
                math.inf, f"{self.component}'s load-sensing margin leaves no pressure"
            )
        for model in self.state.models:
            if model.name not in self.demand.feeds:
                continue
            static, dynamic = drive_split(self.state, model.layout.column)
            lever = self.state.actuators[model.name].lever
            low, high = model.drive_band(static if lever is None else lever, available)
            name = f"{model.name} (fed by {self.component})"
            bound = force_scale_bound(name, self.state.t, static, dynamic, low, high)
            if bound.reason:
                return bound
            k = max(k, bound.k)
        return ScaleBound(k, f"{self.component} pressure")

    def demand_text(self, sample: int) -> str:
        return display("pressure", float(self.demand.pressure[sample]))

    def capacity_text(self, sample: int) -> str:
        return display("pressure", self.pump.p_relief_pa)
