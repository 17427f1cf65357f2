"""Terminal view of verdicts: rich renderables in the units engineers read. Prints nothing.

Everything fits the width it is rendered at, 80 columns too (rich's width when the output is
piped): paragraphs wrap between words but never between a number and its unit
(:class:`Wrapped`); a table with many columns has a compact layout, taken only where its wide
one would not fit (:class:`Fitted`), so a wide terminal keeps one line per row.
"""

from __future__ import annotations

import math
import re
import textwrap
from collections.abc import Iterator
from typing import TYPE_CHECKING

from rich.cells import cell_len
from rich.console import Console, ConsoleOptions, Group, RenderableType
from rich.measure import Measurement
from rich.rule import Rule
from rich.table import Table
from rich.text import Text

from hydrotraj.case import Case
from hydrotraj.limits import limit_name, title_of
from hydrotraj.plant.plant import Layout
from hydrotraj.report.common import demand_and_capacity, end_stop_text, shortest_display
from hydrotraj.result import Result
from hydrotraj.text import printable
from hydrotraj.units import joint_value
from hydrotraj.verdict import Margin, Violation

if TYPE_CHECKING:
    from hydrotraj.loadchart import LoadChart
    from hydrotraj.optimal.energy import LeastEnergy
    from hydrotraj.optimal.free_timing import FreeTiming
    from hydrotraj.optimal.run import OptimalRun
    from hydrotraj.plan.run import PlanRun
    from hydrotraj.sizing import Sizing

_NBSP = "\u00a0"
"""Joins what must stay on one line; textwrap breaks at ASCII whitespace only, so it holds."""
_AFTER_NUMBER = re.compile(r"(?<=\d) (?=[^\s\d(])")
"""The space between a number and the word after it: its unit (``8.23 s``, ``1 g``)."""
_BREAKS = re.compile(r"[ \n]+")
_UNBOUNDED = 100_000
"""A width (columns) at which any of these tables has its natural width."""


def _glued(text: str) -> str:
    """``text`` with every number joined to its unit by a no-break space."""
    return _AFTER_NUMBER.sub(_NBSP, text)


class Wrapped:
    """Text wrapped at spaces to the width it is rendered at, never between a number and its
    unit nor inside a :func:`_vector_text`; continuation lines start with ``indent``. In a
    table cell it narrows down to its longest unbreakable piece."""

    def __init__(self, text: str, style: str = "", indent: str = "") -> None:
        self.text = _glued(text)
        self.style = style
        self.indent = indent

    def lines(self, width: int) -> list[str]:
        """The lines at ``width`` columns, no-break spaces shown as spaces."""
        lines: list[str] = []
        for paragraph in self.text.split("\n"):
            wrapped = textwrap.wrap(
                paragraph,
                width=max(width, 1),
                subsequent_indent=self.indent,
                break_long_words=False,
                break_on_hyphens=False,
            )
            lines += [line.replace(_NBSP, " ") for line in wrapped] or [""]
        return lines

    def __rich_console__(self, console: Console, options: ConsoleOptions) -> Iterator[Text]:
        for line in self.lines(options.max_width):
            # A piece longer than the whole width (a very long name) is folded: never cut off.
            yield Text(line, style=self.style, overflow="fold")

    def __rich_measure__(self, console: Console, options: ConsoleOptions) -> Measurement:
        pieces = [p for p in _BREAKS.split(self.text) if p]
        longest = max((cell_len(p) for p in pieces), default=0) + cell_len(self.indent)
        widest = max(cell_len(line) for line in self.text.split("\n"))
        return Measurement(min(longest, widest), widest).with_maximum(options.max_width)


class Fitted:
    """The first of several layouts of one thing (widest first) whose natural width fits the
    width it is rendered at; the last one where none does."""

    def __init__(self, *layouts: RenderableType) -> None:
        self.layouts = layouts

    def chosen(self, console: Console, options: ConsoleOptions) -> RenderableType:
        """The layout shown at ``options.max_width``."""
        wide = options.update_width(_UNBOUNDED)
        for layout in self.layouts[:-1]:
            if Measurement.get(console, wide, layout).maximum <= options.max_width:
                return layout
        return self.layouts[-1]

    def __rich_console__(self, console: Console, options: ConsoleOptions) -> Iterator:
        yield self.chosen(console, options)

    def __rich_measure__(self, console: Console, options: ConsoleOptions) -> Measurement:
        return Measurement.get(console, options, self.chosen(console, options))


