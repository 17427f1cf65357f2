"""The HTML report of the example at 6 s and 10 s, opened in a real headless Chromium.

Skipped when /usr/bin/chromium is missing, except in CI (CI set), where that is a failure.
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path
from typing import NamedTuple

import pytest

from hydrotraj import api
from hydrotraj.case import Case
from hydrotraj.report.figures import render_figures
from hydrotraj.report.html import render_html
from hydrotraj.result import Result

CHROMIUM = Path("/usr/bin/chromium")
CHROMIUM_ARGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
]
SCREENSHOT_COPY = Path("/tmp/hydrotraj_report.png")
DURATIONS = (6.0, 10.0)


class Report(NamedTuple):
    """The page written for the example, what went into it and how many PNGs were rendered."""

    case: Case
    page: Path
    n_png: int
    runs: list[Result]
    figures: dict[float, list[tuple[str, Path]]]


def _require(condition: bool, reason: str) -> None:
    """Skip when ``condition`` fails locally; fail in CI, where the browser must be there."""
    if condition:
        return
    if os.environ.get("CI"):
        pytest.fail(f"{reason} (required in CI)")
    pytest.skip(reason)


@pytest.fixture(scope="module")
def report(tmp_path_factory: pytest.TempPathFactory) -> Report:
    """Figures and page for both durations, in a temporary directory."""
    root = tmp_path_factory.mktemp("report")
    case = api.load_case(None, None)
    runs = [api.check(case, d) for d in DURATIONS]
    figures: dict[float, list[tuple[str, Path]]] = {}
    for run in runs:
        out = root / f"T{run.duration_s:g}s"
        figures[run.duration_s] = [(t, out / n) for t, n in render_figures(run, out)]
    page = root / "report.html"
    page.write_text(render_html(case, runs, figures), encoding="utf-8")
    return Report(case, page, len(list(root.glob("*/*.png"))), runs, figures)


def test_report_in_browser(report: Report, tmp_path: Path) -> None:
    _require(CHROMIUM.exists(), f"{CHROMIUM} not found: install Debian's chromium")
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        _require(False, "python playwright is not installed")
    page_path, n_png = report.page, report.n_png
    errors: list[str] = []
    requests: list[str] = []
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=str(CHROMIUM), args=CHROMIUM_ARGS)
        try:
            page = browser.new_page(viewport={"width": 1280, "height": 900})
            page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
            page.on("pageerror", lambda e: errors.append(str(e)))
            page.on("request", lambda r: requests.append(r.url))
            page.goto(page_path.as_uri(), wait_until="load")
            verdict_6 = page.inner_text("#verdict-6s")
            verdict_10 = page.inner_text("#verdict-10s")
            loaded = page.evaluate(
                "Array.from(document.querySelectorAll('img.figure'))"
                ".map(i => i.complete && i.naturalWidth > 0)"
            )
            alts = page.evaluate(
                "Array.from(document.querySelectorAll('img.figure')).map(i => i.alt)"
            )
            shot = tmp_path / "report.png"
            page.screenshot(path=str(shot), full_page=True)
        finally:
            browser.close()
    shutil.copyfile(shot, SCREENSHOT_COPY)

    assert errors == []
    assert "NOT FEASIBLE" in verdict_6
    assert "FEASIBLE" in verdict_10 and "NOT" not in verdict_10
    assert len(loaded) == n_png > 0
    assert all(loaded)
    assert alts == [title for run in report.runs for title, _ in report.figures[run.duration_s]]
    external = [u for u in requests if not u.startswith(("file:", "data:"))]
    assert external == [], "the page must be self-contained"
    assert shot.stat().st_size > 0


def test_report_text_is_escaped(report: Report) -> None:
    """Titles reach the page escaped, in the caption and in the alt attribute."""
    runs = report.runs
    png = report.figures[runs[0].duration_s][0][1]
    title = 'flow <b>"Q"</b> & more'
    text = render_html(report.case, runs[:1], {runs[0].duration_s: [(title, png)]})
    assert text.startswith("<!DOCTYPE html>")
    assert "<script" not in text and "<b>" not in text
    assert "flow &lt;b&gt;&quot;Q&quot;&lt;/b&gt; &amp; more" in text
    assert 'alt="flow &lt;b&gt;&quot;Q&quot;&lt;/b&gt; &amp; more"' in text
    shortest = runs[0].verdict.shortest_duration_s
    assert shortest is not None and f"{shortest:.2f} s" in text
