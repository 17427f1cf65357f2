"""A task without a load, a machine without pumps (or with an actuator no pump feeds).

Expected numbers: the one-joint arm by hand (tests/hand_model.py: τ = I q̈ + m g r cos q and
Δp = 2π |τ| / (i D η_m)), and the example run with a load of a microgram at the load link's
origin, which must be the bare machine to within its weight.
"""

from __future__ import annotations

import io
import json
import math

import numpy as np
import pytest
from hand_model import (
    ARM_COM,
    ARM_INERTIA,
    ARM_MASS,
    LOAD_COM,
    LOAD_INERTIA,
    LOAD_MASS,
    MOTOR_D,
    MOTOR_ETA_M,
    MOTOR_GEAR,
    G,
    one_joint_pressure,
    one_joint_torque,
    read,
)
from rich.console import Console

from hydrotraj import api
from hydrotraj.case import Case
from hydrotraj.errors import InputError
from hydrotraj.files import build, examples
from hydrotraj.files.reading import parse_yaml
from hydrotraj.files.schema import machine_from_dict, task_from_dict
from hydrotraj.report.files import to_json, verdicts_document
from hydrotraj.report.html import render_html
from hydrotraj.report.terminal import run_view

NO_PUMPS = "the machine has no pumps: pump flow, pressure and power were not checked"
PUMP_LIMITS = {"pump_flow", "pump_pressure", "pump_power"}


def _case(machine: dict, task: dict) -> Case:
    machine_spec = machine_from_dict(machine, "machine.yaml")
    task_spec = task_from_dict(task, "task.yaml")
    return build.case_from_specs(machine_spec, task_spec, "machine.yaml", "task.yaml")


def _example(name: str) -> dict:
    return parse_yaml(examples.example_text(name), name)


def _terminal(case: Case, run: api.Result) -> str:
    console = Console(file=io.StringIO(), width=200, record=True)
    console.print(run_view(case, run))
    return console.export_text()


# --- no load -------------------------------------------------------------------------------


def _bare_arm_task() -> dict:
    """The arm's lift without a load; with none, a position would be the arm's pivot (the
    load link's origin), so the points are its joint angles."""
    task = read("arm_1dof_task.yaml")
    del task["load"]
    task["path"] = [
        {"name": "low", "joints": {"boom": "0 deg"}},
        {"name": "high", "joints": {"boom": "60 deg"}},
    ]
    return task


def test_a_task_without_a_load_moves_the_bare_arm_by_hand() -> None:
    """τ = I_arm q̈ + m_arm g r_arm cos q: the arm's box about its pivot and its own weight."""
    case = _case(read("arm_1dof.yaml"), _bare_arm_task())
    assert case.params.load is None
    run = api.check(case, 4.0)
    q, qdd = run.trajectory.q[:, 0], run.trajectory.qdd[:, 0]
    bare = ARM_INERTIA * qdd + G * ARM_MASS * ARM_COM * np.cos(q)
    np.testing.assert_allclose(run.dynamics.drive[:, 0], bare, rtol=1e-9)
    np.testing.assert_allclose(run.dynamics.drive[:, 0], one_joint_torque(q, qdd, loaded=False))
    np.testing.assert_allclose(
        run.dynamics.drive_static[:, 0], G * ARM_MASS * ARM_COM * np.cos(q), rtol=1e-9
    )
    np.testing.assert_allclose(run.actuators["boom_motor"].pressure, one_joint_pressure(bare))
    assert run.verdict.feasible
    # The loaded arm's path through the same angles needs more, by the load's share.
    loaded_task = _bare_arm_task()
    loaded_task["load"] = read("arm_1dof_task.yaml")["load"]
    loaded = api.check(_case(read("arm_1dof.yaml"), loaded_task), 4.0)
    np.testing.assert_allclose(
        loaded.dynamics.drive[:, 0] - run.dynamics.drive[:, 0],
        LOAD_INERTIA * qdd + G * LOAD_MASS * LOAD_COM * np.cos(q),
        rtol=1e-9,
    )


def test_the_bare_example_is_the_example_with_a_negligible_load_at_the_load_link() -> None:
    """No load: the path points are the rotator frame's origin. A microgram there changes
    the joint forces by about 1e-8 N·m: the two runs agree to 1e-9 of their ratios."""
    bare_task = _example("task.yaml")
    del bare_task["load"]
    tiny_task = _example("task.yaml")
    tiny_task["load"] = {"mass": "1e-9 kg", "com": ["0 m"] * 3, "box": ["0.01 m"] * 3}
    machine = _example("machine.yaml")
    bare, tiny = _case(machine, bare_task), _case(machine, tiny_task)
    np.testing.assert_allclose(bare.path().waypoints, tiny.path().waypoints, atol=1e-12)
    loaded = api.load_case(None, None)
    assert np.max(np.abs(bare.path().waypoints - loaded.path().waypoints)) > 0.05
    for duration in (6.0, 10.0):
        a, b = api.check(bare, duration), api.check(tiny, duration)
        np.testing.assert_allclose(a.dynamics.drive, b.dynamics.drive, rtol=1e-9, atol=1e-6)
        assert [(m.limit, m.component) for m in a.verdict.limits] == [
            (m.limit, m.component) for m in b.verdict.limits
        ]
        np.testing.assert_allclose(
            [m.worst_ratio for m in a.verdict.limits],
            [m.worst_ratio for m in b.verdict.limits],
            rtol=1e-9,
        )
        assert a.verdict.feasible == b.verdict.feasible
        # Without 800 kg the crane does much less than with it.
        full = api.check(loaded, duration)
        lift = a.limit("actuator_pressure", "lift_cylinder").ratio
        assert np.max(lift) < 0.8 * np.max(full.limit("actuator_pressure", "lift_cylinder").ratio)


