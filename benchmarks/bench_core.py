"""The evaluation core in a loop: one parameter changed, against a plain evaluation and RNEA.

What a study pays per case, on the example at N = 1 000 samples (6 s, ``np.linspace``), all
timed round-robin in one run:

- the two batched RNEA passes inside an evaluation (tau and its static part), alone;
- a plain evaluation with the IK cached: sample the path (``case.trajectory``) + ``evaluate``;
  and ``evaluate`` alone on a ready trajectory;
- the same with one parameter changed through ``Params.replace`` before every evaluation
  (a new value each call, cycling through 64 values, more than the per-thread memo holds, so
  a load change rebuilds its model with the load attached every time): a cylinder's bore, a
  pump's maximum flow, a pump's relief pressure, the load's mass; and, for information, the
  load's centre of mass, which moves the IK solutions and so solves them again.

- the same plain evaluation of the example's load-sensing variant
  (tests/data/load_sensing/machine.yaml: the same crane, its pumps ``type: load_sensing`` with
  sections and counterbalance valves), and of each with its energy per cycle asked for.

Goals: one parameter changed ≤ 1.2× a plain evaluation; a plain evaluation ≤ 2× the two
RNEA passes; the load-sensing circuit's evaluation ≤ 1.3× the ideal circuit's.

Run: ``.venv/bin/python benchmarks/bench_core.py [--repeats 15] [--json out.json]``.
"""

from __future__ import annotations

import dataclasses
import itertools
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _harness import (
    Goal,
    console,
    fmt_spread,
    goal_table,
    measure_interleaved,
    parse_args,
    print_machine,
    titled_table,
    write_goals,
)

from hydrotraj.api import load_case
from hydrotraj.evaluation import evaluate
from hydrotraj.physics.dynamics import dynamics_of

N = 1_000
DURATION = 6.0
CHANGE_GOAL = 1.2
RNEA_GOAL = 2.0
LOAD_SENSING_GOAL = 1.3
LOAD_SENSING = Path(__file__).resolve().parents[1] / "tests/data/load_sensing/machine.yaml"
CALLS_PER_SAMPLE = 20
"""Each timed sample is this many calls: single calls of ~2 ms are too short to time alone."""

# (label, parameter path, 64 values in SI units, part of the goal?)
CHANGES = (
    ("cylinder bore", "actuators.lift_cylinder.bore", np.linspace(0.095, 0.125, 64), True),
    ("pump max flow", "pumps.main_pump.max_flow", np.linspace(1.8e-3, 2.4e-3, 64), True),
    ("pump relief", "pumps.main_pump.relief_pressure", np.linspace(2.2e7, 2.6e7, 64), True),
    ("load mass", "load.mass", np.linspace(600.0, 1000.0, 64), True),
    (
        "load centre of mass (IK again)",
        "load.com",
        [(0.0, 0.0, z) for z in np.linspace(0.85, 0.95, 64)],
        False,
    ),
)


