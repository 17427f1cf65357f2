"""What a path point may fix, through the files: a position with optionally its yaw and pitch,
or every independent joint's angle; and what is refused, and how.

Expected numbers come from outside the IK: the example's closed-form solution (as in
tests/motion/test_ik.py), atan2 for the yaw a machine without a rotator must take, planar
two-link geometry for the elbow's two solutions and for distances from the workspace, and the
reference chain of tests/hand_model.py for the pitch of a solved pose.
"""

from __future__ import annotations

import copy
import math
import re

import numpy as np
import pytest
import quantities as u
from hand_model import hand_machine, read, si

from hydrotraj import api
from hydrotraj.case import Case
from hydrotraj.errors import InputError
from hydrotraj.files import build, examples
from hydrotraj.files.reading import parse_yaml
from hydrotraj.files.schema import machine_from_dict, task_from_dict


def _case(machine: dict, task: dict) -> Case:
    spec = machine_from_dict(machine, "machine.yaml")
    return build.case_from_specs(
        spec, task_from_dict(task, "task.yaml"), "machine.yaml", "task.yaml"
    )


def _example(name: str) -> dict:
    return parse_yaml(examples.example_text(name), name)


def _refused(machine: dict, task: dict, duration: float = 10.0) -> InputError:
    with pytest.raises(InputError) as caught:
        api.check(_case(machine, task), duration)
    return caught.value


def _number(pattern: str, message: str) -> tuple[float, float]:
    """The number ``pattern``'s group matches in ``message`` and half its last digit."""
    match = re.search(pattern, message)
    assert match, message
    text = match.group(1)
    decimals = len(text.split(".")[1]) if "." in text else 0
    return float(text), 0.5 * 10.0**-decimals


# --- (a) the example's path points as joint angles ----------------------------------------

# The example's geometry (as in tests/motion/test_ik.py): boom pivot 2.0 m up and 0.3 m out,
# boom 3.5 m, jib 3.0 m, the load's centre 0.6 m + 0.9 m below the jib tip.
PIVOT_HEIGHT, PIVOT_OUT, BOOM, JIB, HANG = 2.0, 0.3, 3.5, 3.0, 1.5


def example_closed_form(position: tuple[float, float, float], yaw: float) -> list[float]:
    """Knuckle-down (jib ≤ 0): slew, boom, jib, rotator (rad); yaw = slew − rotator."""
    x, y, z = position
    slew = math.atan2(y, x)
    r, h = math.hypot(x, y) - PIVOT_OUT, z - PIVOT_HEIGHT + HANG
    jib = -math.acos((r * r + h * h - BOOM**2 - JIB**2) / (2 * BOOM * JIB))
    boom = math.atan2(h, r) - math.atan2(JIB * math.sin(jib), BOOM + JIB * math.cos(jib))
    return [slew, boom, jib, slew - yaw]


def test_the_examples_points_as_joint_angles_give_exactly_its_verdicts(
    example_case: Case,
) -> None:
    """S, M and E written as ``joints:`` (the angles the example's IK solves for, the closed
    form's to 1e-8, each written at full precision) are the same task: the same verdicts."""
    waypoints = example_case.path().waypoints
    for point, q in zip(_example("task.yaml")["path"], waypoints, strict=True):
        expected = example_closed_form(si(point["position"]), si(point["yaw"]))
        assert [math.remainder(a - b, 2 * math.pi) for a, b in zip(q, expected, strict=True)] == (
            pytest.approx([0.0] * 4, abs=1e-8)
        )
    joint_case = _joint_space_example(example_case)
    np.testing.assert_array_equal(joint_case.path().waypoints, waypoints)
    for duration in (6.0, 10.0):
        a, b = api.check(example_case, duration), api.check(joint_case, duration)
        assert a.verdict.feasible == b.verdict.feasible == (duration == 10.0)
        assert [(v.limit, v.component) for v in a.verdict.violations] == [
            (v.limit, v.component) for v in b.verdict.violations
        ]
        assert [(m.limit, m.component) for m in a.verdict.limits] == [
            (m.limit, m.component) for m in b.verdict.limits
        ]
        np.testing.assert_allclose(
            [m.worst_ratio for m in b.verdict.limits],
            [m.worst_ratio for m in a.verdict.limits],
            rtol=1e-9,
        )
        assert b.verdict.shortest_duration_s == pytest.approx(
            a.verdict.shortest_duration_s, rel=1e-9
        )
        assert b.verdict.shortest_reason == a.verdict.shortest_reason
        assert b.verdict.notes == a.verdict.notes == ()


