"""Whole case: one ``check`` of the example per duration, no figures.

A check of one duration of a case read once: a fresh plant scratch (the load attached to a copy
of the model, its pools, the IK at the path points: ``prepare``), then ``api.check(case, T,
shortest=False)`` (trajectory, dynamics, hydraulics, verdict; wrenches=False as ``check
--json`` does); ``+ shortest`` adds the shortest feasible duration and its confirming
re-check. Reading and validating the YAML files is timed apart, as is the check alone with the
IK cached (what a sweep over durations of one case pays). For each of the task's durations, at
the task's own sampling and at N = 1 000 samples (explicit instants ``np.linspace(0, T,
1000)``).

Then a stage breakdown (N = 1 000): the stage functions are wrapped with timers where they are
called from, for a separate pass (the headline figures are unwrapped).

The IK of the example's three path points alone, side by side in one run: the closed form
(motion/ik_closed.py; the structure recognised once per loaded model, and once more with it
recognised anew), and the numerical search forced by ``ik.numerical_only()``; the whole check
is also timed with the search forced, so the table shows what the closed form saves.

Run: ``.venv/bin/python benchmarks/bench_case.py [--repeats 15] [--json out.json]``.
"""

from __future__ import annotations

import dataclasses
import importlib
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

from hydrotraj import api
from hydrotraj.files import build
from hydrotraj.motion import ik, ik_closed
from hydrotraj.motion.timelaw import UniformTimeLaw
from hydrotraj.shortest import shortest_duration

N_GOAL = 1_000
GOAL_MS = 5.0
IK_GOAL_MS = 2.0

# (module, function as that module calls it) -> stage
STAGES = {
    ("hydrotraj.plant.plant", "attach_load"): "prepare: the load attached to a model copy",
    ("hydrotraj.motion.path", "solve_path_with_notes"): "prepare: IK at the path points",
    ("hydrotraj.case", "sample"): "trajectory",
    ("hydrotraj.physics.state", "inverse_dynamics"): "dynamics (2 batched RNEA passes)",
    ("hydrotraj.physics.state", "actuator_models"): "hydraulics: actuator models",
    ("hydrotraj.physics.state", "fed_sections"): "hydraulics: the pumps' sections",
    ("hydrotraj.evaluation", "collect_limits"): "limits: ratio series",
    ("hydrotraj.evaluation", "judge"): "verdict: judge",
    ("hydrotraj.evaluation", "_with_poses"): "verdict: poses of violations",
}


def load_spec():
    """The example machine and task, read and validated (what ``load_case`` does first)."""
    return build.example_machine_spec(), build.example_task_spec()


def prepare(case: api.Case) -> api.Case:
    """The case with an empty scratch, its IK solved: the load attached to a fresh copy of the
    model, the IK at the path points (the Pinocchio chain is built once, as a study does)."""
    fresh = dataclasses.replace(case, plant=dataclasses.replace(case.plant))
    fresh.path()
    return fresh


def evaluated(case: api.Case, duration: float, t: np.ndarray | None) -> api.Result:
    """The task's profile over ``duration`` (at ``t``, or the task's sampling), evaluated."""
    return api.evaluate(case.plant, case.params, case.trajectory(duration, t=t))


def checked(case: api.Case, duration: float, t: np.ndarray | None) -> api.Result:
    """``api.check`` (with the shortest duration and its re-check), also at explicit instants."""
    if t is None:
        return api.check(case, duration)
    result = evaluated(case, duration, t)
    law = UniformTimeLaw(duration)
    rate = case.task.sample_rate_hz
    found = shortest_duration(case.plant, case.params, case.path(), law, rate, result.limits)
    return result.with_verdict(result.verdict.with_shortest(found.duration_s, found.reason))


def numerically(fn: Callable[[], object]) -> Callable[[], object]:
    """``fn`` with every IK point solved by the numerical search (the closed form off)."""

    def forced() -> object:
        with ik.numerical_only():
            return fn()

    return forced


