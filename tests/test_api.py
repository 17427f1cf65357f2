"""The API as a whole: the same machine described twice, the result objects, every profile."""

from __future__ import annotations

import copy
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import hydrotraj
from hydrotraj import api
from hydrotraj.case import Case
from hydrotraj.errors import InputError
from hydrotraj.files import build, examples
from hydrotraj.files.reading import parse_yaml
from hydrotraj.files.schema import machine_from_dict, task_from_dict
from hydrotraj.motion.timelaw import DurationError, UniformTimeLaw
from hydrotraj.motion.trajectory import TrajectoryError

DATA = Path(__file__).parent / "data"
EXAMPLE = Path(hydrotraj.__file__).parent / "examples" / "loader_crane"


@pytest.fixture(scope="module")
def dh_case() -> Case:
    return api.load_case(None, None)


def test_urdf_and_dh_descriptions_give_the_same_verdicts(dh_case: Case) -> None:
    urdf_case = api.load_case(DATA / "loader_crane_urdf.yaml", EXAMPLE / "task.yaml")
    np.testing.assert_allclose(urdf_case.path().waypoints, dh_case.path().waypoints, atol=1e-9)
    for duration in (6.0, 10.0):
        a, b = api.check(urdf_case, duration), api.check(dh_case, duration)
        assert a.verdict.feasible == b.verdict.feasible
        assert [(m.limit, m.component) for m in a.verdict.margins] == [
            (m.limit, m.component) for m in b.verdict.margins
        ]
        np.testing.assert_allclose(
            [m.worst_ratio for m in a.verdict.margins],
            [m.worst_ratio for m in b.verdict.margins],
            rtol=1e-9,
        )
        np.testing.assert_allclose(a.dynamics.drive, b.dynamics.drive, rtol=1e-9, atol=1e-6)


def test_to_pandas_has_one_row_per_sample_and_si_columns(dh_case: Case) -> None:
    run = api.check(dh_case, 6.0, wrenches=True)
    frame = run.to_pandas()
    assert len(frame) == len(run.t)
    assert frame["t"].iloc[-1] == pytest.approx(6.0)
    # The pump's flow column is the sum of its actuators' flows.
    fed = ["lift_cylinder", "jib_cylinder", "rotator_motor"]
    np.testing.assert_allclose(
        frame["flow.main_pump"], frame[[f"flow.{a}" for a in fed]].sum(axis=1)
    )
    # drive = Gᵀ tau: the boom drive carries the pantograph's reaction, tau_boom − tau_level.
    np.testing.assert_allclose(frame["drive.boom"], frame["tau.boom"] - frame["tau.level"])


@pytest.mark.parametrize("profile", ["cubic-via", "quintic", "trapezoidal"])
def test_every_profile_runs_and_passes_through_the_path_points(profile: str) -> None:
    case = api.load_case(None, None).with_profile(profile)
    assert case.task.profile == profile
    run = api.check(case, 10.0)
    knots = np.searchsorted(run.t, run.trajectory.knots)
    np.testing.assert_allclose(run.trajectory.q[knots], case.path().waypoints, atol=1e-12)
    assert run.verdict.duration_s == 10.0


YamlPath = tuple[str | int, ...]


def _numeric_leaves(node: Any, path: YamlPath = ()) -> Iterator[YamlPath]:
    """Paths to every number (bare or with a unit) in a YAML tree."""
    if isinstance(node, dict):
        for key, value in node.items():
            yield from _numeric_leaves(value, (*path, key))
    elif isinstance(node, list):
        for i, value in enumerate(node):
            yield from _numeric_leaves(value, (*path, i))
    elif _is_number(node):
        yield path


def _is_number(node: Any) -> bool:
    if isinstance(node, bool):
        return False
    if isinstance(node, int | float):
        return True
    return isinstance(node, str) and node.split(" ")[0].lstrip("-").replace(".", "", 1).isdigit()


def _scaled(value: Any, factor: float) -> Any:
    if isinstance(value, str):
        number, _, unit = value.partition(" ")
        return f"{float(number) * factor!r} {unit}".strip()
    return value * factor


