"""A motion made elsewhere, from a CSV file: read back from hydrotraj's own time series it is
judged exactly as the run that wrote it; positions alone become a spline whose rates match a
closed form; units in the header convert; every malformed file is one clear error."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from hydrotraj import api
from hydrotraj.case import Case
from hydrotraj.errors import InputError
from hydrotraj.files import motion_csv
from hydrotraj.files.examples import write_example
from hydrotraj.files.motion_csv import read_motion_csv
from hydrotraj.report.files import write_timeseries_csv

HYDROTRAJ = [sys.executable, "-m", "hydrotraj"]


@pytest.fixture(scope="module")
def written(example_case: Case, tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, object]:
    """The example at 10 s, and its timeseries.csv."""
    run = api.check(example_case, 10.0)
    path = tmp_path_factory.mktemp("motion") / "timeseries.csv"
    write_timeseries_csv(run, path)
    return path, run


def test_a_time_series_read_back_is_judged_as_the_run_that_wrote_it(
    example_case: Case, written
) -> None:
    path, run = written
    case, motion = api.load_motion(example_case, path)
    again = api.check_motion(case, motion)
    assert motion.label == f"given ({path})"
    np.testing.assert_array_equal(motion.t, run.t)
    np.testing.assert_allclose(motion.q, run.trajectory.q, rtol=0, atol=0)
    assert [(m.limit, m.component) for m in again.verdict.limits] == [
        (m.limit, m.component) for m in run.verdict.limits
    ]
    for mine, theirs in zip(again.verdict.limits, run.verdict.limits, strict=True):
        assert mine.worst_ratio == pytest.approx(theirs.worst_ratio, rel=1e-12)
    # The samples stretched uniformly (exact) give the path's own shortest duration here.
    assert again.verdict.shortest_duration_s == pytest.approx(
        run.verdict.shortest_duration_s, rel=1e-9
    )
    assert case.inputs[-1].role == "motion"
    assert "its load comes within 0.000 m of S (at 0.00 s)" in again.verdict.notes[-1]


def _quintic(t: np.ndarray, rise: np.ndarray, duration: float) -> tuple[np.ndarray, ...]:
    """A rest-to-rest quintic of each joint by ``rise`` (n,) over ``duration``: q, q̇, q̈."""
    tau = (t / duration)[:, None]
    shape = 10 * tau**3 - 15 * tau**4 + 6 * tau**5
    rate = (30 * tau**2 - 60 * tau**3 + 30 * tau**4) / duration
    accel = (60 * tau - 180 * tau**2 + 120 * tau**3) / duration**2
    return shape * rise, rate * rise, accel * rise


def test_positions_alone_become_a_spline_with_the_rates_of_the_motion(
    example_case: Case, tmp_path: Path
) -> None:
    """A quintic logged at 50 Hz as positions only (with units in the header): the spline's
    rates and accelerations match the closed form to 0.2 % and 4 % of their peaks (the most
    at the ends, where the end slopes are estimated), and the
    verdict's worst ratios those of the exact motion to 1 %."""
    start = example_case.path().waypoints[0]
    rise = np.radians([30.0, 10.0, -15.0, 20.0])
    duration = 8.0
    t = np.linspace(0.0, duration, 401)
    q, _, _ = _quintic(t, rise, duration)
    q = q + start
    names = example_case.plant.independent_names
    header = "t [ms]," + ",".join(f"q.{n} [deg]" for n in names)
    rows = np.column_stack([t * 1e3, np.degrees(q)])
    path = tmp_path / "logged.csv"
    np.savetxt(path, rows, delimiter=",", header=header, comments="", fmt="%.15g")

    case, motion = api.load_motion(example_case, path)
    exact_q, exact_qd, exact_qdd = _quintic(motion.t, rise, duration)
    np.testing.assert_allclose(motion.q, exact_q + start, atol=1e-6)  # the spline's own error
    assert np.max(np.abs(motion.qd - exact_qd)) < 2e-3 * np.max(np.abs(exact_qd))
    assert np.max(np.abs(motion.qdd - exact_qdd)) < 4e-2 * np.max(np.abs(exact_qdd))
    assert motion.t[-1] == pytest.approx(duration)

    from hydrotraj.motion.trajectory import Trajectory

    exact = Trajectory.from_arrays(motion.t, exact_q + start, exact_qd, exact_qdd)
    judged = api.check_motion(case, motion, shortest=False).verdict
    reference = api.evaluate(case.plant, case.params, exact).verdict
    worst = {(m.limit, m.component): m.worst_ratio for m in reference.limits}
    for margin in judged.limits:
        assert margin.worst_ratio == pytest.approx(worst[margin.limit, margin.component], rel=1e-2)


