"""Machine-readable outputs: the JSON verdict document, timeseries.csv, and the --out folder.

The --out folder is published entry by entry (:mod:`hydrotraj.report.publish`): each of
hydrotraj's entries (a run folder, report.html) is replaced in one atomic step, so an error
or a kill midway leaves each old or new, never half written; what hydrotraj did not write
is kept as it is.
"""

from __future__ import annotations

import csv
import json
import math
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from hydrotraj.case import Case
from hydrotraj.files.provenance import now_utc, provenance_document
from hydrotraj.report.common import end_stop
from hydrotraj.report.publish import Producer, publishing
from hydrotraj.result import Result

if TYPE_CHECKING:
    from hydrotraj.loadchart import LoadChart
    from hydrotraj.optimal.run import OptimalRun
    from hydrotraj.plan.run import PlanRun


def check_producer(case: Case) -> Producer:
    """What ``check`` (and ``demo``) --out folders are written by: the command and the
    case's inputs and changes."""
    return Producer.of("check", case.inputs, case.changes)


def optimal_producer(case: Case) -> Producer:
    return Producer.of("optimize", case.inputs, case.changes)


def plan_producer(case: Case) -> Producer:
    return Producer.of("plan", case.inputs, case.changes)


def loadchart_producer(chart: LoadChart) -> Producer:
    return Producer.of("loadchart", chart.inputs)


def run_folder_name(duration_s: float) -> str:
    """Folder of one duration: ``6s``, ``10s``, ``8.23s``."""
    return f"{duration_s:.10g}s"


def run_document(
    case: Case, run: Result, created: str | None = None, *, provenance: bool = True
) -> dict:
    """The JSON description of one run (verdict plus what was run); with ``provenance``,
    what produced it (:func:`~hydrotraj.files.provenance.provenance_document`, dated
    ``created`` or now)."""
    doc = with_end_stops(run.verdict.to_dict(), run)
    traj = run.trajectory
    names = run.layout.independent_names
    doc.update(
        {
            "machine": run.layout.machine,
            "task": case.task.name,
            "profile": traj.label,
            "samples": len(run.t),
            "path_points": {
                name: {"t": float(t), "q": dict(zip(names, map(float, q), strict=True))}
                for name, t, q in zip(traj.point_names, traj.knots, traj.waypoints, strict=True)
            },
            "energy": run.energy.to_dict(),
            "achieved": None if run.achieved is None else run.achieved.to_dict(),
        }
    )
    if provenance:
        doc["provenance"] = provenance_document(case, created)
    return doc


def with_end_stops(verdict_doc: dict, run: Result) -> dict:
    """A verdict's JSON (:meth:`Verdict.to_dict`) with ``end_stop`` on every violation and
    every entry of ``limits``: the distance to the nearer end stop at the worst instant
    (``{"distance": SI, "unit": "m" | "rad", "end": ..., "text": ...}``, negative beyond
    the stop), or null for limits without end stops. Only adds fields."""
    verdict = run.verdict
    for entry, v in zip(verdict_doc["violations"], verdict.violations, strict=True):
        entry["end_stop"] = _end_stop_dict(run, v.limit, v.component, v.sample)
    for entry, m in zip(verdict_doc["limits"], verdict.limits, strict=True):
        entry["end_stop"] = _end_stop_dict(run, m.limit, m.component, m.sample)
    return verdict_doc


def _end_stop_dict(run: Result, kind: str, component: str, sample: int) -> dict | None:
    stop = end_stop(run, kind, component, sample)
    return None if stop is None else stop.to_dict()


def verdicts_document(case: Case, runs: list[Result], created: str | None = None) -> dict:
    """``{"runs": [...], "provenance": {...}}`` as printed by ``--json`` (the provenance
    once, for every run)."""
    return {
        "runs": [run_document(case, r, provenance=False) for r in runs],
        "provenance": provenance_document(case, created),
    }


def to_json(document: dict) -> str:
    """JSON with every non-finite number as null (JSON has no inf or NaN)."""
    return json.dumps(_finite(document), indent=2, allow_nan=False)


def _finite(value: object) -> object:
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_finite(v) for v in value]
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


