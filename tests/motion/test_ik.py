"""Load pose FK/IK of the example crane, checked against the closed-form planar solution."""

from __future__ import annotations

import copy
import math
import re

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hydrotraj.case import Case
from hydrotraj.errors import DomainError
from hydrotraj.files import examples
from hydrotraj.files.build import build_plant
from hydrotraj.files.reading import parse_yaml
from hydrotraj.files.schema import machine_from_dict
from hydrotraj.motion.ik import (
    TOLERANCE,
    PathPointError,
    UnreachableError,
    branch_signs,
    load_pose,
    solve_path,
    solve_point,
)
from hydrotraj.motion.task import Target
from hydrotraj.plant.chain import LoadedModel
from hydrotraj.plant.params import LoadParams
from hydrotraj.plant.plant import Plant

JIB_NEGATIVE = np.array([0.0, 0.0, -1.0, 0.0])  # independent joints: slew, boom, jib, rotator

# Example geometry (machine.yaml, task.yaml): column height 2.0 m, boom pivot 0.3 m out,
# boom 3.5 m, jib 3.0 m; the load com hangs 0.6 m (rotator d) + 0.9 m (load com) below the tip.
PIVOT_HEIGHT, PIVOT_OUT, BOOM, JIB, HANG = 2.0, 0.3, 3.5, 3.0, 0.6 + 0.9


def _wrap(angle: np.ndarray | float) -> np.ndarray:
    return (np.asarray(angle) + math.pi) % (2 * math.pi) - math.pi


def closed_form_ik(position: np.ndarray, yaw: float) -> np.ndarray:
    """Knuckle-down (jib <= 0) solution: (slew, boom, jib, rotator) in rad."""
    x, y, z = position
    slew = math.atan2(y, x)
    r = math.hypot(x, y) - PIVOT_OUT
    h = z - PIVOT_HEIGHT + HANG
    cos_jib = (r * r + h * h - BOOM**2 - JIB**2) / (2 * BOOM * JIB)
    jib = -math.acos(cos_jib)
    boom = math.atan2(h, r) - math.atan2(JIB * math.sin(jib), BOOM + JIB * math.cos(jib))
    # The rotator turns about the downward z axis, so yaw = slew - rotator.
    return np.array([slew, boom, jib, slew - yaw])


def _point(name: str, position: np.ndarray, yaw: float | None) -> Target:
    """A target at a computed position (Target holds a plain tuple)."""
    x, y, z = (float(c) for c in position)
    return Target(name, (x, y, z), yaw)


def _pose(plant: Plant, loaded: LoadedModel, q_ind: np.ndarray) -> tuple[np.ndarray, ...]:
    return load_pose(loaded, plant.coupling.full(np.atleast_2d(q_ind)))


def _assert_within_limits(plant: Plant, q_ind: np.ndarray) -> None:
    q = plant.coupling.full(np.atleast_2d(q_ind))[0]
    limits = plant.chain.limits
    assert np.all(q >= limits[:, 0] - 1e-12), q
    assert np.all(q <= limits[:, 1] + 1e-12), q


def test_branch_signs(example_plant: Plant) -> None:
    signs = branch_signs(example_plant, (("jib", "negative"), ("boom", "positive")))
    assert signs == pytest.approx([0.0, 1.0, -1.0, 0.0])
    for joint in ("level", "knuckle"):  # coupled, unknown
        with pytest.raises(DomainError) as caught:
            branch_signs(example_plant, ((joint, "negative"),))
        assert caught.value.field == f"ik.branch.{joint}"


def test_load_pose_at_zero(example_plant: Plant, example_loaded: LoadedModel) -> None:
    position, yaw = _pose(example_plant, example_loaded, np.zeros(4))
    assert position.shape == (1, 3)
    assert yaw.shape == (1,)
    assert position[0] == pytest.approx([PIVOT_OUT + BOOM + JIB, 0.0, PIVOT_HEIGHT - HANG])
    assert yaw[0] == pytest.approx(0.0, abs=1e-15)


