"""``hydrotraj optimize`` end to end, in a subprocess: JSON, --out, and bad input."""

from __future__ import annotations

import csv
import json
import subprocess
import sys
from pathlib import Path

import pytest

from hydrotraj.files.examples import write_example

HYDROTRAJ = [sys.executable, "-m", "hydrotraj"]


def run(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([*HYDROTRAJ, *args], capture_output=True, text=True, timeout=300)


@pytest.fixture(scope="module")
def files(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    machine, task, _ = write_example(tmp_path_factory.mktemp("example"), False)
    return machine, task


def test_json_gives_the_duration_the_active_limits_and_the_verdict(files) -> None:
    result = run("optimize", *map(str, files), "--json")
    assert result.returncode == 0, result.stderr
    doc = json.loads(result.stdout)
    assert doc["feasible"] is True
    assert 4.3 < doc["duration_s"] < doc["uniform"]["shortest_duration_s"]
    assert doc["verdict"]["feasible"] is True
    assert doc["verdict"]["duration_s"] == doc["duration_s"]
    keys = {"s_start", "s_end", "t_start", "t_end", "component", "limit"}
    assert doc["active"] and all(set(span) == keys for span in doc["active"])
    assert doc["active"][-1]["t_end"] == pytest.approx(doc["duration_s"], rel=2e-3)


def test_json_imports_neither_toppra_nor_pyplot_nor_interpolate(files) -> None:
    """toppra (which imports scipy.interpolate and matplotlib.pyplot, some 0.7 s) is the
    tests' cross-check only: ``optimize --json`` solves without it."""
    code = (
        "import sys\n"
        "from hydrotraj.cli import main\n"
        "sys.argv = ['hydrotraj', 'optimize', sys.argv[1], sys.argv[2], '--json']\n"
        "try:\n"
        "    main()\n"
        "except SystemExit as stop:\n"
        "    assert not stop.code, stop.code\n"
        "heavy = ('toppra', 'matplotlib.pyplot', 'scipy.interpolate')\n"
        "print(sorted(m for m in heavy if m in sys.modules), file=sys.stderr)\n"
    )
    result = subprocess.run(
        [sys.executable, "-c", code, *map(str, files)], capture_output=True, text=True, timeout=300
    )
    assert result.returncode == 0, result.stderr
    assert json.loads(result.stdout)["feasible"] is True
    assert result.stderr.strip().splitlines()[-1] == "[]"


def test_out_writes_the_motion_its_figures_and_a_report(files, tmp_path: Path) -> None:
    out = tmp_path / "out"
    result = run("optimize", *map(str, files), "--out", str(out))
    assert result.returncode == 0, result.stderr
    assert "Time-optimal: 4.3" in result.stdout and "less" in result.stdout
    folder = out / "time-optimal"
    doc = json.loads((folder / "verdict.json").read_text())
    with (folder / "timeseries.csv").open() as handle:
        rows = list(csv.DictReader(handle))
    assert float(rows[-1]["t"]) == pytest.approx(doc["duration_s"])
    assert (folder / "path_speed.png").stat().st_size > 10_000
    html = (out / "report.html").read_text()
    assert "What sets the pace" in html and "uniformly time-scaled" in html


def test_a_path_no_speed_makes_feasible_says_so(files, tmp_path: Path) -> None:
    machine, task = files
    short = machine.read_text().replace(
        "closed_length: 1.40 m\n    stroke: 0.65 m", "closed_length: 1.40 m\n    stroke: 0.55 m"
    )
    edited = tmp_path / "machine.yaml"
    edited.write_text(short)
    result = run("optimize", str(edited), str(task), "--json")
    assert result.returncode == 0, result.stderr
    doc = json.loads(result.stdout)
    assert doc["feasible"] is False and doc["duration_s"] is None
    assert doc["reason"].startswith("infeasible at any speed: ") and "jib_cylinder" in doc["reason"]
    view = run("optimize", str(edited), str(task))
    assert "NONE" in view.stdout and "infeasible at any speed" in view.stdout


@pytest.mark.parametrize(
    ("edit", "field"),
    [
        (("bore: 100 mm", "bore: -100 mm"), "bore"),
        (("max_flow: 125 L/min", "max_flow: fast"), "max_flow"),
    ],
)
def test_bad_machine_files_exit_2_naming_the_field(files, tmp_path: Path, edit, field) -> None:
    machine, task = files
    edited = tmp_path / "machine.yaml"
    edited.write_text(machine.read_text().replace(*edit))
    result = run("optimize", str(edited), str(task))
    assert result.returncode == 2
    assert "Traceback" not in result.stderr
    assert str(edited) in result.stderr and field in result.stderr
