"""The ``hydrotraj`` command line. Thin over the pipeline; heavy imports happen in the commands.

Exit status: 0 when the check ran (whatever the verdict), 2 on bad input (one paragraph on
stderr naming the file, the field and what was expected; no traceback).
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Annotated

import typer

from hydrotraj.errors import InputError

app = typer.Typer(
    add_completion=False,
    no_args_is_help=True,
    help="Can this hydraulic manipulator carry this load along this path in this time?",
    pretty_exceptions_enable=False,
)

DurationOption = Annotated[
    list[str] | None,
    typer.Option(
        "--duration",
        "-d",
        help="Total duration to study, e.g. '6 s' (repeatable). Default: the task's.",
    ),
]
OutOption = Annotated[
    Path | None,
    typer.Option(
        "--out", "-o", help="Write time series, verdicts, figures and report.html into this folder."
    ),
]
JsonOption = Annotated[
    bool, typer.Option("--json", help="Print one JSON document with the verdicts on stdout.")
]
ProfileOption = Annotated[
    str | None,
    typer.Option(
        "--profile",
        help="Trajectory profile: cubic-via, quintic or trapezoidal. Default: the task's.",
    ),
]
FiguresOption = Annotated[
    bool, typer.Option("--figures/--no-figures", help="With --out: draw the figures.")
]


def _stderr():
    from rich.console import Console

    return Console(stderr=True, highlight=False)


def _fail(err: InputError) -> typer.Exit:
    _stderr().print(f"[bold red]error:[/] {err}", soft_wrap=True, markup=True, highlight=False)
    return typer.Exit(2)


def _parse_durations(values: list[str] | None) -> list[float] | None:
    from hydrotraj.units import UnitError, to_si

    if not values:
        return None
    durations = []
    for value in values:
        try:
            seconds = to_si(value, "time")
        except UnitError as err:
            raise InputError("command line", "--duration", str(err)) from None
        if seconds <= 0:
            raise InputError(
                "command line", "--duration", f"expected a positive duration, found {value!r}"
            )
        # Durations that would share a run folder (10 significant digits) are one run.
        if all(f"{seconds:.10g}" != f"{d:.10g}" for d in durations):
            durations.append(seconds)
    return durations


def _check_profile(profile: str | None) -> None:
    from hydrotraj.motion.task import PROFILES

    if profile is not None and profile not in PROFILES:
        expected = ", ".join(PROFILES)
        raise InputError(
            "command line", "--profile", f"expected one of {expected}, found {profile!r}"
        )


def _check_all(api, case, seconds: list[float] | None, wrenches: bool) -> list:
    """Check every duration: the command line's if given (errors then name --duration)."""
    if seconds is None:
        return [api.check(case, s, wrenches=wrenches) for s in case.task.durations_s]
    runs = []
    for s in seconds:
        try:
            runs.append(api.check(case, s, wrenches=wrenches))
        except InputError as err:
            problem = f"{err.problem} (with {err.field} of {err.source})"
            raise InputError("command line", "--duration", problem) from None
    return runs


def _run(
    machine: Path | None,
    task: Path | None,
    durations: list[str] | None,
    out: Path | None,
    as_json: bool,
    figures: bool,
    profile: str | None = None,
) -> None:
    try:
        seconds = _parse_durations(durations)
        _check_profile(profile)
        from hydrotraj import api

        case = api.load_case(machine, task)
        if profile is not None:
            case = case.with_profile(profile)
        runs = _check_all(api, case, seconds, wrenches=out is not None)
    except InputError as err:
        raise _fail(err) from None
    if out is not None:
        _write(case, runs, out, figures, quiet=as_json)
    _show(case, runs, as_json)


def _write(case, runs, out: Path, figures: bool, quiet: bool) -> None:
    from hydrotraj.report import files

    console = _stderr()
    from hydrotraj.report.html import render_html

    render_figures = None
    if figures:
        from hydrotraj.report.figures import render_figures

    def progress(message: str) -> None:
        if not quiet:
            console.print(f"[dim]writing {message}[/]")

    try:
        files.write_outputs(case, runs, out, render_figures, render_html, progress)
    except OSError as err:
        raise _fail(
            InputError(str(out), "--out", f"cannot write there ({err.strerror or err})")
        ) from None
    if not quiet:
        folders = ", ".join(files.run_folder_name(r.duration_s) for r in runs)
        console.print(f"wrote [bold]{out}[/] ({folders}, report.html)")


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


@app.command()
def check(
    machine: Annotated[Path, typer.Argument(help="Machine file (YAML).")],
    task: Annotated[Path, typer.Argument(help="Task file (YAML).")],
    duration: DurationOption = None,
    out: OutOption = None,
    json: JsonOption = False,
    figures: FiguresOption = True,
    profile: ProfileOption = None,
) -> None:
    """Check a machine against a task: feasible or not, where, why, and the shortest duration."""
    _run(machine, task, duration, out, json, figures, profile)


@app.command()
def demo(
    duration: DurationOption = None,
    out: OutOption = None,
    json: JsonOption = False,
    figures: FiguresOption = True,
    profile: ProfileOption = None,
) -> None:
    """Run the built-in example crane at 6 s and 10 s (the study's two cases)."""
    _run(None, None, duration, out, json, figures, profile)


@app.command()
def example(
    write: Annotated[
        Path, typer.Option("--write", help="Folder to write machine.yaml and task.yaml into.")
    ],
    force: Annotated[bool, typer.Option("--force", help="Overwrite existing files.")] = False,
) -> None:
    """Write the built-in example's machine.yaml and task.yaml to start from."""
    from hydrotraj.files.examples import example_text

    targets = [write / "machine.yaml", write / "task.yaml"]
    existing = [str(p) for p in targets if p.exists()]
    if existing and not force:
        raise _fail(
            InputError(
                str(write),
                "--write",
                f"{', '.join(existing)} exist already; pass --force to overwrite",
            )
        )
    try:
        write.mkdir(parents=True, exist_ok=True)
        for path in targets:
            staging = path.with_name(f".{path.name}.partial")
            staging.write_text(example_text(path.name), encoding="utf-8")
            staging.replace(path)
    except OSError as err:
        raise _fail(
            InputError(str(write), "--write", f"cannot write there ({err.strerror or err})")
        ) from None
    _stderr().print(
        f"wrote {targets[0]} and {targets[1]}; run: hydrotraj check {targets[0]} {targets[1]}"
    )


def main() -> None:
    """Console-script entry point."""
    app()