def _joint_space_example(example_case: Case) -> Case:
    """The example with S, M and E given as the joint angles its IK solves for."""
    names = example_case.plant.independent_names
    task = _example("task.yaml")
    for point, q in zip(task["path"], example_case.path().waypoints, strict=True):
        point.pop("position")
        point.pop("yaw")
        point["joints"] = {name: u.rad(float(v)) for name, v in zip(names, q, strict=True)}
    return _case(_example("machine.yaml"), task)


def test_a_joint_space_path_serves_any_load_centre_of_mass(example_case: Case) -> None:
    """Joint angles fix the path whatever the load's centre of mass: a trajectory of a
    joint-space task planned once is the trajectory for another centre of mass too (there is
    no load position for it to miss), and evaluating it gives what checking the changed case
    gives."""
    case = _joint_space_example(example_case)
    moved = case.replace("load.com", ["0.1 m", "0 m", "1.0 m"])
    np.testing.assert_array_equal(moved.path().waypoints, case.path().waypoints)
    expected = api.check(moved, 10.0, shortest=False)
    run = api.evaluate(case.plant, moved.params, case.trajectory(10.0))
    np.testing.assert_allclose(run.dynamics.drive, expected.dynamics.drive, rtol=1e-12)


# --- (b) a yaw the machine cannot choose ---------------------------------------------------


def _three_joint_task(changes: dict[int, dict] | None = None) -> dict:
    """The three-joint crane's task with fields of some path points changed."""
    task = read("crane_3dof_task.yaml")
    for index, fields in (changes or {}).items():
        task["path"][index].update(fields)
    return task


@pytest.mark.parametrize(("index", "position"), [(0, (4.0, -1.5, 0.5)), (1, (3.0, 1.0, 3.0))])
def test_a_yaw_that_does_not_match_the_position_is_refused_with_the_one_that_does(
    index: int, position: tuple[float, float, float]
) -> None:
    """Slew, boom and jib only: the arm's plane holds the base z axis, so the yaw of its
    last link is atan2(y, x) of the load's position (-20.56 deg at S, 18.43 deg at M)."""
    machine = read("crane_3dof.yaml")
    err = _refused(machine, _three_joint_task({index: {"yaw": "10 deg"}}), 8.0)
    assert err.source == "task.yaml"
    assert err.field == f"path[{index}]"
    assert "cannot choose the yaw" in err.problem
    value, half_digit = _number(r"matches the position \((-?[0-9.]+) deg\)", err.problem)
    expected = math.degrees(math.atan2(position[1], position[0]))
    assert abs(value - expected) <= half_digit + 1e-12


def test_a_yaw_that_matches_the_position_is_accepted_and_changes_nothing() -> None:
    machine = read("crane_3dof.yaml")
    plain = _case(machine, _three_joint_task()).path().waypoints
    yaw = math.atan2(1.0, 3.0)
    matching = _case(machine, _three_joint_task({1: {"yaw": u.rad(yaw)}}))
    np.testing.assert_allclose(matching.path().waypoints, plain, atol=1e-9)
    assert plain[1, 0] == pytest.approx(yaw, abs=1e-9)
    assert api.check(matching, 8.0).verdict.feasible


def test_the_yaw_the_message_proposes_is_accepted() -> None:
    """The refusal says "give the one that matches the position (X deg)": giving X, as
    printed, must then be accepted."""
    machine = read("crane_3dof.yaml")
    err = _refused(machine, _three_joint_task({1: {"yaw": "10 deg"}}), 8.0)
    match = re.search(r"matches the position \((-?[0-9.]+) deg\)", err.problem)
    assert match, err.problem
    typed = _case(machine, _three_joint_task({1: {"yaw": f"{match.group(1)} deg"}}))
    run = api.check(typed, 8.0)
    plain = _case(machine, _three_joint_task()).path().waypoints
    np.testing.assert_allclose(typed.path().waypoints, plain, atol=1e-6)
    assert run.verdict.feasible