def test_fk_of_ik_reproduces_every_example_path_point(
    example_case: Case, example_loaded: LoadedModel
) -> None:
    plant, task = example_case.plant, example_case.task
    targets = task.targets
    signs = branch_signs(plant, task.branch)
    waypoints = solve_path(plant, example_loaded, targets, signs)
    assert waypoints.shape == (3, 4)
    position, yaw = _pose(plant, example_loaded, waypoints)
    for i, target in enumerate(targets):
        assert target.yaw is not None
        assert np.max(np.abs(position[i] - np.asarray(target.position))) <= 1e-9
        assert abs(_wrap(yaw[i] - target.yaw)) <= 1e-9
        _assert_within_limits(plant, waypoints[i])
        assert waypoints[i, 2] <= 0.0
        # The only knuckle-down solution inside the limits is the closed form (mod 2π).
        expected = closed_form_ik(np.asarray(target.position), target.yaw)
        assert _wrap(waypoints[i] - expected) == pytest.approx(np.zeros(4), abs=1e-8)


def test_start_point_by_hand(example_case: Case, example_loaded: LoadedModel) -> None:
    x, y, z = 5.5, -2.0, -0.8
    slew = math.atan2(-2.0, 5.5)
    r = math.hypot(x, y) - 0.3
    h = z - 2.0 + 1.5
    jib = -math.acos((r * r + h * h - 3.5**2 - 3.0**2) / (2 * 3.5 * 3.0))
    boom = math.atan2(h, r) - math.atan2(3.0 * math.sin(jib), 3.5 + 3.0 * math.cos(jib))
    assert math.degrees(boom) == pytest.approx(13.18, abs=0.005)
    assert math.degrees(jib) == pytest.approx(-57.55, abs=0.005)
    start = example_case.task.targets[0]
    assert start.position == (x, y, z)
    q = solve_point(example_case.plant, example_loaded, 0, start, JIB_NEGATIVE)
    assert q == pytest.approx([slew, boom, jib, slew - 0.0], abs=1e-9)


def _jib_free_plant() -> Plant:
    """The example crane with the jib allowed to bend both ways (±165 deg)."""
    text = examples.example_text("machine.yaml")
    data = copy.deepcopy(parse_yaml(text, "m.yaml"))
    data["dh"]["joints"][2]["limits"] = ["-165 deg", "165 deg"]
    return build_plant(machine_from_dict(data, "m.yaml"), "m.yaml")


@settings(max_examples=150, deadline=None)
@given(
    slew=st.floats(-math.pi, math.pi),
    boom=st.floats(math.radians(-10), math.radians(85)),
    jib=st.floats(math.radians(-165), math.radians(-0.5)),
    rotator=st.floats(-math.pi, math.pi),
)
def test_ik_of_fk_round_trip(
    example_plant: Plant,
    example_loaded: LoadedModel,
    slew: float,
    boom: float,
    jib: float,
    rotator: float,
) -> None:
    position, yaw = _pose(example_plant, example_loaded, np.array([slew, boom, jib, rotator]))
    target = _point("X", position[0], float(yaw[0]))
    q = solve_point(example_plant, example_loaded, 0, target, JIB_NEGATIVE)
    got_position, got_yaw = _pose(example_plant, example_loaded, q)
    assert np.max(np.abs(got_position[0] - position[0])) <= TOLERANCE
    assert abs(_wrap(got_yaw[0] - yaw[0])) <= TOLERANCE
    _assert_within_limits(example_plant, q)
    assert q[2] <= 0.0


def test_a_position_alone_leaves_the_rotator_free_and_is_refused(
    example_plant: Plant, example_loaded: LoadedModel
) -> None:
    target = Target("X", (5.5, -2.0, -0.8), None)
    with pytest.raises(PathPointError) as caught:
        solve_point(example_plant, example_loaded, 2, target, JIB_NEGATIVE)
    assert not isinstance(caught.value, UnreachableError)
    assert caught.value.field == "path[2]"
    assert "fixes 3 of the 4 independent joints" in caught.value.problem
    # The rotator sets the yaw; no joint sets the pitch (the level coupling keeps it flat).
    assert "also give its yaw, or the joint angles" in caught.value.problem


def _distance_in(message: str) -> float:
    match = re.search(r"no closer than ([0-9.]+) m", message)
    assert match, message
    return float(match.group(1))