def _csv(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "motion.csv"
    path.write_text(text, encoding="utf-8")
    return path


BAD = {
    "empty": ("", "", "is empty"),
    "no t": ("q.slew,q.boom,q.jib,q.rotator\n0,0,0,0\n", "t", "missing"),
    "a joint missing": ("t,q.slew,q.boom,q.jib\n0,0,0,0\n1,0,0,0\n", "q.rotator", "missing"),
    "rates of some joints": (
        "t,q.slew,q.boom,q.jib,q.rotator,qd.slew\n0,0,0,0,0,0\n1,0,0,0,0,0\n",
        "qd.boom",
        "every joint or none",
    ),
    "rates without accelerations": (
        "t,q.slew,q.boom,q.jib,q.rotator,qd.slew,qd.boom,qd.jib,qd.rotator\n"
        "0,0,0,0,0,0,0,0,0\n1,0,0,0,0,0,0,0,0\n",
        "qdd.slew",
        "accelerations too",
    ),
    "a word": ("t,q.slew,q.boom,q.jib,q.rotator\n0,0,0,0,0\n1,x,0,0,0\n", "row 3", "found 'x'"),
    "nan": ("t,q.slew,q.boom,q.jib,q.rotator\n0,0,0,0,0\n1,nan,0,0,0\n", "row 3", "finite"),
    "short row": ("t,q.slew,q.boom,q.jib,q.rotator\n0,0,0,0\n", "row 2", "has 4 values"),
    "one sample": ("t,q.slew,q.boom,q.jib,q.rotator\n0,0,0,0,0\n", "", "fewer than two"),
    "time back": (
        "t,q.slew,q.boom,q.jib,q.rotator\n0,0,0,0,0\n1,0,0,0,0\n1,0,0,0,0\n",
        "row 4",
        "must increase",
    ),
    "an angle in mm": ("t,q.slew [mm],q.boom,q.jib,q.rotator\n0,0,0,0,0\n", "q.slew", "kind"),
    "twice": ("t,t,q.slew,q.boom,q.jib,q.rotator\n", "t", "twice"),
    "not a unit": ("t [parsecs per fortnight],q.slew,q.boom,q.jib,q.rotator\n", "t", "unit"),
}


@pytest.mark.parametrize("name", sorted(BAD))
def test_a_malformed_motion_file_is_one_error_naming_where(
    example_case: Case, tmp_path: Path, name: str
) -> None:
    text, field, problem = BAD[name]
    with pytest.raises(InputError) as caught:
        read_motion_csv(_csv(tmp_path, text), example_case.plant)
    assert caught.value.field == field, str(caught.value)
    assert problem in caught.value.problem, str(caught.value)


def test_a_motion_file_is_bounded_before_it_is_read(
    example_case: Case, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    huge = tmp_path / "huge.csv"
    with huge.open("wb") as handle:
        handle.truncate(motion_csv.MAX_MOTION_BYTES + 1)  # sparse: nothing is written
    with pytest.raises(InputError, match="at most 64 MB"):
        read_motion_csv(huge, example_case.plant)
    fifo = tmp_path / "fifo.csv"
    os.mkfifo(fifo)
    with pytest.raises(InputError, match="not a regular file"):
        read_motion_csv(fifo, example_case.plant)
    monkeypatch.setattr(motion_csv, "MAX_SAMPLES", 3)
    rows = "t,q.slew,q.boom,q.jib,q.rotator\n" + "".join(f"{i},0,0,0,0\n" for i in range(5))
    with pytest.raises(InputError, match="more than 3 rows"):
        read_motion_csv(_csv(tmp_path, rows), example_case.plant)


def test_the_command_line_judges_a_given_motion(tmp_path: Path, written) -> None:
    path, run = written
    write_example(tmp_path / "ex")
    machine, task = tmp_path / "ex" / "machine.yaml", tmp_path / "ex" / "task.yaml"
    done = subprocess.run(
        [*HYDROTRAJ, "check", str(machine), str(task), "--trajectory", str(path), "--json"],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stderr
    import json

    document = json.loads(done.stdout)
    (verdict,) = document["runs"]
    assert verdict["feasible"] is True
    assert verdict["profile"] == f"given ({path})"
    assert verdict["shortest_duration_s"] == pytest.approx(
        run.verdict.shortest_duration_s, rel=1e-9
    )
    assert document["provenance"]["inputs"][-1]["role"] == "motion"
    both = subprocess.run(
        [*HYDROTRAJ, "check", str(machine), str(task), "--trajectory", str(path), "-d", "5 s"],
        capture_output=True,
        text=True,
    )
    assert both.returncode == 2
    assert "--duration: a motion given with --trajectory has its own timing" in both.stderr
    assert "Traceback" not in both.stderr
