"""The closed-form IK (motion/ik_closed.py) against the numerical search it stands in for.

Where the closed form answers, the solution must be the search's (1e-9 in every joint), the
note the same word for word, and an error the same message; where the structure is not a
slewing crane with a planar boom and jib, it must not be recognised at all.
"""

from __future__ import annotations

import copy
import dataclasses
import math
from dataclasses import dataclass
from functools import cache
from pathlib import Path

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from hydrotraj.case import Case
from hydrotraj.files import build, examples
from hydrotraj.files.build import build_plant
from hydrotraj.files.reading import parse_yaml
from hydrotraj.files.schema import machine_from_dict
from hydrotraj.motion import ik
from hydrotraj.motion.ik_closed import crane_of
from hydrotraj.motion.task import Target
from hydrotraj.plant.chain import LoadedModel
from hydrotraj.plant.plant import Plant

DATA = Path(__file__).parents[1] / "data"
MACHINES = DATA / "machines"
TASK = Path(examples.__file__).parents[1] / "examples" / "loader_crane" / "task.yaml"
JOINTS = 1e-9
"""Closed form and search agree to this (rad or m) in every joint, or by the search's own
error (its residual is below 1e-9 m, not its joints: see :func:`assert_same_as_search`)."""


@dataclass(frozen=True)
class Machine:
    """A machine with its task's load and branch, and the form the closed form should see."""

    name: str
    plant: Plant
    loaded: LoadedModel
    branch: np.ndarray
    task: Case


def _case(name: str) -> Case:
    if name == "example":
        return build.load_case(None, None)
    if name == "urdf":
        return build.load_case(DATA / "loader_crane_urdf.yaml", TASK)
    if name == "fourbar":
        return build.load_case(DATA / "fourbar" / "machine.yaml", DATA / "fourbar" / "task.yaml")
    if name in ("extension_crane", "forestry_crane"):
        folder = Path(examples.__file__).parents[1] / "examples" / name
        return build.load_case(folder / "machine.yaml", folder / "task.yaml")
    return build.load_case(MACHINES / f"{name}.yaml", MACHINES / f"{name}_task.yaml")


@cache
def machine(name: str) -> Machine:
    case = _case(name)
    plant = case.plant
    loaded = plant.loaded_model(case.params.load)
    return Machine(name, plant, loaded, ik.branch_signs(plant, case.task.branch), case)


@cache
def jib_free() -> Machine:
    """The example crane with the jib allowed to bend both ways (±165 deg): two solutions a
    point, one knuckle up and one down, so the choice and its note are exercised."""
    data = copy.deepcopy(parse_yaml(examples.example_text("machine.yaml"), "m.yaml"))
    data["dh"]["joints"][2]["limits"] = ["-165 deg", "165 deg"]
    plant = build_plant(machine_from_dict(data, "m.yaml"), "m.yaml")
    case = machine("example").task
    loaded = plant.loaded_model(case.params.load)
    return Machine("jib free", plant, loaded, np.zeros(4), case)


def _outcome(m: Machine, target: Target, previous: np.ndarray | None, quick: bool = False):
    """The solution and note of one point, or the error's type and message."""
    try:
        solution = ik.solve_point_with_note(
            m.plant, m.loaded, 0, target, m.branch, previous, quick=quick
        )
    except ik.PathPointError as err:
        return type(err).__name__, str(err)
    return solution.q_ind, solution.note


def _search_solutions(
    m: Machine, target: Target, previous: np.ndarray | None, reference: np.ndarray
) -> list[np.ndarray]:
    """The search's first round (what it chooses from where it finds any), as in _solve_in."""
    space = ik._Space.of(m.plant)
    problem = ik._Problem(space, m.loaded, target, ik._components(target))
    search = ik._Search(space, problem, m.branch, reference)
    seeds = ik._seeds(space.limits, m.branch, ik.SEEDS)
    search.run(seeds if previous is None else np.vstack([previous, seeds]), ik.ITERATIONS, ik.CRAWL)
    return search.solutions


def _kept_by_search(m: Machine, target: Target, q: np.ndarray) -> bool:
    """Whether the search, started at ``q``, keeps it as a solution (its own acceptance)."""
    space = ik._Space.of(m.plant)
    problem = ik._Problem(space, m.loaded, target, ik._components(target))
    search = ik._Search(space, problem, m.branch, q)
    search.run(q[None, :], ik.ITERATIONS, ik.CRAWL)
    return any(np.max(np.abs(s - q)) < 1e-6 for s in search.solutions)


