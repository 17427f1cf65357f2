"""Sweeps on Dask: cases per second with 1 and 2 local workers against a plain loop.

A study of the example (load mass × duration, each case a full ``check`` with its shortest
duration, as ``hydrotraj sweep`` runs it): the same 2 000 cases computed by a plain loop in
this process, then by ``run_sweep`` on a local cluster of one and of two worker processes
(cluster start-up included, results written to Parquet as in a real sweep), and with
one worker on a cluster started beforehand (Dask's per-task overhead alone): the cluster
``hydrotraj sweep`` starts, and for comparison a ``LocalCluster`` with Dask's defaults. Then the
10 000-case payload × duration map of the example with two workers.

Run: ``.venv/bin/python benchmarks/bench_sweep.py [--json out.json]``.
"""

from __future__ import annotations

import contextlib
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _harness import Goal, console, goal_table, parse_args, print_machine, titled_table, write_goals

from hydrotraj.files.examples import write_example
from hydrotraj.study.spec import load_study
from hydrotraj.study.store import Store
from hydrotraj.study.sweep import case_row, run_sweep

STUDY = """
machine: machine.yaml
task: task.yaml
axes:
  - path: task.load.mass
    grid: {{from: 200 kg, to: 1600 kg, steps: {masses}}}
  - path: task.duration
    grid: {{from: 5 s, to: 15 s, steps: {durations}}}
batch: 50
"""


def _study(folder: Path, masses: int, durations: int):
    write_example(folder, True)
    path = folder / f"study-{masses}x{durations}.yaml"
    path.write_text(STUDY.format(masses=masses, durations=durations))
    return load_study(path)


def _sweep(study, folder: Path, workers: int) -> float:
    store = Store(folder, study)
    start = time.perf_counter()
    run_sweep(study, store, workers=workers)
    return time.perf_counter() - start


def _sweep_started(study, folder: Path, workers: int, dask_defaults: bool = False) -> float:
    """The same on a cluster started beforehand: Dask's overhead without its start-up. The
    cluster is the one ``hydrotraj sweep`` starts (``local_client``: TLS on loopback, its
    workers with glibc's malloc defaults and no profiler), or with ``dask_defaults`` a
    ``LocalCluster`` as Dask configures it."""
    from distributed import Client, LocalCluster

    from hydrotraj.study.cluster import local_client

    with contextlib.ExitStack() as stack:
        if dask_defaults:
            cluster = stack.enter_context(
                LocalCluster(
                    n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None
                )
            )
            client = stack.enter_context(Client(cluster))
        else:
            client = stack.enter_context(local_client(workers))
        store = Store(folder, study)
        start = time.perf_counter()
        run_sweep(study, store, client=client)
        return time.perf_counter() - start


def main() -> None:
    args = parse_args(__doc__.splitlines()[0], repeats=1)
    print_machine("Machine")
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        study = _study(folder, 40, 50)
        start = time.perf_counter()
        for n in range(study.count):
            case_row(study.case, study.axes, n, study.case_values(n))
        loop = time.perf_counter() - start
        one = _sweep(study, folder / "one", 1)
        two = _sweep(study, folder / "two", 2)
        one_started = _sweep_started(study, folder / "one-started", 1)
        one_dask = _sweep_started(study, folder / "one-dask", 1, dask_defaults=True)
        big = _study(folder, 100, 100)
        ten_thousand = _sweep(big, folder / "big", 2)
    rate = {name: study.count / t for name, t in (("loop", loop), ("one", one), ("two", two))}
    table = titled_table("2 000 cases of the example", "how", "time", "cases/s")
    table.add_row("plain loop, this process", f"{loop:.1f} s", f"{rate['loop']:.0f}")
    table.add_row("run_sweep, 1 worker", f"{one:.1f} s", f"{rate['one']:.0f}")
    table.add_row("run_sweep, 2 workers", f"{two:.1f} s", f"{rate['two']:.0f}")
    table.add_row(
        "run_sweep, 1 worker, cluster started before",
        f"{one_started:.1f} s",
        f"{study.count / one_started:.0f}",
    )
    table.add_row(
        "the same on Dask's default LocalCluster (MALLOC_TRIM_THRESHOLD_=65536, profiler)",
        f"{one_dask:.1f} s",
        f"{study.count / one_dask:.0f}",
    )
    table.add_row(
        "10 000 cases, 2 workers", f"{ten_thousand:.1f} s", f"{10_000 / ten_thousand:.0f}"
    )
    console.print(table)
    goals = [
        Goal(
            "2 workers vs 1 worker",
            f"{rate['two'] / rate['one']:.2f}×",
            "≥ 1.7×",
            rate["two"] / rate["one"] >= 1.7,
            "cluster start-up included",
        ),
        Goal(
            "1 worker vs the plain loop (cluster started before)",
            f"{one_started / loop - 1:+.0%}",
            "within 15 %",
            one_started <= loop * 1.15,
            f"{one_started:.1f} s vs {loop:.1f} s; with its start-up {one / loop - 1:+.0%}; "
            f"on Dask's default LocalCluster {one_dask / loop - 1:+.0%}",
        ),
        Goal(
            "10 000-case payload × duration map, 2 workers",
            f"{ten_thousand:.1f} s",
            "< 60 s",
            ten_thousand < 60,
        ),
    ]
    console.print(goal_table(goals))
    write_goals(args.json, "bench_sweep.py", goals)


if __name__ == "__main__":
    main()
