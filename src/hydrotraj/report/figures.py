"""Figures of one run, as PNG files: demand against capacity, actuator by actuator and pump by pump.

- Per actuator (the study's Figure 2): the demanded drive force of its joint (kN·m, or kN for a
  prismatic joint), its static (gravity) part and the actuator's capacity band
  [drive_min, drive_max] at relief pressure, against time (s) and against the joint angle (deg,
  or m for a prismatic joint).
- Per pump (the study's Figure 3): the demanded flow (L/min) against the maximum flow, the
  pressure (bar) against the relief pressure, the input power (kW) against the maximum power.

Time spans where the limit shown is exceeded are shaded light red and the worst instant is
marked. Drawn with matplotlib's Agg canvas on stand-alone :class:`~matplotlib.figure.Figure`
objects: no pyplot state, so nothing stays open after a figure is saved.
"""

from __future__ import annotations

import io
import math
import re
import textwrap
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from hydrotraj.limits import ActuatorPressure, PumpFlow, PumpPower, PumpPressure
from hydrotraj.units import DISPLAY

if TYPE_CHECKING:
    from hydrotraj.case import Case
    from hydrotraj.durations import DurationScan
    from hydrotraj.plant.plant import ActuatorLayout as Actuator
    from hydrotraj.plant.plant import PumpLayout as Pump
    from hydrotraj.result import Result

FIGSIZE_IN = (8.0, 4.5)
"""Figure size (width, height) in inches."""
DPI = 110
"""Resolution of the PNG files (dots per inch)."""

VIOLATION_COLOR = "#f28b82"
DEMAND_COLOR = "#1f5fa8"
STATIC_COLOR = "#2e8b57"
LIMIT_COLOR = "#c62828"
BAND_COLOR = "#d9d9d9"
OK_COLOR = "#1b5e20"


@dataclass(frozen=True)
class LimitStatus:
    """How one (limit, component) fares over the run.

    Attributes:
        spans: [(t_start, t_end)] in s where demand exceeds capacity (empty if never).
        worst_ratio: largest demand / capacity; t_worst: when it happens (s).
    """

    spans: tuple[tuple[float, float], ...]
    worst_ratio: float
    t_worst: float

    @property
    def exceeded(self) -> bool:
        return bool(self.spans)


def limit_status(run: Result, limit: str, component: str) -> LimitStatus | None:
    """The verdict's spans and worst point for one limit of one component; None if unchecked."""
    verdict = run.verdict
    margin = next((m for m in verdict.limits if (m.limit, m.component) == (limit, component)), None)
    if margin is None:
        return None
    violation = next(
        (v for v in verdict.violations if (v.limit, v.component) == (limit, component)), None
    )
    spans = violation.spans if violation is not None else ()
    return LimitStatus(spans, margin.worst_ratio, margin.t_worst)


@dataclass(frozen=True, eq=False)
class Drawn:
    """A figure drawn, with its title and the PNG file name it is saved under."""

    figure: Figure
    title: str
    file_name: str


def figure_kinds(run: Result) -> list[tuple[str, str | None]]:
    """Every figure of a run as (kind, component), in the report's order: the machine at the
    path points (side, top), the load's motion, per independent joint its motion, per actuator
    drive vs time and vs joint angle, per pump flow, pressure and power; with pumps the
    energy of the cycle, and where a load-sensing pump saturates the motion achieved."""
    kinds: list[tuple[str, str | None]] = [("machine_side", None), ("machine_top", None)]
    kinds.append(("load_motion", None))
    kinds += [("joint_motion", name) for name in run.layout.independent_names]
    for act in run.layout.actuators:
        kinds += [("drive_vs_time", act.name), ("drive_vs_angle", act.name)]
    for pump in run.layout.pumps:
        kinds += [("pump_flow", pump.name), ("pump_pressure", pump.name), ("pump_power", pump.name)]
    if run.layout.pumps:
        kinds.append(("energy", None))
    if run.achieved is not None:
        kinds.append(("achieved", None))
    return kinds


