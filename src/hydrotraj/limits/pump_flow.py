"""Pump flow: the flow the pump's circuit demands against the pump's maximum flow."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from hydrotraj.limits.base import Limit, ScaleBound
from hydrotraj.limits.needs import Need, need
from hydrotraj.limits.path import NO_BOUND, AlongPath
from hydrotraj.physics.circuits import Circuit, PumpDemand
from hydrotraj.physics.state import PlantState
from hydrotraj.plant.params import Params
from hydrotraj.plant.plant import Plant
from hydrotraj.units import display


@dataclass(frozen=True, eq=False)
class PumpFlow(Limit):
    """ratio = flow / max flow (N,). Flows scale as 1/k: k ≥ max(Q) / Q_max, in closed form;
    along a path a flow is F(s)·ṡ, so ṡ² ≤ (Q_max / F)². The pump's maximum flow (or its
    displacement, in proportion) equal to the largest demand removes a violation; so would
    smaller actuators (:meth:`eased_by_smaller`), which the combined proposal sizes both ways
    where their pressures leave room."""

    kind: ClassVar[str] = "pump_flow"
    title: ClassVar[str] = "flow"
    supplies: ClassVar[bool] = True

    circuit: Circuit
    demand: PumpDemand

    @classmethod
    def collect(cls, plant: Plant, state: PlantState) -> list[Limit]:
        limits: list[Limit] = []
        for circuit in state.circuits:
            demand = state.pumps[circuit.name]
            ratio = demand.flow / circuit.max_flow_m3s
            limits.append(cls(circuit.name, None, ratio, circuit, demand))
        return limits

    def scale_bound(self, floor: float) -> ScaleBound:
        k = float(np.max(self.demand.flow)) / self.circuit.max_flow_m3s
        return ScaleBound(k, f"{self.component} {self.title}")

    @classmethod
    def speed_limit(cls, along: AlongPath) -> np.ndarray | None:
        x_max = np.full(along.points, NO_BOUND)
        for circuit in along.motion.circuits:
            flow = along.motion.pump_flow[circuit.name] / along.unit_s
            capacity = circuit.max_flow_m3s
            with np.errstate(divide="ignore"):
                x_max = np.minimum(x_max, np.where(flow > 0, (capacity / flow) ** 2, NO_BOUND))
        return x_max

    def needs(self, params: Params, margin: float = 0.0) -> list[Need]:
        pump, name = self.circuit.params, self.component
        flow = float(np.max(self.demand.flow)) / (1.0 - margin)
        if pump.max_flow_m3s is not None:
            path = f"pumps.{name}.max_flow"
            return [need(params, name, self.kind, path, pump.max_flow_m3s, flow)]
        assert pump.displacement_m3 is not None
        needed = pump.displacement_m3 * flow / pump.capacity_flow_m3s
        path = f"pumps.{name}.displacement"
        return [need(params, name, self.kind, path, pump.displacement_m3, needed)]

    def held(
        self,
        plant: Plant,
        params: Params,
        margin: float = 0.0,
        both_ways: frozenset[str] = frozenset(),
    ) -> list[Need]:
        return self.needs(params, margin) if self.over(margin) else []

    def eased_by_smaller(self) -> tuple[str, ...]:
        """Every actuator the pump feeds: a flow is its area (or displacement) times its
        speed, and the pump's is their sum."""
        return tuple(self.circuit.feeds)

    def demand_text(self, sample: int) -> str:
        return display("flow", float(self.demand.flow[sample]))

    def capacity_text(self, sample: int) -> str:
        return display("flow", self.circuit.max_flow_m3s)