COLUMN_UNITS: dict[str, tuple[str, str, float]] = {
    "time": ("s", "s", 1.0),
    "length": ("m", "m", 1.0),
    "speed": ("m/s", "m/s", 1.0),
    "acceleration": ("m/s^2", "m/s^2", 1.0),
    "angle": ("rad", "deg", 180.0 / math.pi),
    "angular_speed": ("rad/s", "deg/s", 180.0 / math.pi),
    "angular_acceleration": ("rad/s^2", "deg/s^2", 180.0 / math.pi),
    "force": ("N", "kN", 1e-3),
    "torque": ("N·m", "kN·m", 1e-3),
    "pressure": ("Pa", "bar", 1e-5),
    "flow": ("m3/s", "L/min", 6e4),
    "power": ("W", "kW", 1e-3),
    "lever": ("m/rad", "m/rad", 1.0),
    "dimensionless": ("", "", 1.0),
}
"""Per kind of time-series column (:meth:`Result.column_kinds`): its SI unit, the unit
``--units display`` writes it in, and that unit per SI unit (SI × factor = shown)."""
UNIT_SYSTEMS = ("si", "display")
"""What ``--units`` takes: SI (the default, names as they are, a units sidecar) or the
units engineers read, each column's in its header (``pressure.lift_cylinder [bar]``)."""
UNITS_SIDECAR = "timeseries.units.json"
"""Beside every timeseries.csv: each column's unit, as written."""


def timeseries_units(run: Result, units: str = "si") -> dict[str, str]:
    """Column name -> the unit it is written in (``""`` for a ratio), SI or display."""
    index = UNIT_SYSTEMS.index(units)
    return {name: COLUMN_UNITS[kind][index] for name, kind in run.column_kinds().items()}


def write_timeseries_csv(run: Result, path: Path, units: str = "si") -> None:
    """One row per sample; columns as :func:`hydrotraj.result.timeseries_columns`. In SI
    (``units="si"``) the names are bare; in ``"display"`` units (bar, L/min, kN, kN·m, kW,
    deg) each header carries its unit, ``pressure.lift_cylinder [bar]``, which
    ``check --trajectory`` reads back. Beside it, :data:`UNITS_SIDECAR` gives each column's
    unit as written."""
    columns = run.columns()
    kinds = run.column_kinds()
    display = units == "display"
    factors = np.array([COLUMN_UNITS[kinds[name]][2] if display else 1.0 for name in columns])
    written = timeseries_units(run, units)
    header = [
        f"{name} [{written[name]}]" if display and written[name] else name for name in columns
    ]
    with path.open("w", newline="", encoding="utf-8") as handle:
        csv.writer(handle).writerow(header)
        # In blocks of rows, so a long run never holds its whole table as Python floats.
        values = list(columns.values())
        for start in range(0, len(run.t), 10_000):
            block = np.column_stack([v[start : start + 10_000] for v in values]) * factors
            np.savetxt(handle, block, delimiter=",", fmt="%.17g")
    sidecar = {
        "file": path.name,
        "units": "SI" if not display else "display",
        "columns": {h: written[name] for h, name in zip(header, columns, strict=True)},
    }
    (path.parent / UNITS_SIDECAR).write_text(json.dumps(sidecar, indent=1) + "\n", "utf-8")


COMPARISON_FILE = "durations_worst_ratio.png"
"""The figure of the limits against the duration, with several durations."""


def planned_files(durations_s: Sequence[float], comparison: bool) -> list[str]:
    """The files :func:`write_outputs` writes for these durations whatever the runs give
    (the figures inside the run folders aside), relative to --out: for the checks made
    before any run (``comparison``: figures are drawn)."""
    files = [f"{run_folder_name(d)}/{name}" for d in durations_s for name in RUN_FILES] + [
        "report.html"
    ]
    if comparison and len({run_folder_name(d) for d in durations_s}) >= 2:
        files.append(COMPARISON_FILE)
    return files


RUN_FILES = ("timeseries.csv", UNITS_SIDECAR, "verdict.json")
"""What every run folder holds, beside its figures."""


FigureRenderer = Callable[[Result, Path], list[tuple[str, str]]]
ComparisonRenderer = Callable[[Case, list[Result], Path], tuple[str, str]]


def write_outputs(
    case: Case,
    runs: list[Result],
    out_dir: Path,
    render_figures: FigureRenderer | None = None,
    render_html: Callable[..., str] | None = None,
    progress: Callable[[str], None] = lambda message: None,
    render_comparison: ComparisonRenderer | None = None,
    units: str = "si",
    force: bool = False,
    optimal: OptimalRun | None = None,
) -> list[Path]:
    """Write each run's folder (timeseries.csv in ``units``, its units, verdict.json,
    figures), with several runs the comparison of the durations
    (``durations_worst_ratio.png``), and report.html; every document dated alike. The
    folder's manifest names ``check`` and the case's inputs (:func:`check_producer`); with
    ``force`` another command's results there are replaced. ``optimal``: the time-optimal
    run of the same path, for the report's first screen.

    Returns the paths written, as they are after the move into ``out_dir``.
    """
    created = now_utc()
    written = []
    with publishing(out_dir, check_producer(case), force) as staging:
        figures: dict[float, list[tuple[str, Path]]] = {}
        for run in runs:
            name = run_folder_name(run.duration_s)
            folder = staging / name
            folder.mkdir()
            progress(f"{name}: time series and verdict")
            write_timeseries_csv(run, folder / "timeseries.csv", units)
            (folder / "verdict.json").write_text(
                to_json(run_document(case, run, created)) + "\n", encoding="utf-8"
            )
            if render_figures is not None:
                progress(f"{name}: figures")
                figures[run.duration_s] = [
                    (title, folder / file) for title, file in render_figures(run, folder)
                ]
            written.append(out_dir / name)
        comparison = None
        if render_comparison is not None and len(runs) >= 2:
            progress("the durations compared")
            title, file = render_comparison(case, runs, staging)
            comparison = (title, staging / file)
            written.append(out_dir / file)
        if render_html is not None:
            progress("report.html")
            page = render_html(
                case, runs, figures, comparison=comparison, created=created, optimal=optimal
            )
            (staging / "report.html").write_text(page, encoding="utf-8")
            written.append(out_dir / "report.html")
    return written