def draw(run: Result, kind: str, component: str | None = None) -> Drawn:
    """One figure of ``run``: ``kind`` one of :data:`FIGURE_KINDS`; ``component`` the
    actuator, pump or joint it is about (None for the machine and the load).

    Raises:
        ValueError: an unknown kind, or a component the run has none of (the message lists
            what there is).
    """
    from hydrotraj.report import motion_figures

    if kind not in FIGURE_KINDS:
        raise ValueError(f"unknown figure {kind!r}: expected one of {', '.join(FIGURE_KINDS)}")
    options = [c for k, c in figure_kinds(run) if k == kind]
    if component not in options:
        shown = ", ".join(repr(c) for c in options)
        raise ValueError(f"figure {kind!r} is drawn for {shown}, not {component!r}")
    with warnings.catch_warnings():
        # matplotlib's layout and limit warnings (a flat curve, a crowded legend) are about
        # the drawing, not the machine; the figures are drawn all the same.
        warnings.simplefilter("ignore", UserWarning)
        if kind in _ACTUATOR_FIGURES:
            act = next(a for a in run.layout.actuators if a.name == component)
            return _ACTUATOR_FIGURES[kind](run, act)
        if kind in _PUMP_FIGURES:
            pump = next(p for p in run.layout.pumps if p.name == component)
            return _PUMP_FIGURES[kind](run, pump)
        if kind == "joint_motion":
            assert component is not None
            return motion_figures.joint_motion(run, component)
        if kind == "load_motion":
            return motion_figures.load_motion(run)
        if kind in ("energy", "achieved"):
            from hydrotraj.report import energy_figures

            if kind == "energy":
                return energy_figures.energy_breakdown(run)
            return energy_figures.achieved_motion(run)
        return motion_figures.machine_view(run, "side" if kind == "machine_side" else "top")


FIGURE_KINDS = (
    "machine_side",
    "machine_top",
    "load_motion",
    "joint_motion",
    "drive_vs_time",
    "drive_vs_angle",
    "pump_flow",
    "pump_pressure",
    "pump_power",
    "energy",
    "achieved",
)
"""What :func:`draw` (and ``Result.plot``) can draw."""


