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

from hydrotraj.errors import DomainError
from hydrotraj.limits import collect_limits
from hydrotraj.motion.ik import load_pose
from hydrotraj.motion.trajectory import SamplingError, Trajectory, TrajectoryError
from hydrotraj.physics.state import PlantState, demand_along
from hydrotraj.plant.params import LoadParams, Params, load_point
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
    planned = trajectory.load_com_m
    point = load_point(params.load)
    if planned is not None and tuple(planned) != point:
        raise TrajectoryError(
            "load_com_m",
            f"the trajectory was planned for the load's centre of mass at {list(planned)} m, "
            f"these parameters put it at {list(point)} m: its load would miss the path points; "
            "plan it again (case.replace(...).trajectory(T))",
        )
    plant.check(params)
    _check_memory(plant, len(trajectory.t), wrenches)
    state = demand_along(plant, params, trajectory, wrenches)
    _check_finite(state)
    limits = collect_limits(plant, state)
    violations, margins = judge(trajectory.t, limits)
    violations = _with_poses(plant, params.load, state.q, violations)
    notes = (*trajectory.notes, *_unchecked(plant), *_unguarded(plant, params))
    verdict = Verdict(trajectory.duration_s, tuple(violations), tuple(margins), notes=notes)
    return Result(state, limits, verdict, plant.layout)


def _unchecked(plant: Plant) -> list[str]:
    """What the verdict could not check for want of a pump."""
    if not plant.pumps:
        return ["the machine has no pumps: pump flow, pressure and power were not checked"]
    unfed = [a.name for a in plant.actuators if plant.pump_of(a.name) is None]
    if unfed:
        return [f"fed by no pump, so their flow was not checked: {', '.join(unfed)}"]
    return []


def _unguarded(plant: Plant, params: Params) -> list[str]:
    """What the obstacles were not checked against: the links without a collision radius."""
    if not params.obstacles or plant.collisions:
        return []
    body = "the load" if params.load is not None else "the load link's point"
    return [
        f"only {body} is kept clear of the obstacles: no link has a collision radius "
        "(collision: {radius} in the machine file), so the links were not checked"
    ]


class NumericalError(DomainError):
    """A computed series that is not finite: the inputs, though each in bounds, overflowed."""


def _check_finite(state: PlantState) -> None:
    """Joint forces and flows must be finite before they are judged. (A pressure may be
    infinite: a cylinder at a dead point, its lever arm through zero, is a real result.)"""
    dyn = state.dynamics
    series = {"joint forces": dyn.tau, "static joint forces": dyn.tau_static}
    series |= {f"flow of {name}": d.flow for name, d in state.actuators.items()}
    for what, values in series.items():
        if not np.all(np.isfinite(values)):
            raise NumericalError(
                "",
                f"the {what} are not finite along the trajectory: the machine's numbers "
                "overflow the computation (check masses, lengths and rates for a slip of unit)",
            )


MEMORY_BUDGET_BYTES = 2_000_000_000
"""Most memory one evaluation may need (its estimate, before it starts)."""


def memory_estimate(plant: Plant, samples: int, wrenches: bool) -> int:
    """Bytes an evaluation of ``samples`` samples needs at most (an upper bound).

    Counted in float64 per sample: the motion and joint forces (6 per joint), the independent
    joints' series (4 per joint), the actuators' (12 each) and pumps' (6 each) series, two per
    limit, the load point's position and velocity (6); with wrenches the companion model's
    batch (4 arrays of 7 coordinates a joint) and the wrenches (6 a joint). Calibrated on the
    example by benchmarks/bench_memory.py (it needs 870 B a sample, 1 620 B with wrenches,
    before the load's motion is asked for; this estimate gives 1 136 B and 2 496 B).
    """
    nq, n_ind = plant.chain.nq, len(plant.coupling.independent)
    limits = 3 * len(plant.actuators) + 3 * len(plant.pumps) + nq
    # 6: the load point's position and velocity, computed when a report asks for them.
    per_sample = 6 * nq + 4 * n_ind + 12 * len(plant.actuators) + 6 * len(plant.pumps) + 6
    per_sample += 2 * limits + (34 * nq if wrenches else 0)
    return 8 * per_sample * samples


def _check_memory(plant: Plant, samples: int, wrenches: bool) -> None:
    need = memory_estimate(plant, samples, wrenches)
    if need > MEMORY_BUDGET_BYTES:
        what = " (with joint wrenches, for --out)" if wrenches else ""
        raise SamplingError(
            "trajectory.sample_rate",
            f"{samples:,} samples of this machine{what} would need about {need / 1e6:,.0f} MB; "
            f"at most {MEMORY_BUDGET_BYTES / 1e6:,.0f} MB are used: lower the sample rate or "
            "the duration",
        )


def _with_poses(
    plant: Plant, load: LoadParams | None, q: np.ndarray, violations: list[Violation]
) -> list[Violation]:
    """The violations with the joints' and the load's positions at their worst instants."""
    if not violations:
        return violations
    samples = [v.sample for v in violations]
    # Pinocchio's one-at-a-time kinematics: for a few samples ~10x faster than the numpy
    # batch (plant/kinematics.py) that the load's whole path uses; the tests hold them equal.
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
