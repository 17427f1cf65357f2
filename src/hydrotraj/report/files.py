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
from hydrotraj.report.publish import publishing
from hydrotraj.result import Result

if TYPE_CHECKING:
    from hydrotraj.optimal.run import OptimalRun
    from hydrotraj.plan.run import PlanRun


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
    for entry, m in zip(verdict_doc["limits"], verdict.margins, strict=True):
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


def write_timeseries_csv(run: Result, path: Path) -> None:
    """One row per sample, SI units; columns as :func:`hydrotraj.result.timeseries_columns`."""
    columns = run.columns()
    with path.open("w", newline="", encoding="utf-8") as handle:
        csv.writer(handle).writerow(columns.keys())
        # In blocks of rows, so a long run never holds its whole table as Python floats.
        values = list(columns.values())
        for start in range(0, len(run.t), 10_000):
            block = np.column_stack([v[start : start + 10_000] for v in values])
            np.savetxt(handle, block, delimiter=",", fmt="%.17g")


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


RUN_FILES = ("timeseries.csv", "verdict.json")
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
) -> list[Path]:
    """Write each run's folder (timeseries.csv, verdict.json, figures), with several runs the
    comparison of the durations (``durations_worst_ratio.png``), and report.html; every
    document dated alike.

    Returns the paths written, as they are after the move into ``out_dir``.
    """
    created = now_utc()
    written = []
    with publishing(out_dir) as staging:
        figures: dict[float, list[tuple[str, Path]]] = {}
        for run in runs:
            name = run_folder_name(run.duration_s)
            folder = staging / name
            folder.mkdir()
            progress(f"{name}: time series and verdict")
            write_timeseries_csv(run, folder / "timeseries.csv")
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
            page = render_html(case, runs, figures, comparison=comparison, created=created)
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
    doc = run.to_dict()
    if "verdict" in doc:
        with_end_stops(doc["verdict"], run.result)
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
) -> list[Path]:
    """Write the time-optimal run's folder (timeseries.csv, verdict.json, figures) and
    report.html, published like :func:`write_outputs`, dated alike."""
    return write_single_run(
        out_dir,
        OPTIMAL_FOLDER,
        run.optimal.result,
        lambda created: optimal_document(case, run, created),
        None if render_figures is None else lambda folder: render_figures(run, folder),
        None
        if render_html is None
        else lambda figures, created: render_html(case, run, figures, created=created),
        progress,
    )


def write_single_run(
    out_dir: Path,
    name: str,
    result: Result | None,
    document: Callable[[str], dict],
    render_figures: Callable[[Path], list[tuple[str, str]]] | None,
    render_html: Callable[[list[tuple[str, Path]], str], str] | None,
    progress: Callable[[str], None] = lambda message: None,
) -> list[Path]:
    """Write one run's folder ``name`` (timeseries.csv of ``result`` where there is one,
    verdict.json from ``document(created)``, figures drawn into the folder) and report.html,
    published like :func:`write_outputs`, every document dated alike."""
    created = now_utc()
    written = []
    with publishing(out_dir) as staging:
        folder = staging / name
        folder.mkdir()
        figures: list[tuple[str, Path]] = []
        if result is not None:
            progress(f"{name}: time series and verdict")
            write_timeseries_csv(result, folder / "timeseries.csv")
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
    doc = run.to_dict()
    if doc.get("verdict") is not None and run.result is not None:
        with_end_stops(doc["verdict"], run.result)
    doc.update({"machine": case.plant.name, "task": case.task.name})
    doc["provenance"] = provenance_document(case, created)
    return doc


def write_plan_outputs(
    case: Case,
    run: PlanRun,
    out_dir: Path,
    render_figures: Callable[[PlanRun, Path], list[tuple[str, str]]] | None = None,
    render_html: Callable[..., str] | None = None,
    progress: Callable[[str], None] = lambda message: None,
) -> list[Path]:
    """Write the plan's folder (timeseries.csv, verdict.json, figures) and report.html,
    published like :func:`write_outputs`."""
    return write_single_run(
        out_dir,
        PLAN_FOLDER,
        run.result if run.feasible else None,
        lambda created: plan_document(case, run, created),
        None if render_figures is None else lambda folder: render_figures(run, folder),
        None
        if render_html is None
        else lambda figures, created: render_html(case, run, figures, created=created),
        progress,
    )
