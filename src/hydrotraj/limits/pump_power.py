"""Pump input power: the circuit's input (shaft) power, p·Q/η_total for the ideal circuit,
against the prime mover's maximum power."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from hydrotraj.limits.base import Limit, ScaleBound, drive_split
from hydrotraj.limits.needs import Need, need
from hydrotraj.limits.path import AlongPath, PathConstraints, Rows
from hydrotraj.physics.actuators import ActuatorModel
from hydrotraj.physics.circuits import Circuit, PumpDemand, circuit_models
from hydrotraj.physics.phase import PathDynamics
from hydrotraj.physics.state import PlantState
from hydrotraj.plant.params import Params
from hydrotraj.plant.plant import Plant
from hydrotraj.units import display


@dataclass(frozen=True, eq=False)
class _Scaled:
    """A pump's actuators at samples of a reference trajectory, re-evaluated at scale factors.

    drive(u) = static + dynamic·u with u = 1/k²; flows are the reference flows / k.
    """

    circuit: Circuit
    models: tuple[ActuatorModel, ...]
    static: tuple[np.ndarray, ...]
    dynamic: tuple[np.ndarray, ...]
    lever: tuple[np.ndarray | None, ...]
    flow: np.ndarray
    direction: tuple[np.ndarray, ...]
    """(2, N) each actuator's direction of motion, the same at every k."""

    def pressure(self, u: np.ndarray | float) -> np.ndarray:
        """Pump pressure (Pa): (N,) for a scalar u, (K, N) for u of shape (K, 1)."""
        pressures = [
            self.circuit.section_pressure(m, s + d * u, lever, way)
            for m, s, d, lever, way in zip(
                self.models, self.static, self.dynamic, self.lever, self.direction, strict=True
            )
        ]
        return self.circuit.pressure(np.array(pressures))

    def subset(self, mask: np.ndarray) -> _Scaled:
        return _Scaled(
            self.circuit,
            self.models,
            tuple(s[mask] for s in self.static),
            tuple(d[mask] for d in self.dynamic),
            tuple(None if r is None else r[mask] for r in self.lever),
            self.flow[mask],
            tuple(way[:, mask] for way in self.direction),
        )


