"""Demand against capacity, instant by instant: the verdict, and the shortest feasible duration.

Every limit is expressed as a utilisation ratio series (N,): demand / capacity, so that a
ratio above 1 is a violation. A :class:`Violation` is a (limit, component) whose ratio exceeds
1 somewhere, with its time spans (crossings interpolated between samples), the worst ratio and
where that happens.

Shortest duration under uniform time scaling (DESIGN.md): stretching a rest-to-rest
trajectory from T0 to k·T0 keeps the path and gives drive = static + dynamic/k², flow/k. Each
force limit is linear in u = 1/k², so its bound on k is closed-form per sample; pump flow gives
k ≥ max Q / Q_max; pump pressure and power (pressure × flow, not monotone in general) are
bracketed on a grid in k and refined by bisection.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

RATIO_TOLERANCE = 1e-9
"""A ratio counts as above 1 only beyond 1 + this: round-off at a limit met exactly is fine."""

GEOMETRIC_LIMITS = ("stroke", "table_range", "joint_limit")
"""Limits of the path itself: no duration changes them."""


@dataclass(frozen=True)
class LimitSeries:
    """One limit of one component over time: ratio (N,) = demand / capacity.

    ``limit`` is one of "actuator_pressure", "pump_flow", "pump_pressure", "pump_power",
    "stroke", "table_range" and "joint_limit".
    """

    limit: str
    component: str
    joint: str | None
    ratio: np.ndarray


@dataclass(frozen=True)
class Violation:
    """A limit exceeded somewhere along the trajectory.

    Attributes:
        spans: [(t_start, t_end)] in s where the ratio is above 1.
        worst_ratio: the largest demand / capacity; t_worst: when (s); sample: its index.
        q_worst: joint positions at t_worst (rad or m), by joint name.
        load_position: (3,) load centre of mass at t_worst, base frame (m).
    """

    limit: str
    component: str
    joint: str | None
    spans: tuple[tuple[float, float], ...]
    worst_ratio: float
    t_worst: float
    sample: int
    q_worst: dict[str, float] = field(default_factory=dict)
    load_position: tuple[float, float, float] = (math.nan, math.nan, math.nan)

    def to_dict(self) -> dict:
        return {
            "limit": self.limit,
            "component": self.component,
            "joint": self.joint,
            "t_start": self.spans[0][0],
            "t_end": self.spans[-1][1],
            "spans": [list(s) for s in self.spans],
            "worst_ratio": _finite_or_none(self.worst_ratio),
            "t_worst": self.t_worst,
            "q_worst": self.q_worst,
            "load_position": list(self.load_position),
        }


@dataclass(frozen=True)
class Margin:
    """The worst utilisation of one (limit, component) over the whole trajectory."""

    limit: str
    component: str
    joint: str | None
    worst_ratio: float
    t_worst: float


@dataclass(frozen=True)
class Verdict:
    """Feasible or not, why, and with what margins.

    Attributes:
        duration_s: total duration of the run (s).
        violations: exceeded limits, worst first.
        margins: every (limit, component), worst first.
        shortest_duration_s: the shortest duration feasible under uniform time scaling of this
            path (s); None when no duration is (path outside strokes or joint limits, or a
            static overload).
        shortest_reason: what sets the shortest duration (or why there is none).
    """

    duration_s: float
    violations: tuple[Violation, ...]
    margins: tuple[Margin, ...]
    shortest_duration_s: float | None = None
    shortest_reason: str = ""

    @property
    def feasible(self) -> bool:
        return not self.violations

    def component_margins(self) -> dict[str, float]:
        """Worst ratio of each component over all its limits."""
        worst: dict[str, float] = {}
        for m in self.margins:
            worst[m.component] = max(worst.get(m.component, -math.inf), m.worst_ratio)
        return worst

    def to_dict(self) -> dict:
        return {
            "duration_s": self.duration_s,
            "feasible": self.feasible,
            "violations": [v.to_dict() for v in self.violations],
            "margins": {k: _finite_or_none(v) for k, v in self.component_margins().items()},
            "limits": [
                {
                    "limit": m.limit,
                    "component": m.component,
                    "joint": m.joint,
                    "worst_ratio": _finite_or_none(m.worst_ratio),
                    "t_worst": m.t_worst,
                }
                for m in self.margins
            ],
            "shortest_duration_s": self.shortest_duration_s,
            "shortest_reason": self.shortest_reason,
        }


def _finite_or_none(value: float) -> float | None:
    return float(value) if math.isfinite(value) else None


def spans_above_one(t: np.ndarray, ratio: np.ndarray) -> tuple[tuple[float, float], ...]:
    """Time spans (s) where ``ratio`` > 1, with the crossings interpolated linearly."""
    above = ratio > 1.0 + RATIO_TOLERANCE
    if not above.any():
        return ()
    edges = np.diff(above.astype(np.int8))
    starts = list(np.flatnonzero(edges == 1) + 1)
    ends = list(np.flatnonzero(edges == -1))
    if above[0]:
        starts.insert(0, 0)
    if above[-1]:
        ends.append(len(t) - 1)
    return tuple(
        (
            _crossing(t, ratio, s - 1, s) if s > 0 else float(t[0]),
            _crossing(t, ratio, e, e + 1) if e < len(t) - 1 else float(t[-1]),
        )
        for s, e in zip(starts, ends, strict=True)
    )


def _crossing(t: np.ndarray, ratio: np.ndarray, i: int, j: int) -> float:
    """Instant between samples i and j where the ratio passes 1 (a sample's own instant when
    within round-off of it)."""
    ri, rj = ratio[i], ratio[j]
    if not (math.isfinite(ri) and math.isfinite(rj)) or ri == rj:
        return float(t[j] if ri <= 1 else t[i])
    crossing = float(t[i] + (1.0 - ri) / (rj - ri) * (t[j] - t[i]))
    for end in (t[i], t[j]):
        if abs(crossing - end) <= 1e-9 * max(1.0, abs(float(t[-1]))):
            return float(end)
    return crossing


def judge(
    duration_s: float, t: np.ndarray, series: list[LimitSeries]
) -> tuple[list[Violation], list[Margin]]:
    """Violations (worst first, without pose details) and margins of every limit series."""
    violations, margins = [], []
    for s in series:
        ratio = np.where(np.isnan(s.ratio), np.inf, s.ratio)
        worst = int(np.argmax(ratio))
        margins.append(Margin(s.limit, s.component, s.joint, float(ratio[worst]), float(t[worst])))
        spans = spans_above_one(t, ratio)
        if spans:
            violations.append(
                Violation(
                    s.limit,
                    s.component,
                    s.joint,
                    spans,
                    float(ratio[worst]),
                    float(t[worst]),
                    worst,
                )
            )
    violations.sort(key=lambda v: -v.worst_ratio)
    margins.sort(key=lambda m: -m.worst_ratio)
    return violations, margins


# --- shortest duration under uniform time scaling ---------------------------------------------


@dataclass(frozen=True)
class ForceLimit:
    """A drive whose generalized force must stay in [low, high] at every sample (N,).

    ``static`` and ``dynamic`` split the demanded force at the reference duration: at scale k,
    force = static + dynamic / k².
    """

    component: str
    static: np.ndarray
    dynamic: np.ndarray
    low: np.ndarray
    high: np.ndarray
    t: np.ndarray
    """(N,) sample instants (s), for messages."""


@dataclass(frozen=True)
class PressureModel:
    """An actuator's pressure at time-scale factor k, per sample (N,).

    Its drive is static + dynamic/k²; ``to_pressure`` maps ``drive · scale`` (a rod force for a
    cylinder, scale = 1/lever; a torque for a motor, scale = 1) to the loaded-side pressure.
    """

    static: np.ndarray
    dynamic: np.ndarray
    scale: np.ndarray
    to_pressure: Callable[[np.ndarray], np.ndarray]

    def pressure(self, u: float | np.ndarray) -> np.ndarray:
        """Pressure (Pa) at u = 1/k²: (N,) for a scalar u, (K, N) for u of shape (K, 1)."""
        with np.errstate(invalid="ignore"):
            return self.to_pressure((self.static + self.dynamic * u) * self.scale)

    def subset(self, mask: np.ndarray) -> PressureModel:
        return PressureModel(
            self.static[mask], self.dynamic[mask], self.scale[mask], self.to_pressure
        )


@dataclass(frozen=True)
class PumpLimit:
    """A pump at the reference duration: its actuators' pressure models and its total flow (N,)."""

    component: str
    flow: np.ndarray
    max_flow: float
    relief_pa: float
    max_power: float
    eta_total: float
    margin_pa: float
    actuators: tuple[PressureModel, ...]

    def subset(self, mask: np.ndarray) -> PumpLimit:
        """The same pump restricted to the samples in ``mask``."""
        return dataclasses.replace(
            self, flow=self.flow[mask], actuators=tuple(a.subset(mask) for a in self.actuators)
        )