def test_the_examples_pantograph_keeps_the_pitch_level() -> None:
    """level = −(boom + jib) keeps the rotator's x axis horizontal: pitch 0 at every pose.
    Giving 0 deg changes nothing; 10 deg is refused with the matching value, 0."""
    machine = _example("machine.yaml")
    task = _example("task.yaml")
    task["path"][1]["pitch"] = "0 deg"
    level = _case(machine, task).path().waypoints
    np.testing.assert_allclose(level, api.load_case(None, None).path().waypoints, atol=1e-9)
    task["path"][1]["pitch"] = "10 deg"
    err = _refused(machine, task)
    assert err.field == "path[1]"
    assert "cannot choose the pitch" in err.problem
    value, half_digit = _number(r"matches the position \((-?[0-9.]+) deg\)", err.problem)
    assert abs(value) <= half_digit


# --- (c) points that leave joints free -----------------------------------------------------


def test_a_position_alone_on_the_example_says_what_else_to_give() -> None:
    """Four independent joints (slew, boom, jib, rotator) and three coordinates: the rotator
    is free. It sets the yaw (the pantograph keeps the pitch level): give the yaw or the
    joints."""
    task = _example("task.yaml")
    del task["path"][1]["yaw"]
    err = _refused(_example("machine.yaml"), task)
    assert err.field == "path[1]"
    assert "fixes 3 of the 4 independent joints" in err.problem
    assert "also give its yaw, or the joint angles" in err.problem
    assert "pitch" not in err.problem


def test_a_position_alone_on_the_five_joint_crane_asks_for_yaw_and_pitch() -> None:
    task = read("crane_5dof_task.yaml")
    del task["path"][2]["yaw"], task["path"][2]["pitch"]
    err = _refused(read("crane_5dof.yaml"), task)
    assert err.field == "path[2]"
    assert "fixes 3 of the 5 independent joints" in err.problem
    assert "also give its yaw and pitch, or the joint angles" in err.problem


def test_position_yaw_and_pitch_leave_a_six_joint_machine_a_joint_free() -> None:
    task = read("crane_6dof_task.yaml")
    task["path"][1] = {
        "name": "B", "position": ["4 m", "1 m", "2 m"], "yaw": "0 deg", "pitch": "0 deg"
    }  # fmt: skip
    err = _refused(read("crane_6dof.yaml"), task, 12.0)
    assert err.field == "path[1]"
    assert "fixes 5 of the 6 independent joints" in err.problem
    assert "give the joint angles" in err.problem


# --- (d) pitch -----------------------------------------------------------------------------


def test_a_tilt_joint_sets_the_pitch_a_path_point_gives() -> None:
    """The solved poses placed by the reference chain: the load where the point says, its
    link's x axis at the pitch it says (0 and −35 deg); in the arm's plane that pitch is
    boom + jib + tilt."""
    case = _case(read("tilt_4dof.yaml"), read("tilt_4dof_task.yaml"))
    hand = hand_machine("tilt_4dof.yaml", "tilt_4dof_task.yaml")
    waypoints = case.path().waypoints
    for point, q in zip(read("tilt_4dof_task.yaml")["path"], waypoints, strict=True):
        position, _, pitch = hand.load_pose(q)
        asked = si(point["pitch"])
        np.testing.assert_allclose(position, si(point["position"]), atol=1e-9)
        assert pitch == pytest.approx(asked, abs=1e-9)
        assert q[1] + q[2] + q[3] == pytest.approx(asked, abs=1e-9)
        assert q[2] <= 0.0  # ik.branch: jib negative
    assert api.check(case, 6.0).verdict.feasible


def test_a_pitch_on_a_machine_without_a_tilt_joint_is_refused_with_the_one_that_matches() -> None:
    """Slew, boom and jib: the jib's pitch is boom + jib of the closed-form knuckle-down
    solution of M (3.0, 1.0, 3.0): −33.25 deg."""
    x, y, z = 3.0, 1.0, 3.0
    r, h = math.hypot(x, y) - 0.2, z - 1.5
    jib = -math.acos((r * r + h * h - 3.0**2 - 2.5**2) / (2 * 3.0 * 2.5))
    boom = math.atan2(h, r) - math.atan2(2.5 * math.sin(jib), 3.0 + 2.5 * math.cos(jib))
    err = _refused(read("crane_3dof.yaml"), _three_joint_task({1: {"pitch": "10 deg"}}), 8.0)
    assert err.field == "path[1]"
    assert "cannot choose the pitch" in err.problem
    value, half_digit = _number(r"matches the position \((-?[0-9.]+) deg\)", err.problem)
    assert abs(value - math.degrees(boom + jib)) <= half_digit + 1e-12


