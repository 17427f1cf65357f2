"""Sweeps on Dask: the same numbers as individual checks, resumable, through a real
scheduler with a worker killed midway, and bad study files refused before any case runs."""

from __future__ import annotations

import contextlib
import os
import re
import signal
import socket
import subprocess
import sys
import time
from collections.abc import Callable, Iterator
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from hydrotraj import api
from hydrotraj.errors import InputError
from hydrotraj.files.examples import write_example
from hydrotraj.study.spec import load_study
from hydrotraj.study.store import Store
from hydrotraj.study.sweep import case_row, evaluate_on_worker, run_sweep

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


# --------------------------------------------------------------------------------------------
# Studies that can always finish, with bounded work in flight


CLASHING = {
    "rod and bore": (
        "actuators.lift_cylinder.rod",
        "[50 mm, 90 mm]",
        "actuators.lift_cylinder.bore",
        "[80 mm, 100 mm]",
        "actuators[0].rod: rod (0.09 m) must be smaller than bore (0.08 m)",
    ),
    "return and relief pressure": (
        "actuators.lift_cylinder.return_pressure",
        "[0 bar, 100 bar]",
        "pumps.main_pump.relief_pressure",
        "[150 bar, 230 bar]",
        "actuators[0].return_pressure: return pressure leaves the cylinder no pulling force "
        "at its relief pressure of 150 bar",
    ),
}


def _clashing_study(folder: Path, clash: str) -> Path:
    first, first_values, second, second_values, _ = CLASHING[clash]
    (folder / "clash.yaml").write_text(
        f"machine: machine.yaml\ntask: task.yaml\naxes:\n"
        f"  - path: {first}\n    values: {first_values}\n"
        f"  - path: {second}\n    values: {second_values}\n"
        "batch: 3\n"
    )
    return folder / "clash.yaml"


@pytest.mark.parametrize("clash", list(CLASHING))
def test_a_case_whose_values_break_a_rule_is_a_row_with_its_error(folder: Path, clash) -> None:
    """Each value is valid alone; one combination is not. That case aborted the whole sweep
    with a ParameterError traceback (after Dask's retries), and every resume again."""
    study = load_study(_clashing_study(folder, clash))
    values = [study.case_values(n) for n in range(study.count)]
    rows = [case_row(study.case, study.axes, n, v) for n, v in enumerate(values)]
    broken = [row for row in rows if row["error"]]
    assert len(broken) == 1
    (row,) = broken
    assert row["error"] == f"{folder / 'machine.yaml'}: {CLASHING[clash][4]}"
    assert row["feasible"] is False and np.isnan(row["worst_ratio"])
    case = api.load_case(folder / "machine.yaml", folder / "task.yaml")
    for row, value in zip(rows, values, strict=True):
        if not row["error"]:
            changes = {a.parameter: v for a, v in zip(study.axes, value, strict=True)}
            run = api.check(case.replace_many(changes), 6.0)
            assert run.verdict.feasible == row["feasible"]
            assert max(m.worst_ratio for m in run.verdict.limits) == row["worst_ratio"]


