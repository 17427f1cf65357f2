"""Load pose FK/IK of the example crane, checked against the closed-form planar solution."""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hydrotraj import config
from hydrotraj.config import TaskSpec
from hydrotraj.errors import InputError
from hydrotraj.kinematics import (
    TOLERANCE,
    Target,
    UnreachableError,
    branch_signs,
    load_pose,
    solve_path,
    solve_point,
)
from hydrotraj.machine import Machine, build_machine
from hydrotraj.model import LoadedModel, attach_load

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


def _targets(task: TaskSpec) -> list[Target]:
    return [Target(p.name, np.array(p.position), p.yaw) for p in task.path]


def _pose(machine: Machine, loaded: LoadedModel, q_ind: np.ndarray) -> tuple[np.ndarray, ...]:
    return load_pose(loaded, machine.coupling.full(np.atleast_2d(q_ind)))


def _assert_within_limits(machine: Machine, q_ind: np.ndarray) -> None:
    q = machine.coupling.full(np.atleast_2d(q_ind))[0]
    limits = machine.chain.limits
    assert np.all(q >= limits[:, 0] - 1e-12), q
    assert np.all(q <= limits[:, 1] + 1e-12), q


def test_branch_signs(example_machine: Machine) -> None:
    signs = branch_signs(example_machine, {"jib": "negative", "boom": "positive"}, "task.yaml")
    assert signs == pytest.approx([0.0, 1.0, -1.0, 0.0])
    for joint in ("level", "knuckle"):  # coupled, unknown
        with pytest.raises(InputError) as caught:
            branch_signs(example_machine, {joint: "negative"}, "task.yaml")
        assert caught.value.field == f"ik.branch.{joint}"


def test_load_pose_at_zero(example_machine: Machine, example_loaded: LoadedModel) -> None:
    position, yaw = _pose(example_machine, example_loaded, np.zeros(4))
    assert position.shape == (1, 3)
    assert yaw.shape == (1,)
    assert position[0] == pytest.approx([PIVOT_OUT + BOOM + JIB, 0.0, PIVOT_HEIGHT - HANG])
    assert yaw[0] == pytest.approx(0.0, abs=1e-15)


def test_fk_of_ik_reproduces_every_example_path_point(
    example_machine: Machine, example_loaded: LoadedModel, example_task: TaskSpec
) -> None:
    targets = _targets(example_task)
    signs = branch_signs(example_machine, example_task.ik.branch, "task.yaml")
    waypoints = solve_path(example_machine, example_loaded, targets, signs)
    assert waypoints.shape == (3, 4)
    position, yaw = _pose(example_machine, example_loaded, waypoints)
    for i, target in enumerate(targets):
        assert np.max(np.abs(position[i] - target.position)) <= 1e-9
        assert abs(_wrap(yaw[i] - target.yaw)) <= 1e-9
        _assert_within_limits(example_machine, waypoints[i])
        assert waypoints[i, 2] <= 0.0
        # The only knuckle-down solution inside the limits is the closed form (mod 2π).
        expected = closed_form_ik(target.position, target.yaw)
        assert _wrap(waypoints[i] - expected) == pytest.approx(np.zeros(4), abs=1e-8)


def test_start_point_by_hand(
    example_machine: Machine, example_loaded: LoadedModel, example_task: TaskSpec
) -> None:
    x, y, z = 5.5, -2.0, -0.8
    slew = math.atan2(-2.0, 5.5)
    r = math.hypot(x, y) - 0.3
    h = z - 2.0 + 1.5
    jib = -math.acos((r * r + h * h - 3.5**2 - 3.0**2) / (2 * 3.5 * 3.0))
    boom = math.atan2(h, r) - math.atan2(3.0 * math.sin(jib), 3.5 + 3.0 * math.cos(jib))
    assert math.degrees(boom) == pytest.approx(13.18, abs=0.005)
    assert math.degrees(jib) == pytest.approx(-57.55, abs=0.005)
    start = example_task.path[0]
    assert start.position == (x, y, z)
    q = solve_point(example_machine, example_loaded, _targets(example_task)[0], JIB_NEGATIVE)
    assert q == pytest.approx([slew, boom, jib, slew - 0.0], abs=1e-9)


def _jib_free_machine() -> Machine:
    """The example crane with the jib allowed to bend both ways (±165 deg)."""
    data = copy.deepcopy(config.parse_yaml(config.example_text("machine.yaml"), "m.yaml"))
    data["dh"]["joints"][2]["limits"] = ["-165 deg", "165 deg"]
    return build_machine(config.machine_from_dict(data, "m.yaml"), "m.yaml")


