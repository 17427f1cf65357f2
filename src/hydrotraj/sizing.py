"""Sizing advice: what would make the task feasible in a target duration.

For the task's profile over the target duration:

- **per violation**, the value of its component's own parameter that just removes it with
  everything else held (:func:`needs_of`): a pump's maximum flow (or displacement) is the
  largest demanded flow, its maximum power the largest demanded power, its relief pressure
  the largest pump pressure; a cylinder's or motor's relief pressure its largest pressure, a
  motor's displacement D·Δp_max/p_relief (Δp ∝ 1/D), a cylinder's bore the smallest at which
  its pressure at every sample is within relief (the rod force does not depend on the bore,
  so this is the pressure formula solved for the bore by bisection, not a search over
  evaluations). All exact.
- **one combined proposal** (:func:`combined_proposal`): the pressures of the hydraulic
  system are held at their ratings (relief valves, load-sensing margins), each actuator gets
  the smallest bore or displacement that keeps it within its relief and its pump's relief
  minus the margin, then each pump the smallest maximum flow and power that deliver the
  resulting demand (a larger bore needs more flow). Every value is rounded up to what a file
  says (0.1 mm, 0.1 bar, 0.1 L/min, 0.1 kW, 0.01 cm³/rev; bores optionally to the next
  ISO 3320 size) and the proposal is evaluated again until the verdict is FEASIBLE: it is the
  least change, component by component, with the pressures held.
- **the machine as it is**: the largest load mass it carries in that time (bisection over full
  evaluations up to the files' 1 000 t: the verdict is monotone in the mass for these
  machines, and the answer, shown rounded down, is checked to pass and 0.5 % more to fail in
  the tests), and the shortest duration of the task's own load (uniformly scaled, and
  time-optimal).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from hydrotraj.errors import DomainError
from hydrotraj.evaluation import evaluate
from hydrotraj.limits import Limit
from hydrotraj.motion.trajectory import Trajectory
from hydrotraj.physics.actuators import CylinderModel, MotorModel
from hydrotraj.plant.params import BORE, DISPLACEMENT, FLOW, MASS, POWER, PRESSURE, Params
from hydrotraj.plant.plant import Plant
from hydrotraj.result import Result

ISO_3320_BORES_MM = (8, 10, 12, 16, 20, 25, 32, 40, 50, 63, 80, 100, 125, 160, 200, 250, 320)
"""Cylinder bores of ISO 3320 (mm)."""
ROUNDS = 8
"""Rounds of the combined proposal at most."""
UNITS = {
    "length": ("mm", 1e3, 1),
    "pressure": ("bar", 1e-5, 1),
    "flow": ("L/min", 6e4, 1),
    "power": ("kW", 1e-3, 1),
    "displacement": ("cm3/rev", 1e6, 2),
}
"""How a proposed value is written: unit, SI -> unit factor, decimals (rounded up)."""


class SizingError(DomainError):
    """A target no parameter of the list can reach (a value beyond any component)."""


@dataclass(frozen=True)
class Need:
    """The value of one parameter that removes one violation with everything else held.

    Attributes:
        component, limit: the exceeded limit (its kind, ``pump_flow``) and whose it is.
        parameter: the parameter's path (``pumps.main_pump.max_flow``).
        kind: its unit kind (``flow``); now_si, needed_si: its value now and needed (SI).
        method: how the value was found.
    """

    component: str
    limit: str
    parameter: str
    kind: str
    now_si: float
    needed_si: float
    method: str = "exact"

    @property
    def change(self) -> float:
        """Relative change, needed / now − 1."""
        return self.needed_si / self.now_si - 1.0

    def to_dict(self) -> dict:
        return {
            "component": self.component,
            "limit": self.limit,
            "parameter": self.parameter,
            "now": written(self.kind, self.now_si, up=False),
            "needed": written(self.kind, self.needed_si),
            "now_si": self.now_si,
            "needed_si": self.needed_si,
            "change": self.change,
            "method": self.method,
        }


def written(kind: str, value_si: float, up: bool = True) -> str:
    """A value as a file gives it (``"125.3 mm"``), rounded up (or to nearest) to the unit's
    decimals."""
    unit, factor, decimals = UNITS[kind]
    scaled = value_si * factor * 10**decimals
    number = (math.ceil(scaled - 1e-9) if up else round(scaled)) / 10**decimals
    return f"{number:.{decimals}f} {unit}"


def _pump_needs(params: Params, limit: Limit) -> list[Need]:
    pump = params.pump(limit.component)
    demand = limit.demand  # type: ignore[attr-defined]
    name = f"pumps.{pump.name}"
    if limit.kind == "pump_flow":
        flow = float(np.max(demand.flow))
        if pump.max_flow_m3s is not None:
            return [
                Need(pump.name, limit.kind, f"{name}.max_flow", "flow", pump.max_flow_m3s, flow)
            ]
        assert pump.displacement_m3 is not None
        needed = pump.displacement_m3 * flow / pump.capacity_flow_m3s
        return [
            Need(
                pump.name,
                limit.kind,
                f"{name}.displacement",
                "displacement",
                pump.displacement_m3,
                needed,
            )
        ]
    if limit.kind == "pump_power":
        assert pump.max_power_w is not None
        power = float(np.max(demand.power))
        return [Need(pump.name, limit.kind, f"{name}.max_power", "power", pump.max_power_w, power)]
    pressure = float(np.max(demand.pressure))
    return [
        Need(
            pump.name, limit.kind, f"{name}.relief_pressure", "pressure", pump.p_relief_pa, pressure
        )
    ]


def smallest_bore(model: CylinderModel, force: np.ndarray, cap_pa: float) -> float | None:
    """The smallest bore (m) ≥ the model's at which one cylinder's pressure for the (N,) rod
    forces is within ``cap_pa`` at every sample; None beyond the largest bore there is.

    The pressure at a given force falls as the bore grows (both areas grow, the rod stays),
    so the bore is found by bisection on the pressure formula to 1e-12 m."""

    def within(bore: float) -> bool:
        size = dataclasses.replace(model.size, bore_m=bore)
        trial = dataclasses.replace(model, size=size)
        return bool(np.max(trial.pressure_of_force(force)) <= cap_pa)

    lo, hi = model.size.bore_m, BORE.high
    if within(lo):
        return lo
    if not within(hi):
        return None
    while hi - lo > 1e-12:
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if within(mid) else (mid, hi)
    return hi


def _actuator_needs(limit: Limit) -> list[Need]:
    model, demand = limit.model, limit.demand  # type: ignore[attr-defined]
    name = f"actuators.{model.name}"
    pressure = float(np.max(demand.pressure))
    needs = [
        Need(
            model.name,
            limit.kind,
            f"{name}.relief_pressure",
            "pressure",
            model.p_relief_pa,
            pressure,
        )
    ]
    if isinstance(model, MotorModel):
        displacement = model.size.displacement_m3 * pressure / model.p_relief_pa
        needs.append(
            Need(
                model.name,
                limit.kind,
                f"{name}.displacement",
                "displacement",
                model.size.displacement_m3,
                displacement,
            )
        )
    elif isinstance(model, CylinderModel) and demand.force is not None:
        bore = smallest_bore(model, demand.force, model.p_relief_pa)
        if bore is not None:
            needs.append(
                Need(
                    model.name,
                    limit.kind,
                    f"{name}.bore",
                    "length",
                    model.size.bore_m,
                    bore,
                    "exact (bisection on the pressure formula)",
                )
            )
    return needs


UNRESOLVED_WHY = {
    "stroke": "the path leaves the cylinder's stroke at any speed",
    "table_range": "the path leaves the cylinder's length table at any speed",
    "joint_limit": "the path leaves the joint's range at any speed",
    "joint_speed": "a joint's speed limit of the design, which only a longer duration meets",
}
"""Why a violation of each kind is not a matter of pump, cylinder or motor size."""


def needs_of(params: Params, result: Result) -> tuple[list[Need], list[str]]:
    """Per violation of ``result``, the parameter values that remove it one at a time; and
    the violations no size removes (strokes, joint ranges, joint speeds), each said why."""
    needs: list[Need] = []
    unresolved: list[str] = []
    for violation in result.verdict.violations:
        limit = result.limit(violation.limit, violation.component)
        assert limit is not None
        if limit.kind in ("pump_flow", "pump_power", "pump_pressure"):
            needs += _pump_needs(params, limit)
        elif limit.kind == "actuator_pressure":
            needs += _actuator_needs(limit)
        else:
            why = UNRESOLVED_WHY.get(limit.kind, "not a matter of size")
            unresolved.append(f"{violation.component} {limit.title} ({why})")
    return [_bounded(need) for need in needs], unresolved


PARAMETER_BOUNDS = {
    "max_flow": FLOW,
    "max_power": POWER,
    "relief_pressure": PRESSURE,
    "displacement": DISPLACEMENT,
    "bore": BORE,
}


def _bounded(need: Need) -> Need:
    """The need, its method saying so where the value lies beyond any component."""
    bounds = PARAMETER_BOUNDS.get(need.parameter.rsplit(".", 1)[-1])
    if bounds is None or bounds.contains(need.needed_si):
        return need
    return dataclasses.replace(need, method=f"beyond any component ({bounds.text()})")


def current_value(params: Params, path: str) -> str:
    """A parameter's value now, as a file writes it (``"100.0 mm"``), by its path."""
    group, name, field = path.split(".")
    component = params.actuator(name) if group == "actuators" else params.pump(name)
    attribute, kind = {
        "bore": ("bore_m", "length"),
        "displacement": ("displacement_m3", "displacement"),
        "max_flow": ("capacity_flow_m3s", "flow"),
        "max_power": ("max_power_w", "power"),
        "relief_pressure": ("p_relief_pa", "pressure"),
    }[field]
    value = getattr(component, attribute)
    return "none" if value is None else written(kind, value, up=False)


