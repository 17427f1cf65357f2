"""Uniform time scaling: closed-form force bounds, the scale factor, the shortest duration."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hydrotraj import api
from hydrotraj.case import Case
from hydrotraj.evaluation import evaluate
from hydrotraj.files import build, examples
from hydrotraj.files.reading import parse_yaml
from hydrotraj.files.schema import machine_from_dict, task_from_dict
from hydrotraj.limits.base import force_scale_bound
from hydrotraj.result import Result
from hydrotraj.shortest import scale_factor


@settings(max_examples=200, deadline=None)
@given(
    static=st.floats(-0.9, 0.9),
    dynamic=st.floats(-50, 50).filter(lambda d: abs(d) > 1e-3),
)
def test_force_scale_bound_is_the_exact_limit(static: float, dynamic: float) -> None:
    """At the returned k the force touches a limit of ±1; just faster it exceeds it."""
    bound = force_scale_bound(
        "x", np.zeros(1), np.array([static]), np.array([dynamic]), np.array([-1.0]), np.ones(1)
    )
    k = bound.k
    assert bound.reason == ""
    force_at = static + dynamic / k**2
    assert abs(force_at) == pytest.approx(1.0, rel=1e-12)
    faster = static + dynamic / (0.999 * k) ** 2
    assert abs(faster) > 1.0


def test_force_scale_bound_reports_static_overload() -> None:
    t = np.array([0.0, 0.7])
    bound = force_scale_bound("cyl", t, np.array([0.5, 1.2]), np.zeros(2), -np.ones(2), np.ones(2))
    assert math.isinf(bound.k) and "even at rest (t = 0.70 s)" in bound.reason


@pytest.fixture(scope="module")
def case() -> Case:
    return api.load_case(None, None)


def test_shortest_duration_is_exactly_feasible(case: Case) -> None:
    """Uniform scaling is exact: at T_min (same path samples) the worst ratio is 1."""
    reference = api.check(case, 6.0)
    k, _ = scale_factor(reference.limits)
    t_min = k * 6.0
    assert 6.0 < t_min < 10.0
    at_min = evaluate(case.plant, case.params, case.trajectory(t_min, t=reference.t * k))
    assert at_min.verdict.feasible
    assert max(m.worst_ratio for m in at_min.verdict.limits) == pytest.approx(1.0, abs=1e-9)
    faster = _stretched(case, reference.t, 0.99 * k)
    assert not faster.verdict.feasible


def _stretched(case: Case, t: np.ndarray, k: float) -> Result:
    """The task's profile over k · T evaluated at the reference samples t (N,) stretched by k.

    Duration and samples come from the one factor, so the last sample is the last path point.
    """
    return evaluate(case.plant, case.params, case.trajectory(k * float(t[-1]), t=t * k))


def test_shortest_duration_does_not_depend_on_the_reference(case: Case) -> None:
    from_six = api.check(case, 6.0).verdict.shortest_duration_s
    from_ten = api.check(case, 10.0).verdict.shortest_duration_s
    assert from_six == pytest.approx(from_ten, rel=1e-5)


def test_flow_bound_matches_the_flow_scaling(case: Case) -> None:
    """Flows scale as 1/k: the flow-limited duration is T · max Q / Q_max, by hand."""
    run = api.check(case, 6.0)
    max_flow = case.params.pump("main_pump").max_flow_m3s
    assert max_flow is not None
    by_hand = 6.0 * float(np.max(run.pumps["main_pump"].flow)) / max_flow
    assert run.verdict.shortest_reason == "main_pump flow"
    assert run.verdict.shortest_duration_s == pytest.approx(by_hand, rel=1e-12)


def _case_with(pump_changes: dict[str, str]) -> Case:
    data = parse_yaml(examples.example_text("machine.yaml"), "m")
    data["pumps"][0].update(pump_changes)
    machine = machine_from_dict(data, "m")
    task = task_from_dict(parse_yaml(examples.example_text("task.yaml"), "t"), "t")
    return build.case_from_specs(machine, task, "m", "t")


@pytest.mark.parametrize(
    ("changes", "limit"),
    [
        ({"max_power": "25 kW", "max_flow": "400 L/min"}, "pump_power"),
        ({"load_sensing_margin": "20 bar", "max_flow": "400 L/min"}, "pump_pressure"),
    ],
)
def test_shortest_duration_set_by_pump_power_or_pressure(
    changes: dict[str, str], limit: str
) -> None:
    """When pump power (or pressure) sets it, the limit is just met at the shortest duration."""
    case = _case_with(changes)
    reference = api.check(case, 10.0)
    k, reason = scale_factor(reference.limits)
    t_min = k * 10.0
    assert reason == f"main_pump {limit.removeprefix('pump_')}"
    at_min = evaluate(case.plant, case.params, case.trajectory(t_min, t=reference.t * k))
    assert at_min.verdict.feasible
    worst = {m.limit: m.worst_ratio for m in at_min.verdict.limits if m.component == "main_pump"}
    assert worst[limit] == pytest.approx(1.0, abs=1e-6)
    faster = _stretched(case, reference.t, 0.999 * k)
    assert not faster.verdict.feasible


@pytest.mark.parametrize("profile", ["cubic-via", "quintic", "trapezoidal"])
@pytest.mark.parametrize("changes", [{}, {"max_power": "25 kW", "max_flow": "400 L/min"}])
def test_reported_shortest_duration_passes_a_plain_check(
    profile: str, changes: dict[str, str]
) -> None:
    """The duration a user would type: a fresh check at it, sampled anew, is feasible."""
    case = _case_with(changes).with_profile(profile)
    t_min = api.check(case, 6.0).verdict.shortest_duration_s
    assert t_min is not None
    assert api.check(case, t_min).verdict.feasible
    assert not api.check(case, t_min * (1 - 1e-3)).verdict.feasible
