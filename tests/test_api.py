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
        assert [(m.limit, m.component) for m in a.verdict.limits] == [
            (m.limit, m.component) for m in b.verdict.limits
        ]
        np.testing.assert_allclose(
            [m.worst_ratio for m in a.verdict.limits],
            [m.worst_ratio for m in b.verdict.limits],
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


# --- hydrotraj in a notebook: cases from dicts and from the core's objects, _repr_html_ -----


def _example_dicts() -> tuple[dict[str, Any], dict[str, Any]]:
    """The built-in example's machine and task files as the dicts ``yaml.safe_load`` gives."""
    machine = parse_yaml(examples.example_text("machine.yaml"), "machine")
    task = parse_yaml(examples.example_text("task.yaml"), "task")
    return machine, task


def test_a_case_from_dicts_checks_exactly_as_the_files(dh_case: Case) -> None:
    machine, task = _example_dicts()
    case = hydrotraj.case_from_dicts(machine, task)
    assert (case.machine_source, case.task_source) == ("<machine dict>", "<task dict>")
    assert case.params == dh_case.params and case.task == dh_case.task
    for duration in (6.0, 10.0):
        ours, theirs = api.check(case, duration), api.check(dh_case, duration)
        assert ours.verdict.feasible == theirs.verdict.feasible
        assert [(m.limit, m.component, m.worst_ratio) for m in ours.verdict.limits] == [
            (m.limit, m.component, m.worst_ratio) for m in theirs.verdict.limits
        ]
        assert ours.verdict.shortest_duration_s == theirs.verdict.shortest_duration_s
    assert not api.check(case, 6.0).verdict.feasible
    # Only read: changing the dicts afterwards changes nothing.
    task["load"]["mass"] = "2000 kg"
    assert case.params.load.mass_kg == 800.0


@pytest.mark.parametrize(
    ("which", "edit", "field", "problem"),
    [
        ("machine", lambda m, t: m["actuators"][0].update(etam=m["actuators"][0].pop("eta_m")),
         "actuators[0].etam", "unknown field 'etam'; did you mean 'eta_m'?"),
        # A required field misspelt: missing, and the misspelling named beside it.
        ("machine", lambda m, t: m["actuators"][0].update(boer=m["actuators"][0].pop("bore")),
         "actuators[0].bore", "Also: actuators[0].boer: unknown field 'boer'; did you mean"),
        ("task", lambda m, t: t["load"].update(mass="-800 kg"), "load.mass", "-800 kg"),
        ("task", lambda m, t: t["load"].update(mass=800), "load.mass", "has no unit"),
        ("machine", lambda m, t: m["pumps"][0].update(feeds=["lift_cylinder", "nobody"]),
         "pumps[0].feeds[1]", "nobody"),
        ("task", lambda m, t: t["path"][1].update(name="S"), "path[1].name", "used twice"),
    ],
)  # fmt: skip
def test_a_dict_is_refused_as_its_file_would_be(
    which: str, edit: Any, field: str, problem: str
) -> None:
    machine, task = _example_dicts()
    edit(machine, task)
    with pytest.raises(InputError) as caught:
        hydrotraj.case_from_dicts(machine, task)
    assert caught.value.source == f"<{which} dict>"
    assert caught.value.field == field
    assert problem in caught.value.problem
    # The same edit in a file is refused with the same field and problem.
    with pytest.raises(InputError) as from_file:
        spec = machine_from_dict(machine, "machine.yaml")
        build.case_from_specs(spec, task_from_dict(task, "task.yaml"), "machine.yaml", "task.yaml")
    assert (from_file.value.field, from_file.value.problem) == (field, caught.value.problem)


def test_a_urdf_named_in_a_dict_is_read_from_base_dir(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    machine = parse_yaml((DATA / "loader_crane_urdf.yaml").read_text("utf-8"), "machine")
    _, task = _example_dicts()
    from_file = api.load_case(DATA / "loader_crane_urdf.yaml", EXAMPLE / "task.yaml")
    case = hydrotraj.case_from_dicts(machine, task, base_dir=DATA)
    assert case.plant.layout.joint_names == from_file.plant.layout.joint_names
    np.testing.assert_array_equal(case.path().waypoints, from_file.path().waypoints)
    monkeypatch.chdir(tmp_path)  # default: the working directory, where there is no URDF
    with pytest.raises(InputError) as caught:
        hydrotraj.case_from_dicts(machine, task)
    assert caught.value.source == "<machine dict>" and "loader_crane.urdf" in str(caught.value)


def test_a_dict_that_is_not_a_mapping_or_contains_itself_is_refused() -> None:
    machine, task = _example_dicts()
    with pytest.raises(InputError, match="expected a mapping"):
        hydrotraj.case_from_dicts([machine], task)  # type: ignore[arg-type]
    task["load"]["box"] = task["load"]
    with pytest.raises(InputError) as caught:
        hydrotraj.case_from_dicts(machine, task)
    assert caught.value.source == "<task dict>"


def test_a_case_from_the_core_objects_is_checked_when_made(dh_case: Case) -> None:
    import dataclasses

    from hydrotraj.plant.params import ParameterError

    case = hydrotraj.Case(dh_case.plant, dh_case.params, dh_case.task)
    run, expected = api.check(case, 6.0), api.check(dh_case, 6.0)
    assert [m.worst_ratio for m in run.verdict.limits] == [
        m.worst_ratio for m in expected.verdict.limits
    ]
    # Another task for the same machine, as plain values (m, rad).
    points = (
        hydrotraj.Target("S", (5.5, -2.0, -0.8), yaw=0.0),
        hydrotraj.Target("E", (2.0, 3.2, 1.0), yaw=np.pi / 2),
    )
    task = hydrotraj.Task("S-E", points, (0.0, 1.0), (8.0,), branch=(("jib", "negative"),))
    direct = hydrotraj.Case(dh_case.plant, dh_case.params, task)
    assert api.check(direct, 8.0).verdict.duration_s == 8.0
    # Parameters that do not fit the plant are refused at once, naming the field.
    params = dh_case.params
    fewer = dataclasses.replace(params, actuators=params.actuators[:-1])
    with pytest.raises(ParameterError, match="actuator"):
        hydrotraj.Case(dh_case.plant, fewer, task)
    lift = dataclasses.replace(params.actuator("lift_cylinder"), rod_m=0.2)
    wide_rod = dataclasses.replace(params, actuators=(lift, *params.actuators[1:]))
    with pytest.raises(ParameterError) as caught:
        hydrotraj.Case(dh_case.plant, wide_rod, task)
    assert caught.value.field == "actuators.lift_cylinder.rod"
    with pytest.raises(TypeError, match="Case params: expected a Params, found dict"):
        hydrotraj.Case(dh_case.plant, {}, task)  # type: ignore[arg-type]


def test_repr_html_shows_the_verdict_summary_escaped(dh_case: Case) -> None:
    import re

    from hydrotraj.report.common import shortest_display

    machine, task = _example_dicts()
    machine["name"] = "<b>x</b> & 'y'"
    case = hydrotraj.case_from_dicts(machine, task)
    slow, fast = api.check(case, 10.0), api.check(case, 6.0)
    html = fast._repr_html_()
    assert "NOT FEASIBLE" in html and "&lt;b&gt;x&lt;/b&gt; &amp; &#x27;y&#x27;" in html
    assert "<b>" not in html and "<script" not in html and "<style" not in html
    # One row per violation, worst first, with its spans and worst ratio.
    rows = re.findall(r"<tr>(.*?)</tr>", html.split("<tbody>")[1])
    assert len(rows) == len(fast.verdict.violations) > 0
    for row, v in zip(rows, fast.verdict.violations, strict=True):
        assert f"<td>{v.component}</td>" in row
        assert f"{v.spans[0][0]:.2f}–{v.spans[0][1]:.2f}" in row
        assert f"{v.worst_ratio * 100:.1f}\u00a0%" in row
    assert f"{shortest_display(fast.verdict.shortest_duration_s)}, set by" in html
    html = slow._repr_html_()
    assert "FEASIBLE" in html and "NOT FEASIBLE" not in html and "<table" not in html
    # Not computed: evaluate judges one trajectory.
    core = api.evaluate(case.plant, case.params, case.trajectory(10.0))
    assert "not computed" in core._repr_html_()


def test_result_docstring_lists_only_attributes_that_exist(dh_case: Case) -> None:
    from hydrotraj.result import Result

    run = api.check(dh_case, 6.0)
    names = _documented_attributes(Result.__doc__ or "")
    assert {"verdict", "t", "duration_s", "load_position", "load_speed"} <= names
    assert [n for n in sorted(names) if not hasattr(run, n)] == []
    assert run.load_position.shape == (len(run.t), 3)
    assert run.load_speed.shape == (len(run.t),)


def _documented_attributes(doc: str) -> set[str]:
    """Names in a Google-style "Attributes:" section (``a, b: text`` entries)."""
    lines = doc.expandtabs().splitlines()
    start = next(i for i, line in enumerate(lines) if line.strip() == "Attributes:")
    indent = len(lines[start]) - len(lines[start].lstrip()) + 4
    names: set[str] = set()
    for line in lines[start + 1 :]:
        if line.strip() and len(line) - len(line.lstrip()) < indent:
            break  # the next section
        if line.strip() and len(line) - len(line.lstrip()) == indent:
            names.update(n.strip() for n in line.split(":", 1)[0].split(","))
    return names


def test_repr_html_says_why_there_is_no_shortest_duration(dh_case: Case) -> None:
    short = dh_case.replace("actuators.lift_cylinder.stroke", "0.3 m")
    run = api.check(short, 10.0)
    assert run.verdict.shortest_duration_s is None
    reason = run.verdict.shortest_reason
    assert reason == "the path leaves the stroke of lift_cylinder at any speed"
    html = run._repr_html_()
    assert "NOT FEASIBLE" in html and f"none: {reason}" in html
    optimal = api.optimize(short, 10.0)
    assert not optimal.feasible
    assert f"no time-optimal motion: infeasible at any speed: {reason}" in optimal._repr_html_()


def test_an_optimal_run_shows_its_duration_and_what_sets_the_pace(dh_case: Case) -> None:
    import re

    from hydrotraj.report.common import shortest_display

    run = api.optimize(dh_case)
    html = run._repr_html_()
    assert f"FEASIBLE</span> <strong>{dh_case.plant.name}</strong>, time-optimal in " in html
    assert f"time-optimal in {shortest_display(run.duration_s)}" in html
    uniform = shortest_display(run.uniform.verdict.shortest_duration_s)
    assert f"uniformly time-scaled: {uniform}, set by" in html
    pace = html.split("What sets the pace")[1].split("</table>")[0]
    rows = re.findall(r"<tr>(.*?)</tr>", pace.split("<tbody>")[1])
    assert len(rows) == len(run.active) > 0
    assert all(f"<td>{s.component}</td>" in row for s, row in zip(run.active, rows, strict=True))


def test_a_set_in_a_dict_is_refused_where_order_matters() -> None:
    """A Python set has no order: as a position it would give the hash's order."""
    import yaml

    from hydrotraj.files import examples

    machine = yaml.safe_load(examples.example_text("machine.yaml"))
    task = yaml.safe_load(examples.example_text("task.yaml"))
    task["path"][1]["position"] = {"3.8 m", "0.5 m", "2.4 m"}
    with pytest.raises(InputError, match="a set") as caught:
        api.case_from_dicts(machine, task)
    assert (caught.value.source, caught.value.field) == ("<task dict>", "path[1].position")
    from hydrotraj.plant.params import ParameterError

    with pytest.raises(ParameterError, match="found a set"):
        api.load_case(None, None).replace("load.com", {1.0, 2.0, 3.0})


def test_a_result_prints_in_one_line() -> None:
    """At a prompt a result is one line, not its arrays (~128 kB)."""
    run = api.check(api.load_case(None, None), 6.0)
    assert repr(run) == (
        "<Result 'Example 5-DOF truck loader crane', 6 s, 1201 samples: NOT FEASIBLE (4 exceeded)>"
    )
