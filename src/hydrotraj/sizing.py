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
from typing import TYPE_CHECKING

from hydrotraj.errors import DomainError
from hydrotraj.evaluation import evaluate
from hydrotraj.limits import limit_name
from hydrotraj.limits.base import Limit
from hydrotraj.limits.needs import Need, SizingError
from hydrotraj.motion.trajectory import Trajectory
from hydrotraj.plant.params import CYLINDER_FIELDS, MASS, Params
from hydrotraj.plant.plant import Plant
from hydrotraj.result import Result
from hydrotraj.units import to_si, written
from hydrotraj.verdict import RATIO_TOLERANCE

if TYPE_CHECKING:
    import pandas

ISO_3320_BORES_MM = (8, 10, 12, 16, 20, 25, 32, 40, 50, 63, 80, 100, 125, 160, 200, 250, 320)
"""Cylinder bores of ISO 3320 (mm)."""
ROUNDS = 8
"""Rounds of the combined proposal at most."""

__all__ = ["Need", "Proposal", "Sizing", "SizingError", "combined_proposal", "needs_of"]


def needs_of(params: Params, result: Result, margin: float = 0.0) -> tuple[list[Need], list[str]]:
    """Per limit over its target (:func:`over_target`: a violation; with a ``margin``, a
    ratio above 1 − margin of a kind sizes change), the parameter values that bring it
    there one at a time (its limit's :meth:`~hydrotraj.limits.base.Limit.needs`); and the
    violations no size removes (strokes, joint ranges, joint speeds), each said why."""
    needs: list[Need] = []
    unresolved: list[str] = []
    for limit in over_target(result, margin):
        found = limit.needs(params, margin)
        if found:
            needs += found
        else:
            why = limit.unresolved or "not a matter of size"
            unresolved.append(f"{limit.component} {limit.title} ({why})")
    return [need.bounded() for need in needs], unresolved


def over_target(result: Result, margin: float = 0.0) -> list[Limit]:
    """The limits of ``result`` above their target, worst first: a ratio above
    1 − ``margin`` for a kind a size changes, above 1 for the others (no size moves a
    stroke or a range away from its end stop, so a margin is not asked of them)."""
    found = []
    for m in result.verdict.limits:
        limit = result.limit(m.limit, m.component)
        assert limit is not None
        target = 1.0 if limit.unresolved else 1.0 - margin
        if not m.worst_ratio <= target * (1.0 + RATIO_TOLERANCE):
            found.append(limit)
    return found


def current_value(params: Params, path: str) -> str:
    """A parameter's value now, as a file writes it (``"100.0 mm"``), by its path."""
    value = params.get(path)
    unit = params.field(path).bounds.unit
    return "none" if value is None else written(value, unit, up=False)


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

    def __repr__(self) -> str:
        changed = ", ".join(f"{k}: {self.now.get(k, '?')} -> {v}" for k, v in self.changes.items())
        return f"<Proposal {changed} (checked in {self.rounds} rounds)>"


def _iso_bore(bore_m: float) -> str:
    """The next ISO 3320 bore, or beyond the series the bore rounded up to 0.1 mm."""
    for size in ISO_3320_BORES_MM:
        if size / 1e3 >= bore_m * (1 - 1e-12):
            return f"{size} mm"
    return written(bore_m, "mm")


def _held_step(
    plant: Plant,
    params: Params,
    result: Result,
    iso: bool,
    margin: float = 0.0,
    both_ways: bool = True,
) -> dict[str, str]:
    """One round of the combined proposal: every limit's change with the pressures held
    (:meth:`~hydrotraj.limits.base.Limit.held`), the largest value of each parameter, as a
    file writes it, in the parameters' order; what changes nothing as written left out.

    The actuators' sizes come first; the limits that supply them (:attr:`Limit.supplies`:
    a pump's flow and power) are asked only once those are settled, so a pump is sized
    for the actuators it will feed. With ``both_ways``, the actuators whose smaller size
    eases a limit over its target (:meth:`Limit.eased_by_smaller`: a pump's flow) get
    their exact size within the pressures, smaller where those leave room."""
    over = over_target(result, margin)
    eased = (
        frozenset(a for limit in over for a in limit.eased_by_smaller())
        if both_ways
        else frozenset()
    )
    for supplies in (False, True):
        largest: dict[str, Need] = {}
        for limit in result.limits:
            if limit.supplies != supplies:
                continue
            for need in limit.held(plant, params, margin, eased):
                known = largest.get(need.parameter)
                if known is None or need.needed_si > known.needed_si:
                    largest[need.parameter] = need
        order = {path: i for i, path in enumerate(params.paths())}
        step = {}
        for path in sorted(largest, key=order.__getitem__):
            need = largest[path]
            bore = need.field is CYLINDER_FIELDS["bore"]
            value = _iso_bore(need.needed_si) if iso and bore else need.written()
            # A size with headroom shrunk by less than the file's rounding stays as it is.
            if not math.isclose(to_si(value, need.field.kind), need.now_si, rel_tol=1e-12):
                step[path] = value
        if step:
            return step
    return {}


