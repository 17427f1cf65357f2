"""End to end: the ``hydrotraj`` command as a user runs it, in a subprocess."""

from __future__ import annotations

import csv
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

HYDROTRAJ = [sys.executable, "-m", "hydrotraj"]


def run(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
    return subprocess.run([*HYDROTRAJ, *args], capture_output=True, text=True, cwd=cwd, timeout=300)


@pytest.fixture(scope="module")
def demo_json() -> dict:
    result = run("demo", "--json")
    assert result.returncode == 0, result.stderr
    return json.loads(result.stdout)


def _violation(run_doc: dict, limit: str, component: str) -> dict:
    found = [
        v for v in run_doc["violations"] if v["limit"] == limit and v["component"] == component
    ]
    assert found, f"no {limit} violation of {component}: {run_doc['violations']}"
    return found[0]


def test_demo_reproduces_the_study_6s_infeasible(demo_json: dict) -> None:
    six = next(r for r in demo_json["runs"] if r["duration_s"] == 6)
    assert six["feasible"] is False
    # The lift cylinder cannot hold the boom near the start ...
    lift = _violation(six, "actuator_pressure", "lift_cylinder")
    assert lift["joint"] == "boom"
    assert lift["t_start"] == 0.0 and lift["t_end"] < 1.0
    assert lift["worst_ratio"] > 1.0
    # ... and the main pump can deliver neither the flow nor the power in the first half.
    for limit in ("pump_flow", "pump_power"):
        v = _violation(six, limit, "main_pump")
        assert v["t_end"] < 3.0 and v["worst_ratio"] > 1.0
        assert v["t_start"] <= v["t_worst"] <= v["t_end"]
    assert set(six) >= {"duration_s", "feasible", "violations", "margins"}
    assert set(six["violations"][0]) >= {
        "limit", "component", "joint", "t_start", "t_end", "worst_ratio", "t_worst",
    }  # fmt: skip


def test_demo_reproduces_the_study_10s_feasible(demo_json: dict) -> None:
    ten = next(r for r in demo_json["runs"] if r["duration_s"] == 10)
    assert ten["feasible"] is True
    assert ten["violations"] == []
    assert max(ten["margins"].values()) <= 1.0
    assert {"lift_cylinder", "jib_cylinder", "slew_motor", "rotator_motor", "main_pump"} <= set(
        ten["margins"]
    )
    # The shortest duration lies between the two cases of the study.
    assert 6.0 < ten["shortest_duration_s"] < 10.0


def test_demo_terminal_view_names_the_verdicts() -> None:
    result = run("demo")
    assert result.returncode == 0, result.stderr
    assert "6 s: NOT FEASIBLE" in result.stdout
    assert "10 s: FEASIBLE" in result.stdout
    assert "lift_cylinder" in result.stdout and "L/min" in result.stdout


def test_example_then_check_writes_every_output(tmp_path: Path) -> None:
    files = tmp_path / "files"
    assert run("example", "--write", str(files)).returncode == 0
    out = tmp_path / "out"
    result = run(
        "check", str(files / "machine.yaml"), str(files / "task.yaml"),
        "--duration", "6 s", "--duration", "10s", "--out", str(out), "--json",
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    doc = json.loads(result.stdout)
    assert [r["feasible"] for r in doc["runs"]] == [False, True]
    assert (out / "report.html").stat().st_size > 10_000
    for folder in ("6s", "10s"):
        verdict = json.loads((out / folder / "verdict.json").read_text())
        assert verdict["duration_s"] == float(folder.removesuffix("s"))
        assert len(list((out / folder).glob("*.png"))) >= 6
        with (out / folder / "timeseries.csv").open() as handle:
            rows = list(csv.reader(handle))
        header = rows[0]
        for column in (
            "t", "q.slew", "qd.level", "qdd.rotator", "tau.boom", "tau_static.jib",
            "drive.boom", "drive_static.slew", "wrench.boom.fx", "wrench.rotator.mz",
            "length.lift_cylinder", "lever.jib_cylinder", "force.lift_cylinder",
            "pressure.slew_motor", "flow.rotator_motor", "ratio.lift_cylinder",
            "flow.main_pump", "pressure.main_pump", "power.slew_pump",
        ):  # fmt: skip
            assert column in header, column
        assert "drive.level" not in header  # coupled joints have no drive
        duration = float(folder.removesuffix("s"))
        assert float(rows[1][0]) == 0.0 and float(rows[-1][0]) == pytest.approx(duration)
        assert len(rows) - 1 >= 100 * duration


BAD_YAML = "name: x\ndh: [unclosed\n"


@pytest.mark.parametrize(
    ("machine_text", "task_text", "expected"),
    [
        (BAD_YAML, None, ["machine.yaml", "line", "YAML"]),
        (None, "load: {mass: 800 kg, box: [1 m, 1 m, 1 m]}\n", ["task.yaml", "path", "missing"]),
        ("@bore", None, ["machine.yaml"]),
    ],
)
def test_bad_files_exit_2_with_one_paragraph(
    tmp_path: Path, machine_text: str | None, task_text: str | None, expected: list[str]
) -> None:
    assert run("example", "--write", str(tmp_path)).returncode == 0
    if machine_text is not None:
        (tmp_path / "machine.yaml").write_text(machine_text)
    if task_text is not None:
        (tmp_path / "task.yaml").write_text(task_text)
    result = run("check", str(tmp_path / "machine.yaml"), str(tmp_path / "task.yaml"))
    _assert_clean_error(result, expected)


def _assert_clean_error(result: subprocess.CompletedProcess[str], expected: list[str]) -> None:
    assert result.returncode == 2, (result.stdout, result.stderr)
    assert "Traceback" not in result.stderr
    assert result.stdout == ""
    message = result.stderr.strip()
    assert message.startswith("error:")
    assert "\n\n" not in message
    for word in expected:
        assert word in message, (word, message)


def _edit_example(tmp_path: Path, name: str, old: str, new: str) -> None:
    assert run("example", "--write", str(tmp_path)).returncode == 0
    path = tmp_path / name
    text = path.read_text()
    assert old in text
    path.write_text(text.replace(old, new))


@pytest.mark.parametrize(
    ("name", "old", "new", "expected"),
    [
        ("machine.yaml", "bore: 100 mm", "bore: -100 mm", ["actuators[0].bore", "between 1 mm"]),
        ("machine.yaml", "bore: 100 mm", "bor: 100 mm", ["actuators[0]", "bore"]),
        ("machine.yaml", "mass: 350 kg", "mass: .nan", ["dh.joints[0].body.mass", "finite"]),
        ("machine.yaml", "max_flow: 125 L/min", "max_flow: 125 bar", ["pumps[0].max_flow", "flow"]),
        ("task.yaml", "[3.8 m, 0.5 m, 2.4 m]", "[30 m, 0.5 m, 2.4 m]", ["path[1]", "unreachable"]),
        ("task.yaml", "{jib: negative}", "{jb: negative}", ["ik.branch.jb", "jib"]),
        # Ran silently before: a 1.65 m stroke in a cylinder 1.00 m long when closed.
        (
            "machine.yaml",
            "1.00 m\n    stroke: 0.65 m",
            "1.00 m\n    stroke: 1.65 m",
            ["actuators[0].stroke", "shorter than the closed length (1 m)"],
        ),
    ],
)
def test_bad_values_exit_2_naming_file_and_field(
    tmp_path: Path, name: str, old: str, new: str, expected: list[str]
) -> None:
    _edit_example(tmp_path, name, old, new)
    result = run("check", str(tmp_path / "machine.yaml"), str(tmp_path / "task.yaml"))
    _assert_clean_error(result, [name, *expected])


def test_bad_duration_option_is_a_clean_error() -> None:
    _assert_clean_error(run("demo", "--duration", "six seconds"), ["--duration"])
    _assert_clean_error(run("demo", "--duration", "-3 s"), ["--duration", "positive"])
    _assert_clean_error(run("demo", "--profile", "cubic"), ["--profile", "quintic"])


def test_profile_option_changes_the_trajectory() -> None:
    result = run("demo", "--duration", "10 s", "--profile", "quintic", "--json")
    assert result.returncode == 0, result.stderr
    (doc,) = json.loads(result.stdout)["runs"]
    assert doc["profile"] == "quintic" and doc["duration_s"] == 10.0


def test_missing_file_is_a_clean_error(tmp_path: Path) -> None:
    result = run("check", str(tmp_path / "nope.yaml"), str(tmp_path / "task.yaml"))
    _assert_clean_error(result, ["nope.yaml", "not found"])


def test_failed_run_leaves_earlier_output_untouched(tmp_path: Path) -> None:
    out = tmp_path / "out"
    out.mkdir()
    (out / "notes.txt").write_text("mine")
    assert run("demo", "--duration", "10 s", "--out", str(out), "--no-figures").returncode == 0
    before = {p: p.read_bytes() for p in out.rglob("*") if p.is_file()}
    _edit_example(tmp_path / "files", "task.yaml", "mass: 800 kg", "mass: -800 kg")
    files = tmp_path / "files"
    result = run("check", str(files / "machine.yaml"), str(files / "task.yaml"), "--out", str(out))
    assert result.returncode == 2
    after = {p: p.read_bytes() for p in out.rglob("*") if p.is_file()}
    assert after == before
    assert (out / "notes.txt").read_text() == "mine"
    # Only the manifest of what hydrotraj wrote is hidden there: no stage is left in it.
    assert [p.name for p in out.iterdir() if p.name.startswith(".")] == [".hydrotraj.json"]


@pytest.mark.parametrize(
    ("crane", "verdicts"),
    [
        # The extension crane's pump is short of flow at 8 s; the forestry crane's at 6 s.
        ("extension", ["8 s: NOT FEASIBLE", "12 s: FEASIBLE"]),
        ("forestry", ["6 s: NOT FEASIBLE", "10 s: FEASIBLE"]),
    ],
)
def test_the_other_example_cranes_are_written_and_checked(
    tmp_path: Path, crane: str, verdicts: list[str]
) -> None:
    written = run("example", "--write", str(tmp_path), "--crane", crane)
    assert written.returncode == 0, written.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["machine.yaml", "task.yaml"]
    checked = run("check", str(tmp_path / "machine.yaml"), str(tmp_path / "task.yaml"))
    assert checked.returncode == 0, checked.stderr
    for verdict in verdicts:
        assert verdict in checked.stdout
    _assert_clean_error(run("example", "--write", str(tmp_path), "--crane", "tower"), ["tower"])


def test_example_refuses_to_overwrite(tmp_path: Path) -> None:
    assert run("example", "--write", str(tmp_path)).returncode == 0
    _assert_clean_error(run("example", "--write", str(tmp_path)), ["exist", "--force"])
    assert run("example", "--write", str(tmp_path), "--force").returncode == 0


def test_light_commands_do_not_import_heavy_libraries() -> None:
    code = (
        "import sys, hydrotraj.cli; "
        "print(sorted(m for m in ('matplotlib', 'pandas', 'pinocchio') if m in sys.modules))"
    )
    result = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    )
    assert result.stdout.strip() == "[]"


@pytest.mark.parametrize(
    ("args", "expected"),
    [
        (["--duration", "1e-300 s"], ["timing", "1 ms"]),
        (["--duration", "1e6 s"], ["trajectory.sample_rate", "samples"]),
    ],
)
def test_degenerate_or_huge_durations_are_clean_errors(
    args: list[str], expected: list[str]
) -> None:
    _assert_clean_error(run("demo", "--json", *args), expected)


def test_repeated_duration_runs_once(tmp_path: Path) -> None:
    result = run("demo", "-d", "6 s", "-d", "6s", "-d", "6.0000001 s", "--json")
    assert result.returncode == 0, result.stderr
    assert [r["duration_s"] for r in json.loads(result.stdout)["runs"]] == [6.0, 6.0000001]


def test_a_key_given_twice_is_refused(tmp_path: Path) -> None:
    _edit_example(
        tmp_path, "machine.yaml", "    bore: 100 mm\n", "    bore: 100 mm\n    bore: 90 mm\n"
    )
    result = run("check", str(tmp_path / "machine.yaml"), str(tmp_path / "task.yaml"))
    _assert_clean_error(result, ["machine.yaml", "line", "'bore' is given twice"])


def test_a_path_point_error_with_duration_given_names_the_task_not_duration(
    tmp_path: Path,
) -> None:
    """--duration given, a path point the crane cannot reach: the error is the path point's,
    in the task file, not one blamed on the duration."""
    _edit_example(tmp_path, "task.yaml", "[3.8 m, 0.5 m, 2.4 m]", "[30 m, 0.5 m, 2.4 m]")
    result = run(
        "check", str(tmp_path / "machine.yaml"), str(tmp_path / "task.yaml"), "--duration", "7 s"
    )
    _assert_clean_error(result, ["task.yaml", "path[1]", "out of reach"])
    assert "--duration" not in result.stderr


COMMANDS = (
    "check", "demo", "optimize", "plan", "size", "loadchart", "sweep", "example", "file-format",
)  # fmt: skip


@pytest.mark.parametrize("command", (None, *COMMANDS))
def test_help_shows_no_value_placeholder_for_flags(command: str | None) -> None:
    """Flags (--json, --force, --help itself) take no value: their help says none."""
    args = ("--help",) if command is None else (command, "--help")
    done = subprocess.run(
        [*HYDROTRAJ, *args],
        capture_output=True,
        text=True,
        timeout=120,
        env={**os.environ, "COLUMNS": "200"},
    )
    assert done.returncode == 0, done.stderr
    assert "--help" in done.stdout
    assert "<bool>" not in done.stdout
