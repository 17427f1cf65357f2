"""The figures of a plan: the load's path against the task's own, side and top, among the
obstacles; then every figure of the planned motion's result.

The side view is the vertical plane through the slew axis (the base z axis): the load's
horizontal distance from it (reach) against its height; the top view the base x-y plane. The
path points are marked on both. Drawn on stand-alone Agg figures, like the run figures.
"""

from __future__ import annotations

import warnings
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from hydrotraj.report.figures import DEMAND_COLOR, DPI, LIMIT_COLOR

if TYPE_CHECKING:
    from hydrotraj.plan.run import PlanRun
    from hydrotraj.result import Result

TASK_COLOR = "#7f7f7f"
OBSTACLE_COLOR = "#e0a040"
LOAD_PATH_FILE = "load_path.png"


def _own_path(run: PlanRun) -> Result | None:
    """The task's own motion along its path: ``optimize``'s, else the task's profile."""
    if run.reference is not None:
        return run.reference
    fixed = run.fixed
    return fixed.optimal.result if fixed.optimal.result is not None else fixed.uniform


def load_path_figure(run: PlanRun, out_dir: Path) -> tuple[str, str]:
    """Write ``load_path.png``: the planned load path and the task's own, side and top, the
    obstacles shaded; returns (title, file name)."""
    fig = Figure(figsize=(10.0, 4.6), dpi=DPI, layout="constrained")
    FigureCanvasAgg(fig)
    side, top = fig.subplots(1, 2)
    own = _own_path(run)
    for result, label, color, width in (
        (own, "the task's path", TASK_COLOR, 1.4),
        (run.result, "planned", DEMAND_COLOR, 2.0),
    ):
        if result is None:
            continue
        p = result.load_position
        side.plot(np.hypot(p[:, 0], p[:, 1]), p[:, 2], color=color, lw=width, label=label)
        top.plot(p[:, 0], p[:, 1], color=color, lw=width, label=label)
    marked = run.result if run.result is not None else own
    if marked is not None:
        _mark_points(side, top, marked)
    for obstacle in getattr(marked.params, "obstacles", ()) if marked is not None else ():
        _draw_obstacle(side, top, obstacle)
    side.set_xlabel("reach from the slew axis (m)")
    side.set_ylabel("height z (m)")
    side.set_title("Side (vertical plane through the load)")
    top.set_xlabel("x (m)")
    top.set_ylabel("y (m)")
    top.set_title("Top")
    for ax in (side, top):
        ax.set_aspect("equal", adjustable="datalim")
        ax.grid(True, lw=0.3)
    top.legend(loc="best", fontsize=8)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        fig.savefig(Path(out_dir) / LOAD_PATH_FILE)
    return "The load's path: planned and the task's own", LOAD_PATH_FILE


def _mark_points(side, top, result: Result) -> None:
    """The path points where the motion passes them, named."""
    trajectory = result.trajectory
    index = [result.sample_at(float(t)) for t in trajectory.knots]
    p = result.load_position[index]
    reach = np.hypot(p[:, 0], p[:, 1])
    side.scatter(reach, p[:, 2], color=LIMIT_COLOR, s=18, zorder=3)
    top.scatter(p[:, 0], p[:, 1], color=LIMIT_COLOR, s=18, zorder=3)
    for name, r, xy in zip(trajectory.point_names, reach, p, strict=True):
        side.annotate(name, (r, xy[2]), textcoords="offset points", xytext=(4, 4), fontsize=8)
        top.annotate(name, (xy[0], xy[1]), textcoords="offset points", xytext=(4, 4), fontsize=8)


def _draw_obstacle(side, top, obstacle) -> None:
    """An obstacle's outline in both views, from its own projections
    (``side_outline``: (reach, z) polygon; ``top_outline``: (x, y) polygon; either None)."""
    for ax, outline in ((side, obstacle.side_outline()), (top, obstacle.top_outline())):
        if outline is None:
            continue
        ax.fill(outline[:, 0], outline[:, 1], color=OBSTACLE_COLOR, alpha=0.35, lw=0)
        ax.plot(*np.vstack([outline, outline[:1]]).T, color=OBSTACLE_COLOR, lw=0.8)


def render_plan_figures(run: PlanRun, out_dir: Path) -> list[tuple[str, str]]:
    """The load-path figure first, then every figure of the planned motion's result."""
    from hydrotraj.report.figures import render_figures

    first = load_path_figure(run, out_dir)
    if run.result is None:
        return [first]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        return [first, *render_figures(run.result, out_dir)]
