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
    """Write the maps as PNG into ``out_dir``; return [(title, file name)]."""
    if frame.empty:
        return []
    written = []
    for axis in study.axes:
        if axis.target is not None:
            written += _workspace_maps(axis.target, frame, out_dir)
    if len(study.axes) < 2 or any(a.target is not None for a in study.axes[:2]):
        return written
    x, y = study.axes[0].column, study.axes[1].column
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


def _workspace_maps(target: str, frame: pd.DataFrame, out_dir: Path) -> list[tuple[str, str]]:
    """The shortest duration over a grid of positions of one path point: a top view (x, y;
    the shortest over the heights and the other axes) and a side view (x, z), contoured.
    Positions the machine cannot reach, or no duration makes feasible, stay blank."""
    x, y, z = (f"{target}.{c}" for c in "xyz")
    written = []
    for (across, up), name, view in (((x, y), "top", "top view"), ((x, z), "side", "side view")):
        if frame[across].nunique() < 2 or frame[up].nunique() < 2:
            continue
        xs, ys, shortest = _grid(frame, across, up, "shortest_duration_s", "min")
        fig = Figure(figsize=(7.0, 5.5), dpi=DPI, layout="constrained")
        FigureCanvasAgg(fig)
        ax = fig.add_subplot()
        shown = np.where(np.isfinite(shortest), shortest, np.nan)
        if np.isfinite(shown).sum() >= 4:
            filled = ax.contourf(xs, ys, shown, levels=12, cmap="viridis")
            fig.colorbar(filled, ax=ax, label="shortest duration (s)")
            ax.contour(xs, ys, shown, levels=12, colors="white", linewidths=0.4)
        ax.plot(*np.meshgrid(xs, ys), ".", color="0.6", ms=2)
        ax.set_aspect("equal")
        ax.set_xlabel(f"{across} (m)")
        ax.set_ylabel(f"{up} (m)")
        title = f"Shortest duration with {target} here ({view})"
        ax.set_title(title, fontsize=11, loc="left")
        path = out_dir / f"workspace_{target}_{name}.png"
        fig.savefig(path, dpi=DPI)
        fig.clear()
        written.append((title, path.name))
    return written
