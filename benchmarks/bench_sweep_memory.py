"""Sweeps: the client's memory on a 1 000 000-case study at batch 1 stays flat.

A study of the example within the limits (1 000 load masses × 1 000 durations, one case per
Dask task) swept by ``run_sweep`` on a local cluster of two workers, each case the real
check, for a fixed time (60 s by default), then stopped (the store refuses the next part,
as a Ctrl-C would stop it). Before the work in flight was bounded, the client submitted a
future per batch before reading any result: 2 GB and no case done after 7 minutes.

Reported for the client process (its resident memory, ``VmRSS``: the submission
bookkeeping, the mask of done cases, the futures in flight, the rows on their way to
Parquet, and the local cluster's scheduler, which runs in this process; the workers are
other processes), sampled every second: the growth from just before ``run_sweep`` (cluster
started, pyarrow imported) to its peak is the goal's figure; the growth over the second half
of the run shows whether it keeps growing with the cases done. The largest number of futures
the client held is counted too.

Run: ``.venv/bin/python benchmarks/bench_sweep_memory.py [--seconds 60] [--json out.json]``.
"""

from __future__ import annotations

import argparse
import contextlib
import logging
import sys
import tempfile
import threading
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _harness import Goal, console, goal_table, print_machine, titled_table, write_goals

from hydrotraj.files.examples import write_example
from hydrotraj.study.spec import load_study
from hydrotraj.study.store import Store
from hydrotraj.study.sweep import run_sweep

GOAL_MB = 200.0
STUDY = """
machine: machine.yaml
task: task.yaml
axes:
  - path: task.load.mass
    grid: {from: 200 kg, to: 1600 kg, steps: 1000}
  - path: task.duration
    grid: {from: 6 s, to: 16 s, steps: 1000}
batch: 1
"""


class _StoppedError(Exception):
    """The end of the measured time."""


class _TimedStore(Store):
    """A store that refuses the first part after ``seconds`` (the sweep stops there)."""

    def __init__(self, *args, seconds: float, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.deadline = time.monotonic() + seconds
        self.written = 0

    def write(self, rows: list[dict]) -> Path:
        if time.monotonic() > self.deadline:
            raise _StoppedError
        self.written += len(rows)
        return super().write(rows)


def _rss_mb() -> float:
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1e3
    return float("nan")


def _sample(store: _TimedStore, client, stop: threading.Event, samples: list) -> None:
    """Every second: (s, cases done, RSS MB, futures the client holds)."""
    start = time.monotonic()
    while not stop.wait(1.0):
        samples.append((time.monotonic() - start, store.written, _rss_mb(), len(client.futures)))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=1, help="unused (one timed run)")
    parser.add_argument("--seconds", type=float, default=60.0, help="how long to sweep")
    parser.add_argument("--json", metavar="PATH", help="also write the goal verdicts as JSON")
    args = parser.parse_args()
    print_machine("Machine")
    import pyarrow.parquet  # noqa: F401  (its libraries are not the sweep's bookkeeping)
    from distributed import Client, LocalCluster

    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        write_example(folder, True)
        (folder / "million.yaml").write_text(STUDY)
        study = load_study(folder / "million.yaml")
        assert study.count == 1_000_000
        with (
            LocalCluster(
                n_workers=2,
                threads_per_worker=1,
                dashboard_address=None,
                host="127.0.0.1",
                silence_logs=logging.ERROR,  # a stopped task's warning on the way out
            ) as cluster,
            Client(cluster) as client,
        ):
            store = _TimedStore(folder / "out", study, seconds=args.seconds)
            before = _rss_mb()
            stop, samples = threading.Event(), []
            sampler = threading.Thread(target=_sample, args=(store, client, stop, samples))
            sampler.start()
            began = time.monotonic()
            with contextlib.suppress(_StoppedError):
                run_sweep(study, store, client=client)
            elapsed = time.monotonic() - began
            stop.set()
            sampler.join()
    table = titled_table(
        "The client during a 1 000 000-case sweep at batch 1 (2 workers, the real check)",
        "after",
        "cases done",
        "RSS MB",
        "futures held",
    )
    for seconds, done, rss, held in samples[9::10]:
        table.add_row(f"{seconds:.0f} s", f"{done:,}", f"{rss:.0f}", f"{held}")
    console.print(table)
    peak = max(rss for _, _, rss, _ in samples)
    half = samples[len(samples) // 2]
    last = samples[-1]
    console.print(
        f"{store.written:,} cases in {elapsed:.0f} s ({store.written / elapsed:.0f} cases/s); "
        f"RSS {before:.0f} MB just before run_sweep, peak {peak:.0f} MB; futures held at most "
        f"{max(held for *_, held in samples)} (the base case and the batches in flight)"
    )
    goals = [
        Goal(
            "1 000 000-case study, batch 1: the client's memory growth",
            f"{peak - before:.0f} MB",
            f"within {GOAL_MB:.0f} MB",
            peak - before <= GOAL_MB,
            f"second half: {last[2] - half[2]:+.0f} MB from {half[1]:,} to {last[1]:,} cases",
        )
    ]
    console.print(goal_table(goals))
    write_goals(args.json, "bench_sweep_memory.py", goals)


if __name__ == "__main__":
    main()
