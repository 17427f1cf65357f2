"""The input tables show the files' values in display units, converted here by hand from the
YAML text; the HTML section escapes what the files say and scrolls each table in itself."""

from __future__ import annotations

import json
import re
import shutil
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
import yaml

import hydrotraj
from hydrotraj.files import examples
from hydrotraj.files.build import load_case
from hydrotraj.report.html_inputs import inputs_html
from hydrotraj.report.inputs import InputTable, input_tables

DATA = Path(__file__).parent.parent / "data"
CREATED = "2025-01-31T14:05:09Z"

# By hand: a file's quantity in the unit the tables show it in.
TO_SHOWN = {
    ("mm", "mm"): 1.0,
    ("m", "mm"): 1000.0,
    ("m", "m"): 1.0,
    ("L/min", "L/min"): 1.0,
    ("bar", "bar"): 1.0,
    ("kW", "kW"): 1.0,
    ("cm3/rev", "cm3/rev"): 1.0,
    ("kg", "kg"): 1.0,
    ("deg", "deg"): 1.0,
    ("s", "s"): 1.0,
    ("Hz", "Hz"): 1.0,
}


def shown(quantity: str | float, unit: str = "") -> float:
    """``"1.00 m"`` in mm is 1000.0; a bare number is itself."""
    if not isinstance(quantity, str):
        return float(quantity)
    number, written = quantity.split()
    return float(number) * TO_SHOWN[(written, unit)]


def _tables(case) -> dict[str, InputTable]:
    return {t.title: t for t in input_tables(case)}


def cell(table: InputTable, row: str, column: str) -> str:
    """The cell of the row whose first cell is ``row``, under the header ``column``."""
    found = [r for r in table.rows if r[0] == row]
    assert len(found) == 1, (row, table.rows)
    return found[0][table.head.index(column)]


def vector(text: str) -> list[float]:
    return [float(v) for v in text.split(", ")]


@pytest.fixture(scope="module")
def example() -> tuple[dict[str, InputTable], dict, dict]:
    machine = yaml.safe_load(examples.example_text("machine.yaml"))
    task = yaml.safe_load(examples.example_text("task.yaml"))
    return _tables(load_case(None, None)), machine, task


def test_cylinders_show_the_files_sizes_in_mm(example) -> None:
    tables, machine, _ = example
    cylinders = tables["Cylinders"]
    for spec in (a for a in machine["actuators"] if a["type"] == "cylinder"):
        name = spec["name"]
        assert float(cell(cylinders, name, "bore (mm)")) == shown(spec["bore"], "mm")
        assert float(cell(cylinders, name, "rod (mm)")) == shown(spec["rod"], "mm")
        assert float(cell(cylinders, name, "closed_length (mm)")) == shown(
            spec["closed_length"], "mm"
        )
        assert float(cell(cylinders, name, "stroke (mm)")) == shown(spec["stroke"], "mm")
        assert float(cell(cylinders, name, "eta_m")) == spec["eta_m"]
        assert cell(cylinders, name, "joint") == spec["joint"]
        assert cell(cylinders, name, "relief_pressure (bar)") == "its pump's relief pressure"
    assert cell(cylinders, "lift_cylinder", "bore (mm)") == "100"
    assert cell(cylinders, "lift_cylinder", "fed by") == "main_pump"


def test_motors_and_pumps_show_the_files_values(example) -> None:
    tables, machine, _ = example
    motors, pumps = tables["Motors"], tables["Pumps"]
    for spec in (a for a in machine["actuators"] if a["type"] == "motor"):
        name = spec["name"]
        assert float(cell(motors, name, "displacement (cm³/rev)")) == shown(
            spec["displacement"], "cm3/rev"
        )
        assert float(cell(motors, name, "gear_ratio")) == spec["gear_ratio"]
        assert float(cell(motors, name, "eta_v")) == spec["eta_v"]
    for spec in machine["pumps"]:
        name = spec["name"]
        assert float(cell(pumps, name, "max_flow (L/min)")) == shown(spec["max_flow"], "L/min")
        assert float(cell(pumps, name, "relief_pressure (bar)")) == shown(
            spec["relief_pressure"], "bar"
        )
        assert float(cell(pumps, name, "max_power (kW)")) == shown(spec["max_power"], "kW")
        assert float(cell(pumps, name, "eta_total")) == spec["eta_total"]
        assert cell(pumps, name, "feeds") == ", ".join(spec["feeds"])
    assert cell(pumps, "main_pump", "max_flow (L/min)") == "125"