OPTIMAL_FOLDER = "time-optimal"
"""The run folder of ``hydrotraj optimize --out``."""


def planned_optimal_files() -> list[str]:
    """What :func:`write_optimal_outputs` writes whatever the run gives (its figures
    aside), relative to --out."""
    return [f"{OPTIMAL_FOLDER}/{name}" for name in RUN_FILES] + ["report.html"]


def optimal_document(case: Case, run: OptimalRun, created: str | None = None) -> dict:
    """The JSON document of a time-optimal run (``optimize --json``, its verdict.json), with
    its provenance (dated ``created`` or now)."""
    return _run_document(case, run.to_dict(), run.result, created)


def _run_document(case: Case, doc: dict, result: Result | None, created: str | None) -> dict:
    """A run's JSON document with its verdict's end stops, the machine and task named and
    the provenance (dated ``created`` or now)."""
    if doc.get("verdict") is not None and result is not None:
        with_end_stops(doc["verdict"], result)
    doc.update({"machine": case.plant.name, "task": case.task.name})
    doc["provenance"] = provenance_document(case, created)
    return doc


def write_optimal_outputs(
    case: Case,
    run: OptimalRun,
    out_dir: Path,
    render_figures: Callable[[OptimalRun, Path], list[tuple[str, str]]] | None = None,
    render_html: Callable[..., str] | None = None,
    progress: Callable[[str], None] = lambda message: None,
    units: str = "si",
    force: bool = False,
) -> list[Path]:
    """Write the time-optimal run's folder (timeseries.csv in ``units`` and its units,
    verdict.json, figures) and report.html, published like :func:`write_outputs`, dated
    alike."""
    return write_single_run(
        out_dir,
        OPTIMAL_FOLDER,
        optimal_producer(case),
        run.optimal.result,
        lambda created: optimal_document(case, run, created),
        None if render_figures is None else lambda folder: render_figures(run, folder),
        None
        if render_html is None
        else lambda figures, created: render_html(case, run, figures, created=created),
        progress,
        units,
        force,
    )


def write_single_run(
    out_dir: Path,
    name: str,
    producer: Producer,
    result: Result | None,
    document: Callable[[str], dict],
    render_figures: Callable[[Path], list[tuple[str, str]]] | None,
    render_html: Callable[[list[tuple[str, Path]], str], str] | None,
    progress: Callable[[str], None] = lambda message: None,
    units: str = "si",
    force: bool = False,
) -> list[Path]:
    """Write one run's folder ``name`` (timeseries.csv of ``result`` in ``units`` where there
    is one, verdict.json from ``document(created)``, figures drawn into the folder) and
    report.html, published like :func:`write_outputs` for ``producer``, every document dated
    alike."""
    created = now_utc()
    written = []
    with publishing(out_dir, producer, force) as staging:
        folder = staging / name
        folder.mkdir()
        figures: list[tuple[str, Path]] = []
        if result is not None:
            progress(f"{name}: time series and verdict")
            write_timeseries_csv(result, folder / "timeseries.csv", units)
        (folder / "verdict.json").write_text(to_json(document(created)) + "\n", encoding="utf-8")
        if render_figures is not None and result is not None:
            progress(f"{name}: figures")
            figures = [(title, folder / file) for title, file in render_figures(folder)]
        written.append(out_dir / name)
        if render_html is not None:
            progress("report.html")
            (staging / "report.html").write_text(render_html(figures, created), encoding="utf-8")
            written.append(out_dir / "report.html")
    return written


PLAN_FOLDER = "planned"
"""The run folder of ``hydrotraj plan --out``."""


def planned_plan_files() -> list[str]:
    """What :func:`write_plan_outputs` writes whatever the plan gives (its figures aside),
    relative to --out."""
    return [f"{PLAN_FOLDER}/{name}" for name in RUN_FILES] + ["report.html"]