def render_figures(run: Result, out_dir: Path) -> list[tuple[str, str]]:
    """Write every figure of ``run`` (:func:`figure_kinds`) as PNG into ``out_dir``; return
    [(title, file name)]."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    written: list[tuple[str, str]] = []
    for kind, component in figure_kinds(run):
        drawn = draw(run, kind, component)
        drawn = _unique_name(drawn, {name for _, name in written})
        save_png(drawn, out_dir)
        written.append((drawn.title, drawn.file_name))
    return written


def _unique_name(drawn: Drawn, taken: set[str]) -> Drawn:
    """The figure under a file name no other figure of the run has: names made safe for
    files can meet (``a b`` and ``a_b``), and each figure must keep its own PNG."""
    name, n = drawn.file_name, 1
    while name in taken:
        n += 1
        name = drawn.file_name.removesuffix(".png") + f"_{n}.png"
    return Drawn(drawn.figure, drawn.title, name)


def render_comparison(case: Case, runs: list[Result], out_dir: Path) -> tuple[str, str]:
    """Write the figure of each limit's worst ratio against the duration, over the runs'
    durations (the shortest feasible duration is the first run's); return (title, name)."""
    from hydrotraj import api

    durations = [r.duration_s for r in runs]
    scan = api.scan_durations(case, durations, around=True, checked=runs[0].verdict)
    drawn = limits_vs_duration(scan)
    save_png(drawn, out_dir)
    return drawn.title, drawn.file_name


def save_png(drawn: Drawn, out_dir: Path) -> None:
    """Save the figure as ``out_dir / drawn.file_name`` and free its memory."""
    drawn.figure.savefig(Path(out_dir) / drawn.file_name, dpi=DPI)
    drawn.figure.clear()


# --- actuators -----------------------------------------------------------------------------


@dataclass(frozen=True)
class _DriveSeries:
    """One actuator's drive series in display units (N,), with the units' names."""

    drive: np.ndarray
    static: np.ndarray
    low: np.ndarray
    high: np.ndarray
    position: np.ndarray
    force_label: str
    position_label: str
    position_word: str


def _drive_series(run: Result, act: Actuator) -> _DriveSeries:
    """Demand, static part and capacity of ``act`` in kN·m (kN) against its joint in deg (m)."""
    prismatic = run.layout.joint_kind(act.joint) == "prismatic"
    force_unit, force_k = DISPLAY["force" if prismatic else "torque"]
    pos_unit, pos_k = DISPLAY["length" if prismatic else "angle"]
    demand = run.actuators[act.name]
    kind = "force" if prismatic else "torque"
    return _DriveSeries(
        drive=run.dynamics.drive[:, act.column] * force_k,
        static=run.dynamics.drive_static[:, act.column] * force_k,
        low=demand.drive_min * force_k,
        high=demand.drive_max * force_k,
        position=run.trajectory.q[:, act.column] * pos_k,
        force_label=f"{act.joint} drive {kind} ({force_unit})",
        position_label=f"{act.joint} {'position' if prismatic else 'angle'} ({pos_unit})",
        position_word="position" if prismatic else "angle",
    )


def _geometry_note(run: Result, act: Actuator) -> str:
    """Geometric violations of the actuator (stroke, length table), which a drive plot does
    not show."""
    violated = {(v.limit, v.component): v for v in run.verdict.violations}
    notes = [
        f"{limit.title} EXCEEDED ({_percent(violated[limit.kind, act.name].worst_ratio)})"
        for limit in run.limits
        if limit.component == act.name and limit.geometric and (limit.kind, act.name) in violated
    ]
    return f"; {', '.join(notes)}" if notes else ""


def drive_vs_time(run: Result, act: Actuator) -> Drawn:
    """Figure 2 (a): drive demand, static part and capacity band (kN·m or kN) vs time (s)."""
    s = _drive_series(run, act)
    status = limit_status(run, ActuatorPressure.kind, act.name)
    fig, ax = _new_axes()
    t = run.t
    _capacity_band(ax, t, s.low, s.high)
    ax.plot(t, s.static, color=STATIC_COLOR, lw=1.4, ls="-.", label="static part (gravity)")
    ax.plot(t, s.drive, color=DEMAND_COLOR, lw=2.0, label="demanded drive")
    ax.set_xlim(t[0], t[-1])
    path_point_lines(ax, run)
    if status is not None:
        shade_spans(ax, status.spans)
        _mark_worst(ax, status, status.t_worst, float(np.interp(status.t_worst, t, s.drive)))
    ax.set_xlabel("time (s)")
    ax.set_ylabel(s.force_label)
    title = _title(f"{act.name} ({act.joint}): drive vs time", run.duration_s, status)
    title += _geometry_note(run, act)
    return _finish(fig, ax, title, status, figure_file_name(run, act.name, "drive_time"))


def drive_vs_angle(run: Result, act: Actuator) -> Drawn:
    """Figure 2 (b): drive demand, static part and capacity band vs the joint angle (deg)."""
    s = _drive_series(run, act)
    status = limit_status(run, ActuatorPressure.kind, act.name)
    fig, ax = _new_axes()
    order = np.argsort(s.position, kind="stable")
    _capacity_band(ax, s.position[order], s.low[order], s.high[order])
    ax.plot(
        s.position, s.static, color=STATIC_COLOR, lw=1.4, ls="-.", label="static part (gravity)"
    )
    ax.plot(s.position, s.drive, color=DEMAND_COLOR, lw=2.0, label="demanded drive")
    if status is not None:
        inside = _in_spans(run.t, status.spans)
        if inside.any():
            over = np.where(inside, s.drive, np.nan)
            ax.plot(s.position, over, color=LIMIT_COLOR, lw=3.0, label="exceeded")
        i = run.sample_at(status.t_worst)
        _mark_worst(ax, status, float(s.position[i]), float(s.drive[i]))
    _path_point_markers(ax, run, s.position, s.drive)
    ax.set_xlabel(s.position_label)
    ax.set_ylabel(s.force_label)
    subject = f"{act.name} ({act.joint}): drive vs {s.position_word}"
    title = _title(subject, run.duration_s, status) + _geometry_note(run, act)
    return _finish(fig, ax, title, status, figure_file_name(run, act.name, "drive_angle"))


def _capacity_band(ax: Axes, x: np.ndarray, low: np.ndarray, high: np.ndarray) -> None:
    """Grey band between the pulling and pushing capacities, edges dashed."""
    ax.fill_between(x, low, high, color=BAND_COLOR, alpha=0.6, lw=0, label="capacity band")
    ax.plot(x, high, color="0.35", lw=1.0, ls="--", label="capacity at relief")
    ax.plot(x, low, color="0.35", lw=1.0, ls="--")


# --- pumps ---------------------------------------------------------------------------------


def pump_flow(run: Result, pump: Pump) -> Drawn:
    """Figure 3: the pump's demanded flow (L/min), its actuators' shares and its maximum flow."""
    unit, k = DISPLAY["flow"]
    status = limit_status(run, PumpFlow.kind, pump.name)
    fig, ax = _new_axes()
    t = run.t
    if len(pump.feeds) > 1:  # the shares of the actuators, when there is more than one
        for name in pump.feeds:
            ax.plot(t, run.actuators[name].flow * k, lw=1.0, alpha=0.85, label=name)
    total = run.pumps[pump.name].flow * k
    ax.plot(t, total, color=DEMAND_COLOR, lw=2.2, label="demanded flow (sum)")
    max_flow = run.circuit(pump.name).max_flow_m3s
    ax.axhline(max_flow * k, color=LIMIT_COLOR, ls="--", lw=1.4, label="max flow")
    return _finish_pump(run, fig, ax, status, total, f"flow ({unit})", pump.name, "flow")


def pump_pressure(run: Result, pump: Pump) -> Drawn:
    """The pump's pressure (bar): what its most loaded actuator needs, against the relief."""
    unit, k = DISPLAY["pressure"]
    status = limit_status(run, PumpPressure.kind, pump.name)
    fig, ax = _new_axes()
    circuit = run.circuit(pump.name)
    pressure = _finite(run.pumps[pump.name].pressure) * k
    what = "demanded pressure"
    if circuit.params.margin_pa > 0:
        what += f" (incl. {circuit.params.margin_pa * k:g} {unit} load-sensing margin)"
    ax.plot(run.t, pressure, color=DEMAND_COLOR, lw=2.0, label=what)
    ax.axhline(circuit.relief_pa * k, color=LIMIT_COLOR, ls="--", lw=1.4, label="relief pressure")
    label = f"pressure ({unit})"
    return _finish_pump(run, fig, ax, status, pressure, label, pump.name, "pressure")


def pump_power(run: Result, pump: Pump) -> Drawn:
    """The pump's input (shaft) power p·Q/η (kW) against the prime mover's maximum power."""
    unit, k = DISPLAY["power"]
    status = limit_status(run, PumpPower.kind, pump.name)
    fig, ax = _new_axes()
    power = _finite(run.pumps[pump.name].power) * k
    ax.plot(run.t, power, color=DEMAND_COLOR, lw=2.0, label="input power")
    max_power = run.circuit(pump.name).max_power_w
    if math.isfinite(max_power):
        ax.axhline(max_power * k, color=LIMIT_COLOR, ls="--", lw=1.4, label="max power")
    label = f"input power ({unit})"
    return _finish_pump(run, fig, ax, status, power, label, pump.name, "power")


def _finish_pump(
    run: Result,
    fig: Figure,
    ax: Axes,
    status: LimitStatus | None,
    y: np.ndarray,
    ylabel: str,
    pump: str,
    what: str,
) -> Drawn:
    """Shading, worst point, labels and title shared by the pump figures."""
    t = run.t
    ax.set_xlim(t[0], t[-1])
    ax.set_ylim(bottom=0.0)
    path_point_lines(ax, run)
    if status is not None:
        shade_spans(ax, status.spans)
        _mark_worst(ax, status, status.t_worst, float(np.interp(status.t_worst, t, y)))
    ax.set_xlabel("time (s)")
    ax.set_ylabel(ylabel)
    title = _title(f"{pump}: {what} vs time", run.duration_s, status)
    return _finish(fig, ax, title, status, figure_file_name(run, pump, what))


_ACTUATOR_FIGURES = {"drive_vs_time": drive_vs_time, "drive_vs_angle": drive_vs_angle}
_PUMP_FIGURES = {"pump_flow": pump_flow, "pump_pressure": pump_pressure, "pump_power": pump_power}


# --- shared pieces -------------------------------------------------------------------------


class ReportFigure(Figure):
    """A stand-alone matplotlib Figure (no pyplot) that Jupyter shows as a PNG by itself."""

    def _repr_png_(self) -> bytes:
        buffer = io.BytesIO()
        self.savefig(buffer, format="png", dpi=DPI)
        return buffer.getvalue()


def new_figure(rows: int = 1, height_in: float = FIGSIZE_IN[1]) -> tuple[Figure, list[Axes]]:
    """A figure of the report's width with ``rows`` axes stacked (sharing x), gridded."""
    fig = ReportFigure(figsize=(FIGSIZE_IN[0], height_in), dpi=DPI, layout="constrained")
    FigureCanvasAgg(fig)
    axes = list(fig.subplots(rows, 1, sharex=True, squeeze=False)[:, 0])
    for ax in axes:
        ax.grid(True, color="0.88", lw=0.8)
        ax.set_axisbelow(True)
    return fig, axes


def _new_axes() -> tuple[Figure, Axes]:
    fig, (ax,) = new_figure()
    return fig, ax


def _finish(fig: Figure, ax: Axes, title: str, status: LimitStatus | None, file_name: str) -> Drawn:
    """Title (red when exceeded) and the legend outside on the right."""
    color = LIMIT_COLOR if status is not None and status.exceeded else OK_COLOR
    ax.set_title(title, color=color, fontsize=11, loc="left")
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8.5, framealpha=0.95)
    return Drawn(fig, title, file_name)