def _assert_same_joints(m: Machine, target: Target, exact: np.ndarray, searched: np.ndarray):
    """Joints to 1e-9, or one Newton step from the search's answer lands on the closed
    form's to 1e-12: the search stops at a residual below 1e-9 m, which leaves its joints off
    by more where the arm is nearly stretched; the difference is the search's own error."""
    if np.max(np.abs(exact - searched)) < JOINTS:
        return
    space = ik._Space.of(m.plant)
    problem = ik._Problem(space, m.loaded, target, ik._components(target))
    residual, jacobian = problem.residual_and_jacobian(searched)
    assert np.max(np.abs(residual)) < ik.TOLERANCE
    newton = searched - np.linalg.lstsq(jacobian, residual, rcond=None)[0]
    assert np.max(np.abs(newton - exact)) < 1e-12, (exact, searched)


MISSED: list[str] = []
"""Points where the search missed a solution the closed form has (reported, not failed)."""


def assert_same_as_search(
    m: Machine, target: Target, previous: np.ndarray | None = None, quick: bool = False
) -> None:
    """The closed form's answer is the search's: the same error, or the same solutions, the
    same choice and note. Where the search's 24 seeds missed a solution, each of the search's
    is one of the closed form's, each one it missed is kept by the search when started
    there, and the closed form chooses among them all by the same rule."""
    closed = _outcome(m, target, previous, quick)
    with ik.numerical_only():
        searched = _outcome(m, target, previous, quick)
    if isinstance(closed[0], str) or isinstance(searched[0], str):
        assert closed == searched
        return
    found = ik.closed_solutions(ik._Space.of(m.plant), m.loaded, target, m.branch, previous)
    if found is None:  # the search answered both times
        assert closed[1] == searched[1]
        assert np.array_equal(closed[0], searched[0])
        return
    solutions, reference = found
    seen = _search_solutions(m, target, previous, reference)
    assert len(seen) <= len(solutions)
    for q in seen:
        assert any(np.max(np.abs(q - s)) < 1e-6 for s in solutions)
    if len(seen) == len(solutions):
        assert closed[1] == searched[1]
        _assert_same_joints(m, target, closed[0], searched[0])
        return
    missed = [s for s in solutions if all(np.max(np.abs(q - s)) >= 1e-6 for q in seen)]
    assert all(_kept_by_search(m, target, s) for s in missed)
    nearest = min(solutions, key=lambda s: float(np.linalg.norm(s - reference)))
    assert np.array_equal(closed[0], nearest)
    MISSED.append(f"{m.name} {target.position} {target.yaw} {target.pitch}: {len(missed)}")


@pytest.mark.parametrize(
    ("name", "form"),
    [("example", "yaw"), ("urdf", "yaw"), ("crane_3dof", "position"), ("tilt_4dof", "pitch")],
)
def test_cranes_of_that_structure_are_recognised(name: str, form: str) -> None:
    m = machine(name)
    crane = crane_of(m.plant, m.loaded)
    assert crane is not None
    assert crane.form == form


@pytest.mark.parametrize(
    "name",
    [
        "arm_1dof",  # no slew
        "crane_5dof",  # a tilt and a rotator: five joints
        "crane_6dof",  # a telescopic mast between slew and boom
        "mast_2dof",
        "fourbar",  # bracket linkages
        "extension_crane",  # a telescopic extension: redundant
        "forestry_crane",
    ],
)
def test_other_machines_are_not_recognised(name: str) -> None:
    m = machine(name)
    assert crane_of(m.plant, m.loaded) is None


def _tilted_boom() -> Machine:
    """The example with the boom's axis tilted 10 deg out of the horizontal."""
    data = copy.deepcopy(parse_yaml(examples.example_text("machine.yaml"), "m.yaml"))
    data["dh"]["joints"][1]["alpha"] = "80 deg"
    plant = build_plant(machine_from_dict(data, "m.yaml"), "m.yaml")
    case = machine("example").task
    loaded = plant.loaded_model(case.params.load)
    return Machine("tilted", plant, loaded, ik.branch_signs(plant, case.task.branch), case)


def test_a_boom_axis_off_the_horizontal_is_not_recognised_and_the_search_answers() -> None:
    m = _tilted_boom()
    assert crane_of(m.plant, m.loaded) is None
    target = Target("S", (5.0, -1.0, 1.0), 0.0, None)
    assert_same_as_search(m, target)


def test_an_off_centre_load_under_the_rotator_is_not_recognised() -> None:
    """A load whose centre is off the rotator's axis moves with the rotator: not this form."""
    m = machine("example")
    off = m.plant.loaded_model(dataclasses.replace(m.task.params.load, com_m=(0.2, 0.0, 0.9)))
    assert crane_of(m.plant, off) is None


