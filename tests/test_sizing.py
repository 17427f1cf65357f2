"""Sizing advice: every value against full evaluations (it removes its violation, 2 % less
does not), the combined proposal and the written machine through ``check``, the largest
load by bisection checked from both sides."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from hydrotraj import api
from hydrotraj.case import Case
from hydrotraj.errors import InputError
from hydrotraj.files.examples import write_example
from hydrotraj.sizing import ISO_3320_BORES_MM, Sizing, with_load_mass

HYDROTRAJ = [sys.executable, "-m", "hydrotraj"]
TARGET = 6.0


@pytest.fixture(scope="module")
def six(example_case: Case) -> Sizing:
    return api.size(example_case, TARGET)


def _worst(case: Case, params, limit: str, component: str) -> float:
    result = api.evaluate(case.plant, params, case.trajectory(TARGET))
    found = result.limit(limit, component)
    assert found is not None
    return float(np.max(found.ratio))


def test_each_value_removes_its_violation_and_2_percent_less_does_not(
    example_case: Case, six: Sizing
) -> None:
    """At 6 s the main pump's flow, power and pressure and the lift cylinder's pressure are
    exceeded; each of its parameters at the value given removes that violation (with
    everything else held), and 2 % less (a 2 % smaller bore, a 2 % lower relief) does not."""
    assert {(n.limit, n.parameter) for n in six.needs} == {
        ("pump_flow", "pumps.main_pump.max_flow"),
        ("pump_power", "pumps.main_pump.max_power"),
        ("pump_pressure", "pumps.main_pump.relief_pressure"),
        ("actuator_pressure", "actuators.lift_cylinder.relief_pressure"),
        ("actuator_pressure", "actuators.lift_cylinder.bore"),
    }
    for need in six.needs:
        enough = example_case.params.replace(need.parameter, need.needed_si)
        assert _worst(example_case, enough, need.limit, need.component) <= 1 + 1e-9
        short = example_case.params.replace(need.parameter, need.needed_si * 0.98)
        assert _worst(example_case, short, need.limit, need.component) > 1.0
        assert need.needed_si > need.now_si
        # What the table shows (rounded up) is what a file would give, and no less.
        shown = example_case.params.replace(need.parameter, need.to_dict()["needed"])
        assert _worst(example_case, shown, need.limit, need.component) <= 1 + 1e-9


def test_the_bore_is_the_pressure_formula_solved_by_hand(example_case: Case, six: Sizing) -> None:
    """Pushing, p = (F/η + p_t A_r)/A_p with p_t = 0: A_p = F_max / (η p_relief), so the bore
    is √(4 F_max / (π η p_relief)) for the largest pushing rod force."""
    need = next(n for n in six.needs if n.parameter.endswith(".bore"))
    force = six.result.state.actuators["lift_cylinder"].force
    by_hand = math.sqrt(4 * float(np.max(force)) / (math.pi * 0.95 * 230e5))
    assert need.needed_si == pytest.approx(by_hand, rel=1e-9)


def test_a_motor_needs_displacement_in_proportion_to_its_pressure(example_case: Case) -> None:
    case = example_case.replace("actuators.slew_motor.relief_pressure", "60 bar")
    sizing = api.size(case, 10.0)
    need = next(n for n in sizing.needs if n.parameter == "actuators.slew_motor.displacement")
    peak = float(np.max(sizing.result.state.actuators["slew_motor"].pressure))
    assert need.needed_si == pytest.approx(80e-6 * peak / 60e5, rel=1e-12)
    assert need.to_dict()["needed"] == f"{math.ceil(need.needed_si * 1e8) / 100:.2f} cm3/rev"
    enough = case.params.replace(need.parameter, need.to_dict()["needed"])
    result = api.evaluate(case.plant, enough, case.trajectory(10.0))
    assert float(np.max(result.limit("actuator_pressure", "slew_motor").ratio)) <= 1 + 1e-9
    short = case.params.replace(need.parameter, need.needed_si * 0.98)
    result = api.evaluate(case.plant, short, case.trajectory(10.0))
    assert float(np.max(result.limit("actuator_pressure", "slew_motor").ratio)) > 1.0


def test_the_combined_proposal_is_feasible_and_grows_the_pump_with_the_bore(
    example_case: Case, six: Sizing
) -> None:
    grown = api.size(example_case, TARGET, both_ways=False)
    proposal = grown.proposal
    assert proposal is not None and proposal.result.verdict.feasible
    assert set(proposal.changes) == {
        "actuators.lift_cylinder.bore",
        "pumps.main_pump.max_flow",
        "pumps.main_pump.max_power",
    }
    flow_alone = next(n for n in grown.needs if n.parameter == "pumps.main_pump.max_flow")
    # A larger bore needs more flow than the flow violation alone asked for.
    assert proposal.params.pump("main_pump").max_flow_m3s > flow_alone.needed_si
    # Pressures are held at their ratings.
    assert proposal.params.pump("main_pump").p_relief_pa == 230e5


def test_iso_bores_round_up_to_a_standard_size(example_case: Case) -> None:
    sizing = api.size(example_case, TARGET, iso_bores=True)
    assert sizing.proposal is not None and sizing.proposal.result.verdict.feasible
    bore = sizing.proposal.params.actuator("lift_cylinder").bore_m
    assert round(bore * 1e3) in ISO_3320_BORES_MM and bore == pytest.approx(0.125)


def test_the_largest_load_passes_and_2_percent_more_does_not(example_case: Case) -> None:
    sizing = api.size(example_case, 10.0)
    assert sizing.result.verdict.feasible and sizing.proposal is None
    mass = sizing.largest_load_kg
    assert mass is not None and mass > 800.0
    trajectory = example_case.trajectory(10.0)
    plant, params = example_case.plant, example_case.params
    assert api.evaluate(plant, with_load_mass(params, mass), trajectory).verdict.feasible
    heavier = with_load_mass(params, mass * 1.02)
    assert not api.evaluate(plant, heavier, trajectory).verdict.feasible
    assert sizing.shortest_s == pytest.approx(8.2272, abs=1e-3)


def test_at_6_s_no_load_is_light_enough(six: Sizing) -> None:
    """The main pump's flow does not depend on the load: even 1 g exceeds it at 6 s."""
    assert six.largest_load_kg is None and "main_pump flow" in six.load_reason


