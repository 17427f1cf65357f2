"""One self-contained HTML page for one or more runs: verdicts, violations, margins, figures,
the machine in 3D and the inputs it was computed from.

The page needs nothing but itself: CSS inline, figures embedded as base64 ``data:`` URIs, the
3D view's one script inlined (:mod:`hydrotraj.report.viewer3d`), no fonts or styles from
elsewhere. Every piece of text from the inputs goes through :func:`hydrotraj.text.html_text`
(escaped, control and bidi characters shown as escapes, as on the terminal). Tables scroll
sideways inside their box on a narrow screen, so the page itself never does. Units shown:
s, %, deg (m for prismatic joints), m for the load position.
"""

from __future__ import annotations

import base64
import math
from collections.abc import Collection, Iterable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from hydrotraj.limits import title_of
from hydrotraj.report.common import demand_and_capacity, end_stop_text, shortest_display
from hydrotraj.text import html_text
from hydrotraj.units import DISPLAY

if TYPE_CHECKING:
    from hydrotraj.case import Case
    from hydrotraj.loadchart import LoadChart
    from hydrotraj.optimal.run import OptimalRun
    from hydrotraj.plan.run import PlanRun
    from hydrotraj.result import Result
    from hydrotraj.verdict import Verdict

MIME_TYPES = {
    ".png": "image/png",
    ".svg": "image/svg+xml",
    ".jpg": "image/jpeg",
    ".jpeg": "image/jpeg",
}