def test_joints_and_bodies_show_the_dh_table(example) -> None:
    tables, machine, _ = example
    joints, bodies = tables["Joints"], tables["Links and bodies"]
    for row in machine["dh"]["joints"]:
        if "limits" in row:
            lower, upper = (shown(v, "deg") for v in row["limits"])
            assert cell(joints, row["name"], "lower limit") == f"{lower:g} deg"
            assert cell(joints, row["name"], "upper limit") == f"{upper:g} deg"
        else:
            assert cell(joints, row["name"], "lower limit") == "none"
        body = row["body"]
        assert float(cell(bodies, body["name"], "mass (kg)")) == shown(body["mass"], "kg")
        assert vector(cell(bodies, body["name"], "com x, y, z (m)")) == [
            shown(c, "m") for c in body["com"]
        ]
        assert cell(bodies, body["name"], "moves with joint") == row["name"]
    assert cell(joints, "level", "moved by") == "follows -1 × boom - 1 × jib"
    assert cell(joints, "boom", "moved by") == "driven by lift_cylinder"


def test_the_task_shows_load_points_and_timing(example) -> None:
    tables, _, task = example
    load, points, timing = (
        tables["Load"],
        tables["Path points"],
        tables["Task, timing and trajectory"],
    )
    spec = task["load"]
    assert float(cell(load, spec["name"], "mass (kg)")) == shown(spec["mass"], "kg")
    assert vector(cell(load, spec["name"], "com (m)")) == [shown(c, "m") for c in spec["com"]]
    assert vector(cell(load, spec["name"], "box (m)")) == [shown(c, "m") for c in spec["box"]]
    durations = [shown(d, "s") for d in task["timing"]["durations"]]
    instants = f"instant at T = {', '.join(f'{d:g}' for d in durations)} s (s)"
    for point, fraction in zip(task["path"], task["timing"]["fractions"], strict=True):
        name = point["name"]
        assert vector(cell(points, name, "position x, y, z (m)")) == [
            shown(c, "m") for c in point["position"]
        ]
        assert float(cell(points, name, "yaw (deg)")) == shown(point["yaw"], "deg")
        assert float(cell(points, name, "fraction")) == fraction
        assert vector(cell(points, name, instants)) == pytest.approx(
            [fraction * d for d in durations], rel=1e-12
        )
    assert vector(cell(timing, "durations in the task (s)", "value")) == durations
    assert cell(timing, "profile", "value") == task["trajectory"]["profile"]
    assert float(cell(timing, "sample rate (Hz)", "value")) == shown(
        task["trajectory"]["sample_rate"], "Hz"
    )
    assert cell(timing, "IK branch", "value") == "jib: negative"


def test_a_prismatic_joint_shows_mm_and_a_urdf_machine_its_links() -> None:
    mast = _tables(
        load_case(DATA / "machines/mast_2dof.yaml", DATA / "machines/mast_2dof_task.yaml")
    )
    spec = yaml.safe_load((DATA / "machines/mast_2dof.yaml").read_text())
    row = next(j for j in spec["dh"]["joints"] if j.get("type") == "prismatic")
    lower, upper = (shown(v, "mm") for v in row["limits"])
    assert cell(mast["Joints"], row["name"], "lower limit") == f"{lower:g} mm"
    assert cell(mast["Joints"], row["name"], "upper limit") == f"{upper:g} mm"
    urdf = ET.parse(DATA / "loader_crane.urdf").getroot()
    bodies = _tables(load_case(DATA / "loader_crane_urdf.yaml", DATA / "base_task.yaml"))[
        "Links and bodies"
    ]
    for link in urdf.iter("link"):
        inertial = link.find("inertial")
        if inertial is None or float(inertial.find("mass").get("value")) == 0:
            continue
        name = link.get("name")
        assert float(cell(bodies, name, "mass (kg)")) == float(inertial.find("mass").get("value"))
        origin = inertial.find("origin")
        xyz = [float(v) for v in (origin.get("xyz") if origin is not None else "0 0 0").split()]
        assert vector(cell(bodies, name, "com x, y, z (m)")) == pytest.approx(xyz, abs=1e-12)


