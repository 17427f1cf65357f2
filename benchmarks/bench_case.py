"""Whole case: one ``check`` evaluation of the example per duration, no figures.

A check of one duration is ``pipeline.prepare`` (load attached, IK at the path points,
dynamics pools built) followed by ``pipeline.evaluate`` (trajectory, dynamics, hydraulics,
verdict, shortest duration; wrenches=False as ``check --json`` does). Reading and validating
the YAML files is timed apart (``config``), as is evaluate alone (what a sweep over durations
of one case pays). For each of the task's durations, at the task's own sampling and at
N = 1 000 samples (explicit instants ``np.linspace(0, T, 1000)``).

Then a stage breakdown of evaluate (N = 1 000): the pipeline module's stage functions are
wrapped with timers for a separate pass (the headline figures are unwrapped).

Run: ``.venv/bin/python benchmarks/bench_case.py [--repeats 15] [--json out.json]``.
"""

from __future__ import annotations

import statistics
import sys
import time
from collections import defaultdict
from collections.abc import Callable
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _harness import (
    Goal,
    console,
    fmt_spread,
    goal_table,
    measure,
    measure_interleaved,
    parse_args,
    print_machine,
    titled_table,
    write_goals,
)
from rich.table import Table

from hydrotraj import config, pipeline
from hydrotraj.machine import example_machine

N_GOAL = 1_000
GOAL_MS = 5.0

# Stage functions as pipeline.py calls them (names looked up in the pipeline module).
STAGES = {
    "attach_load": "prepare: attach load",
    "branch_signs": "prepare: IK branch signs",
    "solve_point": "prepare: IK at the path points",
    "Dynamics": "prepare: Dynamics(loaded)",
    "plan": "trajectory",
    "inverse_dynamics": "dynamics",
    "actuator_demand": "hydraulics: actuators",
    "pump_demand": "hydraulics: pumps",
    "limit_series": "verdict: limit series",
    "judge": "verdict: judge",
    "_with_poses": "verdict: poses of violations",
    "_scaling_limits": "shortest: limits",
    "shortest_scale": "shortest: scale factor",
}


def load_spec():
    """The example machine and task, read and validated (what ``load_case`` does first)."""
    machine = example_machine()
    source = "example task.yaml"
    task = config.task_from_dict(
        config.parse_yaml(config.example_text("task.yaml"), source), source
    )
    return machine, task


def breakdown(
    machine, task, duration: float, t: np.ndarray, repeats: int
) -> tuple[dict[str, float], float]:
    """Median seconds per check spent in each stage function, and the median total per check.

    Medians, not means: a busy neighbour on a 2-core machine makes long outliers.
    """
    spent: dict[str, float] = defaultdict(float)
    per_run: dict[str, list[float]] = defaultdict(list)
    totals: list[float] = []
    originals = {}

    def timed(name: str, fn: Callable) -> Callable:
        def wrapper(*args, **kwargs):
            start = time.perf_counter()
            try:
                return fn(*args, **kwargs)
            finally:
                spent[name] += time.perf_counter() - start

        return wrapper

    for name in STAGES:
        if hasattr(pipeline, name):
            originals[name] = getattr(pipeline, name)
            setattr(pipeline, name, timed(name, originals[name]))
    try:
        for i in range(repeats + 3):
            spent.clear()
            start = time.perf_counter()
            pipeline.evaluate(pipeline.prepare(machine, task), duration, t=t)
            if i >= 3:  # warm-up runs first
                totals.append(time.perf_counter() - start)
                for name in originals:
                    per_run[name].append(spent.get(name, 0.0))
    finally:
        for name, fn in originals.items():
            setattr(pipeline, name, fn)
    return {name: statistics.median(v) for name, v in per_run.items()}, statistics.median(totals)


