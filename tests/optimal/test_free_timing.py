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
    machine, task, _ = write_example(tmp_path, False)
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
    machine, task, _ = write_example(tmp_path, False)
    args = ["optimize", str(machine), str(task), "--write-task", str(tmp_path / "t.yaml")]
    result = subprocess.run([*HYDROTRAJ, *args], capture_output=True, text=True)
    assert result.returncode == 2 and "--free-timing" in result.stderr
    assert "Traceback" not in result.stderr


FOUR_POINTS = """
name: four points
load: {name: pallet, mass: 800 kg, com: [0 m, 0 m, 0.9 m], box: [1.2 m, 0.8 m, 1.0 m]}
path:
  - {name: S, position: [5.5 m, -2.0 m, -0.8 m], yaw: 0 deg}
  - {name: M, position: [3.8 m, 0.5 m, 2.4 m], yaw: 45 deg}
  - {name: N, position: [3.0 m, 2.0 m, 2.0 m], yaw: 70 deg}
  - {name: E, position: [2.0 m, 3.2 m, 1.0 m], yaw: 90 deg}
timing: {fractions: [0, 0.01, 0.03, 1], durations: [10 s]}
ik: {branch: {jib: negative}}
"""


@pytest.fixture(scope="module")
def four(tmp_path_factory: pytest.TempPathFactory) -> tuple[Case, FreeTiming]:
    """Two via points, both given closer to S than the search's 5 % and 2 % apart."""
    folder = tmp_path_factory.mktemp("four")
    machine, _, _ = write_example(folder, False)
    (folder / "task4.yaml").write_text(FOUR_POINTS)
    case = api.load_case(machine, folder / "task4.yaml")
    return case, api.free_timing(case)


def _at2(case: Case, first: float, second: float) -> Case:
    task = dataclasses.replace(case.task, fractions=(0, first, second, 1))
    return dataclasses.replace(case, task=task)


def test_two_via_points_against_grids_of_full_runs(four) -> None:
    """(a) no worse than every pair on a 2.5 % grid (checked through api.check); (b), a
    local search from several starts, within 1 % of the best pair on a 10 % grid of full
    time-optimal runs (the landscape is flat: 4.40–4.43 s)."""
    case, found = four
    assert found.task.duration_s is None  # 1 % and 3 %: the path leaves the boom's range
    grid = np.arange(0.05, 0.951, 0.025)
    best_a = min(
        api.check(_at2(case, f1, f2), 10.0).verdict.shortest_duration_s or np.inf
        for f1 in grid
        for f2 in grid
        if f2 >= f1 + 0.02
    )
    assert found.uniform.duration_s <= best_a * (1 + 1e-3)
    coarse = np.arange(0.1, 0.91, 0.1)
    best_b = min(
        api.optimize(_at2(case, f1, f2)).duration_s or np.inf
        for f1 in coarse
        for f2 in coarse
        if f2 > f1 + 0.05
    )
    assert found.optimal.duration_s <= best_b * 1.01


def test_more_via_points_than_searched_are_refused(tmp_path: Path) -> None:
    machine, _, _ = write_example(tmp_path, False)
    points = "\n".join(
        f"  - {{name: P{i}, position: [{5.5 - 3.5 * i / 10:.3f} m, {-2 + 5.2 * i / 10:.3f} m,"
        f" 1.0 m], yaw: {9 * i} deg}}"
        for i in range(11)
    )
    fractions = ", ".join(f"{i / 10:g}" for i in range(11))
    task = tmp_path / "many.yaml"
    task.write_text(
        "name: many\nload: {name: l, mass: 100 kg, com: [0 m, 0 m, 0.5 m], box: [1 m, 1 m, "
        f"1 m]}}\npath:\n{points}\ntiming: {{fractions: [{fractions}], durations: [30 s]}}\n"
        "ik: {branch: {jib: negative}}\n"
    )
    result = subprocess.run(
        [*HYDROTRAJ, "optimize", str(machine), str(task), "--free-timing"],
        capture_output=True,
        text=True,
    )
    assert result.returncode == 2, result.stderr
    assert "at most 8 via points" in result.stderr and "Traceback" not in result.stderr


def test_the_written_task_keeps_the_profile_it_was_found_for(tmp_path: Path) -> None:
    machine, task, _ = write_example(tmp_path, False)
    written = tmp_path / "quintic.yaml"
    args = ["optimize", str(machine), str(task), "--free-timing", "--profile", "quintic"]
    result = subprocess.run(
        [*HYDROTRAJ, *args, "--write-task", str(written)], capture_output=True, text=True
    )
    assert result.returncode == 0, result.stderr
    assert oct(written.stat().st_mode & 0o777) == oct(0o666 & ~_umask())
    check = subprocess.run(
        [*HYDROTRAJ, "check", str(machine), str(written), "--json"], capture_output=True, text=True
    )
    (run,) = json.loads(check.stdout)["runs"]
    assert run["profile"] == "quintic" and run["feasible"] is True


def _umask() -> int:
    import os

    mask = os.umask(0)
    os.umask(mask)
    return mask


def test_the_python_api_writes_the_found_task(
    example_case: Case, found: FreeTiming, tmp_path: Path
) -> None:
    """From Python: the built-in example's task with timing (a) written, checked FEASIBLE at
    the duration it says, from the file itself."""
    from hydrotraj.files.build import case_from_specs, example_machine_spec, load_task_spec

    target = tmp_path / "faster.yaml"
    written = api.write_found_task(example_case, found, target)

    case = case_from_specs(example_machine_spec(), load_task_spec(target), "m", str(target))
    (duration,) = case.task.durations_s
    assert written.summary.endswith(f"{duration:.2f} s")
    assert duration == pytest.approx(found.uniform.duration_s, abs=0.011)
    assert api.check(case, duration, shortest=False).verdict.feasible