class Headline:
    """A rule titled by a headline and what was run; where both do not fit on the rule, the
    headline stays on it and what was run follows on its own lines."""

    def __init__(self, head: Text, about: str) -> None:
        self.head = head
        self.about = about

    def __rich_console__(self, console: Console, options: ConsoleOptions) -> Iterator:
        full = Text.assemble(self.head, (f"   {self.about}", "dim"))
        # A rule shows its title whole when four columns are left for its line.
        if full.cell_len + 4 <= options.max_width:
            yield Rule(full, align="left")
            return
        yield Rule(self.head, align="left")
        yield Wrapped(self.about, style="dim")


def _ratio_text(ratio: float) -> Text:
    if not math.isfinite(ratio):
        return Text("∞", style="bold red")
    style = "bold red" if ratio > 1 else ("yellow" if ratio > 0.9 else "green")
    return Text(f"{ratio:.0%}", style=style)


def _spans_text(v: Violation) -> str:
    return "\n".join(f"{a:.2f}–{b:.2f} s" for a, b in v.spans)


def _vector_text(position: tuple[float, float, float]) -> str:
    """``(5.50, -2.00, -0.80) m``, joined by no-break spaces: a vector is read whole."""
    x, y, z = position
    return _NBSP.join((f"({x:.2f},", f"{y:.2f},", f"{z:.2f})", "m"))


def _where_text(layout: Layout, v: Violation) -> str:
    """Where the worst instant is: the limited joint's position and the load point's (the
    load's centre of mass; the load link's origin for the bare machine)."""
    text = f"load point at {_vector_text(v.load_position)}"
    if v.joint is not None and v.joint in v.q_worst:
        text = f"{v.joint} {joint_value(layout.joint_kind(v.joint), v.q_worst[v.joint])}, {text}"
    return text


def _table(title: str, style: str) -> Table:
    return Table(title=title, title_style=style)


def _what_cell(component: str, limit: str) -> Text:
    """Compact layouts: the component over the limit's title, in one cell."""
    return Text.assemble((component, "bold"), "\n", title_of(limit))


def _worst_cell(ratio: float, t_worst: float) -> Text:
    """Compact layouts: the worst ratio over its instant, in one cell."""
    return Text.assemble(_ratio_text(ratio), "\n", f"at {t_worst:.2f} s")


def violations_table(run: Result) -> Fitted:
    """Every exceeded limit, worst first: what, when, by how much. Where one line per limit
    does not fit, each row shows its component over its limit, its worst ratio over when."""
    return Fitted(_violations_wide(run), _violations_compact(run))


def _violations_wide(run: Result) -> Table:
    table = _table("Limits exceeded (worst first)", "bold red")
    table.add_column("limit", no_wrap=True)
    table.add_column("component", style="bold", no_wrap=True)
    table.add_column("exceeded", no_wrap=True)
    for name in ("worst", "demand", "capacity", "at"):
        table.add_column(name, justify="right", no_wrap=True)
    for v in run.verdict.violations:
        demand, capacity = demand_and_capacity(run, v.limit, v.component, v.sample)
        table.add_row(
            title_of(v.limit),
            v.component,
            _spans_text(v),
            _ratio_text(v.worst_ratio),
            demand,
            capacity,
            f"{v.t_worst:.2f} s",
        )
    return table


def _violations_compact(run: Result) -> Table:
    table = _table("Limits exceeded (worst first)", "bold red")
    table.add_column("limit", overflow="fold")
    table.add_column("exceeded", no_wrap=True)
    for name in ("worst", "demand", "capacity"):
        table.add_column(name, justify="right", no_wrap=True)
    for v in run.verdict.violations:
        demand, capacity = demand_and_capacity(run, v.limit, v.component, v.sample)
        table.add_row(
            _what_cell(v.component, v.limit),
            _spans_text(v),
            _worst_cell(v.worst_ratio, v.t_worst),
            demand,
            capacity,
        )
    return table


def worst_instants(run: Result) -> Group:
    """One line per violation: where the machine and the load are at its worst instant, and
    how far beyond its end stop a stroke or a range goes there."""
    lines: list[RenderableType] = [Text("Worst instants:", style="dim")]
    for v in run.verdict.violations:
        stop = end_stop_text(run, v.limit, v.component, v.sample)
        where = f"{stop}; {_where_text(run.layout, v)}" if stop else _where_text(run.layout, v)
        text = f"  {limit_name(v.limit, v.component)} at {v.t_worst:.2f} s: {where}"
        lines.append(Wrapped(text, style="dim", indent="    "))
    return Group(*lines)


