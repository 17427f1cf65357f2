"""The ``hydrotraj`` command line. Thin over the API; heavy imports happen in the commands.

Exit status: 0 when the check ran (whatever the verdict), 2 on bad input (one paragraph on
stderr naming the file, the field and what was expected; no traceback). Text that comes from
the inputs (names, paths, values) is printed as text: no rich markup is interpreted in it and
control characters are shown as escapes.
"""

from __future__ import annotations

import math
import sys
import warnings
from pathlib import Path
from typing import Annotated

import typer

from hydrotraj.errors import InputError
from hydrotraj.text import printable, shown


def _placeholder_free(option):  # type: ignore[no-untyped-def]
    """typer's own --help shows ``<bool>`` beside it, as if it took a value: not so here."""
    if option is not None:
        option.metavar = ""
    return option


class _Command(typer.core.TyperCommand):
    """A command whose --help shows no value placeholder."""

    def get_help_option(self, ctx):  # type: ignore[no-untyped-def]
        return _placeholder_free(super().get_help_option(ctx))


class _Group(typer.core.TyperGroup):
    """The app: its own --help without a value placeholder too."""

    def get_help_option(self, ctx):  # type: ignore[no-untyped-def]
        return _placeholder_free(super().get_help_option(ctx))


app = typer.Typer(
    cls=_Group,
    add_completion=False,
    no_args_is_help=True,
    help="Can this hydraulic manipulator carry this load along this path in this time?",
    pretty_exceptions_enable=False,
)

MAX_DURATIONS = 20
"""Durations one command may check (each may write a folder of figures)."""

DurationOption = Annotated[
    list[str] | None,
    typer.Option(
        "--duration",
        "-d",
        metavar="T",
        help=f"Total duration to study, e.g. '6 s' (repeatable, at most {MAX_DURATIONS}). "
        "Default: the task's.",
    ),
]
OutOption = Annotated[
    str | None,
    typer.Option(
        "--out",
        "-o",
        metavar="DIR",
        help="Write time series, verdicts, figures and report.html into this folder.",
    ),
]
JsonOption = Annotated[
    bool,
    typer.Option("--json", metavar="", help="Print one JSON document with the verdicts on stdout."),
]
ProfileOption = Annotated[
    str | None,
    typer.Option(
        "--profile",
        metavar="NAME",
        help="Trajectory profile: cubic-via, quintic, trapezoidal or s-curve. Default: the task's.",
    ),
]
UnitsOption = Annotated[
    str,
    typer.Option(
        "--units",
        metavar="si|display",
        help="With --out: timeseries.csv in 'si' (names as they are; units in "
        "timeseries.units.json) or 'display' (bar, L/min, kN, kN·m, kW, deg; each header "
        "with its unit, e.g. 'pressure.lift_cylinder [bar]').",
    ),
]
FiguresOption = Annotated[
    bool, typer.Option("--figures/--no-figures", metavar="", help="With --out: draw the figures.")
]


def _version(value: bool) -> None:
    if value:
        from hydrotraj import __version__

        sys.stdout.write(f"hydrotraj {__version__}\n")
        raise typer.Exit()


@app.callback()
def _options(
    version: Annotated[
        bool,
        typer.Option(
            "--version",
            callback=_version,
            is_eager=True,
            metavar="",
            help="Print the version and exit.",
        ),
    ] = False,
) -> None:
    """Can this hydraulic manipulator carry this load along this path in this time?"""


def _stderr():
    from rich.console import Console

    return Console(stderr=True, highlight=False)


def _say(message: str, style: str = "") -> None:
    """One line on stderr; ``message`` is printed as it is (no markup)."""
    from rich.text import Text

    _stderr().print(Text(printable(message), style=style), soft_wrap=True)


def _fail(err: InputError) -> typer.Exit:
    from rich.text import Text

    text = Text.assemble(("error:", "bold red"), " ", printable(str(err)))
    _stderr().print(text, soft_wrap=True)
    return typer.Exit(2)


def _parse_durations(values: list[str] | None) -> list[float] | None:
    from hydrotraj.units import UnitError, to_si

    if not values:
        return None
    if len(values) > MAX_DURATIONS:
        raise InputError(
            "command line",
            "--duration",
            f"{len(values)} durations given; at most {MAX_DURATIONS} are checked in one command",
        )
    durations: list[float] = []
    for value in values:
        try:
            seconds = to_si(value, "time")
        except UnitError as err:
            raise InputError("command line", "--duration", str(err)) from None
        if seconds <= 0:
            raise InputError(
                "command line", "--duration", f"expected a positive duration, found {shown(value)}"
            )
        # Durations that would share a run folder (10 significant digits) are one run.
        if all(f"{seconds:.10g}" != f"{d:.10g}" for d in durations):
            durations.append(seconds)
    return durations


