"""Pump input power: p·Q/η_total of the pump against the prime mover's maximum power."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from hydrotraj.limits.base import Limit, ScaleBound, drive_split
from hydrotraj.physics.actuators import ActuatorModel
from hydrotraj.physics.pumps import PumpDemand, pump_power, pump_pressure
from hydrotraj.physics.state import PlantState
from hydrotraj.plant.params import PumpParams
from hydrotraj.plant.plant import Plant
from hydrotraj.units import display


@dataclass(frozen=True, eq=False)
class _Scaled:
    """A pump's actuators at samples of a reference trajectory, re-evaluated at scale factors.

    drive(u) = static + dynamic·u with u = 1/k²; flows are the reference flows / k.
    """

    models: tuple[ActuatorModel, ...]
    static: tuple[np.ndarray, ...]
    dynamic: tuple[np.ndarray, ...]
    lever: tuple[np.ndarray | None, ...]
    flow: np.ndarray

    def pressure(self, u: np.ndarray | float, margin_pa: float) -> np.ndarray:
        """Pump pressure (Pa): (N,) for a scalar u, (K, N) for u of shape (K, 1)."""
        pressures = [
            m.pressure(s + d * u, lever)
            for m, s, d, lever in zip(
                self.models, self.static, self.dynamic, self.lever, strict=True
            )
        ]
        return pump_pressure(np.array(pressures), margin_pa)

    def subset(self, mask: np.ndarray) -> _Scaled:
        return _Scaled(
            self.models,
            tuple(s[mask] for s in self.static),
            tuple(d[mask] for d in self.dynamic),
            tuple(None if r is None else r[mask] for r in self.lever),
            self.flow[mask],
        )


@dataclass(frozen=True, eq=False)
class PumpPower(Limit):
    """ratio = input power / max power (N,); only for pumps with a power limit.

    Under time scaling the power is pressure(u) · Q/k / η with u = 1/k², not monotone in k in
    general (a pressure that falls as the motion slows, times a flow that falls too), so the
    last failing k is bracketed on a geometric grid and refined on finer grids to a relative
    width of ~1e-10; the answer is the feasible end of the bracket.
    """

    kind: ClassVar[str] = "pump_power"
    title: ClassVar[str] = "pump power"
    monotone: ClassVar[bool] = False

    pump: PumpParams
    demand: PumpDemand
    scaled: _Scaled

    @classmethod
    def collect(cls, plant: Plant, state: PlantState) -> list[Limit]:
        limits: list[Limit] = []
        for layout in plant.pumps:
            pump, demand = state.params.pump(layout.name), state.pumps[layout.name]
            if pump.max_power_w is None:
                continue
            models = tuple(m for m in state.models if m.name in layout.feeds)
            static, dynamic = zip(
                *(drive_split(state, m.layout.column) for m in models), strict=True
            )
            lever = tuple(state.actuators[m.name].lever for m in models)
            scaled = _Scaled(models, static, dynamic, lever, demand.flow)
            ratio = np.nan_to_num(demand.power / pump.max_power_w, nan=np.inf)
            limits.append(cls(layout.name, None, ratio, pump, demand, scaled))
        return limits

    def _within(self, scaled: _Scaled, k: np.ndarray) -> np.ndarray:
        """(K,) whether the input power stays within the maximum at K scale factors k."""
        k = np.asarray(k, dtype=float)
        u = (1.0 / (k * k))[:, None]
        pressure = scaled.pressure(u, self.pump.margin_pa)
        power = pump_power(pressure, scaled.flow[None, :] / k[:, None], self.pump.eta_total)
        return np.all(power <= self.pump.max_power_w * (1 + 1e-12), axis=1)

    def _may_fail_beyond(self, k_start: float) -> np.ndarray:
        """(N,) samples whose power might exceed the maximum for some k ≥ k_start.

        A drive force is linear in u, and a pressure is a function of the force whose
        maximum over an interval lies at an end; so for u in [0, u_start] a sample's pressure
        is at most its larger end value, and its power at most that times flow / k_start.
        """
        u_start = 1.0 / k_start**2
        margin = self.pump.margin_pa
        highest = np.maximum(
            self.scaled.pressure(u_start, margin), self.scaled.pressure(0.0, margin)
        )
        power = pump_power(highest, self.scaled.flow / k_start, self.pump.eta_total)
        return power > self.pump.max_power_w

    def scale_bound(self, floor: float, points: int = 256, rounds: int = 5) -> ScaleBound:
        reason = f"{self.component} power"
        k_start = max(floor, 1e-6)
        suspect = self._may_fail_beyond(k_start)
        if not suspect.any():
            return ScaleBound(floor, "")  # within its maximum at every slower speed
        scaled = self.scaled.subset(suspect)
        k_hi = max(k_start, 1.0)
        while not self._within(scaled, np.array([k_hi]))[0]:
            k_hi *= 2.0
            if k_hi > 1e9:
                return ScaleBound(math.inf, f"{self.component} power at any speed")
        lo, hi = k_start, k_hi
        for _ in range(rounds):
            grid = np.geomspace(lo, hi, points)
            failing = np.flatnonzero(~self._within(scaled, grid))
            if failing.size == 0:
                return ScaleBound(float(lo), reason)
            last = int(failing[-1])
            lo, hi = float(grid[last]), float(grid[last + 1])
            if hi / lo - 1 < 1e-10:
                break
        return ScaleBound(hi, reason)

    def demand_text(self, sample: int) -> str:
        return display("power", float(self.demand.power[sample]))

    def capacity_text(self, sample: int) -> str:
        return display("power", self.pump.power_limit_w)
