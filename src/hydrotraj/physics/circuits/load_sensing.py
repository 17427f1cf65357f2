"""A load-sensing circuit (``type: load_sensing``): a pump holding its pressure a margin above
the highest inlet pressure of the valve sections that move, each section a pressure-
compensated proportional valve (PVG 32 / L90LS class), optionally with a counterbalance valve.

Per sample, with the sections' chambers as in :mod:`.chambers`:

- a section **at rest** (q̇ = 0) is not in the load-sensing line's maximum; a **moving**
  one contributes its inlet (meter-in) pressure p_in: the load's pressure where it drives
  the load, the return pressure where the load overruns it, and with a counterbalance valve
  on its outlet side at least the valve's pilot pressure
  c_cb = (F_m + p_setting A_out) / (A_in + ψ A_out);
- the **pump's pressure** is p_pump = max over moving sections of p_in + Δp_LS (the margin),
  the standby pressure when none moves; its **flow** the sum of the sections' inlet flows,
  its **input power** p_pump Q / η_total;
- each moving section's metering edge drops its metering pressure Δp_m (≤ Δp_LS, a file
  rule) and its compensator throttles the rest, p_pump − Δp_m − p_in ≥ 0;
- with a counterbalance valve modulating, the held chamber's pressure
  p_out = p_setting − ψ p_in and the inlet pressure are what that cylinder's relief sees:
  the actuator's pressure is the larger of today's loaded-side pressure and both chamber
  pressures there (:meth:`LoadSensingCircuit.actuator_demands`), and its drive band at
  relief shrinks to match (linear pieces: p_in ≤ R and p_out ≤ R are bounds on F_m).

Every pressure is the largest of affine functions of the drive for a given direction of
motion, so each bound on it (relief, relief − margin, the power's tangent pressure) is a set
of linear bounds on the drive: the scaling bounds stay closed-form and the time-optimal rows
exact. When the pump cannot deliver the demanded flow (:meth:`LoadSensingCircuit.shares`),
post-compensated sections share it in proportion (flow sharing: every section at the same
fraction), pre-compensated sections are served in increasing order of their inlet pressure
and the most loaded gets what the others leave.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np

from hydrotraj.physics.actuators import ActuatorDemand, ActuatorModel, CylinderModel
from hydrotraj.physics.circuits import chambers
from hydrotraj.physics.circuits.base import Circuit, PumpDemand, Section
from hydrotraj.plant.params import CounterbalanceParams, LoadSensingPumpParams, SectionParams


@dataclass(frozen=True, eq=False)
class LoadSensingCircuit(Circuit):
    """A load-sensing pump and its compensated sections (see the module docstring)."""

    type: ClassVar[str] = "load_sensing"
    params: LoadSensingPumpParams
    _inlets: dict = field(default_factory=dict, repr=False, compare=False)
    """Inlet pressures :meth:`actuator_demands` found, by section, for :meth:`demand` to
    reuse (keyed on the drive array they were found for)."""

    def section(self, actuator: str) -> SectionParams:
        return self.params.section(actuator)

    def metering_pa(self, actuator: str) -> float:
        return self.section(actuator).metering_pa

    def valve(self, actuator: str) -> CounterbalanceParams | None:
        return self.section(actuator).counterbalance

    @property
    def flow_sharing(self) -> bool:
        """True where the sections are post-compensated (all alike: a file rule)."""
        return all(s.compensator == "post" for s in self.params.sections)

    def flow(self, fed_flows: np.ndarray) -> np.ndarray:
        return np.sum(fed_flows, axis=0)

    def pressure(self, fed_pressures: np.ndarray) -> np.ndarray:
        highest = np.max(fed_pressures, axis=0)
        return np.where(
            np.isneginf(highest), self.params.standby_pa, highest + self.params.margin_pa
        )

    def power(self, pressure: np.ndarray, flow: np.ndarray) -> np.ndarray:
        with np.errstate(invalid="ignore"):
            return np.where(flow > 0, pressure * flow, 0.0) / self.params.eta_total

    def fed_pressure(self, pump_pressure: np.ndarray | float, actuator: str) -> np.ndarray:
        return pump_pressure - self.params.margin_pa

    def pressure_at_power(self, power_w: float, flow: np.ndarray) -> np.ndarray:
        return power_w * self.params.eta_total / flow

    def section_pressure(
        self,
        model: ActuatorModel,
        drive: np.ndarray,
        lever: np.ndarray | None,
        direction: np.ndarray,
    ) -> np.ndarray:
        """The inlet pressure of a moving section; at an instant of rest between motions the
        larger of its inlet pressures just after and just before (both one-sided limits)."""
        unit = chambers.unit_of(model)
        valve = self.valve(model.name)
        found = None
        for way in chambers.ways(direction):
            m = chambers.motion(unit, drive, _lever(model, lever), way)
            p_in = np.where(m.moving, chambers.inlet_pressure(unit, m, valve), -np.inf)
            found = p_in if found is None else np.maximum(found, p_in)
        return found

    def fed_band(
        self,
        model: ActuatorModel,
        lever: np.ndarray,
        direction: np.ndarray,
        pump_pressure: float,
    ) -> tuple[np.ndarray, np.ndarray]:
        unit = chambers.unit_of(model)
        cap = self.fed_pressure(pump_pressure, model.name)
        lo, hi = -np.inf, np.inf
        for way in chambers.ways(direction):
            m = chambers.motion(unit, np.zeros(np.shape(way)), _lever(model, lever), way)
            low, high = chambers.section_band(unit, m, self.valve(model.name), cap)
            lo, hi = np.maximum(lo, low), np.minimum(hi, high)
        return lo, hi

    def fed_band_affine(
        self, model: ActuatorModel, lever: np.ndarray, direction: np.ndarray
    ) -> tuple[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray], ...]:
        """Each inlet piece fm ≤ k0 + k1 p, turned into f0 ≤ η (k0 + k1 p) and
        f0 ≤ (k0 + k1 p) / η (:func:`chambers.inverse_friction` is their minimum), then into
        a one-sided drive bound by the direction; NaN where a piece does not act or the
        section is at rest. A second direction (an instant of rest between motions) adds its
        pieces only where a path has one."""
        unit = chambers.unit_of(model)
        pieces = []
        for way in chambers.ways(direction):
            m = chambers.motion(unit, np.zeros(np.shape(way)), _lever(model, lever), way)
            for k0, k1 in chambers.inlet_caps(unit, m, self.valve(model.name)):
                for factor in (unit.eta_m, 1.0 / unit.eta_m):
                    pieces.append(_one_sided(m.scale, factor * k0, factor * k1))
        return tuple(pieces)

    def demand(self, sections: Mapping[str, Section]) -> PumpDemand:
        # As the base's, with each section's directions as it has them (computed once).
        fed = [sections[name] for name in self.feeds]
        flow = self.flow(np.array([s.demand.flow for s in fed]))
        pressure = self.pressure(np.array([self._inlet(s) for s in fed]))
        return PumpDemand(self.name, self.feeds, flow, pressure, self.power(pressure, flow))

    def _inlet(self, section: Section) -> np.ndarray:
        known = self._inlets.get(section.model.name)
        if known is not None and known[0] is section.drive:
            return known[1]
        unit = chambers.unit_of(section.model)
        valve = self.valve(section.model.name)
        lever = _lever(section.model, section.demand.lever)
        found = None
        for way in section.ways:
            m = chambers.motion(unit, section.drive, lever, way)
            p_in = np.where(m.moving, chambers.inlet_pressure(unit, m, valve), -np.inf)
            found = p_in if found is None else np.maximum(found, p_in)
        return found

    def actuator_demands(self, sections: Mapping[str, Section]) -> dict[str, ActuatorDemand]:
        """Where a counterbalance valve sits on a moving cylinder's outlet side, its
        actuator's pressure is the largest of today's loaded side, p_in and p_out, and its
        drive band at relief R the drives with p_in ≤ R and p_out ≤ R besides:
        fm ≤ min(R A_in − p_t A_out, R (A_in + ψ A_out) − p_s A_out) and
        fm ≥ max(p_t A_in − R A_out, (p_s − R)(A_in + ψ A_out) / ψ − p_s A_out)."""
        changed = {}
        for name in self.feeds:
            valve = self.valve(name)
            section = sections[name]
            if valve is None or not isinstance(section.model, CylinderModel):
                continue
            changed[name], inlet = _counterbalanced(section, valve)
            self._inlets[name] = (section.drive, inlet)
        return changed

    def shares(self, flows: np.ndarray, pressures: np.ndarray) -> np.ndarray:
        """Post-compensated (flow sharing): every section min(1, Q_max / ΣQ). Pre-compensated:
        the sections in increasing order of their inlet pressure each take their flow while
        the pump has it; the one where it runs out gets the rest, those above it none."""
        flows = np.asarray(flows, dtype=float)
        capacity = self.max_flow_m3s
        total = np.sum(flows, axis=0)
        if self.flow_sharing:
            with np.errstate(divide="ignore", invalid="ignore"):
                share = np.where(total > capacity, capacity / total, 1.0)
            return np.broadcast_to(share, flows.shape).copy()
        order = np.argsort(np.where(flows > 0, pressures, -np.inf), axis=0, kind="stable")
        ordered = np.take_along_axis(flows, order, axis=0)
        before = np.cumsum(ordered, axis=0) - ordered
        with np.errstate(divide="ignore", invalid="ignore"):
            got = np.clip((capacity - before) / ordered, 0.0, 1.0)
        got = np.where(ordered > 0, got, 1.0)
        share = np.empty_like(got)
        np.put_along_axis(share, order, got, axis=0)
        return share


def _lever(model: ActuatorModel, lever: np.ndarray | None) -> np.ndarray | None:
    """A motor has no lever arm (callers pass any (N,) array for the shape)."""
    return lever if isinstance(model, CylinderModel) else None


def _one_sided(scale: np.ndarray, k0: np.ndarray, k1: np.ndarray) -> tuple[np.ndarray, ...]:
    """(lo0, lo1, hi0, hi1) of f0 ≤ k0 + k1 p as a drive bound (drive = f0 · scale): an upper
    bound where the motion runs the drive's way, a lower one where it runs the other way;
    NaN at rest or where the piece does not act."""
    up, down = scale > 0, scale < 0
    inf = np.full(np.shape(scale), np.inf)
    d0, d1 = k0 * scale, k1 * scale
    hi0 = np.where(up, d0, np.where(down, inf, np.nan))
    hi1 = np.where(up, d1, np.where(down, 0.0, np.nan))
    lo0 = np.where(down, d0, np.where(up, -inf, np.nan))
    lo1 = np.where(down, d1, np.where(up, 0.0, np.nan))
    return lo0, lo1, hi0, hi1


@dataclass(frozen=True, eq=False)
class CounterbalancedPressure:
    """A counterbalanced cylinder's pressure as a function of its size (for sizing its bore):
    today's loaded side and, where the valve acts, both chamber pressures, just after and
    just before each sample.

    Attributes:
        valve: the counterbalance valve; drive, lever: (N,); direction: (2, N) as the demand
            had them.
    """

    valve: CounterbalanceParams
    drive: np.ndarray
    lever: np.ndarray
    direction: np.ndarray

    def __call__(self, model: CylinderModel) -> np.ndarray:
        """(N,) the actuator's pressure (Pa) with ``model``'s size."""
        pressure = model.pressure(self.drive, self.lever)
        unit = chambers.unit_of(model)
        for way in chambers.ways(self.direction):
            m = chambers.motion(unit, self.drive, self.lever, way)
            pressure = _raised(unit, m, self.valve, pressure)
        return pressure


def _raised(
    unit: chambers.Unit, m: chambers.Motion, valve: CounterbalanceParams, pressure: np.ndarray
) -> np.ndarray:
    """(N,) ``pressure`` raised to the larger chamber pressure where the valve acts."""
    p_in, p_out, acts = chambers.chamber_pressures(unit, m, valve)
    return np.where(acts, np.maximum(pressure, np.maximum(p_in, p_out)), pressure)


def _counterbalanced(
    section: Section, valve: CounterbalanceParams
) -> tuple[ActuatorDemand, np.ndarray]:
    """The demand of a cylinder with a counterbalance valve (see
    :meth:`LoadSensingCircuit.actuator_demands`), and its section's entry in the pump's
    pressure (:meth:`LoadSensingCircuit.section_pressure`), found on the way."""
    demand, model = section.demand, section.model
    assert isinstance(model, CylinderModel) and demand.lever is not None
    unit = chambers.unit_of(model)
    relief, p_t, p_s, psi = model.p_relief_pa, unit.p_return, valve.setting_pa, valve.pilot_ratio
    drive_min, drive_max = demand.drive_min, demand.drive_max
    pressure = demand.pressure
    inlet = None
    for way in section.ways:
        m = chambers.motion(unit, section.drive, demand.lever, way)
        p_in, p_out, acts = chambers.chamber_pressures(unit, m, valve)
        pressure = np.where(acts, np.maximum(pressure, np.maximum(p_in, p_out)), pressure)
        entry = np.where(m.moving, p_in, -np.inf)
        inlet = entry if inlet is None else np.maximum(inlet, entry)
        with np.errstate(invalid="ignore"):
            upper = np.minimum(
                relief * m.a_in - p_t * m.a_out,
                relief * (m.a_in + psi * m.a_out) - p_s * m.a_out,
            )
            lower = np.maximum(
                p_t * m.a_in - relief * m.a_out,
                (p_s - relief) * (m.a_in + psi * m.a_out) / psi - p_s * m.a_out,
            )
        f_lo = chambers.inverse_friction(lower, unit.eta_m)
        f_hi = chambers.inverse_friction(upper, unit.eta_m)
        lo, hi = chambers.drive_limits(m, f_lo, f_hi, p_t <= relief)
        drive_min = np.where(acts, np.maximum(drive_min, lo), drive_min)
        drive_max = np.where(acts, np.minimum(drive_max, hi), drive_max)
    pressure_of = CounterbalancedPressure(valve, section.drive, demand.lever, section.direction)
    changed = dataclasses.replace(
        demand,
        pressure=pressure,
        drive_min=drive_min,
        drive_max=drive_max,
        pressure_of=pressure_of,
    )
    return changed, inlet