def _check_units(units: str) -> None:
    from hydrotraj.report.files import UNIT_SYSTEMS

    if units not in UNIT_SYSTEMS:
        raise InputError(
            "command line",
            "--units",
            f"expected one of {', '.join(UNIT_SYSTEMS)}, found {shown(units)}",
        )


def _check_profile(profile: str | None) -> None:
    from hydrotraj.motion.task import PROFILES

    if profile is not None and profile not in PROFILES:
        expected = ", ".join(PROFILES)
        raise InputError(
            "command line", "--profile", f"expected one of {expected}, found {shown(profile)}"
        )


def _out_folder(out: str | None) -> Path | None:
    """The --out folder, refused at once if it cannot be one (a file, under a file, not
    writable): before any file is read or any work done."""
    from hydrotraj.report.publish import check_target

    if out is None:
        return None
    if not out.strip():
        raise InputError("command line", "--out", "expected a folder, found an empty name")
    check_target(Path(out))
    return Path(out)


TitleOption = Annotated[
    str | None,
    typer.Option(
        "--title", metavar="TEXT", help="The report's title (default: the task's project.title)."
    ),
]
AuthorOption = Annotated[
    str | None,
    typer.Option(
        "--author",
        metavar="TEXT",
        help="Who made the study, for the report (default: the task's project.author).",
    ),
]


def _with_project(case, title: str | None, author: str | None):
    """The case with the command line's report title and author, where given."""
    import dataclasses

    from hydrotraj.text import printable

    changes = {k: printable(v)[:200] for k, v in (("title", title), ("author", author)) if v}
    if not changes:
        return case
    return dataclasses.replace(case, project=dataclasses.replace(case.project, **changes))


ForceOutOption = Annotated[
    bool,
    typer.Option(
        "--force",
        metavar="",
        help="Replace the results of another command (or of other input files) in --out.",
    ),
]


def _check_out_entries(
    folder: Path | None, files: list[str], producer=None, force: bool = False
) -> None:
    """Where the run will write in --out: no link, nothing of the user's, nothing of the
    other kind there; no sweep's folder, nor another command's or other inputs' results
    without ``force`` (checked again when publishing, with every file)."""
    if folder is not None:
        from hydrotraj.report.publish import check_target

        check_target(folder, files, producer, force)


def _about_the_duration(err: InputError) -> bool:
    """An error the duration causes (its sampling, its memory), not the machine or the path."""
    return err.source in ("trajectory", "duration_s") or err.field.startswith(
        ("trajectory", "timing")
    )


def _check_all(api, case, seconds: list[float] | None, wrenches: bool) -> list:
    """Check every duration: the command line's if given (errors the duration causes then
    name --duration; a path point or a linkage is reported as itself)."""
    if seconds is None:
        return [api.check(case, s, wrenches=wrenches) for s in case.task.durations_s]
    runs = []
    for s in seconds:
        try:
            runs.append(api.check(case, s, wrenches=wrenches))
        except InputError as err:
            if not _about_the_duration(err):
                raise
            problem = f"{err.problem} (with {err.field} of {err.source})"
            raise InputError("command line", "--duration", problem) from None
    return runs


def _duration_named(compute, seconds: float | None):  # type: ignore[no-untyped-def]
    """``compute()``, an error the command line's --duration causes said of --duration (the
    samples of a duration and the task's rate)."""
    try:
        return compute()
    except InputError as err:
        if seconds is None or not _about_the_duration(err):
            raise
        problem = f"{err.problem} (with {err.field} of {err.source})"
        raise InputError("command line", "--duration", problem) from None


def _run(
    machine: Path | None,
    task: Path | None,
    durations: list[str] | None,
    out: str | None,
    as_json: bool,
    figures: bool,
    profile: str | None = None,
    motion: Path | None = None,
    units: str = "si",
    force: bool = False,
    project: tuple[str | None, str | None] = (None, None),
) -> None:
    try:
        seconds = _parse_durations(durations)
        _check_profile(profile)
        _check_units(units)
        folder = _out_folder(out)
        if motion is not None and (seconds is not None or profile is not None):
            given = "--duration" if seconds is not None else "--profile"
            raise InputError(
                "command line", given, "a motion given with --trajectory has its own timing"
            )
        from hydrotraj import api

        case = _with_project(api.load_case(machine, task), *project)
        if profile is not None:
            case = case.with_profile(profile)
        if motion is not None:
            case, given_motion = api.load_motion(case, motion)
        if folder is not None:
            from hydrotraj.report.files import check_producer, planned_files

            if motion is not None:
                durations = [given_motion.duration_s]
            else:
                durations = seconds if seconds is not None else list(case.task.durations_s)
            planned = planned_files(durations, comparison=figures)
            _check_out_entries(folder, planned, check_producer(case), force)
        if motion is not None:
            runs = [api.check_motion(case, given_motion, wrenches=folder is not None)]
        else:
            runs = _check_all(api, case, seconds, wrenches=folder is not None)
    except InputError as err:
        raise _fail(err) from None
    if folder is not None:
        optimal = None if motion is not None else _time_optimal(api, case, runs[0].duration_s)
        _write(case, runs, folder, figures, as_json, units, force, optimal)
    _show(case, runs, as_json)


