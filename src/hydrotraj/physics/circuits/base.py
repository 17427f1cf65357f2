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

Shapes: (A, ..., N) per-actuator series of the A fed actuators; (..., N) per-pump series.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Mapping
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from hydrotraj.physics.actuators import ActuatorDemand
from hydrotraj.plant.params import PumpParams
from hydrotraj.plant.plant import PumpLayout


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

    def demand(self, demands: Mapping[str, ActuatorDemand]) -> PumpDemand:
        """The pump's flow, pressure and power from the demands of the actuators it feeds."""
        fed = [demands[name] for name in self.feeds]
        flow = self.flow(np.array([d.flow for d in fed]))
        pressure = self.pressure(np.array([d.pressure for d in fed]))
        return PumpDemand(self.name, self.feeds, flow, pressure, self.power(pressure, flow))
