"""The distance to the nearer end stop of the geometric limits (stroke, joint range, length
table), in the words engineers use: mm for cylinders and prismatic joints, degrees for
revolute joints, "beyond" where the path leaves the stop.

The unit tests build each limit from numbers chosen so that the distance is plain arithmetic;
the report tests check that the terminal, the HTML report and the JSON say the same as the
limit, on the example with a stop the path passes.
"""

from __future__ import annotations

import io
import json
import math

import numpy as np
import pytest
from rich.console import Console

from hydrotraj import api
from hydrotraj.case import Case
from hydrotraj.files import build, examples
from hydrotraj.files.reading import parse_yaml
from hydrotraj.files.schema import machine_from_dict
from hydrotraj.limits import JointRange, Stroke, TableRange
from hydrotraj.limits.base import GeometricLimit
from hydrotraj.plant.geometry import TableGeometry
from hydrotraj.plant.params import CylinderParams
from hydrotraj.report.common import end_stop, end_stop_text
from hydrotraj.report.files import run_document, to_json
from hydrotraj.report.html import _margins_table, _violations_table
from hydrotraj.report.terminal import margins_table
from hydrotraj.result import Result

DEG = math.pi / 180.0


def _stroke(lengths_m: list[float]) -> Stroke:
    """A cylinder 1.000 m closed with a 0.650 m stroke: retracted at 1.000 m, extended at
    1.650 m."""
    size = CylinderParams("c", bore_m=0.1, rod_m=0.05, closed_length_m=1.0, stroke_m=0.65)
    length = np.array(lengths_m)
    ratio = np.abs(length - 1.325) / 0.325
    return Stroke("c", "boom", ratio, size, length)


def _joint(positions: list[float], lower: float, upper: float, kind: str) -> JointRange:
    q = np.array(positions)
    ratio = np.abs(q - 0.5 * (lower + upper)) / (0.5 * (upper - lower))
    return JointRange("j", "j", ratio, q, lower, upper, kind)


def _table(positions: list[float], kind: str, angle: list[float]) -> TableRange:
    table = TableGeometry(np.array(angle), np.linspace(1.0, 1.5, len(angle)))
    q = np.array(positions)
    return TableRange("c", "j", table.range_ratio(q), table, q, kind)


@pytest.mark.parametrize(
    ("length_m", "distance_m", "end", "text"),
    [
        # 1.0412 − 1.000 = 41.2 mm to the retracted end (the extended one is 608.8 mm away).
        (1.0412, 0.0412, "retracted", "41.2 mm to the retracted end"),
        # 1.650 − 1.600 = 50.0 mm to the extended end.
        (1.6, 0.05, "extended", "50.0 mm to the extended end"),
        # 1.6623 is 12.3 mm longer than fully extended.
        (1.6623, -0.0123, "extended", "12.3 mm beyond the extended end"),
        # 0.990 is 10.0 mm shorter than fully retracted.
        (0.99, -0.01, "retracted", "10.0 mm beyond the retracted end"),
        # Fully retracted exactly: at the stop, not beyond it.
        (1.0, 0.0, "retracted", "0.0 mm to the retracted end"),
    ],
)
def test_a_cylinder_says_how_far_its_rod_is_from_the_nearer_end(
    length_m: float, distance_m: float, end: str, text: str
) -> None:
    stroke = _stroke([1.3, length_m])
    distance, which = stroke.stop_distance(1)
    assert distance == pytest.approx(distance_m, abs=1e-12)
    assert which == end
    assert stroke.stop_text(1) == text
    stop = stroke.stop(1)
    assert (stop.distance, stop.unit, stop.end, stop.text) == (distance, "m", end, text)


@pytest.mark.parametrize(
    ("position_deg", "distance_deg", "end", "text"),
    [
        # Limits [−10°, 80°] at 75°: 5.0° below the upper limit.
        (75.0, 5.0, "upper", "5.0° to the upper end"),
        # At 0°: 10.0° above the lower one (80° below the upper).
        (0.0, 10.0, "lower", "10.0° to the lower end"),
        # At 83.5°: 3.5° past the upper limit.
        (83.5, -3.5, "upper", "3.5° beyond the upper end"),
        # At −12°: 2.0° past the lower limit.
        (-12.0, -2.0, "lower", "2.0° beyond the lower end"),
    ],
)
def test_a_revolute_joint_says_degrees_to_its_nearer_limit(
    position_deg: float, distance_deg: float, end: str, text: str
) -> None:
    joint = _joint([30 * DEG, position_deg * DEG], -10 * DEG, 80 * DEG, "revolute")
    distance, which = joint.stop_distance(1)
    assert distance == pytest.approx(distance_deg * DEG, abs=1e-12)  # SI: rad
    assert which == end
    assert joint.stop_text(1) == text
    assert joint.stop(1).unit == "rad"