@pytest.mark.parametrize(
    ("machine", "task"),
    [
        (None, None),
        ("loader_crane_urdf.yaml", "base_task.yaml"),
        ("fourbar/machine.yaml", "fourbar/task.yaml"),
        *[
            (f"machines/{p.name}", f"machines/{p.stem}_task.yaml")
            for p in sorted((DATA / "machines").glob("*.yaml"))
            if not p.stem.endswith("_task") and (p.parent / f"{p.stem}_task.yaml").exists()
        ],
    ],
)
def test_every_table_is_text_with_a_cell_per_column(machine: str | None, task: str | None) -> None:
    case = load_case(machine and DATA / machine, task and DATA / task)
    tables = input_tables(case)
    assert {"Machine", "Joints", "Links and bodies", "Pumps", "Load", "Path points"} <= {
        t.title for t in tables
    }
    for table in tables:
        assert table.rows, table.title
        for row in table.rows:
            assert len(row) == len(table.head), (table.title, row)
            assert all(isinstance(c, str) and c for c in row), (table.title, row)


HOSTILE = "<script>alert('x')</script>&amp;\"'"


def test_inputs_html_escapes_what_the_files_say(tmp_path: Path) -> None:
    folder = tmp_path / "a<b>&c"
    machine, task, _ = examples.write_example(folder)
    # A JSON string is a YAML double-quoted scalar: the name exactly as HOSTILE says.
    machine.write_text(
        machine.read_text().replace(
            "name: Example 5-DOF truck loader crane", f"name: {json.dumps(HOSTILE)}", 1
        )
    )
    task.write_text(
        task.read_text().replace("name: Pallet S-M-E", "name: <img src=x onerror=alert(1)>")
    )
    case = load_case(machine, task)
    assert case.plant.name == HOSTILE
    html = inputs_html(case, CREATED)
    assert "<script" not in html and "<img" not in html and "<b>" not in html
    assert "&lt;script&gt;alert(&#x27;x&#x27;)&lt;/script&gt;&amp;amp;&quot;&#x27;" in html
    assert "a&lt;b&gt;&amp;c" in html
    ET.fromstring(f"<root>{html}</root>")  # well-formed: every tag closed, every & escaped


def test_inputs_html_traces_the_files_and_scrolls_each_table(tmp_path: Path) -> None:
    for name in ("loader_crane_urdf.yaml", "loader_crane.urdf", "base_task.yaml"):
        shutil.copy(DATA / name, tmp_path / name)
    case = load_case(tmp_path / "loader_crane_urdf.yaml", tmp_path / "base_task.yaml")
    case = case.replace("actuators.lift_cylinder.bore", "125 mm")
    html = inputs_html(case, CREATED)
    assert html.startswith('<section id="inputs"><h2>Inputs</h2>')
    assert html.endswith("</section>")
    for record in case.inputs:
        assert f"<td>{record.sha256}</td>" in html
        assert f"<td>{record.path}</td>" in html
        assert f"{record.size_bytes:,}</td>" in html
    assert f"<td>{hydrotraj.__version__}</td>" in html and f"<td>{CREATED}</td>" in html
    assert "actuators.lift_cylinder.bore = &#x27;125 mm&#x27;" in html
    # The changed bore is what the case holds, in mm.
    assert re.search(r"<td>lift_cylinder</td>.*?<td class=\"num\">125</td>", html)
    tables = html.count("<table>")
    assert tables == len(input_tables(case)) + 2
    assert len(re.findall(r'<div class="scroll"[^>]*><table>', html)) == tables
    for table in input_tables(case):
        assert f"<h3>{table.title}</h3>" in html


