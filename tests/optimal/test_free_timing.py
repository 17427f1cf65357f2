"""Free via-point timing: the searched fractions against brute-force scans done through the
public API (independent of the search), and the written task through ``check``."""

from __future__ import annotations

import dataclasses
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from hydrotraj import api
from hydrotraj.case import Case
from hydrotraj.files.examples import write_example
from hydrotraj.optimal.free_timing import FreeTiming

HYDROTRAJ = [sys.executable, "-m", "hydrotraj"]


def _at(case: Case, via: float) -> Case:
    return dataclasses.replace(case, task=dataclasses.replace(case.task, fractions=(0, via, 1)))


@pytest.fixture(scope="module")
def found(example_case: Case) -> FreeTiming:
    return api.free_timing(example_case)


def test_the_best_uniform_timing_beats_40_percent_and_a_brute_force_scan(
    example_case: Case, found: FreeTiming
) -> None:
    """Every 0.5 % from 5 % to 95 % through api.check: no fraction does better than the
    search's by more than 0.1 %; M at 40 % (the study's) takes 8.23 s, the best 5.76 s."""
    scanned = []
    for via in np.arange(0.05, 0.9501, 0.005):
        shortest = api.check(_at(example_case, float(via)), 6.0).verdict.shortest_duration_s
        scanned.append(np.inf if shortest is None else shortest)
    assert found.uniform.duration_s <= min(scanned) * (1 + 1e-3)
    assert found.uniform.duration_s < found.task.duration_s
    assert found.task.duration_s == pytest.approx(8.2272, abs=1e-3)
    assert found.uniform.duration_s == pytest.approx(5.76, abs=0.02)


def test_the_best_time_optimal_timing_beats_a_scan_of_full_optimizations(
    example_case: Case, found: FreeTiming
) -> None:
    """Full time-optimal runs (dense re-check) at fractions around and away from the found
    one: none is shorter by more than 0.1 %; the found one beats the task's 40 %."""
    best = found.optimal.duration_s
    assert best is not None and best < found.task_optimal.duration_s
    for via in (0.37, 0.38, 0.40, 0.45, 0.55, 0.70):
        run = api.optimize(_at(example_case, via))
        if run.duration_s is not None:
            assert best <= run.duration_s * (1 + 1e-3)
    # Below ~37 % the path leaves the boom's joint range: no speed works there.
    assert not api.optimize(_at(example_case, 0.35)).feasible


def test_a_task_without_via_points_keeps_its_timing(tmp_path: Path) -> None:
    machines = Path(__file__).parents[1] / "data" / "machines"
    case = api.load_case(machines / "arm_1dof.yaml", machines / "arm_1dof_task.yaml")
    result = api.free_timing(case)
    assert result.uniform == result.task
    assert result.optimal.duration_s == result.task_optimal.duration_s


def test_the_written_task_reproduces_its_duration_through_check(tmp_path: Path) -> None:
    machine, task = write_example(tmp_path, False)
    written = tmp_path / "faster.yaml"
    args = ["optimize", str(machine), str(task), "--free-timing", "--write-task", str(written)]
    result = subprocess.run([*HYDROTRAJ, *args, "--json"], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    doc = json.loads(result.stdout)["free_timing"]
    check = subprocess.run(
        [*HYDROTRAJ, "check", str(machine), str(written), "--json"], capture_output=True, text=True
    )
    assert check.returncode == 0, check.stderr
    (run,) = json.loads(check.stdout)["runs"]
    assert run["feasible"] is True
    assert run["duration_s"] == pytest.approx(doc["uniform"]["duration_s"], abs=0.011)
    assert run["shortest_duration_s"] == pytest.approx(doc["uniform"]["duration_s"], rel=1e-3)
    again = subprocess.run([*HYDROTRAJ, *args], capture_output=True, text=True)
    assert again.returncode == 2 and "--force" in again.stderr


def test_write_task_needs_free_timing(tmp_path: Path) -> None:
    machine, task = write_example(tmp_path, False)
    args = ["optimize", str(machine), str(task), "--write-task", str(tmp_path / "t.yaml")]
    result = subprocess.run([*HYDROTRAJ, *args], capture_output=True, text=True)
    assert result.returncode == 2 and "--free-timing" in result.stderr
    assert "Traceback" not in result.stderr
