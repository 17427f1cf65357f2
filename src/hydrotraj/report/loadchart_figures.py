"""The load chart drawn as crane makers print it, one figure per extension state.

Above, the working range seen from the side: outreach from the slew axis (m) against height
(m), each grid position reached shaded by the load it holds (kg) with lines of equal
capacity labelled, the machine's outline at the position of the rated moment, the ground
(the base frame's origin) and the rated moment's position marked. Below, the capacity (kg)
against outreach (m): a thin curve per height and, thick, the least over every height
reached (what the crane holds at that outreach, whatever the height). The dynamic factor
and the rated lifting moment are in the title.
"""

from __future__ import annotations

import math
import re
from typing import TYPE_CHECKING

import matplotlib
import numpy as np

from hydrotraj.report.figures import DPI, LIMIT_COLOR, Drawn, ReportFigure
from hydrotraj.report.machine_drawing import machine_drawing, side_view
from hydrotraj.report.motion_figures import CYLINDER_COLOR, POSE_COLOR

if TYPE_CHECKING:
    from pathlib import Path

    from matplotlib.axes import Axes

    from hydrotraj.loadchart import LoadChart

CURVES = 6
"""Heights drawn as their own capacity curve at most (evenly over those reached)."""
GROUND_COLOR = "#8d6e63"


def chart_file_name(chart: LoadChart, state: int) -> str:
    """``loadchart.png``, or per extension state ``loadchart_extension_1.6m.png``."""
    name = chart.states[state].name
    if not name:
        return "loadchart.png"
    slug = re.sub(r"[^A-Za-z0-9_.-]+", "_", name.replace(" m", "m")).strip("_")
    return f"loadchart_{slug}.png"


def chart_title(chart: LoadChart, state: int) -> str:
    """``load chart, extension 1.6 m: rated 7.65 t·m (75.1 kN·m) at 4.5 m; dynamic factor
    1.00``."""
    rated = chart.rated_by_state[state]
    where = f", {chart.states[state].name}" if chart.states[state].name else ""
    moment = (
        "nothing held"
        if rated is None
        else f"rated {rated.tonne_metres:.2f} t·m ({rated.moment_nm / 1e3:.1f} kN·m) "
        f"with {rated.load_kg:,.0f} kg at {rated.outreach_m:g} m"
    )
    return f"load chart{where}: {moment}; dynamic factor {chart.dynamic_factor:.2f}"


def draw_chart(chart: LoadChart, state: int = 0) -> Drawn:
    """The figure of one extension state (see the module docstring)."""
    fig = ReportFigure(figsize=(8.0, 8.2), dpi=DPI, layout="constrained")
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    FigureCanvasAgg(fig)
    top, bottom = fig.subplots(2, 1, height_ratios=(1.25, 1.0))
    _working_range(top, chart, state)
    _capacity_curves(bottom, chart, state)
    title = chart_title(chart, state)
    fig.suptitle(f"{chart.machine}\n{title}", fontsize=10.5, x=0.02, ha="left")
    return Drawn(fig, title, chart_file_name(chart, state))


def _working_range(ax: Axes, chart: LoadChart, state: int) -> None:
    """The side view: capacity cells, lines of equal capacity, the outline, the ground."""
    capacity = chart.capacity_kg[state]
    x, y = chart.outreach_m, chart.height_m
    step = float(np.diff(x[:2])[0]) if len(x) > 1 else 1.0
    edges_x = np.concatenate([x - step / 2, x[-1:] + step / 2])
    edges_y = np.concatenate([y - step / 2, y[-1:] + step / 2])
    masked = np.ma.masked_invalid(capacity)
    mesh = ax.pcolormesh(edges_x, edges_y, masked, cmap="YlGnBu", shading="flat", alpha=0.85)
    bar = ax.figure.colorbar(mesh, ax=ax, pad=0.01, fraction=0.05)
    bar.set_label("largest load (kg)")
    finite = capacity[np.isfinite(capacity)]
    if finite.size > 3 and np.ptp(finite) > 0 and len(x) > 1 and len(y) > 1:
        levels = _levels(finite)
        lines = ax.contour(x, y, masked, levels=levels, colors="0.15", linewidths=0.8)
        ax.clabel(lines, fmt=lambda v: f"{v:,.0f} kg", fontsize=7.5)
    ax.axhline(0.0, color=GROUND_COLOR, lw=2.0, label="ground (the base)")
    rated = chart.rated_by_state[state]
    if rated is not None and rated.outline is not None:
        _outline(ax, rated.outline)
        ax.plot([rated.outreach_m], [rated.height_m], ls="none", marker="*", ms=13,
                color=LIMIT_COLOR, label="rated moment")  # fmt: skip
    ax.set_xlim(edges_x[0], edges_x[-1])
    ax.set_ylim(min(edges_y[0], -0.3), edges_y[-1])
    ax.set_aspect("equal", adjustable="box")
    what = "slew axis" if chart.slewing else "base"
    ax.set_xlabel(f"outreach from the {what} (m)")
    ax.set_ylabel("height above the base (m)")
    ax.grid(True, color="0.85", lw=0.6)
    ax.legend(loc="upper right", fontsize=8, framealpha=0.9)