@dataclass(frozen=True, eq=False)
class Proposal:
    """A combined change that makes the verdict FEASIBLE, verified by a full evaluation.

    Attributes:
        changes: parameter path -> the value as written (``"125.3 mm"``); now: its value
            before, as written.
        params: the parameters with the changes; result: their evaluation (FEASIBLE).
        rounds: proposals evaluated.
    """

    changes: dict[str, str]
    params: Params
    result: Result
    rounds: int
    now: dict[str, str] = dataclasses.field(default_factory=dict)


def _cap_pa(plant: Plant, params: Params, model) -> float:
    """The pressure an actuator may reach: its relief, and its pump's relief minus margin."""
    pump = plant.pump_of(model.name)
    if pump is None:
        return model.p_relief_pa
    p = params.pump(pump.name)
    return min(model.p_relief_pa, p.p_relief_pa - p.margin_pa)


def _iso_bore(bore_m: float) -> str:
    """The next ISO 3320 bore, or beyond the series the bore rounded up to 0.1 mm."""
    for size in ISO_3320_BORES_MM:
        if size / 1e3 >= bore_m * (1 - 1e-12):
            return f"{size} mm"
    return written("length", bore_m)


def _actuator_change(
    plant: Plant, params: Params, result: Result, name: str, iso: bool
) -> tuple[str, str] | None:
    """The bore or displacement that keeps actuator ``name`` within its pressure cap."""
    model = next(m for m in result.state.models if m.name == name)
    demand = result.state.actuators[name]
    cap = _cap_pa(plant, params, model)
    if isinstance(model, MotorModel):
        needed = model.size.displacement_m3 * float(np.max(demand.pressure)) / cap
        if needed <= model.size.displacement_m3:
            return None
        return f"actuators.{name}.displacement", written("displacement", needed)
    assert demand.force is not None
    bore = smallest_bore(model, demand.force, cap)
    if bore is None:
        raise SizingError(
            "--duration",
            f"{name} would need a bore beyond {BORE.show(BORE.high)} to stay within "
            f"{written('pressure', cap, up=False)}: the target duration is out of reach",
        )
    if bore <= model.size.bore_m:
        return None
    if iso:
        return f"actuators.{name}.bore", _iso_bore(bore)
    return f"actuators.{name}.bore", written("length", bore)