def margins_table(run: Result) -> Fitted:
    """Worst utilisation of every limit, worst first (100 % means at the limit), and for a
    stroke or a range the distance to its nearer end stop then. Where one line per limit does
    not fit, each row shows its component over its limit, its worst ratio over when."""
    return Fitted(_margins_wide(run), _margins_compact(run))


_TITLE_MARGINS = "Utilisation of every limit"


def _margins_wide(run: Result) -> Table:
    table = _table(_TITLE_MARGINS, "bold")
    table.add_column("limit", no_wrap=True)
    table.add_column("component", no_wrap=True)
    for name in ("worst", "demand", "capacity"):
        table.add_column(name, justify="right", no_wrap=True)
    table.add_column("end stop", no_wrap=True)
    table.add_column("at", justify="right", no_wrap=True)
    for m in run.verdict.limits:
        demand, capacity = demand_and_capacity(run, m.limit, m.component, m.sample)
        table.add_row(
            title_of(m.limit),
            m.component,
            _ratio_text(m.worst_ratio),
            demand,
            capacity,
            end_stop_text(run, m.limit, m.component, m.sample),
            f"{m.t_worst:.2f} s",
        )
    return table


def _margins_compact(run: Result) -> Table:
    table = _table(_TITLE_MARGINS, "bold")
    table.add_column("limit", overflow="fold")
    for name in ("worst", "demand", "capacity"):
        table.add_column(name, justify="right", no_wrap=True)
    stops = [end_stop_text(run, m.limit, m.component, m.sample) for m in run.verdict.limits]
    # Wide enough for the longer of an end stop's two lines, so neither breaks again.
    lines = [line for stop in stops for line in _stop_lines(stop).split(" ") if stop]
    table.add_column("end stop", overflow="fold", min_width=max(map(len, lines), default=None))
    for m in run.verdict.limits:
        demand, capacity = demand_and_capacity(run, m.limit, m.component, m.sample)
        table.add_row(*_compact_margin_cells(run, m, demand, capacity))
    return table


def _compact_margin_cells(run: Result, m: Margin, demand: str, capacity: str) -> tuple:
    stop = end_stop_text(run, m.limit, m.component, m.sample)
    return (
        _what_cell(m.component, m.limit),
        _worst_cell(m.worst_ratio, m.t_worst),
        demand,
        capacity,
        Wrapped(_stop_lines(stop)) if stop else "",
    )


def _stop_lines(stop: str) -> str:
    """An end stop in two short lines for a narrow table, the article dropped: ``61.2 mm to``
    over ``retracted end`` (its words joined, so it breaks there only)."""
    amount, _, end = stop.partition(" the ")
    if not end:
        return stop.replace(" ", _NBSP)
    return f"{amount.replace(' ', _NBSP)} {end.replace(' ', _NBSP)}"


def verdict_headline(run: Result) -> Text:
    """One line: duration and FEASIBLE / NOT FEASIBLE."""
    v = run.verdict
    word, style = ("FEASIBLE", "bold green") if v.feasible else ("NOT FEASIBLE", "bold red")
    return Text.assemble((f"{v.duration_s:g} s: ", "bold"), (word, style))


def shortest_text(run: Result) -> Wrapped:
    """The shortest feasible duration under uniform time scaling, and what sets it."""
    v = run.verdict
    if v.shortest_duration_s is None:
        if not v.shortest_reason:
            return Wrapped("Shortest feasible duration: not computed.", style="dim")
        if v.feasible:
            return Wrapped(f"No shortest duration: {v.shortest_reason}.")
        return Wrapped(f"No duration makes this path feasible: {v.shortest_reason}.", style="red")
    # A motion made elsewhere has no profile: its own samples are what is time-scaled.
    what = "this motion" if run.trajectory.label.startswith("given") else "this path and profile"
    return Wrapped(
        f"Shortest feasible duration ({what}, uniformly time-scaled): "
        f"{shortest_display(v.shortest_duration_s)}, set by {v.shortest_reason}."
    )


def _notes(notes: tuple[str, ...]) -> list[RenderableType]:
    return [Wrapped(f"Note: {printable(note)}.", style="yellow") for note in notes]