def _time_optimal(api, case, duration_s: float):
    """The time-optimal run of the case's path, for the report's first screen; None where
    the path has none to give (the report then says the uniform one only)."""
    try:
        return api.optimize(case, duration_s)
    except InputError:
        return None


def _write(
    case,
    runs,
    out: Path,
    figures: bool,
    quiet: bool,
    units: str = "si",
    force: bool = False,
    optimal=None,
) -> None:
    from hydrotraj.report import files
    from hydrotraj.report.html import render_html

    render_figures = render_comparison = None
    if figures:
        from hydrotraj.report.figures import render_comparison, render_figures

    folders = ", ".join(files.run_folder_name(r.duration_s) for r in runs)
    _publish(
        out,
        quiet,
        lambda progress: files.write_outputs(
            case,
            runs,
            out,
            render_figures,
            render_html,
            progress,
            render_comparison,
            units,
            force,
            optimal,
        ),
        f"{folders}, report.html",
    )


def _publish(out: Path, quiet: bool, write, what: str) -> None:
    """``write(progress)`` the --out folder, saying what it writes unless ``quiet``; a folder
    that cannot be written is bad input."""

    def progress(message: str) -> None:
        if not quiet:
            _say(f"writing {message}", "dim")

    try:
        write(progress)
    except InputError as err:  # found when publishing: a link or the user's entry there
        raise _fail(err) from None
    except OSError as err:
        raise _fail(
            InputError(str(out), "--out", f"cannot write there ({err.strerror or err})")
        ) from None
    if not quiet:
        _say(f"wrote {out} ({what})")


def _show(case, runs, as_json: bool) -> None:
    if as_json:
        from hydrotraj.report.files import to_json, verdicts_document

        sys.stdout.write(to_json(verdicts_document(case, runs)) + "\n")
        return
    from rich.console import Console

    from hydrotraj.report.terminal import run_view

    console = Console()
    for run in runs:
        console.print(run_view(case, run))


@app.command(cls=_Command)
def check(
    machine: Annotated[Path, typer.Argument(help="Machine file (YAML).")],
    task: Annotated[Path, typer.Argument(help="Task file (YAML).")],
    duration: DurationOption = None,
    out: OutOption = None,
    json: JsonOption = False,
    figures: FiguresOption = True,
    profile: ProfileOption = None,
    trajectory: Annotated[
        Path | None,
        typer.Option(
            "--trajectory",
            metavar="FILE.csv",
            help="Judge a motion made elsewhere instead of the task's profile: a CSV with t "
            "and q.<joint> of every independent joint (optionally qd., qdd.; units in "
            "brackets, SI without), e.g. a logged motion or another planner's; the load from "
            "the task.",
        ),
    ] = None,
    units: UnitsOption = "si",
    force: ForceOutOption = False,
    title: TitleOption = None,
    author: AuthorOption = None,
) -> None:
    """Check a machine against a task: feasible or not, where, why, and the shortest duration."""
    _run(machine, task, duration, out, json, figures, profile, trajectory, units, force,
         (title, author))  # fmt: skip


@app.command(cls=_Command)
def demo(
    duration: DurationOption = None,
    out: OutOption = None,
    json: JsonOption = False,
    figures: FiguresOption = True,
    profile: ProfileOption = None,
    units: UnitsOption = "si",
    force: ForceOutOption = False,
    title: TitleOption = None,
    author: AuthorOption = None,
) -> None:
    """Run the built-in example crane at 6 s and 10 s (the study's two cases)."""
    _run(None, None, duration, out, json, figures, profile, units=units, force=force,
         project=(title, author))  # fmt: skip