def test_a_prismatic_joint_says_millimetres_to_its_nearer_limit() -> None:
    """Limits [0, 0.5] m: at 0.48 m it is 20.0 mm from the upper one; at −3 mm beyond the
    lower one by 3.0 mm."""
    joint = _joint([0.48, -0.003], 0.0, 0.5, "prismatic")
    assert joint.stop_distance(0) == pytest.approx((0.02, "upper"))
    assert joint.stop_text(0) == "20.0 mm to the upper end"
    assert joint.stop_distance(1)[1] == "lower"
    assert joint.stop_distance(1)[0] == pytest.approx(-0.003, abs=1e-15)
    assert joint.stop_text(1) == "3.0 mm beyond the lower end"
    assert joint.stop(0).unit == "m"


def test_a_length_table_says_how_far_the_joint_is_from_its_ends() -> None:
    """A table over 10°…80° of a revolute joint: 12° is 2.0° inside its first row, 83° is
    3.0° beyond its last; over 0…0.4 m of a prismatic joint, 0.395 m is 5.0 mm inside."""
    angles = [10 * DEG, 30 * DEG, 50 * DEG, 80 * DEG]
    table = _table([12 * DEG, 83 * DEG], "revolute", angles)
    assert table.stop_distance(0)[0] == pytest.approx(2 * DEG, abs=1e-12)
    assert table.stop_text(0) == "2.0° to the table's lower end"
    assert table.stop_distance(1)[0] == pytest.approx(-3 * DEG, abs=1e-12)
    assert table.stop_text(1) == "3.0° beyond the table's upper end"
    sliding = _table([0.395], "prismatic", [0.0, 0.1, 0.2, 0.4])
    assert sliding.stop_distance(0) == pytest.approx((0.005, "table's upper"))
    assert sliding.stop_text(0) == "5.0 mm to the table's upper end"


def test_the_worst_instant_of_a_range_is_its_nearest_approach_to_an_end() -> None:
    """The ratio is largest where the distance to the nearer stop is smallest: at the
    verdict's worst sample the distance is half the range times (1 − ratio)."""
    joint = _joint([v * DEG for v in (20.0, 75.0, 40.0, -5.0)], -10 * DEG, 80 * DEG, "revolute")
    worst = int(np.argmax(joint.ratio))
    assert worst == 1
    assert joint.stop_distance(worst)[0] == pytest.approx(45 * DEG * (1 - joint.ratio[worst]))


# --- the example, with stops the path passes ---------------------------------------------------


def _machine_edit(edit) -> Case:
    data = parse_yaml(examples.example_text("machine.yaml"), "m.yaml")
    edit(data)
    return build.case_from_specs(machine_from_dict(data, "m.yaml"), build.example_task_spec())


@pytest.fixture(scope="module")
def boom_past_80() -> Result:
    """The example with the boom's upper limit at 80°: its path peaks above it."""

    def edit(data: dict) -> None:
        data["dh"]["joints"][1]["limits"] = ["-10 deg", "80 deg"]

    return api.check(_machine_edit(edit), 10.0, shortest=False)


@pytest.fixture(scope="module")
def short_jib(example_case: Case) -> Result:
    """The example with a 0.55 m jib stroke: fully extended at 1.400 + 0.550 = 1.950 m."""
    case = example_case.replace("actuators.jib_cylinder.stroke", "0.55 m")
    return api.check(case, 10.0, shortest=False)


def test_a_boom_past_its_limit_is_said_beyond_the_upper_end(boom_past_80: Result) -> None:
    (violation,) = boom_past_80.verdict.violations
    column = boom_past_80.layout.joint_names.index("boom")
    peak = float(np.max(boom_past_80.state.q[:, column]))
    stop = end_stop(boom_past_80, "joint_limit", "boom", violation.sample)
    assert stop is not None
    assert stop.distance == pytest.approx(80 * DEG - peak, abs=1e-12) and stop.distance < 0
    assert stop.end == "upper"
    assert stop.text == f"{math.degrees(peak) - 80:.1f}° beyond the upper end"


