"""Machine assembly: every independent joint has exactly one drive; twin cylinders; pumps."""

from __future__ import annotations

import copy

import numpy as np
import pytest

from hydrotraj import config, pipeline
from hydrotraj.errors import InputError
from hydrotraj.machine import build_machine


@pytest.fixture(scope="module")
def example_data() -> dict:
    return config.parse_yaml(config.example_text("machine.yaml"), "m.yaml")


@pytest.fixture(scope="module")
def task() -> config.TaskSpec:
    return config.task_from_dict(config.parse_yaml(config.example_text("task.yaml"), "t"), "t")


def _build(data: dict):
    return build_machine(config.machine_from_dict(data, "m.yaml"), "m.yaml")


def test_a_joint_without_actuator_is_refused(example_data: dict) -> None:
    data = copy.deepcopy(example_data)
    del data["actuators"][0]
    data["pumps"][0]["feeds"].remove("lift_cylinder")
    with pytest.raises(InputError) as caught:
        _build(data)
    assert caught.value.field == "actuators"
    assert "boom" in caught.value.problem


def test_two_actuators_on_one_joint_are_refused_with_a_hint(example_data: dict) -> None:
    data = copy.deepcopy(example_data)
    data["actuators"].append({**data["actuators"][0], "name": "lift2"})
    data["pumps"][0]["feeds"].append("lift2")
    with pytest.raises(InputError) as caught:
        _build(data)
    assert caught.value.field == "actuators[4].joint"
    assert "count: 2" in caught.value.problem


def test_no_hydraulics_is_a_kinematic_model_but_not_a_check(example_data: dict, task) -> None:
    data = {k: v for k, v in example_data.items() if k not in ("actuators", "pumps")}
    machine = _build(data)
    assert machine.actuators == ()
    with pytest.raises(InputError) as caught:
        pipeline.prepare(machine, task, "t")
    assert caught.value.field == "actuators"


def test_twin_cylinders_halve_the_pressure_and_double_the_flow(example_data: dict, task) -> None:
    """Two identical cylinders share the force: with no return pressure, p halves, Q doubles."""
    twin = copy.deepcopy(example_data)
    twin["actuators"][0]["count"] = 2
    one = pipeline.evaluate(pipeline.prepare(_build(example_data), task), 10.0)
    two = pipeline.evaluate(pipeline.prepare(_build(twin), task), 10.0)
    a, b = one.actuators["lift_cylinder"], two.actuators["lift_cylinder"]
    np.testing.assert_allclose(b.pressure, a.pressure / 2, rtol=1e-12)
    np.testing.assert_allclose(b.flow, 2 * a.flow, rtol=1e-12)
    np.testing.assert_allclose(b.force, a.force / 2, rtol=1e-12)
    np.testing.assert_allclose(b.drive_max, 2 * a.drive_max, rtol=1e-12)


def test_pump_speed_in_rpm_gives_displacement_times_turns(example_data: dict) -> None:
    data = copy.deepcopy(example_data)
    pump = data["pumps"][0]
    del pump["max_flow"]
    pump.update({"displacement": "62.5 cm3/rev", "speed": "2000 rpm", "eta_v": 0.95})
    machine = _build(data)
    # 62.5 cm³ × 2000 / min × 0.95 = 118.75 L/min.
    assert machine.pumps[0].max_flow_m3s * 6e4 == pytest.approx(118.75, rel=1e-12)


def test_a_motor_on_a_sliding_joint_is_refused(example_data: dict) -> None:
    data = copy.deepcopy(example_data)
    data["dh"]["joints"][4]["type"] = "prismatic"
    with pytest.raises(InputError) as caught:
        _build(data)
    assert caught.value.field == "actuators[3].joint"
    assert "slides" in caught.value.problem


def test_twin_motors_halve_the_pressure_and_double_the_flow(example_data: dict, task) -> None:
    twin = copy.deepcopy(example_data)
    twin["actuators"][2]["count"] = 2
    one = pipeline.evaluate(pipeline.prepare(_build(example_data), task), 10.0)
    two = pipeline.evaluate(pipeline.prepare(_build(twin), task), 10.0)
    a, b = one.actuators["slew_motor"], two.actuators["slew_motor"]
    np.testing.assert_allclose(b.pressure, a.pressure / 2, rtol=1e-12)
    np.testing.assert_allclose(b.flow, 2 * a.flow, rtol=1e-12)


def test_component_names_are_distinct(example_data: dict) -> None:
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