def combined_proposal(
    plant: Plant, params: Params, trajectory: Trajectory, iso_bores: bool = False
) -> Proposal | None:
    """The least change (pressures held) that makes ``trajectory`` FEASIBLE, verified; None
    when a violation is not a matter of size (a stroke, a joint range or speed).

    Raises:
        SizingError: a value beyond any component's bounds, or no proposal that passed.
    """
    changes: dict[str, str] = {}
    current = params
    for rounds in range(1, ROUNDS + 1):
        result = evaluate(plant, current, trajectory)
        if result.verdict.feasible:
            now = {path: current_value(params, path) for path in changes}
            return Proposal(changes, current, result, rounds, now)
        _, unresolved = needs_of(current, result)
        if unresolved:
            return None
        step: dict[str, str] = {}
        for model in result.state.models:
            change = _actuator_change(plant, current, result, model.name, iso_bores)
            if change is not None:
                step[change[0]] = change[1]
        for layout in plant.pumps:
            limit_flow = result.limit("pump_flow", layout.name)
            limit_power = result.limit("pump_power", layout.name)
            for limit in (limit_flow, limit_power):
                if limit is not None and float(np.max(limit.ratio)) > 1.0:
                    for need in _pump_needs(current, limit):
                        step[need.parameter] = written(need.kind, need.needed_si)
        if not step:
            raise SizingError(
                "--duration", "the proposal leaves a violation that no size it changes removes"
            )
        changes |= step
        current = _replaced(current, step)
    raise SizingError("--duration", f"no combined proposal passed its check in {ROUNDS} rounds")


def _replaced(params: Params, changes: dict[str, str]) -> Params:
    for path, value in changes.items():
        try:
            params.replace(path, value)
        except DomainError as err:
            raise SizingError(
                "--duration",
                f"the target duration would need {path} = {value}, beyond any component "
                f"({err.problem})",
            ) from None
    return params.replace_many(changes)