def force_scale_bound(limit: ForceLimit) -> tuple[float, str]:
    """Smallest k (≥ 0) for which low ≤ static + dynamic/k² ≤ high at every sample.

    Returns (k, "") or (inf, reason) when even a standstill along the path overloads.
    """
    s, d, lo, hi = limit.static, limit.dynamic, limit.low, limit.high
    undefined = ~(np.isfinite(s) & np.isfinite(d) & np.isfinite(lo) & np.isfinite(hi))
    if np.any(undefined):
        i = int(np.argmax(undefined))
        return math.inf, (
            f"{limit.component} has no defined force at t = {limit.t[i]:.2f} s (lever arm vanishes)"
        )
    if np.any(s > hi) or np.any(s < lo):
        i = int(np.argmax(np.maximum(s - hi, lo - s)))
        return (
            math.inf,
            f"{limit.component} cannot hold the load even at rest (t = {limit.t[i]:.2f} s)",
        )
    with np.errstate(divide="ignore", invalid="ignore"):
        u_max = np.where(d > 0, (hi - s) / d, np.where(d < 0, (lo - s) / d, np.inf))
    u_star = float(np.min(u_max))
    return (0.0 if math.isinf(u_star) else 1.0 / math.sqrt(u_star)), ""


def _pump_within(limit: PumpLimit, k: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(K,) pressure within relief, (K,) input power within maximum, at K scale factors k."""
    k = np.asarray(k, dtype=float)
    u = (1.0 / (k * k))[:, None]
    pressure = np.max([a.pressure(u) for a in limit.actuators], axis=0) + limit.margin_pa  # (K, N)
    power = pressure * limit.flow[None, :] / k[:, None] / limit.eta_total
    tolerance = 1 + 1e-12
    return (
        np.all(pressure <= limit.relief_pa * tolerance, axis=1),
        np.all(power <= limit.max_power * tolerance, axis=1),
    )


def _pump_ok(limit: PumpLimit, k: np.ndarray) -> np.ndarray:
    """(K,) whether pump pressure and input power stay within limits at K scale factors k."""
    pressure_ok, power_ok = _pump_within(limit, k)
    return pressure_ok & power_ok


def _pump_binding(limit: PumpLimit, k: float) -> str:
    """What fails just below k: 'pressure', 'power' or both."""
    pressure_ok, power_ok = _pump_within(limit, [k * (1 - 1e-6)])
    failing = [
        name for name, ok in (("pressure", pressure_ok[0]), ("power", power_ok[0])) if not ok
    ]
    return " and ".join(failing) or "pressure or power"


def _may_fail_beyond(limit: PumpLimit, k_start: float) -> np.ndarray:
    """(N,) samples where pump pressure or power might exceed its limit for some k ≥ k_start.

    A drive force is linear in u = 1/k², and each pressure is a function of the force whose
    maximum over an interval lies at an end; so for u in [0, u_start] a sample's pressure is at
    most its larger end value, and its power at most that times flow / k_start.
    """
    u_start = 1.0 / k_start**2
    highest = np.max(
        [np.maximum(a.pressure(u_start), a.pressure(0.0)) for a in limit.actuators], axis=0
    )
    pressure = highest + limit.margin_pa
    power = pressure * limit.flow / k_start / limit.eta_total
    return (pressure > limit.relief_pa) | (power > limit.max_power)


def pump_scale_bound(limit: PumpLimit, k_start: float, points: int = 256, rounds: int = 5) -> float:
    """Smallest k ≥ k_start beyond which the pump's pressure and input power stay in limits.

    Pressure × flow need not be monotone in k, so the last failing k is bracketed on a
    geometric grid, then the bracket is refined on finer grids (relative width ~ 1e-9); the
    answer is the feasible end of the bracket. inf if no k up to 1e9 works.
    """
    k_start = max(k_start, 1e-6)
    suspect = _may_fail_beyond(limit, k_start)
    if not suspect.any():
        return k_start
    limit = limit.subset(suspect)
    k_hi = max(k_start, 1.0)
    while not _pump_ok(limit, [k_hi])[0]:
        k_hi *= 2.0
        if k_hi > 1e9:
            return math.inf
    lo, hi = k_start, k_hi
    for _ in range(rounds):
        grid = np.geomspace(lo, hi, points)
        failing = np.flatnonzero(~_pump_ok(limit, grid))
        if failing.size == 0:
            return float(lo)
        last = int(failing[-1])
        lo, hi = float(grid[last]), float(grid[last + 1])
        if hi / lo - 1 < 1e-10:
            break
    return hi


def shortest_scale(forces: list[ForceLimit], pumps: list[PumpLimit]) -> tuple[float, str]:
    """Smallest time-scale factor k that makes every force, flow and power limit hold.

    Returns (k, what sets it); k = inf with the reason when no scaling helps.
    """
    k, reason = 0.0, "no limit is active"
    for limit in forces:
        bound, why = force_scale_bound(limit)
        if math.isinf(bound):
            return math.inf, why
        if bound > k:
            k, reason = bound, f"{limit.component} force"
    for pump in pumps:
        bound = float(np.max(pump.flow)) / pump.max_flow
        if bound > k:
            k, reason = bound, f"{pump.component} flow"
    for pump in pumps:
        bound = pump_scale_bound(pump, k)
        if math.isinf(bound):
            return math.inf, f"{pump.component} pressure or power at any speed"
        if bound > k * (1 + 1e-9):
            k, reason = bound, f"{pump.component} {_pump_binding(pump, bound)}"
    return k, reason
