"""Sizing both ways and with a design margin, on a flow-limited crane: the example with
bores far larger than its pressures need (lift 160 mm, jib 125 mm: 36 % and 27 % of relief
at 10 s) and its pump 208 % over its flow. Every proposal is judged again by ``check`` on
the case with its values as written; the JSON says how it was sized."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from hydrotraj import api
from hydrotraj.case import Case
from hydrotraj.files.examples import write_example

TARGET = 10.0
SIZED = {"actuator_pressure", "pump_pressure", "pump_flow", "pump_power"}
"""The kinds a size changes (strokes, ranges and speeds are the path's)."""


@pytest.fixture(scope="module")
def flow_limited() -> Case:
    case = api.load_case(None, None).replace_many(
        {
            "actuators.lift_cylinder.bore": "160 mm",
            "actuators.jib_cylinder.bore": "125 mm",
            "actuators.jib_cylinder.rod": "70 mm",
        }
    )
    run = api.check(case, TARGET)
    worst = {(m.limit, m.component): m.worst_ratio for m in run.verdict.limits}
    assert worst["pump_flow", "main_pump"] > 2.0  # flow-limited ...
    assert worst["actuator_pressure", "lift_cylinder"] < 0.4  # ... with pressure to spare
    assert worst["actuator_pressure", "jib_cylinder"] < 0.4
    return case


def _checked(case: Case, changes: dict[str, str]):
    return api.check(case.replace_many(changes), TARGET, shortest=False)


def test_two_way_proposal_is_feasible_with_smaller_bores_and_less_flow(flow_limited: Case):
    grown = api.size(flow_limited, TARGET, both_ways=False).proposal
    both = api.size(flow_limited, TARGET).proposal
    assert grown is not None and both is not None
    assert _checked(flow_limited, both.changes).verdict.feasible
    assert _checked(flow_limited, grown.changes).verdict.feasible
    for cylinder in ("lift_cylinder", "jib_cylinder"):
        assert both.params.actuator(cylinder).bore_m < grown.params.actuator(cylinder).bore_m
    assert grown.params.actuator("lift_cylinder").bore_m == pytest.approx(0.160)  # kept
    assert both.params.pump("main_pump").max_flow_m3s < grown.params.pump("main_pump").max_flow_m3s
    # Shrunk to the pressures held: the lift cylinder then works at its relief.
    run = _checked(flow_limited, both.changes)
    worst = {(m.limit, m.component): m.worst_ratio for m in run.verdict.limits}
    assert 0.99 < worst["actuator_pressure", "lift_cylinder"] <= 1.0 + 1e-9


def test_margin_10_percent_leaves_every_ratio_at_90_percent(flow_limited: Case):
    case = flow_limited.replace("actuators.lift_cylinder.relief_pressure", "230 bar")
    sizing = api.size(case, TARGET, margin=0.10)
    assert sizing.proposal is not None
    run = _checked(case, sizing.proposal.changes)
    sized = [m for m in run.verdict.limits if m.limit in SIZED]
    assert len(sized) >= 10
    assert max(m.worst_ratio for m in sized) <= 0.90 + 1e-9
    # Not more than needed: the binding one is at the margin.
    assert max(m.worst_ratio for m in sized) > 0.89
    # The path itself keeps its own ratios (no size moves a stroke or a range).
    before = {(m.limit, m.component): m.worst_ratio for m in api.check(case, TARGET).verdict.limits}
    for m in run.verdict.limits:
        if m.limit not in SIZED:
            assert m.worst_ratio == pytest.approx(before[m.limit, m.component], rel=1e-9)


def test_a_margin_on_a_feasible_machine_still_proposes():
    """The example at 12 s is FEASIBLE, its lift cylinder at 88 % of its relief: a 20 %
    margin asks for a proposal, and it is checked."""
    case = api.load_case(None, None)
    run = api.check(case, 12.0)
    worst = max(m.worst_ratio for m in run.verdict.limits if m.limit in SIZED)
    assert run.verdict.feasible and worst > 0.8
    sizing = api.size(case, 12.0, margin=0.2)
    assert sizing.proposal is not None
    checked = api.check(case.replace_many(sizing.proposal.changes), 12.0, shortest=False)
    assert max(m.worst_ratio for m in checked.verdict.limits if m.limit in SIZED) <= 0.8 + 1e-9


def test_the_json_says_how_it_was_sized(tmp_path):
    machine, task, _ = write_example(tmp_path, False)
    command = [sys.executable, "-m", "hydrotraj", "size", str(machine), str(task)]
    for duration, flags in (("6s", []), ("10s", [])):
        done = subprocess.run(
            [*command, "--duration", duration, "--iso-bores", "--margin", "5%", "--json", *flags],
            capture_output=True,
            text=True,
        )
        assert done.returncode == 0, done.stderr
        document = json.loads(done.stdout)
        assert document["options"] == {"iso_3320_bores": True, "margin": 0.05, "both_ways": True}
        if document["proposal"] is not None:
            assert document["proposal"]["iso_3320_bores"] is True
    refused = subprocess.run(
        [*command, "--duration", "6s", "--margin", "60%"], capture_output=True, text=True
    )
    assert refused.returncode == 2 and "--margin" in refused.stderr
