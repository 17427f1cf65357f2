"""Running a study's cases: in batches on Dask, one row per case, written as they finish.

A worker receives the base case once (a task of its own, whose result each worker fetches
once and keeps: the plant builds its Pinocchio working memory lazily in the worker) and
batches of case numbers with their values; for each case it changes the parameters
(``Case.replace_many``, validated as the files are) and runs the same check as ``hydrotraj
check``: the task's profile over the case's duration, its verdict and its shortest
duration. A case that breaks a rule (a rod wider than its bore, a return pressure its relief
cannot overcome, a path point out of reach) is a row with its ``error``, never the end of
the study.

The base case is a task rather than data scattered to the workers: Dask can recompute a
task whose result was lost with the worker that held it, but scattered data lost with its
only holder is forgotten, and every batch that needs it is cancelled (``FutureCancelledError
... already forgotten``). A batch cancelled all the same is submitted again (a few times).

Only a few batches per worker thread are submitted ahead of the results (more as each one
returns), so the client's bookkeeping does not grow with the number of cases.

Shapes: a batch (B,) of case numbers; its rows, one per case.
"""

from __future__ import annotations

import contextlib
import math
import pickle
import time
import uuid
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass

import numpy as np

from hydrotraj.case import Case
from hydrotraj.errors import InputError
from hydrotraj.files.lock import output_lock
from hydrotraj.physics.energy import LOSS_KINDS
from hydrotraj.study.spec import Axis, Study
from hydrotraj.study.store import ENERGY_COLUMNS, Store

AHEAD_PER_THREAD = 3
"""Batches submitted per worker thread before their results are read."""
MAX_SUBMISSIONS = 4
"""How often one batch is submitted at most (Dask cancelled it, e.g. its input lost)."""
RETRIES = 2
"""Dask's retries of a batch whose task raised (a worker-side fault)."""
WORKERS_REFRESH_S = 2.0
"""How often the number of worker threads is asked again (workers may come and go)."""
LOCAL = "the local cluster"


def case_row(
    case: Case,
    axes: tuple[Axis, ...],
    number: int,
    values: tuple[float, ...],
    optimal: bool = False,
) -> dict:
    """The result row of one case: its number, its values, and the check's answer (with
    ``optimal``, also the time-optimal duration along the case's path). A case the check
    refuses (a rule broken by its values, a point out of reach) has its error in ``error``
    and no verdict."""
    from hydrotraj import api

    pairs = list(zip(axes, values, strict=True))
    changes = {a.parameter: v for a, v in pairs if a.parameter}
    duration = next((v for a, v in pairs if a.is_duration), case.task.durations_s[0])
    row: dict = {"case": number}
    for axis, value in pairs:
        row |= dict(zip(axis.columns, value if axis.target else (value,), strict=True))
    row["duration_s"] = duration
    try:
        # The edge's translation, as for a file: a ParameterError (or any stage's
        # DomainError) becomes the InputError the command line would print.
        with api.input_errors(case):
            changed = case.replace_many(changes) if changes else case
            moved = {a.target: v for a, v in pairs if a.target}
            if moved:
                changed = _with_positions(changed, moved)
        run = api.check(changed, duration)
        fastest = api.optimize(changed, duration).duration_s if optimal else None
    except InputError as err:
        return row | _failed(str(err), optimal)
    verdict = run.verdict
    worst = max(verdict.limits, key=lambda m: m.worst_ratio)
    shortest = verdict.shortest_duration_s
    row |= {
        "feasible": verdict.feasible,
        "worst_ratio": float(worst.worst_ratio) if math.isfinite(worst.worst_ratio) else math.inf,
        "worst_component": worst.component,
        "worst_limit": worst.limit,
        "shortest_duration_s": math.nan if shortest is None else shortest,
        "shortest_reason": verdict.shortest_reason,
        "error": "",
        **_energy_columns(run),
    }
    if optimal:
        row["optimal_duration_s"] = math.nan if fastest is None else fastest
    return row


def _energy_columns(run) -> dict:
    energy = run.energy
    return {
        "pump_energy_kj": energy.shaft_j / 1e3,
        "actuator_work_kj": energy.work_j / 1e3,
        **{f"loss_{kind}_kj": energy.kinds[kind] / 1e3 for kind in LOSS_KINDS},
        "potential_energy_kj": (energy.potential_load_j + energy.potential_machine_j) / 1e3,
        "achieved_duration_s": math.nan if run.achieved is None else run.achieved.duration_s,
    }