@app.command(cls=_Command)
def optimize(
    machine: Annotated[Path, typer.Argument(help="Machine file (YAML).")],
    task: Annotated[Path, typer.Argument(help="Task file (YAML).")],
    out: OutOption = None,
    json: JsonOption = False,
    figures: FiguresOption = True,
    profile: ProfileOption = None,
    free: Annotated[
        bool,
        typer.Option(
            "--free-timing",
            metavar="",
            help="Also search when to pass the via points (5 %–95 % of the duration): the "
            "shortest uniformly scaled duration of the task's profile and the shortest "
            "time-optimal one.",
        ),
    ] = False,
    write_task: Annotated[
        Path | None,
        typer.Option(
            "--write-task",
            metavar="FILE",
            help="With --free-timing: write the task with the fractions that give the "
            "shortest duration of its own profile, and that duration, to this file.",
        ),
    ] = None,
    force: Annotated[
        bool,
        typer.Option(
            "--force",
            metavar="",
            help="Overwrite the --write-task file; replace the results of another command (or "
            "of other input files) in --out.",
        ),
    ] = False,
    objective: Annotated[
        str,
        typer.Option(
            "--objective",
            help="time: the fastest motion; energy: the motion along the same path that "
            "takes the least pump shaft energy in --duration.",
        ),
    ] = "time",
    duration: Annotated[
        str | None,
        typer.Option("--duration", help="With --objective energy: the duration (e.g. 10s)."),
    ] = None,
    units: UnitsOption = "si",
) -> None:
    """The fastest motion along the task's path: time-optimal timing (TOPP-RA) under every
    limit, re-checked densely by the verdict, beside the task's profile uniformly scaled;
    or with --objective energy the least-energy one in a given duration."""
    if objective == "energy":
        _least_energy(machine, task, duration, out, json, figures, profile, free, units, force)
        return
    try:
        if objective != "time":
            raise InputError(
                "command line", "--objective", f"expected 'time' or 'energy', found {objective!r}"
            )
        if duration is not None:
            raise InputError("command line", "--duration", "is for --objective energy")
        _check_profile(profile)
        _check_units(units)
        folder = _out_folder(out)
        if write_task is not None and not free:
            raise InputError(
                "command line", "--write-task", "needs --free-timing (it writes what it finds)"
            )
        if write_task is not None:
            from hydrotraj.files.writing import check_new_file

            check_new_file(write_task, "--write-task", force)
        from hydrotraj import api

        case = api.load_case(machine, task)
        if profile is not None:
            case = case.with_profile(profile)
        if folder is not None:
            from hydrotraj.report.files import optimal_producer, planned_optimal_files

            _check_out_entries(folder, planned_optimal_files(), optimal_producer(case), force)
        curve = folder is not None and figures  # the path-speed figure draws the limit curve
        found = api.free_timing(case, limit_curve=curve) if free else None
        run = found.optimal if found is not None else api.optimize(case, limit_curve=curve)
        if write_task is not None and found is not None:
            written = api.write_found_task(case, found, write_task, force=force)
            if not json:
                _say(f"wrote {written.path}: {written.summary}")
    except InputError as err:
        raise _fail(err) from None
    if folder is not None:
        _write_optimal(case, run, folder, figures, quiet=json, units=units, force=force)
    if json:
        from hydrotraj.report.files import optimal_document, to_json

        document = optimal_document(case, run)
        if found is not None:
            document["free_timing"] = found.to_dict()
        sys.stdout.write(to_json(document) + "\n")
        return
    from rich.console import Console

    from hydrotraj.report.terminal import free_timing_view, optimal_view

    view = optimal_view(case, run) if found is None else free_timing_view(case, found)
    Console().print(view)


def _least_energy(
    machine, task, duration, out, json: bool, figures: bool, profile, free, units, force
) -> None:
    """``optimize --objective energy``: the least-energy motion in ``--duration``."""
    try:
        if free:
            raise InputError("command line", "--free-timing", "is for --objective time")
        if duration is None:
            raise InputError(
                "command line", "--duration", "--objective energy needs the duration (e.g. 10s)"
            )
        (seconds,) = _parse_durations([duration])
        _check_profile(profile)
        folder = _out_folder(out)
        from hydrotraj import api

        case = api.load_case(machine, task)
        if profile is not None:
            case = case.with_profile(profile)
        run = _duration_named(lambda: api.least_energy(case, seconds), seconds)
    except InputError as err:
        raise _fail(err) from None
    if folder is not None and run.optimal.result is not None:
        _write(case, [run.optimal.result], folder, figures, quiet=json, units=units, force=force)
    if json:
        from hydrotraj.files.provenance import provenance_document
        from hydrotraj.report.files import to_json

        document = run.to_dict() | {"machine": case.plant.name, "task": case.task.name}
        document["provenance"] = provenance_document(case)
        sys.stdout.write(to_json(document) + "\n")
        return
    from rich.console import Console

    from hydrotraj.report.terminal import least_energy_view

    Console().print(least_energy_view(case, run))


def _write_optimal(
    case, run, out: Path, figures: bool, quiet: bool, units: str = "si", force: bool = False
) -> None:
    from hydrotraj.report import files
    from hydrotraj.report.html import render_optimal_html

    render = None
    if figures:
        from hydrotraj.report.optimal_figures import render_optimal_figures as render

    _publish(
        out,
        quiet,
        lambda progress: files.write_optimal_outputs(
            case, run, out, render, render_optimal_html, progress, units, force
        ),
        f"{files.OPTIMAL_FOLDER}, report.html",
    )