def main() -> None:
    args = parse_args(__doc__.splitlines()[0])
    print_machine("Machine")
    config_stats = measure(load_spec, repeats=args.repeats, warmup=2)
    machine, task = load_spec()
    case = pipeline.prepare(machine, task)
    durations = case.task.timing.total_durations()
    rate = case.task.trajectory.sample_rate

    table = Table(
        title=f"One check of the example per duration (median of {args.repeats}; "
        "check = prepare + evaluate: IK, trajectory, dynamics, hydraulics, verdict; no figures, "
        "wrenches=False; '+ shortest' adds the shortest feasible duration and its re-check)",
        title_justify="left",
    )
    for col, justify in (
        ("duration", "right"),
        ("sampling", "left"),
        ("N", "right"),
        ("prepare (IK) ms", "right"),
        ("evaluate ms", "right"),
        ("check ms", "right"),
        ("IQR", "right"),
        ("check + shortest ms", "right"),
        ("check µs/sample", "right"),
        ("evaluate µs/sample", "right"),
        ("verdict", "left"),
    ):
        table.add_column(col, justify=justify)
    goals = []
    for duration in durations:
        default_n = len(pipeline.evaluate(case, duration).t)
        for label, t in (
            (f"task's {rate:g} Hz", None),
            ("linspace", np.linspace(0.0, duration, N_GOAL)),
        ):
            n = default_n if t is None else len(t)
            stats = measure_interleaved(
                {
                    "prepare": lambda: pipeline.prepare(machine, task),
                    "evaluate": lambda d=duration, t=t: pipeline.evaluate(
                        case, d, t=t, shortest=False
                    ),
                    "check": lambda d=duration, t=t: pipeline.evaluate(
                        pipeline.prepare(machine, task), d, t=t, shortest=False
                    ),
                    "check_shortest": lambda d=duration, t=t: pipeline.evaluate(
                        pipeline.prepare(machine, task), d, t=t
                    ),
                },
                repeats=args.repeats,
                warmup=3,
            )
            run = pipeline.evaluate(case, duration, t=t)
            v = run.verdict
            shortest = (
                f", shortest {v.shortest_duration_s:.2f} s"
                if v.shortest_duration_s is not None
                else ""
            )
            check = stats["check"].median
            table.add_row(
                f"{duration:g} s",
                label,
                f"{n:,}",
                f"{stats['prepare'].median * 1e3:.2f}",
                f"{stats['evaluate'].median * 1e3:.2f}",
                f"{check * 1e3:.2f}",
                fmt_spread(stats["check"]),
                f"{stats['check_shortest'].median * 1e3:.2f}",
                f"{check / n * 1e6:.2f}",
                f"{stats['evaluate'].median / n * 1e6:.2f}",
                ("feasible" if v.feasible else f"{len(v.violations)} violation(s)") + shortest,
            )
            if t is not None:
                goals.append(
                    Goal(
                        f"check, {duration:g} s, N={n:,}: prepare + evaluate",
                        f"{check * 1e3:.2f} ms",
                        f"< {GOAL_MS:g} ms",
                        check * 1e3 < GOAL_MS,
                        f"evaluate alone {stats['evaluate'].median * 1e3:.2f} ms; with the "
                        f"shortest duration {stats['check_shortest'].median * 1e3:.2f} ms",
                    )
                )
    console.print(table)
    console.print(
        f"Reading + validating the two YAML files and building the machine (config): "
        f"{config_stats.median * 1e3:.2f} ms median, not part of the figures above."
    )

    for duration in durations:
        t = np.linspace(0.0, duration, N_GOAL)
        spent, total = breakdown(machine, task, duration, t, args.repeats * 4)
        split = titled_table(
            f"Where a check goes: {duration:g} s, N = {N_GOAL:,} "
            f"(medians of {args.repeats * 4}, stage functions wrapped with timers)",
            "stage",
            "ms / case",
            "share",
        )
        for name, label in STAGES.items():
            if name in spent:
                split.add_row(label, f"{spent[name] * 1e3:.3f}", f"{spent[name] / total:.0%}")
        rest = total - sum(spent.values())
        split.add_row(
            "glue (rest of prepare/evaluate; total − Σ medians)",
            f"{rest * 1e3:.3f}",
            f"{rest / total:.0%}",
        )
        split.add_row("[bold]total[/]", f"[bold]{total * 1e3:.3f}[/]", "100%")
        console.print(split)

    console.print(goal_table(goals, "Whole-case goals"))
    write_goals(args.json, "bench_case", goals)


if __name__ == "__main__":
    main()
