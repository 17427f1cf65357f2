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
from hydrotraj.files.examples import write_example
from hydrotraj.report.figures import limits_vs_duration, render_figures, save_png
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
WIDTHS = (1280, 420)
"""A desktop window and a phone held upright (CSS px)."""
CANVAS_INK = (
    "(() => { const c = document.getElementById('machine3d');"
    " const o = document.createElement('canvas'); o.width = c.width; o.height = c.height;"
    " const x = o.getContext('2d'); x.drawImage(c, 0, 0);"
    " const d = x.getImageData(0, 0, o.width, o.height).data;"
    " let ink = 0; for (let i = 0; i < d.length; i += 4) {"
    " if (d[i] < 200 || d[i + 1] < 200 || d[i + 2] < 200) ink++; } return ink; })()"
)
"""How many pixels of the 3D canvas are not (near) white (read through a 2D copy: the
scene draws with WebGL)."""
CANVAS_PIXELS = "document.getElementById('machine3d').toDataURL()"


class Report(NamedTuple):
    """The page written for the example, what went into it and how many PNGs were rendered."""

    case: Case
    page: Path
    n_png: int
    runs: list[Result]
    figures: dict[float, list[tuple[str, Path]]]
    comparison: str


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
    # The example's files in a folder whose long name has no place to break: a real path in
    # the page must not widen it on a phone.
    folder = root / ("a_folder_name_without_any_space_in_it_" * 3)
    write_example(folder)
    case = api.load_case(folder / "machine.yaml", folder / "task.yaml")
    runs = [api.check(case, d) for d in DURATIONS]
    figures: dict[float, list[tuple[str, Path]]] = {}
    for run in runs:
        out = root / f"T{run.duration_s:g}s"
        figures[run.duration_s] = [(t, out / n) for t, n in render_figures(run, out)]
    comparison = limits_vs_duration(api.scan_durations(case, DURATIONS, around=True))
    save_png(comparison, root)
    page = root / "report.html"
    text = render_html(
        case, runs, figures, comparison=(comparison.title, root / comparison.file_name)
    )
    page.write_text(text, encoding="utf-8")
    n_png = len(list(root.glob("*/*.png"))) + len(list(root.glob("*.png")))
    return Report(case, page, n_png, runs, figures, comparison.title)


@pytest.mark.parametrize("width", WIDTHS)
def test_report_in_browser(report: Report, tmp_path: Path, width: int) -> None:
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
            page = browser.new_page(viewport={"width": width, "height": 900})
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
            page_width = page.evaluate("document.documentElement.scrollWidth")
            wide = page.evaluate(
                f"Array.from(document.body.querySelectorAll('*'))"
                f".filter(e => e.getBoundingClientRect().right > {width} + 1"
                f" && !e.closest('.scroll')).map(e => e.tagName + '.' + e.className)"
            )
            ink = page.evaluate(CANVAS_INK)
            before = page.evaluate(CANVAS_PIXELS)
            page.locator("#machine3d").scroll_into_view_if_needed()
            box = page.locator("#machine3d").bounding_box()
            assert box is not None
            page.mouse.move(box["x"] + box["width"] / 2, box["y"] + box["height"] / 2)
            page.mouse.down()
            page.mouse.move(box["x"] + box["width"] / 2 + 80, box["y"] + box["height"] / 2 + 30)
            page.mouse.up()
            after = page.evaluate(CANVAS_PIXELS)
            shot = tmp_path / "report.png"
            page.screenshot(path=str(shot), full_page=True)
        finally:
            browser.close()
    shutil.copyfile(shot, SCREENSHOT_COPY.with_stem(f"{SCREENSHOT_COPY.stem}_{width}"))

    assert page_width <= width, f"the page scrolls sideways at {width} px"
    assert wide == [], "elements reach beyond the window outside a scrolling box"
    assert ink > 2000, "the 3D view drew (almost) nothing"
    assert after != before, "dragging did not turn the 3D view"

    assert errors == []
    assert "NOT FEASIBLE" in verdict_6
    assert "FEASIBLE" in verdict_10 and "NOT" not in verdict_10
    assert len(loaded) == n_png > 0
    assert all(loaded)
    titles = [title for run in report.runs for title, _ in report.figures[run.duration_s]]
    assert alts == [report.comparison, *titles]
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
    # The only scripts are the 3D view's data and its code.
    assert text.count("<script") == 2
    assert '<script type="application/json" id="machine3d-data">' in text
    assert "<b>" not in text
    assert "flow &lt;b&gt;&quot;Q&quot;&lt;/b&gt; &amp; more" in text
    assert 'alt="flow &lt;b&gt;&quot;Q&quot;&lt;/b&gt; &amp; more"' in text
    shortest = runs[0].verdict.shortest_duration_s
    assert shortest is not None and f"{shortest:.2f} s" in text


