"""Each limit kind, alone: a case of the example where only that limit is exceeded.

Removing any kind from hydrotraj.limits.LIMIT_KINDS makes its test here fail: the verdict
must name the limit, its component and its span, and nothing else may be exceeded.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable

import numpy as np
import pytest
from scipy.optimize import brentq

from hydrotraj import api
from hydrotraj.case import Case
from hydrotraj.files import build, examples
from hydrotraj.files.reading import parse_yaml
from hydrotraj.files.schema import machine_from_dict
from hydrotraj.limits import LIMIT_KINDS, Limit
from hydrotraj.plant.obstacles import Box
from hydrotraj.result import Result

DURATION = 10.0


def _with_machine_edit(example_case: Case, edit: Callable[[dict], None]) -> Case:
    data = parse_yaml(examples.example_text("machine.yaml"), "m.yaml")
    edit(data)
    return build.case_from_specs(machine_from_dict(data, "m.yaml"), build.example_task_spec())


def _lift_as_table(data: dict, lo_deg: float, hi_deg: float, plant) -> None:
    """The lift cylinder as a length table of its own two-point geometry over [lo, hi] deg."""
    angles = np.radians(np.linspace(lo_deg, hi_deg, 15))
    length, _ = plant.actuator("lift_cylinder").geometry.length_and_lever(angles)
    lift = data["actuators"][0]
    del lift["base_end"], lift["rod_end"]
    lift["type"] = "cylinder_table"
    lift["table"] = {
        "angle": [f"{float(a)!r} rad" for a in angles],
        "length": [f"{float(v)!r} m" for v in length],
    }


def _boom_limit(data: dict, upper: str) -> None:
    data["dh"]["joints"][1]["limits"] = ["-10 deg", upper]


def _max_speed(data: dict, joint: int, speed: str) -> None:
    data["dh"]["joints"][joint]["max_speed"] = speed


CASES: dict[str, Callable[[Case], Case]] = {
    "actuator_pressure": lambda c: c.replace("actuators.lift_cylinder.relief_pressure", "200 bar"),
    "pump_pressure": lambda c: c.replace("pumps.main_pump.load_sensing_margin", "25 bar"),
    "pump_flow": lambda c: c.replace("pumps.main_pump.max_flow", "95 L/min"),
    "pump_power": lambda c: c.replace("pumps.main_pump.max_power", "30 kW"),
    "stroke": lambda c: c.replace("actuators.jib_cylinder.stroke", "0.55 m"),
    "table_range": lambda c: _with_machine_edit(
        c, lambda d: _lift_as_table(d, 10.0, 80.0, c.plant)
    ),
    "joint_limit": lambda c: _with_machine_edit(c, lambda d: _boom_limit(d, "80 deg")),
    "joint_speed": lambda c: _with_machine_edit(c, lambda d: _max_speed(d, 0, "10 deg/s")),
    "joint_acceleration": lambda c: _with_machine_edit(
        c, lambda d: d["dh"]["joints"][1].update(max_acceleration="15 deg/s^2")
    ),
    # A stack beside the path the pallet passes through between S and M.
    "obstacle": lambda c: dataclasses.replace(
        c,
        params=dataclasses.replace(
            c.params, obstacles=(Box("stack", (4.3, -1.5, 0.5), (5.3, -0.6, 1.2)),)
        ),
    ),
    # A wall 0.2 mm thick across the way of the pallet's centre of mass (the pallet as a
    # point: its box's inertia, no box) between the samples at 3.030 s and 3.035 s, where it
    # moves 4.3 mm.
    "obstacle_passage": lambda c: dataclasses.replace(
        c,
        params=dataclasses.replace(
            c.params,
            load=dataclasses.replace(
                c.params.load, box_m=None, inertia_kgm2=(109.33, 162.67, 138.67, 0, 0, 0)
            ),
            obstacles=(Box("wall", (4.6470, -10.0, -10.0), (4.6472, 10.0, 10.0)),),
        ),
    ),
}
COMPONENT = {
    "actuator_pressure": "lift_cylinder",
    "pump_pressure": "main_pump",
    "pump_flow": "main_pump",
    "pump_power": "main_pump",
    "stroke": "jib_cylinder",
    "table_range": "lift_cylinder",
    "joint_limit": "boom",
    "joint_speed": "slew",
    "joint_acceleration": "boom",
    "obstacle": "stack/pallet",
    "obstacle_passage": "wall/pallet",
}


def test_every_limit_kind_has_a_case_here() -> None:
    assert {kind.kind for kind in LIMIT_KINDS} == set(CASES)
    assert len({kind.kind for kind in LIMIT_KINDS}) == len(LIMIT_KINDS)


def test_every_limit_class_is_registered() -> None:
    """A new kind written but not listed in LIMIT_KINDS would never be checked."""

    def leaves(cls: type) -> set[type]:
        subs = set(cls.__subclasses__())
        return {s for s in subs if not s.__subclasses__()} | {
            leaf for s in subs for leaf in leaves(s)
        }

    concrete = {
        c
        for c in leaves(Limit)
        if not getattr(c, "__abstractmethods__", None) and c.__module__.startswith("hydrotraj.")
    }
    assert concrete == set(LIMIT_KINDS)


def _assert_spans_are_the_crossings(result: Result, limit: Limit) -> None:
    """Samples inside a span exceed 1, those just outside do not (independent of the
    interpolation that placed the span's ends)."""
    (violation,) = [v for v in result.verdict.violations if v.limit == limit.kind]
    t, ratio = result.t, limit.ratio
    for t0, t1 in violation.spans:
        inside = (t > t0) & (t < t1)
        assert inside.any() and np.all(ratio[inside] > 1.0)
        before, after = np.flatnonzero(t < t0), np.flatnonzero(t > t1)
        if len(before):
            assert ratio[before[-1]] <= 1.0
        if len(after):
            assert ratio[after[0]] <= 1.0


@pytest.mark.parametrize("kind", sorted(CASES))
def test_only_this_limit_is_exceeded_and_the_verdict_names_it(
    example_case: Case, kind: str
) -> None:
    case = CASES[kind](example_case)
    result = api.check(case, DURATION, shortest=False)
    assert not result.verdict.feasible
    named = [(v.limit, v.component) for v in result.verdict.violations]
    assert named == [(kind, COMPONENT[kind])]
    limit = result.limit(kind, COMPONENT[kind])
    assert limit is not None and limit.kind == kind
    _assert_spans_are_the_crossings(result, limit)
    # The unchanged example at this duration is feasible: the edit alone made the violation.
    assert api.check(example_case, DURATION, shortest=False).verdict.feasible


def test_joint_limit_span_is_where_the_boom_passes_80_degrees(example_case: Case) -> None:
    """The span's ends are the instants where the boom's spline crosses the limit (a root of
    q(t) − 80°, found by brentq on the trajectory itself), to the sampling's resolution."""
    case = CASES["joint_limit"](example_case)
    result = api.check(case, DURATION, shortest=False)
    (violation,) = result.verdict.violations
    path = case.path()
    column = case.plant.independent_names.index("boom")

    def over(t: float) -> float:
        q, _, _ = path.evaluate(np.array([t / DURATION]))
        return float(q[0, column]) - math.radians(80.0)

    t_peak = result.t[np.argmax(result.trajectory.q[:, column])]
    exact = (brentq(over, 4.0, t_peak, xtol=1e-12), brentq(over, t_peak, 8.0, xtol=1e-12))
    ((t0, t1),) = violation.spans
    assert (t0, t1) == pytest.approx(exact, abs=1e-4)
    assert result.verdict.shortest_duration_s is None


@pytest.mark.parametrize("kind", ["stroke", "table_range", "joint_limit", "obstacle"])
def test_geometric_limits_allow_no_duration(example_case: Case, kind: str) -> None:
    result = api.check(CASES[kind](example_case), DURATION)
    assert result.verdict.shortest_duration_s is None
    assert COMPONENT[kind] in result.verdict.shortest_reason
    assert "any speed" in result.verdict.shortest_reason


@pytest.mark.parametrize("kind", ["actuator_pressure", "pump_pressure", "pump_flow", "pump_power"])
def test_capacity_limits_give_a_longer_feasible_duration(example_case: Case, kind: str) -> None:
    case = CASES[kind](example_case)
    shortest = api.check(case, DURATION).verdict.shortest_duration_s
    assert shortest is not None and shortest > DURATION
    assert api.check(case, shortest, shortest=False).verdict.feasible


def test_joint_speed_bounds_the_uniform_duration_in_closed_form(example_case: Case) -> None:
    """Speeds scale as 1/k: the shortest duration is T · max|q̇| / max speed, with max|q̇|
    from finite differences of the joint path (not the code's rates)."""
    case = CASES["joint_speed"](example_case)
    result = api.check(case, DURATION)
    path = case.path()
    s = np.linspace(0.0, 1.0, 200_001)
    q, _, _ = path.evaluate(s)
    column = case.plant.independent_names.index("slew")
    peak = float(np.max(np.abs(np.diff(q[:, column])) / np.diff(s))) / DURATION
    expected = DURATION * peak / math.radians(10.0)
    assert result.verdict.shortest_duration_s == pytest.approx(expected, rel=1e-4)
    assert result.verdict.shortest_reason == "slew speed"


def test_joint_acceleration_bounds_the_uniform_duration_in_closed_form(
    example_case: Case,
) -> None:
    """Accelerations scale as 1/k²: the shortest duration is √(max|q''(s)| / max
    acceleration) whatever T (the uniform law: q̈ = q''(s)/T²), q'' from second differences
    of the joint path; the time-optimal motion and the plan keep it at every sample."""
    case = CASES["joint_acceleration"](example_case)
    result = api.check(case, DURATION)
    s = np.linspace(0.0, 1.0, 200_001)
    q, _, _ = case.path().evaluate(s)
    column = case.plant.independent_names.index("boom")
    curvature = np.abs(np.diff(q[:, column], 2)) / (s[1] - s[0]) ** 2
    expected = math.sqrt(float(curvature.max()) / math.radians(15.0))
    assert result.verdict.shortest_duration_s == pytest.approx(expected, rel=1e-4)
    assert result.verdict.shortest_reason == "boom acceleration"
    fastest = api.optimize(case)
    assert fastest.feasible and fastest.duration_s < expected
    boom = fastest.result.trajectory.qdd[:, column]
    assert np.max(np.abs(boom)) <= math.radians(15.0) * (1 + 1e-6)


def test_a_joint_moving_backwards_is_held_to_its_speed_limit(example_case: Case) -> None:
    """The example's jib only folds down (q̇ from −15.6 deg/s to +1.6 deg/s in 10 s): its
    speed limit binds on |q̇|, from finite differences of the joint path, not on q̇."""
    case = _with_machine_edit(example_case, lambda d: _max_speed(d, 2, "10 deg/s"))
    result = api.check(case, DURATION, shortest=False)
    assert [(v.limit, v.component) for v in result.verdict.violations] == [("joint_speed", "jib")]
    s = np.linspace(0.0, 1.0, 200_001)
    q, _, _ = case.path().evaluate(s)
    column = case.plant.independent_names.index("jib")
    rates = np.diff(q[:, column]) / np.diff(s) / DURATION
    assert -rates.min() > 5 * rates.max() > 0
    worst = result.verdict.violations[0].worst_ratio
    assert worst == pytest.approx(float(np.max(np.abs(rates))) / math.radians(10.0), rel=1e-4)


def test_a_coupled_joint_speed_is_checked_too(example_case: Case) -> None:
    """The level joint follows −(boom + jib): its speed is G q̇, limited like any other."""
    case = _with_machine_edit(example_case, lambda d: _max_speed(d, 3, "5 deg/s"))
    result = api.check(case, DURATION, shortest=False)
    assert [(v.limit, v.component) for v in result.verdict.violations] == [("joint_speed", "level")]
    worst = result.verdict.violations[0].worst_ratio
    level = case.plant.chain.joint_names.index("level")
    assert worst == pytest.approx(np.max(np.abs(result.state.qd[:, level])) / math.radians(5))