_ENERGY_ROWS = (
    ("actuator work", "work"),
    ("compensators", "compensator"),
    ("metering edges", "metering"),
    ("counterbalance valves", "counterbalance"),
    ("return lines", "return"),
    ("actuators (leakage, friction)", "actuators"),
    ("pumps (1/η − 1)", "pump"),
)


def energy_table(run: Result) -> Table:
    """Where the pumps' shaft energy of the motion goes, in kJ and as a share of it; the
    change of potential energy beside it."""
    energy = run.energy
    table = _table("Energy per cycle", "bold")
    table.add_column("", no_wrap=True)
    table.add_column("kJ", justify="right", no_wrap=True)
    table.add_column("share", justify="right", no_wrap=True)
    shaft = energy.shaft_j
    table.add_row(Text("pump shaft", style="bold"), f"{shaft / 1e3:.1f}", "100%")
    for title, kind in _ENERGY_ROWS:
        value = energy.kinds[kind]
        share = f"{value / shaft:.0%}" if shaft > 0 else ""
        table.add_row(f"  {title}", f"{value / 1e3:.1f}", share)
    table.add_row(
        "potential energy: load, machine",
        f"{energy.potential_load_j / 1e3:.1f}, {energy.potential_machine_j / 1e3:.1f}",
        "",
    )
    return table


def achieved_text(run: Result) -> Wrapped | None:
    """What the machine does where a load-sensing pump cannot deliver the commanded flow."""
    achieved = run.achieved
    if achieved is None:
        return None
    pumps = ", ".join(achieved.pumps)
    late = ", ".join(f"{name} {delay:.2f} s" for name, delay in achieved.point_delays.items())
    if achieved.mode == "flow sharing":
        return Wrapped(
            f"Achieved with flow sharing ({pumps} saturated): the same path in "
            f"{achieved.duration_s:.2f} s instead of {achieved.commanded_s:g} s "
            f"(late at {late}).",
            style="yellow",
        )
    worst = achieved.to_dict()
    return Wrapped(
        f"Achieved with pre-compensated sections ({pumps} saturated): the most loaded section "
        f"lags, the motion takes {achieved.duration_s:.2f} s instead of "
        f"{achieved.commanded_s:g} s and the load leaves its path by up to "
        f"{1e3 * achieved.max_deviation_m:.0f} mm (at {worst['t_max_path_deviation']:.2f} s; "
        f"late at {late}).",
        style="yellow",
    )


def run_view(case: Case, run: Result) -> Group:
    """The whole terminal view of one run of a case."""
    about = f"{printable(case.task.name)} · {run.trajectory.label} · {len(run.t)} samples"
    parts = [Headline(verdict_headline(run), about), shortest_text(run), *_notes(run.verdict.notes)]
    achieved = achieved_text(run)
    if achieved is not None:
        parts.append(achieved)
    if run.verdict.violations:
        parts += [violations_table(run), worst_instants(run)]
    parts.append(margins_table(run))
    if run.layout.pumps:
        parts.append(energy_table(run))
    return Group(*parts)


def active_table(run: OptimalRun) -> Table:
    """Where along the path which limit sets the pace of the time-optimal motion."""
    table = _table("What sets the pace (limit at ≥ 99 % of capacity)", "bold")
    table.add_column("path s", justify="right", no_wrap=True)
    table.add_column("time", justify="right", no_wrap=True)
    table.add_column("component", style="bold", overflow="fold")
    table.add_column("limit", overflow="fold")
    for span in run.active:
        table.add_row(
            f"{span.s_start:.3f}–{span.s_end:.3f}",
            f"{span.t_start:.2f}–{span.t_end:.2f} s",
            span.component,
            title_of(span.limit),
        )
    return table


def comparison_text(run: OptimalRun) -> Wrapped:
    """The time-optimal duration against the task's profile uniformly time-scaled."""
    uniform = run.uniform.verdict
    label = run.uniform.trajectory.label
    if uniform.shortest_duration_s is None or run.duration_s is None:
        return Wrapped(f"The task's {label} profile: {uniform.shortest_reason or 'no duration'}.")
    saving = 1.0 - run.duration_s / uniform.shortest_duration_s
    return Wrapped(
        f"The task's {label} profile, uniformly time-scaled, needs "
        f"{shortest_display(uniform.shortest_duration_s)} (set by {uniform.shortest_reason}): "
        f"the time-optimal motion takes {saving:.1%} less."
    )


