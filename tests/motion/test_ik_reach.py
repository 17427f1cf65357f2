"""Every reachable pose is solved: random joint configurations inside the limits and on the
branch, their forward kinematics given back as path points (position with the angles each
machine can set, and a telescopic stage's value beside them), must come back solved to the
IK's tolerance.

The expected poses come from Pinocchio's forward kinematics of the drawn configurations, not
from the IK; the seeds are fixed, so the same poses are drawn on every run.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from hydrotraj import load_case
from hydrotraj.motion.ik import TOLERANCE, branch_signs, load_poses, solve_point_with_note
from hydrotraj.motion.task import Target

DATA = Path(__file__).resolve().parents[1] / "data" / "machines"
EXAMPLES = Path(__file__).resolve().parents[2] / "src" / "hydrotraj" / "examples"
EXAMPLE = EXAMPLES / "loader_crane"

MACHINES = {
    "example crane (yaw)": (EXAMPLE / "machine.yaml", EXAMPLE / "task.yaml", ("yaw",)),
    "3 joints (position)": (DATA / "crane_3dof.yaml", DATA / "crane_3dof_task.yaml", ()),
    "tilt, 4 joints (pitch)": (DATA / "tilt_4dof.yaml", DATA / "tilt_4dof_task.yaml", ("pitch",)),
    "5 joints (yaw, pitch)": (
        DATA / "crane_5dof.yaml",
        DATA / "crane_5dof_task.yaml",
        ("yaw", "pitch"),
    ),
    "extension crane (yaw, the extension beside)": (
        EXAMPLES / "extension_crane" / "machine.yaml",
        EXAMPLES / "extension_crane" / "task.yaml",
        ("yaw", "extension"),
    ),
    "forestry crane (yaw, the extension beside)": (
        EXAMPLES / "forestry_crane" / "machine.yaml",
        EXAMPLES / "forestry_crane" / "task.yaml",
        ("yaw", "extension"),
    ),
}
POSES = 80


@pytest.mark.parametrize("name", list(MACHINES))
def test_every_reachable_pose_is_solved(name: str) -> None:
    machine, task, components = MACHINES[name]
    case = load_case(machine, task)
    plant = case.plant
    loaded = plant.loaded_model(case.params.load)
    signs = branch_signs(plant, case.task.branch)
    box = np.where(
        np.isfinite(plant.independent_limits), plant.independent_limits, [-math.pi, math.pi]
    )
    box[:, 1] = np.where(signs < 0, np.minimum(box[:, 1], 0.0), box[:, 1])
    box[:, 0] = np.where(signs > 0, np.maximum(box[:, 0], 0.0), box[:, 0])
    rng = np.random.default_rng(7)
    solved = 0
    for _ in range(POSES):
        q = box[:, 0] + (box[:, 1] - box[:, 0]) * rng.random(len(box))
        full = plant.coupling.full(q[None, :])[0]
        if np.any(full < plant.chain.limits[:, 0]) or np.any(full > plant.chain.limits[:, 1]):
            continue  # a coupled joint beyond its limits: not a reachable pose
        position, angles = load_poses(loaded, full[None, :])
        given = {c: float(angles[0, i]) for i, c in enumerate(("yaw", "pitch")) if c in components}
        # A joint named among the components is given beside the position (a stage).
        joints = tuple(
            (name, float(q[j]))
            for j, name in enumerate(plant.independent_names)
            if name in components
        )
        target = Target(
            "X",
            tuple(map(float, position[0])),
            given.get("yaw"),
            given.get("pitch"),
            joints or None,
        )
        solution = solve_point_with_note(plant, loaded, 0, target, signs)
        got_position, got_angles = load_poses(loaded, plant.coupling.full(solution.q_ind[None, :]))
        assert np.max(np.abs(got_position - position)) <= TOLERANCE
        for i, c in enumerate(("yaw", "pitch")):
            if c in components:
                error = math.remainder(got_angles[0, i] - angles[0, i], 2 * math.pi)
                assert abs(error) <= TOLERANCE
        solved += 1
    assert solved >= POSES // 2  # most draws are reachable poses, so the test tests


def test_a_pose_the_first_round_of_seeds_misses_is_still_solved() -> None:
    """tilt_4dof at slew 117.92°, boom 73.41°, jib −6.3°, tilt −25.56° (inside every limit,
    on the branch): the first 24 seeds all stop short of it (found in review), the wider
    search and the position-held approach reach it. Its pose comes from forward kinematics."""
    case = load_case(DATA / "tilt_4dof.yaml", DATA / "tilt_4dof_task.yaml")
    plant = case.plant
    loaded = plant.loaded_model(case.params.load)
    q = np.radians([117.92, 73.41, -6.3, -25.56])
    position, angles = load_poses(loaded, plant.coupling.full(q[None, :]))
    target = Target("B", tuple(map(float, position[0])), None, float(angles[0, 1]))
    signs = branch_signs(plant, case.task.branch)
    solution = solve_point_with_note(plant, loaded, 1, target, signs)
    got, got_angles = load_poses(loaded, plant.coupling.full(solution.q_ind[None, :]))
    assert np.max(np.abs(got - position)) <= TOLERANCE
    assert abs(got_angles[0, 1] - angles[0, 1]) <= TOLERANCE
