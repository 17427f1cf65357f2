"""Pump pressure: what the pump's circuit needs for its most loaded actuator (the highest
fed pressure plus the load-sensing margin, for the ideal circuit), against the pump's relief
pressure."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from hydrotraj.limits.base import Limit, ScaleBound, band_load, drive_split, force_scale_bound
from hydrotraj.limits.needs import FedPressure, Need, need, within_pressure
from hydrotraj.limits.path import AlongPath, PathConstraints
from hydrotraj.physics.circuits import Circuit, PumpDemand
from hydrotraj.physics.state import PlantState
from hydrotraj.plant.params import Params
from hydrotraj.plant.plant import Plant
from hydrotraj.units import display


@dataclass(frozen=True, eq=False)
class PumpPressure(Limit):
    """ratio = pump pressure / relief pressure (N,).

    The pump pressure is within relief exactly when every fed actuator's pressure is within
    its share of it (relief − margin: :meth:`Circuit.fed_pressure`), that is, its drive force
    within the band it delivers at that pressure: a closed-form bound per actuator under
    time scaling (:func:`force_scale_bound`), the largest of which holds, and that band along
    a path. What removes a violation: the pump's relief at the largest pump pressure; with
    the pressures held, each fed actuator's bore or displacement within its share.
    """

    kind: ClassVar[str] = "pump_pressure"
    title: ClassVar[str] = "pressure"

    circuit: Circuit
    demand: PumpDemand
    state: PlantState

    @classmethod
    def collect(cls, plant: Plant, state: PlantState) -> list[Limit]:
        limits: list[Limit] = []
        for circuit in state.circuits:
            demand = state.pumps[circuit.name]
            ratio = demand.pressure / circuit.relief_pa
            limits.append(cls(circuit.name, None, ratio, circuit, demand, state))
        return limits

    def _share(self, actuator: str) -> float:
        """The pressure (Pa) a fed actuator may reach for the pump to stay within relief."""
        return float(self.circuit.fed_pressure(self.circuit.relief_pa, actuator))

    def scale_bound(self, floor: float) -> ScaleBound:
        k = 0.0
        sections = self.state.sections()
        for model in self.state.models:
            if model.name not in self.demand.feeds:
                continue
            available = self._share(model.name)
            if available <= 0:
                return ScaleBound(
                    math.inf, f"{self.component}'s load-sensing margin leaves no pressure"
                )
            static, dynamic = drive_split(self.state, model.layout.column)
            lever = self.state.actuators[model.name].lever
            way = sections[model.name].direction
            lever = static if lever is None else lever
            low, high = self.circuit.fed_band(model, lever, way, self.circuit.relief_pa)
            name = f"{model.name} (fed by {self.component})"
            bound = force_scale_bound(name, self.state.t, static, dynamic, low, high)
            if bound.reason:
                return bound
            k = max(k, bound.k)
        return ScaleBound(k, f"{self.component} {self.title}")

    @classmethod
    def path_constraints(cls, along: AlongPath) -> PathConstraints:
        unit = along.dynamics.unit
        models = {m.name: m for m in along.motion.models}
        bands = {}
        for circuit in along.motion.circuits:
            for name in circuit.feeds:
                lever = unit[name].lever if unit[name].lever is not None else unit[name].drive_min
                way = along.motion.direction(models[name].layout.column)
                bands[name] = circuit.fed_band(models[name], lever, way, circuit.relief_pa)
        return PathConstraints(bands)

    def needs(self, params: Params, margin: float = 0.0) -> list[Need]:
        pressure = float(np.max(self.demand.pressure)) / (1.0 - margin)
        path = f"pumps.{self.component}.relief_pressure"
        return [need(params, self.component, self.kind, path, self.circuit.relief_pa, pressure)]

    def held(
        self,
        plant: Plant,
        params: Params,
        margin: float = 0.0,
        both_ways: frozenset[str] = frozenset(),
    ) -> list[Need]:
        found: list[Need] = []
        at = self.circuit.relief_pa * (1.0 - margin)  # the pump pressure sized for
        sections = self.state.sections()
        for model in self.state.models:
            if model.name in self.demand.feeds:
                section = sections[model.name]
                share = float(self.circuit.fed_pressure(at, model.name))
                pressure = FedPressure(
                    self.circuit, section.drive, section.demand.lever, section.direction
                )
                two_way = model.name in both_ways
                found += within_pressure(params, model, pressure, share, self.kind, two_way)
        return found

    def static_load(self, per_kg: np.ndarray, mass_kg: float) -> np.ndarray:
        """The least, over the fed actuators, of the load within each one's share of the
        relief (the band it delivers at relief − margin)."""
        largest = np.full(len(self.state.t), np.inf)
        for model in self.state.models:
            if model.name not in self.demand.feeds:
                continue
            j = model.layout.column
            static = self.state.dynamics.drive_static[:, j]
            lever = self.state.actuators[model.name].lever
            low, high = model.drive_band(
                static if lever is None else lever, self._share(model.name)
            )
            no_load = static - mass_kg * per_kg[:, j]
            largest = np.minimum(largest, band_load(no_load, per_kg[:, j], low, high))
        return largest

    def demand_text(self, sample: int) -> str:
        return display("pressure", float(self.demand.pressure[sample]))

    def capacity_text(self, sample: int) -> str:
        return display("pressure", self.circuit.relief_pa)