def _levels(values: np.ndarray) -> list[float]:
    """About six round capacities between the least and the greatest (kg)."""
    low, high = float(values.min()), float(values.max())
    raw = (high - low) / 6
    base = 10 ** math.floor(math.log10(raw))
    step = min((m * base for m in (1, 2, 2.5, 5, 10) if m * base >= raw), default=base)
    first = math.ceil(low / step) * step
    return [v for v in np.arange(first, high, step) if low < v < high]


def _outline(ax: Axes, outline) -> None:
    """The machine at the rated moment's position: links, cylinders, the load."""
    drawing = machine_drawing(outline)
    pose = drawing.poses[0]
    for n, segment in enumerate(pose.links):
        xy = side_view(drawing, segment, pose.load)
        ax.plot(xy[:, 0], xy[:, 1], color=POSE_COLOR, lw=2.6, solid_capstyle="round",
                label="the machine" if n == 0 else None)  # fmt: skip
    for ends in pose.cylinders.values():
        xy = side_view(drawing, ends, pose.load)
        ax.plot(xy[:, 0], xy[:, 1], color=CYLINDER_COLOR, lw=1.8)
    base = side_view(drawing, np.zeros((1, 3)), pose.load)[0]
    ax.plot([base[0] - 0.6, base[0] + 0.6], [0.0, 0.0], color="0.2", lw=5.0,
            solid_capstyle="butt", label="base")  # fmt: skip


def _capacity_curves(ax: Axes, chart: LoadChart, state: int) -> None:
    """Capacity against outreach: per height (thin), the least over the heights (thick)."""
    capacity = chart.capacity_kg[state]
    reached = np.flatnonzero(np.isfinite(capacity).any(axis=1))
    if reached.size:
        picks = np.unique(np.round(np.linspace(0, reached.size - 1, min(CURVES, reached.size))))
        colours = matplotlib.colormaps["viridis"](np.linspace(0.1, 0.85, len(picks)))
        for colour, pick in zip(colours, picks.astype(int), strict=True):
            h = reached[pick]
            ax.plot(chart.outreach_m, capacity[h], color=colour, lw=1.1, marker=".", ms=4,
                    label=f"at {chart.height_m[h]:g} m height")  # fmt: skip
    low, _ = chart.at_outreach(state)
    ax.plot(chart.outreach_m, low, color="black", lw=2.6, label="at every height reached")
    ax.set_ylim(bottom=0.0)
    ax.set_xlabel("outreach (m)")
    ax.set_ylabel("largest load (kg)")
    ax.grid(True, color="0.85", lw=0.6)
    ax.legend(loc="upper right", fontsize=7.5, framealpha=0.9)
    if chart.dynamic_factor != 1.0:
        ax.text(0.01, 0.02, f"static capacity / {chart.dynamic_factor:g} (dynamic factor)",
                transform=ax.transAxes, fontsize=8)  # fmt: skip


def render_chart_figures(chart: LoadChart, out_dir: Path) -> list[tuple[str, str]]:
    """Write every state's figure as PNG into ``out_dir``; [(title, file name)]."""
    written = []
    for state in range(len(chart.states)):
        drawn = draw_chart(chart, state)
        drawn.figure.savefig(out_dir / drawn.file_name, dpi=DPI)
        drawn.figure.clear()
        written.append((drawn.title, drawn.file_name))
    return written