CSS = """
:root { --bad: #b71c1c; --bad-bg: #fdecea; --good: #1b5e20; --good-bg: #e8f5e9;
        --warn-bg: #fff8e1; --line: #d0d7de; --muted: #57606a; }
* { box-sizing: border-box; }
body { font-family: system-ui, -apple-system, "Segoe UI", Roboto, "DejaVu Sans", sans-serif;
       margin: 0 auto; max-width: 1100px; padding: 1.5rem 2rem 4rem; color: #1f2328;
       line-height: 1.45; }
h1 { font-size: 1.6rem; margin-bottom: 0.2rem; }
h2 { font-size: 1.35rem; border-bottom: 2px solid var(--line); padding-bottom: 0.3rem;
     margin-top: 2.5rem; }
h3 { font-size: 1.1rem; margin-top: 1.6rem; }
.sub { color: var(--muted); margin-top: 0; overflow-wrap: anywhere; }
nav a { margin-right: 1rem; }
.verdict { display: inline-block; font-size: 2rem; font-weight: 700; letter-spacing: 0.04em;
           padding: 0.35rem 1.2rem; border-radius: 6px; margin: 0.4rem 0 0.6rem; }
.verdict.feasible { color: var(--good); background: var(--good-bg); border: 2px solid var(--good); }
.verdict.infeasible { color: var(--bad); background: var(--bad-bg); border: 2px solid var(--bad); }
table { border-collapse: collapse; width: 100%; font-size: 0.92rem; margin: 0.5rem 0 1rem; }
th, td { border: 1px solid var(--line); padding: 0.3rem 0.5rem; text-align: left;
         vertical-align: top; }
th { background: #f6f8fa; }
td.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
tr.over td { background: var(--bad-bg); }
tr.near td { background: var(--warn-bg); }
.bar { position: relative; width: 10rem; height: 0.8rem; background: #eef1f4;
       border-radius: 3px; overflow: hidden; }
.bar span { position: absolute; left: 0; top: 0; bottom: 0; background: #4a7fc1; }
tr.over .bar span { background: var(--bad); }
.bar i { position: absolute; left: 66.667%; top: 0; bottom: 0; width: 2px; background: #333; }
figure { margin: 1.2rem 0; }
figcaption { font-weight: 600; margin-bottom: 0.3rem; overflow-wrap: anywhere; }
p, li, h1, h2, h3 { overflow-wrap: anywhere; }
img.figure { max-width: 100%; height: auto; border: 1px solid var(--line); }
.note { color: var(--muted); font-size: 0.9rem; }
.scroll { overflow-x: auto; max-width: 100%; }
.scroll table { margin: 0; }
.scroll { margin: 0.5rem 0 1rem; }
figure.viewer canvas { display: block; width: 100%; height: 26rem; border: 1px solid var(--line);
                       touch-action: none; cursor: grab; }
figure.viewer .scene { position: relative; overflow: hidden; margin: 0; }
figure.viewer .labels { position: absolute; inset: 0; pointer-events: none; overflow: hidden; }
figure.viewer .tag { position: absolute; transform: translate(6px, -120%); font-size: 0.78rem;
                     background: rgba(255, 255, 255, 0.8); padding: 0 0.2rem; white-space: nowrap; }
figure.viewer .tag.worst { color: var(--bad); font-weight: 700; }
figure.viewer .tag.axis { color: var(--muted); }
.player { position: relative; display: flex; flex-wrap: wrap; align-items: center;
          gap: 0.4rem 0.8rem; margin: 0.4rem 0; }
.player .track { position: relative; display: flex; flex: 1 1 12rem; min-width: 0; }
.player .track input { width: 100%; margin: 0; }
.player .worst-mark { position: absolute; bottom: -0.4rem; width: 3px; height: 0.55rem;
                      margin-left: -1px; background: var(--bad); }
@media (max-width: 640px) {
  body { padding: 0.8rem 0.7rem 3rem; }
  h1 { font-size: 1.3rem; }
  .verdict { font-size: 1.4rem; }
  table { font-size: 0.82rem; }
  .bar { width: 5rem; }
  figure.viewer canvas { height: 18rem; }
}
ul.notes { background: var(--warn-bg); border-left: 4px solid #f9a825; padding: 0.4rem 1.8rem; }
header.front h1 { margin-top: 0.2rem; }
dl.fields { display: grid; grid-template-columns: max-content minmax(0, 1fr); gap: 0.1rem 0.8rem;
            margin: 0.2rem 0 0.8rem; font-size: 0.9rem; }
dl.fields dt { color: var(--muted); font-weight: 600; }
dl.fields dd { margin: 0; overflow-wrap: anywhere; }
.front-grid { display: grid; grid-template-columns: minmax(0, 1.1fr) minmax(0, 1fr);
              grid-template-areas: "verdicts picture" "numbers picture"; gap: 0 1.2rem;
              align-items: start; }
.front-verdicts { grid-area: verdicts; }
.front-numbers { grid-area: numbers; }
figure.picture { grid-area: picture; }
.front-grid p { margin: 0.35rem 0; }
table.verdicts { margin-top: 0; }
.badge { font-weight: 700; padding: 0.05rem 0.45rem; border-radius: 4px; white-space: nowrap; }
.badge.feasible { color: var(--good); background: var(--good-bg); border: 1px solid var(--good); }
.badge.infeasible { color: var(--bad); background: var(--bad-bg); border: 1px solid var(--bad); }
table.key td.over { color: var(--bad); font-weight: 700; }
figure.picture { margin: 0; }
img.picture { width: 100%; height: auto; border: 1px solid var(--line); }
details.figures { border: 1px solid var(--line); border-radius: 6px; margin: 0.6rem 0;
                  padding: 0.3rem 0.8rem; }
details.figures > summary { cursor: pointer; font-weight: 600; }
details.inputs > summary { cursor: pointer; font-size: 1.35rem; font-weight: 600; }
@media (max-width: 760px) {
  .front-grid { grid-template-columns: minmax(0, 1fr);
                grid-template-areas: "verdicts" "picture" "numbers"; }
}
@page { size: A4; margin: 14mm 12mm 16mm; }
@media print {
  body { max-width: none; padding: 0; font-size: 9.5pt; line-height: 1.3; }
  nav, figure.viewer { display: none; }
  h2 { break-before: page; margin-top: 0; }
  header.front + nav + section h2, #model h2 { break-before: auto; }
  h2, h3, summary { break-after: avoid; }
  figure, table, tr, .front-grid, ul.notes { break-inside: avoid; }
  .scroll { overflow: visible; }
  table { font-size: 7.5pt; }
  td.num { white-space: normal; }
  img.figure { max-height: 21cm; width: auto; max-width: 100%; }
  img.picture { max-height: 9cm; width: auto; max-width: 100%; }
  details::details-content { content-visibility: visible; display: block; }
  details > summary { list-style: none; }
  details.figures { border: none; padding: 0; }
  a { color: inherit; text-decoration: none; }
}
"""

BAR_FULL_SCALE = 1.5
"""Utilisation at the right end of a margin bar (the 100 % tick sits at 2/3)."""
NEAR_LIMIT = 0.9
"""Utilisation from which a margin row is highlighted as close to its limit."""