@app.command(cls=_Command)
def plan(
    machine: Annotated[Path, typer.Argument(help="Machine file (YAML).")],
    task: Annotated[Path, typer.Argument(help="Task file (YAML).")],
    objective: Annotated[
        str,
        typer.Option(
            "--objective",
            metavar="time|energy",
            help="What to minimise: 'time' (the shortest motion) or 'energy' (the least "
            "pump input energy in --duration).",
        ),
    ] = "time",
    duration: Annotated[
        str | None,
        typer.Option(
            "--duration",
            "-d",
            metavar="T",
            help="With --objective energy: the duration, e.g. '10 s'.",
        ),
    ] = None,
    out: OutOption = None,
    json: JsonOption = False,
    figures: FiguresOption = True,
    profile: ProfileOption = None,
    write_trajectory: Annotated[
        Path | None,
        typer.Option(
            "--write-trajectory",
            metavar="FILE",
            help="Write the planned motion as a CSV (t, q., qd., qdd. per joint, SI) at "
            "--rate, which check --trajectory reads.",
        ),
    ] = None,
    rate: Annotated[
        str | None,
        typer.Option(
            "--rate",
            metavar="HZ",
            help="With --write-trajectory: samples per second, e.g. '100 Hz'. "
            "Default: the task's sample rate.",
        ),
    ] = None,
    force: Annotated[
        bool,
        typer.Option(
            "--force",
            metavar="",
            help="Overwrite the --write-trajectory file; replace the results of another "
            "command (or of other input files) in --out.",
        ),
    ] = False,
    units: UnitsOption = "si",
) -> None:
    """The best motion through the task's points with the path's shape free as well as its
    timing: the shortest (never longer than optimize on the task's path), or the least pump
    energy in a duration; confirmed by the verdict on a dense re-check."""
    try:
        _check_profile(profile)
        _check_units(units)
        seconds = _plan_duration(objective, duration)
        rate_hz = _rate(rate, write_trajectory)
        folder = _out_folder(out)
        if write_trajectory is not None:
            from hydrotraj.files.writing import check_new_file

            check_new_file(write_trajectory, "--write-trajectory", force)
        from hydrotraj import api

        case = api.load_case(machine, task)
        if profile is not None:
            case = case.with_profile(profile)
        if folder is not None:
            from hydrotraj.report.files import plan_producer, planned_plan_files

            _check_out_entries(folder, planned_plan_files(), plan_producer(case), force)
        run = _duration_named(lambda: api.plan(case, objective, seconds), seconds)
        motion = None
        if write_trajectory is not None:
            motion = _planned_motion(case, run, rate_hz or case.task.sample_rate_hz)
    except InputError as err:
        raise _fail(err) from None
    if folder is not None:
        _write_plan(case, run, folder, figures, quiet=json, units=units, force=force)
    if motion is not None:
        _write_motion(write_trajectory, motion, force, quiet=json)
    if json:
        from hydrotraj.report.files import plan_document, to_json

        sys.stdout.write(to_json(plan_document(case, run)) + "\n")
        return
    from rich.console import Console

    from hydrotraj.report.terminal import plan_view

    Console().print(plan_view(case, run))


def _plan_duration(objective: str, duration: str | None) -> float | None:
    """The energy plan's duration (s), or None for the shortest; refused where the two do
    not go together."""
    if objective not in ("time", "energy"):
        raise InputError(
            "command line", "--objective", f"expected time or energy, found {shown(objective)}"
        )
    if objective == "time":
        if duration is not None:
            raise InputError(
                "command line",
                "--duration",
                "the shortest motion has no given duration; use it with --objective energy",
            )
        return None
    if duration is None:
        raise InputError(
            "command line", "--duration", "--objective energy needs the duration, e.g. '10 s'"
        )
    (seconds,) = _parse_durations([duration])
    return seconds


def _rate(rate: str | None, target: Path | None) -> float | None:
    """--rate in Hz (within the bounds of a task's sample rate), or None."""
    if rate is None:
        return None
    if target is None:
        raise InputError("command line", "--rate", "needs --write-trajectory (its sample rate)")
    from hydrotraj.files.schema import SAMPLE_RATE
    from hydrotraj.units import UnitError, to_si

    try:
        value = to_si(rate, "frequency")
    except UnitError as err:
        raise InputError("command line", "--rate", str(err)) from None
    if not SAMPLE_RATE.contains(value):
        raise InputError(
            "command line", "--rate", f"{shown(rate)} is outside the rates {SAMPLE_RATE.text()}"
        )
    return value


