"""The report as a document: its first screen, its statement of the model, its figures in
groups. HTML fragments for :mod:`hydrotraj.report.html`; text through
:func:`hydrotraj.text.html_text`, numbers in display units to the digits they mean.

- **The first screen** says it all: the project fields (title, machine, task, author,
  date), the verdict of each duration with what limits it and by how much, the shortest
  feasible duration (uniform time scaling) and the time-optimal one, the machine's picture
  (its side view at the path points and the worst instant) and the key numbers (each pump's
  peak flow and power, each actuator's peak pressure, against their capacities).
- **The model** as assumed: rigid links, no friction but the efficiencies given, ideal
  valves and lines, each pump's circuit as its type describes it, what is not checked.
- **Figures in groups** (the machine, the motion, the actuators, the pumps), each group a
  collapsed ``<details>`` that prints open; each figure's title once (in the picture; the
  ``alt`` text carries it too).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from hydrotraj.limits import limit_name
from hydrotraj.report.common import shortest_display
from hydrotraj.text import html_text
from hydrotraj.units import DISPLAY

if TYPE_CHECKING:
    from hydrotraj.case import Case
    from hydrotraj.optimal.run import OptimalRun
    from hydrotraj.result import Result

PICTURE = "machine_side.png"
"""The figure the first screen shows: the machine seen from the side."""


def front_html(
    case: Case,
    runs: Sequence[Result],
    picture: Path | None,
    created: str,
    optimal: OptimalRun | None,
    data_uri,
) -> str:
    """The first screen: ``<header class="front">`` with the project fields, the verdicts,
    the durations, the picture (``picture``: a PNG, None: not drawn) and the key numbers."""
    title = case.project.title or f"{case.plant.name}: {case.task.name}"
    fields = [
        ("Machine", f"{case.plant.name} ({case.machine_source})"),
        (
            "Task",
            f"{case.task.name} ({case.task_source}), path "
            + " → ".join(t.name for t in case.task.targets),
        ),
        ("Author", case.project.author or "—"),
        ("Date", case.project.date or created[:10]),
    ]
    rows = "".join(f"<dt>{html_text(k)}</dt><dd>{html_text(v)}</dd>" for k, v in fields)
    image = ""
    if picture is not None:
        image = (
            f'<figure class="picture"><img class="picture" alt="The machine seen from the side'
            f' at the path points and at the worst instant" src="{data_uri(picture)}"></figure>'
        )
    return (
        f'<header class="front"><h1>{html_text(title)}</h1>'
        f'<dl class="fields">{rows}</dl>'
        f'<div class="front-grid"><div class="front-verdicts">{_verdicts(runs, optimal)}</div>'
        f'{image}<div class="front-numbers">{_key_numbers(runs)}</div></div></header>'
    )


def _verdicts(runs: Sequence[Result], optimal: OptimalRun | None) -> str:
    """Per duration its verdict and what limits it; the shortest and time-optimal ones."""
    rows = []
    for run in runs:
        v = run.verdict
        worst = v.limits[0] if v.limits else None
        limited = "—" if worst is None else (
            f"{limit_name(worst.limit, worst.component)} at {_percent(worst.worst_ratio)}"
        )  # fmt: skip
        badge = "FEASIBLE" if v.feasible else "NOT FEASIBLE"
        css = "feasible" if v.feasible else "infeasible"
        rows.append(
            f'<tr><td class="num">{run.duration_s:g} s</td>'
            f'<td><span class="badge {css}" id="front-verdict-{run.duration_s:.10g}s">'
            f"{badge}</span></td><td>{html_text(limited)}</td></tr>"
        )
    lines = []
    if runs:
        v = runs[0].verdict
        if v.shortest_duration_s is not None:
            lines.append(
                f"<strong>Shortest feasible duration</strong> of this path and profile: "
                f"{html_text(shortest_display(v.shortest_duration_s))}, set by "
                f"{html_text(v.shortest_reason)}."
            )
        elif v.shortest_reason:
            lines.append(f"<strong>No feasible duration</strong>: {html_text(v.shortest_reason)}.")
    if optimal is not None:
        if optimal.duration_s is not None:
            lines.append(
                f"<strong>Time-optimal</strong> along the same path (every limit at once): "
                f"{html_text(shortest_display(optimal.duration_s))}."
            )
        else:
            lines.append(f"<strong>Time-optimal</strong>: none ({html_text(optimal.reason)}).")
    summary = "".join(f"<p>{line}</p>" for line in lines)
    return (
        '<div class="scroll"><table class="verdicts"><thead><tr><th>duration</th>'
        "<th>verdict</th><th>limited by (worst)</th></tr></thead>"
        f"<tbody>{''.join(rows)}</tbody></table></div>{summary}"
    )


def _key_numbers(runs: Sequence[Result]) -> str:
    """Peak pump flows and powers and actuator pressures of each run, with the capacity."""
    if not runs:
        return ""
    flow, power, pressure = DISPLAY["flow"], DISPLAY["power"], DISPLAY["pressure"]
    first = runs[0]
    rows: list[tuple[str, list[float], float]] = []
    for pump in first.layout.pumps:
        circuit = first.circuit(pump.name)
        rows.append(
            (f"{pump.name} flow ({flow[0]})",
             [float(r.pumps[pump.name].flow.max()) * flow[1] for r in runs],
             circuit.max_flow_m3s * flow[1])
        )  # fmt: skip
        if circuit.power_limited:
            rows.append(
                (f"{pump.name} power ({power[0]})",
                 [float(r.pumps[pump.name].power.max()) * power[1] for r in runs],
                 circuit.max_power_w * power[1])
            )  # fmt: skip
    for model in first.state.models:
        rows.append(
            (f"{model.name} pressure ({pressure[0]})",
             [float(r.actuators[model.name].pressure.max()) * pressure[1] for r in runs],
             model.p_relief_pa * pressure[1])
        )  # fmt: skip
    head = "".join(f'<th class="num">T\u00a0=\u00a0{r.duration_s:g}\u00a0s</th>' for r in runs)
    body = "".join(
        f"<tr><td>{html_text(name)}</td>"
        + "".join(
            f'<td class="num{" over" if v > cap * (1 + 1e-9) else ""}">{_digits(v)}</td>'
            for v in values
        )
        + f'<td class="num">{_digits(cap)}</td></tr>'
        for name, values, cap in rows
    )
    return (
        '<div class="scroll"><table class="key"><thead><tr><th>peak demand</th>'
        f'{head}<th class="num">capacity</th></tr></thead><tbody>{body}</tbody></table></div>'
    )


def assumptions_html(case: Case, runs: Sequence[Result]) -> str:
    """``<section id="model">``: what the numbers rest on, and what is not checked."""
    from hydrotraj.physics.circuits import circuit_models

    items = [
        "Rigid links, a rigid base and rigid ground: no deflection of booms, brackets, "
        "outriggers or tyres. Inverse dynamics of the rigid-body model by recursive "
        "Newton-Euler (Pinocchio), gravity as given; the load a rigid body with the given "
        "mass, centre of mass and inertia.",
        "No friction in joints or cylinders beyond the efficiencies given: the mechanical "
        "η_m and volumetric η_v of each actuator, η_total of each pump.",
        "Ideal valves and lines: no pressure drop across valves, hoses and pipes; the "
        "return pressure as given; oil incompressible (no hydraulic dynamics).",
    ]
    circuits = circuit_models(case.plant, case.params)
    for kind in sorted({type(c) for c in circuits}, key=lambda k: k.type):
        names = ", ".join(c.name for c in circuits if type(c) is kind)
        model = kind.model or "as its type computes it"
        items.append(f"Pumps {names} (circuit type {kind.type}): {model}.")
    if not circuits:
        items.append("No pumps: only the actuators' own limits are checked.")
    if runs:
        trajectory = runs[0].trajectory
        items.append(
            f"The motion: the task's {trajectory.label} profile through the path points' "
            f"IK solutions, sampled at {case.task.sample_rate_hz:g} Hz; the shortest duration "
            "by uniform time scaling of this path and profile, re-checked at that sampling."
        )
    items.append(
        "Judged at every sample: each actuator's pressure against its relief (its own, else "
        "its pump's), strokes, length tables, joint ranges and speeds, each pump's flow, "
        "pressure and input power. Not checked: the strength of the structure, the machine's "
        "stability against tipping, valve and pump response times."
    )
    body = "".join(f"<li>{html_text(item)}</li>" for item in items)
    return f'<section id="model"><h2>The model and its assumptions</h2><ul>{body}</ul></section>'


def figure_groups(run: Result, figures: Sequence[tuple[str, Path]], data_uri) -> str:
    """The run's figures in collapsed groups (the machine, the motion, each actuator's
    drive, each pump), in the order :func:`~hydrotraj.report.figures.figure_kinds` draws
    them; one group of them all where the count is not that order's (a figure added)."""
    if not figures:
        return "<p>No figures.</p>"
    from hydrotraj.report.figures import figure_kinds

    sizes = _group_sizes([kind for kind, _ in figure_kinds(run)])
    extra = len(figures) - sum(n for _, n in sizes)
    if extra == 1:  # a time-optimal run: its path speed first
        sizes.insert(0, ("The path speed against its limit", 1))
    elif extra != 0:
        sizes = [("Figures", len(figures))]
    parts, start = [], 0
    for name, count in sizes:
        if count == 0:
            continue
        group = figures[start : start + count]
        start += count
        images = "".join(
            f'<figure><img class="figure" alt="{html_text(title)}" src="{data_uri(Path(path))}">'
            "</figure>"
            for title, path in group
        )
        parts.append(
            f'<details class="figures"><summary>{html_text(name)} · {len(group)} '
            f"figure{'s' if len(group) != 1 else ''}</summary>{images}</details>"
        )
    return "".join(parts)


GROUPS = (
    ("The machine (side and top views)", ("machine_side", "machine_top")),
    ("The motion (the load, each joint)", ("load_motion", "joint_motion")),
    ("The actuators (drive against capacity)", ("drive_vs_time", "drive_vs_angle")),
    ("The pumps (flow, pressure, power)", ("pump_flow", "pump_pressure", "pump_power")),
    ("The energy of the cycle (and the motion achieved)", ("energy", "achieved")),
)
"""The report's figure groups, by the figure kinds each holds."""


def _group_sizes(kinds: list[str]) -> list[tuple[str, int]]:
    """(group, count) for the run's figure kinds, in :data:`GROUPS`' order (which is the
    order the figures are drawn in)."""
    return [(name, sum(kind in members for kind in kinds)) for name, members in GROUPS]


def _percent(ratio: float) -> str:
    return f"{ratio * 100:.0f}\u00a0%" if math.isfinite(ratio) else "∞"


def _digits(value: float) -> str:
    """A display value to the digits it means: 4 significant, at most one decimal from 100."""
    if not math.isfinite(value):
        return "none"
    if abs(value) >= 100:
        return f"{value:,.0f}"
    return f"{value:.3g}" if abs(value) < 10 else f"{value:.1f}"