def render_html(
    case: Case,
    runs: list[Result],
    figures: dict[float, list[tuple[str, Path]]],
    *,
    comparison: tuple[str, Path] | None = None,
    created: str | None = None,
    optimal: OptimalRun | None = None,
) -> str:
    """The report page for ``runs`` of ``case``; ``figures`` maps a duration (s) to
    [(title, PNG path)]; ``comparison`` is the figure of the limits against the duration
    (with several runs); ``created`` the report's date (ISO 8601; None: now); ``optimal``
    the time-optimal run of the same path (its duration on the first screen), if made.

    A document: the first screen (:func:`~hydrotraj.report.html_front.front_html`), the
    model's assumptions, the durations compared, the machine in 3D, each run with its
    figures in collapsed groups, the inputs; it prints as A4 (figures and tables whole)."""
    from hydrotraj.files.provenance import now_utc
    from hydrotraj.report.html_front import assumptions_html, front_html
    from hydrotraj.report.html_inputs import inputs_html

    created = created or now_utc()
    title = case.project.title or _page_title(case)
    picture = _picture(figures, _drawn_run(runs)) if runs else None
    parts = [
        _document_head(title),
        front_html(case, runs, picture, created, optimal, _data_uri),
        _nav(runs),
        assumptions_html(case, runs),
    ]
    if comparison is not None:
        parts.append('<section id="durations"><h2>The durations compared</h2>')
        parts += [_figures_html([comparison]), "</section>"]
    if runs:
        parts.append(_machine_section(_drawn_run(runs)))
    parts += [_run_section(run, _figures_for(figures, run.duration_s)) for run in runs]
    parts.append(inputs_html(case, created, [r.duration_s for r in runs]))
    parts.append("</body></html>")
    return "\n".join(parts)


def _document_head(title: str) -> str:
    """The page's head and style (its title heading is the first screen's)."""
    return (
        '<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">\n'
        '<meta name="viewport" content="width=device-width, initial-scale=1">\n'
        f"<title>{html_text(title)}</title>\n<style>{CSS}</style></head><body>"
    )


def _nav(runs: Sequence[Result]) -> str:
    links = [("#model", "the model"), *((f"#run-{_key(r.duration_s)}", f"T = {r.duration_s:g} s")
             for r in runs), ("#machine", "3D view"), ("#inputs", "inputs")]  # fmt: skip
    return "<nav>" + " ".join(f'<a href="{h}">{html_text(t)}</a>' for h, t in links) + "</nav>"


def _picture(figures: dict[float, list[tuple[str, Path]]], run: Result) -> Path | None:
    """The side view of the run the 3D view shows (None: figures were not drawn)."""
    from hydrotraj.report.html_front import PICTURE

    found = [Path(p) for _, p in _figures_for(figures, run.duration_s) if Path(p).name == PICTURE]
    return found[0] if found else None


def _drawn_run(runs: Sequence[Result]) -> Result:
    """The run the 3D view shows: the shortest that fails (its worst instant is drawn), or
    the first."""
    failing = [r for r in runs if not r.verdict.feasible]
    return min(failing, key=lambda r: r.duration_s) if failing else runs[0]


def _machine_section(run: Result) -> str:
    """The machine in 3D at the path points (and the worst instant) of one run."""
    from hydrotraj.report.machine_drawing import animation, machine_drawing
    from hydrotraj.report.viewer3d import viewer_html

    drawing = machine_drawing(run)
    worst = next((p.label for p in drawing.poses if p.worst), "no limit exceeded")
    caption = f"The machine in 3D, T = {run.duration_s:g} s: {worst}"
    notes = _notes_html(drawing.notes)
    load = run.params.load
    view = viewer_html(drawing, caption, animation(run), None if load is None else load.box_m)
    return f'<section id="machine"><h2>The machine</h2>{view}{notes}</section>'


def _page_head(title: str) -> str:
    """The page's head, its style and its title heading (the body's first line)."""
    return (
        '<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">\n'
        f"<title>{html_text(title)}</title>\n<style>{CSS}</style></head><body>\n"
        f"<h1>{html_text(title)}</h1>"
    )


def _page_title(case: Case) -> str:
    return f"hydrotraj report: {case.plant.name}, task {case.task.name}"


def _intro(case: Case, runs: Sequence[Result]) -> str:
    if not runs:
        return '<p class="sub">No run to report.</p>'
    path = " → ".join(t.name for t in case.task.targets)
    links = " ".join(
        f'<a href="#run-{_key(r.duration_s)}">T = {r.duration_s:g} s</a>' for r in runs
    )
    return (
        f'<p class="sub">Machine: {html_text(case.machine_source)}. '
        f"Task: {html_text(case.task_source)}, path {html_text(path)}.</p><nav>{links}</nav>"
    )


