"""A workspace map of the example on two local workers: 100 000 cases, each its own IK.

The example's end point E moved over a grid of 400 × 250 positions (x from 1.5 m to 6.5 m,
y from −1 m to 5 m, at E's own height), each case a full ``check`` of the task at 10 s with
its shortest duration (the IK of E solved anew, positions out of reach a row with their
error), swept by ``run_sweep`` on a local cluster of two workers (start-up included, the
rows written to Parquet as by ``hydrotraj sweep``). Beside it, in the same run, the same
study's first 2 000 cases by a plain loop in this process, for the cost of a case.

Run: ``.venv/bin/python benchmarks/bench_workspace.py [--cases 100000] [--json out.json]``
(about 5 minutes on the 2-core machine when it is quiet).
"""

from __future__ import annotations

import argparse
import math
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _harness import Goal, console, goal_table, print_machine, titled_table, write_goals

from hydrotraj.files.examples import write_example
from hydrotraj.study.spec import load_study
from hydrotraj.study.store import Store
from hydrotraj.study.sweep import case_row, run_sweep

STUDY = """
machine: machine.yaml
task: task.yaml
axes:
  - path: task.path.E.position
    positions:
      x: {{from: 1.5 m, to: 6.5 m, steps: {nx}}}
      y: {{from: -1 m, to: 5 m, steps: {ny}}}
  - path: task.duration
    values: [10 s]
batch: 50
"""

GOAL_S = 300.0
LOOP_CASES = 2_000


def _grid(cases: int) -> tuple[int, int]:
    """Steps in x and y (x : y = 8 : 5, the grid's aspect) with about ``cases`` positions."""
    nx = max(2, round(math.sqrt(cases * 8 / 5)))
    return nx, max(2, round(cases / nx))


def _study(folder: Path, cases: int):
    write_example(folder, True)
    nx, ny = _grid(cases)
    path = folder / "workspace.yaml"
    path.write_text(STUDY.format(nx=nx, ny=ny))
    return load_study(path)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, default=100_000, help="positions (default 100 000)")
    parser.add_argument("--json", metavar="PATH", help="also write the goal verdicts as JSON")
    args = parser.parse_args()
    print_machine("Machine")
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        study = _study(folder, args.cases)
        loop_cases = min(LOOP_CASES, study.count)
        start = time.perf_counter()
        for n in range(loop_cases):
            case_row(study.case, study.axes, n, study.case_values(n))
        loop = time.perf_counter() - start
        store = Store(folder / "map", study)
        start = time.perf_counter()
        run_sweep(study, store, workers=2)
        swept = time.perf_counter() - start
        frame = store.frame()
    reached = int((frame["error"].fillna("") == "").sum())
    table = titled_table(f"Workspace map of E, {study.count:,} positions", "what", "value")
    table.add_row("plain loop, this process", f"{loop / loop_cases * 1e3:.2f} ms a case")
    rate = study.count / swept
    table.add_row("run_sweep, 2 local workers", f"{swept:.1f} s ({rate:.0f} cases/s)")
    table.add_row("rows", f"{len(frame):,} ({reached:,} reached, {len(frame) - reached:,} not)")
    console.print(table)
    goals = [
        Goal(
            f"{study.count:,}-case workspace map, 2 workers",
            f"{swept:.0f} s",
            f"< {GOAL_S:.0f} s" if study.count >= 100_000 else "(100 000 cases for the goal)",
            swept < GOAL_S if study.count >= 100_000 else None,
            f"a case {loop / loop_cases * 1e3:.2f} ms in a plain loop",
        )
    ]
    console.print(goal_table(goals))
    write_goals(args.json, "bench_workspace.py", goals)


if __name__ == "__main__":
    main()