def _planned_motion(case, run, rate_hz: float) -> str:
    """The --write-trajectory file's text; bad input where there is no plan to write or it
    would be too long."""
    from hydrotraj.files.motion_csv import motion_csv_text

    if not run.feasible:
        raise InputError(
            "command line", "--write-trajectory", f"there is no confirmed plan: {run.reason}"
        )
    try:
        trajectory = run.trajectory_at(rate_hz)
    except ValueError as err:
        raise InputError("command line", "--rate", str(err)) from None
    return motion_csv_text(trajectory.t, trajectory.q, trajectory.qd, trajectory.qdd, case.plant)


def _write_motion(target: Path, text: str, force: bool, quiet: bool) -> None:
    from hydrotraj.files.writing import write_new_file

    try:
        write_new_file(target, text, "--write-trajectory", force)
    except InputError as err:
        raise _fail(err) from None
    if not quiet:
        _say(f"wrote {target}", "dim")


def _write_plan(case, run, out: Path, figures: bool, quiet: bool, units: str, force: bool) -> None:
    from hydrotraj.report import files
    from hydrotraj.report.html import render_plan_html

    render = None
    if figures:
        from hydrotraj.report.plan_figures import render_plan_figures as render

    _publish(
        out,
        quiet,
        lambda progress: files.write_plan_outputs(
            case, run, out, render, render_plan_html, progress, units, force
        ),
        f"{files.PLAN_FOLDER}, report.html",
    )


@app.command(cls=_Command)
def size(
    machine: Annotated[Path, typer.Argument(help="Machine file (YAML).")],
    task: Annotated[Path, typer.Argument(help="Task file (YAML).")],
    duration: Annotated[
        str, typer.Option("--duration", "-d", metavar="T", help="The target duration, e.g. '6 s'.")
    ],
    json: JsonOption = False,
    profile: ProfileOption = None,
    iso_bores: Annotated[
        bool,
        typer.Option(
            "--iso-bores",
            metavar="",
            help="Round proposed bores up to the next ISO 3320 size (40, 50, 63 …).",
        ),
    ] = False,
    margin: Annotated[
        str,
        typer.Option(
            "--margin",
            metavar="PERCENT",
            help="Design margin: size for a worst utilisation of 100 % minus this, e.g. "
            "'10%' (every pressure, flow and power at 90 % of its capacity at most).",
        ),
    ] = "0%",
    grow_only: Annotated[
        bool,
        typer.Option(
            "--grow-only",
            metavar="",
            help="Only make things bigger (by default, where a pump's flow is short, the "
            "actuators it feeds may get smaller bores or displacements within their "
            "pressures, which cuts the flow they need).",
        ),
    ] = False,
    write_machine: Annotated[
        Path | None,
        typer.Option(
            "--write-machine",
            metavar="FILE",
            help="Write the machine with the combined proposal to this file.",
        ),
    ] = None,
    force: Annotated[
        bool, typer.Option("--force", metavar="", help="Overwrite the --write-machine file.")
    ] = False,
) -> None:
    """What would make the task feasible in the target duration: per violation the pump,
    cylinder or motor value that removes it, one combined proposal (checked), and what the
    machine as it is can do."""
    try:
        (seconds,) = _parse_durations([duration])
        _check_profile(profile)
        fraction = _fraction(margin, "--margin")
        if write_machine is not None:
            from hydrotraj.files.writing import check_new_file

            check_new_file(write_machine, "--write-machine", force)
        from hydrotraj import api

        case = api.load_case(machine, task)
        if profile is not None:
            case = case.with_profile(profile)
        try:
            found = api.size(
                case, seconds, iso_bores=iso_bores, margin=fraction, both_ways=not grow_only
            )
        except InputError as err:
            if not _about_the_duration(err):
                raise
            raise InputError(
                "command line", "--duration", f"{err.problem} (with {err.field} of {err.source})"
            ) from None
        if write_machine is not None:
            written = api.write_proposed_machine(case, found, write_machine, force=force)
            if not json:
                _say(f"wrote {written.path}: {written.summary}")
    except InputError as err:
        raise _fail(err) from None
    if json:
        from hydrotraj.report.files import to_json

        sys.stdout.write(to_json(found.to_dict()) + "\n")
        return
    from rich.console import Console

    from hydrotraj.report.terminal import sizing_view

    Console().print(sizing_view(case, found))


