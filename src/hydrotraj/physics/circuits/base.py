"""The circuit seam: one pump and the actuators it feeds, at its parameters.

A :class:`Circuit` says how the demands of the actuators a pump feeds meet at the pump: the
pump's flow, pressure and input power, and its capacities. Everything downstream (the pump
limits, their bounds under uniform time scaling, their rows for the time-optimal solver,
what sizing changes, the reports) asks the circuit, never a pump's parameters, so a
different circuit (load sensing with flow sharing, valve pressure drops) is one more
subclass (see docs/architecture.md, "The circuit seam").

The pump limits' closed forms rest on three properties every circuit type must have, stated
here once:

- **flow** is linear in the fed actuators' flows (doubling every rate doubles it), so under
  uniform time scaling by k it scales as 1/k;
- **pressure** is the highest over the fed actuators of their pressure plus a constant per
  actuator (:meth:`Circuit.fed_pressure` inverts this for one actuator), so the pump's
  pressure is within a value exactly when each fed actuator's pressure is within its share;
- **power** is increasing in pressure and in flow, zero without flow.

What a circuit says about one fed actuator (a *section*) is asked through
:meth:`Circuit.section_pressure` (its entry in the pump's pressure), :meth:`Circuit.fed_band`
and :meth:`Circuit.fed_band_affine` (the drives within a pump pressure: the pressure and
power rows and the scaling bounds), :meth:`Circuit.actuator_demands` (the actuator's own
pressure where a valve of the circuit raises it), :meth:`Circuit.power_split` (where the
energy goes) and :meth:`Circuit.shares` (how the flow is shared when the pump saturates).
A section's direction (:func:`.chambers.directions`: just after and just before each sample,
from q̇ and q̈ along a motion, q'(s) and q''(s) along a path) is the same under uniform time
scaling and along a path traversed forwards, so every band stays linear there.

Shapes: (A, ..., N) per-actuator series of the A fed actuators; (..., N) per-pump series.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Mapping
from dataclasses import dataclass
from functools import cached_property
from typing import ClassVar

import numpy as np

from hydrotraj.physics.actuators import ActuatorDemand, ActuatorModel
from hydrotraj.physics.circuits import chambers
from hydrotraj.plant.params import CounterbalanceParams, PumpParams
from hydrotraj.plant.plant import PumpLayout

POWER_TERMS = ("work", "compensator", "metering", "counterbalance", "return", "leakage", "friction")
"""Where the hydraulic power a section receives goes (W, per sample): the work on the load
(drive · q̇, negative where the load drives the actuator), the compensator's throttling, the
metering edges (meter-in, and meter-out of an overrunning load), the counterbalance valve,
the return line, the actuator's leakage (η_v) and friction (η_m)."""


@dataclass(frozen=True, eq=False)
class Section:
    """A fed actuator as its circuit sees it at N samples.

    Attributes:
        model: the actuator at its parameters; demand: its demand series.
        drive: (N,) its joint's drive (N·m or N).
        rate: (N,) its joint's rate q̇ (rad/s or m/s); along a path q'(s).
        accel: (N,) its joint's acceleration q̈ (or q''(s)); None: unknown (an instant at
            rest is then at rest).
        direction: (2, N) its direction of motion just after and just before each sample
            (:func:`.chambers.directions`), computed when first asked for.
        ways: the (N,) directions its pressures are judged in (:func:`.chambers.ways`).
    """

    model: ActuatorModel
    demand: ActuatorDemand
    drive: np.ndarray
    rate: np.ndarray
    accel: np.ndarray | None = None

    @cached_property
    def direction(self) -> np.ndarray:
        return chambers.directions(self.rate, self.accel)

    @cached_property
    def ways(self) -> list[np.ndarray]:
        return chambers.ways(self.direction)

    def with_demand(self, demand: ActuatorDemand) -> Section:
        """The same section with another demand (a valve of its circuit changed it); its
        directions, where already computed, carried over."""
        section = Section(self.model, demand, self.drive, self.rate, self.accel)
        for known in ("direction", "ways"):
            if known in self.__dict__:
                section.__dict__[known] = self.__dict__[known]
        return section


@dataclass(frozen=True, eq=False)
class PumpDemand:
    """A pump's load at N samples: flow (m³/s), pressure (Pa) and input power (W), each (N,)."""

    name: str
    feeds: tuple[str, ...]
    flow: np.ndarray
    pressure: np.ndarray
    power: np.ndarray


