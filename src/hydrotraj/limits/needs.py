"""What removes a violation: a parameter's value, exact, and how it is written.

A :class:`Need` is the value of one parameter (a pump's maximum flow, a cylinder's bore) that
removes one violation with everything else held. The limit kinds make them
(:meth:`Limit.needs <hydrotraj.limits.base.Limit.needs>` and
:meth:`Limit.held <hydrotraj.limits.base.Limit.held>`); sizing collects them. The parameter's
bounds and its written unit come from the parameter catalogue (:mod:`hydrotraj.plant.params`).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from hydrotraj.errors import DomainError
from hydrotraj.physics.actuators import ActuatorDemand, ActuatorModel, CylinderModel, MotorModel
from hydrotraj.physics.circuits import Circuit
from hydrotraj.plant.params import BORE, CylinderParams, MotorParams, ParamField, Params
from hydrotraj.units import written


class SizingError(DomainError):
    """A target no parameter of the list can reach (a value beyond any component)."""


@dataclass(frozen=True)
class Need:
    """The value of one parameter that removes one violation with everything else held.

    Attributes:
        component, limit: the exceeded limit (its kind, ``pump_flow``) and whose it is.
        parameter: the parameter's path (``pumps.main_pump.max_flow``); field: its
            catalogue entry (unit kind, bounds, the unit it is written in).
        now_si, needed_si: its value now and needed (SI).
        method: how the value was found.
    """

    component: str
    limit: str
    parameter: str
    field: ParamField
    now_si: float
    needed_si: float
    method: str = "exact"

    @property
    def change(self) -> float:
        """Relative change, needed / now − 1."""
        return self.needed_si / self.now_si - 1.0

    @property
    def unit(self) -> str:
        """The unit the parameter is written in (``"mm"``)."""
        return self.field.bounds.unit

    def written(self, up: bool = True) -> str:
        """The needed value as a file gives it, rounded up (``"103.9 mm"``)."""
        return written(self.needed_si, self.unit, up)

    def bounded(self) -> Need:
        """The need, its method saying so where the value lies beyond any component."""
        bounds = self.field.bounds
        if bounds.contains(self.needed_si):
            return self
        return dataclasses.replace(self, method=f"beyond any component ({bounds.text()})")

    def to_dict(self) -> dict:
        return {
            "component": self.component,
            "limit": self.limit,
            "parameter": self.parameter,
            "now": written(self.now_si, self.unit, up=False),
            "needed": self.written(),
            "now_si": self.now_si,
            "needed_si": self.needed_si,
            "change": self.change,
            "method": self.method,
        }


def need(
    params: Params,
    component: str,
    limit: str,
    parameter: str,
    now_si: float,
    needed_si: float,
    method: str = "exact",
) -> Need:
    """A :class:`Need` of the parameter at path ``parameter``, its catalogue entry looked up."""
    return Need(component, limit, parameter, params.field(parameter), now_si, needed_si, method)


@dataclass(frozen=True, eq=False)
class OwnPressure:
    """An actuator's own pressure series as a function of its size: what its circuit's valves
    make of it where they change it (:attr:`ActuatorDemand.pressure_of`), else the loaded
    side's pressure of its rod forces (a motor's: its pressure at its present size)."""

    demand: ActuatorDemand

    def __call__(self, model: ActuatorModel) -> np.ndarray:
        if self.demand.pressure_of is not None and isinstance(model, CylinderModel):
            return self.demand.pressure_of(model)
        if isinstance(model, CylinderModel):
            assert self.demand.force is not None
            return model.pressure_of_force(self.demand.force)
        return self.demand.pressure


@dataclass(frozen=True, eq=False)
class FedPressure:
    """A fed actuator's entry in its pump's pressure (its circuit's
    :meth:`~hydrotraj.physics.circuits.Circuit.section_pressure`) as a function of its size,
    at (N,) drives, lever arms (None: a motor) and its (2, N) direction."""

    circuit: Circuit
    drive: np.ndarray
    lever: np.ndarray | None
    direction: np.ndarray

    def __call__(self, model: ActuatorModel) -> np.ndarray:
        return self.circuit.section_pressure(model, self.drive, self.lever, self.direction)


MAX_AREA_RATIO = 5.0
"""The largest piston to annulus area ratio a bore is shrunk to (ISO 7181's largest): the
bore stays at least rod / √(1 − 1/5), 1.118 times the rod."""


def smallest_bore(
    model: CylinderModel,
    pressure: Callable[[CylinderModel], np.ndarray],
    cap_pa: float,
    both_ways: bool = False,
) -> float | None:
    """The smallest bore (m) at which the cylinder's ``pressure`` series (a function of the
    model, e.g. :class:`OwnPressure`) is within ``cap_pa`` at every sample: at least the
    model's own (``both_ways``: at least the bore of :data:`MAX_AREA_RATIO` on its rod, so a
    bore with headroom shrinks); None beyond the largest bore there is.

    The pressure at a given force falls as the bore grows (both areas grow, the rod stays),
    so the bore is found by bisection on the pressure formula to 1e-12 m."""

    def within(bore: float) -> bool:
        size = dataclasses.replace(model.size, bore_m=bore)
        trial = dataclasses.replace(model, size=size)
        return bool(np.max(pressure(trial)) <= cap_pa)

    lo, hi = model.size.bore_m, BORE.high
    if both_ways:
        lo = max(BORE.low, model.size.rod_m / np.sqrt(1.0 - 1.0 / MAX_AREA_RATIO))
    if within(lo):
        return lo
    if not within(hi):
        return None
    while hi - lo > 1e-12:
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if within(mid) else (mid, hi)
    return hi


def within_pressure(
    params: Params,
    model: ActuatorModel,
    pressure: Callable[[ActuatorModel], np.ndarray],
    cap_pa: float,
    limit: str,
    both_ways: bool = False,
) -> list[Need]:
    """The bore or displacement that keeps an actuator's ``pressure`` series (a function of
    its model: :class:`OwnPressure`, :class:`FedPressure`) within ``cap_pa`` (the force it
    must deliver held); [] where it already is. ``both_ways``: the exact size within
    ``cap_pa`` also where it is smaller than now (an actuator with pressure headroom whose
    flow a pump cannot deliver).

    A motor's pressure difference is inversely proportional to its displacement, so the
    displacement is D·Δp_max/cap; a cylinder's bore comes from :func:`smallest_bore`.

    Raises:
        SizingError: no bore up to the largest there is keeps the cylinder within ``cap_pa``.
    """
    name, size = model.name, model.size
    if isinstance(model, MotorModel):
        assert isinstance(size, MotorParams)
        needed = size.displacement_m3 * float(np.max(pressure(model))) / cap_pa
        if needed <= size.displacement_m3 and not (both_ways and needed > 0):
            return []
        path = f"actuators.{name}.displacement"
        return [need(params, name, limit, path, size.displacement_m3, needed)]
    assert isinstance(size, CylinderParams)
    bore = smallest_bore(model, pressure, cap_pa, both_ways)
    if bore is None:
        raise SizingError(
            "--duration",
            f"{name} would need a bore beyond {BORE.show(BORE.high)} to stay within "
            f"{written(cap_pa, 'bar', up=False)}: the target duration is out of reach",
        )
    if bore == size.bore_m or (bore < size.bore_m and not both_ways):
        return []
    method = "exact (bisection on the pressure formula)"
    return [need(params, name, limit, f"actuators.{name}.bore", size.bore_m, bore, method)]