def ik_table(case: api.Case, repeats: int) -> tuple[Table, Goal]:
    """The IK of the task's path points alone: closed form (structure known; recognised
    anew) against the numerical search, round-robin."""
    plant, task = case.plant, case.task
    loaded = plant.loaded_model(case.params.load)
    branch = ik.branch_signs(plant, task.branch)
    held = ik.held_columns(plant, task.redundancy)

    def solve() -> object:
        return ik.solve_path_with_notes(plant, loaded, task.targets, branch, held)

    def recognised_anew() -> object:
        ik_closed._CACHE.pop(loaded, None)
        return solve()

    stats = measure_interleaved(
        {"closed": solve, "anew": recognised_anew, "numerical": numerically(solve)},
        repeats=repeats * 4,
        warmup=3,
    )
    crane = ik_closed.crane_of(plant, loaded)
    form = "not recognised" if crane is None else f"form '{crane.form}'"
    table = titled_table(
        f"IK of the example's {len(task.targets)} path points ({form}; median of "
        f"{repeats * 4}, round-robin)",
        "IK",
        "ms",
        "IQR",
    )
    rows = (
        ("closed form (structure recognised once per loaded model)", "closed"),
        ("closed form, structure recognised anew", "anew"),
        ("numerical search (ik.numerical_only())", "numerical"),
    )
    for label, key in rows:
        table.add_row(label, f"{stats[key].median * 1e3:.3f}", fmt_spread(stats[key]))
    closed = stats["anew"].median * 1e3
    goal = Goal(
        f"IK of the example's {len(task.targets)} path points",
        f"{closed:.2f} ms",
        f"< {IK_GOAL_MS:g} ms",
        closed < IK_GOAL_MS,
        f"numerical search {stats['numerical'].median * 1e3:.2f} ms",
    )
    return table, goal


def breakdown(
    case: api.Case, duration: float, t: np.ndarray, repeats: int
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

    for key in STAGES:
        module = importlib.import_module(key[0])
        originals[key] = (module, getattr(module, key[1]))
        setattr(module, key[1], timed(key, originals[key][1]))
    try:
        for i in range(repeats + 3):
            spent.clear()
            start = time.perf_counter()
            evaluated(prepare(case), duration, t)
            if i >= 3:  # warm-up runs first
                totals.append(time.perf_counter() - start)
                for key in originals:
                    per_run[key].append(spent.get(key, 0.0))
    finally:
        for key, (module, fn) in originals.items():
            setattr(module, key[1], fn)
    return {key: statistics.median(v) for key, v in per_run.items()}, statistics.median(totals)


def main() -> None:
    args = parse_args(__doc__.splitlines()[0])
    print_machine("Machine")
    config_stats = measure(load_spec, repeats=args.repeats, warmup=2)
    plant_stats = measure(lambda: build.case_from_specs(*load_spec()), args.repeats, warmup=2)
    machine, task = load_spec()
    case = prepare(build.case_from_specs(machine, task))
    durations = case.task.durations_s
    rate = case.task.sample_rate_hz

    table = Table(
        title=f"One check of the example per duration (median of {args.repeats}; "
        "check = prepare + evaluate: plant, IK, trajectory, dynamics, hydraulics, verdict; "
        "no figures, "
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
        ("check, numerical IK ms", "right"),
        ("check + shortest ms", "right"),
        ("check µs/sample", "right"),
        ("evaluate µs/sample", "right"),
        ("verdict", "left"),
    ):
        table.add_column(col, justify=justify)
    goals = []
    for duration in durations:
        default_n = len(case.trajectory(duration).t)
        for label, t in (
            (f"task's {rate:g} Hz", None),
            ("linspace", np.linspace(0.0, duration, N_GOAL)),
        ):
            n = default_n if t is None else len(t)

            stats = measure_interleaved(
                {
                    "prepare": lambda: prepare(case),
                    "evaluate": lambda d=duration, t=t: evaluated(case, d, t),
                    "check": lambda d=duration, t=t: evaluated(prepare(case), d, t),
                    "check_numerical": numerically(
                        lambda d=duration, t=t: evaluated(prepare(case), d, t)
                    ),
                    "check_shortest": lambda d=duration, t=t: checked(prepare(case), d, t),
                },
                repeats=args.repeats,
                warmup=3,
            )
            run = checked(case, duration, t)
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
                f"{stats['check_numerical'].median * 1e3:.2f}",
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
                        f"shortest duration {stats['check_shortest'].median * 1e3:.2f} ms; "
                        f"with the numerical IK {stats['check_numerical'].median * 1e3:.2f} ms",
                    )
                )
    console.print(table)
    console.print(
        f"Reading and validating the two YAML files (specs): "
        f"{config_stats.median * 1e3:.2f} ms median; building the plant from them: "
        f"{plant_stats.median * 1e3:.2f} ms; neither is part of the figures above."
    )

    solved, ik_goal = ik_table(case, args.repeats)
    console.print(solved)
    goals.append(ik_goal)

    for duration in durations:
        t = np.linspace(0.0, duration, N_GOAL)
        spent, total = breakdown(case, duration, t, args.repeats * 4)
        split = titled_table(
            f"Where a check goes: {duration:g} s, N = {N_GOAL:,} "
            f"(medians of {args.repeats * 4}, stage functions wrapped with timers)",
            "stage",
            "ms / case",
            "share",
        )
        for key, label in STAGES.items():
            if spent.get(key):
                split.add_row(label, f"{spent[key] * 1e3:.3f}", f"{spent[key] / total:.0%}")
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