def _title(subject: str, duration_s: float, status: LimitStatus | None) -> str:
    """``"<component>: <what>, T = 6 s: EXCEEDED (worst 108 %)"``, or OK, or not limited."""
    head = f"{subject}, T = {duration_s:g} s"
    if status is None:
        return f"{head}: no limit"
    verdict = "EXCEEDED" if status.exceeded else "OK"
    return f"{head}: {verdict} (worst {_percent(status.worst_ratio)} of capacity)"


def _percent(ratio: float) -> str:
    return f"{ratio * 100:.0f} %" if math.isfinite(ratio) else "∞"


def shade_spans(ax: Axes, spans: tuple[tuple[float, float], ...]) -> None:
    """Light red vertical bands over the time spans (s) where the limit is exceeded."""
    for i, (t0, t1) in enumerate(spans):
        label = "limit exceeded" if i == 0 else None
        ax.axvspan(t0, t1, color=VIOLATION_COLOR, alpha=0.35, lw=0, label=label)


def _mark_worst(ax: Axes, status: LimitStatus, x: float, y: float) -> None:
    """Open circle at the worst point, annotated with its utilisation and instant."""
    color = LIMIT_COLOR if status.exceeded else OK_COLOR
    ax.plot([x], [y], ls="none", marker="o", ms=9, mfc="none", mec=color, mew=2.0, label="worst")
    text = f"worst {_percent(status.worst_ratio)}\nat t = {status.t_worst:.2f} s"
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    right = (x - x0) > 0.7 * (x1 - x0)
    low = (y - y0) < 0.25 * (y1 - y0)
    ax.annotate(
        text,
        (x, y),
        xytext=(-12 if right else 12, 14 if low else -14),
        textcoords="offset points",
        fontsize=8.5,
        color=color,
        ha="right" if right else "left",
        va="bottom" if low else "top",
        bbox={"boxstyle": "round,pad=0.2", "fc": "white", "ec": color, "alpha": 0.85},
    )