@pytest.mark.parametrize("name", ["example", "urdf", "crane_3dof", "tilt_4dof"])
def test_the_tasks_path_points_are_the_searchs(name: str) -> None:
    m = machine(name)
    task = m.task.task
    held = ik.held_columns(m.plant, task.redundancy)
    closed = ik.solve_path_with_notes(m.plant, m.loaded, task.targets, m.branch, held)
    with ik.numerical_only():
        searched = ik.solve_path_with_notes(m.plant, m.loaded, task.targets, m.branch, held)
    assert np.max(np.abs(closed[0] - searched[0])) < JOINTS
    assert closed[1] == searched[1]


def _target_at(m: Machine, q_ind: np.ndarray) -> Target:
    """The point of the closed form's form at joints ``q_ind`` (by forward kinematics)."""
    crane = crane_of(m.plant, m.loaded)
    assert crane is not None
    position, angles = ik.load_poses(m.loaded, m.plant.coupling.full(q_ind))
    yaw = float(angles[0, 0]) if crane.form == "yaw" else None
    pitch = float(angles[0, 1]) if crane.form == "pitch" else None
    return Target("X", tuple(float(c) for c in position[0]), yaw, pitch)


def _inside(m: Machine, unit: np.ndarray) -> np.ndarray:
    """(n,) joints inside the limits from (n,) numbers in [0, 1] (a turn where unlimited)."""
    limits = m.plant.independent_limits
    lo = np.where(np.isfinite(limits[:, 0]), limits[:, 0], -math.pi)
    hi = np.where(np.isfinite(limits[:, 1]), limits[:, 1], math.pi)
    return lo + (hi - lo) * unit[: len(lo)]


RECOGNISED = ["example", "jib free", "urdf", "crane_3dof", "tilt_4dof"]


def _machine(name: str) -> Machine:
    return jib_free() if name == "jib free" else machine(name)


# Off the limits' ends: a joint at a limit (or within 1e-8 of one) is the search's to answer.
unit = st.floats(0.01, 0.99)


@settings(max_examples=60, deadline=None)
@given(
    name=st.sampled_from(RECOGNISED),
    at=st.tuples(unit, unit, unit, unit),
    before=st.none() | st.tuples(unit, unit, unit, unit),
)
@example(name="jib free", at=(0.5, 0.5, 0.5, 0.5), before=None)
@example(name="jib free", at=(0.9, 0.2, 0.3, 0.1), before=(0.1, 0.8, 0.9, 0.6))
@example(name="tilt_4dof", at=(0.3, 0.9, 0.2, 0.7), before=None)
def test_random_reachable_points_are_the_searchs(
    name: str, at: tuple[float, ...], before: tuple[float, ...] | None
) -> None:
    """A point where the machine can be (forward kinematics of joints inside the limits),
    from no previous point or a random one: the closed form's choice is the search's."""
    m = _machine(name)
    target = _target_at(m, _inside(m, np.array(at)))
    previous = None if before is None else _inside(m, np.array(before))
    assert_same_as_search(m, target, previous)


@settings(max_examples=12, deadline=None)
@given(
    name=st.sampled_from(RECOGNISED),
    position=st.tuples(st.floats(-9.0, 9.0), st.floats(-9.0, 9.0), st.floats(-4.0, 9.0)),
    angle=st.floats(-math.pi, math.pi),
)
@example(name="example", position=(12.0, 0.0, 2.0), angle=0.0)  # beyond the reach
@example(name="crane_3dof", position=(0.5, 0.0, -3.0), angle=0.0)  # below the boom limit
def test_random_points_anywhere_are_the_searchs_or_its_errors(
    name: str, position: tuple[float, float, float], angle: float
) -> None:
    """Any position (mostly out of reach, or reachable only outside the limits or on the
    other branch): the same solution, or the same error message."""
    m = _machine(name)
    crane = crane_of(m.plant, m.loaded)
    assert crane is not None
    yaw = angle if crane.form == "yaw" else None
    pitch = angle / 2.0 if crane.form == "pitch" else None
    assert_same_as_search(m, Target("X", position, yaw, pitch))


def _at_joints(m: Machine, degrees: tuple[float, ...]) -> Target:
    return _target_at(m, np.radians(degrees))


@pytest.mark.parametrize(
    ("name", "position", "yaw", "pitch"),
    [
        ("jib free", (0.48440380943541017, -0.20391173719847389, 1.2320265870259295),
         -2.109030661207523, None),
        ("tilt_4dof", (-3.438884017898608, 1.5656851775963172, 5.098395375663523),
         None, 1.420851274076353),
    ],
)  # fmt: skip
def test_solutions_the_search_misses_are_found_and_chosen_among(
    name: str, position: tuple[float, float, float], yaw: float | None, pitch: float | None
) -> None:
    """Points (found by the random tests) where the search's seeds miss a solution: the
    closed form has it, the search keeps it when started there, the choice is among all."""
    m = _machine(name)
    before = len(MISSED)
    assert_same_as_search(m, Target("X", position, yaw, pitch))
    assert len(MISSED) == before + 1