def _summary_table(runs: Sequence[Result]) -> str:
    rows = [
        table_row(
            [f"{r.duration_s:g} s", _verdict_text(r.verdict), shortest_text(r.verdict)],
            css="" if r.verdict.feasible else "over",
        )
        for r in runs
    ]
    return table_html(["duration", "verdict", "shortest feasible duration"], rows)


def _run_section(run: Result, figures: Sequence[tuple[str, Path]]) -> str:
    """Verdict, shortest duration, violations, margins and figures of one run."""
    from hydrotraj.report.html_front import figure_groups

    v = run.verdict
    key = _key(run.duration_s)
    css = "feasible" if v.feasible else "infeasible"
    kinds = dict(zip(run.layout.joint_names, run.layout.joint_kinds, strict=True))
    return "\n".join(
        [
            f'<section id="run-{key}"><h2>Duration T = {run.duration_s:g} s</h2>',
            f'<div class="verdict {css}" id="verdict-{key}">{_verdict_text(v)}</div>',
            f"<p><strong>Shortest feasible duration</strong> (uniform time scaling of this path): "
            f"{html_text(shortest_text(v))}</p>",
            _notes_html(v.notes),
            _achieved_html(run),
            "<h3>Violations</h3>",
            _violations_table(run, kinds),
            "<h3>Margins</h3>",
            _margins_table(run),
            _energy_html(run),
            "<h3>Figures</h3>",
            figure_groups(run, figures, _data_uri),
            "</section>",
        ]
    )


_ENERGY_ROWS = (
    ("work on the load", "work"),
    ("compensators", "compensator"),
    ("metering edges", "metering"),
    ("counterbalance valves", "counterbalance"),
    ("return lines", "return"),
    ("actuators (leakage, friction)", "actuators"),
    ("pumps (1/η − 1)", "pump"),
)


def energy_rows(run: Result) -> list[str]:
    """The rows of the energy table: the shaft energy, where it goes, the potential energy."""
    energy = run.energy
    shaft = energy.shaft_j
    rows = [table_row(["pump shaft", f"{shaft / 1e3:.1f}", "100 %"], css="total", numeric=(1, 2))]
    for title, kind in _ENERGY_ROWS:
        value = energy.kinds[kind]
        share = f"{value / shaft:.1%}" if shaft > 0 else ""
        rows.append(table_row([title, f"{value / 1e3:.1f}", share], numeric=(1, 2)))
    rows.append(
        table_row(
            [
                "potential energy: load, machine",
                f"{energy.potential_load_j / 1e3:.1f}, {energy.potential_machine_j / 1e3:.1f}",
                "",
            ],
            numeric=(1,),
        )
    )
    return rows


def _energy_html(run: Result) -> str:
    """The energy of the cycle and where it goes (kJ); nothing without pumps."""
    if not run.layout.pumps:
        return ""
    table = table_html(["energy per cycle", "kJ", "share"], energy_rows(run))
    return f"<h3>Energy per cycle</h3>{table}"


def _achieved_html(run: Result) -> str:
    """What a saturated load-sensing pump makes of the motion: the achieved cycle time."""
    achieved = run.achieved
    if achieved is None:
        return ""
    late = ", ".join(f"{html_text(n)} {d:.2f} s" for n, d in achieved.point_delays.items())
    pumps = html_text(", ".join(achieved.pumps))
    if achieved.mode == "flow sharing":
        what = "the same path"
    else:
        what = (
            "the most loaded section lags and the load leaves its path by up to "
            f"{1e3 * achieved.max_deviation_m:.0f} mm"
        )
    return (
        f'<p class="achieved"><strong>Achieved</strong> ({html_text(achieved.mode)}, {pumps} '
        f"saturated): {what}, in {achieved.duration_s:.2f} s instead of "
        f"{achieved.commanded_s:g} s (late at {late}).</p>"
    )


def _notes_html(notes: Sequence[str]) -> str:
    if not notes:
        return ""
    items = "".join(f"<li>{html_text(note)}</li>" for note in notes)
    return f'<ul class="notes">{items}</ul>'


def _verdict_text(verdict: Verdict) -> str:
    return "FEASIBLE" if verdict.feasible else "NOT FEASIBLE"


def shortest_text(verdict: Verdict) -> str:
    """``"8.23 s, set by main_pump flow"``, or why there is none."""
    reason = verdict.shortest_reason
    if verdict.shortest_duration_s is None:
        return f"none: {reason}" if reason else "not computed"
    return f"{shortest_display(verdict.shortest_duration_s)}, set by {reason}"