def test_a_jib_cylinder_past_its_stroke_is_said_beyond_the_extended_end(
    example_case: Case, short_jib: Result
) -> None:
    (violation,) = short_jib.verdict.violations
    size = short_jib.params.actuator("jib_cylinder")
    assert (size.closed_length_m, size.stroke_m) == pytest.approx((1.4, 0.55))
    # The longest the jib cylinder gets, from its geometry at the trajectory's joint angles.
    column = short_jib.layout.independent_names.index("jib")
    geometry = example_case.plant.actuator("jib_cylinder").geometry
    length, _ = geometry.length_and_lever(short_jib.trajectory.q[:, column])
    longest = float(np.max(length))
    distance, end = short_jib.limit("stroke", "jib_cylinder").stop_distance(violation.sample)
    assert (distance, end) == (pytest.approx(1.95 - longest, abs=1e-12), "extended")
    assert distance < 0
    assert end_stop_text(short_jib, "stroke", "jib_cylinder", violation.sample) == (
        f"{(longest - 1.95) * 1e3:.1f} mm beyond the extended end"
    )


def test_limits_without_end_stops_have_none(short_jib: Result) -> None:
    for m in short_jib.verdict.limits:
        limit = short_jib.limit(m.limit, m.component)
        if isinstance(limit, GeometricLimit):
            assert end_stop_text(short_jib, m.limit, m.component, m.sample)
        else:
            assert end_stop(short_jib, m.limit, m.component, m.sample) is None
            assert end_stop_text(short_jib, m.limit, m.component, m.sample) == ""


def test_the_json_carries_the_end_stop_of_every_limit_and_violation(
    example_case: Case, boom_past_80: Result
) -> None:
    doc = json.loads(to_json(run_document(example_case, boom_past_80)))
    (violation,) = doc["violations"]
    stop = end_stop(boom_past_80, "joint_limit", "boom", boom_past_80.verdict.violations[0].sample)
    assert violation["end_stop"] == stop.to_dict()
    assert violation["end_stop"]["unit"] == "rad" and violation["end_stop"]["distance"] < 0
    geometric = {"stroke", "table_range", "joint_limit"}
    for entry in doc["limits"]:
        assert (entry["end_stop"] is not None) == (entry["limit"] in geometric), entry
    lift = next(e for e in doc["limits"] if e["limit"] == "stroke")
    assert set(lift["end_stop"]) == {"distance", "unit", "end", "text"}
    # Additive: the fields the document had before are all still there.
    assert set(doc["limits"][0]) >= {"limit", "component", "joint", "worst_ratio", "t_worst"}


def test_the_terminal_and_the_html_show_the_limits_words(boom_past_80: Result) -> None:
    sample = boom_past_80.verdict.violations[0].sample
    text = end_stop_text(boom_past_80, "joint_limit", "boom", sample)
    assert "beyond the upper end" in text
    # A wide terminal: one line per limit, the end stop in its own column.
    console = Console(file=io.StringIO(), width=160, record=True)
    console.print(margins_table(boom_past_80))
    wide = console.export_text()
    (boom_row,) = [line for line in wide.splitlines() if "joint limit" in line and "boom" in line]
    assert text in boom_row and "end stop" in wide
    # 80 columns: the amount and the end stop on two lines of the boom's row.
    console = Console(file=io.StringIO(), width=80, record=True)
    console.print(margins_table(boom_past_80))
    narrow = console.export_text().splitlines()
    (row,) = [i for i, line in enumerate(narrow) if "│ boom " in line]
    amount = text.split(" the ")[0]
    assert amount in narrow[row] and "upper end" in narrow[row + 1]
    # HTML: a cell in the margins and in the violations table; a dash for the others.
    kinds = dict(zip(boom_past_80.layout.joint_names, boom_past_80.layout.joint_kinds, strict=True))
    for html in (_margins_table(boom_past_80), _violations_table(boom_past_80, kinds)):
        assert "<th>end stop</th>" in html and f"<td>{text}</td>" in html
    assert "<td>—</td>" in _margins_table(boom_past_80)
