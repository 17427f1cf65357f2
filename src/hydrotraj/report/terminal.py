"""Terminal view of verdicts: rich renderables in the units engineers read. Prints nothing."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from rich.console import Group
from rich.rule import Rule
from rich.table import Table
from rich.text import Text

from hydrotraj.case import Case
from hydrotraj.limits import TITLES
from hydrotraj.plant.plant import Layout
from hydrotraj.report.common import demand_and_capacity, shortest_display
from hydrotraj.result import Result
from hydrotraj.text import printable
from hydrotraj.units import joint_value
from hydrotraj.verdict import Margin, Violation

if TYPE_CHECKING:
    from hydrotraj.optimal.free_timing import FreeTiming
    from hydrotraj.optimal.run import OptimalRun
    from hydrotraj.sizing import Sizing


def _ratio_text(ratio: float) -> Text:
    if not math.isfinite(ratio):
        return Text("∞", style="bold red")
    style = "bold red" if ratio > 1 else ("yellow" if ratio > 0.9 else "green")
    return Text(f"{ratio:.0%}", style=style)


def _spans_text(v: Violation) -> str:
    return "\n".join(f"{a:.2f}–{b:.2f} s" for a, b in v.spans)


def _where_text(layout: Layout, v: Violation) -> str:
    """Where the worst instant is: the limited joint's position and the load point's (the
    load's centre of mass; the load link's origin for the bare machine)."""
    x, y, z = v.load_position
    text = f"load point at ({x:.2f}, {y:.2f}, {z:.2f}) m"
    if v.joint is not None and v.joint in v.q_worst:
        text = f"{v.joint} {joint_value(layout.joint_kind(v.joint), v.q_worst[v.joint])}, {text}"
    return text


def violations_table(run: Result) -> Table:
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
        demand, capacity = demand_and_capacity(run, v.limit, v.component, v.sample)
        table.add_row(
            TITLES[v.limit],
            v.component,
            _spans_text(v),
            _ratio_text(v.worst_ratio),
            demand,
            capacity,
            f"{v.t_worst:.2f} s",
        )
    return table


def worst_instants(run: Result) -> Text:
    """One line per violation: where the machine and the load are at its worst instant."""
    lines = [
        f"  {v.component} {TITLES[v.limit]} at {v.t_worst:.2f} s: {_where_text(run.layout, v)}"
        for v in run.verdict.violations
    ]
    return Text("Worst instants:\n" + "\n".join(lines), style="dim")


def margins_table(run: Result) -> Table:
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


def _margin_cells(run: Result, m: Margin) -> tuple:
    demand, capacity = demand_and_capacity(run, m.limit, m.component, m.sample)
    return (
        TITLES[m.limit],
        m.component,
        _ratio_text(m.worst_ratio),
        demand,
        capacity,
        f"{m.t_worst:.2f} s",
    )


def verdict_headline(run: Result) -> Text:
    """One line: duration and FEASIBLE / NOT FEASIBLE."""
    v = run.verdict
    word, style = ("FEASIBLE", "bold green") if v.feasible else ("NOT FEASIBLE", "bold red")
    return Text.assemble((f"{v.duration_s:g} s: ", "bold"), (word, style))


def shortest_text(run: Result) -> Text:
    """The shortest feasible duration under uniform time scaling, and what sets it."""
    v = run.verdict
    if v.shortest_duration_s is None:
        if not v.shortest_reason:
            return Text("Shortest feasible duration: not computed.", style="dim")
        if v.feasible:
            return Text(f"No shortest duration: {v.shortest_reason}.")
        return Text(f"No duration makes this path feasible: {v.shortest_reason}.", style="red")
    return Text(
        f"Shortest feasible duration (this path and profile, uniformly time-scaled): "
        f"{shortest_display(v.shortest_duration_s)}, set by {v.shortest_reason}."
    )


def run_view(case: Case, run: Result) -> Group:
    """The whole terminal view of one run of a case."""
    about = f"   {printable(case.task.name)} · {run.trajectory.label} · {len(run.t)} samples"
    parts = [Rule(Text.assemble(verdict_headline(run), (about, "dim")), align="left")]
    parts.append(shortest_text(run))
    parts += [Text(f"Note: {printable(note)}.", style="yellow") for note in run.verdict.notes]
    if run.verdict.violations:
        parts += [violations_table(run), worst_instants(run)]
    parts.append(margins_table(run))
    return Group(*parts)


def active_table(run: OptimalRun) -> Table:
    """Where along the path which limit sets the pace of the time-optimal motion."""
    table = Table(title="What sets the pace (limit at ≥ 99 % of capacity)", title_style="bold")
    table.add_column("path s", justify="right", no_wrap=True)
    table.add_column("time", justify="right", no_wrap=True)
    table.add_column("component", style="bold", no_wrap=True)
    table.add_column("limit")
    for span in run.active:
        table.add_row(
            f"{span.s_start:.3f}–{span.s_end:.3f}",
            f"{span.t_start:.2f}–{span.t_end:.2f} s",
            span.component,
            TITLES.get(span.limit, span.limit),
        )
    return table


def comparison_text(run: OptimalRun) -> Text:
    """The time-optimal duration against the task's profile uniformly time-scaled."""
    uniform = run.uniform.verdict
    label = run.uniform.trajectory.label
    if uniform.shortest_duration_s is None or run.duration_s is None:
        return Text(f"The task's {label} profile: {uniform.shortest_reason or 'no duration'}.")
    saving = 1.0 - run.duration_s / uniform.shortest_duration_s
    return Text(
        f"The task's {label} profile, uniformly time-scaled, needs "
        f"{shortest_display(uniform.shortest_duration_s)} (set by {uniform.shortest_reason}): "
        f"the time-optimal motion takes {saving:.1%} less."
    )


