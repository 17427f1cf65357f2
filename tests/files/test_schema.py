"""Machine and task files: validation, SI values, and errors that name file and field."""

from __future__ import annotations

import copy
import math
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from hydrotraj.errors import InputError, format_location
from hydrotraj.files import build, schema
from hydrotraj.files.build import load_plant, load_task_spec
from hydrotraj.files.examples import example_text
from hydrotraj.files.reading import parse_yaml
from hydrotraj.plant.params import box_inertia
from hydrotraj.plant.plant import Plant

DATA = Path(__file__).parents[1] / "data"
BAD = DATA / "bad"
CASES: dict[str, dict[str, str]] = yaml.safe_load((BAD / "cases.yaml").read_text("utf-8"))


def _load(path: Path) -> object:
    if path.name.startswith("machine_"):
        return load_plant(path)
    return load_task_spec(path)


# --- good files -------------------------------------------------------------------------------


def test_base_files_used_by_the_bad_cases_are_valid() -> None:
    plant = load_plant(DATA / "base_machine.yaml")
    assert plant.chain.joint_names == ("slew", "boom", "level")
    task = load_task_spec(DATA / "base_task.yaml")
    assert [p.name for p in task.path] == ["A", "B", "C"]


def test_example_machine_values_are_si(example_plant: Plant) -> None:
    spec = schema.machine_from_dict(parse_yaml(example_text("machine.yaml"), "m"))
    assert spec.gravity_vector() == pytest.approx([0.0, 0.0, -9.81])
    lift = spec.actuators[0]
    assert (lift.bore, lift.rod, lift.closed_length, lift.stroke) == pytest.approx(
        (0.100, 0.060, 1.00, 0.65)
    )
    slew = spec.actuators[2]
    assert slew.displacement == pytest.approx(80e-6)
    assert slew.gear_ratio == 40
    pump = spec.pumps[0]
    assert pump.max_flow == pytest.approx(125e-3 / 60)
    assert pump.relief_pressure == pytest.approx(230e5)
    assert pump.max_power == pytest.approx(45e3)
    boom = spec.dh.joints[1]
    assert boom.alpha == pytest.approx(math.pi / 2)
    assert boom.limits == pytest.approx((-math.pi / 18, 85 * math.pi / 180))
    # Box inertia of the boom by hand: (400/12) (b²+c², a²+c², a²+b²), box 3.5 x 0.35 x 0.3 m.
    expected = 400 / 12 * np.diag([0.35**2 + 0.3**2, 3.5**2 + 0.3**2, 3.5**2 + 0.35**2])
    assert boom.body.inertia_matrix() == pytest.approx(expected, rel=1e-12)
    pump_of_slew = example_plant.pump_of("slew_motor")
    assert pump_of_slew is not None and pump_of_slew.name == "slew_pump"


def test_example_task_values_are_si(example_task_spec: schema.TaskSpec) -> None:
    assert example_task_spec.load.mass == 800
    assert example_task_spec.path[1].yaw == pytest.approx(math.pi / 4)
    assert example_task_spec.timing.point_fractions() == pytest.approx([0, 0.4, 1])
    assert example_task_spec.timing.total_durations() == [6, 10]
    assert example_task_spec.trajectory.sample_rate == 200
    assert example_task_spec.ik.branch == {"jib": "negative"}


def test_box_inertia_closed_form() -> None:
    inertia = box_inertia(12.0, (1.0, 2.0, 3.0))
    assert inertia == pytest.approx(np.diag([13.0, 10.0, 5.0]), rel=1e-15)


def test_absolute_times_give_fractions() -> None:
    timing = schema.TimingSpec(times=["0 s", "1.5 s", "6 s"])
    assert timing.point_fractions() == pytest.approx([0, 0.25, 1])
    assert timing.total_durations() == [6.0]


# --- bad files, table-driven ------------------------------------------------------------------


def test_every_bad_file_has_an_expected_error() -> None:
    files = {p.name for p in BAD.glob("*.yaml")} - {"cases.yaml"}
    assert files == set(CASES)
    assert len(files) >= 25


def _bad_file_error(name: str) -> InputError:
    """The error of a bad file, with every check of the table but the exact field."""
    expected = CASES[name]
    path = BAD / name
    with pytest.raises(InputError) as caught:
        _load(path)
    err = caught.value
    message = str(err)
    assert expected["contains"] in err.problem, message
    assert err.source == str(path)
    assert name in message
    assert "\n" not in message, "the message must be one paragraph"
    where = f"{path}: {err.field}" if err.field else str(path)
    assert message == f"{where}: {err.problem}"
    return err


