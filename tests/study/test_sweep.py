"""Sweeps on Dask: the same numbers as individual checks, resumable, through a real
scheduler with a worker killed midway, and bad study files refused before any case runs."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from hydrotraj import api
from hydrotraj.errors import InputError
from hydrotraj.files.examples import write_example
from hydrotraj.study.spec import load_study
from hydrotraj.study.store import Store
from hydrotraj.study.sweep import run_sweep

HYDROTRAJ = [sys.executable, "-m", "hydrotraj"]
STUDY = """
machine: machine.yaml
task: task.yaml
axes:
  - path: task.load.mass
    grid: {from: 200 kg, to: 1600 kg, steps: 4}
  - path: task.duration
    values: [6 s, 10 s, 12 s]
batch: 2
"""


@pytest.fixture()
def folder(tmp_path: Path) -> Path:
    write_example(tmp_path, False)
    (tmp_path / "study.yaml").write_text(STUDY)
    return tmp_path


def _compare(frame: pd.DataFrame, folder: Path) -> None:
    """Every row against api.check of the same case, loaded from the files."""
    case = api.load_case(folder / "machine.yaml", folder / "task.yaml")
    for row in frame.itertuples():
        run = api.check(case.replace("load.mass", f"{row._2!r} kg"), row.duration_s)
        assert run.verdict.feasible == row.feasible
        shortest = run.verdict.shortest_duration_s
        if shortest is None:
            assert np.isnan(row.shortest_duration_s)
        else:
            assert shortest == pytest.approx(row.shortest_duration_s, rel=1e-12)
        worst = max(m.worst_ratio for m in run.verdict.limits)
        assert worst == pytest.approx(row.worst_ratio, rel=1e-12)


def test_a_local_sweep_equals_individual_checks(folder: Path) -> None:
    study = load_study(folder / "study.yaml")
    store = Store(folder / "out", study)
    summary = run_sweep(study, store, workers=2)
    frame = store.frame()
    assert summary.computed == 12 and list(frame["case"]) == list(range(12))
    assert list(frame["load.mass"].unique()) == pytest.approx(
        [200, 200 + 1400 / 3, 200 + 2800 / 3, 1600]
    )
    _compare(frame, folder)


def test_an_interrupted_sweep_resumes_and_ends_as_an_uninterrupted_one(folder: Path) -> None:
    study = load_study(folder / "study.yaml")
    whole = Store(folder / "whole", study)
    run_sweep(study, whole, workers=1)
    broken = Store(folder / "broken", study)
    written = []
    original = broken.write

    def write_then_die(rows):
        if len(written) == 2:
            raise KeyboardInterrupt
        written.append(original(rows))

    broken.write = write_then_die
    with pytest.raises(KeyboardInterrupt):
        run_sweep(study, broken, workers=1)
    assert len(broken.done()) == 4
    again = Store(folder / "broken", study)
    summary = run_sweep(study, again, workers=1)
    assert summary.resumed == 4 and summary.computed == 8
    assert not list((folder / "broken" / "cases").glob(".part-*"))
    pd.testing.assert_frame_equal(again.frame(), whole.frame())


@pytest.mark.parametrize(
    ("edit", "field"),
    [
        (("path: task.load.mass", "path: task.load.weight"), "axes[0].path"),
        (("from: 200 kg", "from: -200 kg"), "axes[0].grid.from"),
        (("values: [6 s, 10 s, 12 s]", "values: []"), "axes[1]"),
        (("path: task.load.mass", "path: pumps.main_pump.max_flows"), "axes[0].path"),
        (("values: [6 s, 10 s, 12 s]", "values: [6 s, 6 s]"), "axes[1]"),
        (("steps: 4", "steps: '4'"), "axes[0].grid.steps"),
        (("machine: machine.yaml", "machine: nope.yaml"), "machine"),
        (
            (
                "grid: {from: 200 kg, to: 1600 kg, steps: 4}",
                "values: [200 kg]\n  - path: "
                "task.path.E.position\n    positions: {x: {from: 1 m, to: 2 m, steps: 100000}, "
                "y: {from: 1 m, to: 2 m, steps: 100000}}",
            ),
            "axes[1].positions",
        ),
    ],
)
def test_bad_study_files_are_refused_before_any_case(folder: Path, edit, field: str) -> None:
    (folder / "bad.yaml").write_text(STUDY.replace(*edit))
    with pytest.raises(InputError) as err:
        load_study(folder / "bad.yaml")
    assert err.value.field.startswith(field)
    result = subprocess.run(
        [*HYDROTRAJ, "sweep", str(folder / "bad.yaml"), "--out", str(folder / "o")],
        capture_output=True,
        text=True,
    )
    assert result.returncode == 2 and "Traceback" not in result.stderr
    assert not (folder / "o" / "cases").exists() or not list((folder / "o" / "cases").iterdir())


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_through_a_scheduler_with_a_worker_killed_midway(folder: Path) -> None:
    """`dask scheduler` and two `dask worker` processes; one worker is killed once the first
    batches are in: the sweep ends with every case exactly once, equal to the checks."""
    bigger = STUDY.replace("steps: 4", "steps: 12").replace("batch: 2", "batch: 3")
    (folder / "study.yaml").write_text(bigger)
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    bin_dir = Path(sys.executable).parent
    env = os.environ | {"PYTHONUNBUFFERED": "1"}
    scheduler = subprocess.Popen(
        [str(bin_dir / "dask"), "scheduler", "--host", "127.0.0.1", "--port", str(port),
         "--no-dashboard"],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env,
    )  # fmt: skip
    workers = [
        subprocess.Popen(
            [str(bin_dir / "dask"), "worker", address, "--nthreads", "1", "--no-dashboard"],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            env=env,
        )
        for _ in range(2)
    ]
    try:
        sweep = subprocess.Popen(
            [*HYDROTRAJ, "sweep", str(folder / "study.yaml"), "--out", str(folder / "out"),
             "--scheduler", address],
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        )  # fmt: skip
        parts = folder / "out" / "cases"
        deadline = time.time() + 120
        while time.time() < deadline and len(list(parts.glob("part-*"))) < 2:
            time.sleep(0.05)
        workers[0].send_signal(signal.SIGKILL)
        _, err = sweep.communicate(timeout=300)
        assert sweep.returncode == 0, err
    finally:
        for process in [*workers, scheduler]:
            process.kill()
            process.wait()
    study = load_study(folder / "study.yaml")
    frame = Store(folder / "out", study).frame()
    assert list(frame["case"]) == list(range(36))
    _compare(frame.iloc[::7], folder)


def test_random_axes_are_reproducible_and_the_example_study_loads(tmp_path: Path) -> None:
    _, _, study_file = write_example(tmp_path, False)
    example = load_study(study_file)
    assert example.count == 72 and [a.column for a in example.axes] == [
        "load.mass",
        "duration_s",
    ]
    text = STUDY.replace(
        "grid: {from: 200 kg, to: 1600 kg, steps: 4}",
        "random: {from: 200 kg, to: 1600 kg, count: 5, seed: 3}",
    )
    (tmp_path / "random.yaml").write_text(text)
    first, second = load_study(tmp_path / "random.yaml"), load_study(tmp_path / "random.yaml")
    assert first.axes[0].values == second.axes[0].values
    assert all(200 <= v <= 1600 for v in first.axes[0].values) and first.count == 15
    expected = np.random.default_rng(3).uniform(200, 1600, 5)
    assert np.allclose(first.axes[0].values, expected)


def test_the_sweep_command_writes_maps_and_a_report(folder: Path) -> None:
    result = subprocess.run(
        [*HYDROTRAJ, "sweep", str(folder / "study.yaml"), "--out", str(folder / "out"),
         "--workers", "1"],
        capture_output=True, text=True,
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    assert "feasible" in result.stdout and "computed now" in result.stdout
    assert (folder / "out" / "feasibility.png").stat().st_size > 10_000
    html = (folder / "out" / "report.html").read_text()
    assert "task.load.mass" in html and "data:image/png;base64" in html
    again = subprocess.run(
        [*HYDROTRAJ, "sweep", str(folder / "study.yaml"), "--out", str(folder / "out")],
        capture_output=True, text=True,
    )  # fmt: skip
    assert again.returncode == 0 and "12" in again.stdout
    other = STUDY.replace("steps: 4", "steps: 5")
    (folder / "other.yaml").write_text(other)
    refused = subprocess.run(
        [*HYDROTRAJ, "sweep", str(folder / "other.yaml"), "--out", str(folder / "out")],
        capture_output=True, text=True,
    )  # fmt: skip
    assert refused.returncode == 2 and "another study" in refused.stderr


def test_a_workspace_map_moves_a_path_point(folder: Path) -> None:
    """Positions of E on a grid: each row equals a check of the task file with E written
    there (its IK solved anew); a position out of reach is a row with its error, not a
    failed sweep; the top view is drawn."""
    (folder / "ws.yaml").write_text(
        "machine: machine.yaml\ntask: task.yaml\naxes:\n  - path: task.path.E.position\n"
        "    positions:\n      x: {from: 2 m, to: 9 m, steps: 3}\n"
        "      y: {from: 1 m, to: 3.2 m, steps: 2}\nbatch: 2\n"
    )
    study = load_study(folder / "ws.yaml")
    assert study.count == 6 and study.axes[0].columns == ("E.x", "E.y", "E.z")
    store = Store(folder / "ws-out", study)
    run_sweep(study, store, workers=1)
    frame = store.frame()
    task_text = (folder / "task.yaml").read_text()
    unreachable = 0
    for row in frame.itertuples():
        moved = task_text.replace(
            "position: [2.0 m, 3.2 m, 1.0 m]", f"position: [{row._2!r} m, {row._3!r} m, 1.0 m]"
        )
        (folder / "moved.yaml").write_text(moved)
        try:
            run = api.check(api.load_case(folder / "machine.yaml", folder / "moved.yaml"), 6.0)
        except InputError as err:
            assert "path point E is unreachable" in row.error
            assert "path point E is unreachable" in str(err)
            unreachable += 1
            continue
        assert row.error == ""
        assert run.verdict.feasible == row.feasible
        assert max(m.worst_ratio for m in run.verdict.limits) == pytest.approx(row.worst_ratio)
    assert unreachable == 2  # 9 m is beyond the crane's reach
    from hydrotraj.report.study_figures import render_study_figures

    assert [n for _, n in render_study_figures(study, frame, folder)] == ["workspace_E_top.png"]


def test_optimal_adds_the_time_optimal_duration(folder: Path) -> None:
    (folder / "one.yaml").write_text(STUDY.replace("steps: 4", "steps: 1").replace(
        "values: [6 s, 10 s, 12 s]", "values: [6 s]"
    ))  # fmt: skip
    study = load_study(folder / "one.yaml")
    store = Store(folder / "opt", study, optimal=True)
    run_sweep(study, store, workers=1, optimal=True)
    (row,) = store.frame().itertuples()
    case = api.load_case(folder / "machine.yaml", folder / "task.yaml")
    expected = api.optimize(case.replace("load.mass", "200 kg"), 6.0).duration_s
    assert row.optimal_duration_s == pytest.approx(expected, rel=1e-12)
    with pytest.raises(InputError):
        Store(folder / "opt", study)  # the same folder without --optimal is another study


def test_a_killed_sweep_process_resumes_to_the_same_dataset(folder: Path) -> None:
    """SIGKILL the sweep command once two batches are written; the same command again
    finishes it, and the dataset equals an uninterrupted run's (no part half written)."""
    bigger = STUDY.replace("steps: 4", "steps: 10").replace("batch: 2", "batch: 3")
    (folder / "study.yaml").write_text(bigger)
    command = [*HYDROTRAJ, "sweep", str(folder / "study.yaml"), "--workers", "1"]
    sweep = subprocess.Popen(
        [*command, "--out", str(folder / "killed")],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True,
    )  # fmt: skip
    parts = folder / "killed" / "cases"
    deadline = time.time() + 120
    while time.time() < deadline and len(list(parts.glob("part-*"))) < 2:
        time.sleep(0.02)
    os.killpg(sweep.pid, signal.SIGKILL)
    sweep.wait()
    study = load_study(folder / "study.yaml")
    assert 0 < len(Store(folder / "killed", study).done()) < study.count
    again = subprocess.run(
        [*command, "--out", str(folder / "killed")], capture_output=True, text=True
    )
    assert again.returncode == 0, again.stderr
    whole = subprocess.run(
        [*command, "--out", str(folder / "whole")], capture_output=True, text=True
    )
    assert whole.returncode == 0, whole.stderr
    resumed = Store(folder / "killed", study).frame()
    pd.testing.assert_frame_equal(resumed, Store(folder / "whole", study).frame())
    assert not list(parts.glob(".part-*"))


def test_a_bad_scheduler_or_a_damaged_part_is_a_clean_error(folder: Path) -> None:
    out = folder / "out"
    bad = subprocess.run(
        [*HYDROTRAJ, "sweep", str(folder / "study.yaml"), "--out", str(out),
         "--scheduler", "bogus://x"],
        capture_output=True, text=True,
    )  # fmt: skip
    assert bad.returncode == 2 and "--scheduler" in bad.stderr and "Traceback" not in bad.stderr
    assert not out.exists()
    study = load_study(folder / "study.yaml")
    run_sweep(study, Store(out, study), workers=1)
    part = sorted((out / "cases").glob("part-*"))[0]
    part.write_bytes(part.read_bytes()[:100])
    damaged = subprocess.run(
        [*HYDROTRAJ, "sweep", str(folder / "study.yaml"), "--out", str(out)],
        capture_output=True, text=True,
    )  # fmt: skip
    assert (
        damaged.returncode == 2 and "is damaged" in damaged.stderr and part.name in damaged.stderr
    )