def plan_document(case: Case, run: PlanRun, created: str | None = None) -> dict:
    """The JSON document of a plan (``plan --json``, its verdict.json), with its provenance
    (dated ``created`` or now)."""
    return _run_document(case, run.to_dict(), run.result, created)


def write_plan_outputs(
    case: Case,
    run: PlanRun,
    out_dir: Path,
    render_figures: Callable[[PlanRun, Path], list[tuple[str, str]]] | None = None,
    render_html: Callable[..., str] | None = None,
    progress: Callable[[str], None] = lambda message: None,
    units: str = "si",
    force: bool = False,
) -> list[Path]:
    """Write the plan's folder (timeseries.csv in ``units``, verdict.json, figures) and
    report.html, published like :func:`write_outputs`."""
    return write_single_run(
        out_dir,
        PLAN_FOLDER,
        plan_producer(case),
        run.result if run.feasible else None,
        lambda created: plan_document(case, run, created),
        None if render_figures is None else lambda folder: render_figures(run, folder),
        None
        if render_html is None
        else lambda figures, created: render_html(case, run, figures, created=created),
        progress,
        units,
        force,
    )


LOADCHART_FILES = ("loadchart.csv", "loadchart.json", "report.html")
"""What ``hydrotraj loadchart --out`` writes whatever the chart gives (its figures aside)."""


def loadchart_document(chart: LoadChart, created: str | None = None) -> dict:
    """The JSON document of a load chart (``loadchart --json``, loadchart.json): the chart
    (:meth:`LoadChart.to_dict`) and what produced it."""
    from hydrotraj.files.provenance import provenance_of

    return {**chart.to_dict(), "provenance": provenance_of(chart.inputs, (), created)}


def write_loadchart_csv(chart: LoadChart, path: Path) -> None:
    """One row per grid position, each column's unit in its header (``capacity [kg]``):
    the extension state, outreach and height (m), whether it is reached, the largest load
    and the static one (kg, empty out of reach), the load's moment (kN·m), what limits it
    (or why it is out of reach), and the pose (deg; mm for a telescopic stage)."""
    kinds = dict(zip(chart.joint_names, chart.joint_kinds, strict=True))
    joints = [f"q.{name} [{'mm' if kinds[name] == 'prismatic' else 'deg'}]" for name in kinds]
    head = ["state", "outreach [m]", "height [m]", "reachable", "capacity [kg]",
            "static capacity [kg]", "lifting moment [kN·m]", "limiting", *joints]  # fmt: skip

    def cell(value: float | None, factor: float = 1.0, digits: int = 6) -> str:
        return "" if value is None else f"{value * factor:.{digits}g}"

    with path.open("w", newline="", encoding="utf-8") as handle:
        writer = csv.writer(handle)
        writer.writerow(head)
        for row in chart.rows():
            angles = [
                cell(row[f"q.{name}"], 1e3 if kind == "prismatic" else 180 / math.pi)
                for name, kind in kinds.items()
            ]
            writer.writerow(
                [
                    row["state"],
                    f"{row['outreach_m']:g}",
                    f"{row['height_m']:g}",
                    "yes" if row["reachable"] else "no",
                    cell(row["capacity_kg"], digits=7),
                    cell(row["static_capacity_kg"], digits=7),
                    cell(row["moment_nm"], 1e-3),
                    row["limiting"],
                    *angles,
                ]
            )


def write_loadchart_outputs(
    chart: LoadChart,
    out_dir: Path,
    render_figures: Callable[[LoadChart, Path], list[tuple[str, str]]] | None = None,
    render_html: Callable[..., str] | None = None,
    progress: Callable[[str], None] = lambda message: None,
    force: bool = False,
) -> list[Path]:
    """Write loadchart.csv, loadchart.json, the figures (one per extension state) and
    report.html into ``out_dir``, published like :func:`write_outputs`, dated alike."""
    created = now_utc()
    written = []
    with publishing(out_dir, loadchart_producer(chart), force) as staging:
        progress("the chart's table")
        write_loadchart_csv(chart, staging / "loadchart.csv")
        (staging / "loadchart.json").write_text(
            to_json(loadchart_document(chart, created)) + "\n", encoding="utf-8"
        )
        written += [out_dir / "loadchart.csv", out_dir / "loadchart.json"]
        figures: list[tuple[str, Path]] = []
        if render_figures is not None:
            progress("the chart's figures")
            for title, name in render_figures(chart, staging):
                figures.append((title, staging / name))
                written.append(out_dir / name)
        if render_html is not None:
            progress("report.html")
            page = render_html(chart, figures, created=created)
            (staging / "report.html").write_text(page, encoding="utf-8")
            written.append(out_dir / "report.html")
    return written