@dataclass(frozen=True, eq=False)
class PumpPower(Limit):
    """ratio = input power / max power (N,); only for pumps with a power limit.

    Under time scaling the power is pressure(u) · Q/k / η with u = 1/k², not monotone in k in
    general (a pressure that falls as the motion slows, times a flow that falls too), so the
    last failing k is bracketed on a geometric grid and refined on finer grids to a relative
    width of ~1e-10; the answer is the feasible end of the bracket.

    Along a path the power caps, at a given ṡ², every fed actuator's pressure at its share of
    P_max η / (F √x), convex in x = ṡ²: its tangent at a linearisation point lies below it,
    so the band at the tangent's pressure is an inner linear row, exact there
    (:meth:`path_constraints`; the solver re-linearises at each new profile). The pump's
    maximum power at the largest demand removes a violation.
    """

    kind: ClassVar[str] = "pump_power"
    title: ClassVar[str] = "power"
    monotone: ClassVar[bool] = False
    supplies: ClassVar[bool] = True

    circuit: Circuit
    demand: PumpDemand
    scaled: _Scaled

    @classmethod
    def collect(cls, plant: Plant, state: PlantState) -> list[Limit]:
        limits: list[Limit] = []
        for circuit in state.circuits:
            if not circuit.power_limited:
                continue
            demand = state.pumps[circuit.name]
            models = tuple(m for m in state.models if m.name in circuit.feeds)
            static, dynamic = zip(
                *(drive_split(state, m.layout.column) for m in models), strict=True
            )
            lever = tuple(state.actuators[m.name].lever for m in models)
            sections = state.sections()
            way = tuple(sections[m.name].direction for m in models)
            scaled = _Scaled(circuit, models, static, dynamic, lever, demand.flow, way)
            ratio = np.nan_to_num(demand.power / circuit.max_power_w, nan=np.inf)
            limits.append(cls(circuit.name, None, ratio, circuit, demand, scaled))
        return limits

    def _within(self, scaled: _Scaled, k: np.ndarray) -> np.ndarray:
        """(K,) whether the input power stays within the maximum at K scale factors k."""
        k = np.asarray(k, dtype=float)
        u = (1.0 / (k * k))[:, None]
        pressure = scaled.pressure(u)
        power = self.circuit.power(pressure, scaled.flow[None, :] / k[:, None])
        return np.all(power <= self.circuit.max_power_w * (1 + 1e-12), axis=1)

    def _may_fail_beyond(self, k_start: float) -> np.ndarray:
        """(N,) samples whose power might exceed the maximum for some k ≥ k_start.

        A drive force is linear in u, and a pressure is a function of the force whose
        maximum over an interval lies at an end; so for u in [0, u_start] a sample's pressure
        is at most its larger end value, and its power at most that times flow / k_start.
        """
        u_start = 1.0 / k_start**2
        highest = np.maximum(self.scaled.pressure(u_start), self.scaled.pressure(0.0))
        power = self.circuit.power(highest, self.scaled.flow / k_start)
        return power > self.circuit.max_power_w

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

    @classmethod
    def linearised(cls, plant: Plant, params: Params) -> bool:
        return any(circuit.power_limited for circuit in circuit_models(plant, params))

    @classmethod
    def path_constraints(cls, along: AlongPath) -> PathConstraints:
        """Rows of every power-limited pump's fed actuators, linearised at (G,)
        ``along.linearised_at`` (solver units): the band at the tangent pressure
        P(x) = P_t0 − P_t1 x of the pressure cap (the fed share of P_max η / (F √x)). No row
        where the pump delivers no flow or x0 = 0 (no cap), nor where even at
        ``along.reachable`` the cap is above the pump's relief: the pressure rows bind first,
        and near the rest-to-rest ends (F → 0) such rows would only make the solver's
        numbers huge."""
        x0 = along.linearised_at
        if x0 is None:
            return PathConstraints()
        pd, unit_s = along.dynamics, along.unit_s
        rows = Rows.empty(along.points)
        for circuit in pd.circuits:
            if not circuit.power_limited:
                continue
            flow = pd.pump_flow[circuit.name] / unit_s  # per unit of solver path speed
            active = (flow > 0) & (x0 > 0)
            if along.reachable is not None:
                with np.errstate(divide="ignore"):
                    at_top = circuit.pressure_at_power(
                        circuit.max_power_w, flow * np.sqrt(along.reachable)
                    )
                active &= at_top < circuit.relief_pa
            safe_x0 = np.where(active, x0, 1.0)
            alpha = np.where(
                active,
                circuit.pressure_at_power(circuit.max_power_w, np.where(active, flow, 1.0)),
                0.0,
            )
            tangent = 1.5 * alpha / np.sqrt(safe_x0)
            p1 = 0.5 * alpha / safe_x0**1.5
            for model in pd.models:
                if model.name not in circuit.feeds:
                    continue
                p0 = circuit.fed_pressure(tangent, model.name)
                rows += _power_band_rows(pd, circuit, model, p0, p1, active, unit_s)
        return PathConstraints(rows=rows)

    def needs(self, params: Params, margin: float = 0.0) -> list[Need]:
        power = float(np.max(self.demand.power)) / (1.0 - margin)
        path = f"pumps.{self.component}.max_power"
        return [need(params, self.component, self.kind, path, self.circuit.max_power_w, power)]

    def held(
        self,
        plant: Plant,
        params: Params,
        margin: float = 0.0,
        both_ways: frozenset[str] = frozenset(),
    ) -> list[Need]:
        return self.needs(params, margin) if self.over(margin) else []

    def demand_text(self, sample: int) -> str:
        return display("power", float(self.demand.power[sample]))

    def capacity_text(self, sample: int) -> str:
        return display("power", self.circuit.max_power_w)


def _power_band_rows(
    pd: PathDynamics,
    circuit: Circuit,
    model: ActuatorModel,
    p0: np.ndarray,
    p1: np.ndarray,
    active,
    unit_s: float,
) -> Rows:
    """Two rows (G, 1) per piece of the actuator's band within its share of the pump's
    pressure (:meth:`Circuit.fed_band_affine`: each piece affine in the pressure), the drive
    within it at the pressure p0 − p1 x, where ``active``; a piece's side with a coefficient
    that is not finite (no bound there) has none."""
    j = model.layout.column
    unit = pd.unit[model.name]
    lever = unit.lever if unit.lever is not None else unit.drive_min
    a, b, c = pd.a[:, j] / unit_s**2, pd.b[:, j] / unit_s**2, pd.c[:, j]
    rows = Rows.empty(len(a))
    pieces = circuit.fed_band_affine(model, lever, pd.direction(j))
    for n, (lo0, lo1, hi0, hi1) in enumerate(pieces):
        upper = (a, b + hi1 * p1, c - hi0 - hi1 * p0)
        lower = (-a, -b - lo1 * p1, lo0 + lo1 * p0 - c)
        piece = f" {n + 1}" if len(pieces) > 1 else ""
        for (ra, rb, rc), label, bound in (
            (upper, "upper", np.isfinite(hi0) & np.isfinite(hi1)),
            (lower, "lower", np.isfinite(lo0) & np.isfinite(lo1)),
        ):
            on = active & bound
            rows += Rows(
                np.where(on, ra, 0.0)[:, None],
                np.where(on, rb, 0.0)[:, None],
                np.where(on, rc, -1.0)[:, None],
                (f"{circuit.name} power via {model.name} {label}{piece}",),
            )
    return rows