def _violations_table(run: Result, kinds: dict[str, str]) -> str:
    violations = run.verdict.violations
    if not violations:
        return "<p>No limit is exceeded.</p>"
    head = [
        "limit",
        "component",
        "joint",
        "time spans (s)",
        "worst ratio",
        "demand",
        "capacity",
        "end stop",
        "t worst (s)",
        "joints at worst (deg; m if prismatic)",
        "load point at worst (m)",
    ]
    rows = [
        table_row(
            [
                title_of(v.limit),
                v.component,
                v.joint or "—",
                ", ".join(f"{t0:.2f}–{t1:.2f}" for t0, t1 in v.spans),
                percent_text(v.worst_ratio),
                *demand_and_capacity(run, v.limit, v.component, v.sample),
                end_stop_text(run, v.limit, v.component, v.sample) or "—",
                f"{v.t_worst:.3f}",
                _joints_text(v.q_worst, kinds),
                _vector_text(v.load_position),
            ],
            css="over",
            numeric={4, 5, 6, 8},
        )
        for v in violations
    ]
    note = f'<p class="note">{len(violations)} limit(s) exceeded, worst first.</p>'
    return note + table_html(head, rows)


def _margins_table(run: Result) -> str:
    margins = run.verdict.limits
    if not margins:
        return "<p>No limit checked.</p>"
    rows = [
        table_row(
            [
                title_of(m.limit),
                m.component,
                m.joint or "—",
                percent_text(m.worst_ratio),
                *demand_and_capacity(run, m.limit, m.component, m.sample),
                end_stop_text(run, m.limit, m.component, m.sample) or "—",
                f"{m.t_worst:.3f}",
            ],
            css=_ratio_css(m.worst_ratio),
            numeric={3, 4, 5, 7},
            extra=_bar(m.worst_ratio),
        )
        for m in margins
    ]
    head = [
        "limit", "component", "joint", "worst ratio", "demand", "capacity", "end stop",
        "t worst (s)", "utilisation (| = 100 %)",
    ]  # fmt: skip
    return table_html(head, rows)


def _figures_html(figures: Sequence[tuple[str, Path]]) -> str:
    if not figures:
        return "<p>No figures.</p>"
    # Each title once: it is drawn in the figure, and the alt text says it.
    return "\n".join(
        f'<figure><img class="figure" alt="{html_text(title)}" src="{_data_uri(Path(path))}">'
        "</figure>"
        for title, path in figures
    )


def _data_uri(path: Path) -> str:
    """The file as a ``data:`` URI (base64), MIME type from its suffix."""
    mime = MIME_TYPES.get(path.suffix.lower(), "application/octet-stream")
    return f"data:{mime};base64,{base64.b64encode(path.read_bytes()).decode('ascii')}"


def _figures_for(
    figures: dict[float, list[tuple[str, Path]]], duration_s: float
) -> list[tuple[str, Path]]:
    """The figures of a duration; keys are matched with a relative tolerance of 1e-9."""
    for key, items in figures.items():
        if math.isclose(key, duration_s, rel_tol=1e-9):
            return items
    return []


# --- small formatting helpers ----------------------------------------------------------------


def _key(duration_s: float) -> str:
    """``6s``, ``10s``, ``7.5s``: the suffix of the ids of a run's elements."""
    return f"{duration_s:.10g}s"


def percent_text(ratio: float) -> str:
    return f"{ratio * 100:.1f}\u00a0%" if math.isfinite(ratio) else "∞"


def _ratio_css(ratio: float) -> str:
    if not math.isfinite(ratio) or ratio > 1.0:
        return "over"
    return "near" if ratio >= NEAR_LIMIT else ""


def _joints_text(q: dict[str, float], kinds: dict[str, str]) -> str:
    """``slew −10.2°, boom 42.1°``; prismatic joints in m."""
    _, deg = DISPLAY["angle"]
    return ", ".join(
        f"{name} {value:.3f} m" if kinds.get(name) == "prismatic" else f"{name} {value * deg:.1f}°"
        for name, value in q.items()
    )


def _vector_text(v: Iterable[float]) -> str:
    values = list(v)
    if not all(math.isfinite(x) for x in values):
        return ""
    return "(" + ", ".join(f"{x:.2f}" for x in values) + ")"


