"""The Python API: thin drivers over the one pure evaluation.

- :func:`load_case` reads a machine and a task file (or the built-in example) into a
  :class:`~hydrotraj.case.Case`: a plant, its parameters and a task;
  :func:`case_from_dicts` builds one from the same content given as Python dicts, with the
  same checks, and ``Case(plant, params, task)`` from the evaluation core's objects.
- :func:`evaluate` judges a plant at its parameters along any trajectory: the pure core.
- :func:`check` is the task's question for one duration: the task's profile over that
  duration, evaluated, with the shortest feasible duration under uniform time scaling.

Stage errors (an unreachable path point, a duration that cannot be sampled, a parameter
that breaks a rule) become an :class:`~hydrotraj.errors.InputError` naming the file and the
field here, at the edge.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from numbers import Real
from typing import TYPE_CHECKING

from hydrotraj.case import Case
from hydrotraj.errors import DomainError, InputError
from hydrotraj.evaluation import NumericalError, evaluate
from hydrotraj.files.build import case_from_dicts, file_field, load_case
from hydrotraj.motion.ik import PathPointError
from hydrotraj.motion.timelaw import UniformTimeLaw
from hydrotraj.motion.trajectory import SamplingError, TrajectoryError, sample
from hydrotraj.plant.linkage import LinkageError
from hydrotraj.plant.params import ParameterError
from hydrotraj.result import Result
from hydrotraj.shortest import shortest_duration

if TYPE_CHECKING:
    from hydrotraj.durations import DurationScan
    from hydrotraj.optimal.free_timing import FreeTiming
    from hydrotraj.optimal.run import OptimalRun
    from hydrotraj.sizing import Sizing
    from hydrotraj.verdict import Verdict

__all__ = [
    "Case",
    "Result",
    "case_from_dicts",
    "check",
    "evaluate",
    "free_timing",
    "load_case",
    "optimize",
    "scan_durations",
    "size",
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
        path = case.path()
        law = UniformTimeLaw(duration_s)
        rate = case.task.sample_rate_hz
        result = evaluate(case.plant, case.params, sample(path, law, rate), wrenches=wrenches)
        if shortest:
            found = shortest_duration(case.plant, case.params, path, law, rate, result.limits)
            result = result.with_verdict(
                result.verdict.with_shortest(found.duration_s, found.reason)
            )
    return result


def scan_durations(
    case: Case, durations_s: Sequence[float], *, checked: Verdict | None = None
) -> DurationScan:
    """Each limit's worst ratio over a range of durations around ``durations_s`` (15 % below
    the shortest of them and of the shortest feasible duration, to 15 % above the longest):
    the task's profile uniformly time-scaled, evaluated at the task's sampling.

    Args:
        checked: a :func:`check` verdict of the case, whose shortest feasible duration is
            used (None: the first duration is checked for it).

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
            case.plant.chain.max_speeds,
            limit_curve=limit_curve,
        )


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
            case.plant.chain.max_speeds,
            limit_curve,
        )


def size(case: Case, duration_s: float, *, iso_bores: bool = False) -> Sizing:
    """What would make the task's profile feasible over ``duration_s``: per violation the
    parameter value that removes it, one combined proposal (verified), and what the machine
    as it is can do (the largest load in that time, the shortest duration of the task's load).

    Raises:
        InputError: as :func:`check`; a target no size of pump, cylinder or motor reaches
            (field ``--duration``).
    """
    from hydrotraj import sizing
    from hydrotraj.optimal.run import optimize_path

    run = check(case, duration_s)
    plant, params = case.plant, case.params
    with input_errors(case):
        needs, unresolved = sizing.needs_of(params, run)
        trajectory = run.trajectory
        proposal = None
        if not run.verdict.feasible:
            try:
                proposal = sizing.combined_proposal(plant, params, trajectory, iso_bores)
            except sizing.SizingError as err:
                raise InputError("command line", err.field, err.problem) from None
        largest, reason = (None, "the task has no load")
        if params.load is not None:
            largest, reason = sizing.largest_load(plant, params, trajectory)
        optimal = optimize_path(
            plant, params, case.path(), run, case.task.sample_rate_hz, plant.chain.max_speeds
        )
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
    )
