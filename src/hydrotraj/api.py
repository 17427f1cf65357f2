"""The Python API: thin drivers over the one pure evaluation.

- :func:`load_case` reads a machine and a task file (or the built-in example) into a
  :class:`~hydrotraj.case.Case`: a plant, its parameters and a task;
  :func:`case_from_dicts` builds one from the same content given as Python dicts, with the
  same checks, and ``Case(plant, params, task)`` from the evaluation core's objects.
- :func:`evaluate` judges a plant at its parameters along any trajectory: the pure core.
- :func:`check` is the task's question for one duration: the task's profile over that
  duration, evaluated, with the shortest feasible duration under uniform time scaling.
- :func:`optimize`, :func:`free_timing`, :func:`least_energy`, :func:`size`,
  :func:`scan_durations`: the other questions; :func:`write_found_task` and
  :func:`write_proposed_machine` write back what they found, checked before it is written.

Stage errors (an unreachable path point, a duration that cannot be sampled, a parameter
that breaks a rule) become an :class:`~hydrotraj.errors.InputError` naming the file and the
field here, at the edge.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from numbers import Real
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from hydrotraj.case import Case
from hydrotraj.errors import DomainError, InputError
from hydrotraj.evaluation import NumericalError, evaluate
from hydrotraj.files.build import case_from_dicts, file_field, load_case
from hydrotraj.motion.ik import PathPointError
from hydrotraj.motion.timelaw import UniformTimeLaw
from hydrotraj.motion.trajectory import SamplingError, Trajectory, TrajectoryError
from hydrotraj.plant.linkage import LinkageError
from hydrotraj.plant.params import ParameterError
from hydrotraj.result import Result
from hydrotraj.shortest import check_path
from hydrotraj.text import shown

if TYPE_CHECKING:
    from hydrotraj.durations import DurationScan
    from hydrotraj.loadchart import LoadChart
    from hydrotraj.optimal.energy import LeastEnergy
    from hydrotraj.optimal.free_timing import FreeTiming
    from hydrotraj.optimal.run import OptimalRun
    from hydrotraj.plan.run import PlanRun
    from hydrotraj.sizing import Sizing
    from hydrotraj.verdict import Verdict

__all__ = [
    "Case",
    "Result",
    "case_from_dicts",
    "check",
    "check_motion",
    "evaluate",
    "free_timing",
    "least_energy",
    "load_case",
    "load_motion",
    "loadchart",
    "optimize",
    "plan",
    "scan_durations",
    "size",
    "write_found_task",
    "write_proposed_machine",
]


@contextmanager
def input_errors(case: Case) -> Iterator[None]:
    """Turn a stage's error into an InputError naming the case's file and field."""
    try:
        yield
    except (ParameterError, LinkageError) as err:
        source, field = file_field(case.plant, err.field, case.machine_source, case.task_source)
        raise InputError(source, field, err.problem) from None
    except (PathPointError, SamplingError) as err:
        raise InputError.from_domain(case.task_source, err) from None
    except TrajectoryError as err:
        raise InputError.from_domain("trajectory", err) from None
    except NumericalError as err:
        raise InputError.from_domain(case.machine_source, err) from None
    except DomainError as err:  # e.g. ik.branch naming no independent joint
        raise InputError.from_domain(case.task_source, err) from None


def check_duration(duration_s: object, source: str = "duration_s") -> float:
    """A total duration as a positive finite float, or an InputError saying what it is."""
    if isinstance(duration_s, bool) or not isinstance(duration_s, Real):
        raise InputError(
            source, "", f"expected a duration in seconds (a real number), found {duration_s!r:.40}"
        )
    value = float(duration_s)
    if not (math.isfinite(value) and value > 0):
        raise InputError(source, "", f"expected a positive finite duration, found {value!r}")
    return value


def check(
    case: Case, duration_s: float, *, wrenches: bool = False, shortest: bool = True
) -> Result:
    """The task over ``duration_s``: its profile, evaluated, and the shortest duration.

    Args:
        wrenches: also compute the (N, nv, 6) joint reaction wrenches (about 4× the cost).
        shortest: also find the shortest feasible duration of this path and profile under
            uniform time scaling, confirmed by a fresh check at the task's sampling.

    Returns:
        The run's :class:`~hydrotraj.result.Result`. Its ``verdict.shortest_duration_s`` is
        None (see :class:`~hydrotraj.verdict.Verdict`) with ``shortest=False`` (and
        ``shortest_reason`` empty), or, with ``verdict.shortest_reason`` saying why, when no
        duration is feasible (the path leaves a stroke, a length table or a joint's range;
        an actuator or pump overloaded even at rest), when nothing depends on the speed (a
        path that does not move), or when no stretched duration passed the re-check.

    Raises:
        InputError: an unreachable path point, a duration that cannot be sampled, parameters
            that break a rule; naming the file and the field.
    """
    duration_s = check_duration(duration_s)
    if not case.plant.actuators:
        raise InputError(
            case.machine_source,
            "actuators",
            "a feasibility check needs the machine's actuators: one for every independent joint",
        )
    with input_errors(case):
        return check_path(
            case.plant,
            case.params,
            case.path(),
            UniformTimeLaw(duration_s),
            case.task.sample_rate_hz,
            shortest=shortest,
            wrenches=wrenches,
        )


def scan_durations(
    case: Case,
    durations_s: Sequence[float],
    *,
    around: bool = False,
    checked: Verdict | None = None,
) -> DurationScan:
    """Each limit's worst ratio at the durations asked: the task's profile uniformly
    time-scaled to each, evaluated at the task's sampling.

    Which durations are evaluated (``scan.durations_s``, increasing):

    - by default exactly those asked, each once (``[8, 10, 12, 14]`` gives four);
    - with ``around=True`` (the report's figure of the limits against the duration) also
      :data:`~hydrotraj.durations.SCAN_POINTS` (40) evenly spaced ones from 15 % below the
      shortest of those asked and of the shortest feasible duration to 15 % above the
      longest, and the shortest feasible duration itself: at most 40 + D + 1.

    Durations whose sampling would exceed the trajectory's sample bound are left out.

    Args:
        checked: a :func:`check` verdict of the case, whose shortest feasible duration is
            used (None: the first duration is checked for it); ``scan.shortest_s``.

    Raises:
        InputError: as :func:`check`; no duration given.
    """
    from hydrotraj import durations

    if len(durations_s) == 0:
        raise InputError("durations_s", "", "expected at least one duration")
    asked = [check_duration(d) for d in durations_s]
    verdict = check(case, asked[0]).verdict if checked is None else checked
    with input_errors(case):
        return durations.scan_durations(
            case.plant,
            case.params,
            case.path(),
            case.task.sample_rate_hz,
            asked,
            verdict.shortest_duration_s,
            verdict.shortest_reason,
            around=around,
        )


def optimize(
    case: Case, duration_s: float | None = None, *, limit_curve: bool = False
) -> OptimalRun:
    """The task's path traversed as fast as every limit allows, confirmed by a dense
    re-check, beside the task's own profile at ``duration_s`` (default: the task's first
    duration) and its uniformly scaled shortest duration. ``limit_curve``: also compute the
    limit curve of the path speed (for the figure).

    Raises:
        InputError: as :func:`check`.
    """
    from hydrotraj.optimal.run import optimize_path

    uniform = check(case, case.task.durations_s[0] if duration_s is None else duration_s)
    with input_errors(case):
        return optimize_path(
            case.plant,
            case.params,
            case.path(),
            uniform,
            case.task.sample_rate_hz,
            limit_curve=limit_curve,
        )


def least_energy(case: Case, duration_s: float) -> LeastEnergy:
    """The least-energy traversal of the task's path in ``duration_s`` (the pumps' shaft
    energy; :mod:`hydrotraj.optimal.energy`), confirmed by the verdict, with the energy of
    the time-optimal traversal and of the task's own profile at ``duration_s`` beside it
    (``comparison``, J; None where that motion is not feasible).

    Raises:
        InputError: as :func:`check`; a machine without pumps (no energy to least).
    """
    import dataclasses as _dataclasses

    from hydrotraj.optimal import energy
    from hydrotraj.optimal.run import optimize_path

    duration_s = check_duration(duration_s)
    if not case.plant.pumps:
        raise InputError(
            case.machine_source, "pumps", "the energy objective needs the pumps that supply it"
        )
    uniform = check(case, duration_s)
    with input_errors(case):
        found = energy.least_energy(
            case.plant, case.params, case.path(), duration_s, case.task.sample_rate_hz
        )
        fastest = optimize_path(
            case.plant, case.params, case.path(), uniform, case.task.sample_rate_hz
        )
    comparison = {
        "time_optimal": None if fastest.duration_s is None else fastest.result.energy.shaft_j,
        "task_profile": uniform.energy.shaft_j if uniform.verdict.feasible else None,
    }
    return _dataclasses.replace(found, comparison=comparison)


def free_timing(case: Case, *, limit_curve: bool = False) -> FreeTiming:
    """Search the task's via fractions for the shortest uniformly scaled duration of its
    profile and for the shortest time-optimal traversal, both confirmed; with the task's own
    timing to compare.

    Raises:
        InputError: as :func:`check`.
    """
    from hydrotraj.optimal import free_timing as search

    uniform = check(case, case.task.durations_s[0])
    with input_errors(case):
        return search.free_timing(
            case.plant,
            case.params,
            case.path(),
            uniform,
            case.task.sample_rate_hz,
            limit_curve,
        )


def size(
    case: Case,
    duration_s: float,
    *,
    iso_bores: bool = False,
    margin: float = 0.0,
    both_ways: bool = True,
) -> Sizing:
    """What would make the task's profile feasible over ``duration_s``: per violation the
    parameter value that removes it, one combined proposal (verified), and what the machine
    as it is can do (the largest load in that time, the shortest duration of the task's load).

    Args:
        iso_bores: proposed bores rounded up to the next ISO 3320 size.
        margin: size for a worst ratio of 1 − margin (0.1: every pressure, flow and power
            at 90 % of its capacity at most); from 0 to 0.5.
        both_ways: where a pump's flow is over its target, the actuators it feeds get their
            exact size within the pressures, smaller where those leave room (less flow);
            False: sizes only grow.

    Raises:
        InputError: as :func:`check`; a target no size of pump, cylinder or motor reaches
            (field ``--duration``).
    """
    from hydrotraj import sizing
    from hydrotraj.optimal.run import optimize_path

    if isinstance(margin, bool) or not isinstance(margin, Real) or not 0 <= margin <= 0.5:
        raise InputError("command line", "--margin", f"expected 0 % to 50 %, found {margin!r:.40}")
    run = check(case, duration_s)
    plant, params = case.plant, case.params
    with input_errors(case):
        needs, unresolved = sizing.needs_of(params, run, margin)
        trajectory = run.trajectory
        proposal = None
        if sizing.over_target(run, margin):
            try:
                proposal = sizing.combined_proposal(
                    plant, params, trajectory, iso_bores, float(margin), both_ways
                )
            except sizing.SizingError as err:
                raise InputError("command line", err.field, err.problem) from None
        largest, reason = (None, "the task has no load")
        if params.load is not None:
            largest, reason = sizing.largest_load(plant, params, trajectory)
        optimal = optimize_path(plant, params, case.path(), run, case.task.sample_rate_hz)
    return sizing.Sizing(
        duration_s,
        run,
        tuple(needs),
        proposal,
        largest,
        reason,
        None if params.load is None else params.load.mass_kg,
        run.verdict.shortest_duration_s,
        optimal.duration_s,
        iso_bores,
        tuple(unresolved),
        float(margin),
        both_ways,
    )


def loadchart(
    machine: Case | str | Path,
    task: str | Path | None = None,
    *,
    dynamic_factor: float = 1.0,
    step_m: float = 0.5,
) -> LoadChart:
    """The load chart of a machine: over its reach (a grid of outreach × height, ``step_m``
    apart; per extension state for a crane with telescopic stages) the largest load it holds
    at rest with every actuator within its relief and its pump's, every stroke and range
    kept; the limiting actuator at each position; the rated lifting moment. The capacities
    are divided by ``dynamic_factor`` (≥ 1). See :mod:`hydrotraj.loadchart`.

    Args:
        machine: a case (its load and ``ik.branch``), or a machine file; with a machine file,
            ``task`` is the task file whose load and branch the chart is for (None: a point
            load at the load link's origin, no branch).

    Raises:
        InputError: a file, a step or a factor that is not what is expected.
    """
    from hydrotraj.files.build import load_machine
    from hydrotraj.loadchart import ChartError, load_chart

    if isinstance(machine, Case):
        case: Case | None = machine
    elif task is not None:
        case = load_case(machine, task)
    else:
        case = None
    if case is not None:
        plant, params, branch = case.plant, case.params, case.task.branch
        sources, inputs = (case.machine_source, case.task_source), case.inputs
    else:
        plant, params, inputs = load_machine(machine)
        branch, sources = (), (str(machine), None)
    for name, value in (("--dynamic-factor", dynamic_factor), ("--step", step_m)):
        if isinstance(value, bool) or not isinstance(value, Real):
            raise InputError("command line", name, f"expected a number, found {value!r:.40}")
    try:
        chart = load_chart(
            plant, params, branch, step_m=float(step_m), dynamic_factor=float(dynamic_factor)
        )
    except ChartError as err:
        source = "command line" if err.field.startswith("--") else sources[0]
        raise InputError(source, err.field, err.problem) from None
    except DomainError as err:  # ik.branch naming no independent joint
        raise InputError.from_domain(sources[1] or sources[0], err) from None
    return dataclasses.replace(
        chart, machine_source=sources[0], task_source=sources[1], inputs=tuple(inputs)
    )


@dataclass(frozen=True)
class WrittenFile:
    """A file hydrotraj wrote: where, and what it changed (``"via points at [0.603],
    5.78 s"``)."""

    path: Path
    summary: str


def _source_file(case: Case, role: str) -> Path | None:
    """The file ``role`` (``machine``, ``task``) of the case was read from; None for the
    built-in example's."""
    from hydrotraj.files.provenance import EXAMPLE_PREFIX

    for read in case.inputs:
        if read.role == role and not read.path.startswith(EXAMPLE_PREFIX):
            return Path(read.path)
    return None


def confirmed_task_duration(case: Case, fractions: Sequence[float], duration_s: float) -> float:
    """The shortest duration of the case's profile with the via ``fractions`` as written,
    rounded up to 0.01 s and checked FEASIBLE at that duration (stretched to the check's own
    shortest duration where the rounding made it short).

    Raises:
        InputError: no such duration passed its check (field ``--write-task``).
    """
    task = dataclasses.replace(case.task, fractions=tuple(fractions))
    edited = dataclasses.replace(case, task=task)
    duration = math.ceil(duration_s * 100 - 1e-9) / 100
    for _ in range(3):
        run = check(edited, duration)
        if run.verdict.feasible:
            return duration
        if run.verdict.shortest_duration_s is None:
            break
        duration = math.ceil(run.verdict.shortest_duration_s * 100 - 1e-9) / 100
    raise InputError(
        "command line", "--write-task", "the timing found did not pass its check once written"
    )


def write_found_task(
    case: Case, found: FreeTiming, target: str | Path, *, force: bool = False
) -> WrittenFile:
    """Write the case's task file with timing (a) of :func:`free_timing`: its via fractions
    (rounded to 1e-4) and its shortest duration (rounded up to 0.01 s), checked FEASIBLE at
    that duration before it is written, so that ``check`` on the file says FEASIBLE.

    The task file's other fields are kept (its comments are not: a header says what was
    changed); written to a temporary file renamed over ``target``.

    Raises:
        InputError: ``target`` exists (without ``force``) or cannot be written; no timing of
            the task's profile works.
    """
    from hydrotraj import __version__
    from hydrotraj.files.writing import edited_text, original_text, write_new_file

    target = Path(target)
    timing = found.uniform
    if timing.duration_s is None:
        raise InputError(
            str(target), "--write-task", f"no timing of the task's profile works: {timing.reason}"
        )
    fractions = [round(float(f), 4) for f in timing.fractions]
    duration = confirmed_task_duration(case, fractions, timing.duration_s)
    source = _source_file(case, "task")
    text, base = original_text(source, "task.yaml")
    header = (
        f"Written by hydrotraj {__version__} optimize --free-timing from "
        f"{source if source is not None else 'the built-in example'}:\n"
        f"timing.fractions {fractions} (was {list(found.task.fractions)}), the shortest "
        f"{case.task.profile} duration {duration:.2f} s (set by {timing.reason})."
    )
    edits = {
        "timing": {"fractions": fractions, "durations": [f"{duration:.2f} s"]},
        "trajectory.profile": case.task.profile,
    }
    where = str(source) if source is not None else "task.yaml"
    write_new_file(
        target, edited_text(text, where, edits, header, base, target), "--write-task", force
    )
    return WrittenFile(target, f"via points at {fractions[1:-1]}, {duration:.2f} s")


def write_proposed_machine(
    case: Case, sizing: Sizing, target: str | Path, *, force: bool = False
) -> WrittenFile:
    """Write the case's machine file with the combined proposal of :func:`size`, after
    checking that the written file, read back with the case's task, is FEASIBLE at the
    target duration.

    Raises:
        InputError: ``target`` exists (without ``force``) or cannot be written; there is no
            proposal (FEASIBLE already, or not a matter of size); the written machine did
            not pass its check.
    """
    from hydrotraj import __version__
    from hydrotraj.files.build import case_from_specs, example_task_spec, load_task_spec
    from hydrotraj.files.reading import parse_yaml
    from hydrotraj.files.schema import machine_from_dict
    from hydrotraj.files.writing import edited_text, original_text, write_new_file

    target = Path(target)
    if sizing.proposal is None:
        problem = (
            f"no machine to write: not a matter of size: {'; '.join(sizing.unresolved)}"
            if sizing.unresolved
            else f"nothing to change: FEASIBLE at {sizing.duration_s:g} s"
        )
        raise InputError(str(target), "--write-machine", problem)
    machine, task = _source_file(case, "machine"), _source_file(case, "task")
    machine_name = str(machine) if machine is not None else "machine.yaml"
    task_name = str(task) if task is not None else "task.yaml"
    edits = {
        file_field(case.plant, path, machine_name, task_name)[1]: value
        for path, value in sizing.proposal.changes.items()
    }
    text, base = original_text(machine, "machine.yaml")
    changed = ", ".join(f"{path} = {value}" for path, value in sizing.proposal.changes.items())
    origin = machine if machine is not None else "the built-in example"
    header = (
        f"Written by hydrotraj {__version__} size --duration {sizing.duration_s:g}s from "
        f"{origin}:\n{changed}."
    )
    edited = edited_text(text, machine_name, edits, header, base, target)
    spec = machine_from_dict(parse_yaml(edited, str(target)), str(target))
    task_spec = example_task_spec() if task is None else load_task_spec(task)
    written = case_from_specs(spec, task_spec, str(target), task_name, target.resolve().parent)
    if case.task.profile != written.task.profile:
        written = written.with_profile(case.task.profile)
    from hydrotraj.sizing import over_target

    checked = check(written, sizing.duration_s, shortest=False)
    if not checked.verdict.feasible or over_target(checked, sizing.margin):
        raise InputError(
            str(target), "--write-machine", "the written machine did not pass its check"
        )
    write_new_file(target, edited, "--write-machine", force)
    return WrittenFile(target, changed)


def load_motion(case: Case, path: str | Path) -> tuple[Case, Trajectory]:
    """A motion made elsewhere, from a CSV file (``t``, ``q.<joint>``, optionally
    ``qd.``/``qdd.``; see :mod:`hydrotraj.files.motion_csv`), for the case's machine; and the
    case with the file among its inputs (so that reports name it and its hash).

    Raises:
        InputError: the file, a column or a row that is not what was expected.
    """
    from hydrotraj.files.motion_csv import read_motion_csv
    from hydrotraj.motion.given import given_trajectory

    given = read_motion_csv(path, case.plant)
    try:
        motion = given_trajectory(
            given.t, given.q, given.qd, given.qdd, case.task.sample_rate_hz, f"given ({path})"
        )
    except (SamplingError, TrajectoryError) as err:
        raise InputError.from_domain(str(path), err) from None
    return dataclasses.replace(case, inputs=(*case.inputs, given.read)), motion


def check_motion(
    case: Case, motion: Trajectory, *, wrenches: bool = False, shortest: bool = True
) -> Result:
    """A motion made elsewhere judged with the case's machine and load: its verdict, the
    shortest duration of its samples uniformly stretched (``shortest``), and notes saying
    how near its load comes to each of the task's path points.

    Raises:
        InputError: parameters that break a rule; a motion for another number of joints.
    """
    from hydrotraj.motion.ik import load_pose
    from hydrotraj.shortest import shortest_of_given

    with input_errors(case):
        result = evaluate(case.plant, case.params, motion, wrenches=wrenches)
        notes = [*result.verdict.notes, "the motion was given, not made from the task's profile"]
        # The load at each path point, as the task's IK places it (brackets are leaves of the
        # chain: left at zero, they do not move the load).
        waypoints = case.plant.coupling.full(case.path().waypoints)
        where, _ = load_pose(case.plant.loaded_model(case.params.load), waypoints)
        gaps = np.linalg.norm(result.load_position[:, None, :] - where[None, :, :], axis=2)
        nearest = np.argmin(gaps, axis=0)
        names = [target.name for target in case.task.targets]
        passes = ", ".join(
            f"{gaps[i, k]:.3f} m of {name} (at {result.t[i]:.2f} s)"
            for k, (name, i) in enumerate(zip(names, nearest, strict=True))
        )
        notes.append(f"its load comes within {passes}")
        verdict = dataclasses.replace(result.verdict, notes=tuple(notes))
        if shortest:
            found = shortest_of_given(case.plant, case.params, motion, result.limits)
            verdict = verdict.with_shortest(found.duration_s, found.reason)
    return result.with_verdict(verdict)


MAX_PLAN_POINTS = 40
"""Path points a plan takes at most (30 via points: ~0.5 GB and 8 s on the example)."""


def plan(case: Case, objective: str = "time", duration_s: float | None = None) -> PlanRun:
    """The best motion from the task's first point to its last through its via points, with
    the joint path's shape free as well as its timing (see :mod:`hydrotraj.plan.run`), under
    every limit, confirmed by the verdict on a dense re-check.

    Args:
        objective: ``"time"``, the shortest motion (never longer than :func:`optimize` on the
            task's own path, which it falls back to, saying so); or ``"energy"``, the least
            pump input energy in exactly ``duration_s`` (never more than the task's own
            profile at that duration where that is feasible, which it falls back to).
        duration_s: the duration of an energy plan (s).

    Raises:
        InputError: as :func:`check`; an unknown objective, a duration with ``time`` or none
            with ``energy``; more than :data:`MAX_PLAN_POINTS` path points.
    """
    from hydrotraj.plan.run import OBJECTIVES, plan_motion

    if objective not in OBJECTIVES:
        raise InputError(
            "plan", "objective", f"{shown(str(objective))}: expected one of {', '.join(OBJECTIVES)}"
        )
    if objective == "time" and duration_s is not None:
        raise InputError(
            "plan", "duration", "a shortest motion has no given duration (--objective energy)"
        )
    if objective == "energy":
        if duration_s is None:
            raise InputError("plan", "duration", "an energy plan needs a duration, e.g. '10 s'")
        duration_s = check_duration(duration_s, "duration")
    points = len(case.task.targets)
    if points > MAX_PLAN_POINTS:
        # The programme's rows and unknowns both grow with the points: 100 took 1.7 GB.
        raise InputError(
            case.task_source,
            "path",
            f"{points} path points; plan takes at most {MAX_PLAN_POINTS} (check and optimize "
            "take more)",
        )
    fixed = optimize(case)
    with input_errors(case):
        return plan_motion(
            case.plant,
            case.params,
            case.path(),
            fixed,
            case.task.sample_rate_hz,
            objective=objective,
            duration_s=duration_s,
            task=case.task,
        )
