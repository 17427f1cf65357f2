"""What every limit kind provides, and the closed-form time-scale bound of a force band.

A limit is one kind of capacity of one component (the lift cylinder's pressure, the main
pump's flow), judged along a trajectory. Each kind is one class (one file in this package)
that owns everything about it:

- **the verdict**: ``collect(plant, state)``, its instances for a plant state, with their
  ratio series (N,) of demand / capacity, so that above 1 is a violation;
- **uniform time scaling**: ``scale_bound(floor)``: under uniform time scaling of these
  samples by k (rates / k, accelerations / k², so drive = static + dynamic / k² and flow /
  k), the smallest k ≥ floor from which the limit holds for every slower k; inf with the
  reason if none;
- **the time-optimal solver**: ``speed_limit(along)`` and ``path_constraints(along)``, its
  constraints on (s̈, ṡ²) at the points of a path (:mod:`hydrotraj.limits.path`: drive bands,
  a bound on ṡ², rows), and ``linearised`` where they are linearised at a profile;
- **sizing**: ``needs(params)``, the value of each parameter that alone removes a violation,
  exact, and ``held(plant, params)``, what the combined proposal changes with the system's
  pressures held (:mod:`hydrotraj.limits.needs`); ``unresolved``, why no size removes a
  violation of a kind that no parameter changes;
- **the load chart**: ``static_load(per_kg, mass_kg)``, the largest load mass it allows at
  each sample taken as a pose at rest (the drive at rest is linear in the load's mass);
- **the reports**: ``demand_text(i)`` and ``capacity_text(i)`` at sample i, in the units
  engineers read; its title, and whether it is geometric (a property of the path that no
  duration changes); a geometric limit also says how far the path is from its nearer end
  stop (``stop_distance``, ``stop_text``), the words engineers use for a stroke or a range.

The verdict, the time scaling, the time-optimal solver, sizing and the reports iterate
:data:`~hydrotraj.limits.LIMIT_KINDS` and ask the limit; nothing dispatches on the kind's
name, and a new kind is one new file.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from hydrotraj.limits.needs import Need
from hydrotraj.limits.path import AlongPath, PathConstraints
from hydrotraj.physics.state import PlantState
from hydrotraj.plant.params import Params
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
    """How people call it after the component's name (``pressure``: ``lift_cylinder
    pressure``, ``main_pump pressure``): the one name of the limit in every output
    (:func:`~hydrotraj.limits.limit_name`), the scaling bound's reason too."""
    geometric: ClassVar[bool] = False
    monotone: ClassVar[bool] = True
    """True if ``scale_bound`` ignores its floor (the limit holds for every k beyond one)."""
    unresolved: ClassVar[str] = ""
    """Why no size of pump, cylinder or motor removes a violation of this kind (a stroke, a
    design speed); empty where :meth:`needs` says which size does."""
    supplies: ClassVar[bool] = False
    """True for a kind whose :meth:`held` change supplies what the actuators demand (a
    pump's flow, its power): the combined proposal settles the actuators' sizes first."""
    pointwise: ClassVar[bool] = True
    """True if a sample's ratio depends on that sample alone; False for a kind that looks at
    a motion's neighbouring samples (an obstacle passed between them), which is not judged
    at unrelated positions (the planner's sub-grid, a load chart's grid)."""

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

    @classmethod
    def speed_limit(cls, along: AlongPath) -> np.ndarray | None:
        """(G,) the largest ṡ² (solver units) this kind allows at each point of a path, from
        the path's motion alone; None where it bounds no speed."""
        return None

    @classmethod
    def path_constraints(cls, along: AlongPath) -> PathConstraints:
        """This kind's drive bands and rows on (s̈, ṡ²) at the points of a path (solver
        units; needs ``along.dynamics``). A kind that depends on nothing the path speed
        changes (a stroke, a range) has none: no duration helps it, the verdict judges it."""
        return PathConstraints()

    @classmethod
    def linearised(cls, plant: Plant, params: Params) -> bool:
        """True where this kind's constraints along a path are not linear in (s̈, ṡ²): it is
        then asked for them only with ``along.linearised_at``, linearised there, and the
        solver solves again at each new profile until the duration settles."""
        return False

    def needs(self, params: Params, margin: float = 0.0) -> list[Need]:
        """Per parameter that changes this limit, the value that alone brings its worst
        ratio to 1 − ``margin`` (0: removes its violation), everything else held (exact);
        [] where no size does (:attr:`unresolved` says why)."""
        return []

    def held(
        self,
        plant: Plant,
        params: Params,
        margin: float = 0.0,
        both_ways: frozenset[str] = frozenset(),
    ) -> list[Need]:
        """What the combined proposal changes for this limit with the hydraulic system's
        pressures held (relief valves and margins are ratings), for a worst ratio of
        1 − ``margin``: the smallest bore or displacement within a pressure, the flow or
        power a pump must deliver; [] where nothing needs to change. The actuators in
        ``both_ways`` get their exact size also where it is smaller than now."""
        return []

    def over(self, margin: float = 0.0) -> bool:
        """Whether the worst ratio is above 1 − ``margin`` (1: a violation; round-off at a
        ratio met exactly is not)."""
        return float(np.max(self.ratio)) > (1.0 - margin) * (1.0 + RATIO_TOLERANCE)

    def eased_by_smaller(self) -> tuple[str, ...]:
        """The actuators a smaller bore or displacement of which lowers this limit's demand
        (a pump's flow: the flows of what it feeds); () where none does. Where such a limit
        is exceeded, the combined proposal sizes them both ways."""
        return ()

    def static_load(self, per_kg: np.ndarray, mass_kg: float) -> np.ndarray | None:
        """(N,) the largest load mass (kg) at which this limit holds at each of its samples
        taken as a pose at rest, or None for a kind no load at rest bounds (flows, speeds;
        a geometric kind holds at a pose or not, whatever the load).

        At rest the drive is linear in the load's mass: at mass m it is
        ``drive_static + (m − mass_kg) · per_kg`` with ``mass_kg`` the load of this limit's
        state and ``per_kg`` (N, n_ind) the drive per kg of load (N·m/kg, N/kg). inf where the
        load does not bound it, −inf where not even no load holds (see :func:`band_load`).
        """
        return None


