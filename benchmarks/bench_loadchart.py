"""The load chart: the example's chart in process (a fresh plant each call, so the IK of
every grid position is solved anew), a stage breakdown, and ``hydrotraj loadchart --json``
and ``--out`` (figures and report.html) as whole processes; the extension crane's chart (two
extension states) beside it.

- In process: ``api.loadchart`` of the built-in example on its 0.5 m grid, each call on a
  freshly loaded case (nothing memoised from the call before). Goal: under 10 s, "fast
  enough to be interactive".
- Stages of one chart: the reach (joint samples), the IK of the grid, the statics.
- Whole processes on the example's files: ``loadchart --json`` and ``loadchart --out``.

Run: ``.venv/bin/python benchmarks/bench_loadchart.py [--repeats 3] [--json out.json]``.
"""

from __future__ import annotations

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
    process_median,
    titled_table,
    write_goals,
)

import hydrotraj.loadchart as stages
from hydrotraj import api
from hydrotraj.files.examples import write_example

CHART_GOAL_S = 10.0


def _in_process(repeats: int) -> tuple[list[Goal], list[tuple[str, str]]]:
    def chart() -> object:
        return api.loadchart(api.load_case(None, None))

    stats = measure(chart, repeats=repeats, warmup=1)
    found = chart()
    positions = found.capacity_kg.size
    reached = int(found.reachable.sum())
    goal = Goal(
        "the example's load chart (api.loadchart, fresh case)",
        f"{fmt_time(stats.median)} {fmt_spread(stats)}",
        f"< {CHART_GOAL_S:.0f} s",
        stats.median < CHART_GOAL_S,
        f"{positions} positions, {reached} reached",
    )
    rows = [("api.loadchart, the example (median)", fmt_time(stats.median))]
    return [goal], rows + _breakdown()


def _breakdown() -> list[tuple[str, str]]:
    """Seconds spent in each stage of one chart, by wrapping the module's functions."""
    spent: dict[str, float] = {}

    def wrap(name: str, label: str) -> None:
        original = getattr(stages, name)

        def timed(*args, **kwargs):
            start = time.perf_counter()
            try:
                return original(*args, **kwargs)
            finally:
                spent[label] = spent.get(label, 0.0) + time.perf_counter() - start

        setattr(stages, name, timed)

    wrap("chart_grid", "the reach (joint samples) and the grid")
    wrap("_solve_grid", "the IK of every grid position")
    wrap("_states_at_rest", "the statics (two batched RNEA passes)")
    wrap("_rated", "the rated moments and their outlines")
    start = time.perf_counter()
    api.loadchart(api.load_case(None, None))
    total = time.perf_counter() - start
    rows = [(f"  {label}", fmt_time(seconds)) for label, seconds in spent.items()]
    return [*rows, ("  one chart, in all", fmt_time(total))]


def _processes(repeats: int) -> list[tuple[str, str]]:
    hydrotraj = str(Path(sys.executable).with_name("hydrotraj"))
    with tempfile.TemporaryDirectory() as tmp:
        machine, task = (str(p) for p in write_example(Path(tmp) / "loader")[:2])
        ext_machine, ext_task = (
            str(p) for p in write_example(Path(tmp) / "ext", crane="extension")
        )
        as_json = process_median([hydrotraj, "loadchart", machine, task, "--json"], repeats)
        out = str(Path(tmp) / "out")
        written = process_median(
            [hydrotraj, "loadchart", machine, task, "--out", out, "--json"], repeats
        )
        extension = process_median(
            [hydrotraj, "loadchart", ext_machine, ext_task, "--json"], max(1, repeats // 2)
        )
    return [
        ("hydrotraj loadchart --json (the example)", f"{as_json:.2f} s"),
        ("hydrotraj loadchart --out (figure, report.html)", f"{written:.2f} s"),
        ("hydrotraj loadchart --json (extension crane, 2 states)", f"{extension:.2f} s"),
    ]


def main() -> None:
    args = parse_args(__doc__.splitlines()[0], repeats=3)
    print_machine("Machine")
    goals, rows = _in_process(args.repeats)
    rows += _processes(args.repeats)
    table = titled_table("Load chart", "what", "time")
    for row in rows:
        table.add_row(*row)
    console.print(table)
    console.print(goal_table(goals))
    write_goals(args.json, "bench_loadchart.py", goals)


if __name__ == "__main__":
    main()
