"""Batched forward kinematics against Pinocchio's, one configuration at a time.

Pinocchio's ``forwardKinematics`` and ``getFrameVelocity`` are the reference (an
implementation independent of the numpy composition under test); the load's path must also
pass through the task's path points, which come from the task file.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from hydrotraj import api
from hydrotraj.case import Case
from hydrotraj.physics.state import load_body_point
from hydrotraj.plant.kinematics import placements

DATA = Path(__file__).parents[1] / "data"
CASES = {
    "example": lambda: api.load_case(None, None),
    "four-bar (a tree of bracket joints)": lambda: api.load_case(
        DATA / "fourbar" / "machine.yaml", DATA / "fourbar" / "task.yaml"
    ),
    "prismatic mast": lambda: api.load_case(
        DATA / "machines" / "mast_2dof.yaml", DATA / "machines" / "mast_2dof_task.yaml"
    ),
    "URDF crane": lambda: api.load_case(DATA / "loader_crane_urdf.yaml", None),
}


def _random_configurations(case: Case, n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    chain = case.plant.chain
    low = np.where(np.isfinite(chain.limits[:, 0]), chain.limits[:, 0], -2.0)
    high = np.where(np.isfinite(chain.limits[:, 1]), chain.limits[:, 1], 2.0)
    return rng.uniform(low, high, size=(n, chain.nq))


@pytest.mark.parametrize("name", CASES)
def test_joint_frames_equal_pinocchio(name: str) -> None:
    case = CASES[name]()
    chain = case.plant.chain
    q = _random_configurations(case, 7, seed=3)
    frames = placements(case.plant.fixed_chain, q)
    data = chain.model.createData()
    for i, qi in enumerate(q):
        pin.forwardKinematics(chain.model, data, qi)
        for k in range(chain.nq):
            np.testing.assert_allclose(frames.origin[i, k], data.oMi[k + 1].translation, atol=1e-12)
            np.testing.assert_allclose(frames.rotation[i, k], data.oMi[k + 1].rotation, atol=1e-12)


@pytest.mark.parametrize("name", CASES)
def test_load_motion_equals_pinocchio_frame(name: str) -> None:
    case = CASES[name]()
    plant = case.plant
    q = _random_configurations(case, 6, seed=5)
    qd = np.random.default_rng(8).normal(size=q.shape)
    position, velocity = load_body_point(plant, case.params.load).motion(q, qd)
    loaded = plant.loaded_model(case.params.load)
    data = loaded.model.createData()
    for i in range(len(q)):
        pin.forwardKinematics(loaded.model, data, q[i], qd[i])
        placement = pin.updateFramePlacement(loaded.model, data, loaded.load_frame)
        frame_velocity = pin.getFrameVelocity(
            loaded.model, data, loaded.load_frame, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        )
        np.testing.assert_allclose(position[i], placement.translation, atol=1e-12)
        np.testing.assert_allclose(velocity[i], frame_velocity.linear, atol=1e-12)


def test_bracket_joints_do_not_carry_the_load() -> None:
    case = CASES["four-bar (a tree of bracket joints)"]()
    chain = case.plant.chain
    load_joint = chain.links[case.plant.load_link].joint
    carried = case.plant.fixed_chain.ancestors(load_joint)
    brackets = [k for k, n in enumerate(chain.joint_names) if n.endswith((".rocker", ".coupler"))]
    assert brackets and not set(brackets) & set(carried)
    assert carried == list(range(load_joint + 1))


def test_load_path_passes_the_task_points(example_case: Case) -> None:
    """At each path point's instant the load is where the task file puts it (IK tolerance)."""
    run = api.check(example_case, 10.0, shortest=False)
    task = example_case.task
    instants = run.trajectory.knots
    for target, instant in zip(task.targets, instants, strict=True):
        sample = int(np.argmin(np.abs(run.t - instant)))
        assert run.t[sample] == pytest.approx(instant, abs=1e-12)
        np.testing.assert_allclose(run.load_position[sample], target.position, atol=1e-6)
    assert run.load_speed[0] == pytest.approx(0.0, abs=1e-12)
    assert run.load_speed[-1] == pytest.approx(0.0, abs=1e-12)
    columns = run.columns()
    np.testing.assert_array_equal(columns["load.z"], run.load_position[:, 2])
    np.testing.assert_array_equal(columns["load.speed"], np.linalg.norm(run.load_velocity, axis=1))


def test_load_speed_is_the_derivative_of_its_path(example_case: Case) -> None:
    """Central differences of the sampled position agree with the computed speed."""
    run = api.check(example_case, 10.0, shortest=False)
    dt = np.diff(run.t)
    central = (run.load_position[2:] - run.load_position[:-2]) / (dt[1:] + dt[:-1])[:, None]
    scale = np.max(run.load_speed)
    np.testing.assert_allclose(central, run.load_velocity[1:-1], atol=2e-4 * scale)


def test_the_violations_load_point_is_on_the_load_path(example_case: Case) -> None:
    """The verdict places the load at a violation's worst instant with Pinocchio; the path
    from the batched kinematics passes there."""
    run = api.check(example_case, 6.0, shortest=False)
    assert run.verdict.violations
    for v in run.verdict.violations:
        np.testing.assert_allclose(v.load_position, run.load_position[v.sample], atol=1e-12)


def test_the_fixed_chain_cannot_be_changed(example_case: Case) -> None:
    """Every result of the plant shares these arrays: writing one is refused."""
    fixed = example_case.plant.fixed_chain
    for array in (fixed.rotation, fixed.translation, fixed.parent, fixed.axis, fixed.up):
        with pytest.raises(ValueError, match="read-only"):
            array[...] = 0
