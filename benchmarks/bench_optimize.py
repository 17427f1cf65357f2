"""Time-optimal timing, free via timing and sizing: the time-optimal computation in process
beside one plain evaluation, with hydrotraj's TOPP-RA and with toppra's side by side, and
``optimize``, ``optimize --free-timing`` and ``size`` as whole processes beside ``check``.

- In process, the IK cached (what a study re-optimizing one machine pays), round-robin: one
  plain evaluation of the example at 6 s (its task's sampling, 1 201 samples), the whole
  time-optimal computation (path dynamics on the grid, the rows, every solve with the power
  re-linearisations, the dense re-check and its back-off, the active spans) with each
  solver, and one solve of the example's last rows by each. Goal (issue 23): the
  computation ≤ 25 plain evaluations.
- A stage breakdown of one computation with each solver.
- Whole processes on the example's files (median after a warm-up): ``hydrotraj check
  --json``, ``hydrotraj optimize --json``, the same with toppra imported first (what its
  import added to ``optimize`` while toppra solved), ``hydrotraj optimize --free-timing
  --json`` and ``hydrotraj size --duration 6s --json``. Goals: optimize ≤ 1.5× check
  (issue 23), with --free-timing under 10 s, size under 5 s.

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
    measure_interleaved,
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
from hydrotraj.optimal.topp_ra import solve_topp_ra

OPTIMAL_GOAL = 25.0
"""The time-optimal computation in plain evaluations (issue 23)."""
PROCESS_GOAL = 1.5
"""``optimize --json`` as a process, in ``check --json``'s time (issue 23)."""
FREE_GOAL_S = 10.0
SIZE_GOAL_S = 5.0
SOLVERS = {"topp_ra": "TOPP-RA (closed form)", "toppra": "toppra"}


def _in_process(repeats: int) -> tuple[list[Goal], list[tuple[str, str]]]:
    case = api.load_case(None, None)
    uniform = api.check(case, 6.0)
    trajectory = case.trajectory(6.0)
    path = case.path()
    rate = case.task.sample_rate_hz

    def plain() -> object:
        return api.evaluate(case.plant, case.params, trajectory)

    def optimal(solver: str):
        return lambda: optimize_path(case.plant, case.params, path, uniform, rate, solver=solver)

    grid, rows, x_max = _last_rows(case, path, uniform)
    fns = {"plain": plain, **{solver: optimal(solver) for solver in SOLVERS}}
    fns["solve topp_ra"] = lambda: solve_topp_ra(grid, rows, x_max)
    fns["solve toppra"] = lambda: toppra_solve.solve_toppra(path, grid, rows, x_max)
    stats = measure_interleaved(fns, repeats)
    evaluation = stats["plain"].median
    rows_out = [("plain evaluation, 6 s, 1 201 samples", _timed(stats["plain"]))]
    for solver, name in SOLVERS.items():
        rows_out.append(
            (f"one solve of the example's last rows: {name}", _timed(stats[f"solve {solver}"]))
        )
    for solver, name in SOLVERS.items():
        ratio = stats[solver].median / evaluation
        rows_out.append(
            (
                f"time-optimal computation (IK cached): {name}",
                f"{_timed(stats[solver])} = {ratio:.0f} plain evaluations",
            )
        )
    ratio = stats["topp_ra"].median / evaluation
    goal = Goal(
        "time-optimal computation on the example",
        f"{stats['topp_ra'].median * 1e3:.0f} ms = {ratio:.0f} plain evaluations",
        f"≤ {OPTIMAL_GOAL:.0f} plain evaluations",
        ratio <= OPTIMAL_GOAL,
        f"toppra: {stats['toppra'].median / evaluation:.0f}",
    )
    for solver, name in SOLVERS.items():
        rows_out += _breakdown(case, path, uniform, solver, name)
    return [goal], rows_out