# --- (e) two solutions inside the limits ---------------------------------------------------

SHOULDER, ELBOW = 1.5, 1.5


def _arm_position(boom_deg: float, jib_deg: float) -> list[str]:
    b, j = math.radians(boom_deg), math.radians(jib_deg)
    x = SHOULDER * math.cos(b) + ELBOW * math.cos(b + j)
    z = SHOULDER * math.sin(b) + ELBOW * math.sin(b + j)
    return u.m([x, 0.0, z])


def _arm_task(path: list[dict], branch: dict | None = None) -> dict:
    return {
        "name": "two-link",
        "load": {"mass": "50 kg", "com": ["1.5 m", "0 m", "0 m"], "box": ["0.2 m"] * 3},
        "path": path,
        "timing": {"fractions": [0, 1], "durations": ["4 s"]},
        "ik": {"branch": branch or {}},
    }


@pytest.mark.parametrize(
    ("previous", "taken"),
    [((30.0, 60.0), (50.0, 50.0)), ((110.0, -60.0), (100.0, -50.0))],
)
def test_of_two_solutions_on_the_asked_branch_the_nearest_is_taken_with_a_note(
    previous: tuple[float, float], taken: tuple[float, float]
) -> None:
    """Two equal links reach FK(50°, 50°) also elbow the other way, mirrored about the line to
    the point: (100°, −50°). Both have boom > 0 (ik.branch: boom positive) and lie inside the
    limits; the one nearer the previous point's angles is taken."""
    task = _arm_task(
        [
            {"name": "A", "joints": {"boom": f"{previous[0]} deg", "jib": f"{previous[1]} deg"}},
            {"name": "T", "position": _arm_position(50.0, 50.0)},
        ],
        branch={"boom": "positive"},
    )
    case = _case(read("arm_2link.yaml"), task)
    run = api.check(case, 4.0)
    np.testing.assert_allclose(run.trajectory.waypoints[1], np.radians(taken), atol=1e-9)
    assert len(run.verdict.notes) == 1
    note = run.verdict.notes[0]
    assert "path point T (path[1]) has 2 solutions inside the limits on the asked branch" in note
    assert "the one nearest the previous point's was taken" in note
    other = -taken[1]
    assert f"jib {taken[1]:.2f} deg" in note and f"{other:.2f} deg" in note


def test_at_the_first_point_the_solution_nearest_the_middle_of_the_ranges_is_taken() -> None:
    """Middle of the ranges: boom 45 deg, jib 0 deg; (50°, 50°) is nearer than (100°, −50°)."""
    task = _arm_task(
        [
            {"name": "T", "position": _arm_position(50.0, 50.0)},
            {"name": "A", "joints": {"boom": "30 deg", "jib": "60 deg"}},
        ]
    )
    run = api.check(_case(read("arm_2link.yaml"), task), 4.0)
    np.testing.assert_allclose(run.trajectory.waypoints[0], np.radians([50.0, 50.0]), atol=1e-9)
    (note,) = run.verdict.notes
    assert "path point T (path[0]) has 2 solutions inside the limits;" in note
    assert "nearest the middle of the ranges" in note


@pytest.mark.parametrize("angle", [0.3, 0.7, 1.1])
def test_a_point_at_full_stretch_has_one_solution(angle: float) -> None:
    """A point exactly 3 m (the reach) from the shoulder: the arm stretched straight, jib 0.
    Near that singularity a residual of 1e-9 m allows jib angles of about ±5e-5 rad; those
    are one configuration, not two solutions to choose between with ik.branch."""
    position = u.m([3.0 * math.cos(angle), 0.0, 3.0 * math.sin(angle)])
    task = _arm_task(
        [
            {"name": "A", "joints": {"boom": "30 deg", "jib": "60 deg"}},
            {"name": "S", "position": position},
        ]
    )
    run = api.check(_case(read("arm_2link.yaml"), task), 4.0)
    np.testing.assert_allclose(run.trajectory.waypoints[1], [angle, 0.0], atol=1e-4)
    assert not [note for note in run.verdict.notes if "solutions" in note]


# --- (f) joint names -----------------------------------------------------------------------

EXAMPLE_JOINTS = {"slew": "0 deg", "boom": "10 deg", "jib": "-60 deg", "rotator": "0 deg"}


