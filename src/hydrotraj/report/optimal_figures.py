"""The figure of a time-optimal run: path speed ṡ(s) against its limit curve, and which limit
is active where.

Top: the time-optimal path speed, the limit curve (the fastest path speed at which some path
acceleration satisfies every limit) and the task's own profile uniformly scaled to its
shortest duration (constant ṡ = 1/T). Bottom: one band per stretch of the path, coloured by
the limit that sets the pace there. Drawn on a stand-alone Agg figure, like the run figures.
"""

from __future__ import annotations

import warnings
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.patches import Patch

from hydrotraj.limits import title_of
from hydrotraj.report.figures import DEMAND_COLOR, DPI, LIMIT_COLOR

if TYPE_CHECKING:
    from hydrotraj.optimal.run import OptimalRun

PALETTE = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2")
"""Colours of the active limits, in the order they first appear."""


def path_speed_figure(run: OptimalRun, out_dir: Path) -> tuple[str, str]:
    """Write ``path_speed.png``; returns (title, file name). The path points are dotted
    vertical lines."""
    law = run.optimal.law
    assert law is not None
    path_points = law.at(run.result.trajectory.knots)[0]
    fig = Figure(figsize=(8.0, 5.2), dpi=DPI, layout="constrained")
    FigureCanvasAgg(fig)
    top, band = fig.subplots(2, 1, sharex=True, height_ratios=[4, 1])
    speed = np.sqrt(law.x)
    top.plot(
        law.grid, speed, color=DEMAND_COLOR, lw=1.6, label=f"time-optimal, {law.duration_s:.2f} s"
    )
    limit = run.profile.limit_x
    if limit is not None:
        top.plot(
            run.profile.grid, np.sqrt(limit), color=LIMIT_COLOR, lw=1.0, ls="--",
            label="limit curve (fastest possible)",
        )  # fmt: skip
    uniform = run.uniform.verdict.shortest_duration_s
    if uniform is not None:
        top.axhline(
            1.0 / uniform,
            color="0.45",
            lw=1.2,
            label=f"{run.uniform.trajectory.label}, {uniform:.2f} s",
        )
    for s in path_points[1:-1]:
        top.axvline(float(s), color="0.6", lw=0.8, ls=":")
    top.set_ylim(0.0, 1.25 * float(np.max(speed)))
    top.set_ylabel("path speed ṡ (1/s)")
    top.grid(True, color="0.88", lw=0.8)
    top.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8.5)
    top.set_title(f"Time-optimal path speed: {law.duration_s:.2f} s", fontsize=11, loc="left")
    handles = _active_band(band, run)
    band.set_xlim(0.0, 1.0)
    band.set_yticks([])
    band.set_xlabel("path parameter s")
    band.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8.0)
    path = out_dir / "path_speed.png"
    fig.savefig(path, dpi=DPI)
    fig.clear()
    return "Path speed and active limits", path.name


def _active_band(ax, run: OptimalRun) -> list[Patch]:
    colors: dict[tuple[str, str], str] = {}
    for span in run.active:
        key = (span.component, span.limit)
        color = colors.setdefault(key, PALETTE[len(colors) % len(PALETTE)])
        ax.axvspan(span.s_start, max(span.s_end, span.s_start + 1e-3), color=color, lw=0)
    return [
        Patch(color=color, label=f"{component} {title_of(limit)}")
        for (component, limit), color in colors.items()
    ]


def render_optimal_figures(run: OptimalRun, out_dir: Path) -> list[tuple[str, str]]:
    """The path-speed figure first, then every figure of the time-optimal motion's result."""
    from hydrotraj.report.figures import render_figures

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        first = path_speed_figure(run, out_dir)
    return [first, *render_figures(run.result, out_dir)]