def optimal_view(case: Case, run: OptimalRun) -> Group:
    """The terminal view of a time-optimal run."""
    about = f"   {printable(case.task.name)} · time-optimal along the task's path"
    if run.duration_s is None:
        head = Text.assemble(("Time-optimal: ", "bold"), ("NONE", "bold red"))
        parts = [Rule(Text.assemble(head, (about, "dim")), align="left")]
        parts.append(Text(f"{printable(run.reason)}.", style="red"))
        return Group(*parts)
    samples = len(run.result.t)
    head = Text.assemble(
        ("Time-optimal: ", "bold"),
        (f"{shortest_display(run.duration_s)} ", "bold"),
        ("FEASIBLE", "bold green"),
        (f" (re-checked at {samples:,} samples)", "dim"),
    )
    parts = [Rule(Text.assemble(head, (about, "dim")), align="left"), comparison_text(run)]
    parts += [
        Text(f"Note: {printable(note)}.", style="yellow") for note in run.result.verdict.notes
    ]
    parts += [active_table(run), margins_table(run.result)]
    return Group(*parts)


def _fractions_text(fractions: tuple[float, ...]) -> str:
    return ", ".join(f"{f:.1%}" for f in fractions[1:-1]) or "(no via point)"


def _seconds(duration_s: float | None) -> str:
    return "none" if duration_s is None else shortest_display(duration_s)


def free_timing_table(found: FreeTiming) -> Table:
    """The task's via fractions and the two searched ones, with both durations each."""
    table = Table(
        title="Via-point timing (fractions of the duration, 5 %–95 %)", title_style="bold"
    )
    table.add_column("timing")
    table.add_column("via points at", no_wrap=True)
    table.add_column("uniformly scaled", justify="right")
    table.add_column("time-optimal", justify="right")
    table.add_row(
        "the task's",
        _fractions_text(found.task.fractions),
        _seconds(found.task.duration_s),
        _seconds(found.task_optimal.duration_s),
    )
    table.add_row(
        "(a) best for the task's profile",
        _fractions_text(found.uniform.fractions) if found.uniform.duration_s else "none works",
        Text(_seconds(found.uniform.duration_s), style="bold"),
        "",
    )
    table.add_row(
        "(b) best time-optimal",
        _fractions_text(found.optimal_fractions) if found.optimal.duration_s else "none works",
        _seconds(found.optimal.uniform.verdict.shortest_duration_s),
        Text(_seconds(found.optimal.duration_s), style="bold"),
    )
    return table


def free_timing_view(case: Case, found: FreeTiming) -> Group:
    """The via-point search's table, then the time-optimal run at (b)'s fractions."""
    return Group(free_timing_table(found), optimal_view(case, found.optimal))


_PARAMETER_NAMES = {
    "relief_pressure": "relief",
    "max_flow": "max flow",
    "max_power": "max power",
    "displacement": "displacement",
    "bore": "bore",
}


def needs_table(sizing: Sizing) -> Table:
    """Per exceeded limit, each parameter value that alone removes it."""
    table = Table(title="What removes each violation, one parameter at a time", title_style="bold")
    table.add_column("exceeded", style="bold")
    table.add_column("parameter", no_wrap=True)
    table.add_column("now", justify="right", no_wrap=True)
    table.add_column("needed", justify="right", no_wrap=True)
    table.add_column("change", justify="right", no_wrap=True)
    for need in sizing.needs:
        row = need.to_dict()
        table.add_row(
            f"{need.component} {TITLES.get(need.limit, need.limit)}",
            _PARAMETER_NAMES.get(need.parameter.rsplit(".", 1)[-1], need.parameter),
            row["now"],
            row["needed"],
            f"{need.change:+.1%}",
        )
    return table


