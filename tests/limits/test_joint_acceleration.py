"""Joint acceleration limits (``max_acceleration`` of a DH joint): read with their units,
refused at their field, kept by the time-optimal motion and by the plan (judged again from
outside the planner), and shown in the inputs' joint table."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from hydrotraj import api
from hydrotraj.case import Case
from hydrotraj.errors import InputError
from hydrotraj.files.examples import example_text
from hydrotraj.report.inputs import machine_tables

LIMIT = math.radians(15.0)


def _machine(tmp_path: Path, edit: dict) -> Path:
    data = yaml.safe_load(example_text("machine.yaml"))
    data["dh"]["joints"][1].update(edit)
    path = tmp_path / "machine.yaml"
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    return path


def _case(tmp_path: Path, edit: dict) -> Case:
    task = tmp_path / "task.yaml"
    task.write_text(example_text("task.yaml"), encoding="utf-8")
    return api.load_case(_machine(tmp_path, edit), task)


def test_the_limit_is_read_in_si(tmp_path: Path) -> None:
    case = _case(tmp_path, {"max_acceleration": "15 deg/s^2"})
    limits = case.plant.chain.max_accelerations
    assert limits[1] == pytest.approx(LIMIT, rel=1e-12)
    assert np.isinf(np.delete(limits, 1)).all()


@pytest.mark.parametrize(
    ("value", "expected"),
    [
        ("15 deg/s", "expected an angular acceleration such as '20 deg/s^2'"),
        ("-3 deg/s^2", "between"),
        ("0.5 m/s^2", "expected an angular acceleration"),
        (15, "15 has no unit; write e.g. '15 deg/s^2'"),
    ],
)
def test_a_wrong_limit_is_refused_at_its_field(
    tmp_path: Path, value: object, expected: str
) -> None:
    with pytest.raises(InputError) as caught:
        _case(tmp_path, {"max_acceleration": value})
    assert caught.value.field == "dh.joints[1].max_acceleration"
    assert expected in caught.value.problem
    assert "\n" not in str(caught.value)


@pytest.fixture(scope="module")
def limited(tmp_path_factory: pytest.TempPathFactory) -> Case:
    return _case(tmp_path_factory.mktemp("accel"), {"max_acceleration": "15 deg/s^2"})


def test_the_plan_keeps_the_acceleration_and_beats_optimize(limited: Case) -> None:
    """The plan's motion, re-sampled at the task's rate and judged by the public evaluation,
    is feasible, and its boom acceleration from second differences of its own positions
    (not the planner's q̈) stays within the limit to the sampling's error."""
    fastest = api.optimize(limited)
    planned = api.plan(limited)
    assert fastest.feasible and planned.feasible
    assert planned.duration_s <= fastest.duration_s * (1 + 1e-9)
    trajectory = planned.trajectory_at(1000.0)
    result = api.evaluate(limited.plant, limited.params, trajectory)
    assert result.verdict.feasible
    column = limited.plant.independent_names.index("boom")
    q = trajectory.q[:, column]
    step = float(trajectory.t[1] - trajectory.t[0])
    accel = np.diff(q, 2) / step**2
    assert np.max(np.abs(accel)) <= LIMIT * 1.01
    assert np.max(np.abs(accel)) >= LIMIT * 0.9, "the limit binds: the plan is that tight"


def test_the_joint_table_shows_the_limit(limited: Case) -> None:
    joints = next(t for t in machine_tables(limited) if t.title == "Joints")
    column = joints.head.index("max acceleration")
    assert [row[column] for row in joints.rows][:3] == ["none", "15 deg/s²", "none"]