@pytest.mark.parametrize("seed", range(3))
def test_perturbed_examples_give_a_verdict_or_a_clean_error(seed: int) -> None:
    """Whatever numbers the files hold, the whole check ends in a verdict or an InputError."""
    machine_data = parse_yaml(examples.example_text("machine.yaml"), "m.yaml")
    task_data = parse_yaml(examples.example_text("task.yaml"), "t.yaml")
    leaves = [("m", p) for p in _numeric_leaves(machine_data)]
    leaves += [("t", p) for p in _numeric_leaves(task_data)]

    @settings(max_examples=40, deadline=None, suppress_health_check=list(HealthCheck))
    @given(
        picks=st.lists(st.sampled_from(leaves), min_size=1, max_size=3),
        factor=st.sampled_from([0.0, -1.0, 1e-3, 0.5, 1.7, 10.0, 1e3]),
    )
    def check(picks: list[tuple[str, YamlPath]], factor: float) -> None:
        data = {"m": copy.deepcopy(machine_data), "t": copy.deepcopy(task_data)}
        for which, path in picks:
            node = data[which]
            for key in path[:-1]:
                node = node[key]
            node[path[-1]] = _scaled(node[path[-1]], factor)
        try:
            machine = machine_from_dict(data["m"], "m.yaml")
            task = task_from_dict(data["t"], "t.yaml")
            case = build.case_from_specs(machine, task, "m.yaml", "t.yaml")
            run = api.check(case, case.task.durations_s[0])
        except InputError:
            return
        assert isinstance(run.verdict.feasible, bool)
        run.verdict.to_dict()

    check()


@pytest.mark.parametrize("duration", ["6", None, True, 6 + 0j, float("nan"), -1.0, 0.0])
def test_check_refuses_what_is_not_a_duration(dh_case: Case, duration: object) -> None:
    with pytest.raises(InputError, match="duration"):
        api.check(dh_case, duration)  # type: ignore[arg-type]


@pytest.mark.parametrize(
    "t",
    [
        np.array([0.0, 3.0, 2.0, 6.0]),  # unsorted
        np.array([0.0, 3.0, 7.0]),  # beyond the duration
        np.array([-1.0, 3.0, 6.0]),  # before the start
        np.array([]),
        np.array([[0.0, 6.0]]),
        "0 to 6",
    ],
)
def test_trajectory_instants_are_checked(dh_case: Case, t: object) -> None:
    with pytest.raises(TrajectoryError):
        dh_case.trajectory(6.0, t=t)  # type: ignore[arg-type]


@pytest.mark.parametrize("duration", ["6", None, float("inf"), -2.0])
def test_a_time_law_refuses_what_is_not_a_duration(duration: object) -> None:
    with pytest.raises(DurationError):
        UniformTimeLaw(duration)  # type: ignore[arg-type]


def test_a_task_given_lists_is_still_hashable_and_checked(dh_case: Case) -> None:
    import dataclasses

    from hydrotraj.motion.task import Target, Task, TaskError

    task = Task(
        "t",
        [Target("A", [5.5, -2.0, -0.8], 0.0), Target("B", np.array([3.8, 0.5, 2.4]), 0.7)],
        [0, 1],
        [6],
        branch=[("jib", "negative")],
    )
    assert hash(task) == hash(dataclasses.replace(task))
    assert api.check(dataclasses.replace(dh_case, task=task), 6.0).verdict.duration_s == 6.0
    with pytest.raises(TaskError):
        dh_case.with_profile("cubic")


@pytest.mark.parametrize("rate", [float("nan"), float("inf"), 0.0, -5.0, 1e9])
def test_a_sample_rate_out_of_bounds_is_refused(dh_case: Case, rate: float) -> None:
    from hydrotraj.motion.timelaw import UniformTimeLaw
    from hydrotraj.motion.trajectory import SamplingError, sample

    with pytest.raises(SamplingError):
        sample(dh_case.path(), UniformTimeLaw(6.0), rate)


def test_complex_joint_positions_are_refused() -> None:
    from hydrotraj.motion.trajectory import Trajectory

    t = np.linspace(0.0, 1.0, 5)
    q = np.zeros((5, 2), dtype=complex)
    with pytest.raises(TrajectoryError, match="complex"):
        Trajectory.from_arrays(t, q, q.real, q.real)


def test_an_unreachable_point_is_solved_once(
    dh_case: Case, monkeypatch: pytest.MonkeyPatch
) -> None:
    """An IK failure is remembered like a solution: a sweep over unreachable points does not
    search again for each case."""
    import dataclasses

    from hydrotraj.motion import path as path_module
    from hydrotraj.motion.ik import UnreachableError

    calls = []
    solve = path_module.solve_path_with_notes
    monkeypatch.setattr(
        path_module, "solve_path_with_notes", lambda *args: calls.append(1) or solve(*args)
    )
    far = dh_case.task.targets[0].__class__("far", (30.0, 0.0, 0.0), 0.0)
    task = dataclasses.replace(
        dh_case.task, targets=(far, dh_case.task.targets[1]), fractions=(0, 1)
    )
    case = dataclasses.replace(dh_case, task=task)
    for _ in range(3):
        with pytest.raises(UnreachableError):
            case.path()
    assert len(calls) == 1