def path_point_lines(ax: Axes, run: Result) -> None:
    """Dotted vertical lines at the interior path-point instants, named at the top."""
    names = run.trajectory.point_names
    for name, tk in zip(names[1:-1], run.trajectory.knots[1:-1], strict=True):
        ax.axvline(tk, color="0.5", lw=0.9, ls=":")
        ax.text(tk, 0.98, f" {name}", transform=ax.get_xaxis_transform(), va="top", fontsize=8.5)


def _path_point_markers(ax: Axes, run: Result, x: np.ndarray, y: np.ndarray) -> None:
    """Black dots where the joint passes the path points (S, M, E...), named."""
    names = run.trajectory.point_names
    for name, tk in zip(names, run.trajectory.knots, strict=True):
        i = run.sample_at(float(tk))
        ax.plot([x[i]], [y[i]], ls="none", marker="o", ms=4.5, color="black")
        ax.annotate(name, (x[i], y[i]), xytext=(4, 5), textcoords="offset points", fontsize=9)


def _in_spans(t: np.ndarray, spans: tuple[tuple[float, float], ...]) -> np.ndarray:
    """(N,) bool: the samples inside any span."""
    inside = np.zeros(t.shape, dtype=bool)
    for t0, t1 in spans:
        inside |= (t >= t0) & (t <= t1)
    return inside


