"""The terminal views at 80 columns (rich's width when the output is piped) and wide.

At 80 columns no line may be longer, and no number may be parted from its unit or cut: every
number (with its unit) that the wide rendering shows, where nothing wraps, must appear whole
on one line of the narrow one. A wide terminal keeps one line per limit.
"""

from __future__ import annotations

import io
import os
import re
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import pandas as pd
import pytest
from rich.cells import cell_len
from rich.console import Console, RenderableType

from hydrotraj import api
from hydrotraj.case import Case
from hydrotraj.limits import title_of
from hydrotraj.report.terminal import (
    Headline,
    Wrapped,
    free_timing_view,
    optimal_view,
    run_view,
    sizing_view,
    sweep_summary,
)
from hydrotraj.result import Result

NARROW = 80
UNITS = "L/min|kW|bar|mm|m|s|kg|g|samples"
NUMBER = re.compile(rf"\S*\d\S*(?: (?:{UNITS})(?![\w/]))?")
"""A number as it is printed (``171.4``, ``0.65–2.07``, ``-10.0°…85.0°``), with its unit."""
VECTOR = re.compile(r"\(-?\d+\.\d\d, -?\d+\.\d\d, -?\d+\.\d\d\) m")


def render(renderable: RenderableType, width: int) -> str:
    console = Console(file=io.StringIO(), width=width, record=True)
    console.print(renderable)
    return console.export_text()


@pytest.fixture(scope="module")
def runs(example_case: Case) -> dict[float, Result]:
    return {t: api.check(example_case, t) for t in (6.0, 10.0)}


@pytest.fixture(scope="module")
def views(example_case: Case, runs: dict[float, Result]) -> dict[str, RenderableType]:
    """The views of ``demo`` (= ``check`` of the example), ``optimize`` (also with
    ``--free-timing``), ``size --duration 6s`` and the end of a sweep."""
    frame = pd.DataFrame(
        {
            "feasible": [True, False, False, False, False],
            "error": ["", "", "", "", "path point M out of reach"],
            "shortest_duration_s": [8.23, 12.0, 9.5, float("nan"), float("nan")],
            "worst_component": ["main_pump", "main_pump", "main_pump", "lift_cylinder", ""],
            "worst_limit": ["pump_flow", "pump_flow", "pump_flow", "actuator_pressure", ""],
        }
    )
    summary = SimpleNamespace(total=5, computed=4, resumed=1)
    folder = Path("/a/rather/long/folder/of/results/for/the/loader/crane/study/out")
    return {
        "demo 6 s": run_view(example_case, runs[6.0]),
        "demo 10 s": run_view(example_case, runs[10.0]),
        "optimize": optimal_view(example_case, api.optimize(example_case)),
        "optimize --free-timing": free_timing_view(example_case, api.free_timing(example_case)),
        "size --duration 6s": sizing_view(example_case, api.size(example_case, 6.0)),
        "sweep": sweep_summary(None, frame, summary, folder),
    }


VIEWS = ["demo 6 s", "demo 10 s", "optimize", "optimize --free-timing", "size --duration 6s"]
VIEWS.append("sweep")


def _widest(text: str) -> int:
    return max(cell_len(line) for line in text.splitlines())


@pytest.mark.parametrize("name", VIEWS)
def test_every_view_fits_80_columns(views: dict[str, RenderableType], name: str) -> None:
    text = render(views[name], NARROW)
    assert _widest(text) <= NARROW, text
    assert "…" not in text.replace("°…", "").replace("s … ", ""), "a cell was cut short"
    # A table wider than the console is cropped, not wrapped: its right border goes.
    rows = [line for line in text.splitlines() if line[:1] in "│┃┏┡└┌├╭"]
    assert all(line.rstrip()[-1:] in "│┃┓┩┘┐┤╮" for line in rows), text


@pytest.mark.parametrize("name", VIEWS)
def test_no_number_is_split_at_80_columns(views: dict[str, RenderableType], name: str) -> None:
    wide = render(views[name], 400)
    narrow_lines = render(views[name], NARROW).splitlines()
    numbers = set(NUMBER.findall(wide)) | set(VECTOR.findall(wide))
    assert len(numbers) > 5
    missing = {n for n in numbers if not any(n in line for line in narrow_lines)}
    assert not missing, "\n".join(narrow_lines)