def _last_rows(case, path, uniform):
    """(grid, rows, x_max) of the last solve of one computation: the rows with the power
    linearised at the settled profile."""
    seen = []
    original = solve_module.solve_topp_ra

    def keep(grid, rows, x_max, curve=False):
        seen.append((grid, rows, x_max))
        return original(grid, rows, x_max, curve)

    solve_module.solve_topp_ra = keep
    try:
        optimize_path(case.plant, case.params, path, uniform, case.task.sample_rate_hz)
    finally:
        solve_module.solve_topp_ra = original
    return seen[-1]


def _timed(stats) -> str:
    return f"{fmt_time(stats.median)} {fmt_spread(stats)}"


def _breakdown(case, path, uniform, solver: str, name: str) -> list[tuple[str, str]]:
    """Seconds in each stage of one computation (wrapped where they are called from)."""
    spent: dict[str, float] = {}
    count: dict[str, int] = {}
    originals = {}

    def wrap(module, attribute: str, label: str) -> None:
        original = getattr(module, attribute)
        originals[(module, attribute)] = original

        def timed(*args, **kwargs):
            start = time.perf_counter()
            try:
                return original(*args, **kwargs)
            finally:
                spent[label] = spent.get(label, 0.0) + time.perf_counter() - start
                count[label] = count.get(label, 0) + 1

        setattr(module, attribute, timed)

    wrap(solve_module, "path_dynamics", "path dynamics (3 batched RNEA passes)")
    if solver == "toppra":
        wrap(toppra_solve, "solve_toppra", "toppra solves")
    else:
        wrap(solve_module, "solve_topp_ra", "TOPP-RA solves")
    wrap(solve_module, "evaluate", "dense re-check (evaluate)")
    start = time.perf_counter()
    run = optimize_path(
        case.plant, case.params, path, uniform, case.task.sample_rate_hz, solver=solver
    )
    total = time.perf_counter() - start
    for (module, attribute), original in originals.items():
        setattr(module, attribute, original)
    rows = [(f"{name}: one computation", "")]
    rows += [(f"  {label} ×{count[label]}", f"{1e3 * s:.1f} ms") for label, s in spent.items()]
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
    with_toppra = (
        "import sys, toppra, toppra.algorithm\n"
        "from hydrotraj.cli import main\n"
        "sys.argv = ['hydrotraj', *sys.argv[1:]]\n"
        "main()\n"
    )
    with tempfile.TemporaryDirectory() as tmp:
        machine, task = (str(p) for p in write_example(Path(tmp), False)[:2])
        check = _process_median([hydrotraj, "check", machine, task, "--json"], repeats)
        optimize = _process_median([hydrotraj, "optimize", machine, task, "--json"], repeats)
        imported = _process_median(
            [sys.executable, "-c", with_toppra, "optimize", machine, task, "--json"], repeats
        )
        free = _process_median(
            [hydrotraj, "optimize", machine, task, "--free-timing", "--json"], max(1, repeats // 2)
        )
        size = _process_median(
            [hydrotraj, "size", machine, task, "--duration", "6s", "--json"], repeats
        )
    rows = [
        ("hydrotraj check --json (both durations)", f"{check * 1e3:.0f} ms"),
        ("hydrotraj optimize --json", f"{optimize * 1e3:.0f} ms"),
        ("the same, toppra imported first", f"{imported * 1e3:.0f} ms"),
        ("hydrotraj optimize --free-timing --json", f"{free * 1e3:.0f} ms"),
        ("hydrotraj size --duration 6s --json", f"{size * 1e3:.0f} ms"),
    ]
    goals = [
        Goal(
            "hydrotraj optimize --json, whole process",
            f"{optimize * 1e3:.0f} ms = {optimize / check:.2f}× check ({check * 1e3:.0f} ms)",
            f"≤ {PROCESS_GOAL}× check",
            optimize <= PROCESS_GOAL * check,
            f"toppra imported: {imported / check:.2f}×",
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