def with_load_mass(params: Params, mass_kg: float) -> Params:
    """The parameters with the load's mass changed, its centre of mass and its inertia per
    kg held (a box load's inertia follows from its mass anyway)."""
    load = params.load
    assert load is not None
    scale = mass_kg / load.mass_kg
    inertia = None if load.inertia_kgm2 is None else tuple(i * scale for i in load.inertia_kgm2)
    return dataclasses.replace(
        params, load=dataclasses.replace(load, mass_kg=mass_kg, inertia_kgm2=inertia)
    )


LIGHTEST_LOAD_KG = 1e-3
"""The lightest load :func:`largest_load` tries (1 g): lighter is no load at all."""
AT_THE_CAP = f"every load up to {MASS.show(MASS.high)}, the heaviest a file may give"
""":func:`largest_load`'s reason when the machine carries the heaviest load there is."""


def largest_load(
    plant: Plant, params: Params, trajectory: Trajectory, tolerance: float = 1e-4
) -> tuple[float | None, str]:
    """The largest load mass (kg) the machine carries along ``trajectory`` feasibly, by
    bisection over full evaluations to ``tolerance`` (relative), up to the mass bound of the
    files (:data:`~hydrotraj.plant.params.MASS`, 1 000 t).

    Returns a mass that passed its evaluation (never one between the bracket's ends) and a
    reason: "" for a limit found; :data:`AT_THE_CAP` with the cap itself when even the
    heaviest load a file may give passes; None and what is exceeded if not even 1 g passes.
    """
    assert params.load is not None

    def verdict(mass: float):
        return evaluate(plant, with_load_mass(params, mass), trajectory).verdict

    light = verdict(LIGHTEST_LOAD_KG)
    if not light.feasible:
        named = ", ".join(f"{v.component} {v.limit.replace('_', ' ')}" for v in light.violations)
        return None, f"none: even with a 1 g load it exceeds {named}"
    # Double from the task's own load (usually near the answer) up to the cap, then bisect
    # between the last mass that passed and the first that did not.
    lo, hi = LIGHTEST_LOAD_KG, min(max(params.load.mass_kg, 2 * LIGHTEST_LOAD_KG), MASS.high)
    while verdict(hi).feasible:
        if hi >= MASS.high:
            return MASS.high, AT_THE_CAP
        lo, hi = hi, min(hi * 2.0, MASS.high)
    while hi - lo > tolerance * hi:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if verdict(mid).feasible else (lo, mid)
    return lo, ""


def load_written(mass_kg: float) -> str:
    """A largest load as a file gives it, rounded DOWN (``"557.7 kg"`` for 557.761 kg), so
    the value shown, typed back as the load's mass, is no heavier than the one that passed:
    to 0.1 kg, below 1 kg to three significant digits."""
    decimals = 1 if mass_kg >= 1.0 else 2 - math.floor(math.log10(mass_kg))
    scale = 10**decimals
    units = math.floor(mass_kg * scale)
    if units / scale > mass_kg:  # the product rounded up to a whole number
        units -= 1
    return f"{units / scale:.{decimals}f} kg"


@dataclass(frozen=True, eq=False)
class Sizing:
    """What the target duration needs, and what the machine as it is can do.

    Attributes:
        duration_s: the target; result: the task's profile over it, as the machine is.
        needs: per violation, the parameter values that remove it one at a time.
        proposal: the combined change, verified (None if already FEASIBLE, or if a
            violation is not a matter of size: ``unresolved`` says which).
        largest_load_kg: the heaviest load carried in the target duration (None: none),
            with ``load_reason``; shortest_s: the task's load uniformly scaled (s);
            optimal_s: its time-optimal duration (s).
    """

    duration_s: float
    result: Result
    needs: tuple[Need, ...]
    proposal: Proposal | None
    largest_load_kg: float | None
    load_reason: str
    load_kg: float | None
    shortest_s: float | None
    optimal_s: float | None
    iso_bores: bool = False
    unresolved: tuple[str, ...] = ()

    def to_dict(self) -> dict:
        proposal = None
        if self.proposal is not None:
            proposal = {
                "changes": self.proposal.changes,
                "now": self.proposal.now,
                "feasible": self.proposal.result.verdict.feasible,
                "rounds": self.proposal.rounds,
                "worst_ratio": max(m.worst_ratio for m in self.proposal.result.verdict.margins),
                "iso_3320_bores": self.iso_bores,
            }
        return {
            "duration_s": self.duration_s,
            "feasible": self.result.verdict.feasible,
            "needs": [need.to_dict() for need in self.needs],
            "unresolved": list(self.unresolved),
            "proposal": proposal,
            "as_it_is": {
                "load_kg": self.load_kg,
                "largest_load_kg": self.largest_load_kg,
                "largest_load": (
                    None if self.largest_load_kg is None else load_written(self.largest_load_kg)
                ),
                "largest_load_reason": self.load_reason,
                "shortest_duration_s": self.shortest_s,
                "time_optimal_duration_s": self.optimal_s,
            },
        }
