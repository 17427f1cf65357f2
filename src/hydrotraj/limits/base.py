"""What every limit kind provides, and the closed-form time-scale bound of a force band.

A limit is one kind of capacity of one component (the lift cylinder's pressure, the main
pump's flow), judged along a trajectory. Each kind is one class (one file in this package)
with:

- ``collect(plant, state)``: its instances for a plant state, with their ratio series (N,)
  of demand / capacity, so that above 1 is a violation;
- ``scale_bound(floor)``: under uniform time scaling of these samples by k (rates / k,
  accelerations / k², so drive = static + dynamic / k² and flow / k), the smallest k ≥ floor
  from which the limit holds for every slower k; inf with the reason if none;
- ``demand_text(i)`` and ``capacity_text(i)`` at sample i, in the units engineers read;
- its title, and whether it is geometric (a property of the path that no duration changes).

The verdict, the time scaling and the reports all ask the limit; nothing dispatches on the
kind's name.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from hydrotraj.physics.state import PlantState
from hydrotraj.plant.plant import Plant
from hydrotraj.verdict import RATIO_TOLERANCE


@dataclass(frozen=True)
class ScaleBound:
    """The smallest time-scale factor k that a limit allows, and what sets it (or why inf)."""

    k: float
    reason: str


@dataclass(frozen=True, eq=False)
class Limit(ABC):
    """One capacity of one component along a trajectory (see the module docstring).

    Attributes:
        component: the actuator, pump or joint whose capacity this is.
        joint: the joint it acts on (None for pumps).
        ratio: (N,) demand / capacity at every sample.
    """

    kind: ClassVar[str]
    """The name in JSON and CSV (``actuator_pressure``)."""
    title: ClassVar[str]
    """How people call it (``pressure``)."""
    geometric: ClassVar[bool] = False
    monotone: ClassVar[bool] = True
    """True if ``scale_bound`` ignores its floor (the limit holds for every k beyond one)."""

    component: str
    joint: str | None
    ratio: np.ndarray

    @classmethod
    @abstractmethod
    def collect(cls, plant: Plant, state: PlantState) -> list[Limit]:
        """This kind's limits for every component that has one."""

    @abstractmethod
    def scale_bound(self, floor: float) -> ScaleBound:
        """Smallest k ≥ ``floor`` from which this limit holds on these samples stretched by k."""

    @abstractmethod
    def demand_text(self, sample: int) -> str:
        """The demand at a sample, in display units."""

    @abstractmethod
    def capacity_text(self, sample: int) -> str:
        """The capacity it is compared with at a sample, in display units."""


class GeometricLimit(Limit):
    """A limit of the path itself: held at every duration or at none."""

    geometric: ClassVar[bool] = True

    def scale_bound(self, floor: float) -> ScaleBound:
        if float(np.max(np.where(np.isnan(self.ratio), np.inf, self.ratio))) > 1 + RATIO_TOLERANCE:
            return ScaleBound(
                math.inf, f"the path leaves the {self.title} of {self.component} at any speed"
            )
        return ScaleBound(0.0, "")


def drive_split(state: PlantState, column: int) -> tuple[np.ndarray, np.ndarray]:
    """(static, dynamic) (N,) parts of the drive of q_ind column ``column``: at time scale k
    the drive is static + dynamic / k²."""
    static = state.dynamics.drive_static[:, column]
    return static, state.dynamics.drive[:, column] - static


def force_scale_bound(
    component: str,
    t: np.ndarray,
    static: np.ndarray,
    dynamic: np.ndarray,
    low: np.ndarray,
    high: np.ndarray,
) -> ScaleBound:
    """Smallest k (≥ 0) for which low ≤ static + dynamic/k² ≤ high at every sample (N,).

    The force is linear in u = 1/k², so each sample bounds u from above in closed form and
    every slower k stays within the band. inf with the reason when even a standstill along
    the path overloads, or the force is undefined (a lever arm through zero).
    """
    empty = low > high
    if np.any(empty):
        i = int(np.argmax(empty))
        return ScaleBound(math.inf, f"{component} can deliver no force at all (t = {t[i]:.2f} s)")
    undefined = ~(np.isfinite(static) & np.isfinite(dynamic) & np.isfinite(low) & np.isfinite(high))
    if np.any(undefined):
        i = int(np.argmax(undefined))
        return ScaleBound(
            math.inf, f"{component} has no defined force at t = {t[i]:.2f} s (lever arm vanishes)"
        )
    if np.any(static > high) or np.any(static < low):
        i = int(np.argmax(np.maximum(static - high, low - static)))
        if low[i] == 0.0 == high[i]:
            return ScaleBound(
                math.inf,
                f"{component} passes a dead point (its lever arm through zero) at "
                f"t = {t[i]:.2f} s, where it delivers no torque at any pressure",
            )
        return ScaleBound(
            math.inf, f"{component} cannot hold the load even at rest (t = {t[i]:.2f} s)"
        )
    with np.errstate(divide="ignore", invalid="ignore"):
        u_max = np.where(
            dynamic > 0,
            (high - static) / dynamic,
            np.where(dynamic < 0, (low - static) / dynamic, np.inf),
        )
    i = int(np.argmin(u_max))
    u_star = float(u_max[i])
    if u_star <= 0.0:
        return ScaleBound(math.inf, f"{component} is at its limit even at rest (t = {t[i]:.2f} s)")
    return ScaleBound(0.0 if math.isinf(u_star) else 1.0 / math.sqrt(u_star), "")