@app.command(cls=_Command)
def loadchart(
    machine: Annotated[Path, typer.Argument(help="Machine file (YAML).")],
    task: Annotated[
        Path | None,
        typer.Argument(help="Task file (YAML): the load and ik.branch the chart is for."),
    ] = None,
    out: OutOption = None,
    json: JsonOption = False,
    figures: FiguresOption = True,
    dynamic_factor: Annotated[
        float,
        typer.Option(
            "--dynamic-factor",
            metavar="F",
            help="Divide every capacity by this factor (≥ 1; printed on the chart).",
        ),
    ] = 1.0,
    step: Annotated[
        str,
        typer.Option(
            "--step", metavar="LENGTH", help="Grid step of outreach and height, e.g. '0.25 m'."
        ),
    ] = "0.5 m",
    force: ForceOutOption = False,
) -> None:
    """The load chart: over the machine's reach (outreach × height, per extension state)
    the largest load it holds at rest, what limits it there, and the rated lifting moment."""
    try:
        folder = _out_folder(out)
        step_m = _length_option(step, "--step")
        from hydrotraj import api

        if folder is not None:
            from hydrotraj.report.files import LOADCHART_FILES
            from hydrotraj.report.publish import Producer

            # Its inputs are read with the chart: compared when publishing.
            _check_out_entries(folder, list(LOADCHART_FILES), Producer("loadchart", None), force)
        chart = api.loadchart(machine, task, dynamic_factor=dynamic_factor, step_m=step_m)
    except InputError as err:
        raise _fail(err) from None
    if folder is not None:
        _write_loadchart(chart, folder, figures, quiet=json, force=force)
    if json:
        from hydrotraj.report.files import loadchart_document, to_json

        sys.stdout.write(to_json(loadchart_document(chart)) + "\n")
        return
    from rich.console import Console

    from hydrotraj.report.terminal import loadchart_view

    Console().print(loadchart_view(chart))


def _fraction(value: str, option: str) -> float:
    """``"10%"``, ``"10 %"`` or ``"0.1"`` as 0.1, from 0 to 0.5."""
    text = value.strip()
    try:
        number = float(text[:-1]) / 100.0 if text.endswith("%") else float(text)
    except ValueError:
        number = math.nan
    if not (0.0 <= number <= 0.5):
        raise InputError(
            "command line", option, f"expected a margin from 0 % to 50 %, found {shown(value)}"
        )
    return number


def _length_option(value: str, option: str) -> float:
    """A length given on the command line with its unit (``0.5 m``), in m."""
    from hydrotraj.units import UnitError, to_si

    try:
        return to_si(value, "length", unit_required=True, unit="m")
    except UnitError as err:
        raise InputError("command line", option, str(err)) from None


def _write_loadchart(chart, out: Path, figures: bool, quiet: bool, force: bool = False) -> None:
    from hydrotraj.report import files
    from hydrotraj.report.html import render_loadchart_html

    render = None
    if figures:
        from hydrotraj.report.loadchart_figures import render_chart_figures as render

    _publish(
        out,
        quiet,
        lambda progress: files.write_loadchart_outputs(
            chart, out, render, render_loadchart_html, progress, force
        ),
        "loadchart.csv, loadchart.json, figures, report.html",
    )


@app.command(cls=_Command)
def sweep(
    study: Annotated[Path, typer.Argument(help="Study file (YAML): base files and axes.")],
    out: Annotated[
        str, typer.Option("--out", "-o", help="Folder of the results (a Parquet dataset).")
    ],
    scheduler: Annotated[
        str | None,
        typer.Option("--scheduler", help="An existing Dask scheduler, e.g. tcp://host:8786."),
    ] = None,
    workers: Annotated[
        int | None,
        typer.Option("--workers", min=1, max=256, help="Workers of the local cluster (default 2)."),
    ] = None,
    optimal: Annotated[
        bool,
        typer.Option(
            "--optimal",
            metavar="",
            help="Also the time-optimal duration of every case (slower).",
        ),
    ] = False,
    verbose: Annotated[
        bool,
        typer.Option(
            "--verbose", metavar="", help="Show Dask's own log lines (silenced otherwise)."
        ),
    ] = False,
) -> None:
    """Run every case of a study on Dask (a local cluster, or --scheduler), writing each
    finished batch to OUT/cases/ as it finishes; rerun the same command to resume."""
    try:
        folder = _out_folder(out)
        assert folder is not None
        from hydrotraj.files.lock import output_lock
        from hydrotraj.study.spec import load_study
        from hydrotraj.study.store import Store
        from hydrotraj.study.sweep import run_sweep

        if scheduler is not None:
            from hydrotraj.study.cluster import check_address

            check_address(scheduler)
        checked = load_study(study)
        # One writer at a time, for the whole run: the cases, the maps and the report.
        with output_lock(folder, "hydrotraj sweep"):
            _refuse_other_results(folder)
            store = Store(folder, checked, optimal)
            summary = _with_progress(
                lambda progress: run_sweep(
                    checked, store, scheduler, workers, progress, optimal=optimal, verbose=verbose
                )
            )
            frame = store.frame()
            _write_study_report(checked, frame, folder)
    except InputError as err:
        raise _fail(err) from None
    from rich.console import Console

    from hydrotraj.report.terminal import sweep_summary

    Console().print(sweep_summary(checked, frame, summary, folder))


