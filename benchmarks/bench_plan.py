"""``hydrotraj plan`` beside ``hydrotraj optimize``: whole processes, side by side in one run.

Three tasks of the example crane: its own (S → M → E), S → E without M, and M passed within
0.3 m. For each, ``optimize --json`` and ``plan --json`` run round-robin (one of each per
round, so a change in the machine's load hits both alike): wall time (median) and the child's
processor time (user + system), and the durations each finds. Goal: the plan through M,
whole process, under 20 s on the 2-core machine (aim: 5 s).

Run: ``.venv/bin/python benchmarks/bench_plan.py [--repeats 3] [--json out.json]``.
"""

from __future__ import annotations

import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _harness import Goal, console, goal_table, parse_args, print_machine, titled_table, write_goals

from hydrotraj.files.examples import write_example

PLAN_GOAL_S = 20.0
PLAN_AIM_S = 5.0


def _tasks(folder: Path) -> dict[str, Path]:
    """The example's task and its two variants, written beside its machine."""
    task = folder / "task.yaml"
    data = yaml.safe_load(task.read_text())
    without = dict(data, path=[p for p in data["path"] if p["name"] != "M"])
    without["timing"] = {"fractions": [0, 1], "durations": data["timing"]["durations"]}
    within = dict(data, path=[dict(p) for p in data["path"]])
    within["path"][1]["within"] = "0.3 m"
    found = {"S → M → E": task}
    for name, content in (("S → E", without), ("M within 0.3 m", within)):
        path = folder / f"{name.split()[0].lower()}_{len(found)}.yaml"
        path.write_text(yaml.safe_dump(content, sort_keys=False))
        found[name] = path
    return found


def _run(cmd: list[str]) -> tuple[float, float, dict]:
    """(wall s, child CPU s, its JSON) of one whole process."""
    before = os.times()
    start = time.perf_counter()
    done = subprocess.run(cmd, capture_output=True, text=True, check=True)
    wall = time.perf_counter() - start
    after = os.times()
    cpu = (after.children_user - before.children_user) + (
        after.children_system - before.children_system
    )
    return wall, cpu, json.loads(done.stdout)


def main() -> None:
    args = parse_args(__doc__.splitlines()[0], repeats=3)
    print_machine("Machine")
    hydrotraj = str(Path(sys.executable).with_name("hydrotraj"))
    table = titled_table(
        "plan beside optimize (whole processes, medians)",
        "task",
        "optimize wall",
        "plan wall",
        "plan CPU",
        "optimize s",
        "plan s",
    )
    goals = []
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        machine = write_example(folder, False)[0]
        for name, task in _tasks(folder).items():
            optimize_cmd = [hydrotraj, "optimize", str(machine), str(task), "--json"]
            plan_cmd = [hydrotraj, "plan", str(machine), str(task), "--json"]
            _run(optimize_cmd)  # warm-up: files in the OS cache
            walls: dict[str, list[float]] = {"optimize": [], "plan": []}
            plan_cpu: list[float] = []
            for _ in range(args.repeats):
                wall, _, optimized = _run(optimize_cmd)
                walls["optimize"].append(wall)
                wall, cpu, planned = _run(plan_cmd)
                walls["plan"].append(wall)
                plan_cpu.append(cpu)
            plan_wall = statistics.median(walls["plan"])
            table.add_row(
                name,
                f"{statistics.median(walls['optimize']):.2f} s",
                f"{plan_wall:.2f} s",
                f"{statistics.median(plan_cpu):.2f} s",
                f"{optimized['duration_s']:.3f}" if optimized["duration_s"] else "none",
                f"{planned['duration_s']:.3f}" if planned["duration_s"] else "none",
            )
            goals.append(
                Goal(
                    f"hydrotraj plan --json ({name}), whole process",
                    f"{plan_wall:.2f} s wall, {statistics.median(plan_cpu):.2f} s CPU",
                    f"< {PLAN_GOAL_S:.0f} s (aim {PLAN_AIM_S:.0f} s)",
                    plan_wall < PLAN_GOAL_S,
                )
            )
    console.print(table)
    console.print(goal_table(goals))
    write_goals(args.json, "bench_plan.py", goals)


if __name__ == "__main__":
    main()
