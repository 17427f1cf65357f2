"""Run every benchmark, each in its own fresh process, then print all goals in one table.

Run: ``.venv/bin/python benchmarks/run_all.py`` (about 5 minutes on the 2-core machine;
``--quick`` for fewer repeats). The order is dynamics, whole case, evaluation core,
time-optimal timing, planning, load chart, sweeps, the memory of a 1 000 000-case
sweep, cold start, memory.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _harness import Goal, console, goal_table, print_machine

HERE = Path(__file__).resolve().parent

# script, repeats (full), repeats (--quick)
SCRIPTS = (
    ("bench_dynamics.py", 15, 5),
    ("bench_case.py", 15, 5),
    ("bench_core.py", 15, 5),
    ("bench_optimize.py", 7, 3),
    ("bench_plan.py", 3, 1),
    ("bench_loadchart.py", 3, 1),
    ("bench_sweep.py", 1, 1),
    ("bench_sweep_memory.py", 1, 1),
    ("bench_cold_start.py", 7, 3),
    ("bench_memory.py", 1, 1),
)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats (noisier)")
    args = parser.parse_args()
    print_machine("Machine (at the start)")
    goals: list[tuple[str, Goal]] = []
    failed = []
    start = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="hydrotraj-bench-") as tmp:
        for script, repeats, quick in SCRIPTS:
            out = Path(tmp) / f"{script}.json"
            console.rule(f"[bold]{script}")
            began = time.perf_counter()
            cmd = [
                sys.executable,
                str(HERE / script),
                "--repeats",
                str(quick if args.quick else repeats),
            ]
            proc = subprocess.run([*cmd, "--json", str(out)])
            console.print(f"[dim]{script}: {time.perf_counter() - began:.1f} s[/]")
            if proc.returncode != 0 or not out.exists():
                failed.append(script)
                continue
            for g in json.loads(out.read_text())["goals"]:
                goals.append((script, Goal(**g)))
    console.rule("[bold]summary")
    rows = [
        Goal(f"[dim]{s.removesuffix('.py')}[/] {g.name}", g.measured, g.target, g.passed, g.note)
        for s, g in goals
    ]
    console.print(goal_table(rows, f"All goals (run_all took {time.perf_counter() - start:.0f} s)"))
    if failed:
        console.print(f"[bold red]failed: {', '.join(failed)}[/]")
        sys.exit(1)


if __name__ == "__main__":
    main()