@pytest.mark.parametrize(
    ("joints", "field", "words"),
    [
        ({**EXAMPLE_JOINTS, "knuckle": "1 deg"}, "path[1].joints.knuckle", ["unknown", "rotator"]),
        ({**EXAMPLE_JOINTS, "level": "1 deg"}, "path[1].joints.level", ["coupled"]),
        ({"slew": "0 deg", "boom": "10 deg", "jib": "-60 deg"}, "path[1].joints", ["rotator"]),
        ({**EXAMPLE_JOINTS, "rotator": "0 m"}, "path[1].joints.rotator", ["angle"]),
        ({**EXAMPLE_JOINTS, "rotator": 0.5}, "path[1].joints.rotator", ["unit"]),
    ],
)
def test_joint_names_and_values_of_a_point_are_checked_at_their_field(
    joints: dict, field: str, words: list[str]
) -> None:
    task = _example("task.yaml")
    task["path"][1] = {"name": "M", "joints": joints}
    with pytest.raises(InputError) as caught:
        _case(_example("machine.yaml"), task)
    assert caught.value.field == field
    assert caught.value.source == "task.yaml"
    for word in words:
        assert word in caught.value.problem


def test_a_telescope_is_given_as_a_length_and_every_joint_within_its_limits() -> None:
    task = read("crane_6dof_task.yaml")
    task["path"][0]["joints"]["mast"] = "10 deg"
    with pytest.raises(InputError) as caught:
        _case(read("crane_6dof.yaml"), task)
    assert caught.value.field == "path[0].joints.mast"
    assert "length" in caught.value.problem
    task = read("crane_6dof_task.yaml")
    task["path"][2]["joints"]["mast"] = "1.2 m"  # limits [0 m, 1 m]
    err = _refused(read("crane_6dof.yaml"), task, 12.0)
    assert err.field == "path[2]"
    assert "'mast'" in err.problem and "outside its limits" in err.problem


def test_a_point_gives_something_and_not_every_joint_beside_a_position() -> None:
    # Nothing at all is refused by the schema; a position and yaw beside every joint (which
    # fix them already) at the check, at the point.
    task = _example("task.yaml")
    task["path"][1] = {"name": "M"}
    with pytest.raises(InputError) as caught:
        task_from_dict(task, "task.yaml")
    assert caught.value.field == "path[1]"
    assert "either 'position'" in caught.value.problem
    task = _example("task.yaml")
    task["path"][1]["joints"] = EXAMPLE_JOINTS
    err = _refused(_example("machine.yaml"), task)
    assert err.field == "path[1]"
    assert "fixes every independent joint" in err.problem
    assert "its position and yaw: leave those out" in err.problem


# --- (g) points out of reach ---------------------------------------------------------------


def test_a_point_beyond_the_arms_reach_gives_its_distance() -> None:
    """Two links of 1.5 m reach 3 m from the shoulder; a point 4 m away at 45 deg (boom
    inside its limits pointing there) is 1 m beyond."""
    far = u.m([4 * math.cos(math.pi / 4), 0.0, 4 * math.sin(math.pi / 4)])
    task = _arm_task(
        [
            {"name": "A", "joints": {"boom": "30 deg", "jib": "60 deg"}},
            {"name": "far", "position": far},
        ]
    )
    err = _refused(read("arm_2link.yaml"), task, 4.0)
    assert err.field == "path[1]"
    assert "path point far is unreachable" in err.problem
    distance, half_digit = _number(r"no closer than ([0-9.]+) m", err.problem)
    assert abs(distance - 1.0) <= half_digit
    assert "beyond the machine's reach" in err.problem
    assert "held back" not in err.problem


def test_a_point_below_the_shoulders_limit_names_the_joint_and_the_gap() -> None:
    """(0, 0, −2 m), straight below the shoulder: both elbow solutions need the boom at
    −90° ± 48.2° < −30°. Held at −30° the elbow's circle (1.5 m about the shoulder link's
    tip, 1.5 (cos −30°, sin −30°)) comes closest: √(1.299² + 1.25²) − 1.5 = 0.3028 m."""
    tip = SHOULDER * np.array([math.cos(math.radians(-30)), math.sin(math.radians(-30))])
    expected = float(np.linalg.norm(np.array([0.0, -2.0]) - tip) - ELBOW)
    task = _arm_task(
        [
            {"name": "A", "joints": {"boom": "30 deg", "jib": "60 deg"}},
            {"name": "down", "position": ["0 m", "0 m", "-2 m"]},
        ]
    )
    err = _refused(read("arm_2link.yaml"), task, 4.0)
    assert err.field == "path[1]"
    distance, half_digit = _number(r"no closer than ([0-9.]+) m", err.problem)
    assert abs(distance - expected) <= half_digit
    assert "held back by 'boom' at its lower limit -30.00 deg" in err.problem
    assert "'jib'" not in err.problem


