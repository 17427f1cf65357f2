"""The verdict: spans above one, the judge's ordering and margins, the poses of violations."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest

from hydrotraj import api
from hydrotraj.case import Case
from hydrotraj.files import build, examples
from hydrotraj.files.reading import parse_yaml
from hydrotraj.files.schema import machine_from_dict, task_from_dict
from hydrotraj.verdict import judge, spans_above_one


@dataclass(frozen=True)
class Series:
    """What the judge reads of a limit: its kind, component, joint and ratio series (N,)."""

    kind: str
    component: str
    joint: str | None
    ratio: np.ndarray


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
        Series("pump_flow", "p", None, np.array([0.2, 1.2, 0.2])),
        Series("actuator_pressure", "c", "j", np.array([1.5, 0.1, 0.1])),
        Series("stroke", "c", "j", np.array([0.3, 0.4, 0.5])),
    ]
    violations, margins = judge(t, series)
    assert [(v.limit, v.worst_ratio, v.t_worst) for v in violations] == [
        ("actuator_pressure", 1.5, 0.0),
        ("pump_flow", 1.2, 1.0),
    ]
    assert [m.worst_ratio for m in margins] == [1.5, 1.2, 0.5]


@pytest.fixture(scope="module")
def case() -> Case:
    return api.load_case(None, None)


def test_violation_pose_is_the_pose_at_the_worst_instant(case: Case) -> None:
    run = api.check(case, 6.0)
    lift = next(v for v in run.verdict.violations if v.component == "lift_cylinder")
    assert lift.t_worst == 0.0
    start = case.task.targets[0].position
    assert lift.load_position == pytest.approx(start, abs=1e-9)
    assert lift.q_worst["boom"] == pytest.approx(case.path().waypoints[0][1], abs=1e-12)


def test_table_cylinder_outside_its_table_is_a_geometric_violation() -> None:
    """A length table that covers 40–50° of a boom moving 13–83° is no license to extrapolate."""
    data = parse_yaml(examples.example_text("machine.yaml"), "m")
    lift = data["actuators"][0]
    for key in ("base_end", "rod_end"):
        del lift[key]
    lift.update(
        type="cylinder_table",
        closed_length="1.0 m",
        stroke="0.9 m",
        table={
            "angle": ["40 deg", "43 deg", "46 deg", "50 deg"],
            "length": ["1.2 m", "1.3 m", "1.4 m", "1.5 m"],
        },
    )
    machine = machine_from_dict(data, "m")
    task = task_from_dict(parse_yaml(examples.example_text("task.yaml"), "t"), "t")
    run = api.check(build.case_from_specs(machine, task, "m", "t"), 10.0)
    assert not run.verdict.feasible
    table = next(v for v in run.verdict.violations if v.limit == "table_range")
    assert table.component == "lift_cylinder"
    assert table.spans[0][0] == 0.0  # the boom starts at 13°, below the table
    assert run.verdict.shortest_duration_s is None


def test_an_undefined_ratio_is_a_violation_never_fine() -> None:
    """A NaN ratio (a demand the physics could not define) counts as infinitely exceeded:
    the judge names it, worst first, where a plain max would have skipped it."""
    t = np.linspace(0.0, 1.0, 5)
    undefined = Series("pump_power", "main_pump", None, np.array([0.2, np.nan, 0.3, 0.2, 0.1]))
    fine = Series("pump_flow", "main_pump", None, np.array([0.5, 0.9, 0.8, 0.2, 0.1]))
    violations, margins = judge(t, [fine, undefined])
    assert [(v.limit, v.worst_ratio, v.t_worst) for v in violations] == [
        ("pump_power", np.inf, 0.25)
    ]
    assert [m.limit for m in margins] == ["pump_power", "pump_flow"]
