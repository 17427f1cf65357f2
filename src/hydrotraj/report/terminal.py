"""Terminal view of verdicts: rich renderables in the units engineers read. Prints nothing."""

from __future__ import annotations

import math

from rich.console import Group
from rich.rule import Rule
from rich.table import Table
from rich.text import Text

from hydrotraj.feasibility import Margin, Violation
from hydrotraj.machine import Machine
from hydrotraj.pipeline import RunResult
from hydrotraj.report.common import LIMIT_TITLES, demand_and_capacity, joint_value, shortest_display


def _ratio_text(ratio: float) -> Text:
    if not math.isfinite(ratio):
        return Text("∞", style="bold red")
    style = "bold red" if ratio > 1 else ("yellow" if ratio > 0.9 else "green")
    return Text(f"{ratio:.0%}", style=style)


def _spans_text(v: Violation) -> str:
    return "\n".join(f"{a:.2f}–{b:.2f} s" for a, b in v.spans)


def _where_text(machine: Machine, v: Violation) -> str:
    """Where the worst instant is: the limited joint's position and the load's."""
    x, y, z = v.load_position
    text = f"load at ({x:.2f}, {y:.2f}, {z:.2f}) m"
    if v.joint is not None and v.joint in v.q_worst:
        kind = machine.chain.joint_kinds[machine.chain.index(v.joint)]
        text = f"{v.joint} {joint_value(kind, v.q_worst[v.joint])}, {text}"
    return text


def violations_table(run: RunResult) -> Table:
    """Every exceeded limit, worst first: what, when, by how much."""
    table = Table(title="Limits exceeded (worst first)", title_style="bold red")
    table.add_column("limit")
    table.add_column("component", style="bold", no_wrap=True)
    table.add_column("exceeded", no_wrap=True)
    table.add_column("worst", justify="right")
    table.add_column("demand", justify="right")
    table.add_column("capacity", justify="right")
    table.add_column("at", justify="right")
    for v in run.verdict.violations:
        demand, capacity = demand_and_capacity(run, v.limit, v.component, v.t_worst, v.worst_ratio)
        table.add_row(
            LIMIT_TITLES[v.limit],
            v.component,
            _spans_text(v),
            _ratio_text(v.worst_ratio),
            demand,
            capacity,
            f"{v.t_worst:.2f} s",
        )
    return table


def worst_instants(run: RunResult) -> Text:
    """One line per violation: where the machine and the load are at its worst instant."""
    machine = run.case.machine
    lines = [
        f"  {v.component} {LIMIT_TITLES[v.limit]} at {v.t_worst:.2f} s: {_where_text(machine, v)}"
        for v in run.verdict.violations
    ]
    return Text("Worst instants:\n" + "\n".join(lines), style="dim")


def margins_table(run: RunResult) -> Table:
    """Worst utilisation of every limit, worst first (100 % means at the limit)."""
    table = Table(title="Utilisation of every limit", title_style="bold")
    table.add_column("limit")
    table.add_column("component", no_wrap=True)
    table.add_column("worst", justify="right")
    table.add_column("demand", justify="right")
    table.add_column("capacity", justify="right")
    table.add_column("at", justify="right")
    for m in run.verdict.margins:
        table.add_row(*_margin_cells(run, m))
    return table


def _margin_cells(run: RunResult, m: Margin) -> tuple:
    demand, capacity = demand_and_capacity(run, m.limit, m.component, m.t_worst, m.worst_ratio)
    return (
        LIMIT_TITLES[m.limit],
        m.component,
        _ratio_text(m.worst_ratio),
        demand,
        capacity,
        f"{m.t_worst:.2f} s",
    )


def verdict_headline(run: RunResult) -> Text:
    """One line: duration and FEASIBLE / NOT FEASIBLE."""
    v = run.verdict
    word, style = ("FEASIBLE", "bold green") if v.feasible else ("NOT FEASIBLE", "bold red")
    return Text.assemble((f"{v.duration_s:g} s: ", "bold"), (word, style))


def shortest_text(run: RunResult) -> Text:
    """The shortest feasible duration under uniform time scaling, and what sets it."""
    v = run.verdict
    if v.shortest_duration_s is None:
        reason = v.shortest_reason or "not computed"
        return Text(f"No duration makes this path feasible: {reason}.", style="red")
    return Text(
        f"Shortest feasible duration (this path and profile, uniformly time-scaled): "
        f"{shortest_display(v.shortest_duration_s)}, set by {v.shortest_reason}."
    )


def run_view(run: RunResult) -> Group:
    """The whole terminal view of one run."""
    task = run.case.task
    about = f"   {task.name} · {task.trajectory.profile} · {len(run.t)} samples"
    parts = [Rule(Text.assemble(verdict_headline(run), (about, "dim")), align="left")]
    parts.append(shortest_text(run))
    if run.verdict.violations:
        parts += [violations_table(run), worst_instants(run)]
    parts.append(margins_table(run))
    return Group(*parts)
