"""The pump model, used by the verdict and by the time scaling alike.

A pump's demanded flow is the sum of its actuators' flows; its pressure is what the most
loaded of them needs, plus the load-sensing margin; its input (shaft) power is p·Q/η_total.
The functions broadcast over leading axes, so the time scaling evaluates many scale factors
at once with the same formulas.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hydrotraj.physics.actuators import ActuatorDemand
from hydrotraj.plant.params import PumpParams


def pump_flow(flows: np.ndarray) -> np.ndarray:
    """(..., N) total flow (m³/s) from (A, ..., N) flows of the A actuators fed."""
    return np.sum(flows, axis=0)


def pump_pressure(pressures: np.ndarray, margin_pa: float) -> np.ndarray:
    """(..., N) pump pressure (Pa) from (A, ..., N) pressures of the A actuators fed."""
    return np.max(pressures, axis=0) + margin_pa


def pump_power(pressure: np.ndarray, flow: np.ndarray, eta_total: float) -> np.ndarray:
    """Input power (W) p·Q/η; zero where nothing flows (also at an undefined pressure)."""
    with np.errstate(invalid="ignore"):
        return np.where(flow > 0, pressure * flow, 0.0) / eta_total


@dataclass(frozen=True, eq=False)
class PumpDemand:
    """A pump's load at N samples: flow (m³/s), pressure (Pa) and input power (W), each (N,)."""

    name: str
    feeds: tuple[str, ...]
    flow: np.ndarray
    pressure: np.ndarray
    power: np.ndarray


def pump_demand(
    pump: PumpParams, feeds: tuple[str, ...], demands: dict[str, ActuatorDemand]
) -> PumpDemand:
    """The pump's flow, pressure and power from the demands of the actuators it feeds."""
    fed = [demands[name] for name in feeds]
    flow = pump_flow(np.array([d.flow for d in fed]))
    pressure = pump_pressure(np.array([d.pressure for d in fed]), pump.margin_pa)
    return PumpDemand(
        name=pump.name,
        feeds=feeds,
        flow=flow,
        pressure=pressure,
        power=pump_power(pressure, flow, pump.eta_total),
    )