FIRST_SCREEN_PX = 900
"""The height of the window the first screen is checked in (CSS px)."""


@pytest.mark.parametrize("width", WIDTHS)
def test_the_first_screen_holds_the_verdict_and_the_picture(report: Report, width: int) -> None:
    _require(CHROMIUM.exists(), f"{CHROMIUM} not found: install Debian's chromium")
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=str(CHROMIUM), args=CHROMIUM_ARGS)
        try:
            page = browser.new_page(viewport={"width": width, "height": FIRST_SCREEN_PX})
            page.goto(report.page.as_uri(), wait_until="load")
            boxes = {
                selector: page.locator(selector).bounding_box()
                for selector in ("#front-verdict-6s", "#front-verdict-10s", "img.picture")
            }
            verdicts = [page.inner_text(s) for s in ("#front-verdict-6s", "#front-verdict-10s")]
            picture = page.evaluate(
                "(() => { const i = document.querySelector('img.picture');"
                " return i.complete && i.naturalWidth > 0; })()"
            )
            limited = page.inner_text("table.verdicts")
        finally:
            browser.close()
    assert verdicts == ["NOT FEASIBLE", "FEASIBLE"]
    assert picture
    for selector, box in boxes.items():
        assert box is not None, selector
        assert box["y"] + box["height"] <= FIRST_SCREEN_PX, f"{selector} below the first screen"
    assert boxes["img.picture"]["height"] > 200
    assert "main_pump flow" in limited  # what limits 6 s, named as in every table


def _pdf_objects(data: bytes) -> dict[int, bytes]:
    """Object number -> its text up to ``endobj`` (streams included, binary)."""
    import re

    return {
        int(m.group(1)): m.group(2) for m in re.finditer(rb"(\d+) 0 obj(.*?)endobj", data, re.S)
    }


def _pages_of(number: int, objects: dict[int, bytes], seen: set[int]) -> set[int]:
    """The pages a tagged PDF's structure element draws on: its /Pg and its descendants'."""
    import re

    if number in seen or number not in objects:
        return set()
    seen.add(number)
    body = objects[number]
    pages = {int(n) for n in re.findall(rb"/Pg (\d+) 0 R", body)}
    kids = re.search(rb"/K (\[.*?\]|\d+ 0 R)", body, re.S)
    if kids is not None:
        for ref in re.findall(rb"(\d+) 0 R", kids.group(1)):
            if b"/StructElem" in objects.get(int(ref), b""):
                pages |= _pages_of(int(ref), objects, seen)
    return pages