def _with_positions(case: Case, moved: dict[str, tuple[float, float, float]]) -> Case:
    """The case with some path points at other positions (their IK solved anew)."""
    import dataclasses

    targets = tuple(
        dataclasses.replace(t, position=moved[t.name]) if t.name in moved else t
        for t in case.task.targets
    )
    return dataclasses.replace(case, task=dataclasses.replace(case.task, targets=targets))


def _failed(message: str, optimal: bool) -> dict:
    row = {
        "feasible": False,
        "worst_ratio": math.nan,
        "worst_component": "",
        "worst_limit": "",
        "shortest_duration_s": math.nan,
        "shortest_reason": "",
        "error": message,
        **dict.fromkeys(ENERGY_COLUMNS, math.nan),
    }
    return row | ({"optimal_duration_s": math.nan} if optimal else {})


def evaluate_batch(
    case: Case, axes: tuple[Axis, ...], batch: list[tuple[int, tuple]], optimal: bool = False
) -> list[dict]:
    """The rows of a batch of (case number, values): what a Dask task computes."""
    return [case_row(case, axes, number, values, optimal) for number, values in batch]


def base_case(pickled: bytes) -> tuple[Case, tuple[Axis, ...]]:
    """The base case and the axes from their pickle: the Dask task every batch depends on
    (the scheduler keeps only the bytes, and can run it again on another worker)."""
    return pickle.loads(pickled)


def evaluate_on_worker(
    base: tuple[Case, tuple[Axis, ...]], batch: list[tuple[int, tuple]], optimal: bool
) -> list[dict]:
    """:func:`evaluate_batch` with the base case and axes as the worker holds them: a batch
    task carries only its case numbers and values (an axis may have 100 000 values)."""
    case, axes = base
    return evaluate_batch(case, axes, batch, optimal)


@dataclass(frozen=True)
class SweepSummary:
    """What a sweep did: cases in the study, computed now (of which ``errors`` are rows
    with an error instead of a verdict), found done before."""

    total: int
    computed: int
    resumed: int
    errors: int = 0


@contextmanager
def _client(scheduler: str | None, workers: int | None, given, verbose: bool) -> Iterator:
    from hydrotraj.study.cluster import connect, local_client

    if given is not None:
        yield given
    elif scheduler is not None:
        with connect(scheduler) as client:
            yield client
    else:
        with local_client(workers or 2, verbose) as client:
            yield client


def run_sweep(
    study: Study,
    store: Store,
    scheduler: str | None = None,
    workers: int | None = None,
    progress: Callable[[int, int], None] = lambda done, total: None,
    client=None,
    optimal: bool = False,
    verbose: bool = False,
) -> SweepSummary:
    """Every case of ``study`` not yet in ``store``, computed on Dask and stored batch by
    batch as they finish (an interrupted sweep resumes where it stopped). The store's
    folder is locked for the run (:func:`~hydrotraj.files.lock.output_lock`).

    Args:
        scheduler: an existing scheduler's address; else a local cluster of ``workers``
            worker processes (default 2), one thread each, started and stopped here.
        client: an existing ``distributed.Client`` to use instead (not closed here).
        optimal: also the time-optimal duration of each case (~0.2 s a case more).
        verbose: let Dask's own log lines through (else silenced for the run).

    Raises:
        InputError: the folder is another run's, holds what is not this study's, or cannot
            be written; the scheduler cannot be reached, or was lost during the run (the
            finished parts are kept: the same call resumes).
    """
    if scheduler is not None and client is None:
        from hydrotraj.study.cluster import check_address

        check_address(scheduler)
    with output_lock(store.folder, "hydrotraj sweep"):
        store.remove_stale_temporaries()
        done = store.done_mask()
        resumed = int(done.sum())
        progress(resumed, study.count)
        if resumed == study.count:
            return SweepSummary(study.count, 0, resumed)
        from hydrotraj.study.cluster import quiet_dask

        with quiet_dask(verbose), _client(scheduler, workers, client, verbose) as dask:
            computed, errors = _Submitter(dask, study, store, optimal, scheduler).run(
                done, lambda n: progress(resumed + n, study.count)
            )
    return SweepSummary(study.count, computed, resumed, errors)