def test_a_point_off_the_arms_plane_is_as_far_as_it_is_off() -> None:
    """A planar arm (in y = 0) comes no closer than the point's |y| = 0.5 m to (1, 0.5, 1)."""
    task = _arm_task(
        [
            {"name": "A", "joints": {"boom": "30 deg", "jib": "60 deg"}},
            {"name": "off", "position": ["1 m", "0.5 m", "1 m"]},
        ]
    )
    err = _refused(read("arm_2link.yaml"), task, 4.0)
    distance, half_digit = _number(r"no closer than ([0-9.]+) m", err.problem)
    assert abs(distance - 0.5) <= half_digit


# --- review: what a point leaves free, the long way round, angles held off ----------------


def test_an_angle_that_sets_no_joint_does_not_count_towards_fixing_the_point() -> None:
    """The example's pantograph keeps the load level, so a pitch sets nothing: position and
    pitch fix 3 of its 4 joints, and the rotator is free. Counting the pitch as a fourth
    equation would solve it anyway (13 solutions at S, one picked at random)."""
    task = _example("task.yaml")
    for point in task["path"]:
        point["pitch"] = "0 deg"
        del point["yaw"]
    err = _refused(_example("machine.yaml"), task)
    assert err.field == "path[0]"
    assert "fixes 3 of the 4 independent joints" in err.problem
    assert "its pitch is set by its position" in err.problem
    assert "also give its yaw, or the joint angles" in err.problem


def test_advice_to_give_angles_is_given_only_where_they_would_be_enough() -> None:
    """Six joints, position and yaw: adding the pitch would still leave a joint free, so the
    only advice is the joint angles."""
    machine, task = read("crane_6dof.yaml"), read("crane_6dof_task.yaml")
    task["path"][1] = {"name": "B", "position": ["4 m", "1 m", "2 m"], "yaw": "10 deg"}
    err = _refused(machine, task)
    assert err.field == "path[1]"
    assert "fixes 4 of the 6 independent joints" in err.problem
    assert "so the others are free: give the joint angles" in err.problem


def test_a_slew_with_more_than_a_turn_of_range_takes_the_short_way() -> None:
    """Slew limits of ±270 deg: from 170 deg to a point at 200 deg is 30 deg, not the 330 deg
    back round to -160 deg (both are inside the limits; the pose is the same)."""
    machine, task = read("crane_3dof.yaml"), read("crane_3dof_task.yaml")
    machine["dh"]["joints"][0]["limits"] = ["-270 deg", "270 deg"]
    radius = 4.0
    task["path"] = [
        {"name": "A", "position": u.m([radius * math.cos(math.radians(a)),
                                       radius * math.sin(math.radians(a)), 1.0])}
        for a in (170.0, 200.0)
    ]  # fmt: skip
    task["path"][1]["name"] = "B"
    task["timing"] = {"times": ["0 s", "8 s"]}
    waypoints = _case(machine, task).path().waypoints
    assert math.degrees(waypoints[0, 0]) == pytest.approx(170.0, abs=1e-6)
    assert math.degrees(waypoints[1, 0]) == pytest.approx(200.0, abs=1e-6)


def test_a_pitch_the_machine_cannot_choose_is_named_even_behind_a_matching_yaw() -> None:
    """The three-joint crane sets neither yaw nor pitch: with the yaw right (atan2) and the
    pitch wrong, the error names the pitch and the value its position gives, not a distance."""
    machine, task = read("crane_3dof.yaml"), read("crane_3dof_task.yaml")
    x, y, _ = si(task["path"][0]["position"])
    task["path"][0]["yaw"] = f"{math.degrees(math.atan2(y, x))!r} deg"
    task["path"][0]["pitch"] = "10 deg"
    err = _refused(machine, task)
    assert err.field == "path[0]"
    assert "cannot choose the pitch" in err.problem
    assert "out of reach" not in err.problem