def _finite(values: np.ndarray) -> np.ndarray:
    """Infinite values (undefined pressure at a dead-centre lever) become gaps in the curve."""
    return np.where(np.isfinite(values), values, np.nan)


def figure_file_name(run: Result, component: str, what: str) -> str:
    """``lift_cylinder_drive_time.png``: what the figure shows, safe for any component name.
    A run's figures are in its own folder (``6s/``, ``time-optimal/``), which says the
    duration."""
    slug = re.sub(r"[^A-Za-z0-9_-]+", "_", component).strip("_") or "component"
    return f"{slug}_{what}.png"


# --- several durations -----------------------------------------------------------------------

COMPARED_LIMITS = 8
"""Limits drawn in the comparison of durations: the worst ones at the shortest duration."""


def limits_vs_duration(scan: DurationScan) -> Drawn:
    """Each limit's worst ratio (%) against the duration (s), 100 % dashed, the shortest
    feasible duration marked, the durations asked for dotted; the limits most utilised at
    the shortest duration of the scan, at most :data:`COMPARED_LIMITS`. A ratio beyond the
    scale (an infinite one: a dead point, an overload at rest) is drawn at its top edge."""
    from hydrotraj.limits import limit_name

    fig, ax = _new_axes()
    d = scan.durations_s
    ratio = scan.worst_ratio * 100.0
    first = np.nan_to_num(ratio[0], nan=-1.0, posinf=np.inf) if len(d) else np.zeros(0)
    order = np.argsort(-first, kind="stable")[:COMPARED_LIMITS]
    finite = ratio[:, order][np.isfinite(ratio[:, order])]
    top = min(max(float(finite.max()) * 1.05, 110.0), 400.0) if finite.size else 150.0
    for n, j in enumerate(order):
        kind, component = scan.limits[j]
        label = limit_name(kind, component)
        if np.any(ratio[:, j] > top):
            label += " (beyond the scale)"
        # Limits fed by one pump often overlap: a second line style tells them apart.
        ax.plot(d, np.minimum(ratio[:, j], top), lw=1.8, ls="-" if n < 4 else "-.", label=label)
    ax.axhline(100.0, color=LIMIT_COLOR, ls="--", lw=1.3, label="capacity (100 %)")
    for asked in scan.asked_s:
        ax.axvline(asked, color="0.5", ls=":", lw=1.0)
        ax.text(asked, 0.98, f" {asked:g} s", transform=ax.get_xaxis_transform(), va="top",
                fontsize=8.5)  # fmt: skip
    if scan.shortest_s is not None:
        ax.axvline(scan.shortest_s, color=OK_COLOR, lw=2.0, label="shortest feasible")
        ax.annotate(f"shortest feasible\n{scan.shortest_s:.2f} s", (scan.shortest_s, 100.0),
                    xytext=(8, 18), textcoords="offset points", color=OK_COLOR, fontsize=9,
                    arrowprops={"arrowstyle": "->", "color": OK_COLOR})  # fmt: skip
    if len(d):
        ax.set_xlim(d[0], d[-1])
    ax.set_ylim(0.0, top)
    ax.set_xlabel("duration (s)")
    ax.set_ylabel("worst ratio (% of capacity)")
    head = "worst ratio of each limit against the duration"
    if scan.shortest_s is None:
        title = f"{head}: none feasible ({scan.shortest_reason})"
    else:
        title = f"{head}: shortest feasible {scan.shortest_s:.2f} s ({scan.shortest_reason})"
    wrapped = "\n".join(textwrap.wrap(title, 90))
    _finish(fig, ax, wrapped, None, "durations_worst_ratio.png")
    if scan.shortest_s is None:  # red: no duration makes the task feasible
        ax.set_title(wrapped, color=LIMIT_COLOR, fontsize=11, loc="left")
    return Drawn(fig, title, "durations_worst_ratio.png")
