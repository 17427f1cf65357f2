"""The one pure evaluation: a plant at its parameters along a trajectory -> a Result.

``evaluate`` reads no file and knows no task: the plant says what the machine is, the
parameters its numbers, the trajectory its motion (from the task's profile, stretched
uniformly, time-optimal, or written by hand). Everything it needs is recomputed from those
three, so changing any of them can never leave a stale model behind; what is expensive and
depends on less (the model with the load attached, the IK) is memoised in the plant's
per-thread scratch on exactly what it depends on.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from hydrotraj.limits import collect_limits
from hydrotraj.motion.ik import load_pose
from hydrotraj.motion.trajectory import Trajectory, TrajectoryError
from hydrotraj.physics.state import demand_along
from hydrotraj.plant.params import LoadParams, Params
from hydrotraj.plant.plant import Plant
from hydrotraj.result import Result
from hydrotraj.verdict import Verdict, Violation, judge


def evaluate(
    plant: Plant, params: Params, trajectory: Trajectory, *, wrenches: bool = False
) -> Result:
    """Joint forces, hydraulic demand and the verdict of every limit along ``trajectory``.

    Args:
        wrenches: also compute the (N, nv, 6) joint reaction wrenches (about 4× the cost).

    The verdict's shortest duration is not computed here (see :mod:`hydrotraj.shortest`).

    Raises:
        ParameterError: parameters that do not fit the plant or break a rule.
        TrajectoryError: a trajectory for another number of joints.
    """
    if not isinstance(trajectory, Trajectory):
        found = type(trajectory).__name__
        raise TrajectoryError(
            "", f"expected a Trajectory (sample one, or use Trajectory.from_arrays), found {found}"
        )
    n_ind = len(plant.coupling.independent)
    if trajectory.n != n_ind:
        raise TrajectoryError("q", f"expected {n_ind} independent joints, found {trajectory.n}")
    plant.check(params)
    state = demand_along(plant, params, trajectory, wrenches)
    limits = collect_limits(plant, state)
    violations, margins = judge(trajectory.t, limits)
    violations = _with_poses(plant, params.load, state.q, violations)
    verdict = Verdict(trajectory.duration_s, tuple(violations), tuple(margins))
    return Result(state, limits, verdict, plant.layout)


def _with_poses(
    plant: Plant, load: LoadParams, q: np.ndarray, violations: list[Violation]
) -> list[Violation]:
    """The violations with the joints' and the load's positions at their worst instants."""
    if not violations:
        return violations
    samples = [v.sample for v in violations]
    positions, _ = load_pose(plant.loaded_model(load), q[samples])
    names = plant.chain.joint_names
    return [
        dataclasses.replace(
            v,
            q_worst=dict(zip(names, map(float, q[v.sample]), strict=True)),
            load_position=tuple(map(float, p)),
        )
        for v, p in zip(violations, positions, strict=True)
    ]
