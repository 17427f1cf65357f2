"""Load-sensing pumps in machine files and parameters: every field checked with its unit and
bounds, every mistake one paragraph naming the file and the field, the study paths."""

from __future__ import annotations

import copy
import subprocess
import sys

import pytest
from load_sensing_cases import DATA, read

from hydrotraj import api
from hydrotraj.errors import InputError
from hydrotraj.plant.params import LoadSensingPumpParams, ParameterError

MACHINE = DATA / "load_sensing" / "machine.yaml"


@pytest.fixture(scope="module")
def machine() -> dict:
    return read(MACHINE)


def _task() -> dict:
    import yaml

    from hydrotraj.files.examples import example_text

    return yaml.safe_load(example_text("task.yaml"))


def _refused(machine: dict, change, field: str, *words: str) -> str:
    edited = copy.deepcopy(machine)
    change(edited)
    with pytest.raises(InputError) as err:
        api.case_from_dicts(edited, _task())
    message = str(err.value)
    assert f": {field}:" in message, message
    for word in words:
        assert word in message, message
    assert "\n" not in message
    return message


def _section(m: dict, name: str = "lift_cylinder") -> dict:
    return m["pumps"][0]["sections"][name]


def test_the_variant_loads_with_its_sections(machine: dict) -> None:
    case = api.case_from_dicts(machine, _task())
    pump = case.params.pump("main_pump")
    assert isinstance(pump, LoadSensingPumpParams)
    assert pump.standby_pa == 25e5 and pump.margin_pa == 20e5
    lift = pump.section("lift_cylinder")
    assert lift.compensator == "post" and lift.metering_pa == 12e5
    assert lift.counterbalance.side == "piston" and lift.counterbalance.pilot_ratio == 3
    assert lift.counterbalance.setting_pa == 280e5
    # A pump without a type is the ideal one, as before.
    ideal = api.load_case(None, None).params.pump("main_pump")
    assert type(ideal).__name__ == "PumpParams" and ideal.type == "ideal"


@pytest.mark.parametrize(
    ("change", "field", "words"),
    [
        (
            lambda m: _section(m)["counterbalance"].update(pilot_ratio=0.1),
            "pumps[0].sections.lift_cylinder.counterbalance.pilot_ratio",
            ("between 0.5 and 100",),
        ),
        (
            lambda m: _section(m)["counterbalance"].update(setting=280),
            "pumps[0].sections.lift_cylinder.counterbalance.setting",
            ("no unit", "bar"),
        ),
        (
            lambda m: _section(m)["counterbalance"].update(side="top"),
            "pumps[0].sections.lift_cylinder.counterbalance.side",
            ("piston", "rod"),
        ),
        (
            lambda m: _section(m).update(metering_pressure_drop="30 bar"),
            "pumps[0].sections.lift_cylinder.metering_pressure_drop",
            ("margin",),
        ),
        (
            lambda m: _section(m).update(metering_pressure_drop="12"),
            "pumps[0].sections.lift_cylinder.metering_pressure_drop",
            ("no unit",),
        ),
        (
            lambda m: _section(m).update(compensator="pre"),
            "pumps[0].sections.lift_cylinder.compensator",
            ("one compensator kind",),
        ),
        (
            lambda m: _section(m).update(compensater="post"),
            "pumps[0].sections.lift_cylinder.compensater",
            ("unknown field", "compensator"),
        ),
        (
            lambda m: m["pumps"][0]["sections"].pop("jib_cylinder"),
            "pumps[0].sections",
            ("jib_cylinder", "one per fed actuator"),
        ),
        (
            lambda m: m["pumps"][0]["sections"].update(
                slew_motor={"metering_pressure_drop": "5 bar"}
            ),
            "pumps[0].sections.slew_motor",
            ("not among",),
        ),
        (
            lambda m: _section(m, "rotator_motor").update(
                counterbalance={"side": "rod", "pilot_ratio": 3, "setting": "200 bar"}
            ),
            "pumps[0].sections.rotator_motor.counterbalance",
            ("motor",),
        ),
        (
            lambda m: m["pumps"][0].update(standby_pressure="240 bar"),
            "pumps[0].standby_pressure",
            ("below the relief",),
        ),
        (
            lambda m: m["pumps"][0].update(standby_pressure=25),
            "pumps[0].standby_pressure",
            ("no unit",),
        ),
        (
            lambda m: m["pumps"][0].update(type="sensing"),
            "pumps[0].type",
            ("'ideal' or 'load_sensing'", "'sensing'"),
        ),
        (lambda m: m["pumps"][0].pop("sections"), "pumps[0].sections", ("required",)),
    ],
)
def test_each_mistake_names_its_field(machine: dict, change, field: str, words) -> None:
    _refused(machine, change, field, *words)


