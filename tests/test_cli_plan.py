"""``hydrotraj plan`` end to end, in a subprocess: JSON, --out, --write-trajectory read back
by ``check --trajectory``, the energy objective against the task's own profile (both
integrated here from their written time series), and bad input."""

from __future__ import annotations

import csv
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from hydrotraj.files.examples import write_example

HYDROTRAJ = [sys.executable, "-m", "hydrotraj"]


def run(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([*HYDROTRAJ, *args], capture_output=True, text=True, timeout=600)


@pytest.fixture(scope="module")
def files(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    machine, task, _ = write_example(tmp_path_factory.mktemp("example"), False)
    return machine, task


def _table(path: Path) -> dict[str, np.ndarray]:
    with path.open() as handle:
        rows = list(csv.DictReader(handle))
    return {key: np.array([float(row[key]) for row in rows]) for key in rows[0]}


def _energy(table: dict[str, np.ndarray]) -> float:
    """∫ Σ pump power dt, trapezoidal over the written samples."""
    power = sum(v for k, v in table.items() if k.startswith("power."))
    return float(np.trapezoid(power, table["t"]))


@pytest.fixture(scope="module")
def planned(files, tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path, dict]:
    """One plan with --out and --write-trajectory at 100 Hz, and its JSON."""
    folder = tmp_path_factory.mktemp("plan")
    out, motion = folder / "out", folder / "motion.csv"
    result = run(
        "plan",
        *map(str, files),
        "--out",
        str(out),
        "--write-trajectory",
        str(motion),
        "--rate",
        "100 Hz",
        "--json",
    )
    assert result.returncode == 0, result.stderr
    return out, motion, json.loads(result.stdout)


def test_json_gives_the_plan_beside_optimize(planned) -> None:
    _, _, doc = planned
    assert {
        "duration_s",
        "objective",
        "energy_j",
        "feasible",
        "clearance_m",
        "fixed_path_duration_s",
        "method",
        "verdict",
    } <= set(doc)
    assert doc["feasible"] is True and doc["objective"] == "time"
    assert doc["duration_s"] < 0.92 * doc["fixed_path_duration_s"]
    assert doc["verdict"]["feasible"] is True and doc["verdict"]["violations"] == []
    assert doc["energy_j"] > 0 and doc["provenance"]["inputs"]


def test_out_writes_the_motion_the_load_path_and_a_report(planned) -> None:
    out, _, doc = planned
    folder = out / "planned"
    table = _table(folder / "timeseries.csv")
    assert table["t"][-1] == pytest.approx(doc["duration_s"])
    assert _energy(table) == pytest.approx(doc["energy_j"], rel=1e-9)
    assert json.loads((folder / "verdict.json").read_text())["duration_s"] == doc["duration_s"]
    assert (folder / "load_path.png").stat().st_size > 10_000
    html = (out / "report.html").read_text()
    assert "hydrotraj plan" in html and "the task&#x27;s path, time-optimal" in html


def test_the_written_trajectory_is_feasible_for_check_with_the_same_numbers(files, planned) -> None:
    """``check --trajectory`` reads the set-points back: FEASIBLE, its duration the plan's,
    its joints the plan's time series at the same instants (1e-5 rad), every limit's worst
    use within 2 % of the plan's own (its samples are other instants of the same motion)."""
    _, motion, doc = planned
    result = run("check", *map(str, files), "--trajectory", str(motion), "--json")
    assert result.returncode == 0, result.stderr
    (checked,) = json.loads(result.stdout)["runs"]
    assert checked["feasible"] is True
    assert checked["duration_s"] == pytest.approx(doc["duration_s"], abs=1e-9)
    written = _table(motion)
    assert np.allclose(np.diff(written["t"][:-1]), 0.01)
    own = _table(planned[0] / "planned" / "timeseries.csv")
    for name in ("slew", "boom", "jib", "rotator"):
        along = np.interp(written["t"], own["t"], own[f"q.{name}"])
        np.testing.assert_allclose(written[f"q.{name}"], along, atol=1e-5)
    for component, ratio in doc["verdict"]["margins"].items():
        assert checked["margins"][component] == pytest.approx(ratio, abs=0.02)
        assert checked["margins"][component] <= ratio + 1e-3


def test_the_least_energy_in_10_s_takes_less_than_the_task_s_own_profile(
    files, tmp_path: Path
) -> None:
    """Both time series written and integrated here: the plan at least 10 % below the
    cubic at 10 s (measured: 19 %), in exactly 10 s, FEASIBLE."""
    plan_out, check_out = tmp_path / "plan", tmp_path / "check"
    result = run(
        "plan", *map(str, files), "--objective", "energy", "--duration", "10 s", "--out",
        str(plan_out), "--json",
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    doc = json.loads(result.stdout)
    assert doc["feasible"] is True and doc["objective"] == "energy"
    assert doc["duration_s"] == pytest.approx(10.0, abs=1e-9)
    checked = run("check", *map(str, files), "--duration", "10 s", "--out", str(check_out))
    assert checked.returncode == 0, checked.stderr
    planned_j = _energy(_table(plan_out / "planned" / "timeseries.csv"))
    cubic_j = _energy(_table(check_out / "10s" / "timeseries.csv"))
    assert planned_j == pytest.approx(doc["energy_j"], rel=1e-9)
    assert doc["reference"]["energy_j"] == pytest.approx(cubic_j, rel=1e-3)
    assert planned_j < 0.9 * cubic_j


@pytest.mark.parametrize(
    ("args", "field", "words"),
    [
        (["--objective", "fast"], "--objective", "time or energy"),
        (["--objective", "energy"], "--duration", "needs the duration"),
        (["--duration", "10 s"], "--duration", "no given duration"),
        (["--rate", "100 Hz"], "--rate", "needs --write-trajectory"),
        (["--write-trajectory", "{tmp}/m.csv", "--rate", "0.1 Hz"], "--rate", "outside"),
        (["--write-trajectory", "{tmp}/m.csv", "--rate", "fast"], "--rate", ""),
        (["--write-trajectory", "{tmp}"], "--write-trajectory", "is a folder"),
        (["--write-trajectory", "{tmp}/missing/m.csv"], "--write-trajectory", "does not exist"),
        (["--write-trajectory", "{tmp}/taken.csv"], "--write-trajectory", "exists already"),
    ],
)
def test_bad_input_is_refused_before_any_file_is_read(
    tmp_path: Path, args: list[str], field: str, words: str
) -> None:
    """Exit 2, one paragraph naming the option, no traceback; the machine file does not even
    exist, so nothing was read or computed, and nothing is written."""
    (tmp_path / "taken.csv").write_text("mine\n")
    args = [a.replace("{tmp}", str(tmp_path)) for a in args]
    result = run("plan", str(tmp_path / "none.yaml"), str(tmp_path / "none.yaml"), *args)
    assert result.returncode == 2, result.stderr
    assert field in result.stderr and words in result.stderr
    assert "Traceback" not in result.stderr
    assert (tmp_path / "taken.csv").read_text() == "mine\n"
    assert not (tmp_path / "m.csv").exists()


@pytest.mark.parametrize("command", ["plan", "optimize"])
def test_an_energy_duration_too_long_for_the_task_s_rate_is_said_of_duration(
    files, command: str
) -> None:
    machine, task = files
    args = ["--objective", "energy", "--duration", "1e6 s"]
    result = run(command, str(machine), str(task), *args)
    assert result.returncode == 2, result.stderr
    assert result.stderr.startswith("error: command line: --duration: 1e+06 s at 200 Hz")
    assert "(with trajectory.sample_rate of" in result.stderr
    assert "Traceback" not in result.stderr