@pytest.mark.parametrize("name", ["example", "urdf", "crane_3dof", "tilt_4dof"])
def test_the_closed_form_answers_the_tasks_points(name: str) -> None:
    m = machine(name)
    previous = None
    for target in m.task.task.targets:
        if target.position is None:
            continue
        found = ik.closed_solutions(ik._Space.of(m.plant), m.loaded, target, m.branch, previous)
        assert found is not None, target.name
        previous = ik.solve_point(m.plant, m.loaded, 0, target, m.branch, previous)


@pytest.mark.parametrize(
    ("name", "point", "says"),
    [
        # Inside every limit with the knuckle up (jib +30 deg); knuckle down needs the boom
        # at 107.6 deg > 85 deg: refused for the branch.
        ("jib free, jib negative", (0.0, 80.0, 30.0, 0.0), "'jib' positive"),
        ("example", (20.0, 0.0, 2.0), "beyond the machine's reach"),
        # boom -40 deg, jib -5 deg: every solution below the boom's -10 deg limit.
        ("example", (0.0, -40.0, -5.0, 0.0), "held back by 'boom' at its lower limit"),
        ("crane_3dof", (1.0, 0.0, 9.0), "out of reach"),
        ("tilt_4dof", (0.0, -40.0, -5.0, 0.0), "held back by 'boom' at its lower limit"),
    ],
)
def test_points_out_of_reach_or_range_have_the_searchs_messages(
    name: str, point: tuple[float, ...], says: str
) -> None:
    """Each kind of refusal (the branch, beyond the reach, a joint's limit): the search's
    message, word for word (``point``: a position, or joint values in deg to take it at)."""
    if name.startswith("jib free"):
        m = dataclasses.replace(jib_free(), branch=np.array([0.0, 0.0, -1.0, 0.0]))
    else:
        m = machine(name)
    target = _at_joints(m, point) if len(point) == 4 else Target("X", point, 0.0, None)
    if crane_of(m.plant, m.loaded).form != "yaw":
        target = dataclasses.replace(target, yaw=None)
    outcome = _outcome(m, target, None)
    assert outcome[0] == "UnreachableError", outcome
    assert says in outcome[1]
    assert_same_as_search(m, target)


def test_forms_it_does_not_solve_go_to_the_search() -> None:
    """The example given a pitch as well, a rotator given, or no yaw: the search's answer
    (here its errors and notes), whatever the closed form could have said."""
    m = machine("example")
    for target in (
        Target("P", (5.0, -1.0, 1.0), 0.0, 0.0),
        Target("J", (5.0, -1.0, 1.0), None, None, joints=(("rotator", 0.3),)),
        Target("N", (5.0, -1.0, 1.0), None, None),
    ):
        assert_same_as_search(m, target)


def test_quick_points_of_a_load_chart_are_the_searchs() -> None:
    m = machine("example")
    for position in ((5.0, 0.0, 1.0), (9.0, 0.0, 2.0), (2.0, 0.0, 6.0)):
        assert_same_as_search(m, Target("Q", position, 0.0, None), quick=True)


angle = st.floats(-20.0, 20.0)
bound = st.one_of(st.just(math.inf), st.floats(-7.0, 7.0))


@settings(max_examples=200, deadline=None)
@given(
    x=st.lists(angle, min_size=3, max_size=3),
    reference=st.lists(angle, min_size=3, max_size=3),
    lows=st.lists(bound, min_size=3, max_size=3),
    widths=st.lists(st.floats(0.0, 14.0), min_size=3, max_size=3),
)
@example(x=[math.pi, -math.pi, 3 * math.pi], reference=[0.0, 0.0, 0.0], lows=[-math.pi] * 3,
         widths=[2 * math.pi] * 3)  # fmt: skip
def test_whole_turns_of_many_rows_are_those_of_each_row(
    x: list[float], reference: list[float], lows: list[float], widths: list[float]
) -> None:
    """The closed form turns its solutions into the limits as the search turns its own."""
    lo = np.array([-math.inf if low == math.inf else low for low in lows])
    hi = np.where(np.isfinite(lo), lo + np.array(widths), math.inf)
    limits = np.column_stack([lo, hi])
    turnable = np.array([True, False, True])
    rows = np.array([x, [v / 3 for v in x]])
    ref = np.array(reference)
    expected = np.array([ik._into_limits(row, limits, turnable, ref) for row in rows])
    assert np.array_equal(ik._into_limits_rows(rows, limits, turnable, ref), expected)