def test_printed_to_pdf_every_figure_and_table_is_whole(report: Report, tmp_path: Path) -> None:
    """Chromium prints the page to A4 (tagged, so each table and figure says which pages
    it is drawn on): a sane number of pages, the figure groups printed open, and no figure
    or table on two pages."""
    _require(CHROMIUM.exists(), f"{CHROMIUM} not found: install Debian's chromium")
    from playwright.sync_api import sync_playwright

    pdf = tmp_path / "report.pdf"
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=str(CHROMIUM), args=CHROMIUM_ARGS)
        try:
            page = browser.new_page()
            page.goto(report.page.as_uri(), wait_until="load")
            figures = page.evaluate("document.querySelectorAll('img.figure').length")
            tables = page.evaluate("document.querySelectorAll('table').length")
            page.pdf(path=str(pdf), format="A4", tagged=True)
        finally:
            browser.close()
    data = pdf.read_bytes()
    objects = _pdf_objects(data)
    pages = [
        n for n, body in objects.items() if b"/Type /Page\n" in body or b"/Type /Page/" in body
    ]
    assert 8 <= len(pages) <= 2 * figures, f"{len(pages)} pages for {figures} figures"
    elements = {
        kind: [n for n, body in objects.items() if b"/StructElem" in body and kind in body]
        for kind in (b"/S /Table\n", b"/S /Figure\n")
    }
    assert len(elements[b"/S /Table\n"]) == tables
    # Every figure printed (the collapsed groups open in print), the picture too.
    assert len(elements[b"/S /Figure\n"]) >= figures + 1
    for kind, numbers in elements.items():
        for number in numbers:
            spans = _pages_of(number, objects, set())
            assert len(spans) == 1, f"a {kind.decode().split()[1]} drawn on pages {spans}"


def test_the_3d_scene_plays_the_motion_zooms_and_marks_the_worst(report: Report) -> None:
    """three.js draws the machine with WebGL (no network: the library is in the page); the
    slider moves the machine, the wheel zooms, the labels name the path points and the
    worst instant, and the worst instant's button sets the clock to its time."""
    _require(CHROMIUM.exists(), f"{CHROMIUM} not found: install Debian's chromium")
    from playwright.sync_api import sync_playwright

    errors: list[str] = []
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=str(CHROMIUM), args=CHROMIUM_ARGS)
        try:
            page = browser.new_page(viewport={"width": 1280, "height": 900})
            page.on("pageerror", lambda e: errors.append(str(e)))
            page.goto(report.page.as_uri(), wait_until="load")
            webgl = page.evaluate(
                "window.THREE !== undefined && THREE.REVISION === '147'"
                " && document.getElementById('machine3d').getContext('2d') === null"
            )
            page.locator("#machine3d").scroll_into_view_if_needed()
            start = page.evaluate(CANVAS_PIXELS)
            tags = page.evaluate(
                "Array.from(document.querySelectorAll('#machine3d-labels .tag'))"
                ".map(t => t.textContent)"
            )
            page.evaluate(
                "(() => { const s = document.getElementById('machine3d-time');"
                " s.value = s.max; s.dispatchEvent(new Event('input')); })()"
            )
            end = page.evaluate(CANVAS_PIXELS)
            clock_end = page.inner_text("#machine3d-clock")
            page.click("#machine3d-worst")
            clock_worst = page.inner_text("#machine3d-clock")
            before_zoom = page.evaluate(CANVAS_PIXELS)
            box = page.locator("#machine3d").bounding_box()
            assert box is not None
            page.mouse.move(box["x"] + box["width"] / 2, box["y"] + box["height"] / 2)
            page.mouse.wheel(0, -400)
            page.wait_for_timeout(100)
            after_zoom = page.evaluate(CANVAS_PIXELS)
            ink = page.evaluate(CANVAS_INK)
        finally:
            browser.close()
    six = next(r for r in report.runs if r.duration_s == 6.0)
    worst = six.verdict.violations[0].t_worst
    assert webgl, "the 3D view must be three.js's WebGL scene"
    assert errors == []
    assert {"S", "M", "E", "worst", "x", "y", "z"} <= set(tags)
    assert end != start, "the slider did not move the machine"
    assert clock_end == "t = 6.00 s"
    assert abs(float(clock_worst.split()[2]) - worst) < 6.0 / 150, (clock_worst, worst)
    assert after_zoom != before_zoom, "the wheel did not zoom"
    assert ink > 2000
