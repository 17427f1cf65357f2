"""The pipeline as a whole: the same machine described twice, and the result objects."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from hydrotraj import pipeline

DATA = Path(__file__).parent / "data"
EXAMPLE = Path(pipeline.__file__).parent / "examples" / "loader_crane"


@pytest.fixture(scope="module")
def dh_case() -> pipeline.Case:
    return pipeline.load_case(None, None)


def test_urdf_and_dh_descriptions_give_the_same_verdicts(dh_case: pipeline.Case) -> None:
    urdf_case = pipeline.load_case(DATA / "loader_crane_urdf.yaml", EXAMPLE / "task.yaml")
    np.testing.assert_allclose(urdf_case.waypoints, dh_case.waypoints, atol=1e-9)
    for duration in (6.0, 10.0):
        a, b = pipeline.evaluate(urdf_case, duration), pipeline.evaluate(dh_case, duration)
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


def test_to_pandas_has_one_row_per_sample_and_si_columns(dh_case: pipeline.Case) -> None:
    run = pipeline.evaluate(dh_case, 6.0, wrenches=True)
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
    case = pipeline.with_profile(pipeline.load_case(None, None), profile)
    assert case.task.trajectory.profile == profile
    run = pipeline.evaluate(case, 10.0)
    knots = np.searchsorted(run.t, run.trajectory.knots)
    np.testing.assert_allclose(run.trajectory.q[knots], case.waypoints, atol=1e-12)
    assert run.verdict.duration_s == 10.0


def _numeric_leaves(node, path=()):
    """Paths to every number (bare or with a unit) in a YAML tree."""
    if isinstance(node, dict):
        for key, value in node.items():
            yield from _numeric_leaves(value, (*path, key))
    elif isinstance(node, list):
        for i, value in enumerate(node):
            yield from _numeric_leaves(value, (*path, i))
    elif _is_number(node):
        yield path


def _is_number(node) -> bool:
    if isinstance(node, bool):
        return False
    if isinstance(node, int | float):
        return True
    return isinstance(node, str) and node.split(" ")[0].lstrip("-").replace(".", "", 1).isdigit()


def _scaled(value, factor: float):
    if isinstance(value, str):
        number, _, unit = value.partition(" ")
        return f"{float(number) * factor!r} {unit}".strip()
    return value * factor


@pytest.mark.parametrize("seed", range(3))
def test_perturbed_examples_give_a_verdict_or_a_clean_error(seed: int) -> None:
    """Whatever numbers the files hold, the whole check ends in a verdict or an InputError."""
    import copy

    from hypothesis import HealthCheck, given, settings
    from hypothesis import strategies as st

    from hydrotraj import config
    from hydrotraj.errors import InputError
    from hydrotraj.machine import build_machine

    machine_data = config.parse_yaml(config.example_text("machine.yaml"), "m.yaml")
    task_data = config.parse_yaml(config.example_text("task.yaml"), "t.yaml")
    leaves = [("m", p) for p in _numeric_leaves(machine_data)]
    leaves += [("t", p) for p in _numeric_leaves(task_data)]

    @settings(max_examples=40, deadline=None, suppress_health_check=list(HealthCheck))
    @given(
        picks=st.lists(st.sampled_from(leaves), min_size=1, max_size=3),
        factor=st.sampled_from([0.0, -1.0, 1e-3, 0.5, 1.7, 10.0, 1e3]),
    )
    def check(picks, factor) -> None:
        data = {"m": copy.deepcopy(machine_data), "t": copy.deepcopy(task_data)}
        for which, path in picks:
            node = data[which]
            for key in path[:-1]:
                node = node[key]
            node[path[-1]] = _scaled(node[path[-1]], factor)
        try:
            machine = build_machine(config.machine_from_dict(data["m"], "m.yaml"), "m.yaml")
            task = config.task_from_dict(data["t"], "t.yaml")
            case = pipeline.prepare(machine, task, "t.yaml")
            run = pipeline.evaluate(case, task.timing.total_durations()[0])
        except InputError:
            return
        assert isinstance(run.verdict.feasible, bool)
        run.verdict.to_dict()

    check()