def test_far_point_is_out_of_reach_by_its_distance(
    example_plant: Plant, example_loaded: LoadedModel
) -> None:
    target = Target("far", (20.0, 0.0, 2.0), 0.0)
    with pytest.raises(UnreachableError) as caught:
        solve_point(example_plant, example_loaded, 3, target, JIB_NEGATIVE)
    assert caught.value.point == "far"
    assert caught.value.index == 3
    assert caught.value.field == "path[3]"
    assert "out of reach" in caught.value.problem
    assert "far" in str(caught.value)
    # Stretched out (jib = 0) the load centre reaches BOOM + JIB from the boom pivot lowered by
    # the hang, and the boom can point at the target (4.4 deg, inside its limits).
    centre = np.array([PIVOT_OUT, 0.0, PIVOT_HEIGHT - HANG])
    expected = np.linalg.norm(np.array([20.0, 0.0, 2.0]) - centre) - (BOOM + JIB)
    assert _distance_in(caught.value.problem) == pytest.approx(expected, abs=1e-3)
    assert "beyond the machine's reach" in caught.value.problem


def test_point_below_the_boom_limit_gives_the_gap_and_the_joint(
    example_plant: Plant, example_loaded: LoadedModel
) -> None:
    # boom = -40 deg, jib = -5 deg: both elbow solutions need the boom far below its -10 deg
    # limit, and turning the slew round puts the point beyond the 6.5 m reach.
    boom, jib = math.radians(-40), math.radians(-5)
    q = np.array([0.0, boom, jib, 0.0])
    position, yaw = _pose(example_plant, example_loaded, q)
    target = _point("low", position[0], float(yaw[0]))
    # With the boom held at -10 deg, the jib sweeps a 3 m circle about the boom tip: the
    # closest approach is | |target - tip| - JIB |.
    wanted = np.array([BOOM * math.cos(boom) + JIB * math.cos(boom + jib),
                       BOOM * math.sin(boom) + JIB * math.sin(boom + jib)])  # fmt: skip
    lowest = math.radians(-10)
    tip = BOOM * np.array([math.cos(lowest), math.sin(lowest)])
    expected = abs(np.linalg.norm(wanted - tip) - JIB)
    for signs in (JIB_NEGATIVE, np.zeros(4)):
        with pytest.raises(UnreachableError) as caught:
            solve_point(example_plant, example_loaded, 0, target, signs)
        message = str(caught.value)
        assert "held back by 'boom' at its lower limit -10.00 deg" in message
        assert _distance_in(message) == pytest.approx(expected, abs=1e-3)


def test_point_only_reachable_on_the_other_branch_names_the_branch(example_case: Case) -> None:
    plant = _jib_free_plant()
    loaded = plant.loaded_model(example_case.params.load)
    # boom = 80 deg, jib = +30 deg is inside every limit; the knuckle-down solution for the
    # same point needs boom = 80 + 2·atan2(3 sin 30°, 3.5 + 3 cos 30°) ≈ 107.6 deg > 85 deg.
    q = np.array([0.0, math.radians(80), math.radians(30), 0.0])
    position, yaw = _pose(plant, loaded, q)
    target = _point("P", position[0], float(yaw[0]))
    solved = solve_point(plant, loaded, 0, target, np.zeros(4))
    assert solved == pytest.approx(q, abs=1e-8)
    with pytest.raises(UnreachableError) as caught:
        solve_point(plant, loaded, 0, target, JIB_NEGATIVE)
    message = str(caught.value)
    assert "'jib'" in message
    assert "branch" in message


def test_whole_turns_are_not_taken_where_a_coupling_factor_is_fractional() -> None:
    """j2 = 0.5 j1: turning j1 by 2π turns j2 by π, so j1 = 3.5 rad must stay 3.5 rad."""
    body = {"mass": "10 kg", "box": ["0.1 m", "0.1 m", "0.1 m"]}
    spec = machine_from_dict(
        {
            "dh": {
                "convention": "modified",
                "joints": [
                    {"name": "j1", "body": {"name": "b1", **body}},
                    {"name": "j2", "a": "1 m", "body": {"name": "b2", **body}},
                ],
            },
            "couplings": [{"joint": "j2", "masters": {"j1": 0.5}}],
        },
        "frac.yaml",
    )
    plant = build_plant(spec, "frac.yaml")
    load = LoadParams(mass_kg=1.0, com_m=(0.8, 0.0, 0.0), box_m=(0.1, 0.1, 0.1))
    loaded = plant.loaded_model(load)
    q = plant.coupling.full(np.array([[3.5]]))
    position, _ = load_pose(loaded, q)
    target = _point("P", position[0], None)
    solution = solve_point(plant, loaded, 0, target, np.zeros(1))
    reached, _ = load_pose(loaded, plant.coupling.full(solution[None, :]))
    assert np.max(np.abs(reached[0] - position[0])) < 1e-9
