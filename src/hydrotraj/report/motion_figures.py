"""Figures of the motion: the machine drawn at the path points, the load's path and speed,
each joint's position, velocity and acceleration against its limits.

- Machine views: the side view (the vertical plane through the first joint's axis and the
  load: reach and height, m) and the top view (m), the machine drawn as its links, cylinders
  and load at each path point (grey, named) and at the worst instant of the worst violation
  (red), with the load's path between them. The points are those of
  :func:`~hydrotraj.report.machine_drawing.machine_drawing`.
- Load motion: x, y, z of the load point (m) and its speed (m/s) against time (s).
- Joint motion: position (deg, or m), velocity (deg/s, m/s) and acceleration (deg/s², m/s²)
  against time, with the joint's range and speed limit where it has them.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from matplotlib.axes import Axes

from hydrotraj.limits import JointAcceleration, JointRange, JointSpeed
from hydrotraj.report.figures import (
    DEMAND_COLOR,
    LIMIT_COLOR,
    Drawn,
    LimitStatus,
    figure_file_name,
    limit_status,
    new_figure,
    path_point_lines,
    shade_spans,
)
from hydrotraj.report.machine_drawing import (
    MachineDrawing,
    Pose,
    machine_drawing,
    side_view,
    z_up,
)
from hydrotraj.report.machine_drawing import top_view as top_projection
from hydrotraj.units import DISPLAY

if TYPE_CHECKING:
    from hydrotraj.result import Result

POSE_COLOR = "0.45"
CYLINDER_COLOR = "#e08a00"
WORST_COLOR = LIMIT_COLOR
PATH_COLOR = DEMAND_COLOR


# --- the machine ------------------------------------------------------------------------------


def machine_view(run: Result, view: str) -> Drawn:
    """The machine at the path points and the worst instant, seen from the side or from above
    (``view`` "side" or "top"); the lines drawn carry their base-frame points' projections."""
    drawing = machine_drawing(run)
    fig, (ax,) = new_figure(height_in=5.5)
    project = _projection(drawing, view)
    path = project(drawing.load_path, drawing.load_path)
    ax.plot(path[:, 0], path[:, 1], color=PATH_COLOR, lw=1.6, label="load path", gid="load-path")
    for pose in drawing.poses:
        _draw_pose(ax, pose, project)
    _ground_and_base(ax, drawing, view, project)
    ax.set_aspect("equal", adjustable="datalim")
    if view == "side" and drawing.slew_axis:
        ax.set_xlabel("reach from the slew axis (m)")
        subject = "machine, side view (the vertical plane through the boom)"
    elif view == "side":
        ax.set_xlabel("horizontal, in the plane of the first joint (m)")
        subject = "machine, side view (the plane the first joint turns in)"
    else:
        horizontal = ("x (m)", "y (m)") if z_up(drawing.up) else ("east (m)", "north (m)")
        ax.set_xlabel(horizontal[0])
        ax.set_ylabel(horizontal[1])
        subject = "machine, top view"
    if view == "side":
        ax.set_ylabel("height (m)")
    worst = next((p for p in drawing.poses if p.worst), None)
    title = f"{subject}, T = {run.duration_s:g} s\n"
    title += worst.label if worst is not None else "no limit exceeded"
    if drawing.notes:
        ax.text(0.01, 0.01, "; ".join(drawing.notes), transform=ax.transAxes, fontsize=8)
    color = WORST_COLOR if worst is not None else "#1b5e20"
    ax.set_title(title, color=color, fontsize=10, loc="left")
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8.5, framealpha=0.95)
    return Drawn(fig, title.replace("\n", "; "), figure_file_name(run, "machine", view))


BASE_HALF_M = 0.6
"""Half the width of the base drawn under the machine (m): where it stands, not its size."""
GROUND_COLOR = "#8d6e63"