@pytest.mark.parametrize(
    ("name", "numbers"),
    [
        ("demo 6 s", ["171.4 L/min", "125.0 L/min", "60.2 kW", "248.2 bar", "8.23 s"]),
        ("demo 6 s", ["(5.50, -2.00, -0.80) m", "-180.0°…180.0°", "0.65–2.07 s", "1201 samples"]),
        ("demo 10 s", ["102.8 L/min", "1.000–1.650 m", "61.2 mm to", "at 10.00 s"]),
        ("optimize", ["125.0 L/min", "8.23 s", "0.00–0.55 s"]),
        ("size --duration 6s", ["171.5 L/min", "160.5 L/min", "103.9 mm", "+37.1%", "8.23 s"]),
        ("sweep", ["8.23 s … 12.00 s", "main_pump flow (2)"]),
    ],
)
def test_key_numbers_are_whole_on_one_line_at_80_columns(
    views: dict[str, RenderableType], name: str, numbers: list[str]
) -> None:
    lines = render(views[name], NARROW).splitlines()
    for number in numbers:
        assert any(number in line for line in lines), (number, "\n".join(lines))


@pytest.mark.parametrize("width", [120, 160])
def test_a_wide_terminal_keeps_one_line_per_limit(
    example_case: Case, runs: dict[float, Result], width: int
) -> None:
    """From 120 columns every limit of the margins table is one line: its title, component,
    worst ratio, demand, capacity, end stop and instant side by side."""
    run = runs[6.0]
    lines = render(run_view(example_case, run), width).splitlines()
    assert _widest("\n".join(lines)) <= width
    for m in run.verdict.limits:
        cells = [title_of(m.limit), m.component, f"{m.worst_ratio:.0%}", f"{m.t_worst:.2f} s"]
        row = [line for line in lines if all(f" {c} " in line for c in cells)]
        assert row, (cells, "\n".join(lines))
    (stroke,) = [line for line in lines if " stroke " in line and " lift_cylinder " in line]
    assert "61.2 mm to the retracted end" in stroke and "1.061 m" in stroke
    assert any(" component " in line and " end stop " in line for line in lines)


def test_a_piped_demo_fits_80_columns() -> None:
    """``hydrotraj demo | cat``: not a terminal, no COLUMNS: rich's 80 columns."""
    env = {k: v for k, v in os.environ.items() if k not in {"COLUMNS", "LINES"}}
    result = subprocess.run(
        [sys.executable, "-m", "hydrotraj", "demo"],
        capture_output=True, text=True, env=env, timeout=300,
    )  # fmt: skip
    assert result.returncode == 0, result.stderr[-2000:]
    lines = result.stdout.splitlines()
    assert max(cell_len(line) for line in lines) <= NARROW, result.stdout
    assert any(line.startswith("─") or "━" in line for line in lines)
    for number in ("171.4 L/min", "60.2 kW", "8.23 s", "(5.50, -2.00, -0.80) m"):
        assert any(number in line for line in lines), number


GLUED = [
    "the largest load in 6 s: none: even with a 1 g load it exceeds main_pump flow",
    "The task's cubic-via profile, uniformly time-scaled, needs 8.23 s (set by main_pump "
    "flow): the time-optimal motion takes 46.8% less.",
]


@pytest.mark.parametrize("text", GLUED)
@pytest.mark.parametrize("width", range(20, 90, 7))
def test_a_paragraph_wraps_between_words_never_inside_a_number_and_its_unit(
    text: str, width: int
) -> None:
    lines = Wrapped(text, indent="  ").lines(width)
    assert max(len(line) for line in lines) <= width
    assert " ".join(line.strip() for line in lines) == text
    for pair in re.findall(rf"\d[\d.,%]* (?:{UNITS})\b", text):
        assert any(pair in line for line in lines), (pair, lines)


def test_a_long_headline_keeps_the_verdict_on_the_rule() -> None:
    from rich.text import Text

    about = "A task with a name much too long for the rule · cubic-via · 1201 samples"
    text = render(Headline(Text("6 s: NOT FEASIBLE"), about), NARROW)
    first, *rest = text.splitlines()
    assert first.startswith("6 s: NOT FEASIBLE ─") and _widest(text) <= NARROW
    assert " ".join(rest) == about
    assert render(Headline(Text("6 s: FEASIBLE"), "short"), NARROW).count("\n") == 1
