"""Results in a notebook: the small HTML fragments Jupyter shows for ``_repr_html_``.

A fragment is self-contained (inline styles only: no ``<style>`` block that would restyle
the rest of the notebook, no script, nothing fetched) and puts every piece of text that
comes from the inputs (machine, component and path point names, reasons) through
:func:`hydrotraj.text.html_text`. The cells are
formatted as in the HTML report (:mod:`hydrotraj.report.html`), whose helpers it reuses.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from hydrotraj.limits import title_of
from hydrotraj.report.common import demand_and_capacity, shortest_display
from hydrotraj.report.html import percent_text, shortest_text, table_html, table_row
from hydrotraj.text import html_text

if TYPE_CHECKING:
    from hydrotraj.optimal.run import OptimalRun
    from hydrotraj.result import Result
    from hydrotraj.verdict import Verdict

_GOOD = "color:#1b5e20;background:#e8f5e9;border:1px solid #1b5e20"
_BAD = "color:#b71c1c;background:#fdecea;border:1px solid #b71c1c"
_BADGE = "display:inline-block;font-weight:700;padding:0.1em 0.6em;border-radius:4px"


def _badge(feasible: bool) -> str:
    """``FEASIBLE`` in green or ``NOT FEASIBLE`` in red."""
    text, colours = ("FEASIBLE", _GOOD) if feasible else ("NOT FEASIBLE", _BAD)
    return f'<span style="{_BADGE};{colours}">{text}</span>'


def _notes(notes: tuple[str, ...]) -> str:
    if not notes:
        return ""
    return "<ul>" + "".join(f"<li>{html_text(note)}</li>" for note in notes) + "</ul>"


def _violations(result: Result) -> str:
    """The violations, worst first: limit, component, time spans (s), worst ratio (%),
    demand and capacity at the worst instant (display units); or the worst margin."""
    verdict: Verdict = result.verdict
    if not verdict.violations:
        if not verdict.limits:
            return "<p>No limit checked.</p>"
        worst = verdict.limits[0]
        return (
            f"<p>No limit is exceeded; the highest utilisation is "
            f"{html_text(percent_text(worst.worst_ratio))} ({html_text(title_of(worst.limit))}, "
            f"{html_text(worst.component)}, at {worst.t_worst:.2f} s).</p>"
        )
    head = ["limit", "component", "time spans (s)", "worst ratio", "demand", "capacity"]
    rows = [
        table_row(
            [
                title_of(v.limit),
                v.component,
                ", ".join(f"{t0:.2f}–{t1:.2f}" for t0, t1 in v.spans),
                percent_text(v.worst_ratio),
                *demand_and_capacity(result, v.limit, v.component, v.sample),
            ],
            numeric={3, 4, 5},
        )
        for v in verdict.violations
    ]
    return table_html(head, rows)


def result_html(result: Result) -> str:
    """The verdict of one run as an HTML fragment: feasible or not, the machine, the
    duration (s) and profile, the shortest feasible duration (or why there is none), the
    notes, and the violations table (or the highest utilisation when there is none)."""
    verdict = result.verdict
    return "\n".join(
        [
            '<div class="hydrotraj-result">',
            f"<p>{_badge(verdict.feasible)} <strong>{html_text(result.layout.machine)}</strong>, "
            f"T = {result.duration_s:g} s, {html_text(result.trajectory.label)} profile, "
            f"{len(result.t):,} samples</p>",
            "<p>Shortest feasible duration (uniform time scaling of this path): "
            f"{html_text(shortest_text(verdict))}</p>",
            _notes(verdict.notes),
            _violations(result),
            "</div>",
        ]
    )


def optimal_html(run: OptimalRun) -> str:
    """A time-optimal run as an HTML fragment: its confirmed duration (s) or why there is
    none, beside the task's profile uniformly scaled; where which limit sets the pace; the
    re-checked motion's violations (none when it is feasible)."""
    uniform = run.uniform.verdict
    label = run.uniform.trajectory.label
    if run.duration_s is None:
        outcome = f"no time-optimal motion: {html_text(run.reason)}"
    else:
        outcome = f"time-optimal in {html_text(shortest_display(run.duration_s))}"
    parts = [
        '<div class="hydrotraj-optimal">',
        f"<p>{_badge(run.feasible)} <strong>{html_text(run.result.layout.machine)}</strong>, "
        f"{outcome}</p>",
        f"<p>The task's {html_text(label)} profile, uniformly time-scaled: "
        f"{html_text(shortest_text(uniform))}</p>",
    ]
    if run.optimal.result is not None:
        spans = [
            table_row(
                [
                    f"{s.s_start:.3f}–{s.s_end:.3f}",
                    f"{s.t_start:.2f}–{s.t_end:.2f}",
                    s.component,
                    title_of(s.limit),
                ]
            )
            for s in run.active
        ]
        parts += [
            "<p>What sets the pace (a limit at 99 % of its capacity or more):</p>",
            table_html(["path s", "time (s)", "component", "limit"], spans),
            _violations(run.result),
        ]
    parts.append("</div>")
    return "\n".join(parts)