def optimal_view(case: Case, run: OptimalRun) -> Group:
    """The terminal view of a time-optimal run."""
    about = f"{printable(case.task.name)} · time-optimal along the task's path"
    if run.duration_s is None:
        head = Text.assemble(("Time-optimal: ", "bold"), ("NONE", "bold red"))
        return Group(Headline(head, about), Wrapped(f"{printable(run.reason)}.", style="red"))
    samples = len(run.result.t)
    head = Text.assemble(
        ("Time-optimal: ", "bold"),
        (f"{shortest_display(run.duration_s)} ", "bold"),
        ("FEASIBLE", "bold green"),
        (f" (re-checked at {samples:,} samples)", "dim"),
    )
    parts: list[RenderableType] = [
        Headline(head, about),
        comparison_text(run),
        *_notes(run.result.verdict.notes),
        active_table(run),
        margins_table(run.result),
    ]
    if run.result.layout.pumps:
        parts.append(energy_table(run.result))
    return Group(*parts)


def least_energy_view(case: Case, run: LeastEnergy) -> Group:
    """The terminal view of ``optimize --objective energy``."""
    about = f"{printable(case.task.name)} · least energy along the task's path"
    target = f"{run.target_s:g} s"
    if run.duration_s is None or run.optimal.result is None:
        head = Text.assemble((f"Least energy in {target}: ", "bold"), ("NONE", "bold red"))
        why = run.reason or run.optimal.reason
        return Group(Headline(head, about), Wrapped(f"{printable(why)}.", style="red"))
    energy = run.energy_j or 0.0
    head = Text.assemble(
        (f"Least energy in {target}: ", "bold"),
        (f"{energy / 1e3:.1f} kJ ", "bold"),
        ("FEASIBLE", "bold green"),
        (f" ({shortest_display(run.duration_s)}, re-checked)", "dim"),
    )
    lines = []
    for name, value in (
        ("the time-optimal motion", run.comparison.get("time_optimal")),
        (f"the task's profile in {target}", run.comparison.get("task_profile")),
    ):
        if value is None:
            lines.append(f"{name}: not feasible")
        else:
            lines.append(f"{name}: {value / 1e3:.1f} kJ ({value / energy - 1:+.1%})")
    result = run.optimal.result
    return Group(
        Headline(head, about),
        Wrapped("Beside it, " + "; ".join(lines) + "."),
        *_notes(result.verdict.notes),
        energy_table(result),
    )


def _kilojoules(energy_j: float | None) -> str:
    return "none" if energy_j is None else f"{energy_j / 1e3:.1f} kJ"


def plan_table(run: PlanRun) -> Table:
    """The plan beside ``optimize`` on the task's path (and, for an energy plan, the task's
    own profile in the same time): durations and pump energies."""
    table = _table("The plan and the task's own path", "bold")
    table.add_column("motion")
    table.add_column("duration", justify="right", no_wrap=True)
    table.add_column("pump energy", justify="right", no_wrap=True)
    planned = "planned" if run.improved else "planned (the task's kept)"
    table.add_row(
        planned,
        Text(_seconds(run.duration_s), style="bold"),
        Text(_kilojoules(run.energy_j if run.feasible else None), style="bold"),
    )
    fixed = run.fixed
    table.add_row(
        "the task's path, time-optimal",
        _seconds(fixed.duration_s),
        _kilojoules(run.fixed_energy_j),
    )
    if run.reference is not None:
        feasible = "" if run.reference.verdict.feasible else " (NOT FEASIBLE)"
        table.add_row(
            f"the task's {printable(run.reference.trajectory.label)} profile{feasible}",
            _seconds(run.reference.duration_s),
            _kilojoules(run.reference_energy_j),
        )
    return table


