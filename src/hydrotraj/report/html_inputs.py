"""The report's "Inputs" section: what produced it, and the machine and the task as read.

An HTML fragment for the report pages (:mod:`hydrotraj.report.html`): first the provenance
(hydrotraj's version, the date, each input file with its SHA-256 and size, the parameters
changed from the files), then the tables of :mod:`hydrotraj.report.inputs`. Every piece of
text goes through :func:`hydrotraj.text.html_text`; each table sits in the report's
``<div class="scroll">`` (``table_html``) that scrolls sideways on its own, so a wide table
never widens a phone's page.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

from hydrotraj.files.provenance import provenance_document, provenance_of
from hydrotraj.report.html import table_html, table_row
from hydrotraj.report.inputs import InputTable, input_tables, load_table, machine_tables_of
from hydrotraj.text import html_text

if TYPE_CHECKING:
    from hydrotraj.case import Case
    from hydrotraj.loadchart import LoadChart


def inputs_html(case: Case, created: str, durations_s: Sequence[float] | None = None) -> str:
    """The ``<section id="inputs">`` of a report on ``case``; ``created``: the report's date
    (ISO 8601, UTC), as in its JSON's provenance; ``durations_s``: the durations the report
    shows (None: the task's)."""
    document = provenance_document(case, created)
    parts = [
        '<section id="inputs"><h2>Inputs</h2>',
        "<h3>Provenance</h3>",
        table_html(["item", "value"], _about_rows(document)),
        _files_table(document["inputs"]),
    ]
    parts += [_input_table_html(table) for table in input_tables(case, durations_s)]
    parts.append("</section>")
    return "\n".join(parts)


def chart_inputs_html(chart: LoadChart, created: str) -> str:
    """The ``<section id="inputs">`` of a load chart's report: the provenance, the machine's
    tables and the load the chart is for."""
    assert chart.plant is not None and chart.params is not None
    document = provenance_of(chart.inputs, (), created)
    tables = machine_tables_of(chart.plant, chart.params, chart.machine_source)
    if chart.task_source is not None:
        tables.append(load_table(chart.params.load))
    parts = [
        '<section id="inputs"><h2>Inputs</h2>',
        "<h3>Provenance</h3>",
        table_html(["item", "value"], _about_rows(document)),
        _files_table(document["inputs"]),
        *(_input_table_html(t) for t in tables if t.rows),
        "</section>",
    ]
    return "\n".join(parts)


def _about_rows(document: dict) -> list[str]:
    """Version, date and the parameters changed from the files (one row each)."""
    rows = [
        table_row(["hydrotraj version", document["hydrotraj_version"]]),
        table_row(["created (UTC)", document["created"]]),
    ]
    rows += [
        table_row([f"changed in the {change['file']}", change["change"]])
        for change in document["changes"]
    ]
    return rows


def _files_table(inputs: Sequence[dict]) -> str:
    if not inputs:
        return '<p class="note">Not read from files: no input file to trace.</p>'
    rows = [
        table_row([f["role"], f["path"], f["sha256"], f"{f['size_bytes']:,}"], numeric={3})
        for f in inputs
    ]
    return table_html(["input", "file", "sha256", "size (bytes)"], rows)


def _input_table_html(table: InputTable) -> str:
    numeric = _numeric_columns(table.rows)
    rows = [table_row(list(cells), numeric=numeric) for cells in table.rows]
    note = f'<p class="note">{html_text(table.note)}</p>' if table.note else ""
    return f"<h3>{html_text(table.title)}</h3>{note}{table_html(table.head, rows)}"


def _numeric_columns(rows: Sequence[Sequence[str]]) -> set[int]:
    """The columns whose every cell is a plain number: right-aligned like the report's."""
    if not rows:
        return set()
    return {i for i in range(len(rows[0])) if all(_is_number(row[i]) for row in rows)}


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True