def test_a_yaw_beyond_the_rotators_limit_is_reported_in_degrees_with_the_position_held() -> None:
    """The example with its rotator held to ±30 deg: M (yaw 45 deg, slew atan2(0.5, 3.8) =
    7.50 deg) needs the rotator at 7.50 − 45 = −37.50 deg. Its position is reachable; the yaw
    stays 7.50 deg off, held back by the rotator's limit (no metres and radians added up)."""
    machine = _example("machine.yaml")
    machine["dh"]["joints"][4]["limits"] = ["-30 deg", "30 deg"]
    err = _refused(machine, _example("task.yaml"))
    assert err.field == "path[1]"
    assert "its position can be reached, but not with this yaw" in err.problem
    short, _ = _number(r"no closer than ([0-9.]+) deg of yaw", err.problem)
    expected = 45.0 - math.degrees(math.atan2(0.5, 3.8)) - 30.0
    assert short == pytest.approx(expected, abs=0.01)
    assert "held back by 'rotator' at its lower limit -30.00 deg" in err.problem


def test_a_one_joint_machine_reports_a_small_miss_in_millimetres_and_what_to_give() -> None:
    """The arm reaches a circle: a point 1.732 m up instead of 2 sin 60° = 1.7320508 m misses
    it by 2·(1.7320508 − 1.732)·… ≈ 0.044 mm along the circle's normal: shown in mm, with the
    advice to give the joint angle."""
    machine, task = read("arm_1dof.yaml"), read("arm_1dof_task.yaml")
    x, y, z = si(task["path"][1]["position"])
    task["path"][1]["position"] = [f"{x!r} m", f"{y!r} m", "1.732 m"]
    err = _refused(machine, task)
    radius = math.hypot(x, z)
    miss_mm = abs(math.hypot(x, 1.732) - radius) * 1e3
    value, half = _number(r"no closer than ([0-9.]+) mm", err.problem)
    assert value == pytest.approx(miss_mm, abs=half + 1e-6)
    assert "sets 1 of a position's 3 coordinates" in err.problem
    assert "give the joint angles" in err.problem


@pytest.mark.parametrize(
    ("point", "field", "problem"),
    [
        ({"position": ["4 m", "0 m", "1 m"], "pitch": "200 deg"}, "path[0].pitch", "between"),
        (
            {"position": ["4 m", "0 m", "1 m"], "pitch": "-90 deg", "yaw": "0 deg"},
            "path[0].yaw",
            "no yaw",
        ),
    ],
)
def test_a_pitch_beyond_vertical_or_a_yaw_of_a_vertical_axis_is_refused(
    point: dict, field: str, problem: str
) -> None:
    task = read("crane_5dof_task.yaml")
    task["path"][0] = {"name": "S", **point}
    with pytest.raises(InputError) as caught:
        task_from_dict(task, "task.yaml")
    assert caught.value.field == field
    assert problem in caught.value.problem


# --- one- and two-joint machines: a yaw, a pitch, an angle ---------------------------------


def _trimmed(machine: dict, keep: list[str]) -> dict:
    """The machine with only the joints ``keep`` (from the base), their actuators and pump."""
    machine = copy.deepcopy(machine)
    machine["dh"]["joints"] = [r for r in machine["dh"]["joints"] if r["name"] in keep]
    machine["actuators"] = [a for a in machine["actuators"] if a["joint"] in keep]
    names = [a["name"] for a in machine["actuators"]]
    machine["pumps"][0]["feeds"] = [f for f in machine["pumps"][0]["feeds"] if f in names]
    return machine


def _task_of(points: list[dict], duration: str = "6 s") -> dict:
    return {
        "name": "angles",
        "load": {"mass": "100 kg", "com": ["1.0 m", "0 m", "0 m"], "box": ["0.2 m"] * 3},
        "path": points,
        "timing": {"fractions": [0, 1], "durations": [duration]},
    }