@pytest.mark.parametrize("name", sorted(CASES))
def test_bad_file_is_reported_with_file_and_field(name: str) -> None:
    err = _bad_file_error(name)
    assert err.field == CASES[name]["field"], str(err)


def test_missing_file_is_an_input_error(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="not found"):
        load_plant(tmp_path / "nowhere.yaml")
    with pytest.raises(InputError, match="not found"):
        load_task_spec(tmp_path / "nowhere.yaml")


def test_missing_urdf_file_is_an_input_error(tmp_path: Path) -> None:
    path = tmp_path / "m.yaml"
    path.write_text("urdf: {file: missing.urdf}\n")
    with pytest.raises(InputError) as caught:
        load_plant(path)
    assert caught.value.field == "urdf.file"


# --- fuzzing ----------------------------------------------------------------------------------

NASTY_VALUES = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(min_value=-(10**30), max_value=10**30),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([math.nan, math.inf, -math.inf, -1.0, 0.0, 1e308, -1e308, 1e-308, 10**400]),
    st.sampled_from(
        ["230 kg", "-5 m", "nan bar", "inf m", "1e308 m", "0 m", "1 m", "40:1", "0:0", "95 %"]
    ),
    st.text(max_size=12),
    st.lists(st.one_of(st.floats(), st.text(max_size=4)), max_size=4),
    st.dictionaries(st.text(max_size=5), st.integers(), max_size=3),
)