def plan_view(case: Case, run: PlanRun) -> Group:
    """The terminal view of a plan: its headline, the comparison, how it was found, the
    planned motion's margins."""
    what = "shortest motion" if run.objective == "time" else "least pump energy"
    about = f"{printable(case.task.name)} · plan: {what}, path shape free"
    if not run.feasible:
        head = Text.assemble(("Plan: ", "bold"), ("NONE", "bold red"))
        return Group(
            Headline(head, about),
            Wrapped(f"{printable(run.reason)}.", style="red"),
            plan_table(run),
        )
    samples = len(run.result.t)
    head = Text.assemble(
        ("Plan: ", "bold"),
        (f"{shortest_display(run.duration_s)} ", "bold"),
        ("FEASIBLE", "bold green"),
        (f" (re-checked at {samples:,} samples)", "dim"),
    )
    parts: list[RenderableType] = [Headline(head, about), plan_table(run)]
    if run.improved and run.objective == "time" and run.fixed_path_duration_s:
        saving = 1.0 - run.duration_s / run.fixed_path_duration_s
        parts.append(Wrapped(f"{saving:.1%} shorter than the task's path timed optimally."))
    if run.improved and run.objective == "energy" and run.reference_energy_j:
        saving = 1.0 - run.energy_j / run.reference_energy_j
        parts.append(Wrapped(f"{saving:.1%} less pump energy than the task's own profile."))
    if run.reason:
        parts.append(Wrapped(f"{printable(run.reason)}.", style="yellow"))
    if run.method is not None:
        m = run.method
        parts.append(
            Wrapped(
                f"Found in {m.taken} of {m.steps} steps ({printable(m.ended)}), {m.seconds:.1f} s.",
                style="dim",
            )
        )
    parts += [*_notes(run.result.verdict.notes), margins_table(run.result)]
    return Group(*parts)


def _fractions_text(fractions: tuple[float, ...]) -> str:
    return ", ".join(f"{f:.1%}" for f in fractions[1:-1]) or "(no via point)"


def _seconds(duration_s: float | None) -> str:
    return "none" if duration_s is None else shortest_display(duration_s)


