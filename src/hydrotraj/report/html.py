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

from hydrotraj.limits import title_of
from hydrotraj.report.common import demand_and_capacity, end_stop_text, shortest_display
from hydrotraj.text import html_text
from hydrotraj.units import DISPLAY

if TYPE_CHECKING:
    from hydrotraj.case import Case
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
@media (max-width: 640px) {
  body { padding: 0.8rem 0.7rem 3rem; }
  h1 { font-size: 1.3rem; }
  .verdict { font-size: 1.4rem; }
  table { font-size: 0.82rem; }
  .bar { width: 5rem; }
  figure.viewer canvas { height: 18rem; }
}
ul.notes { background: var(--warn-bg); border-left: 4px solid #f9a825; padding: 0.4rem 1.8rem; }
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
) -> str:
    """The report page for ``runs`` of ``case``; ``figures`` maps a duration (s) to
    [(title, PNG path)]; ``comparison`` is the figure of the limits against the duration
    (with several runs); ``created`` the report's date (ISO 8601; None: now)."""
    from hydrotraj.files.provenance import now_utc
    from hydrotraj.report.html_inputs import inputs_html

    title = _page_title(case)
    parts = [
        _page_head(title),
        _intro(case, runs),
        _summary_table(runs),
    ]
    if comparison is not None:
        parts.append(_figures_html([comparison]))
    if runs:
        parts.append(_machine_section(_drawn_run(runs)))
    parts += [_run_section(run, _figures_for(figures, run.duration_s)) for run in runs]
    parts.append(inputs_html(case, created or now_utc(), [r.duration_s for r in runs]))
    parts.append("</body></html>")
    return "\n".join(parts)


def _drawn_run(runs: Sequence[Result]) -> Result:
    """The run the 3D view shows: the shortest that fails (its worst instant is drawn), or
    the first."""
    failing = [r for r in runs if not r.verdict.feasible]
    return min(failing, key=lambda r: r.duration_s) if failing else runs[0]


def _machine_section(run: Result) -> str:
    """The machine in 3D at the path points (and the worst instant) of one run."""
    from hydrotraj.report.machine_drawing import machine_drawing
    from hydrotraj.report.viewer3d import viewer_html

    drawing = machine_drawing(run)
    worst = next((p.label for p in drawing.poses if p.worst), "no limit exceeded")
    caption = f"The machine in 3D, T = {run.duration_s:g} s: {worst}"
    notes = _notes_html(drawing.notes)
    view = viewer_html(drawing, caption)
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
            "<h3>Violations</h3>",
            _violations_table(run, kinds),
            "<h3>Margins</h3>",
            _margins_table(run),
            "<h3>Figures</h3>",
            _figures_html(figures),
            "</section>",
        ]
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
    margins = run.verdict.margins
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
    return "\n".join(
        f'<figure><figcaption>{html_text(title)}</figcaption><img class="figure" '
        f'alt="{html_text(title)}" src="{_data_uri(Path(path))}"></figure>'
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
    return f"{ratio * 100:.1f} %" if math.isfinite(ratio) else "∞"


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
                "time-optimal (toppra, re-checked)",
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
            _figures_html(figures),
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
    axes = [table_row([a.path, f"{len(a.values):,}", _axis_range(a)]) for a in study.axes]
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


def _axis_range(axis) -> str:
    """``200 … 1600 (SI)``, or per coordinate for a grid of positions."""
    if axis.target is None:
        return f"{min(axis.values):g} … {max(axis.values):g} (SI)"
    spans = zip(*axis.values, strict=True)
    return ", ".join(f"{c} {min(v):g} … {max(v):g} m" for c, v in zip("xyz", spans, strict=True))