def _node_paths(node: Any, prefix: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    paths = [prefix]
    if isinstance(node, dict):
        for key, value in node.items():
            paths += _node_paths(value, (*prefix, key))
    elif isinstance(node, list):
        for i, value in enumerate(node):
            paths += _node_paths(value, (*prefix, i))
    return paths


def _negated(value: Any) -> Any:
    if isinstance(value, bool):
        return not value
    if isinstance(value, int | float):
        return -value
    if isinstance(value, str):
        return value[1:] if value.startswith("-") else f"-{value}"
    return value


@st.composite
def mutated(draw: st.DrawFn, base: dict[str, Any]) -> dict[str, Any]:
    """``base`` with 1-3 random edits: drop or rename a key, replace or negate a value."""
    data = copy.deepcopy(base)
    for _ in range(draw(st.integers(min_value=1, max_value=3))):
        paths = [p for p in _node_paths(data) if p]
        if not paths:
            break
        path = draw(st.sampled_from(paths))
        parent: Any = data
        for key in path[:-1]:
            parent = parent[key]
        last = path[-1]
        op = draw(st.sampled_from(["drop", "rename", "replace", "negate"]))
        if op == "drop":
            del parent[last]
        elif op == "rename" and isinstance(parent, dict):
            new = draw(st.one_of(st.just(f"{last}x"), st.just(str(last)[:-1]), st.text(max_size=8)))
            parent[new] = parent.pop(last)
        elif op == "negate":
            parent[last] = _negated(parent[last])
        else:
            parent[last] = draw(NASTY_VALUES)
    return data


EXAMPLE_MACHINE = parse_yaml(example_text("machine.yaml"), "example")
EXAMPLE_TASK = parse_yaml(example_text("task.yaml"), "example")
EXAMPLE_TASK_SPEC = schema.task_from_dict(EXAMPLE_TASK, "task.yaml")
FUZZ = settings(max_examples=250, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def _build_machine_or_input_error(data: Any) -> None:
    """The machine (its plant, and its parameters checked against it) or an InputError."""
    try:
        if not isinstance(data, dict):
            raise InputError("fuzz.yaml", "", "not a mapping")
        spec = schema.machine_from_dict(data, "fuzz.yaml")
        case = build.case_from_specs(spec, EXAMPLE_TASK_SPEC, "fuzz.yaml", "task.yaml")
    except InputError as err:
        assert err.source == "fuzz.yaml"
        return
    assert isinstance(case.plant, Plant)
    assert np.all(np.isfinite(case.plant.coupling.G))


def _machine_with(path: tuple[Any, ...], value: Any) -> dict[str, Any]:
    data = copy.deepcopy(EXAMPLE_MACHINE)
    node = data
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value
    return data


@FUZZ
@given(mutated(EXAMPLE_MACHINE))
# What the random runs found, kept as explicit examples (CI runs derandomized):
# a bore that overflowed the cylinder's capacity, and a coupling factor that made the IK's
# matrix singular.
@example(_machine_with(("actuators", 0, "bore"), "1.34e154 m"))
@example(_machine_with(("couplings", 0, "masters", "boom"), -1e9))
def test_fuzzed_machine_builds_or_raises_input_error(data: dict[str, Any]) -> None:
    _build_machine_or_input_error(data)


@FUZZ
@given(mutated(EXAMPLE_TASK))
def test_fuzzed_task_validates_or_raises_input_error(data: dict[str, Any]) -> None:
    try:
        task = schema.task_from_dict(data, "fuzz.yaml")
    except InputError as err:
        assert err.source == "fuzz.yaml"
        return
    assert len(task.timing.point_fractions()) == len(task.path)


EXAMPLE_MACHINE_TEXT = example_text("machine.yaml")


@st.composite
def broken_text(draw: st.DrawFn) -> str:
    """The example machine text with a slice replaced by random characters."""
    text = EXAMPLE_MACHINE_TEXT
    start = draw(st.integers(min_value=0, max_value=len(text)))
    stop = draw(st.integers(min_value=start, max_value=min(len(text), start + 40)))
    filler = draw(
        st.one_of(st.text(max_size=10), st.sampled_from(["{", "[", ":", "- ", "\t", "'"]))
    )
    return text[:start] + filler + text[stop:]


@FUZZ
@given(st.one_of(broken_text(), st.text(max_size=60)))
def test_broken_yaml_text_raises_input_error_only(text: str) -> None:
    try:
        data = parse_yaml(text, "fuzz.yaml")
    except InputError as err:
        assert err.source == "fuzz.yaml"
        return
    _build_machine_or_input_error(data)


@pytest.mark.parametrize("box", [["1e308 m", "0.6 m", "0.15 m"], ["1e200 m", "0.6 m", "0.15 m"]])
def test_huge_box_is_an_input_error(box: list[Any]) -> None:
    # A box edge of 1e200 m is finite, but its inertia (m/12)(a² + ...) overflows to inf.
    data = copy.deepcopy(EXAMPLE_MACHINE)
    data["dh"]["joints"][3]["body"]["box"] = box
    _build_machine_or_input_error(data)


@pytest.mark.parametrize(
    "timing", [{"fractions": [], "durations": ["6 s"]}, {"times": []}, {"times": ["0 s"]}]
)
def test_empty_timing_lists_are_input_errors(timing: dict[str, Any]) -> None:
    data = copy.deepcopy(EXAMPLE_TASK)
    data["timing"] = timing
    with pytest.raises(InputError) as caught:
        schema.task_from_dict(data, "task.yaml")
    assert caught.value.field.startswith("timing")


def _telescope(offset: str) -> dict[str, Any]:
    body = {"mass": "10 kg", "box": ["0.1 m", "0.1 m", "0.1 m"]}
    return {
        "dh": {
            "convention": "modified",
            "joints": [
                {"name": "boom", "alpha": "90 deg", "body": {"name": "b1", **body}},
                {"name": "tele", "type": "prismatic", "body": {"name": "b2", **body}},
                {"name": "tele2", "type": "prismatic", "body": {"name": "b3", **body}},
            ],
        },
        "couplings": [{"joint": "tele2", "offset": offset, "masters": {"tele": 1.0}}],
    }


def test_coupling_offset_takes_the_unit_of_the_coupled_joint() -> None:
    spec = schema.machine_from_dict(_telescope("100 mm"), "tele.yaml")
    plant = build.build_plant(spec, "tele.yaml")
    assert plant.coupling.q0[2] == pytest.approx(0.1)
    with pytest.raises(InputError) as caught:
        build.build_plant(schema.machine_from_dict(_telescope("10 deg"), "tele.yaml"), "tele.yaml")
    assert caught.value.field == "couplings[0].offset"


def test_yaml_merge_keys_still_work_and_may_be_overridden() -> None:
    text = "base: &m {bore: 100 mm, rod: 60 mm}\nother:\n  <<: *m\n  rod: 50 mm\n"
    assert parse_yaml(text, "m.yaml")["other"] == {"bore": "100 mm", "rod": "50 mm"}


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("a: 1\nb: 2\na: 3\n", "'a' is given twice"),
        ("body: {name: c, [0.5 m, 0.5 m, 2.0 m]}\n", "where a key was expected"),
    ],
)
def test_repeated_or_unhashable_keys_are_input_errors(text: str, expected: str) -> None:
    with pytest.raises(InputError) as caught:
        parse_yaml(text, "m.yaml")
    assert expected in caught.value.problem and "line" in caught.value.field


def test_a_missing_quantity_says_what_it_should_hold() -> None:
    data = parse_yaml(example_text("machine.yaml"), "m.yaml")
    del data["pumps"][0]["relief_pressure"]
    with pytest.raises(InputError) as caught:
        schema.machine_from_dict(data, "m.yaml")
    assert caught.value.field == "pumps[0].relief_pressure"
    assert "expected a pressure such as '230 bar'" in caught.value.problem


# --- units are required -----------------------------------------------------------------------

YamlPath = tuple[str | int, ...]


