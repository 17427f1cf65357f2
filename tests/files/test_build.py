"""Machine assembly: every independent joint has exactly one drive; twin cylinders; pumps."""

from __future__ import annotations

import copy
from typing import Any

import numpy as np
import pytest

from hydrotraj import api
from hydrotraj.errors import InputError
from hydrotraj.files import build, schema
from hydrotraj.files.examples import example_text
from hydrotraj.files.reading import parse_yaml
from hydrotraj.plant.plant import Plant
from hydrotraj.result import Result


@pytest.fixture(scope="module")
def example_data() -> dict[str, Any]:
    return parse_yaml(example_text("machine.yaml"), "m.yaml")


@pytest.fixture(scope="module")
def task() -> schema.TaskSpec:
    return schema.task_from_dict(parse_yaml(example_text("task.yaml"), "t"), "t")


def _spec(data: dict[str, Any]) -> schema.MachineSpec:
    return schema.machine_from_dict(data, "m.yaml")


def _build(data: dict[str, Any]) -> Plant:
    return build.build_plant(_spec(data), "m.yaml")


def _check(data: dict[str, Any], task: schema.TaskSpec, duration_s: float) -> Result:
    case = build.case_from_specs(_spec(data), task, "m.yaml", "t")
    return api.check(case, duration_s)


def test_a_joint_without_actuator_is_refused(example_data: dict[str, Any]) -> None:
    data = copy.deepcopy(example_data)
    del data["actuators"][0]
    data["pumps"][0]["feeds"].remove("lift_cylinder")
    with pytest.raises(InputError) as caught:
        _build(data)
    assert caught.value.field == "actuators"
    assert "boom" in caught.value.problem


def test_two_actuators_on_one_joint_are_refused_with_a_hint(example_data: dict[str, Any]) -> None:
    data = copy.deepcopy(example_data)
    data["actuators"].append({**data["actuators"][0], "name": "lift2"})
    data["pumps"][0]["feeds"].append("lift2")
    with pytest.raises(InputError) as caught:
        _build(data)
    assert caught.value.field == "actuators[4].joint"
    assert "count: 2" in caught.value.problem


def test_no_hydraulics_is_a_kinematic_model(example_data: dict[str, Any]) -> None:
    data = {k: v for k, v in example_data.items() if k not in ("actuators", "pumps")}
    plant = _build(data)
    assert plant.actuators == ()
    assert plant.pumps == ()


def test_no_hydraulics_is_not_a_check(example_data: dict[str, Any], task: schema.TaskSpec) -> None:
    data = {k: v for k, v in example_data.items() if k not in ("actuators", "pumps")}
    with pytest.raises(InputError) as caught:
        _check(data, task, 10.0)
    assert caught.value.field == "actuators"


def test_twin_cylinders_halve_the_pressure_and_double_the_flow(
    example_data: dict[str, Any], task: schema.TaskSpec
) -> None:
    """Two identical cylinders share the force: with no return pressure, p halves, Q doubles."""
    twin = copy.deepcopy(example_data)
    twin["actuators"][0]["count"] = 2
    one = _check(example_data, task, 10.0)
    two = _check(twin, task, 10.0)
    a, b = one.actuators["lift_cylinder"], two.actuators["lift_cylinder"]
    assert a.force is not None and b.force is not None
    np.testing.assert_allclose(b.pressure, a.pressure / 2, rtol=1e-12)
    np.testing.assert_allclose(b.flow, 2 * a.flow, rtol=1e-12)
    np.testing.assert_allclose(b.force, a.force / 2, rtol=1e-12)
    np.testing.assert_allclose(b.drive_max, 2 * a.drive_max, rtol=1e-12)


def test_pump_speed_in_rpm_gives_displacement_times_turns(
    example_data: dict[str, Any], task: schema.TaskSpec
) -> None:
    data = copy.deepcopy(example_data)
    pump = data["pumps"][0]
    del pump["max_flow"]
    pump.update({"displacement": "62.5 cm3/rev", "speed": "2000 rpm", "eta_v": 0.95})
    # Pump sizes are parameters now, not part of the plant.
    params = build.build_params(_spec(data), task)
    # 62.5 cm³ × 2000 / min × 0.95 = 118.75 L/min.
    assert params.pump("main_pump").capacity_flow_m3s * 6e4 == pytest.approx(118.75, rel=1e-12)


def test_a_motor_on_a_sliding_joint_is_refused(example_data: dict[str, Any]) -> None:
    data = copy.deepcopy(example_data)
    data["dh"]["joints"][4]["type"] = "prismatic"
    with pytest.raises(InputError) as caught:
        _build(data)
    assert caught.value.field == "actuators[3].joint"
    assert "slides" in caught.value.problem


def test_twin_motors_halve_the_pressure_and_double_the_flow(
    example_data: dict[str, Any], task: schema.TaskSpec
) -> None:
    twin = copy.deepcopy(example_data)
    twin["actuators"][2]["count"] = 2
    one = _check(example_data, task, 10.0)
    two = _check(twin, task, 10.0)
    a, b = one.actuators["slew_motor"], two.actuators["slew_motor"]
    np.testing.assert_allclose(b.pressure, a.pressure / 2, rtol=1e-12)
    np.testing.assert_allclose(b.flow, 2 * a.flow, rtol=1e-12)


def test_component_names_are_distinct(example_data: dict[str, Any]) -> None:
    data = copy.deepcopy(example_data)
    data["pumps"][1]["name"] = "main_pump"
    with pytest.raises(InputError) as caught:
        _build(data)
    assert caught.value.field == "pumps[1].name"
    data = copy.deepcopy(example_data)
    data["actuators"][2]["name"] = "slew"
    data["pumps"][1]["feeds"] = ["slew"]
    with pytest.raises(InputError) as caught:
        _build(data)
    assert caught.value.field == "actuators[2].name" and "joint" in caught.value.problem