@dataclass(frozen=True)
class StopDistance:
    """How far a geometric limit is from its nearer end stop at one sample.

    Attributes:
        distance: signed, SI (m; rad for a revolute joint's range), negative beyond the stop.
        unit: the SI unit of ``distance``: ``"m"`` or ``"rad"``.
        end: which end stop is nearer (``"retracted"``, ``"extended"``, ``"lower"``,
            ``"upper"``, ``"table's lower"``, ``"table's upper"``).
        text: for people, e.g. ``"41.0 mm to the retracted end"``,
            ``"12.3 mm beyond the extended end"``, ``"5.0° to the upper end"``.
    """

    distance: float
    unit: str
    end: str
    text: str

    def to_dict(self) -> dict:
        return {"distance": self.distance, "unit": self.unit, "end": self.end, "text": self.text}


def stop_amount(quantity: str, distance: float) -> str:
    """``"41.0 mm"`` or ``"5.0°"``: a distance's magnitude (SI: m, or rad when ``quantity`` is
    ``"revolute"``) in the unit read at an end stop: millimetres, or degrees for a revolute
    joint (metres would show a few millimetres to the stop as 0.00 m)."""
    if quantity == "revolute":
        return f"{math.degrees(abs(distance)):.1f}°"
    return f"{abs(distance) * 1e3:.1f} mm"


class GeometricLimit(Limit):
    """A limit of the path itself: held at every duration or at none.

    Each is a position between two end stops, so beside its ratio it says how far it is from
    the nearer one (:meth:`stop_distance`, :meth:`stop_text`).
    """

    geometric: ClassVar[bool] = True

    @property
    @abstractmethod
    def stop_quantity(self) -> str:
        """``"revolute"`` if the distance to the end stops is an angle (rad), else
        ``"prismatic"`` (a length, m)."""

    @abstractmethod
    def stop_distance(self, sample: int) -> tuple[float, str]:
        """(distance, end) at a sample: the signed distance to the nearer end stop, SI (m, or
        rad when :attr:`stop_quantity` is revolute), negative beyond it; which end that is
        (``"retracted"``, ``"upper"``; see :class:`StopDistance`)."""

    def stop_text(self, sample: int) -> str:
        """``"41.0 mm to the retracted end"``, ``"12.3 mm beyond the extended end"``,
        ``"5.0° to the upper end"``: the nearer end stop at a sample, in words."""
        distance, end = self.stop_distance(sample)
        if not math.isfinite(distance):
            return "undefined"
        where = "beyond" if distance < 0 else "to"
        return f"{stop_amount(self.stop_quantity, distance)} {where} the {end} end"

    def stop(self, sample: int) -> StopDistance:
        """Everything :meth:`stop_distance` and :meth:`stop_text` say, as one value."""
        distance, end = self.stop_distance(sample)
        unit = "rad" if self.stop_quantity == "revolute" else "m"
        return StopDistance(float(distance), unit, end, self.stop_text(sample))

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
    # An infinite side of the band is no bound there (a load-sensing section's band is
    # one-sided); a NaN one is a force that is not defined.
    undefined = ~(np.isfinite(static) & np.isfinite(dynamic) & ~np.isnan(low) & ~np.isnan(high))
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


def band_load(
    no_load: np.ndarray, per_kg: np.ndarray, low: np.ndarray, high: np.ndarray
) -> np.ndarray:
    """(N,) the largest mass m ≥ 0 (kg) for which low ≤ no_load + m · per_kg ≤ high, each
    (N,) in N·m or N (and N·m/kg, N/kg).

    The drive at rest is linear in the load's mass, so each edge of the band bounds m in
    closed form: the edge the load pushes the drive towards. inf where the load does not
    move the drive (or moves it towards an unbounded edge); −inf where not even no load
    is within the band, or the band is empty or undefined (a lever arm through zero).
    """
    with np.errstate(divide="ignore", invalid="ignore"):
        mass = np.where(
            per_kg > 0,
            (high - no_load) / per_kg,
            np.where(per_kg < 0, (low - no_load) / per_kg, np.inf),
        )
    inside = np.isfinite(no_load) & (no_load >= low) & (no_load <= high)
    return np.where(inside, np.maximum(np.nan_to_num(mass, nan=np.inf), 0.0), -np.inf)


def nearer_stop(
    value: float, lower: float, upper: float, ends: tuple[str, str]
) -> tuple[float, str]:
    """(value − lower, ends[0]) or (upper − value, ends[1]), whichever distance is smaller:
    the signed distance (negative beyond it) to the nearer of two end stops, in the value's
    unit. A value exactly in the middle is said against the upper end."""
    to_lower, to_upper = value - lower, upper - value
    return (to_lower, ends[0]) if to_lower < to_upper else (to_upper, ends[1])