def combined_proposal(
    plant: Plant,
    params: Params,
    trajectory: Trajectory,
    iso_bores: bool = False,
    margin: float = 0.0,
    both_ways: bool = True,
) -> Proposal | None:
    """The least change (pressures held) that brings every limit a size changes to a worst
    ratio of 1 − ``margin`` along ``trajectory`` (and the verdict FEASIBLE), verified; None
    when a violation is not a matter of size (a stroke, a joint range or speed).
    ``both_ways``: where a pump's flow is over its target, the actuators it feeds are sized
    exactly within the pressures, smaller where those leave room (less flow); else sizes
    only grow.

    Raises:
        SizingError: a value beyond any component's bounds, or no proposal that passed.
    """
    changes: dict[str, str] = {}
    current = params
    for rounds in range(1, ROUNDS + 1):
        result = evaluate(plant, current, trajectory)
        if result.verdict.feasible and not over_target(result, margin):
            now = {path: current_value(params, path) for path in changes}
            return Proposal(changes, current, result, rounds, now)
        _, unresolved = needs_of(current, result, margin)
        if unresolved:
            return None
        step = _held_step(plant, current, result, iso_bores, margin, both_ways)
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
        named = ", ".join(limit_name(v.limit, v.component) for v in light.violations)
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
        iso_bores, margin, both_ways: how the proposal was sized (:meth:`options`).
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
    margin: float = 0.0
    both_ways: bool = True

    def __repr__(self) -> str:
        """One line: the target, the verdict as it is, the proposal's changes."""
        verdict = "FEASIBLE" if self.result.verdict.feasible else "NOT FEASIBLE"
        changes = (
            "no proposal"
            if self.proposal is None
            else (f"proposal: {', '.join(f'{k} = {v}' for k, v in self.proposal.changes.items())}")
        )
        return f"<Sizing {self.duration_s:g} s, {verdict} as it is; {changes}>"

    def to_pandas(self) -> pandas.DataFrame:
        """One row per parameter a need or the proposal names: the limit it removes, the
        value now and the one needed alone (SI, as written, the change), and the value
        proposed (as written; empty where the proposal leaves it)."""
        import pandas as pd

        proposed = {} if self.proposal is None else dict(self.proposal.changes)
        rows = [
            {**need.to_dict(), "proposed": proposed.get(need.parameter, "")} for need in self.needs
        ]
        named = {need.parameter for need in self.needs}
        now = {} if self.proposal is None else self.proposal.now
        for path, value in proposed.items():
            if path not in named:
                rows.append({"parameter": path, "now": now.get(path, ""), "proposed": value})
        columns = ["component", "limit", "parameter", "now", "needed", "now_si", "needed_si",
                   "change", "method", "proposed"]  # fmt: skip
        return pd.DataFrame(rows, columns=columns)

    def options(self) -> dict:
        """How the proposal was sized: ``{"iso_3320_bores", "margin" (0.1: for a worst
        ratio of 90 %), "both_ways" (sizes may shrink where a pump's flow binds)}``."""
        return {
            "iso_3320_bores": self.iso_bores,
            "margin": self.margin,
            "both_ways": self.both_ways,
        }

    def to_dict(self) -> dict:
        proposal = None
        if self.proposal is not None:
            proposal = {
                "changes": self.proposal.changes,
                "now": self.proposal.now,
                "feasible": self.proposal.result.verdict.feasible,
                "rounds": self.proposal.rounds,
                "worst_ratio": max(m.worst_ratio for m in self.proposal.result.verdict.limits),
                **self.options(),
            }
        return {
            "duration_s": self.duration_s,
            "feasible": self.result.verdict.feasible,
            "options": self.options(),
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