def proposal_table(sizing: Sizing) -> Table:
    """The combined proposal as written, against today's values."""
    proposal = sizing.proposal
    assert proposal is not None
    now = proposal.now
    table = Table(title="Combined proposal (pressures held at their ratings)", title_style="bold")
    table.add_column("parameter", no_wrap=True)
    table.add_column("now", justify="right", no_wrap=True)
    table.add_column("proposed", justify="right", no_wrap=True)
    for path, value in proposal.changes.items():
        table.add_row(path, now.get(path, ""), Text(value, style="bold"))
    return table


def sizing_view(case: Case, sizing: Sizing) -> Group:
    """The terminal view of ``hydrotraj size``."""
    target = f"{sizing.duration_s:g} s"
    about = f"   {printable(case.task.name)} · {sizing.result.trajectory.label}"
    if sizing.result.verdict.feasible:
        head = Text.assemble((f"{target}: ", "bold"), ("FEASIBLE as it is", "bold green"))
        parts = [Rule(Text.assemble(head, (about, "dim")), align="left")]
        parts.append(Text("Nothing to change."))
    else:
        head = Text.assemble((f"{target}: ", "bold"), ("NOT FEASIBLE as it is", "bold red"))
        parts = [Rule(Text.assemble(head, (about, "dim")), align="left"), needs_table(sizing)]
        if sizing.unresolved:
            parts.append(
                Text(
                    "No combined proposal: not a matter of size: "
                    + "; ".join(printable(u) for u in sizing.unresolved)
                    + ".",
                    style="red",
                )
            )
        if sizing.proposal is not None:
            worst = max(m.worst_ratio for m in sizing.proposal.result.verdict.margins)
            parts += [
                proposal_table(sizing),
                Text(
                    f"Checked: FEASIBLE at {target} with the proposal "
                    f"(worst utilisation {worst:.1%}).",
                    style="green",
                ),
            ]
    parts.append(_as_it_is_text(sizing))
    return Group(*parts)


def _as_it_is_text(sizing: Sizing) -> Text:
    lines = ["With the machine as it is:"]
    target = f"{sizing.duration_s:g} s"
    if sizing.load_kg is not None:
        if sizing.largest_load_kg is None:
            lines.append(f"  the largest load in {target}: {sizing.load_reason}")
        else:
            lines.append(
                f"  the largest load in {target}: {sizing.largest_load_kg:,.1f} kg "
                f"(the task's: {sizing.load_kg:,.1f} kg)"
            )
    what = "the task's load needs" if sizing.load_kg is not None else "the task needs"
    lines.append(
        f"  {what} {_seconds(sizing.shortest_s)} with its "
        f"{sizing.result.trajectory.label} profile, {_seconds(sizing.optimal_s)} time-optimal"
    )
    return Text("\n".join(lines))


def sweep_summary(study, frame, summary, folder) -> Group:
    """The end of a sweep: what ran, and the results in a few numbers."""
    table = Table(title="Sweep", title_style="bold", show_header=False)
    table.add_column(style="bold")
    table.add_column(justify="right")
    table.add_row("cases", f"{summary.total:,}")
    table.add_row("computed now", f"{summary.computed:,}")
    table.add_row("found done before", f"{summary.resumed:,}")
    if len(frame):
        feasible = int(frame["feasible"].sum())
        table.add_row("feasible", f"{feasible:,} ({feasible / len(frame):.0%})")
        errors = int((frame["error"] != "").sum())
        if errors:
            table.add_row("not evaluated (e.g. a path point out of reach)", f"{errors:,}")
        shortest = frame["shortest_duration_s"].dropna()
        if len(shortest):
            table.add_row("shortest duration", f"{shortest.min():.2f} s … {shortest.max():.2f} s")
        judged = frame[~frame["feasible"] & (frame["error"] == "")]
        limits = judged["worst_component"] + " " + judged["worst_limit"]
        if len(limits):
            top = limits.value_counts().head(3)
            table.add_row("most often exceeded", ", ".join(f"{k} ({v})" for k, v in top.items()))
    where = Text(f"results: {printable(str(folder))}/cases (Parquet, one row per case)")
    return Group(table, where)
