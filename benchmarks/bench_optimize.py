"""Time-optimal timing, free via timing and sizing: the time-optimal computation in process
beside one plain evaluation, and ``optimize``, ``optimize --free-timing`` and ``size`` as
whole processes beside ``check``.

- In process, the IK cached (what a study re-optimizing one machine pays): one plain
  evaluation of the example at 6 s (its task's sampling, 1 201 samples), and the whole
  time-optimal computation (path dynamics on the grid, the rows, every toppra solve with the
  power re-linearisations, the dense re-check and its back-off, the active spans). Goal:
  under 0.3 s, "about 75 plain evaluations".
- A stage breakdown of one time-optimal computation.
- Whole processes on the example's files (median after a warm-up): ``hydrotraj check
  --json``, ``hydrotraj optimize --json`` and ``hydrotraj optimize --free-timing --json``.
  and ``hydrotraj size --duration 6s --json``. Goals: optimize under 2 s, with
  --free-timing under 10 s, size under 5 s.

Run: ``.venv/bin/python benchmarks/bench_optimize.py [--repeats 7] [--json out.json]``.
"""

from __future__ import annotations

import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _harness import (
    Goal,
    console,
    fmt_spread,
    fmt_time,
    goal_table,
    measure,
    parse_args,
    print_machine,
    titled_table,
    write_goals,
)

from hydrotraj import api
from hydrotraj.files.examples import write_example
from hydrotraj.optimal import solve as solve_module
from hydrotraj.optimal import toppra_solve
from hydrotraj.optimal.run import optimize_path

OPTIMAL_GOAL_S = 0.3
PROCESS_GOAL_S = 2.0
FREE_GOAL_S = 10.0
SIZE_GOAL_S = 5.0


def _in_process(repeats: int) -> tuple[list[Goal], list[tuple[str, str]]]:
    case = api.load_case(None, None)
    uniform = api.check(case, 6.0)
    trajectory = case.trajectory(6.0)
    path = case.path()

    def plain() -> object:
        return api.evaluate(case.plant, case.params, trajectory)

    def optimal() -> object:
        return optimize_path(case.plant, case.params, path, uniform, case.task.sample_rate_hz)

    plain_stats, optimal_stats = measure(plain, repeats), measure(optimal, repeats)
    ratio = optimal_stats.median / plain_stats.median
    rows = [
        ("plain evaluation, 6 s, 1 201 samples", _timed(plain_stats)),
        ("time-optimal computation (IK cached)", _timed(optimal_stats)),
        ("ratio", f"{ratio:.0f} plain evaluations"),
    ]
    goal = Goal(
        "time-optimal computation on the example",
        f"{optimal_stats.median * 1e3:.0f} ms = {ratio:.0f} plain evaluations",
        f"< {OPTIMAL_GOAL_S * 1e3:.0f} ms",
        optimal_stats.median < OPTIMAL_GOAL_S,
    )
    return [goal], rows + _breakdown(case, path, uniform)


def _timed(stats) -> str:
    return f"{fmt_time(stats.median)} {fmt_spread(stats)}"


def _breakdown(case, path, uniform) -> list[tuple[str, str]]:
    """Seconds in each stage of one computation (wrapped where they are called from)."""
    spent: dict[str, float] = {}
    count: dict[str, int] = {}
    originals = {}

    def wrap(module, name: str, label: str) -> None:
        original = getattr(module, name)
        originals[(module, name)] = original

        def timed(*args, **kwargs):
            start = time.perf_counter()
            try:
                return original(*args, **kwargs)
            finally:
                spent[label] = spent.get(label, 0.0) + time.perf_counter() - start
                count[label] = count.get(label, 0) + 1

        setattr(module, name, timed)

    wrap(solve_module, "path_dynamics", "path dynamics (3 batched RNEA passes)")
    wrap(solve_module, "solve_toppra", "toppra solves")
    wrap(solve_module, "evaluate", "dense re-check (evaluate)")
    wrap(toppra_solve, "_geometric_path", "toppra set-up")
    start = time.perf_counter()
    run = optimize_path(case.plant, case.params, path, uniform, case.task.sample_rate_hz)
    total = time.perf_counter() - start
    for (module, name), original in originals.items():
        setattr(module, name, original)
    rows = [(f"  {label} ×{count[label]}", f"{1e3 * s:.1f} ms") for label, s in spent.items()]
    rows.append(("  whole computation", f"{1e3 * total:.1f} ms"))
    rows.append(
        ("  grid points / re-check samples", f"{len(run.profile.grid)} / {len(run.result.t)}")
    )
    return rows


def _process_median(cmd: list[str], repeats: int) -> float:
    subprocess.run(cmd, capture_output=True, check=True)  # warm-up: files in the OS cache
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        subprocess.run(cmd, capture_output=True, check=True)
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def _processes(repeats: int) -> tuple[list[Goal], list[tuple[str, str]]]:
    hydrotraj = str(Path(sys.executable).with_name("hydrotraj"))
    with tempfile.TemporaryDirectory() as tmp:
        machine, task = (str(p) for p in write_example(Path(tmp), False)[:2])
        check = _process_median([hydrotraj, "check", machine, task, "--json"], repeats)
        optimize = _process_median([hydrotraj, "optimize", machine, task, "--json"], repeats)
        free = _process_median(
            [hydrotraj, "optimize", machine, task, "--free-timing", "--json"], max(1, repeats // 2)
        )
        size = _process_median(
            [hydrotraj, "size", machine, task, "--duration", "6s", "--json"], repeats
        )
    rows = [
        ("hydrotraj check --json (both durations)", f"{check * 1e3:.0f} ms"),
        ("hydrotraj optimize --json", f"{optimize * 1e3:.0f} ms"),
        ("hydrotraj optimize --free-timing --json", f"{free * 1e3:.0f} ms"),
        ("hydrotraj size --duration 6s --json", f"{size * 1e3:.0f} ms"),
    ]
    goals = [
        Goal(
            "hydrotraj optimize --json, whole process",
            f"{optimize * 1e3:.0f} ms (check: {check * 1e3:.0f} ms)",
            f"< {PROCESS_GOAL_S:.0f} s",
            optimize < PROCESS_GOAL_S,
        ),
        Goal(
            "hydrotraj optimize --free-timing --json, whole process",
            f"{free * 1e3:.0f} ms",
            f"< {FREE_GOAL_S:.0f} s",
            free < FREE_GOAL_S,
        ),
        Goal(
            "hydrotraj size --duration 6s --json, whole process",
            f"{size * 1e3:.0f} ms",
            f"< {SIZE_GOAL_S:.0f} s",
            size < SIZE_GOAL_S,
        ),
    ]
    return goals, rows


def main() -> None:
    args = parse_args(__doc__.splitlines()[0], repeats=7)
    print_machine("Machine")
    goals, rows = _in_process(args.repeats)
    more_goals, more_rows = _processes(args.repeats)
    table = titled_table("Time-optimal timing", "what", "time")
    for row in rows + more_rows:
        table.add_row(*row)
    console.print(table)
    goals += more_goals
    console.print(goal_table(goals))
    write_goals(args.json, "bench_optimize.py", goals)


if __name__ == "__main__":
    main()