@settings(max_examples=150, deadline=None)
@given(
    slew=st.floats(-math.pi, math.pi),
    boom=st.floats(math.radians(-10), math.radians(85)),
    jib=st.floats(math.radians(-165), math.radians(-0.5)),
    rotator=st.floats(-math.pi, math.pi),
    with_yaw=st.booleans(),
)
def test_ik_of_fk_round_trip(
    example_machine: Machine,
    example_loaded: LoadedModel,
    slew: float,
    boom: float,
    jib: float,
    rotator: float,
    with_yaw: bool,
) -> None:
    position, yaw = _pose(example_machine, example_loaded, np.array([slew, boom, jib, rotator]))
    target = Target("X", position[0], float(yaw[0]) if with_yaw else None)
    q = solve_point(example_machine, example_loaded, target, JIB_NEGATIVE)
    got_position, got_yaw = _pose(example_machine, example_loaded, q)
    assert np.max(np.abs(got_position[0] - position[0])) <= TOLERANCE
    if with_yaw:
        assert abs(_wrap(got_yaw[0] - yaw[0])) <= TOLERANCE
    _assert_within_limits(example_machine, q)
    assert q[2] <= 0.0


def test_far_point_is_out_of_reach(example_machine: Machine, example_loaded: LoadedModel) -> None:
    target = Target("far", np.array([20.0, 0.0, 2.0]), None)
    with pytest.raises(UnreachableError) as caught:
        solve_point(example_machine, example_loaded, target, JIB_NEGATIVE)
    assert caught.value.point == "far"
    assert "out of reach" in str(caught.value)
    assert "far" in str(caught.value)


def test_point_beyond_a_joint_limit_names_the_joint(
    example_machine: Machine, example_loaded: LoadedModel
) -> None:
    # boom = -40 deg, jib = -5 deg: both elbow solutions need the boom far below its -10 deg
    # limit, and turning the slew round puts the point beyond the 6.5 m reach.
    q = np.array([0.0, math.radians(-40), math.radians(-5), 0.0])
    position, _ = _pose(example_machine, example_loaded, q)
    for signs in (JIB_NEGATIVE, np.zeros(4)):
        with pytest.raises(UnreachableError) as caught:
            solve_point(example_machine, example_loaded, Target("low", position[0], None), signs)
        message = str(caught.value)
        assert "'boom'" in message
        assert "limit" in message


def test_point_only_reachable_on_the_other_branch_names_the_branch(
    example_task: TaskSpec,
) -> None:
    machine = _jib_free_machine()
    loaded = attach_load(machine.chain, example_task.load, machine.load_link)
    # boom = 80 deg, jib = +30 deg is inside every limit; the knuckle-down solution for the
    # same point needs boom = 80 + 2·atan2(3 sin 30°, 3.5 + 3 cos 30°) ≈ 107.6 deg > 85 deg.
    q = np.array([0.0, math.radians(80), math.radians(30), 0.0])
    position, yaw = _pose(machine, loaded, q)
    target = Target("P", position[0], float(yaw[0]))
    solved = solve_point(machine, loaded, target, np.zeros(4))
    assert solved == pytest.approx(q, abs=1e-8)
    with pytest.raises(UnreachableError) as caught:
        solve_point(machine, loaded, target, JIB_NEGATIVE)
    message = str(caught.value)
    assert "'jib'" in message
    assert "branch" in message


def test_whole_turns_are_not_taken_where_a_coupling_factor_is_fractional() -> None:
    """j2 = 0.5 j1: turning j1 by 2π turns j2 by π, so j1 = 3.5 rad must stay 3.5 rad."""
    import numpy as np

    from hydrotraj import config
    from hydrotraj.kinematics import Target, load_pose, solve_point
    from hydrotraj.machine import build_machine
    from hydrotraj.model import attach_load

    body = {"mass": 10.0, "box": [0.1, 0.1, 0.1]}
    spec = config.machine_from_dict(
        {
            "dh": {
                "convention": "modified",
                "joints": [
                    {"name": "j1", "body": {"name": "b1", **body}},
                    {"name": "j2", "a": 1.0, "body": {"name": "b2", **body}},
                ],
            },
            "couplings": [{"joint": "j2", "masters": {"j1": 0.5}}],
        },
        "frac.yaml",
    )
    machine = build_machine(spec, "frac.yaml")
    load = config.LoadSpec(mass=1.0, com=(0.8, 0.0, 0.0), box=(0.1, 0.1, 0.1))
    loaded = attach_load(machine.chain, load, machine.load_link)
    q = machine.coupling.full(np.array([[3.5]]))
    position, _ = load_pose(loaded, q)
    target = Target("P", position[0], None)
    solution = solve_point(machine, loaded, target, np.zeros(1))
    reached, _ = load_pose(loaded, machine.coupling.full(solution[None, :]))
    assert np.max(np.abs(reached[0] - position[0])) < 1e-9
