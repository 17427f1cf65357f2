"""Memory: one evaluation of a 100 000-sample trajectory of the example, peak resident memory.

Each measurement runs in a fresh subprocess (so earlier work leaves no high-water mark):
imports and ``load_case`` first (the baseline), then the task's profile sampled at
``t = np.linspace(0, T, N)`` on the task's first duration and evaluated
(``evaluate(plant, params, case.trajectory(T, t=t))``). Reported:

- peak RSS of the whole process (``resource.getrusage(RUSAGE_SELF).ru_maxrss``), the goal's
  figure, and the RSS after the imports and ``load_case`` (the baseline it starts from),
- in a second subprocess, the peak of Python-tracked allocations (numpy arrays included)
  during ``evaluate`` alone (``tracemalloc``), and what the returned result keeps.

wrenches=False is what ``check`` computes; wrenches=True is what ``check --out`` computes.

Run: ``.venv/bin/python benchmarks/bench_memory.py [--json out.json]``.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _harness import Goal, console, goal_table, parse_args, print_machine, write_goals
from rich.table import Table

GOAL_MB = 500.0
N_GOAL = 100_000
CASES = ((1_000, False), (N_GOAL, False), (N_GOAL, True))


def _rss_mb() -> float:
    """Current resident set size (MB), from /proc/self/statm."""
    import os

    pages = int(Path("/proc/self/statm").read_text().split()[1])
    return pages * os.sysconf("SC_PAGE_SIZE") / 1e6


def _maxrss_mb() -> float:
    """Peak resident set size so far (MB); Linux reports ru_maxrss in KiB."""
    import resource

    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024 / 1e6


def child(n: int, wrenches: bool, trace: bool) -> dict:
    """One measurement, in this (fresh) process."""
    import gc
    import time
    import tracemalloc

    import numpy as np

    from hydrotraj import api

    case = api.load_case(None, None)
    duration = case.task.durations_s[0]
    t = np.linspace(0.0, duration, n)
    gc.collect()
    baseline_rss = _rss_mb()
    baseline_peak = _maxrss_mb()
    if trace:
        tracemalloc.start()
    start = time.perf_counter()
    trajectory = case.trajectory(duration, t=t)
    run = api.evaluate(case.plant, case.params, trajectory, wrenches=wrenches)
    elapsed = time.perf_counter() - start
    result = {
        "n": n,
        "wrenches": wrenches,
        "seconds": elapsed,
        "baseline_rss_mb": baseline_rss,
        "baseline_peak_mb": baseline_peak,
        "peak_rss_mb": _maxrss_mb(),
        "after_rss_mb": _rss_mb(),
        "feasible": run.verdict.feasible,
    }
    if trace:
        gc.collect()
        current, peak = tracemalloc.get_traced_memory()
        result |= {"traced_peak_mb": peak / 1e6, "traced_kept_mb": current / 1e6}
        tracemalloc.stop()
    return result


def measure_in_subprocess(n: int, wrenches: bool, trace: bool) -> dict:
    proc = subprocess.run(
        [sys.executable, __file__, "--child", str(n), str(int(wrenches)), str(int(trace))],
        capture_output=True,
        text=True,
    )
    if proc.returncode != 0:
        raise RuntimeError(f"child failed: {proc.stderr[-2000:]}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


def main() -> None:
    args = parse_args(__doc__.splitlines()[0], repeats=1)
    print_machine("Machine")
    table = Table(
        title="One evaluate() of the example, fresh process each (6 s duration, explicit t)",
        title_justify="left",
    )
    for col in (
        "N",
        "wrenches",
        "evaluate s",
        "baseline RSS MB",
        "peak RSS MB",
        "peak − baseline MB",
        "traced peak MB (evaluate)",
        "traced peak B/sample",
        "result kept MB",
    ):
        table.add_column(col, justify="right")
    goals = []
    for n, wrenches in CASES:
        plain = min(
            (measure_in_subprocess(n, wrenches, trace=False) for _ in range(args.repeats)),
            key=lambda r: r["peak_rss_mb"],
        )
        traced = measure_in_subprocess(n, wrenches, trace=True)
        grown = plain["peak_rss_mb"] - plain["baseline_rss_mb"]
        table.add_row(
            f"{n:,}",
            "yes" if wrenches else "no",
            f"{plain['seconds']:.3f}",
            f"{plain['baseline_rss_mb']:.0f}",
            f"{plain['peak_rss_mb']:.0f}",
            f"{grown:.0f}",
            f"{traced['traced_peak_mb']:.0f}",
            f"{traced['traced_peak_mb'] * 1e6 / n:,.0f}",
            f"{traced['traced_kept_mb']:.0f}",
        )
        if n == N_GOAL:
            goals.append(
                Goal(
                    f"N={n:,}, wrenches={wrenches}: peak RSS"
                    + ("" if not wrenches else " (check --out)"),
                    f"{plain['peak_rss_mb']:.0f} MB",
                    f"< {GOAL_MB:.0f} MB",
                    plain["peak_rss_mb"] < GOAL_MB,
                    f"baseline {plain['baseline_rss_mb']:.0f} MB; evaluate peak "
                    f"{traced['traced_peak_mb']:.0f} MB traced",
                )
            )
    console.print(table)
    console.print(
        "baseline = RSS after imports and load_case; traced = tracemalloc peak during evaluate "
        "(numpy buffers included); result kept = traced memory still held by the returned run."
    )
    console.print(goal_table(goals, "Memory goals"))
    write_goals(args.json, "bench_memory", goals)


if __name__ == "__main__":
    if len(sys.argv) == 5 and sys.argv[1] == "--child":
        n, wrenches, trace = int(sys.argv[2]), bool(int(sys.argv[3])), bool(int(sys.argv[4]))
        print(json.dumps(child(n, wrenches, trace)))
    else:
        main()
