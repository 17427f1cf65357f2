"""Draw docs/figures/fourbar.svg: the forestry crane's tilt linkage as its file gives it.

Run from the project root: ``python docs/figures/fourbar.py``. Every point is read from the
built-in forestry crane (``hydrotraj example --write DIR --crane forestry``) and drawn in the
lift boom's frame (x along the boom, y across it; the tilt axis is z, out of the page): at the
drawn pose (``drawn_at``) as the file gives the pins, and at tilt −90 deg where hydrotraj's
loop closure moves them.
"""

from __future__ import annotations

import sys
from pathlib import Path

import matplotlib
import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from hydrotraj.files import build, examples, schema
from hydrotraj.files.reading import parse_yaml
from hydrotraj.plant.linkage import bracket_angles

EXAMPLE = "forestry_crane"
OTHER_DEG = -90.0


def _spec() -> schema.MachineSpec:
    text = examples.example_text("machine.yaml", EXAMPLE)
    return schema.machine_from_dict(parse_yaml(text, "machine.yaml"), "machine.yaml")


def _xy(point) -> tuple[float, float]:
    return float(point[0]), float(point[1])


def _label(ax: Axes, point, text: str, offset: tuple[int, int]) -> None:
    ax.annotate(text, _xy(point), offset, textcoords="offset points", fontsize=8)


def _drawn(ax: Axes, tilt) -> None:
    """The pins as the file gives them, on the boom (its link frame is its joint frame)."""
    link = tilt.linkage
    boom_length = 3.2
    rocker, pin, rod = (np.array(p.point) for p in (link.rocker.pivot, link.pin, link.rod_end))
    coupler = np.array(link.coupler.pivot.point) + np.array([boom_length, 0.0, 0.0])
    base = np.array(tilt.base_end.point)
    ax.plot([0, boom_length], [0, 0], color="0.6", lw=6, solid_capstyle="butt", zorder=0)
    ax.plot([boom_length, boom_length + 0.9], [0, 0], color="0.8", lw=6, zorder=0)
    ax.annotate("lift boom (x)", (1.0, 0.05), fontsize=8)
    ax.annotate("outer boom at tilt 0 (drawn_at)", (boom_length + 0.05, 0.05), fontsize=8)
    ax.plot(*zip(_xy(rocker), _xy(pin), strict=True), color="tab:purple", lw=3)
    ax.plot(*zip(_xy(coupler), _xy(pin), strict=True), color="tab:brown", lw=3)
    ax.plot(*zip(_xy(rocker), _xy(rod), _xy(pin), strict=True), color="tab:purple", lw=1)
    ax.plot(*zip(_xy(base), _xy(rod), strict=True), color="tab:green", lw=2.5)
    points = {
        "rocker.pivot": (rocker, (-30, 8)),
        "coupler.pivot": (coupler, (6, 6)),
        "pin": (pin, (-18, -16)),
        "rod_end": (rod, (8, -2)),
        "base_end": (base, (-10, -14)),
    }
    for text, (point, offset) in points.items():
        ax.plot(*_xy(point), "o", mfc="white", mec="black", ms=6)
        _label(ax, point, text, offset)
    for bracket, colour in ((link.rocker, "tab:purple"), (link.coupler, "tab:brown")):
        ax.plot(*_xy(bracket.body.com), "o", color=colour, ms=5)
    ax.annotate(f"rocker length {link.rocker.length:.3f} m", _xy((rocker + pin) / 2), (-95, -4),
                textcoords="offset points", fontsize=7, color="tab:purple")  # fmt: skip
    ax.annotate(f"coupler length {link.coupler.length:.3f} m", _xy((coupler + pin) / 2), (6, -4),
                textcoords="offset points", fontsize=7, color="tab:brown")  # fmt: skip


def _moved(ax: Axes, plant) -> None:
    """The linkage at tilt OTHER_DEG, from the built geometry's loop closure."""
    linkage = plant.linkages[0]
    geometry = linkage.geometry
    q = np.radians([OTHER_DEG])
    state = geometry.solve(q)
    rocker_angle, coupler_angle = (float(a[0]) for a in bracket_angles(state, q))
    e1, e2, _ = geometry.body_rotation().T
    # The geometry's points are in the tilt joint's frame: the boom's, moved 3.2 m along x.
    shift = np.array([3.2, 0.0, 0.0])
    rocker = geometry.rocker_pivot + shift
    pin = rocker + geometry.rocker_length * (np.cos(rocker_angle) * e1 + np.sin(rocker_angle) * e2)
    turn = np.array([[np.cos(q[0]), -np.sin(q[0]), 0], [np.sin(q[0]), np.cos(q[0]), 0], [0, 0, 1]])
    coupler = turn @ geometry.coupler_pivot + shift
    bracket, local = geometry.rod_end_in_bracket()
    angle = rocker_angle if bracket == "rocker" else coupler_angle
    origin = rocker if bracket == "rocker" else coupler
    x = np.cos(angle) * e1 + np.sin(angle) * e2
    rod = origin + local[0] * x + local[1] * np.cross(geometry.axis, x)
    base = geometry.base_point + shift
    tip = shift + turn @ np.array([0.9, 0.0, 0.0])
    style = {"alpha": 0.35, "zorder": 0}
    ax.plot(*zip(_xy(shift), _xy(tip), strict=True), color="0.6", lw=6, **style)
    ax.plot(*zip(_xy(rocker), _xy(pin), strict=True), color="tab:purple", lw=3, **style)
    ax.plot(*zip(_xy(coupler), _xy(pin), strict=True), color="tab:brown", lw=3, **style)
    ax.plot(*zip(_xy(base), _xy(rod), strict=True), color="tab:green", lw=2.5, **style)
    ax.annotate(f"tilt {OTHER_DEG:.0f} deg (solved)", _xy(tip), (4, 0),
                textcoords="offset points", fontsize=8, alpha=0.7)  # fmt: skip


def draw(path: Path) -> None:
    spec = _spec()
    plant = build.build_plant(spec, "machine.yaml")
    tilt = next(a for a in spec.actuators if a.type == "cylinder_fourbar")
    fig = Figure(figsize=(8.0, 5.0))
    ax = fig.subplots()
    _moved(ax, plant)
    _drawn(ax, tilt)
    ax.plot([], [], "o", color="0.3", ms=5, label="bracket bodies' centres of mass")
    ax.plot([], [], color="tab:green", lw=2.5, label="tilt cylinder")
    ax.set_aspect("equal")
    ax.set_xlim(0.9, 4.4)
    ax.set_ylim(-1.0, 0.3)
    ax.set_xlabel("x along the lift boom (m)")
    ax.set_ylabel("y (m)")
    ax.set_title("Forestry crane's tilt linkage in the lift boom's frame")
    ax.legend(loc="lower left", fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    with matplotlib.rc_context({"svg.hashsalt": "hydrotraj"}):
        fig.savefig(path, metadata={"Date": None})


if __name__ == "__main__":
    draw(Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).with_name("fourbar.svg"))
