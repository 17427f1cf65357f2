"""Pump flow: the sum of the fed actuators' flows against the pump's maximum flow."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from hydrotraj.limits.base import Limit, ScaleBound
from hydrotraj.physics.pumps import PumpDemand
from hydrotraj.physics.state import PlantState
from hydrotraj.plant.params import PumpParams
from hydrotraj.plant.plant import Plant
from hydrotraj.units import display


@dataclass(frozen=True, eq=False)
class PumpFlow(Limit):
    """ratio = flow / max flow (N,). Flows scale as 1/k: k ≥ max(Q) / Q_max, in closed form."""

    kind: ClassVar[str] = "pump_flow"
    title: ClassVar[str] = "pump flow"

    pump: PumpParams
    demand: PumpDemand

    @classmethod
    def collect(cls, plant: Plant, state: PlantState) -> list[Limit]:
        limits: list[Limit] = []
        for layout in plant.pumps:
            pump, demand = state.params.pump(layout.name), state.pumps[layout.name]
            ratio = demand.flow / pump.capacity_flow_m3s
            limits.append(cls(layout.name, None, ratio, pump, demand))
        return limits

    def scale_bound(self, floor: float) -> ScaleBound:
        k = float(np.max(self.demand.flow)) / self.pump.capacity_flow_m3s
        return ScaleBound(k, f"{self.component} flow")

    def demand_text(self, sample: int) -> str:
        return display("flow", float(self.demand.flow[sample]))

    def capacity_text(self, sample: int) -> str:
        return display("flow", self.pump.capacity_flow_m3s)
