"""Names and file paths in the HTML pages are neutralised as on the terminal: a bidi override
(U+202E) or an escape sequence in a machine's name or a folder's name reaches no page raw;
each is shown as a visible escape (``\\u202e``), in the text, the attributes and the 3D view's
data alike."""

from __future__ import annotations

import re
import subprocess
import sys
from html.parser import HTMLParser
from pathlib import Path

import pandas as pd
import pytest

from hydrotraj import api
from hydrotraj.files import examples
from hydrotraj.report.html import render_optimal_html, render_study_html
from hydrotraj.text import html_text

HYDROTRAJ = [sys.executable, "-m", "hydrotraj"]
HIDDEN = re.compile(
    "[\x00-\x08\x0b-\x1f\x7f-\x9f\u061c\u200b-\u200f\u2028-\u202e\u2060-\u2064\u2066-\u206f\ufeff]"
)
"""Code points that act on a terminal or reorder or hide text: none may reach a page."""
MACHINE_NAME = r'"Crane \u202Eevil\u202C \e[31mred \u2066iso\u2069 \u200Fmark"'
TASK_NAME = r'"Pallet \e]8;;http://x\e\\link \u202Dltr"'


class _Everything(HTMLParser):
    """Every text node, attribute value, comment and script of a page."""

    def __init__(self) -> None:
        super().__init__(convert_charrefs=True)
        self.pieces: list[str] = []

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        self.pieces += [value for _, value in attrs if value]

    def handle_data(self, data: str) -> None:
        self.pieces.append(data)

    def handle_comment(self, data: str) -> None:
        self.pieces.append(data)


def _hidden_in(page: str) -> list[str]:
    parser = _Everything()
    parser.feed(page)
    parser.close()
    found = {hex(ord(c)) for piece in parser.pieces for c in HIDDEN.findall(piece)}
    found |= {hex(ord(c)) for c in HIDDEN.findall(page.replace("\n", "").replace("\t", ""))}
    return sorted(found)


@pytest.fixture(scope="module")
def hostile(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The example in a folder whose name holds a bidi override and an ESC, its machine and
    task named with bidi controls and escape sequences."""
    folder = tmp_path_factory.mktemp("h") / "in\u202eput\x1b[2J"
    folder.mkdir()
    machine = examples.example_text("machine.yaml").replace(
        "name: Example 5-DOF truck loader crane", f"name: {MACHINE_NAME}", 1
    )
    task = examples.example_text("task.yaml").replace("name: Pallet S-M-E", f"name: {TASK_NAME}")
    (folder / "machine.yaml").write_text(machine, encoding="utf-8")
    (folder / "task.yaml").write_text(task, encoding="utf-8")
    (folder / "study.yaml").write_text(examples.example_text("study.yaml"), encoding="utf-8")
    return folder


def test_the_check_report_has_no_hidden_character(hostile: Path, tmp_path: Path) -> None:
    out = tmp_path / "out\u2066x"
    result = subprocess.run(
        [*HYDROTRAJ, "check", str(hostile / "machine.yaml"), str(hostile / "task.yaml"),
         "-d", "6 s", "--out", str(out), "--no-figures", "--json"],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert result.returncode == 0, result.stderr[-2000:]
    page = (out / "report.html").read_text(encoding="utf-8")
    assert _hidden_in(page) == []
    # Shown, not dropped: the names and the folder are there, their controls as escapes.
    assert "Crane \\u202eevil\\u202c \\x1b[31mred" in page
    assert "in\\u202eput\\x1b[2J" in page
    assert '"label":"S"' in page  # the 3D view's data is on the page


def test_the_optimize_study_and_notebook_pages_have_none(hostile: Path) -> None:
    case = api.load_case(hostile / "machine.yaml", hostile / "task.yaml")
    run = api.optimize(case)
    pages = {"optimize": render_optimal_html(case, run, [])}
    from hydrotraj.study.spec import load_study

    study = load_study(hostile / "study.yaml")
    pages["study"] = render_study_html(study, pd.DataFrame({"feasible": [True]}), [])
    pages["notebook"] = api.check(case, 6.0)._repr_html_() + run._repr_html_()
    for name, page in pages.items():
        assert _hidden_in(page) == [], name
        assert "\\u202e" in page, name  # the machine's name (or the study's path), shown


@pytest.mark.parametrize(
    ("text", "shown"),
    [
        ("a\u202eb", "a\\u202eb"),
        ("\x1b[31m<b>&", "\\x1b[31m&lt;b&gt;&amp;"),
        ("\u2066x\u2069\u200e\u200f", "\\u2066x\\u2069\\u200e\\u200f"),
        ('say "hi"', "say &quot;hi&quot;"),
        ("plain · ≤ ü", "plain · ≤ ü"),  # visible text as it is
    ],
)
def test_html_text_escapes_markup_and_shows_controls(text: str, shown: str) -> None:
    assert html_text(text) == shown