def _refuse_other_results(folder: Path) -> None:
    """A sweep's folder is its own: another command's results there are refused before any
    case is computed (their report.html would be replaced by the study's)."""
    from hydrotraj.report.publish import held_results

    held = held_results(folder)
    if held:
        raise InputError(
            str(folder),
            "--out",
            f"holds {held}, which a sweep does not replace: choose another folder",
        )


def _write_study_report(study, frame, folder: Path) -> None:
    """The maps (PNG) and report.html of a sweep, each moved into place when complete."""
    from hydrotraj.report.html import render_study_html
    from hydrotraj.report.study_figures import render_study_figures
    from hydrotraj.study.store import publish_report

    def render(staging: Path) -> list[str]:
        figures = render_study_figures(study, frame, staging)
        shown = [(title, staging / name) for title, name in figures]
        (staging / "report.html").write_text(
            render_study_html(study, frame, shown), encoding="utf-8"
        )
        return [name for _, name in figures] + ["report.html"]

    try:
        publish_report(folder, render)
    except OSError as err:
        raise InputError(
            str(folder), "--out", f"cannot write there ({err.strerror or err})"
        ) from None


def _with_progress(work):
    """Run ``work(progress)`` under a rich progress bar (cases done, rate, time left) on
    stderr."""
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeRemainingColumn,
    )

    columns = (
        TextColumn("cases"),
        BarColumn(),
        MofNCompleteColumn(),
        TextColumn("{task.fields[rate]}"),
        TimeRemainingColumn(),
    )
    import time

    with Progress(*columns, console=_stderr(), transient=False) as bar:
        task = bar.add_task("sweep", total=None, rate="")
        start, first = time.perf_counter(), [None]

        def progress(done: int, total: int) -> None:
            if first[0] is None:
                first[0] = done
            elapsed = time.perf_counter() - start
            rate = (done - first[0]) / elapsed if elapsed > 0 else 0.0
            bar.update(task, completed=done, total=total, rate=f"{rate:,.0f} cases/s")

        return work(progress)


@app.command(cls=_Command)
def example(
    write: Annotated[
        Path,
        typer.Option(
            "--write",
            metavar="DIR",
            help="Folder to write machine.yaml and task.yaml into (the loader crane's with "
            "study.yaml and machine_load_sensing.yaml).",
        ),
    ],
    force: Annotated[
        bool, typer.Option("--force", metavar="", help="Overwrite existing files.")
    ] = False,
    crane: Annotated[
        str,
        typer.Option(
            "--crane",
            metavar="NAME",
            help="loader: the built-in example (and a study); extension: the same crane with "
            "a telescopic extension in its jib; forestry: a forestry crane whose tilt "
            "cylinder acts through a four-bar linkage.",
        ),
    ] = "loader",
) -> None:
    """Write a built-in example's machine.yaml and task.yaml to start from; the loader crane's
    with study.yaml and machine_load_sensing.yaml (the same crane with load-sensing
    circuits)."""
    from hydrotraj.files.examples import LOAD_SENSING, write_example

    try:
        targets = write_example(write, force, crane)
    except InputError as err:
        raise _fail(err) from None
    machine, task, *study = targets
    sensing = machine.parent / LOAD_SENSING
    if study:
        _say(
            f"wrote {machine}, {task}, {study[0]} and {sensing}; run: hydrotraj check "
            f"{machine} {task}, or: hydrotraj sweep {study[0]} --out "
            f"{study[0].parent / 'study-out'}; the same crane with load-sensing circuits: "
            f"hydrotraj check {sensing} {task}"
        )
    else:
        _say(f"wrote {machine} and {task}; run: hydrotraj check {machine} {task}")


@app.command("file-format", cls=_Command)
def file_format() -> None:
    """Print the reference of the machine and task files (Markdown): every field, its type,
    unit kind, bounds, default and meaning."""
    from hydrotraj.files.reference import file_format_reference

    sys.stdout.write(file_format_reference())


def main() -> None:
    """Console-script entry point."""
    # A terminal that cannot show '·' or '≤' gets escapes, not a UnicodeEncodeError.
    for stream in (sys.stdout, sys.stderr):
        reconfigure = getattr(stream, "reconfigure", None)
        if reconfigure is not None:
            reconfigure(errors="backslashreplace")
    # Overflow and invalid-value warnings from numpy are not messages for a user: results are
    # checked to be finite where it matters, and refused with an error naming the cause.
    warnings.filterwarnings("ignore", category=RuntimeWarning, module="numpy")
    app()