def _leaves(node: Any, path: YamlPath = ()) -> Iterator[tuple[YamlPath, Any]]:
    """(path, value) of every scalar in a YAML tree."""
    if isinstance(node, dict):
        for key, value in node.items():
            yield from _leaves(value, (*path, key))
    elif isinstance(node, list):
        for i, value in enumerate(node):
            yield from _leaves(value, (*path, i))
    else:
        yield path, node


def _nonzero_number_of(value: Any) -> float | None:
    """The number of a quantity string ``"<number> <unit>"`` other than 0, else None."""
    if not isinstance(value, str):
        return None
    number, _, unit = value.strip().partition(" ")
    try:
        magnitude = float(number)
    except ValueError:
        return None
    return magnitude if unit.strip() and magnitude != 0 else None


def _quantity_leaves() -> list[Any]:
    """One case per quantity of the example's files that carries a unit and is not 0."""
    cases = []
    for name in ("machine.yaml", "task.yaml"):
        for path, value in _leaves(parse_yaml(example_text(name), name)):
            number = _nonzero_number_of(value)
            if number is None:
                continue
            field = format_location(path)
            cases.append(pytest.param(name, path, number, id=f"{name}:{field}"))
    return cases


@pytest.mark.parametrize(("name", "path", "number"), _quantity_leaves())
def test_a_bare_number_in_a_dimensional_field_of_the_example_is_refused_with_its_path(
    name: str, path: YamlPath, number: float
) -> None:
    """``bore: 100`` is no 100 m bore: the number is refused, at its field, for want of a unit."""
    data = parse_yaml(example_text(name), name)
    node = data
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = number
    with pytest.raises(InputError) as caught:
        if name == "machine.yaml":
            spec = schema.machine_from_dict(data, name)
            # Coupling offsets and length-table angles take their joint's unit: build checks them.
            build.case_from_specs(spec, EXAMPLE_TASK_SPEC, name, "task.yaml")
        else:
            schema.task_from_dict(data, name)
    err = caught.value
    assert err.source == name
    assert "has no unit" in err.problem, str(err)
    assert err.field == format_location(path), str(err)


@pytest.mark.parametrize(
    ("gravity", "field", "problem"),
    [
        (["0 m/s^2", "0 m/s^2", -9.81], "gravity[2]", "-9.81 has no unit"),
        (9.81, "gravity", "9.81 has no unit"),
        ("x", "gravity", "expected a number and a unit"),
    ],
)
def test_a_scalar_or_vector_field_reports_the_branch_its_value_took(
    gravity: Any, field: str, problem: str
) -> None:
    """``gravity`` is a number or a 3-vector: an error is about the form the value has, not
    the other one (no "should be a valid tuple" for a number, no "found a list" for a list)."""
    data = parse_yaml(example_text("machine.yaml"), "machine.yaml")
    data["gravity"] = gravity
    with pytest.raises(InputError) as caught:
        schema.machine_from_dict(data, "machine.yaml")
    assert caught.value.field == field
    assert caught.value.problem.startswith(problem), str(caught.value)
    assert "Also" not in caught.value.problem, str(caught.value)


@pytest.mark.parametrize("quoted", ["5", " 5 ", "1e2", "-3.5"])
def test_a_quoted_number_is_a_bare_number_too(quoted: str) -> None:
    """``bore: "5"`` in YAML is a string holding a number without a unit: refused like
    ``bore: 5`` (it would be a 5 m bore), not parsed as a quantity in SI."""
    data = parse_yaml(example_text("machine.yaml"), "machine.yaml")
    data["actuators"][1]["bore"] = quoted
    with pytest.raises(InputError) as caught:
        schema.machine_from_dict(data, "machine.yaml")
    assert caught.value.field == "actuators[1].bore"
    assert caught.value.problem.startswith(f"'{quoted.strip()}' has no unit"), str(caught.value)


@pytest.mark.parametrize(
    ("key", "hint"),
    [
        ("sphere", ""),  # not 'speed', a joint's field: none of an obstacle's is near
        ("colour", ""),  # not 'coupler', a four-bar's
        ("boxx", "; did you mean 'box'?"),
        ("clearence", "; did you mean 'clearance'?"),
    ],
)
def test_an_unknown_field_is_matched_against_the_fields_of_its_own_mapping(
    key: str, hint: str
) -> None:
    task = yaml.safe_load(example_text("task.yaml"))
    task["obstacles"] = [{"name": "a", "ground": {"z": "0 m"}, key: "1 m"}]
    with pytest.raises(InputError) as caught:
        schema.task_from_dict(task, "task.yaml")
    assert caught.value.field == f"obstacles[0].{key}"
    assert caught.value.problem.startswith(f"unknown field '{key}'{hint}")