def _bar(ratio: float) -> str:
    """A small horizontal bar: utilisation on a 0–150 % scale, a tick at 100 %."""
    fraction = 1.0 if not math.isfinite(ratio) else min(max(ratio, 0.0) / BAR_FULL_SCALE, 1.0)
    return f'<div class="bar"><span style="width:{fraction * 100:.1f}%"></span><i></i></div>'


def table_row(
    cells: Sequence[str], css: str = "", numeric: Collection[int] = (), extra: str = ""
) -> str:
    """A table row of text cells (:func:`~hydrotraj.text.html_text`), optionally followed by
    one raw HTML cell."""
    tds = [
        f'<td class="num">{html_text(c)}</td>' if i in numeric else f"<td>{html_text(c)}</td>"
        for i, c in enumerate(cells)
    ]
    if extra:
        tds.append(f"<td>{extra}</td>")
    cls = f' class="{css}"' if css else ""
    return f"<tr{cls}>{''.join(tds)}</tr>"


def table_html(head: Sequence[str], rows: Sequence[str]) -> str:
    """A table in a box that scrolls sideways when the page is narrower than the table."""
    ths = "".join(f"<th>{html_text(h)}</th>" for h in head)
    return (
        f'<div class="scroll"><table><thead><tr>{ths}</tr></thead>'
        f"<tbody>{''.join(rows)}</tbody></table></div>"
    )


def render_optimal_html(
    case: Case,
    run: OptimalRun,
    figures: Sequence[tuple[str, Path]],
    *,
    created: str | None = None,
) -> str:
    """The report page of a time-optimal run: its duration beside the task's profile
    uniformly scaled, where which limit sets the pace, its verdict, the machine in 3D, its
    figures and the inputs (dated ``created``, ISO 8601; None: now)."""
    from hydrotraj.files.provenance import now_utc
    from hydrotraj.report.html_front import assumptions_html, figure_groups
    from hydrotraj.report.html_inputs import inputs_html

    title = f"hydrotraj time-optimal report: {case.plant.name}, task {case.task.name}"
    parts = [
        _page_head(title),
        f'<p class="sub">Machine: {html_text(case.machine_source)}. Task: '
        f"{html_text(case.task_source)}, path "
        f"{html_text(' → '.join(t.name for t in case.task.targets))}.</p>",
    ]
    uniform = run.uniform.verdict
    label = run.uniform.trajectory.label
    rows = [
        table_row(
            [
                "time-optimal (TOPP-RA, re-checked)",
                "none" if run.duration_s is None else shortest_display(run.duration_s),
                "FEASIBLE" if run.feasible else run.reason,
            ],
            css="" if run.feasible else "over",
        ),
        table_row(
            [
                f"task's {label} profile, uniformly time-scaled",
                "none"
                if uniform.shortest_duration_s is None
                else shortest_display(uniform.shortest_duration_s),
                f"set by {uniform.shortest_reason}" if uniform.shortest_reason else "",
            ]
        ),
    ]
    parts.append(table_html(["motion", "shortest duration", "verdict"], rows))
    if run.optimal.result is not None:
        result = run.result
        kinds = dict(zip(result.layout.joint_names, result.layout.joint_kinds, strict=True))
        spans = [
            table_row(
                [
                    f"{s.s_start:.3f}–{s.s_end:.3f}",
                    f"{s.t_start:.2f}–{s.t_end:.2f} s",
                    s.component,
                    title_of(s.limit),
                ]
            )
            for s in run.active
        ]
        parts += [
            "<h2>What sets the pace</h2>",
            '<p class="note">Where a limit is at 99 % of its capacity or more.</p>',
            table_html(["path s", "time", "component", "limit"], spans),
            _notes_html(result.verdict.notes),
            "<h2>Verdict of the time-optimal motion</h2>",
            _violations_table(result, kinds),
            "<h3>Margins</h3>",
            _margins_table(result),
            _machine_section(result),
            "<h2>Figures</h2>",
            figure_groups(result, figures, _data_uri),
            assumptions_html(case, [result]),
        ]
    shown = None if run.duration_s is None else [run.duration_s]
    parts += [inputs_html(case, created or now_utc(), shown), "</body></html>"]
    return "\n".join(parts)


def _energy_text(energy_j: float | None) -> str:
    return "" if energy_j is None else f"{energy_j / 1e3:.1f} kJ"


