"""The whole check, stage after stage: IK -> trajectory -> dynamics -> hydraulics -> verdict.

``prepare`` does the work that does not depend on the duration (model with load, IK at the
path points) once; ``evaluate`` runs one duration. Both are thin over the stage modules.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from functools import partial
from pathlib import Path

import numpy as np

from hydrotraj import config
from hydrotraj.config import TaskSpec
from hydrotraj.dynamics import Dynamics, DynamicsResult, inverse_dynamics
from hydrotraj.errors import InputError
from hydrotraj.feasibility import (
    GEOMETRIC_LIMITS,
    ForceLimit,
    LimitSeries,
    PressureModel,
    PumpLimit,
    Verdict,
    Violation,
    judge,
    shortest_scale,
)
from hydrotraj.hydraulics import (
    ActuatorDemand,
    Motor,
    PumpDemand,
    actuator_demand,
    cylinder_pressure,
    motor_pressure,
    pump_demand,
)
from hydrotraj.kinematics import Target, UnreachableError, branch_signs, load_pose, solve_path
from hydrotraj.machine import Machine, example_machine, load_machine
from hydrotraj.model import LoadedModel, attach_load
from hydrotraj.trajectory import (
    MIN_SAMPLES_PER_SEGMENT,
    Trajectory,
    plan,
    segment_sample_counts,
)


@dataclass(frozen=True)
class Case:
    """A machine and a task, prepared: the loaded model and the IK waypoints (P, n_ind)."""

    machine: Machine
    task: TaskSpec
    task_source: str
    loaded: LoadedModel
    dynamics: Dynamics
    waypoints: np.ndarray

    def knots(self, duration_s: float) -> np.ndarray:
        """(P,) path-point instants (s) for a total duration."""
        return self.task.timing.point_fractions() * duration_s


def prepare(machine: Machine, task: TaskSpec, task_source: str = "<task>") -> Case:
    """Attach the load and solve the IK at every path point; unreachable points are bad input."""
    if not machine.actuators or not machine.pumps:
        raise InputError(
            machine.source,
            "actuators" if not machine.actuators else "pumps",
            "a feasibility check needs the machine's hydraulics: an actuator for every "
            "independent joint and the pumps that feed them",
        )
    loaded = attach_load(machine.chain, task.load, machine.load_link)
    signs = branch_signs(machine, task.ik.branch, task_source)
    targets = [Target(p.name, np.asarray(p.position, dtype=float), p.yaw) for p in task.path]
    try:
        waypoints = solve_path(machine, loaded, targets, signs)
    except UnreachableError as err:
        index = [p.name for p in task.path].index(err.point)
        raise InputError(task_source, f"path[{index}]", str(err)) from None
    return Case(machine, task, task_source, loaded, Dynamics(loaded), waypoints)


def with_profile(case: Case, profile: str) -> Case:
    """The same case with another trajectory profile (the IK waypoints do not change)."""
    trajectory = case.task.trajectory.model_copy(update={"profile": profile})
    return dataclasses.replace(case, task=case.task.model_copy(update={"trajectory": trajectory}))


def load_case(machine_path: str | Path | None, task_path: str | Path | None) -> Case:
    """Read both files (None: the built-in example) and prepare the case."""
    machine = example_machine() if machine_path is None else load_machine(machine_path)
    if task_path is None:
        source = "example task.yaml"
        task = config.task_from_dict(
            config.parse_yaml(config.example_text("task.yaml"), source), source
        )
    else:
        source = str(task_path)
        task = config.load_task_spec(task_path)
    return prepare(machine, task, source)


@dataclass(frozen=True)
class RunResult:
    """Everything computed for one duration: series (N samples) and the verdict.

    Attributes:
        trajectory: independent coordinates t (N,), q/qd/qdd (N, n_ind).
        q, qd, qdd: (N, nq) all joints, coupled ones filled in.
        dynamics: torques, drives, wrenches.
        actuators / pumps: demand series by name.
        load_position: (N, 3) load centre of mass in the base frame (m).
    """

    case: Case
    duration_s: float
    trajectory: Trajectory
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    dynamics: DynamicsResult
    actuators: dict[str, ActuatorDemand]
    pumps: dict[str, PumpDemand]
    verdict: Verdict

    @property
    def t(self) -> np.ndarray:
        return self.trajectory.t

    def columns(self) -> dict[str, np.ndarray]:
        """Time series by column name, SI units (see README for the naming)."""
        return timeseries_columns(self)

    def to_pandas(self):  # -> pandas.DataFrame (pandas is imported only here)
        """The time series as a DataFrame, one row per sample."""
        import pandas as pd

        return pd.DataFrame(self.columns())


def evaluate(
    case: Case,
    duration_s: float,
    wrenches: bool = False,
    shortest: bool = True,
    t: np.ndarray | None = None,
) -> RunResult:
    """Run one duration.

    Args:
        wrenches: also compute the (N, nv, 6) joint reaction wrenches (costs ~4× the RNEA).
        shortest: also find the shortest feasible duration under uniform time scaling.
        t: (N,) sample instants overriding the task's sampling (e.g. to time-scale exactly).

    Raises:
        InputError: a duration whose segments are shorter than 1 ms, or that needs more than
            :data:`MAX_SAMPLES` samples at the task's rate.
    """
    machine, spec = case.machine, case.task.trajectory
    knots = case.knots(duration_s)
    check_sampling(case, duration_s, knots, t)
    traj = plan(
        case.waypoints,
        knots,
        spec.profile,
        spec.sample_rate,
        spec.blend_fraction,
        t,
    )
    coupling = machine.coupling
    q, qd, qdd = coupling.full(traj.q), coupling.full_rate(traj.qd), coupling.full_rate(traj.qdd)
    dyn = inverse_dynamics(case.dynamics, coupling, q, qd, qdd, wrenches=wrenches)
    actuators = {a.name: actuator_demand(a, traj.q, traj.qd, dyn.drive) for a in machine.actuators}
    pumps = {p.name: pump_demand(p, actuators) for p in machine.pumps}
    series = limit_series(machine, q, actuators, pumps)
    violations, margins = judge(duration_s, traj.t, series)
    violations = _with_poses(case, q, violations)
    shortest_s, reason = None, ""
    if any(v.limit in GEOMETRIC_LIMITS for v in violations):
        reason = "the path leaves a cylinder stroke, a length table or a joint limit, at any speed"
    elif shortest:
        k, reason = shortest_scale(*_scaling_limits(machine, traj.t, dyn, actuators))
        if not math.isinf(k):
            shortest_s, reason = confirmed_shortest(case, k * duration_s, reason)
    verdict = Verdict(duration_s, tuple(violations), tuple(margins), shortest_s, reason)
    return RunResult(case, duration_s, traj, q, qd, qdd, dyn, actuators, pumps, verdict)


def scale_bound(run: RunResult) -> tuple[float, str]:
    """Smallest time-scale factor k for which this run's samples, stretched by k, are feasible.

    Exact on these samples (uniform time scaling). A fresh check at k·T samples the path at
    other instants, which :func:`confirmed_shortest` accounts for.
    """
    return shortest_scale(*_scaling_limits(run.case.machine, run.t, run.dynamics, run.actuators))


def confirmed_shortest(case: Case, duration_s: float, reason: str) -> tuple[float | None, str]:
    """Stretch ``duration_s`` until a plain check at the task's sampling confirms it feasible.

    Between samples a peak can rise a little above what the samples showed (~1e-4 for the
    smooth profiles), so the duration a user would type is re-checked, and stretched by the
    worst ratio found, until it passes.
    """
    for _ in range(8):
        try:
            run = evaluate(case, duration_s, shortest=False)
        except InputError:
            return duration_s, f"{reason} (not re-checked: too many samples)"
        if run.verdict.feasible:
            return duration_s, reason
        worst = max(v.worst_ratio for v in run.verdict.violations)
        duration_s *= min(max(worst, 1 + 1e-6), 1.01)
    return None, f"{reason}; no stretched duration passed a re-check"


MAX_SAMPLES = 200_000
"""Samples one run may have: 100 000 take ~210 MB (340 MB with joint wrenches, for --out)."""

MIN_SEGMENT_S = 1e-3


def check_sampling(case: Case, duration_s: float, knots: np.ndarray, t: np.ndarray | None) -> None:
    """Refuse durations that are degenerate or would not fit in memory, naming the fields."""
    source = case.task_source
    shortest = float(np.min(np.diff(knots))) if np.all(np.isfinite(knots)) else math.nan
    if not shortest >= MIN_SEGMENT_S:
        raise InputError(
            source,
            "timing",
            f"a total duration of {duration_s:g} s leaves a segment of {shortest:.3g} s; "
            f"each segment needs at least {MIN_SEGMENT_S * 1e3:g} ms",
        )
    rate = case.task.trajectory.sample_rate
    counts = segment_sample_counts(knots, rate)
    count = len(t) if t is not None else float(np.sum(counts)) + 1
    if count > MAX_SAMPLES:
        at_minimum = t is None and np.all(counts <= MIN_SAMPLES_PER_SEGMENT)
        hint = "shorten the duration" if at_minimum else "lower the sample rate or the duration"
        raise InputError(
            source,
            "trajectory.sample_rate",
            f"{duration_s:g} s at {rate:g} Hz gives {count:,.0f} samples; at most "
            f"{MAX_SAMPLES:,} are supported ({hint})",
        )


def limit_series(
    machine: Machine,
    q: np.ndarray,
    actuators: dict[str, ActuatorDemand],
    pumps: dict[str, PumpDemand],
) -> list[LimitSeries]:
    """Every utilisation ratio (N,) that the verdict checks."""
    series = []
    for d in actuators.values():
        series.append(LimitSeries("actuator_pressure", d.name, d.joint, d.ratio))
        if d.stroke_ratio is not None:
            series.append(LimitSeries("stroke", d.name, d.joint, d.stroke_ratio))
        if d.table_ratio is not None:
            series.append(LimitSeries("table_range", d.name, d.joint, d.table_ratio))
    for p in pumps.values():
        series.append(LimitSeries("pump_flow", p.name, None, p.flow_ratio))
        series.append(LimitSeries("pump_pressure", p.name, None, p.pressure_ratio))
        if not np.all(np.isnan(p.power_ratio)):
            series.append(
                LimitSeries("pump_power", p.name, None, np.nan_to_num(p.power_ratio, nan=0.0))
            )
    chain = machine.chain
    for k, name in enumerate(chain.joint_names):
        lo, hi = chain.limits[k]
        if math.isfinite(lo) and math.isfinite(hi):
            series.append(
                LimitSeries(
                    "joint_limit", name, name, np.abs(q[:, k] - 0.5 * (lo + hi)) / (0.5 * (hi - lo))
                )
            )
    return series


def _with_poses(case: Case, q: np.ndarray, violations: list[Violation]) -> list[Violation]:
    if not violations:
        return violations
    samples = [v.sample for v in violations]
    positions, _ = load_pose(case.loaded, q[samples])
    names = case.machine.chain.joint_names
    return [
        dataclasses.replace(
            v,
            q_worst=dict(zip(names, map(float, q[v.sample]), strict=True)),
            load_position=tuple(map(float, p)),
        )
        for v, p in zip(violations, positions, strict=True)
    ]


def _scaling_limits(
    machine: Machine, t: np.ndarray, dyn: DynamicsResult, actuators: dict[str, ActuatorDemand]
) -> tuple[list[ForceLimit], list[PumpLimit]]:
    """Static/dynamic splits of every drive, for the shortest duration under time scaling."""
    forces, models = [], {}
    for act in machine.actuators:
        d = actuators[act.name]
        static, dynamic = (
            dyn.drive_static[:, act.column],
            dyn.drive[:, act.column] - dyn.drive_static[:, act.column],
        )
        forces.append(ForceLimit(act.name, static, dynamic, d.drive_min, d.drive_max, t))
        if isinstance(act, Motor):
            scale, to_pressure = np.ones_like(static), partial(motor_pressure, act)
        else:
            with np.errstate(divide="ignore"):
                scale = 1.0 / (d.lever * act.size.count)
            to_pressure = partial(cylinder_pressure, act.size)
        models[act.name] = PressureModel(static, dynamic, scale, to_pressure)
    pumps = [
        PumpLimit(
            component=p.name,
            flow=np.sum([actuators[a].flow for a in p.feeds], axis=0),
            max_flow=p.max_flow_m3s,
            relief_pa=p.p_relief_pa,
            max_power=p.max_power_w,
            eta_total=p.eta_total,
            margin_pa=p.load_sensing_margin_pa,
            actuators=tuple(models[a] for a in p.feeds),
        )
        for p in machine.pumps
    ]
    return forces, pumps


def timeseries_columns(run: RunResult) -> dict[str, np.ndarray]:
    """Columns of ``timeseries.csv``: t, q/qd/qdd/tau/tau_static per joint, drives, wrenches,
    per actuator length/lever/force/pressure/flow/ratio, per pump flow/pressure/power (SI)."""
    machine = run.case.machine
    names = machine.chain.joint_names
    cols: dict[str, np.ndarray] = {"t": run.t}
    for prefix, values in (
        ("q", run.q),
        ("qd", run.qd),
        ("qdd", run.qdd),
        ("tau", run.dynamics.tau),
        ("tau_static", run.dynamics.tau_static),
    ):
        for k, name in enumerate(names):
            cols[f"{prefix}.{name}"] = values[:, k]
    for prefix, values in (
        ("drive", run.dynamics.drive),
        ("drive_static", run.dynamics.drive_static),
    ):
        for j, name in enumerate(machine.independent_names):
            cols[f"{prefix}.{name}"] = values[:, j]
    if run.dynamics.wrenches is not None:
        for k, name in enumerate(names):
            for c, part in enumerate(("fx", "fy", "fz", "mx", "my", "mz")):
                cols[f"wrench.{name}.{part}"] = run.dynamics.wrenches[:, k, c]
    for a in run.actuators.values():
        for part in ("length", "lever", "force"):
            value = getattr(a, part)
            if value is not None:
                cols[f"{part}.{a.name}"] = value
        cols[f"pressure.{a.name}"] = a.pressure
        cols[f"flow.{a.name}"] = a.flow
        cols[f"ratio.{a.name}"] = a.ratio
    for p in run.pumps.values():
        cols[f"flow.{p.name}"] = p.flow
        cols[f"pressure.{p.name}"] = p.pressure
        cols[f"power.{p.name}"] = p.power
    return cols
