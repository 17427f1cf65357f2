"""Figures of a sweep: the feasibility map over two axes, and the shortest duration.

The first two axes of the study are the map's x and y; further axes are reduced to their
worst case (a point is feasible only if every case behind it is). Colour: the worst
utilisation of any limit (the 100 % contour is the feasibility boundary); a second map
gives the shortest feasible duration of the task's profile where the duration is not an
axis. Drawn on stand-alone Agg figures, like the run figures.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from hydrotraj.report.figures import DPI

if TYPE_CHECKING:
    import pandas as pd

    from hydrotraj.study.spec import Study


def _label(column: str) -> tuple[str, float]:
    """Axis label and the factor from SI to the unit shown."""
    if column == "duration_s":
        return "duration (s)", 1.0
    if column.endswith("max_flow"):
        return f"{column} (L/min)", 6e4
    if column.endswith(("relief_pressure", "margin")):
        return f"{column} (bar)", 1e-5
    if column.endswith("max_power"):
        return f"{column} (kW)", 1e-3
    if column.endswith(("bore", "rod")):
        return f"{column} (mm)", 1e3
    if column.endswith("mass"):
        return f"{column} (kg)", 1.0
    return column, 1.0


def _grid(frame: pd.DataFrame, x: str, y: str, value: str, reduce: str) -> tuple:
    table = frame.pivot_table(index=y, columns=x, values=value, aggfunc=reduce)
    return table.columns.to_numpy(), table.index.to_numpy(), table.to_numpy(dtype=float)


def render_study_figures(study: Study, frame: pd.DataFrame, out_dir: Path) -> list[tuple[str, str]]:
    """Write the maps as PNG into ``out_dir``; return [(title, file name)] (none for a
    one-axis study)."""
    if len(study.axes) < 2 or frame.empty:
        return []
    x, y = study.axes[0].column, study.axes[1].column
    written = []
    ratio = frame.assign(worst_ratio=frame["worst_ratio"].fillna(np.inf))
    xs, ys, worst = _grid(ratio, x, y, "worst_ratio", "max")
    written.append(
        _map(xs, ys, worst * 100, x, y, "worst utilisation (%)", "Feasibility: worst utilisation "
             "of any limit (100 % contour: the boundary)", out_dir / "feasibility.png", 100.0)
    )  # fmt: skip
    if "duration_s" not in (x, y):
        xs, ys, shortest = _grid(frame, x, y, "shortest_duration_s", "max")
        written.append(
            _map(xs, ys, shortest, x, y, "shortest duration (s)",
                 "Shortest feasible duration of the task's profile", out_dir / "shortest.png")
        )  # fmt: skip
    return written


def _map(xs, ys, values, x, y, what, title, path: Path, contour: float | None = None):
    fig = Figure(figsize=(7.5, 5.0), dpi=DPI, layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    (xlabel, fx), (ylabel, fy) = _label(x), _label(y)
    shown = np.where(np.isfinite(values), values, np.nan)
    mesh = ax.pcolormesh(xs * fx, ys * fy, shown, shading="nearest", cmap="viridis")
    fig.colorbar(mesh, ax=ax, label=what)
    if contour is not None and len(xs) > 1 and len(ys) > 1 and np.isfinite(shown).any():
        lines = ax.contour(xs * fx, ys * fy, shown, levels=[contour], colors="#c62828")
        ax.clabel(lines, fmt=lambda v: "100 %")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=11, loc="left")
    fig.savefig(path, dpi=DPI)
    fig.clear()
    return title, path.name