def test_an_ideal_pump_has_no_sections(machine: dict) -> None:
    def ideal(m: dict) -> None:
        m["pumps"][0]["type"] = "ideal"

    _refused(machine, ideal, "pumps[0].sections", "unknown field")


def test_parameters_by_their_study_paths(machine: dict) -> None:
    case = api.case_from_dicts(machine, _task())
    params = case.params
    paths = params.paths()
    for path in (
        "pumps.main_pump.standby_pressure",
        "pumps.main_pump.sections.lift_cylinder.metering_pressure_drop",
        "pumps.main_pump.sections.lift_cylinder.counterbalance.pilot_ratio",
        "pumps.main_pump.sections.lift_cylinder.counterbalance.setting",
    ):
        assert path in paths
    changed = params.replace_many(
        {
            "pumps.main_pump.standby_pressure": "22 bar",
            "pumps.main_pump.sections.lift_cylinder.counterbalance.pilot_ratio": 4.5,
            "pumps.main_pump.sections.lift_cylinder.counterbalance.setting": "300 bar",
        }
    )
    assert changed.get("pumps.main_pump.standby_pressure") == 22e5
    assert changed.get("pumps.main_pump.sections.lift_cylinder.counterbalance.pilot_ratio") == 4.5
    valve = changed.pump("main_pump").section("lift_cylinder").counterbalance
    assert (valve.pilot_ratio, valve.setting_pa) == (4.5, 300e5)
    assert (
        params.field("pumps.main_pump.sections.lift_cylinder.counterbalance.setting").bounds.unit
        == "bar"
    )
    # The pilot ratio changes the pump's pressure when the boom is lowered: the case runs.
    run = api.check(
        case.replace("pumps.main_pump.sections.lift_cylinder.counterbalance.pilot_ratio", 8),
        10.0,
        shortest=False,
    )
    slower = api.check(case, 10.0, shortest=False)
    assert run.energy.kinds["counterbalance"] < slower.energy.kinds["counterbalance"]
    for path, value, words in (
        (
            "pumps.main_pump.sections.lift_cylinder.counterbalance.pilot_ratio",
            200,
            "between 0.5 and 100",
        ),
        ("pumps.main_pump.sections.lift_cylinder.metering_pressure_drop", "25 bar", "margin"),
        (
            "pumps.main_pump.sections.rotator_motor.counterbalance.setting",
            "100 bar",
            "unknown parameter",
        ),
        ("pumps.main_pump.sections.nothing.metering_pressure_drop", "5 bar", "unknown parameter"),
    ):
        with pytest.raises(ParameterError) as err:
            params.replace(path, value)
        assert words in str(err.value), str(err.value)
    with pytest.raises(InputError) as err, api.input_errors(case):
        case.params.replace(
            "pumps.main_pump.sections.lift_cylinder.metering_pressure_drop", "25 bar"
        )
    assert "pumps[0].sections.lift_cylinder.metering_pressure_drop" in str(err.value)


def test_the_command_line_refuses_a_bad_section_with_exit_2(tmp_path, machine: dict) -> None:
    import yaml

    bad = copy.deepcopy(machine)
    _section(bad)["counterbalance"]["pilot_ratio"] = 0
    path = tmp_path / "machine.yaml"
    path.write_text(yaml.safe_dump(bad), encoding="utf-8")
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "hydrotraj",
            "check",
            str(path),
            str(DATA.parent.parent / "src/hydrotraj/examples/loader_crane/task.yaml"),
        ],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 2
    assert "Traceback" not in done.stderr
    assert "pumps[0].sections.lift_cylinder.counterbalance.pilot_ratio" in done.stderr


def test_the_shipped_variant_is_the_tests_one() -> None:
    from importlib import resources

    shipped = resources.files("hydrotraj").joinpath(
        "examples/loader_crane/machine_load_sensing.yaml"
    )
    case = api.load_case(str(shipped), None)
    assert case.params == api.load_case(MACHINE, None).params


def test_example_write_writes_the_variant_beside_the_others(tmp_path) -> None:
    from hydrotraj.files.examples import LOAD_SENSING, write_example

    machine, task, _ = write_example(tmp_path)
    written = tmp_path / LOAD_SENSING
    assert api.load_case(written, task).params == api.load_case(MACHINE, None).params
    assert api.load_case(machine, task).params.pump("main_pump").type == "ideal"