def todo_batches(done: np.ndarray, size: int) -> Iterator[list[int]]:
    """The case numbers not ``done`` ((C,) bool), in runs of at most ``size``, made as they
    are asked for (one run of the mask at a time: no list of every case)."""
    step = max(size, 65_536)
    for start in range(0, len(done), step):
        numbers = (np.flatnonzero(~done[start : start + step]) + start).tolist()
        for i in range(0, len(numbers), size):
            yield numbers[i : i + size]


class _Submitter:
    """Batches submitted a few per worker thread ahead, their rows stored as they return;
    a batch Dask cancelled is submitted again, the base case too when it was lost."""

    def __init__(self, dask, study: Study, store: Store, optimal: bool, address: str | None):
        self.dask = dask
        self.study = study
        self.store = store
        self.optimal = optimal
        self.where = address or LOCAL
        self.pickled = pickle.dumps((study.case, study.axes), protocol=pickle.HIGHEST_PROTOCOL)
        self.base = self._submit_base()
        self.in_flight: dict = {}
        self.threads, self.asked = 1, -math.inf

    def _submit_base(self):
        key = f"hydrotraj-base-case-{uuid.uuid4().hex}"
        return self.dask.submit(base_case, self.pickled, key=key, pure=False)

    def _ahead(self) -> int:
        """How many batches may be in flight: a few per worker thread (asked again now and
        then, workers may come and go)."""
        now = time.monotonic()
        if now - self.asked > WORKERS_REFRESH_S:
            self.asked = now
            with contextlib.suppress(Exception):  # a lost scheduler shows in the results
                self.threads = max(1, sum(self.dask.nthreads().values()))
        return AHEAD_PER_THREAD * self.threads

    def _submit(self, queue, chunk: list[int], submissions: int) -> None:
        if self.base.cancelled():  # lost with the cluster's state: make it again
            self.base = self._submit_base()
        batch = [(n, self.study.case_values(n)) for n in chunk]
        future = self.dask.submit(
            evaluate_on_worker,
            self.base,
            batch,
            self.optimal,
            pure=False,
            retries=RETRIES,
        )
        self.in_flight[future] = (chunk, submissions + 1)
        queue.add(future)

    def run(self, done: np.ndarray, progress: Callable[[int], None]) -> tuple[int, int]:
        """Every case not ``done``; returns (cases computed, of which rows with an error)."""
        from distributed import as_completed

        pending = todo_batches(done, self.study.batch)
        queue = as_completed(loop=self.dask.loop)  # empty at first: the client's loop
        computed = errors = 0

        def fill() -> None:
            while len(self.in_flight) < self._ahead():
                chunk = next(pending, None)
                if chunk is None:
                    return
                self._submit(queue, chunk, 0)

        fill()
        for future in queue:
            chunk, submissions = self.in_flight.pop(future)
            rows = self._rows(future, chunk, submissions)
            if rows is None:
                self._submit(queue, chunk, submissions)
                continue
            self.store.write(rows)
            computed += len(rows)
            errors += sum(1 for row in rows if row["error"])
            progress(computed)
            fill()
        return computed, errors

    def _rows(self, future, chunk: list[int], submissions: int) -> list[dict] | None:
        """The batch's rows; None if Dask cancelled it and it is to be submitted again."""
        from distributed.scheduler import KilledWorker

        cases = f"cases {chunk[0]}–{chunk[-1]}"
        if not future.cancelled():
            try:
                return future.result()
            except KilledWorker:
                raise InputError(
                    self.study.source,
                    cases,
                    "the Dask workers that ran them died each time, as often as Dask allows "
                    "(out of memory, or a crash); the finished cases are kept",
                ) from None
            except ImportError as err:  # a worker without hydrotraj (or another version)
                raise InputError(
                    "command line",
                    "--scheduler",
                    f"the workers of {self.where} cannot run hydrotraj's tasks ({err}); "
                    "install this hydrotraj there",
                ) from None
            except Exception:
                if not future.cancelled() and self.dask.status == "running":
                    raise  # the task raised: a fault, not a lost input
        if self.dask.status != "running":
            kept = np.count_nonzero(self.store.done_mask())
            problem = (
                f"lost the connection to {self.where} (the scheduler stopped?); the {kept:,} "
                "finished cases are kept: run the same command again to resume"
            )
            if self.where == LOCAL:
                raise InputError(LOCAL, "", problem)
            raise InputError("command line", "--scheduler", problem)
        if submissions >= MAX_SUBMISSIONS:
            raise InputError(
                self.study.source,
                cases,
                f"Dask cancelled them {submissions} times on {self.where}; the finished "
                "cases are kept: run the same command again to resume",
            )
        return None