@dataclass(frozen=True, eq=False)
class Circuit(ABC):
    """One pump, the actuators it feeds and the valves between them, at its parameters.

    Attributes:
        layout: which actuators the pump feeds (the plant's structure).
        params: the pump's numbers (SI).
    """

    type: ClassVar[str]
    """The name of the circuit type in the machine file (``pumps[i].type``)."""
    model: ClassVar[str] = ""
    """What the circuit assumes, in one sentence for a report's statement of the model
    (flows, pressures, losses)."""

    layout: PumpLayout
    params: PumpParams

    @property
    def name(self) -> str:
        return self.layout.name

    @property
    def feeds(self) -> tuple[str, ...]:
        return self.layout.feeds

    @property
    def max_flow_m3s(self) -> float:
        """The largest flow the pump delivers (m³/s)."""
        return self.params.capacity_flow_m3s

    @property
    def relief_pa(self) -> float:
        """The pump's relief pressure (Pa)."""
        return self.params.p_relief_pa

    @property
    def max_power_w(self) -> float:
        """The largest input (shaft) power (W); inf where the pump has no power limit."""
        return self.params.power_limit_w

    @property
    def power_limited(self) -> bool:
        return math.isfinite(self.max_power_w)

    @abstractmethod
    def flow(self, fed_flows: np.ndarray) -> np.ndarray:
        """(..., N) the pump's flow (m³/s) from (A, ..., N) flows of the fed actuators."""

    @abstractmethod
    def pressure(self, fed_pressures: np.ndarray) -> np.ndarray:
        """(..., N) the pump's pressure (Pa) from (A, ..., N) pressures of the fed actuators."""

    @abstractmethod
    def power(self, pressure: np.ndarray, flow: np.ndarray) -> np.ndarray:
        """Input power (W) at a pump pressure (Pa) and flow (m³/s), broadcast; zero where
        nothing flows (also at an undefined pressure)."""

    @abstractmethod
    def fed_pressure(self, pump_pressure: np.ndarray | float, actuator: str) -> np.ndarray:
        """The pressure (Pa) of fed ``actuator`` at which it alone sets the pump's pressure to
        ``pump_pressure`` (Pa, broadcast): its share of the pump's pressure."""

    @abstractmethod
    def pressure_at_power(self, power_w: float, flow: np.ndarray) -> np.ndarray:
        """The pump pressure (Pa) at which the input power is ``power_w`` at (G,) flows
        (m³/s, > 0): the power limit as a pressure cap."""

    @abstractmethod
    def section_pressure(
        self,
        model: ActuatorModel,
        drive: np.ndarray,
        lever: np.ndarray | None,
        direction: np.ndarray,
    ) -> np.ndarray:
        """(..., N) what fed actuator ``model`` at (..., N) drives (with (N,) lever arms, None
        for a motor, and its (2, N) direction) contributes to the pump's pressure
        (:meth:`pressure` takes them): its pressure, or −inf where it does not count."""

    @abstractmethod
    def fed_band(
        self,
        model: ActuatorModel,
        lever: np.ndarray,
        direction: np.ndarray,
        pump_pressure: float,
    ) -> tuple[np.ndarray, np.ndarray]:
        """(lo, hi) (N,) the drives of fed actuator ``model`` at which it alone keeps the
        pump's pressure within ``pump_pressure`` (Pa); ±inf where unbounded. ``lever``: (N,)
        lever arms (any (N,) array for a motor: it gives the shape); ``direction`` (2, N)."""

    @abstractmethod
    def fed_band_affine(
        self, model: ActuatorModel, lever: np.ndarray, direction: np.ndarray
    ) -> tuple[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray], ...]:
        """Pieces (lo0, lo1, hi0, hi1), each (N,): at a share p of the pump's pressure
        (:meth:`fed_pressure`) the band is the intersection of (lo0 + lo1 p, hi0 + hi1 p)
        over the pieces (exact, or inside it: conservative); a non-finite coefficient: no
        bound on that side."""

    def actuator_demands(self, sections: Mapping[str, Section]) -> dict[str, ActuatorDemand]:
        """The fed actuators' demands where a valve of the circuit changes them (a
        counterbalance valve raises a chamber's pressure); none by default."""
        return {}

    def metering_pa(self, actuator: str) -> float:
        """The pressure drop across a fed actuator's metering edge (Pa)."""
        return self.params.margin_pa

    def valve(self, actuator: str) -> CounterbalanceParams | None:
        """A fed actuator's counterbalance valve; none by default."""
        return None

    def shares(self, flows: np.ndarray, pressures: np.ndarray) -> np.ndarray | None:
        """(A, ...) the share of its demanded flow each fed actuator gets from (A, ...)
        demanded flows (m³/s) at (A, ...) section pressures (Pa), where the pump cannot
        deliver them all; None: the circuit has no such behaviour (its verdict says only
        that the pump's flow is exceeded)."""
        return None

    def demand(self, sections: Mapping[str, Section]) -> PumpDemand:
        """The pump's flow, pressure and power from the sections of the actuators it feeds."""
        fed = [sections[name] for name in self.feeds]
        flow = self.flow(np.array([s.demand.flow for s in fed]))
        pressures = [
            self.section_pressure(s.model, s.drive, s.demand.lever, s.direction) for s in fed
        ]
        pressure = self.pressure(np.array(pressures))
        return PumpDemand(self.name, self.feeds, flow, pressure, self.power(pressure, flow))

    def power_split(
        self, sections: Mapping[str, Section], pump: PumpDemand
    ) -> dict[str, dict[str, np.ndarray]]:
        """Per fed actuator, the power (W, (N,) each) its section receives from the pump,
        p_pump · Q_in, split by :data:`POWER_TERMS`, each from its own formula (so that the
        terms add up to p_pump · Q_in only if the pressures are consistent; see
        :mod:`.chambers`): compensator Q_in (p_pump − Δp_metering − p_in), metering
        Q_in Δp_metering + (meter-out) Q_out (p_out − p_t), counterbalance Q_out (p_out − p_t)
        where the valve is on the outlet side, return Q_out p_t, leakage (Q_in − Q_geo) p_in,
        friction n |v| (F_m − F₀), work drive · q̇. Zero where the section is at rest."""
        split = {}
        for name in self.feeds:
            section = sections[name]
            unit = chambers.unit_of(section.model)
            m = chambers.motion(unit, section.drive, section.demand.lever, section.rate)
            valve = self.valve(name)
            split[name] = chambers.section_powers(
                unit, m, valve, section.demand.flow, pump.pressure, self.metering_pa(name),
                section.drive, section.rate,
            )  # fmt: skip
        return split