def test_a_one_joint_arm_takes_a_pitch_alone() -> None:
    """The arm's pivot is horizontal (alpha 90 deg), so its link's x axis is (cos q, 0, sin q):
    its pitch is the joint angle. Points of a pitch alone give the arm task's waypoints
    (0 and 60 deg), and its numbers."""
    machine, task = read("arm_1dof.yaml"), read("arm_1dof_task.yaml")
    by_position = _case(machine, task)
    task["path"] = [{"name": "low", "pitch": "0 deg"}, {"name": "high", "pitch": "60 deg"}]
    by_pitch = _case(machine, task)
    np.testing.assert_allclose(np.degrees(by_pitch.path().waypoints[:, 0]), [0, 60], atol=1e-8)
    np.testing.assert_allclose(
        by_pitch.path().waypoints, by_position.path().waypoints, rtol=0, atol=1e-9
    )
    a, b = api.check(by_position, 1.5), api.check(by_pitch, 1.5)
    pressure = a.actuators["boom_motor"].pressure
    # To the IK's tolerance (1e-9 rad at the points).
    atol = 1e-8 * np.max(pressure)
    np.testing.assert_allclose(b.actuators["boom_motor"].pressure, pressure, rtol=0, atol=atol)


def test_a_one_joint_arm_says_a_yaw_sets_nothing_and_a_pitch_beyond_its_limit_how_far() -> None:
    machine, task = read("arm_1dof.yaml"), read("arm_1dof_task.yaml")
    task["path"][1] = {"name": "high", "yaw": "30 deg"}
    err = _refused(machine, task)
    assert err.field == "path[1]"
    assert "fixes 0 of the 1 independent joints (boom)" in err.problem
    assert "no joint of this machine turns its yaw" in err.problem
    assert "also give its pitch, or the joint angles" in err.problem
    task["path"][1] = {"name": "high", "pitch": "85 deg"}  # limits [-30 deg, 80 deg]
    err = _refused(machine, task)
    assert err.field == "path[1]"
    short, half = _number(r"no closer than ([0-9.]+) deg of pitch", err.problem)
    assert short == pytest.approx(5.0, abs=half)
    assert "held back by 'boom' at its upper limit 80.00 deg" in err.problem


def test_a_one_joint_arm_off_its_circle_names_the_point_forms_that_fix_it() -> None:
    machine, task = read("arm_1dof.yaml"), read("arm_1dof_task.yaml")
    task["path"][1]["position"] = ["1 m", "0 m", "1.7 m"]
    err = _refused(machine, task)
    assert "sets 1 of a position's 3 coordinates" in err.problem
    assert "its pitch alone fixes its joint, or give the joint angles" in err.problem


def test_a_slew_alone_takes_a_yaw_alone() -> None:
    """A column that only slews: its link's x axis turns with it, yaw = q."""
    machine = _trimmed(read("crane_3dof.yaml"), ["slew"])
    task = _task_of([{"name": "A", "yaw": "-20 deg"}, {"name": "B", "yaw": "90 deg"}])
    waypoints = _case(machine, task).path().waypoints
    np.testing.assert_allclose(np.degrees(waypoints[:, 0]), [-20, 90], atol=1e-8)
    task["path"][1] = {"name": "B", "position": ["0 m", "1.5 m", "1.5 m"]}  # com 1 m out
    err = _refused(machine, task)
    assert "its yaw alone fixes its joint, or give the joint angles" in err.problem


def test_a_slew_and_a_boom_take_a_yaw_and_a_pitch() -> None:
    """Slew then a boom on a horizontal pivot: the boom's x axis is Rz(slew) (cos b, 0, sin b):
    yaw = slew, pitch = boom. A yaw alone leaves the boom free (also give its pitch), a yaw
    with the boom's angle is enough."""
    machine = _trimmed(read("crane_3dof.yaml"), ["slew", "boom"])
    points = [{"name": "A", "yaw": "10 deg", "pitch": "-5 deg"},
              {"name": "B", "yaw": "100 deg", "pitch": "45 deg"}]  # fmt: skip
    waypoints = _case(machine, _task_of(points)).path().waypoints
    np.testing.assert_allclose(np.degrees(waypoints), [[10, -5], [100, 45]], atol=1e-8)
    points[1] = {"name": "B", "yaw": "100 deg"}
    err = _refused(machine, _task_of(points))
    assert err.field == "path[1]"
    assert "fixes 1 of the 2 independent joints (slew, boom)" in err.problem
    assert "also give its pitch, or the joint angles" in err.problem
    assert "beside it 1 more joint: boom" in err.problem
    points[1] = {"name": "B", "yaw": "100 deg", "joints": {"boom": "45 deg"}}
    waypoints = _case(machine, _task_of(points)).path().waypoints
    np.testing.assert_allclose(np.degrees(waypoints[1]), [100, 45], atol=1e-8)
