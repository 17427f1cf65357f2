"""A limit kind written here, in the tests only: a cap on every cylinder's rod speed (seals
and end cushions have one). Added to ``LIMIT_KINDS`` and nothing else changed, the verdict,
the uniform time scaling, the time-optimal solver, sizing and the reports all honour it:
everything about a kind lives in its class.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np
import pytest
from rich.console import Console

from hydrotraj import api, limits
from hydrotraj.case import Case
from hydrotraj.limits import Limit, ScaleBound
from hydrotraj.limits.path import NO_BOUND, AlongPath
from hydrotraj.physics.state import PlantState
from hydrotraj.plant.plant import Plant
from hydrotraj.report.terminal import run_view, sizing_view

MAX_ROD_SPEED = 0.14
"""m/s: in 10 s the example's lift cylinder moves at up to 0.165 m/s, its jib cylinder at
0.125 m/s."""
DURATION = 10.0


@dataclass(frozen=True, eq=False)
class CylinderSpeed(Limit):
    """ratio = |rod speed| / MAX_ROD_SPEED (N,) for every cylinder; speeds scale as 1/k; along
    a path the rod speed is |r(q) q'(s)| ṡ."""

    kind: ClassVar[str] = "cylinder_speed"
    title: ClassVar[str] = "rod speed"
    unresolved: ClassVar[str] = "a seal's speed limit, which only a longer duration meets"

    speed: np.ndarray

    @classmethod
    def collect(cls, plant: Plant, state: PlantState) -> list[Limit]:
        found: list[Limit] = []
        for model in state.models:
            lever = state.actuators[model.name].lever
            if lever is None:
                continue
            speed = np.abs(lever * state.trajectory.qd[:, model.layout.column])
            found.append(cls(model.name, model.layout.joint, speed / MAX_ROD_SPEED, speed))
        return found

    def scale_bound(self, floor: float) -> ScaleBound:
        return ScaleBound(float(np.max(self.speed)) / MAX_ROD_SPEED, f"{self.component} speed")

    @classmethod
    def speed_limit(cls, along: AlongPath) -> np.ndarray | None:
        x_max = np.full(along.points, NO_BOUND)
        for model in along.motion.models:
            if model.layout.geometry is None:
                continue
            column = model.layout.column
            _, lever = model.layout.geometry.length_and_lever(along.motion.q[:, column])
            rate = np.abs(lever * along.motion.dq[:, column]) / along.unit_s
            with np.errstate(divide="ignore"):
                x_max = np.minimum(x_max, np.where(rate > 0, (MAX_ROD_SPEED / rate) ** 2, NO_BOUND))
        return x_max

    def demand_text(self, sample: int) -> str:
        return f"{self.speed[sample]:.3f} m/s"

    def capacity_text(self, sample: int) -> str:
        return f"{MAX_ROD_SPEED:.3f} m/s"


@pytest.fixture()
def with_rod_speed(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(limits, "LIMIT_KINDS", (*limits.LIMIT_KINDS, CylinderSpeed))


def _rod_speeds(result) -> dict[str, float]:
    """Each cylinder's largest |dL/dt| (m/s) by central differences of its length series:
    independent of the lever arm the kind multiplies by."""
    t = result.t
    out = {}
    for name, demand in result.actuators.items():
        if demand.length is not None:
            keep = np.r_[True, np.diff(t) > 0]  # the doubled jump instants, once
            out[name] = float(np.max(np.abs(np.gradient(demand.length[keep], t[keep]))))
    return out


def test_the_verdict_judges_the_new_kind(example_case: Case, with_rod_speed: None) -> None:
    assert api.check(example_case, DURATION, shortest=False).verdict.feasible is False
    result = api.check(example_case, DURATION, shortest=False)
    violations = {(v.limit, v.component): v for v in result.verdict.violations}
    assert set(violations) == {("cylinder_speed", "lift_cylinder")}
    speed = _rod_speeds(result)["lift_cylinder"]
    assert violations["cylinder_speed", "lift_cylinder"].worst_ratio == pytest.approx(
        speed / MAX_ROD_SPEED, rel=1e-4
    )


def test_uniform_scaling_stretches_by_the_speed_ratio(
    example_case: Case, with_rod_speed: None
) -> None:
    """Speeds scale as 1/k: the shortest duration is T · max|dL/dt| / v_max, and it passes."""
    result = api.check(example_case, DURATION)
    expected = DURATION * _rod_speeds(result)["lift_cylinder"] / MAX_ROD_SPEED
    shortest = result.verdict.shortest_duration_s
    assert result.verdict.shortest_reason == "lift_cylinder speed"
    assert shortest == pytest.approx(expected, rel=1e-4)
    assert api.check(example_case, shortest, shortest=False).verdict.feasible
    assert not api.check(example_case, 0.99 * shortest, shortest=False).verdict.feasible


def test_the_time_optimal_solver_keeps_the_rod_speed(
    example_case: Case, with_rod_speed: None
) -> None:
    """The confirmed motion never exceeds the cap, touches it (the cap sets the pace
    somewhere) and is slower than without the kind (4.38 s); the solver's profile met it without
    the re-check's stretch."""
    run = api.optimize(example_case)
    assert run.feasible, run.reason
    assert run.optimal.stretch < 1.001
    speeds = _rod_speeds(run.result)
    assert max(speeds.values()) <= MAX_ROD_SPEED * (1 + 1e-6)
    assert max(speeds.values()) == pytest.approx(MAX_ROD_SPEED, rel=1e-2)
    assert run.duration_s > 4.5
    assert any(span.limit == "cylinder_speed" for span in run.active)


def test_sizing_says_no_size_removes_it(example_case: Case, with_rod_speed: None) -> None:
    sizing = api.size(example_case, DURATION)
    assert sizing.proposal is None
    assert sizing.unresolved == (
        "lift_cylinder rod speed (a seal's speed limit, which only a longer duration meets)",
    )
    assert [n.limit for n in sizing.needs] == []


def test_the_reports_name_it(example_case: Case, with_rod_speed: None) -> None:
    console = Console(width=120, record=True)
    result = api.check(example_case, DURATION)
    console.print(run_view(example_case, result))
    console.print(sizing_view(example_case, api.size(example_case, DURATION)))
    text = console.export_text()
    assert "rod speed" in text and "0.140 m/s" in text