def _ground_and_base(ax: Axes, drawing: MachineDrawing, view: str, project) -> None:
    """The ground (the base frame's level, height 0) in the side view, and the machine's
    base (its frame's origin) in both views."""
    origin = np.zeros((1, 3))
    toward = drawing.poses[0].load if drawing.poses else origin[0]
    base = project(origin, toward)[0]
    if view == "side":
        ax.axhline(0.0, color=GROUND_COLOR, lw=1.6, label="ground (the base's level)",
                   gid="ground")  # fmt: skip
        ax.plot([base[0] - BASE_HALF_M, base[0] + BASE_HALF_M], [base[1], base[1]],
                color="0.15", lw=6.0, solid_capstyle="butt", label="base", gid="base")  # fmt: skip
    else:
        ax.plot([base[0]], [base[1]], ls="none", marker="s", ms=14, mfc="0.3", mec="0.1",
                label="base", gid="base")  # fmt: skip


def _projection(drawing: MachineDrawing, view: str):
    """(points (K, 3), toward (K, 3) or (3,)) -> (K, 2) in the view's plane."""
    if view == "side":
        return lambda points, toward: side_view(drawing, points, toward)
    if view == "top":
        return lambda points, toward: top_projection(drawing, points)
    raise ValueError(f"unknown view {view!r}: expected 'side' or 'top'")


def _draw_pose(ax: Axes, pose: Pose, project) -> None:
    """One pose: links as thick lines, cylinders thinner, joints as dots, the load a square."""
    color = WORST_COLOR if pose.worst else POSE_COLOR
    tag = "worst" if pose.worst else f"pose-{pose.label}"
    for n, segment in enumerate(pose.links):
        xy = project(segment, pose.load)
        label = (
            ("worst instant" if pose.worst else "machine at the path points") if n == 0 else None
        )
        ax.plot(xy[:, 0], xy[:, 1], color=color, lw=3.2 if pose.worst else 2.6, alpha=0.9,
                solid_capstyle="round", label=label if _first(ax, label) else None,
                gid=f"{tag}-link-{n}")  # fmt: skip
    for n, (name, ends) in enumerate(pose.cylinders.items()):
        xy = project(ends, pose.load)
        label = "cylinders" if n == 0 and _first(ax, "cylinders") else None
        ax.plot(xy[:, 0], xy[:, 1], color=CYLINDER_COLOR, lw=1.8, label=label,
                gid=f"{tag}-cylinder-{name}")  # fmt: skip
    for name, where in pose.motors.items():
        xy = project(where[None, :], pose.load)
        label = "motors" if _first(ax, "motors") else None
        ax.plot(xy[:, 0], xy[:, 1], ls="none", marker="o", ms=10, mfc="none", mec=CYLINDER_COLOR,
                mew=2, label=label, gid=f"{tag}-motor-{name}")  # fmt: skip
    joints = project(pose.joints, pose.load)
    ax.plot(joints[:, 0], joints[:, 1], ls="none", marker="o", ms=3.5, color="black",
            gid=f"{tag}-joints")  # fmt: skip
    load = project(pose.load[None, :], pose.load)
    ax.plot(load[:, 0], load[:, 1], ls="none", marker="s", ms=8, mfc="white", mec=color, mew=2,
            gid=f"{tag}-load")  # fmt: skip
    text = pose.label if not pose.worst else f"worst, t = {pose.t:.2f} s"
    ax.annotate(text, (load[0, 0], load[0, 1]), xytext=(6, 6), textcoords="offset points",
                fontsize=9, color=color)  # fmt: skip


def _first(ax: Axes, label: str | None) -> bool:
    """Whether no line of the axes carries this legend label yet."""
    return label is not None and all(line.get_label() != label for line in ax.lines)


# --- the load ---------------------------------------------------------------------------------