def render_plan_html(
    case: Case,
    run: PlanRun,
    figures: Sequence[tuple[str, Path]],
    *,
    created: str | None = None,
) -> str:
    """The report page of a plan: its duration and energy beside ``optimize``'s on the task's
    path (and, for an energy plan, the task's own profile at the same duration), how it was
    found, its verdict, the machine in 3D, its figures and the inputs (dated ``created``,
    ISO 8601; None: now)."""
    from hydrotraj.files.provenance import now_utc
    from hydrotraj.report.html_inputs import inputs_html

    what = "shortest motion" if run.objective == "time" else "least-energy motion"
    title = f"hydrotraj plan ({what}): {case.plant.name}, task {case.task.name}"
    parts = [
        _page_head(title),
        f'<p class="sub">Machine: {html_text(case.machine_source)}. Task: '
        f"{html_text(case.task_source)}, path "
        f"{html_text(' → '.join(t.name for t in case.task.targets))}.</p>",
    ]
    verdict = "FEASIBLE" if run.feasible else run.reason
    rows = [
        table_row(
            [
                "planned (shape and timing free, re-checked)"
                if run.improved
                else "planned: the task's own motion kept",
                "none" if run.duration_s is None else shortest_display(run.duration_s),
                _energy_text(run.energy_j if run.feasible else None),
                verdict,
            ],
            css="" if run.feasible else "over",
        ),
        table_row(
            [
                "the task's path, time-optimal (optimize)",
                "none"
                if run.fixed_path_duration_s is None
                else shortest_display(run.fixed_path_duration_s),
                "",
                "FEASIBLE" if run.fixed.feasible else run.fixed.reason,
            ]
        ),
    ]
    if run.reference is not None:
        rows.append(
            table_row(
                [
                    f"the task's {run.reference.trajectory.label} profile in the same time",
                    shortest_display(run.reference.duration_s),
                    _energy_text(run.reference_energy_j),
                    "FEASIBLE" if run.reference.verdict.feasible else "NOT FEASIBLE",
                ]
            )
        )
    parts.append(table_html(["motion", "duration", "pump energy", "verdict"], rows))
    if run.reason:
        parts.append(f'<p class="note">{html_text(run.reason)}.</p>')
    if run.method is not None:
        m = run.method
        parts.append(
            '<p class="note">Found by sequential convex programming over the path shape '
            f"(quintic Hermite, {m.knots_per_segment} free knots between path points, "
            f"{m.unknowns} unknowns) and the path speed on {m.grid_points} grid points: "
            f"{m.taken} of {m.steps} steps taken ({html_text(m.ended)}), "
            f"{m.seconds:.1f} s.</p>"
        )
    if run.result is not None and run.feasible:
        result = run.result
        kinds = dict(zip(result.layout.joint_names, result.layout.joint_kinds, strict=True))
        parts += [
            _notes_html(result.verdict.notes),
            "<h2>Verdict of the planned motion</h2>",
            _violations_table(result, kinds),
            "<h3>Margins</h3>",
            _margins_table(result),
            _machine_section(result),
            "<h2>Figures</h2>",
            _figures_html(figures),
        ]
    shown = None if run.duration_s is None else [run.duration_s]
    parts += [inputs_html(case, created or now_utc(), shown), "</body></html>"]
    return "\n".join(parts)


def render_study_html(
    study, frame, figures: Sequence[tuple[str, Path]], *, created: str | None = None
) -> str:
    """The report page of a sweep: the study's axes, the results in numbers, the maps, and
    the base machine and task it varies (dated ``created``, ISO 8601; None: now)."""
    from hydrotraj.files.provenance import now_utc
    from hydrotraj.report.html_inputs import inputs_html

    title = f"hydrotraj sweep: {study.case.plant.name}, task {study.case.task.name}"
    axes = [table_row([a.path, f"{len(a.values):,}", _axis_range(study, a)]) for a in study.axes]
    feasible = int(frame["feasible"].sum()) if len(frame) else 0
    parts = [
        _page_head(title),
        f'<p class="sub">Study: {html_text(study.source)}. {len(frame):,} of {study.count:,} '
        f"cases done, {feasible:,} feasible. One row per case in cases/ (Parquet).</p>",
        table_html(["axis", "values", "range"], axes),
        "<h2>Maps</h2>",
        _figures_html(figures),
        inputs_html(study.case, created or now_utc()),
        "</body></html>",
    ]
    return "\n".join(parts)


