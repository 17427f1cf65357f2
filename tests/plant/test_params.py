"""Flat parameters: replace by the paths users write in files, validated as the files are."""

from __future__ import annotations

import copy
import math
import pickle

import pytest
from quantities import quantity

from hydrotraj.case import Case
from hydrotraj.errors import InputError
from hydrotraj.files import build, examples
from hydrotraj.files.reading import parse_yaml
from hydrotraj.files.schema import machine_from_dict, task_from_dict
from hydrotraj.plant.params import (
    CYLINDER_FIELDS,
    LOAD_FIELDS,
    MOTOR_FIELDS,
    PUMP_FIELDS,
    ParameterError,
    ParamField,
    Params,
)


@pytest.fixture(scope="module")
def params(example_case: Case) -> Params:
    return example_case.params


def test_replace_takes_units_or_si_numbers_and_leaves_the_original(params: Params) -> None:
    bigger = params.replace("actuators.lift_cylinder.bore", "125 mm")
    assert bigger.actuator("lift_cylinder").bore_m == pytest.approx(0.125, rel=1e-15)
    assert params.actuator("lift_cylinder").bore_m == pytest.approx(0.100, rel=1e-15)
    assert params.replace("actuators.lift_cylinder.bore", 0.125) == bigger
    flow = params.replace("pumps.main_pump.max_flow", "150 L/min")
    assert flow.pump("main_pump").max_flow_m3s == pytest.approx(150e-3 / 60, rel=1e-15)
    assert params.replace("load.mass", "1.6 t").load.mass_kg == pytest.approx(1600.0)


def test_get_reads_back_every_path_and_replace_with_it_changes_nothing(params: Params) -> None:
    for path in params.paths():
        value = params.get(path)
        if value is None:
            continue
        if path == "load.inertia.ixx" or path.startswith("load.inertia"):
            continue  # the example's load is a box: no explicit inertia to read back
        assert params.replace(path, value) == params, path


@pytest.mark.parametrize(
    ("path", "value", "field", "words"),
    [
        ("load.mass", "-800 kg", "load.mass", ["between 1e-09 kg and 1 000 000 kg"]),
        ("load.mass", "800 m", "load.mass", ["mass"]),
        ("actuators.lift_cylinder.bore", "55 mm", "actuators.lift_cylinder.rod", ["smaller"]),
        # The example's lift cylinder is 1.00 m closed: a stroke as long or longer is a slip.
        ("actuators.lift_cylinder.stroke", "1.65 m", "actuators.lift_cylinder.stroke",
         ["shorter than the closed length (1 m)", "rod guide"]),
        ("actuators.lift_cylinder.stroke", "1.00 m", "actuators.lift_cylinder.stroke",
         ["shorter than the closed length"]),
        ("actuators.jib_cylinder.closed_length", "0.6 m", "actuators.jib_cylinder.stroke",
         ["stroke (0.65 m)"]),
        ("actuators.lift_cylinder.eta_m", 1.2, "actuators.lift_cylinder.eta_m",
         ["between 0.01 and 1"]),
        ("actuators.lift_cylinder.count", 2.5, "actuators.lift_cylinder.count", ["whole"]),
        ("actuators.lift_cylinder.count", True, "actuators.lift_cylinder.count", ["whole"]),
        ("actuators.slew_motor.gear_ratio", "0:1", "actuators.slew_motor.gear_ratio", ["number"]),
        ("pumps.main_pump.max_flow", math.nan, "pumps.main_pump.max_flow", ["finite"]),
        ("pumps.main_pump.speed", "2000 rpm", "pumps.main_pump.max_flow", ["displacement"]),
        ("load.box", ["1 m", "1 m"], "load.box", ["three"]),
        ("load.inertia.ixx", 5.0, "load.inertia.ixx", ["box"]),
        ("actuators.lift_cylinder.bor", 0.1, "actuators.lift_cylinder.bor",
         ["'actuators.lift_cylinder.bore'"]),
        ("pumps.nopump.max_flow", 0.1, "pumps.nopump.max_flow", ["unknown parameter"]),
    ],
)  # fmt: skip
def test_bad_values_are_errors_naming_the_path(
    params: Params, path: str, value: object, field: str, words: list[str]
) -> None:
    with pytest.raises(ParameterError) as caught:
        params.replace(path, value)
    assert caught.value.field == field
    for word in words:
        assert word in caught.value.problem, caught.value.problem