def load_motion(run: Result) -> Drawn:
    """The load point's x, y, z (m) and speed (m/s) against time (s)."""
    fig, (top, bottom) = new_figure(rows=2, height_in=5.5)
    t = run.t
    for c, (axis, color) in enumerate(zip("xyz", ("#1f5fa8", "#2e8b57", "#8e44ad"), strict=True)):
        top.plot(t, run.load_position[:, c], color=color, lw=1.8, label=axis)
    top.set_ylabel("load position (m)")
    bottom.plot(t, run.load_speed, color=DEMAND_COLOR, lw=2.0, label="speed")
    bottom.set_ylabel("load speed (m/s)")
    bottom.set_ylim(bottom=0.0)
    bottom.set_xlabel("time (s)")
    for ax in (top, bottom):
        ax.set_xlim(t[0], t[-1])
        path_point_lines(ax, run)
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8.5)
    i = int(np.argmax(run.load_speed))
    title = (
        f"load point: position and speed, T = {run.duration_s:g} s "
        f"(top speed {run.load_speed[i]:.2f} m/s at t = {t[i]:.2f} s)"
    )
    top.set_title(title, fontsize=10, loc="left")
    return Drawn(fig, title, figure_file_name(run, "load_point", "motion"))


# --- one joint --------------------------------------------------------------------------------


def joint_motion(run: Result, joint: str) -> Drawn:
    """Position, velocity and acceleration of an independent joint against time, with its
    range, speed and acceleration limits (dashed red) and the spans where they are exceeded."""
    names = run.layout.joint_names
    k = names.index(joint)
    prismatic = run.layout.joint_kinds[k] == "prismatic"
    unit, scale = DISPLAY["length" if prismatic else "angle"]
    speed_unit = "m/s" if prismatic else f"{unit}/s"
    accel_unit = "m/s²" if prismatic else f"{unit}/s²"
    fig, axes = new_figure(rows=3, height_in=7.0)
    t = run.t
    series = (run.q[:, k], run.qd[:, k], run.qdd[:, k])
    labels = (f"position ({unit})", f"velocity ({speed_unit})", f"acceleration ({accel_unit})")
    for ax, values, label in zip(axes, series, labels, strict=True):
        ax.plot(t, values * scale, color=DEMAND_COLOR, lw=1.8)
        ax.set_ylabel(label)
        ax.set_xlim(t[0], t[-1])
        path_point_lines(ax, run)
    low, high = run.layout.joint_limits[k]
    for bound in (low, high):
        if math.isfinite(bound):
            axes[0].axhline(bound * scale, color=LIMIT_COLOR, ls="--", lw=1.2)
    statuses = tuple(
        limit_status(run, kind, joint)
        for kind in (JointRange.kind, JointSpeed.kind, JointAcceleration.kind)
    )
    speed_limit = run.limit(JointSpeed.kind, joint)
    if isinstance(speed_limit, JointSpeed):
        for sign in (-1.0, 1.0):
            axes[1].axhline(
                sign * speed_limit.max_speed * scale, color=LIMIT_COLOR, ls="--", lw=1.2
            )
    accel_limit = run.limit(JointAcceleration.kind, joint)
    if isinstance(accel_limit, JointAcceleration):
        for sign in (-1.0, 1.0):
            axes[2].axhline(
                sign * accel_limit.max_acceleration * scale, color=LIMIT_COLOR, ls="--", lw=1.2
            )
    for ax, status in zip(axes, statuses, strict=True):
        if status is not None:
            shade_spans(ax, status.spans)
    axes[-1].set_xlabel("time (s)")
    title = f"{joint}: motion, T = {run.duration_s:g} s{_limits_text(*statuses)}"
    exceeded = any(s is not None and s.exceeded for s in statuses)
    axes[0].set_title(title, fontsize=10, loc="left", color=LIMIT_COLOR if exceeded else "black")
    return Drawn(fig, title, figure_file_name(run, f"joint_{joint}", "motion"))


def _limits_text(
    range_status: LimitStatus | None,
    speed_status: LimitStatus | None,
    accel_status: LimitStatus | None = None,
) -> str:
    """``": range OK (worst 85 %), speed EXCEEDED (112 %)"``; empty for an unlimited joint."""
    pairs = (("range", range_status), ("speed", speed_status), ("acceleration", accel_status))
    parts = [
        f"{what} {'EXCEEDED' if s.exceeded else 'OK'} ({s.worst_ratio * 100:.0f} %)"
        for what, s in pairs
        if s is not None
    ]
    return f": {', '.join(parts)}" if parts else ": no range or speed limit"