def test_a_case_not_from_files_says_so() -> None:
    case = load_case(None, None)
    bare = type(case)(case.plant, case.params, case.task)
    assert bare.inputs == ()
    assert "no input file to trace" in inputs_html(bare, CREATED)


def test_what_the_command_line_changed_is_shown() -> None:
    """A profile and durations given on the command line are what the tables and the
    provenance say, beside the task file's own."""
    from hydrotraj.files.provenance import provenance_document

    case = load_case(None, None).with_profile("quintic")
    tables = {t.title: t for t in input_tables(case, [7.0])}
    timing = dict(tables["Task, timing and trajectory"].rows)
    assert timing["profile"] == "quintic"
    assert timing["durations in the task (s)"] == "6, 10"
    assert timing["durations run (s)"] == "7"
    assert "profile = 'quintic'" in timing["read from"]
    points = tables["Path points"]
    assert "instant at T = 7 s (s)" in points.head
    changes = provenance_document(case, "2026-12-13T00:00:00Z")["changes"]
    assert [c["change"] for c in changes] == ["profile = 'quintic'"]


def test_the_dh_table_and_the_bodies_inertia_are_the_files(example) -> None:
    """The DH rows as written; each body's inertia is its box's, m (b² + c²) / 12, by hand,
    to the digits it means."""
    tables, machine, _ = example
    dh = tables["Denavit-Hartenberg table (modified)"]
    for joint in machine["dh"]["joints"]:
        for column, key, unit in (("a (m)", "a", "m"), ("alpha (deg)", "alpha", "deg")):
            given = joint.get(key, 0)
            assert float(cell(dh, joint["name"], column)) == pytest.approx(
                shown(given, unit), abs=1e-12
            )
        body = joint["body"]
        mass = shown(body["mass"], "kg")
        a, b, c = (shown(edge, "m") for edge in body["box"])
        expected = [mass * (b * b + c * c) / 12, mass * (a * a + c * c) / 12]
        expected.append(mass * (a * a + b * b) / 12)
        bodies = tables["Links and bodies"]
        inertia = vector(cell(bodies, body["name"], "inertia xx, yy, zz (kg·m²)"))
        # Computed from the file's numbers: four significant digits (123.958333 is 124).
        assert inertia == pytest.approx(expected, rel=5e-4)
        assert all(len(str(value).replace(".", "").lstrip("0")) <= 4 for value in inertia)
        assert vector(cell(bodies, body["name"], "products xy, xz, yz (kg·m²)")) == [0, 0, 0]


def test_a_bare_machine_says_what_its_path_points_are_of() -> None:
    import dataclasses

    case = load_case(None, None)
    bare = dataclasses.replace(case, params=dataclasses.replace(case.params, load=None))
    points = _tables(bare)["Path points"]
    assert "the load link's origin" in points.note
    assert "centre of mass" in _tables(case)["Path points"].note


def test_round_off_of_a_frame_change_shows_as_zero() -> None:
    """A vector moved through rotations can carry 3e-18 where the file says 0: shown as the
    file's 0 (and the standard-DH crane's centres of mass as written)."""
    from hydrotraj.report.inputs import numbers

    assert numbers([1.5, 0.05, 3.061616998e-18]) == "1.5, 0.05, 0"
    assert numbers([1e-9, 0.0, 0.0]) == "1e-09, 0, 0"
    case = load_case(
        DATA / "machines" / "crane_3dof.yaml", DATA / "machines" / "crane_3dof_task.yaml"
    )
    bodies = _tables(case)["Links and bodies"]
    assert cell(bodies, "boom_arm", "com x, y, z (m)") == "1.5, 0.05, 0"