def test_a_target_beyond_any_component_is_bad_input(example_case: Case) -> None:
    with pytest.raises(InputError) as err:
        api.size(example_case, 0.05)
    assert err.value.field == "--duration" and "out of reach" in err.value.problem


def test_the_written_machine_passes_check_at_the_target(tmp_path: Path) -> None:
    machine, task, _ = write_example(tmp_path, False)
    written = tmp_path / "bigger.yaml"
    args = ["size", str(machine), str(task), "--duration", "6s", "--write-machine", str(written)]
    result = subprocess.run([*HYDROTRAJ, *args, "--json"], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    doc = json.loads(result.stdout)
    assert doc["feasible"] is False and doc["proposal"]["feasible"] is True
    check = subprocess.run(
        [*HYDROTRAJ, "check", str(written), str(task), "-d", "6s", "--json"],
        capture_output=True,
        text=True,
    )
    assert check.returncode == 0, check.stderr
    assert json.loads(check.stdout)["runs"][0]["feasible"] is True
    text = written.read_text()
    # Both ways: the lift cylinder grows, the jib cylinder (pressure to spare) shrinks and
    # the pump needs less flow than for the lift cylinder alone grown (181.7 L/min).
    assert "bore: 103.9 mm" in text and "bore: 64.7 mm" in text
    assert "max_flow: 160.5 L/min" in text
    view = subprocess.run([*HYDROTRAJ, *args[:-2]], capture_output=True, text=True)
    assert "Combined proposal" in view.stdout and "FEASIBLE at 6 s" in view.stdout


def test_bad_sizing_input_exits_2(tmp_path: Path) -> None:
    machine, task, _ = write_example(tmp_path, False)
    for duration in ("0.001s", "0.05s", "fast"):
        result = subprocess.run(
            [*HYDROTRAJ, "size", str(machine), str(task), "--duration", duration],
            capture_output=True,
            text=True,
        )
        assert result.returncode == 2, (duration, result.stderr)
        assert "--duration" in result.stderr and "Traceback" not in result.stderr
    feasible = subprocess.run(
        [*HYDROTRAJ, "size", str(machine), str(task), "-d", "10s", "--write-machine", "x.yaml"],
        capture_output=True,
        text=True,
        cwd=tmp_path,
    )
    assert feasible.returncode == 2 and "nothing to change" in feasible.stderr


def test_a_violation_no_size_removes_is_said_and_the_rest_still_given(example_case: Case) -> None:
    """A boom speed limit of 10 deg/s at 6 s: the pump and cylinder values are still
    given, the joint speed is said to be no matter of size, and no proposal is made."""
    from hydrotraj.files import build, examples
    from hydrotraj.files.reading import parse_yaml
    from hydrotraj.files.schema import machine_from_dict

    data = parse_yaml(examples.example_text("machine.yaml"), "m.yaml")
    data["dh"]["joints"][1]["max_speed"] = "10 deg/s"
    case = build.case_from_specs(machine_from_dict(data, "m.yaml"), build.example_task_spec())
    sizing = api.size(case, TARGET)
    assert sizing.proposal is None
    assert len(sizing.unresolved) == 1 and sizing.unresolved[0].startswith("boom speed")
    assert {n.parameter for n in sizing.needs} >= {"pumps.main_pump.max_flow"}
    assert sizing.to_dict()["unresolved"] == list(sizing.unresolved)


def test_iso_bores_beyond_the_series_round_up(example_case: Case) -> None:
    """At 1 s the lift cylinder needs more than ISO 3320's largest bore (320 mm): the bore
    is rounded up to 0.1 mm instead, and the proposal still passes."""
    sizing = api.size(example_case, 1.0, iso_bores=True)
    assert sizing.proposal is not None and sizing.proposal.result.verdict.feasible
    bore = sizing.proposal.params.actuator("lift_cylinder").bore_m
    assert bore > 0.320 and round(bore * 1e4) == pytest.approx(bore * 1e4, abs=1e-6)
    assert sizing.proposal.now["actuators.lift_cylinder.bore"] == "100.0 mm"


def test_a_need_beyond_any_component_says_so(example_case: Case) -> None:
    sizing = api.size(example_case, 1.0)
    relief = next(n for n in sizing.needs if n.parameter.endswith("lift_cylinder.relief_pressure"))
    assert relief.needed_si > 2e8 and relief.method.startswith("beyond any component")


def test_the_python_api_writes_the_proposed_machine(
    example_case: Case, six: Sizing, tmp_path: Path
) -> None:
    """From Python, without the command line: the built-in example's machine with the
    proposal, read back with its task, is FEASIBLE at the target; a second write refuses to
    overwrite it without ``force``."""
    target = tmp_path / "bigger.yaml"
    written = api.write_proposed_machine(example_case, six, target)
    assert written.path == target
    assert written.summary == ", ".join(f"{k} = {v}" for k, v in six.proposal.changes.items())
    from hydrotraj.files.build import case_from_specs, example_task_spec, load_machine_spec

    case = case_from_specs(load_machine_spec(target), example_task_spec(), str(target))
    assert api.check(case, TARGET, shortest=False).verdict.feasible
    assert case.params.actuator("lift_cylinder").bore_m == pytest.approx(0.1039, abs=1e-9)
    with pytest.raises(InputError, match="exists already"):
        api.write_proposed_machine(example_case, six, target)
    api.write_proposed_machine(example_case, six, target, force=True)