# --- no pumps ------------------------------------------------------------------------------


def _arm_without_pumps(relief: str | None) -> dict:
    machine = read("arm_1dof.yaml")
    del machine["pumps"]
    if relief is not None:
        machine["actuators"][0]["relief_pressure"] = relief
    return machine


def test_an_actuator_without_pump_or_relief_is_refused_naming_the_field() -> None:
    with pytest.raises(InputError) as caught:
        _case(_arm_without_pumps(None), read("arm_1dof_task.yaml"))
    err = caught.value
    assert err.source == "machine.yaml"
    assert err.field.startswith("actuators[0]")
    assert "relief_pressure" in str(err)
    assert "boom_motor" in err.problem


def test_a_machine_without_pumps_is_checked_against_its_actuators_reliefs() -> None:
    """The motor's pressure against its own 180 bar, by hand; no pump limit; a note says so
    (in the verdict, the JSON, the terminal and the HTML report)."""
    case = _case(_arm_without_pumps("180 bar"), read("arm_1dof_task.yaml"))
    run = api.check(case, 4.0)
    assert not run.pumps
    assert {m.limit for m in run.verdict.limits} == {"actuator_pressure", "joint_limit"}
    assert not PUMP_LIMITS & {m.limit for m in run.verdict.limits}
    q, qdd = run.trajectory.q[:, 0], run.trajectory.qdd[:, 0]
    pressure = one_joint_pressure(one_joint_torque(q, qdd))
    np.testing.assert_allclose(
        run.limit("actuator_pressure", "boom_motor").ratio, pressure / 180e5, rtol=1e-9
    )
    assert run.verdict.notes == (NO_PUMPS,)
    doc = json.loads(to_json(verdicts_document(case, [run])))
    assert doc["runs"][0]["notes"] == [NO_PUMPS]
    assert f"Note: {NO_PUMPS}." in _terminal(case, run)
    assert f"<li>{NO_PUMPS}</li>" in render_html(case, [run], {})
    assert not any(c.startswith(("power.", "pressure.pump")) for c in run.columns())


def test_without_pumps_the_shortest_duration_is_the_motors_by_hand() -> None:
    """Only the motor's pressure bounds the time: the cubic from rest starts with
    q̈ = 6Δ/T² at q = 0, where |τ| = I 6Δ/T² + g M is largest, so
    T ≥ √(6 I Δ / (τ_max − g M)) with τ_max = 2π⁻¹ p_relief i D η_m (0.809 s)."""
    run = api.check(_case(_arm_without_pumps("200 bar"), read("arm_1dof_task.yaml")), 4.0)
    tau_max = 200e5 * MOTOR_GEAR * MOTOR_D * MOTOR_ETA_M / (2 * math.pi)
    inertia = ARM_INERTIA + LOAD_INERTIA
    moment = G * (ARM_MASS * ARM_COM + LOAD_MASS * LOAD_COM)
    expected = math.sqrt(6 * inertia * (math.pi / 3) / (tau_max - moment))
    assert run.verdict.shortest_duration_s == pytest.approx(expected, rel=2e-3)
    assert run.verdict.shortest_duration_s >= expected * (1 - 1e-9)
    assert "boom_motor" in run.verdict.shortest_reason


def test_an_actuator_no_pump_feeds_has_its_flow_left_out_and_noted() -> None:
    """The three-joint crane's slew motor on a relief of its own, out of the pump's feeds:
    the pump's flow is the two cylinders' alone."""
    machine = read("crane_3dof.yaml")
    machine["pumps"][0]["feeds"] = ["lift_cylinder", "jib_cylinder"]
    machine["actuators"][0]["relief_pressure"] = "200 bar"
    case = _case(machine, read("crane_3dof_task.yaml"))
    run = api.check(case, 8.0)
    (note,) = run.verdict.notes
    assert "fed by no pump" in note and "slew_motor" in note and "flow" in note
    cylinders = run.actuators["lift_cylinder"].flow + run.actuators["jib_cylinder"].flow
    np.testing.assert_allclose(run.pumps["pump"].flow, cylinders, rtol=1e-12, atol=1e-15)
    assert np.max(run.actuators["slew_motor"].flow) > 0
    assert f"Note: {note}." in _terminal(case, run)