def test_a_sweep_with_clashing_axes_ends_and_counts_its_errors(folder: Path) -> None:
    result = subprocess.run(
        [*HYDROTRAJ, "sweep", str(_clashing_study(folder, "rod and bore")), "--out",
         str(folder / "out"), "--workers", "1"],
        capture_output=True, text=True,
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    frame = pd.read_parquet(folder / "out" / "cases")
    assert len(frame) == 4 and (frame["error"] != "").sum() == 1
    assert re.search(r"not evaluated[^\n]*\b1\b", result.stdout), result.stdout


def test_a_study_over_the_case_cap_is_refused_before_its_values_are_checked(
    folder: Path,
) -> None:
    """Every value of every axis was validated first (82-107 s for 8 axes of 100 000)."""
    paths = [
        "task.load.mass", "actuators.lift_cylinder.bore", "actuators.jib_cylinder.bore",
        "pumps.main_pump.max_flow", "pumps.main_pump.max_power", "pumps.slew_pump.max_flow",
        "actuators.slew_motor.displacement",
    ]  # fmt: skip
    units = ["kg", "mm", "mm", "L/min", "kW", "L/min", "cm3/rev"]
    axes = "".join(
        f"  - path: {p}\n    grid: {{from: 10 {u}, to: 20 {u}, steps: 100000}}\n"
        for p, u in zip(paths, units, strict=True)
    )
    # A value no file would accept comes first: checked before the count, it was the error.
    head = "machine: machine.yaml\ntask: task.yaml\naxes:\n"
    (folder / "huge.yaml").write_text(f"{head}  - path: task.duration\n    values: [-1 s]\n{axes}")
    start = time.monotonic()
    with pytest.raises(InputError) as err:
        load_study(folder / "huge.yaml")
    assert time.monotonic() - start < 30  # a hang guard: this took minutes
    assert err.value.field == "axes"
    assert err.value.problem == (
        "100,000,000,000,000,000,000,000,000,000,000,000 cases; a study runs at most 1,000,000"
    )


class _CountingClient:
    """A real client whose batch submissions are counted (the test's view of the work in
    flight: batches submitted and not yet written)."""

    def __init__(self, client) -> None:
        self._client = client
        self.batches = 0

    def submit(self, function, *args, **kwargs):
        if function is evaluate_on_worker:
            self.batches += 1
        return self._client.submit(function, *args, **kwargs)

    def __getattr__(self, name: str):
        return getattr(self._client, name)


@pytest.fixture(scope="module")
def two_workers():
    from distributed import Client, LocalCluster

    with (
        LocalCluster(
            n_workers=2,
            threads_per_worker=1,
            host="127.0.0.1",
            dashboard_address=None,
            scheduler_kwargs={"dashboard_address": "127.0.0.1:0"},  # not 8787, maybe taken
        ) as cluster,
        Client(cluster, set_as_default=False) as client,
    ):
        yield client


def test_only_a_few_batches_per_worker_are_in_flight(folder: Path, two_workers) -> None:
    """All batches were submitted before any result was read: 1 000 000 cases at batch 1
    held 2 GB and finished none in 7 minutes."""
    (folder / "many.yaml").write_text(
        STUDY.replace("steps: 4", "steps: 12").replace("batch: 2", "batch: 1")
    )
    study = load_study(folder / "many.yaml")
    store = Store(folder / "out", study)
    counting = _CountingClient(two_workers)
    in_flight = []
    write = store.write

    def write_and_count(rows):
        in_flight.append(counting.batches - len(in_flight))
        return write(rows)

    store.write = write_and_count
    summary = run_sweep(study, store, client=counting)
    assert summary.computed == 36 and counting.batches == 36
    assert max(in_flight) <= 3 * 2  # three batches per worker thread
    assert list(store.frame()["case"]) == list(range(36))


def test_a_million_case_study_at_batch_one_starts_writing_at_once(folder: Path) -> None:
    """Within the limits (1 000 000 cases, batch 1): its first parts come within seconds
    (a hang guard: they came never), the client's memory flat (see
    benchmarks/bench_sweep_memory.py)."""
    (folder / "million.yaml").write_text(
        STUDY.replace("steps: 4", "steps: 1000")
        .replace("values: [6 s, 10 s, 12 s]", "grid: {from: 6 s, to: 16 s, steps: 1000}")
        .replace("batch: 2", "batch: 1")
    )
    assert load_study(folder / "million.yaml").count == 1_000_000
    sweep = subprocess.Popen(
        [*HYDROTRAJ, "sweep", str(folder / "million.yaml"), "--out", str(folder / "out"),
         "--workers", "1"],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True,
    )  # fmt: skip
    try:
        parts = folder / "out" / "cases"
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and len(list(parts.glob("part-*"))) < 10:
            assert sweep.poll() is None
            time.sleep(0.05)
        assert len(list(parts.glob("part-*"))) >= 10
    finally:
        os.killpg(sweep.pid, signal.SIGKILL)
        sweep.wait()


# --------------------------------------------------------------------------------------------
# One writer per folder; lost workers and a lost scheduler


def _wait_for(condition, what: str, seconds: float = 120) -> None:
    """Poll ``condition`` (a hang guard of ``seconds``, never a performance figure)."""
    deadline = time.monotonic() + seconds
    while not condition():
        assert time.monotonic() < deadline, f"no {what} within {seconds} s"
        time.sleep(0.05)


def test_a_second_sweep_on_a_running_sweeps_folder_is_refused_and_harms_nothing(
    folder: Path,
) -> None:
    """Two sweeps of one study at once (differing only in batch) both wrote: 131 rows for 72
    cases, summaries counting the same cases twice; a second one deleted the first's part in
    flight. Now the second is refused at once, naming the first; the first, killed, leaves
    a stale temporary that the next run (holding the lock) removes, and it resumes."""
    command = [*HYDROTRAJ, "sweep", str(folder / "study.yaml"), "--out", str(folder / "out")]
    log = folder / "first.log"
    with log.open("w") as stderr:
        first = subprocess.Popen(
            [*command, "--workers", "1"], stdout=subprocess.DEVNULL, stderr=stderr,
            env=os.environ | {"HYDROTRAJ_TEST_PAUSE": "part-staged"}, start_new_session=True,
        )  # fmt: skip
    try:
        _wait_for(lambda: "paused at part-staged" in log.read_text(), "paused first sweep")
        in_flight = sorted((folder / "out" / "cases").glob(".part-*"))
        assert len(in_flight) == 1
        (folder / "batch.yaml").write_text(STUDY.replace("batch: 2", "batch: 5"))
        second = subprocess.run(
            [*HYDROTRAJ, "sweep", str(folder / "batch.yaml"), "--out", str(folder / "out")],
            capture_output=True, text=True,
        )  # fmt: skip
        assert second.returncode == 2 and "Traceback" not in second.stderr
        assert (
            f"{folder / 'out'}: --out: is being written by another hydrotraj run "
            f"(hydrotraj sweep, pid {first.pid}, since 20"
        ) in second.stderr
        assert sorted((folder / "out" / "cases").glob(".part-*")) == in_flight
    finally:
        os.killpg(first.pid, signal.SIGKILL)
        first.wait()
    third = subprocess.run(command, capture_output=True, text=True)
    assert third.returncode == 0, third.stderr
    frame = pd.read_parquet(folder / "out" / "cases")
    assert sorted(frame["case"]) == list(range(12))
    assert not list((folder / "out" / "cases").glob(".part-*"))
    feasible = re.search(r"feasible\W+(\d+) \(", third.stdout)
    assert feasible and int(feasible.group(1)) == int(frame["feasible"].sum())


def _running(process: subprocess.Popen) -> bool:
    """True while ``process`` runs; the test fails with its error output if it ended."""
    if process.poll() is None:
        return True
    pytest.fail(f"the sweep ended with {process.returncode}: {process.communicate()[1]}")


@contextlib.contextmanager
def _dask_cluster(port: int) -> Iterator[Callable[[], subprocess.Popen]]:
    """`dask scheduler` on ``port``; yields a function that starts a `dask worker` there.
    Everything started is killed at the end."""
    dask = str(Path(sys.executable).parent / "dask")
    quiet = {"stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL}
    address = f"tcp://127.0.0.1:{port}"
    scheduler = [dask, "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"]
    started = [subprocess.Popen(scheduler, **quiet)]

    def worker() -> subprocess.Popen:
        command = [dask, "worker", address, "--nthreads", "1", "--no-dashboard", "--no-nanny"]
        started.append(subprocess.Popen(command, **quiet))
        return started[-1]

    try:
        yield worker
    finally:
        for process in started:
            process.kill()
            process.wait()


SLOW = STUDY.replace("batch: 2", "batch: 1")
"""12 cases of about 0.2 s each (with --optimal), one per batch: time to act between parts."""


def test_the_only_worker_holding_the_base_case_killed_costs_a_retry(folder: Path) -> None:
    """The base case was scattered to the workers there were; the worker that alone held it
    killed, Dask forgot it and cancelled every batch (FutureCancelledError ... already
    forgotten): the kill test failed 1 run in 2 when the second worker joined late. Here it
    joins only after the first is killed."""
    (folder / "study.yaml").write_text(SLOW)
    port = _free_port()
    with _dask_cluster(port) as worker:
        first = worker()
        sweep = subprocess.Popen(
            [*HYDROTRAJ, "sweep", str(folder / "study.yaml"), "--out", str(folder / "out"),
             "--scheduler", f"tcp://127.0.0.1:{port}", "--optimal"],
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        )  # fmt: skip
        parts = folder / "out" / "cases"
        _wait_for(lambda: _running(sweep) and len(list(parts.glob("part-*"))) >= 2, "parts")
        first.kill()
        first.wait()
        worker()
        _, err = sweep.communicate(timeout=300)
        assert sweep.returncode == 0, err
    study = load_study(folder / "study.yaml")
    frame = Store(folder / "out", study, optimal=True).frame()
    assert list(frame["case"]) == list(range(12))
    _compare(frame.iloc[::5], folder)


def test_a_lost_scheduler_ends_the_sweep_in_one_line_and_the_same_command_resumes(
    folder: Path,
) -> None:
    (folder / "study.yaml").write_text(SLOW)
    port = _free_port()
    command = [*HYDROTRAJ, "sweep", str(folder / "study.yaml"), "--out", str(folder / "out"),
               "--scheduler", f"tcp://127.0.0.1:{port}", "--optimal"]  # fmt: skip
    parts = folder / "out" / "cases"
    with _dask_cluster(port) as worker:
        worker()
        sweep = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        _wait_for(lambda: _running(sweep) and len(list(parts.glob("part-*"))) >= 2, "parts")
    # The scheduler and its worker are gone for good.
    _, err = sweep.communicate(timeout=120)
    assert sweep.returncode == 2 and "Traceback" not in err, err
    (line,) = [line for line in err.splitlines() if line.startswith("error:")]
    assert line.startswith(
        f"error: command line: --scheduler: lost the connection to tcp://127.0.0.1:{port}"
    )
    assert line.endswith("finished cases are kept: run the same command again to resume")
    kept = len(list(parts.glob("part-*")))
    assert 2 <= kept < 12 and f"the {kept} finished cases" in line
    with _dask_cluster(port) as worker:
        worker()
        again = subprocess.run(command, capture_output=True, text=True, timeout=300)
    assert again.returncode == 0, again.stderr
    study = load_study(folder / "study.yaml")
    frame = Store(folder / "out", study, optimal=True).frame()
    assert list(frame["case"]) == list(range(12))
    _compare(frame.iloc[::5], folder)
