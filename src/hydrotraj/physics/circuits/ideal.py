"""The study's circuit (``type: ideal``): the pump delivers what its actuators demand.

Its flow is the sum of the fed actuators' flows, its pressure what the most loaded of them
needs plus the load-sensing margin, its input (shaft) power p·Q/η_total: a load-sensing pump
with no valve losses and no flow sharing. The functions broadcast over leading axes, so the
time scaling evaluates many scale factors at once with the same formulas.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from hydrotraj.physics.circuits.base import Circuit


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
