"""``plan`` with ``within`` via points and obstacles, checked by geometry of the test's own.

Positions come from Pinocchio's forward kinematics here (not the planner's numpy chain);
distances from bounded minimisations over the two shapes (scipy's L-BFGS-B over the body's
local coordinates and a point of the obstacle), not the verdict's separating axes. A vertical
cylinder is judged by the capsule around its axis (which contains it: a lower bound of the
distance), the ground by the body's lowest point.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest
import yaml
from scipy.optimize import minimize

from hydrotraj import api
from hydrotraj.case import Case
from hydrotraj.files import examples
from hydrotraj.plan.run import PlanRun


def _example(edit_machine=None, edit_task=None) -> Case:
    machine = yaml.safe_load(examples.example_text("machine.yaml"))
    task = yaml.safe_load(examples.example_text("task.yaml"))
    if edit_machine:
        edit_machine(machine)
    if edit_task:
        edit_task(task)
    return api.case_from_dicts(machine, task)


def _poses(case: Case, run: PlanRun):
    """Per sample: the load frame (origin (N, 3), rotation (N, 3, 3)) and every joint's
    origin (N, nq, 3), by Pinocchio."""
    loaded = case.plant.loaded_model(case.params.load)
    data = loaded.model.createData()
    origins, rotations, joints = [], [], []
    for q in run.result.q:
        pin.forwardKinematics(loaded.model, data, q)
        pin.updateFramePlacements(loaded.model, data)
        frame = data.oMf[loaded.load_frame]
        origins.append(frame.translation.copy())
        rotations.append(frame.rotation.copy())
        joints.append([data.oMi[k + 1].translation.copy() for k in range(len(q))])
    return np.array(origins), np.array(rotations), np.array(joints)


# --- within ---------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def through_and_within() -> tuple[Case, PlanRun, PlanRun]:
    case = _example(edit_task=lambda t: t["path"][1].update(within="0.3 m"))
    through = api.plan(_example())
    return case, through, api.plan(case)


def test_within_passes_near_the_point_keeping_its_yaw_and_is_no_longer(
    through_and_within,
) -> None:
    """M within 0.3 m: the load at M's instant within 0.3 m of it (Pinocchio), its yaw the
    task's 45°, and the plan no longer than the one through M (a larger set of motions;
    measured 3.72 s against 3.81 s)."""
    case, through, run = through_and_within
    assert run.feasible and through.feasible
    assert run.duration_s <= through.duration_s * (1 + 1e-3)
    origins, rotations, _ = _poses(case, run)
    instant = run.result.trajectory.knots[1]
    sample = int(np.argmin(np.abs(run.result.t - instant)))
    assert abs(run.result.t[sample] - instant) < 1e-12
    target = np.array(case.task.targets[1].position)
    assert np.linalg.norm(origins[sample] - target) <= 0.3 + 1e-9
    x_axis = rotations[sample][:, 0]
    assert math.atan2(x_axis[1], x_axis[0]) == pytest.approx(math.radians(45.0), abs=1e-6)
    (near,) = run.to_dict()["near_points"]
    assert near["name"] == "M" and near["distance_m"] <= 0.3
    # S and E exactly where the task puts them.
    for index in (0, 2):
        sample = int(np.argmin(np.abs(run.result.t - run.result.trajectory.knots[index])))
        np.testing.assert_allclose(origins[sample], case.task.targets[index].position, atol=1e-6)


def test_within_is_refused_at_the_ends_and_without_a_position() -> None:
    from hydrotraj.errors import InputError

    with pytest.raises(InputError, match=r"path\[0\]\.within"):
        _example(edit_task=lambda t: t["path"][0].update(within="0.3 m"))
    with pytest.raises(InputError, match="within"):
        _example(edit_task=lambda t: t["path"][1].update(within="0.3"))


# --- obstacles ------------------------------------------------------------------------------

CLEARANCE = {"stack": 0.05, "post": 0.05, "ground": 0.1}


def _with_obstacles(task: dict) -> None:
    task["obstacles"] = [
        {
            "name": "stack",
            "box": {"min": ["4.3 m", "-1.5 m", "0.5 m"], "max": ["5.3 m", "-0.6 m", "1.2 m"]},
            "clearance": "0.05 m",
        },
        {
            "name": "post",
            "cylinder": {"center": ["3.0 m", "2.6 m"], "radius": "0.25 m", "z": ["-2 m", "4 m"]},
            "clearance": "0.05 m",
        },
        {"name": "ground", "ground": {"z": "-1.6 m"}, "clearance": "0.1 m"},
    ]


def _with_collisions(machine: dict) -> None:
    for joint in machine["dh"]["joints"]:
        if joint["name"] in ("boom", "jib"):
            joint["collision"] = {"radius": "0.15 m"}


@pytest.fixture(scope="module")
def around() -> tuple[Case, PlanRun]:
    case = _example(_with_collisions, _with_obstacles)
    return case, api.plan(case)


def test_the_task_s_own_path_meets_the_obstacles(around) -> None:
    """Without the plan there is no motion: check reports both collisions, their spans."""
    case, _ = around
    result = api.check(case, 10.0)
    named = {(v.limit, v.component) for v in result.verdict.violations}
    assert named == {("obstacle", "stack/pallet"), ("obstacle", "post/pallet")}
    assert all(v.spans and v.worst_ratio > 1.0 for v in result.verdict.violations)
    assert result.verdict.shortest_duration_s is None
    assert "at any speed" in result.verdict.shortest_reason


def _box_to_box(centre, rotation, half, low, high) -> float:
    """min |c + R y − o| over y in [−half, half], o in [low, high]."""

    def gap(v):
        d = centre + rotation @ v[:3] - v[3:]
        return float(d @ d), np.r_[2 * rotation.T @ d, -2 * d]

    start = np.r_[np.zeros(3), np.clip(centre, low, high)]
    bounds = list(zip(-half, half, strict=True)) + list(zip(low, high, strict=True))
    found = minimize(gap, start, jac=True, method="L-BFGS-B", bounds=bounds, tol=1e-14)
    return math.sqrt(max(found.fun, 0.0))


def _box_to_segment(centre, rotation, half, a, b) -> float:
    """min |c + R y − (a + t (b − a))| over y in the box, t in [0, 1]."""
    span = b - a

    def gap(v):
        d = centre + rotation @ v[:3] - a - v[3] * span
        return float(d @ d), np.r_[2 * rotation.T @ d, -2 * d @ span]

    bounds = [*zip(-half, half, strict=True), (0.0, 1.0)]
    found = minimize(gap, np.r_[np.zeros(3), 0.5], jac=True, method="L-BFGS-B", bounds=bounds)
    return math.sqrt(max(found.fun, 0.0))


def _segment_to_box(a, b, low, high) -> float:
    span = b - a

    def gap(v):
        d = a + v[0] * span - v[1:]
        return float(d @ d), np.r_[2 * d @ span, -2 * d]

    bounds = [(0.0, 1.0), *zip(low, high, strict=True)]
    start = np.r_[0.5, np.clip(0.5 * (a + b), low, high)]
    found = minimize(gap, start, jac=True, method="L-BFGS-B", bounds=bounds, tol=1e-14)
    return math.sqrt(max(found.fun, 0.0))


def _segment_to_segment(a, b, c, d) -> float:
    u, v = b - a, d - c

    def gap(w):
        r = a + w[0] * u - c - w[1] * v
        return float(r @ r), np.array([2 * r @ u, -2 * r @ v])

    found = minimize(gap, [0.5, 0.5], jac=True, method="L-BFGS-B", bounds=[(0, 1), (0, 1)])
    return math.sqrt(max(found.fun, 0.0))


def test_every_sample_keeps_every_clearance_by_the_test_s_own_distances(around) -> None:
    """The pallet's box (1.2 × 0.8 × 1.0 m about its centre of mass, the load frame's axes)
    and the boom and jib (capsules of 0.15 m from their joint to the next) against the
    stack, the post and the ground, at every sample of the confirmed motion: each at least
    its clearance (those a bound shows far enough are not minimised)."""
    case, run = around
    assert run.feasible and run.improved, run.reason
    origins, rotations, joints = _poses(case, run)
    half = 0.5 * np.array(case.params.load.box_m)
    reach = float(np.linalg.norm(half))
    stack_low, stack_high = np.array([4.3, -1.5, 0.5]), np.array([5.3, -0.6, 1.2])
    post_a, post_b, post_r = np.array([3.0, 2.6, -2.0]), np.array([3.0, 2.6, 4.0]), 0.25
    names = case.plant.chain.joint_names
    links = [(names.index("boom"), names.index("jib")), (names.index("jib"), names.index("level"))]
    least = math.inf
    for i in range(len(origins)):
        c, rotation = origins[i], rotations[i]
        # Ground: the box's lowest corner.
        corners = np.array(
            [c + rotation @ (half * (2 * np.array(s) - 1)) for s in np.ndindex(2, 2, 2)]
        )
        assert corners[:, 2].min() + 1.6 >= CLEARANCE["ground"] - 1e-9
        # The stack: a bound first (the centre's distance less the box's half diagonal).
        bound = np.linalg.norm(c - np.clip(c, stack_low, stack_high)) - reach
        if bound < CLEARANCE["stack"] + 0.01:
            distance = _box_to_box(c, rotation, half, stack_low, stack_high)
            least = min(least, distance)
            assert distance >= CLEARANCE["stack"] - 1e-6, (i, distance)
        # The post: the capsule around its axis.
        horizontal = math.hypot(c[0] - 3.0, c[1] - 2.6) - reach - post_r
        if horizontal < CLEARANCE["post"] + 0.01:
            distance = _box_to_segment(c, rotation, half, post_a, post_b) - post_r
            assert distance >= CLEARANCE["post"] - 1e-6, (i, distance)
        # The links.
        for start, end in links:
            a, b = joints[i, start], joints[i, end]
            assert min(a[2], b[2]) - 0.15 + 1.6 >= CLEARANCE["ground"] - 1e-9
            mid = 0.5 * (a + b)
            length = float(np.linalg.norm(b - a))
            if np.linalg.norm(mid - np.clip(mid, stack_low, stack_high)) - length / 2 < 0.3:
                assert _segment_to_box(a, b, stack_low, stack_high) - 0.15 >= 0.05 - 1e-6
            if math.hypot(mid[0] - 3.0, mid[1] - 2.6) - length / 2 - post_r < 0.3:
                assert _segment_to_segment(a, b, post_a, post_b) - 0.15 - post_r >= 0.05 - 1e-6
    doc = run.to_dict()
    assert doc["clearance_m"] is not None and doc["clearance_m"] >= 0.05 - 1e-6
    assert doc["verdict"]["feasible"] is True
    assert least < math.inf  # the stack was passed near: the check above did minimise


def test_the_plan_around_is_feasible_at_instants_of_its_own(around) -> None:
    case, run = around
    trajectory = run.trajectory_at(case.task.sample_rate_hz)
    assert api.evaluate(case.plant, case.params, trajectory).verdict.feasible


# --- a task without a load ------------------------------------------------------------------


def test_without_a_load_the_load_link_point_is_kept_clear() -> None:
    """The path points are then the load link's point's: a post where that point passes
    between S and M is met by check, and the plan goes round it: every sample of its motion
    outside the post by the test's own point-to-box distance (Pinocchio's positions)."""

    def without_load(task: dict) -> None:
        del task["load"]
        # The same joint motion as with the pallet: its points 0.9 m higher (its centre of
        # mass hangs 0.9 m below the rotator).
        for point in task["path"]:
            x, y, z = point["position"]
            point["position"] = [x, y, f"{float(z.split()[0]) + 0.9:.3f} m"]

    bare = _example(edit_task=without_load)
    assert bare.params.load is None
    passing = api.check(bare, 10.0).load_position
    x, y, _ = passing[len(passing) // 5]  # at 2 s, half way from S to M
    low, high = np.array([x - 0.2, y - 0.2, -5.0]), np.array([x + 0.2, y + 0.2, 6.0])

    def with_post(task: dict) -> None:
        without_load(task)
        box = {"min": [f"{v:.4f} m" for v in low], "max": [f"{v:.4f} m" for v in high]}
        task["obstacles"] = [{"name": "post", "box": box}]

    case = _example(edit_task=with_post)
    checked = api.check(case, 10.0)
    assert {(v.limit, v.component) for v in checked.verdict.violations} == {
        ("obstacle", "post/load point")
    }
    # The example's links have no collision radius: the verdict says what was not checked.
    assert any("no link has a collision radius" in note for note in checked.verdict.notes)
    guarded = _example(_with_collisions, _with_obstacles)
    assert guarded.params.obstacles and guarded.plant.collisions
    assert not any("collision radius" in n for n in api.check(guarded, 10.0).verdict.notes)
    run = api.plan(case)
    assert run.feasible, run.reason
    origins = _load_link_points(case, run)
    outside = np.linalg.norm(origins - np.clip(origins, low, high), axis=1)
    assert np.min(outside) > 0.0


def _load_link_points(case: Case, run: PlanRun) -> np.ndarray:
    """(N, 3) the load link's point (the origin of the load frame without a load)."""
    origins, _, _ = _poses(case, run)
    return origins


def test_a_plan_of_more_path_points_than_it_takes_is_refused() -> None:
    import dataclasses

    from hydrotraj.api import MAX_PLAN_POINTS
    from hydrotraj.errors import InputError

    case = _example()
    count = MAX_PLAN_POINTS + 1
    middle = case.task.targets[1]
    targets = (
        case.task.targets[0],
        *(dataclasses.replace(middle, name=f"P{i}") for i in range(count - 2)),
        case.task.targets[-1],
    )
    task = dataclasses.replace(
        case.task, targets=targets, fractions=tuple(np.linspace(0.0, 1.0, count))
    )
    with pytest.raises(InputError) as caught:
        api.plan(dataclasses.replace(case, task=task))
    assert caught.value.field == "path"
    assert f"{count} path points; plan takes at most {MAX_PLAN_POINTS}" in caught.value.problem