def _axis_range(study, axis) -> str:
    """``60 … 160 L/min``, ``6 … 10 s``: an axis's values in the unit engineers read (a
    parameter's as in the inputs tables), or per coordinate for a grid of positions (m)."""
    from hydrotraj.report.inputs import field_unit, number

    if axis.target is not None:
        spans = zip(*axis.values, strict=True)
        return ", ".join(
            f"{c} {_span(min(v), max(v), number)} m" for c, v in zip("xyz", spans, strict=True)
        )
    if axis.parameter is None:
        unit, factor = "s", 1.0
    else:
        field = study.case.params.field(axis.parameter)
        unit, factor = field_unit(field, axis.parameter.split(".")[0])
    low, high = min(axis.values) * factor, max(axis.values) * factor
    return f"{_span(low, high, number)} {unit}".strip()


def _span(low: float, high: float, number) -> str:
    return number(low) if low == high else f"{number(low)} … {number(high)}"


def render_loadchart_html(
    chart: LoadChart, figures: Sequence[tuple[str, Path]], *, created: str | None = None
) -> str:
    """The report page of a load chart: the rated lifting moment of each extension state,
    the largest load against outreach, the figures, what the chart assumes, and the inputs
    (dated ``created``, ISO 8601; None: now)."""
    from hydrotraj.files.provenance import now_utc
    from hydrotraj.report.html_inputs import chart_inputs_html

    load = (
        f"the load of {chart.task_source} ({chart.load_name}), its centre of mass at each position"
        if chart.task_source is not None
        else "a point load at the load link's origin (no task given)"
    )
    parts = [
        _page_head(f"hydrotraj load chart: {chart.machine}"),
        f'<p class="sub">Machine: {html_text(chart.machine_source)}. For {html_text(load)}. '
        f"Dynamic factor {chart.dynamic_factor:.2f}.</p>",
        _rated_table(chart),
        _chart_assumptions(chart),
    ]
    for s, state in enumerate(chart.states):
        heading = f"Largest load at outreach{', ' + state.name if state.name else ''}"
        parts += [f"<h2>{html_text(heading)}</h2>", _outreach_table(chart, s)]
    parts += ["<h2>Figures</h2>", _figures_html(figures)]
    parts += [chart_inputs_html(chart, created or now_utc()), "</body></html>"]
    return "\n".join(parts)


def _rated_table(chart: LoadChart) -> str:
    rows = []
    for s, state in enumerate(chart.states):
        rated = chart.rated_by_state[s]
        if rated is None:
            rows.append(table_row([state.name or "—", "nothing held", "", "", "", ""]))
            continue
        rows.append(
            table_row(
                [
                    state.name or "—",
                    f"{rated.tonne_metres:.2f}",
                    f"{rated.moment_nm / 1e3:.1f}",
                    f"{rated.load_kg:,.0f}",
                    f"{rated.outreach_m:g}",
                    f"{rated.height_m:g}",
                ],
                numeric={1, 2, 3, 4, 5},
            )
        )
    head = ["extension", "rated moment (t·m)", "(kN·m)", "load (kg)", "outreach (m)",
            "height (m)"]  # fmt: skip
    return table_html(head, rows)


def _chart_assumptions(chart: LoadChart) -> str:
    items = [
        "The machine at rest at each position (no dynamics): the largest load with every "
        "actuator within its relief pressure and within its share of its pump's relief, every "
        "stroke and joint range kept; the load's position is its centre of mass.",
        f"Every capacity is the static one divided by the dynamic factor {chart.dynamic_factor:g}.",
        "Outreach is the horizontal distance from the "
        + ("slew axis" if chart.slewing else "base")
        + "; height is above the base frame's origin. A position no pose reaches within the "
        "limits is out of reach (blank), not zero.",
    ]
    return _notes_html(items)


def _outreach_table(chart: LoadChart, state: int) -> str:
    low, high = chart.at_outreach(state)
    capacity = chart.capacity_kg[state]
    rows = []
    for r, outreach in enumerate(chart.outreach_m):
        if not math.isfinite(low[r]):
            continue
        column = np.where(np.isfinite(capacity[:, r]), capacity[:, r], np.inf)
        h_low = int(np.argmin(column))
        h_high = int(np.nanargmax(np.where(np.isfinite(capacity[:, r]), capacity[:, r], -1)))
        rows.append(
            table_row(
                [
                    f"{outreach:g}",
                    f"{low[r]:,.0f}",
                    str(chart.limiting[state, h_low, r]),
                    f"{high[r]:,.0f}",
                    f"{chart.height_m[h_high]:g}",
                ],
                numeric={0, 1, 3, 4},
            )
        )
    head = ["outreach (m)", "at every height (kg)", "limited by", "best (kg)", "at height (m)"]
    return table_html(head, rows)