def test_load_box_and_inertia_replace_each_other(params: Params) -> None:
    explicit = params.replace("load.inertia", {"ixx": 100.0, "iyy": 120.0, "izz": 150.0})
    assert explicit.load.box_m is None
    assert explicit.replace("load.inertia.iyz", "2 kg m2").load.inertia_kgm2[5] == 2.0
    boxed = explicit.replace("load.box", ["1 m", "2 m", "3 m"])
    assert boxed.load.inertia_kgm2 is None
    # A box's inertia follows the mass, as in the files: (m/12)(b² + c²) about x.
    heavier = boxed.replace("load.mass", "1200 kg")
    assert heavier.load.inertia_matrix()[0, 0] == pytest.approx(1200 / 12 * (4 + 9), rel=1e-15)
    with pytest.raises(ParameterError, match="triangle"):
        params.replace("load.inertia", {"ixx": 1.0, "iyy": 1.0, "izz": 5.0})


def test_a_new_max_flow_replaces_displacement_times_speed(params: Params) -> None:
    pump = params.pump("main_pump")
    by_speed = Params(
        params.actuators,
        tuple(
            type(pump)(
                name=p.name,
                p_relief_pa=p.p_relief_pa,
                displacement_m3=40e-6,
                speed_rps=30.0,
                eta_v=0.9,
            )
            if p.name == "main_pump"
            else p
            for p in params.pumps
        ),
        params.load,
    )
    assert by_speed.pump("main_pump").capacity_flow_m3s == pytest.approx(40e-6 * 30 * 0.9)
    faster = by_speed.replace("pumps.main_pump.speed", "2400 rpm")
    assert faster.pump("main_pump").capacity_flow_m3s == pytest.approx(40e-6 * 40 * 0.9)
    fixed = by_speed.replace("pumps.main_pump.max_flow", "100 L/min")
    assert fixed.pump("main_pump").displacement_m3 is None
    assert fixed.pump("main_pump").capacity_flow_m3s == pytest.approx(100e-3 / 60)


def test_params_pickle_and_compare_by_value(params: Params) -> None:
    again = pickle.loads(pickle.dumps(params))
    assert again == params and hash(again) == hash(params)
    assert len(pickle.dumps(params)) < 4_000


# --- the files and replace accept exactly the same values ------------------------------------

_SECTIONS = {
    "cylinder": (CYLINDER_FIELDS, "machine", ("actuators", 0)),
    "motor": (MOTOR_FIELDS, "machine", ("actuators", 2)),
    "pump": (PUMP_FIELDS, "machine", ("pumps", 0)),
}
_PATHS = {
    "cylinder": "actuators.lift_cylinder",
    "motor": "actuators.slew_motor",
    "pump": "pumps.main_pump",
}


def _outside(spec: ParamField) -> list[object]:
    """Values just below and just above the field's bounds (SI)."""
    low, high = spec.bounds.low, spec.bounds.high
    below = low - 1 if spec.kind == "count" else (low * 0.5 if low > 0 else low - 1.0)
    above = high + 1 if spec.kind == "count" else high * 2
    return [below, above]


_BOUNDED = [
    (section, name, value)
    for section, (fields, _, _) in _SECTIONS.items()
    for name, spec in fields.items()
    if name not in ("displacement", "speed") or section == "motor"
    for value in _outside(spec)
]


def _as_written(spec: ParamField, value: object) -> object:
    """An SI value as a file writes it: with its SI unit, unless it is a plain number."""
    if spec.kind in ("count", "dimensionless"):
        return value
    assert isinstance(value, float)
    return quantity(value, spec.kind)


@pytest.mark.parametrize(("section", "name", "bad"), _BOUNDED)
def test_a_value_out_of_bounds_is_refused_by_the_file_and_by_replace(
    params: Params, section: str, name: str, bad: object
) -> None:
    fields, _, (key, index) = _SECTIONS[section]
    data = parse_yaml(examples.example_text("machine.yaml"), "m.yaml")
    data[key][index][name] = _as_written(fields[name], bad)
    with pytest.raises(InputError) as caught:
        machine_from_dict(copy.deepcopy(data), "m.yaml")
    assert caught.value.field == f"{key}[{index}].{name}"
    assert "between" in caught.value.problem, caught.value.problem
    with pytest.raises(ParameterError) as replaced:
        params.replace(f"{_PATHS[section]}.{name}", bad)
    assert replaced.value.field == f"{_PATHS[section]}.{name}"