def free_timing_table(found: FreeTiming) -> Table:
    """The task's via fractions and the two searched ones, with both durations each."""
    table = _table("Via-point timing (fractions of the duration, 5 %–95 %)", "bold")
    table.add_column("timing")
    # One fraction per via point: a long list wraps between fractions.
    table.add_column("via points at")
    table.add_column("uniformly scaled", justify="right", no_wrap=True)
    table.add_column("time-optimal", justify="right", no_wrap=True)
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
    table = _table("What removes each violation, one parameter at a time", "bold")
    table.add_column("exceeded", style="bold")
    table.add_column("parameter", no_wrap=True)
    for name in ("now", "needed", "change"):
        table.add_column(name, justify="right", no_wrap=True)
    for need in sizing.needs:
        row = need.to_dict()
        table.add_row(
            limit_name(need.limit, need.component),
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
    table = _table("Combined proposal (pressures held at their ratings)", "bold")
    # A dotted path has no space to wrap at: folded only if it cannot fit at all.
    table.add_column("parameter", overflow="fold")
    table.add_column("now", justify="right", no_wrap=True)
    table.add_column("proposed", justify="right", no_wrap=True)
    for path, value in proposal.changes.items():
        table.add_row(path, now.get(path, ""), Text(value, style="bold"))
    return table


def sizing_view(case: Case, sizing: Sizing) -> Group:
    """The terminal view of ``hydrotraj size``."""
    target = f"{sizing.duration_s:g} s"
    about = f"{printable(case.task.name)} · {sizing.result.trajectory.label}"
    if sizing.result.verdict.feasible and sizing.proposal is None:
        head = Text.assemble((f"{target}: ", "bold"), ("FEASIBLE as it is", "bold green"))
        parts: list[RenderableType] = [Headline(head, about), Wrapped("Nothing to change.")]
    elif sizing.result.verdict.feasible:
        head = Text.assemble(
            (f"{target}: ", "bold"),
            ("FEASIBLE as it is", "bold green"),
            (f", above the {sizing.margin:.0%} margin", "bold"),
        )
        parts = [Headline(head, about), needs_table(sizing)]
    else:
        head = Text.assemble((f"{target}: ", "bold"), ("NOT FEASIBLE as it is", "bold red"))
        parts = [Headline(head, about), needs_table(sizing)]
        if sizing.unresolved:
            parts.append(
                Wrapped(
                    "No combined proposal: not a matter of size: "
                    + "; ".join(printable(u) for u in sizing.unresolved)
                    + ".",
                    style="red",
                )
            )
    if sizing.proposal is not None:
        worst = max(m.worst_ratio for m in sizing.proposal.result.verdict.limits)
        how = [f"for at most {1 - sizing.margin:.0%} utilisation"] if sizing.margin else []
        how += ["only growing"] if not sizing.both_ways else []
        how += ["ISO 3320 bores"] if sizing.iso_bores else []
        parts += [
            proposal_table(sizing),
            Wrapped(
                f"Checked: FEASIBLE at {target} with the proposal"
                + (f" ({', '.join(how)})" if how else "")
                + f"; worst utilisation {worst:.1%}.",
                style="green",
            ),
        ]
    parts.append(_as_it_is_text(sizing))
    return Group(*parts)


def _as_it_is_text(sizing: Sizing) -> Wrapped:
    from hydrotraj.sizing import load_written

    lines = ["With the machine as it is:"]
    target = f"{sizing.duration_s:g} s"
    if sizing.load_kg is not None:
        if sizing.largest_load_kg is None:
            lines.append(f"  the largest load in {target}: {sizing.load_reason}")
        else:
            # Rounded down, so the value shown passes `check` when typed back as the mass.
            reached = f": {sizing.load_reason}" if sizing.load_reason else ""
            lines.append(
                f"  the largest load in {target}: {load_written(sizing.largest_load_kg)}"
                f"{reached} (the task's: {sizing.load_kg:,.1f} kg)"
            )
    what = "the task's load needs" if sizing.load_kg is not None else "the task needs"
    lines.append(
        f"  {what} {_seconds(sizing.shortest_s)} with its "
        f"{sizing.result.trajectory.label} profile, {_seconds(sizing.optimal_s)} time-optimal"
    )
    return Wrapped("\n".join(lines), indent="    ")


def sweep_summary(study, frame, summary, folder) -> Group:
    """The end of a sweep: what ran, and the results in a few numbers."""
    table = Table(title="Sweep", title_style="bold", show_header=False)
    table.add_column(style="bold", no_wrap=True)
    # Values wrap between words (a list of limits), never inside a number and its unit.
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
            table.add_row(
                "shortest duration", Wrapped(f"{shortest.min():.2f} s … {shortest.max():.2f} s")
            )
        judged = frame[~frame["feasible"] & (frame["error"] == "")]
        titles = judged["worst_limit"].map(lambda kind: title_of(kind))
        limits = judged["worst_component"] + " " + titles
        if len(limits):
            top = limits.value_counts().head(3)
            table.add_row(
                "most often exceeded", Wrapped(", ".join(f"{k} ({v})" for k, v in top.items()))
            )
    where = Wrapped(f"results: {printable(str(folder))}/cases (Parquet, one row per case)")
    return Group(table, where)


def loadchart_view(chart: LoadChart) -> Group:
    """The terminal view of ``hydrotraj loadchart``: the rated lifting moment, then per
    extension state the largest load against outreach (at every height reached, and at the
    best height)."""
    import numpy as np

    head = Text.assemble(
        ("Load chart", "bold"), (f", dynamic factor {chart.dynamic_factor:.2f}", "")
    )
    about = printable(chart.machine)
    parts: list[RenderableType] = [Headline(head, about)]
    rated = chart.rated
    if rated is None:
        parts.append(Wrapped("It holds no load at any position of its reach.", style="red"))
    else:
        state = chart.states[rated.state].name
        parts.append(
            Wrapped(
                f"Rated lifting moment {rated.tonne_metres:.2f} t·m "
                f"({rated.moment_nm / 1e3:.1f} kN·m): {rated.load_kg:,.0f} kg at "
                f"{rated.outreach_m:g} m outreach, {rated.height_m:g} m height"
                + (f" ({printable(state)})" if state else "")
                + "."
            )
        )
    for s, state in enumerate(chart.states):
        title = "Largest load at outreach" + (f", {printable(state.name)}" if state.name else "")
        table = _table(title, "bold")
        for name in ("outreach", "at every height", "limited by", "best", "at height"):
            right = name != "limited by"
            table.add_column(name, justify="right" if right else "left", no_wrap=right)
        low, high = chart.at_outreach(s)
        capacity = chart.capacity_kg[s]
        for r, outreach in enumerate(chart.outreach_m):
            if not math.isfinite(low[r]):
                continue
            column = capacity[:, r]
            h_low = int(np.argmin(np.where(np.isfinite(column), column, np.inf)))
            h_high = int(np.argmax(np.where(np.isfinite(column), column, -1.0)))
            table.add_row(
                f"{outreach:g} m",
                f"{low[r]:,.0f} kg",
                printable(str(chart.limiting[s, h_low, r])),
                f"{high[r]:,.0f} kg",
                f"{chart.height_m[h_high]:g} m",
            )
        parts.append(table)
    return Group(*parts)
