"""The study's circuit (``type: ideal``): the pump delivers what its actuators demand.

Its flow is the sum of the fed actuators' flows, its pressure what the most loaded of them
needs plus the load-sensing margin, its input (shaft) power p·Q/η_total: a load-sensing pump
with no valve losses and no flow sharing. The functions broadcast over leading axes, so the
time scaling evaluates many scale factors at once with the same formulas.

A fed actuator's entry in the pump's pressure is its loaded side's pressure whatever its
direction (:meth:`IdealCircuit.section_pressure`), so its band within a pump pressure is the
two-sided band it delivers at that pressure minus the margin. For the energy balance the
margin is what each metering edge drops, and the compensator throttles the rest down to the
section's inlet pressure (:mod:`.chambers`); where a light load and a return pressure put a
section's inlet above its loaded side, that term is negative: the study's model charges the
pump less than the chambers need there.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from hydrotraj.physics.actuators import ActuatorModel
from hydrotraj.physics.circuits.base import Circuit, PumpDemand, Section


@dataclass(frozen=True, eq=False)
class IdealCircuit(Circuit):
    """Flow Σ Q_i, pressure max p_i + margin, power p·Q/η_total (see the module docstring)."""

    type: ClassVar[str] = "ideal"
    model: ClassVar[str] = (
        "the pump delivers what its actuators demand: its flow the sum of theirs, its "
        "pressure the highest of theirs plus the load-sensing margin, its input power "
        "p·Q/η_total; no valve or line losses, no flow sharing"
    )

    def flow(self, fed_flows: np.ndarray) -> np.ndarray:
        return np.sum(fed_flows, axis=0)

    def pressure(self, fed_pressures: np.ndarray) -> np.ndarray:
        return np.max(fed_pressures, axis=0) + self.params.margin_pa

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
        return model.pressure(drive, lever)

    def fed_band(
        self,
        model: ActuatorModel,
        lever: np.ndarray,
        direction: np.ndarray,
        pump_pressure: float,
    ) -> tuple[np.ndarray, np.ndarray]:
        return model.drive_band(lever, self.fed_pressure(pump_pressure, model.name))

    def fed_band_affine(
        self, model: ActuatorModel, lever: np.ndarray, direction: np.ndarray
    ) -> tuple[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray], ...]:
        return (model.drive_band_affine(lever),)

    def demand(self, sections: Mapping[str, Section]) -> PumpDemand:
        # The fed actuators' own pressures are their entries (section_pressure), as computed.
        fed = [sections[name].demand for name in self.feeds]
        flow = self.flow(np.array([d.flow for d in fed]))
        pressure = self.pressure(np.array([d.pressure for d in fed]))
        return PumpDemand(self.name, self.feeds, flow, pressure, self.power(pressure, flow))
