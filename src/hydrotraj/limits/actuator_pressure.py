"""Actuator pressure: the loaded side of a cylinder, or a motor's pressure difference, against
its relief pressure (its own, else its pump's)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from hydrotraj.limits.base import Limit, ScaleBound, band_load, drive_split, force_scale_bound
from hydrotraj.limits.needs import Need, OwnPressure, need, smallest_bore, within_pressure
from hydrotraj.limits.path import AlongPath, PathConstraints
from hydrotraj.physics.actuators import ActuatorDemand, ActuatorModel, CylinderModel, MotorModel
from hydrotraj.physics.state import PlantState
from hydrotraj.plant.params import Params
from hydrotraj.plant.plant import Plant
from hydrotraj.units import display


@dataclass(frozen=True, eq=False)
class ActuatorPressure(Limit):
    """ratio = pressure / relief pressure (N,).

    Within relief is the drive force within the band the actuator delivers at relief, so under
    time scaling the bound is the closed form of :func:`force_scale_bound`, and along a path
    the band itself. What removes a violation: its relief pressure (the largest pressure), a
    motor's displacement (Δp ∝ 1/D) or a cylinder's bore (the pressure formula solved for it).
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
        return bound if bound.reason else ScaleBound(bound.k, f"{self.component} {self.title}")

    @classmethod
    def path_constraints(cls, along: AlongPath) -> PathConstraints:
        unit = along.dynamics.unit
        bands = {
            m.name: (unit[m.name].drive_min, unit[m.name].drive_max) for m in along.motion.models
        }
        return PathConstraints(bands)

    def needs(self, params: Params, margin: float = 0.0) -> list[Need]:
        model, name = self.model, self.component
        pressure = float(np.max(self.demand.pressure))
        cap = model.p_relief_pa * (1.0 - margin)
        path = f"actuators.{name}"
        relief = pressure / (1.0 - margin)
        found = [
            need(params, name, self.kind, f"{path}.relief_pressure", model.p_relief_pa, relief)
        ]
        if isinstance(model, MotorModel):
            displacement = model.size.displacement_m3 * pressure / cap
            now = model.size.displacement_m3
            found.append(need(params, name, self.kind, f"{path}.displacement", now, displacement))
        elif isinstance(model, CylinderModel) and self.demand.force is not None:
            bore = smallest_bore(model, OwnPressure(self.demand), cap)
            if bore is not None:
                method = "exact (bisection on the pressure formula)"
                now = model.size.bore_m
                found.append(need(params, name, self.kind, f"{path}.bore", now, bore, method))
        return found

    def held(
        self,
        plant: Plant,
        params: Params,
        margin: float = 0.0,
        both_ways: frozenset[str] = frozenset(),
    ) -> list[Need]:
        cap = self.model.p_relief_pa * (1.0 - margin)
        two_way = self.component in both_ways
        pressure = OwnPressure(self.demand)
        return within_pressure(params, self.model, pressure, cap, self.kind, two_way)

    def static_load(self, per_kg: np.ndarray, mass_kg: float) -> np.ndarray:
        j = self.model.layout.column
        no_load = self.state.dynamics.drive_static[:, j] - mass_kg * per_kg[:, j]
        return band_load(no_load, per_kg[:, j], self.demand.drive_min, self.demand.drive_max)

    def demand_text(self, sample: int) -> str:
        return display("pressure", float(self.demand.pressure[sample]))

    def capacity_text(self, sample: int) -> str:
        return display("pressure", self.model.p_relief_pa)