@pytest.mark.parametrize("value", ["-1 kg", "0 kg", 0, "nan kg"])
def test_a_bad_load_mass_is_refused_by_the_file_and_by_replace(params: Params, value) -> None:
    data = parse_yaml(examples.example_text("task.yaml"), "t.yaml")
    data["load"]["mass"] = value
    with pytest.raises(InputError) as caught:
        task_from_dict(data, "t.yaml")
    assert caught.value.field == "load.mass"
    with pytest.raises(ParameterError):
        params.replace("load.mass", value)


def test_load_fields_are_in_the_catalogue() -> None:
    assert set(LOAD_FIELDS) == {"mass", "com", "box"}


def test_a_parameter_rule_across_components_is_reported_in_the_file(tmp_path) -> None:
    """A return pressure the pump's relief cannot overcome: found with the plant (the relief is
    the pump's), reported at the actuator's field of the machine file."""
    text = examples.example_text("machine.yaml").replace(
        "    eta_m: 0.95\n  - name: jib_cylinder",
        "    eta_m: 0.95\n    return_pressure: 400 bar\n  - name: jib_cylinder",
    )
    (tmp_path / "machine.yaml").write_text(text)
    with pytest.raises(InputError) as caught:
        build.load_case(tmp_path / "machine.yaml", None)
    assert caught.value.field == "actuators[0].return_pressure"
    assert "pulling force" in caught.value.problem


def test_case_replace_checks_the_plant_and_names_the_change(example_case: Case) -> None:
    """A return pressure the pump's relief cannot overcome is refused when it is made, and a
    case changed this way says so in its sources."""
    with pytest.raises(ParameterError, match="pulling force"):
        example_case.replace("actuators.lift_cylinder.return_pressure", "200 bar")
    changed = example_case.replace("pumps.main_pump.max_flow", "90 L/min")
    assert changed.machine_source.endswith("(with pumps.main_pump.max_flow = '90 L/min')")
    assert changed.task_source == example_case.task_source


def test_a_pump_switches_to_displacement_times_speed_with_both(params: Params) -> None:
    switched = params.replace_many(
        {"pumps.main_pump.displacement": "60 cm3/rev", "pumps.main_pump.speed": "2000 rpm"}
    )
    pump = switched.pump("main_pump")
    assert pump.max_flow_m3s is None
    assert pump.capacity_flow_m3s == pytest.approx(60e-6 * 2000 / 60, rel=1e-12)


def test_a_file_with_max_flow_and_a_displacement_is_refused() -> None:
    data = parse_yaml(examples.example_text("machine.yaml"), "m.yaml")
    data["pumps"][0]["displacement"] = "40 cm3/rev"
    with pytest.raises(InputError) as caught:
        machine_from_dict(data, "m.yaml")
    assert caught.value.field == "pumps[0].max_flow"
    assert "not both" in caught.value.problem


def test_optional_fields_take_none_and_numpy_numbers_are_numbers(params: Params) -> None:
    import numpy as np

    assert params.replace("load.inertia", None) == params  # the box stays
    assert (
        params.replace("actuators.lift_cylinder.count", np.int64(2)).actuator("lift_cylinder").count
        == 2
    )
    assert params.replace("load.mass", np.float32(900.0)).load.mass_kg == 900.0
    own = params.replace("actuators.lift_cylinder.relief_pressure", "200 bar")
    assert own.replace("actuators.lift_cylinder.relief_pressure", None) == params


def test_a_study_axis_to_a_stroke_beyond_the_closed_length_is_refused(tmp_path) -> None:
    """The rule is the parameters' own, so a study varying the stroke meets it as a file
    does: at the axis value that breaks it, before any case runs."""
    from hydrotraj.files.examples import write_example
    from hydrotraj.study.spec import load_study

    write_example(tmp_path)
    (tmp_path / "stroke.yaml").write_text(
        "machine: machine.yaml\ntask: task.yaml\n"
        "axes:\n  - path: actuators.lift_cylinder.stroke\n    values: [0.6 m, 1.65 m]\n"
    )
    with pytest.raises(InputError) as caught:
        load_study(tmp_path / "stroke.yaml")
    assert caught.value.field == "axes[0].values[1]"
    assert "shorter than the closed length (1 m)" in caught.value.problem
