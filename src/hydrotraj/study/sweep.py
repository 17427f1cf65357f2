"""Running a study's cases: in batches on Dask, one row per case, written as they finish.

A worker receives the base case once (scattered to every worker, unpickled once there: the
plant builds its Pinocchio working memory lazily in the worker) and batches of case
numbers with their values; for each case it changes the parameters (``Case.replace_many``,
validated as the files are) and runs the same check as ``hydrotraj check``: the task's
profile over the case's duration, its verdict and its shortest duration.

Shapes: a batch (B,) of case numbers; its rows, one per case.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass

from hydrotraj.case import Case
from hydrotraj.errors import InputError
from hydrotraj.study.spec import Axis, Study, batches
from hydrotraj.study.store import Store


def case_row(
    case: Case,
    axes: tuple[Axis, ...],
    number: int,
    values: tuple[float, ...],
    optimal: bool = False,
) -> dict:
    """The result row of one case: its number, its values, and the check's answer (with
    ``optimal``, also the time-optimal duration along the case's path)."""
    from hydrotraj import api

    pairs = list(zip(axes, values, strict=True))
    changes = {a.parameter: v for a, v in pairs if a.parameter}
    duration = next((v for a, v in pairs if a.is_duration), case.task.durations_s[0])
    row: dict = {"case": number}
    for axis, value in pairs:
        row |= dict(zip(axis.columns, value if axis.target else (value,), strict=True))
    row["duration_s"] = duration
    try:
        changed = case.replace_many(changes) if changes else case
        moved = {a.target: v for a, v in pairs if a.target}
        if moved:
            changed = _with_positions(changed, moved)
        run = api.check(changed, duration)
    except InputError as err:
        return row | _failed(str(err))
    verdict = run.verdict
    worst = max(verdict.limits, key=lambda m: m.worst_ratio)
    shortest = verdict.shortest_duration_s
    if optimal:
        fastest = api.optimize(changed, duration).duration_s
        row["optimal_duration_s"] = math.nan if fastest is None else fastest
    return row | {
        "feasible": verdict.feasible,
        "worst_ratio": float(worst.worst_ratio) if math.isfinite(worst.worst_ratio) else math.inf,
        "worst_component": worst.component,
        "worst_limit": worst.limit,
        "shortest_duration_s": math.nan if shortest is None else shortest,
        "shortest_reason": verdict.shortest_reason,
        "error": "",
    }


def _with_positions(case: Case, moved: dict[str, tuple[float, float, float]]) -> Case:
    """The case with some path points at other positions (their IK solved anew)."""
    import dataclasses

    targets = tuple(
        dataclasses.replace(t, position=moved[t.name]) if t.name in moved else t
        for t in case.task.targets
    )
    return dataclasses.replace(case, task=dataclasses.replace(case.task, targets=targets))


def _failed(message: str) -> dict:
    return {
        "feasible": False,
        "worst_ratio": math.nan,
        "worst_component": "",
        "worst_limit": "",
        "shortest_duration_s": math.nan,
        "shortest_reason": "",
        "error": message,
    }


def evaluate_batch(
    case: Case, axes: tuple[Axis, ...], batch: list[tuple[int, tuple]], optimal: bool = False
) -> list[dict]:
    """The rows of a batch of (case number, values): what a Dask task computes."""
    return [case_row(case, axes, number, values, optimal) for number, values in batch]


@dataclass(frozen=True)
class SweepSummary:
    """What a sweep did: cases in the study, computed now, found done before."""

    total: int
    computed: int
    resumed: int


@contextmanager
def _client(scheduler: str | None, workers: int | None, given=None) -> Iterator:
    from distributed import Client, LocalCluster

    if given is not None:
        yield given
        return
    if scheduler is not None:
        try:
            client = Client(scheduler, timeout=10)
        except (OSError, TimeoutError, ValueError) as err:
            raise InputError(
                "command line", "--scheduler", f"cannot reach {scheduler} ({err})"
            ) from None
        with client:
            yield client
        return
    cluster = LocalCluster(
        n_workers=workers or 2, threads_per_worker=1, processes=True, dashboard_address=None
    )
    with cluster, Client(cluster) as client:
        yield client


def run_sweep(
    study: Study,
    store: Store,
    scheduler: str | None = None,
    workers: int | None = None,
    progress: Callable[[int, int], None] = lambda done, total: None,
    client=None,
    optimal: bool = False,
) -> SweepSummary:
    """Every case of ``study`` not yet in ``store``, computed on Dask and stored batch by
    batch as they finish (an interrupted sweep resumes where it stopped).

    Args:
        scheduler: an existing scheduler's address; else a local cluster of ``workers``
            worker processes (default 2), one thread each, started and stopped here.
        client: an existing ``distributed.Client`` to use instead (not closed here).
        optimal: also the time-optimal duration of each case (~0.2 s a case more).
    """
    done = store.done()
    todo = [n for n in range(study.count) if n not in done]
    resumed = study.count - len(todo)
    progress(resumed, study.count)
    if not todo:
        return SweepSummary(study.count, 0, resumed)
    from distributed import as_completed

    with _client(scheduler, workers, client) as client:
        base = client.scatter(study.case, broadcast=True)
        futures = [
            client.submit(
                evaluate_batch,
                base,
                study.axes,
                [(n, study.case_values(n)) for n in chunk],
                optimal,
                pure=False,
                retries=2,
            )
            for chunk in batches(todo, study.batch)
        ]
        finished = resumed
        for future in as_completed(futures):
            rows = future.result()
            store.write(rows)
            finished += len(rows)
            progress(finished, study.count)
    return SweepSummary(study.count, len(todo), resumed)
