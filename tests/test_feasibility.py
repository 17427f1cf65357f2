"""The verdict machinery: spans, closed-form time-scale bounds, the shortest feasible duration."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hydrotraj import pipeline
from hydrotraj.feasibility import (
    ForceLimit,
    LimitSeries,
    force_scale_bound,
    judge,
    spans_above_one,
)


def test_spans_interpolate_the_crossings() -> None:
    t = np.array([0.0, 1.0, 2.0, 3.0, 4.0, 5.0])
    ratio = np.array([0.5, 1.5, 1.5, 0.5, 0.9, 1.1])
    # 0.5 -> 1.5 crosses 1 half-way; 1.5 -> 0.5 likewise; 0.9 -> 1.1 half-way, open at the end.
    assert spans_above_one(t, ratio) == ((0.5, 2.5), (4.5, 5.0))


def test_span_starting_at_the_first_sample() -> None:
    t = np.linspace(0.0, 1.0, 5)
    assert spans_above_one(t, np.array([2.0, 1.0, 0.0, 0.0, 0.0])) == ((0.0, 0.25),)
    assert spans_above_one(t, np.ones(5)) == ()


def test_judge_orders_worst_first_and_keeps_every_margin() -> None:
    t = np.linspace(0.0, 2.0, 3)
    series = [
        LimitSeries("pump_flow", "p", None, np.array([0.2, 1.2, 0.2])),
        LimitSeries("actuator_pressure", "c", "j", np.array([1.5, 0.1, 0.1])),
        LimitSeries("stroke", "c", "j", np.array([0.3, 0.4, 0.5])),
    ]
    violations, margins = judge(2.0, t, series)
    assert [(v.limit, v.worst_ratio, v.t_worst) for v in violations] == [
        ("actuator_pressure", 1.5, 0.0),
        ("pump_flow", 1.2, 1.0),
    ]
    assert [m.worst_ratio for m in margins] == [1.5, 1.2, 0.5]


@settings(max_examples=200, deadline=None)
@given(
    static=st.floats(-0.9, 0.9),
    dynamic=st.floats(-50, 50).filter(lambda d: abs(d) > 1e-3),
)
def test_force_scale_bound_is_the_exact_limit(static: float, dynamic: float) -> None:
    """At the returned k the force touches a limit of ±1; just faster it exceeds it."""
    limit = ForceLimit(
        "x", np.array([static]), np.array([dynamic]), np.array([-1.0]), np.array([1.0]), np.zeros(1)
    )
    k, reason = force_scale_bound(limit)
    assert reason == ""
    force_at = static + dynamic / k**2
    assert abs(force_at) == pytest.approx(1.0, rel=1e-12)
    faster = static + dynamic / (0.999 * k) ** 2
    assert abs(faster) > 1.0


def test_force_scale_bound_reports_static_overload() -> None:
    t = np.array([0.0, 0.7])
    limit = ForceLimit("cyl", np.array([0.5, 1.2]), np.zeros(2), -np.ones(2), np.ones(2), t)
    k, reason = force_scale_bound(limit)
    assert math.isinf(k) and "even at rest (t = 0.70 s)" in reason


@pytest.fixture(scope="module")
def case() -> pipeline.Case:
    return pipeline.load_case(None, None)


def test_shortest_duration_is_exactly_feasible(case: pipeline.Case) -> None:
    """Uniform scaling is exact: at T_min (same path samples) the worst ratio is 1."""
    reference = pipeline.evaluate(case, 6.0)
    k, _ = pipeline.scale_bound(reference)
    t_min = k * 6.0
    assert 6.0 < t_min < 10.0
    at_min = pipeline.evaluate(case, t_min, t=reference.t * k)
    assert at_min.verdict.feasible
    assert max(m.worst_ratio for m in at_min.verdict.margins) == pytest.approx(1.0, abs=1e-9)
    faster = pipeline.evaluate(case, 0.99 * t_min, t=reference.t * 0.99 * k)
    assert not faster.verdict.feasible


def test_shortest_duration_does_not_depend_on_the_reference(case: pipeline.Case) -> None:
    from_six = pipeline.evaluate(case, 6.0).verdict.shortest_duration_s
    from_ten = pipeline.evaluate(case, 10.0).verdict.shortest_duration_s
    assert from_six == pytest.approx(from_ten, rel=1e-5)


def test_flow_bound_matches_the_flow_scaling(case: pipeline.Case) -> None:
    """Flows scale as 1/k: the flow-limited duration is T · max Q / Q_max, by hand."""
    run = pipeline.evaluate(case, 6.0)
    pump = next(p for p in case.machine.pumps if p.name == "main_pump")
    by_hand = 6.0 * float(np.max(run.pumps["main_pump"].flow)) / pump.max_flow_m3s
    assert run.verdict.shortest_reason == "main_pump flow"
    assert run.verdict.shortest_duration_s == pytest.approx(by_hand, rel=1e-12)


def test_violation_pose_is_the_pose_at_the_worst_instant(case: pipeline.Case) -> None:
    run = pipeline.evaluate(case, 6.0)
    lift = next(v for v in run.verdict.violations if v.component == "lift_cylinder")
    assert lift.t_worst == 0.0
    start = case.task.path[0].position
    assert lift.load_position == pytest.approx(start, abs=1e-9)
    assert lift.q_worst["boom"] == pytest.approx(case.waypoints[0][1], abs=1e-12)


def _case_with(pump_changes: dict) -> pipeline.Case:
    from hydrotraj import config
    from hydrotraj.machine import build_machine

    data = config.parse_yaml(config.example_text("machine.yaml"), "m")
    data["pumps"][0].update(pump_changes)
    machine = build_machine(config.machine_from_dict(data, "m"), "m")
    task = config.task_from_dict(config.parse_yaml(config.example_text("task.yaml"), "t"), "t")
    return pipeline.prepare(machine, task)


@pytest.mark.parametrize(
    ("changes", "limit"),
    [
        ({"max_power": "25 kW", "max_flow": "400 L/min"}, "pump_power"),
        ({"load_sensing_margin": "20 bar", "max_flow": "400 L/min"}, "pump_pressure"),
    ],
)
def test_shortest_duration_set_by_pump_power_or_pressure(changes: dict, limit: str) -> None:
    """When pump power (or pressure) sets it, the limit is just met at the shortest duration."""
    case = _case_with(changes)
    reference = pipeline.evaluate(case, 10.0)
    k, reason = pipeline.scale_bound(reference)
    t_min = k * 10.0
    assert reason == f"main_pump {limit.removeprefix('pump_')}"
    at_min = pipeline.evaluate(case, t_min, t=reference.t * k)
    assert at_min.verdict.feasible
    worst = {m.limit: m.worst_ratio for m in at_min.verdict.margins if m.component == "main_pump"}
    assert worst[limit] == pytest.approx(1.0, abs=1e-6)
    faster = pipeline.evaluate(case, 0.999 * t_min, t=reference.t * 0.999 * k)
    assert not faster.verdict.feasible


def test_table_cylinder_outside_its_table_is_a_geometric_violation() -> None:
    """A length table that covers 40–50° of a boom moving 13–83° is no license to extrapolate."""
    from hydrotraj import config
    from hydrotraj.machine import build_machine

    data = config.parse_yaml(config.example_text("machine.yaml"), "m")
    lift = data["actuators"][0]
    for key in ("base_end", "rod_end"):
        del lift[key]
    lift.update(
        type="cylinder_table",
        closed_length="0.9 m",
        stroke="1.0 m",
        table={"angle": ["40 deg", "43 deg", "46 deg", "50 deg"], "length": [1.2, 1.3, 1.4, 1.5]},
    )
    machine = build_machine(config.machine_from_dict(data, "m"), "m")
    task = config.task_from_dict(config.parse_yaml(config.example_text("task.yaml"), "t"), "t")
    run = pipeline.evaluate(pipeline.prepare(machine, task), 10.0)
    assert not run.verdict.feasible
    table = next(v for v in run.verdict.violations if v.limit == "table_range")
    assert table.component == "lift_cylinder"
    assert table.spans[0][0] == 0.0  # the boom starts at 13°, below the table
    assert run.verdict.shortest_duration_s is None


@pytest.mark.parametrize("profile", ["cubic-via", "quintic", "trapezoidal"])
@pytest.mark.parametrize("changes", [{}, {"max_power": "25 kW", "max_flow": "400 L/min"}])
def test_reported_shortest_duration_passes_a_plain_check(profile: str, changes: dict) -> None:
    """The duration a user would type: a fresh check at it, sampled anew, is feasible."""
    case = pipeline.with_profile(_case_with(changes), profile)
    t_min = pipeline.evaluate(case, 6.0).verdict.shortest_duration_s
    assert t_min is not None
    assert pipeline.evaluate(case, t_min).verdict.feasible
    assert not pipeline.evaluate(case, t_min * (1 - 1e-3)).verdict.feasible