def main() -> None:
    args = parse_args(__doc__.splitlines()[0])
    print_machine("Machine")
    case = load_case(None, None)
    plant, params = case.plant, case.params
    t = np.linspace(0.0, DURATION, N)
    trajectory = case.trajectory(DURATION, t=t)
    coupling = plant.coupling
    q, qd, qdd = (coupling.full(trajectory.q), coupling.full_rate(trajectory.qd),
                  coupling.full_rate(trajectory.qdd))  # fmt: skip
    rest = np.zeros_like(qd)
    dynamics = dynamics_of(plant, params.load)

    def repeat(fn):
        def many() -> None:
            for _ in range(CALLS_PER_SAMPLE):
                fn()

        return many

    candidates = {
        "two batched RNEA passes": repeat(
            lambda: (dynamics.rnea(q, qd, qdd), dynamics.rnea(q, rest, rest))
        ),
        "evaluate (trajectory ready)": repeat(lambda: evaluate(plant, params, trajectory)),
        "plain: sample + evaluate": repeat(
            lambda: evaluate(plant, params, case.trajectory(DURATION, t=t))
        ),
    }
    sensing = load_case(LOAD_SENSING, None)
    sensing_trajectory = sensing.trajectory(DURATION, t=t)
    candidates["load sensing: sample + evaluate"] = repeat(
        lambda: evaluate(sensing.plant, sensing.params, sensing.trajectory(DURATION, t=t))
    )
    candidates["plain + energy per cycle"] = repeat(
        lambda: evaluate(plant, params, case.trajectory(DURATION, t=t)).energy
    )
    candidates["load sensing + energy per cycle"] = repeat(
        lambda: evaluate(sensing.plant, sensing.params, sensing_trajectory).energy
    )
    for label, path, values, _ in CHANGES:
        cycle = itertools.cycle(values)

        def changed(path=path, cycle=cycle) -> None:
            new = params.replace(path, next(cycle))
            evaluate(plant, new, dataclasses.replace(case, params=new).trajectory(DURATION, t=t))

        candidates[f"changed {label}: replace + sample + evaluate"] = repeat(changed)
    stats = measure_interleaved(candidates, repeats=args.repeats, warmup=2)
    per_call = {name: s.median / CALLS_PER_SAMPLE for name, s in stats.items()}

    table = titled_table(
        f"One evaluation of the example, N = {N:,}, {DURATION:g} s (median of {args.repeats} "
        f"samples of {CALLS_PER_SAMPLE} calls, round-robin)",
        "what",
        "ms / evaluation",
        "IQR",
        "× plain",
        "× RNEA",
    )
    plain, rnea = per_call["plain: sample + evaluate"], per_call["two batched RNEA passes"]
    for name, seconds in per_call.items():
        table.add_row(
            name,
            f"{seconds * 1e3:.3f}",
            fmt_spread(stats[name]),
            f"{seconds / plain:.2f}",
            f"{seconds / rnea:.2f}",
        )
    console.print(table)

    goals = [
        Goal(
            "plain evaluation (IK cached) vs the two RNEA passes in it",
            f"{plain / rnea:.2f}×",
            f"≤ {RNEA_GOAL:g}×",
            plain / rnea <= RNEA_GOAL,
            f"{plain * 1e3:.2f} ms vs {rnea * 1e3:.2f} ms; evaluate alone "
            f"{per_call['evaluate (trajectory ready)'] * 1e3:.2f} ms",
        )
    ]
    for label, _, _, is_goal in CHANGES:
        seconds = per_call[f"changed {label}: replace + sample + evaluate"]
        goals.append(
            Goal(
                f"one parameter changed: {label}" + ("" if is_goal else " (info)"),
                f"{seconds / plain:.2f}×",
                f"≤ {CHANGE_GOAL:g}×" if is_goal else "(no target)",
                seconds / plain <= CHANGE_GOAL if is_goal else None,
                f"{seconds * 1e3:.2f} ms vs plain {plain * 1e3:.2f} ms",
            )
        )
    sensing_s = per_call["load sensing: sample + evaluate"]
    goals.append(
        Goal(
            "load-sensing circuit vs the ideal one (sample + evaluate)",
            f"{sensing_s / plain:.2f}×",
            f"≤ {LOAD_SENSING_GOAL:g}×",
            sensing_s / plain <= LOAD_SENSING_GOAL,
            f"{sensing_s * 1e3:.2f} ms vs {plain * 1e3:.2f} ms; with the energy per cycle "
            f"{per_call['load sensing + energy per cycle'] * 1e3:.2f} ms vs "
            f"{per_call['plain + energy per cycle'] * 1e3:.2f} ms",
        )
    )
    console.print(goal_table(goals, "Evaluation-core goals"))
    write_goals(args.json, "bench_core", goals)


if __name__ == "__main__":
    main()
