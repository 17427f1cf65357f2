"""The file-format reference (docs/file-format.md) is generated from the schema and current."""

from __future__ import annotations

import runpy
from pathlib import Path
from typing import Any

import pytest

from hydrotraj.files import schema
from hydrotraj.files.examples import example_text
from hydrotraj.files.reading import parse_yaml
from hydrotraj.files.reference import file_format_reference

ROOT = Path(__file__).resolve().parents[2]
DOCS = ROOT / "docs"


def test_the_committed_reference_is_current() -> None:
    committed = (DOCS / "file-format.md").read_text(encoding="utf-8")
    assert committed == file_format_reference(), (
        "docs/file-format.md is out of date: run `hydrotraj file-format > docs/file-format.md`"
    )


def _rows() -> dict[str, list[str]]:
    """Field name -> the reference's table rows for it."""
    rows: dict[str, list[str]] = {}
    for line in file_format_reference().splitlines():
        if line.startswith("| `"):
            name = line.split("`")[1]
            rows.setdefault(name, []).append(line)
    return rows


@pytest.mark.parametrize("model", schema._SCHEMAS, ids=lambda m: m.__name__)
def test_every_field_has_a_type_a_default_and_a_description(model: type) -> None:
    rows = _rows()
    for name in model.model_fields:
        assert name in rows, f"{model.__name__}.{name} is not in the reference"
        for row in rows[name]:
            cells = [c.strip() for c in row.strip("|").split("|")]
            assert len(cells) == 4, row
            _, kind, default, description = cells
            assert kind and "Any" not in kind, row
            assert default, row
            assert len(description) > 3, row


def _keys(node: Any) -> set[str]:
    if isinstance(node, dict):
        return set(node) | {k for v in node.values() for k in _keys(v)}
    if isinstance(node, list):
        return {k for v in node for k in _keys(v)}
    return set()


def test_every_field_the_example_uses_is_documented() -> None:
    rows = _rows()
    machine = parse_yaml(example_text("machine.yaml"), "machine.yaml")
    task = parse_yaml(example_text("task.yaml"), "task.yaml")
    # Names under `masters`, `branch` and `joints` are the machine's joints, not fields.
    joint_names = {j["name"] for j in machine["dh"]["joints"]}
    for key in (_keys(machine) | _keys(task)) - joint_names:
        assert key in rows, key


def test_quantities_give_their_unit_kind_and_bounds() -> None:
    rows = _rows()
    bore = rows["bore"][0]
    assert "length" in bore and "between 1 mm and 2 000 mm" in bore
    assert any(
        "pressure" in r and "between 1 bar and 2 000 bar" in r for r in rows["relief_pressure"]
    )
    assert any("none: its pump's relief pressure" in r for r in rows["relief_pressure"])
    assert "0 bar" in rows["return_pressure"][0]
    assert "200 Hz" in rows["sample_rate"][0]


@pytest.mark.parametrize("name", ["frames", "extension", "fourbar"])
def test_the_figures_are_drawn_from_the_models(tmp_path: Path, name: str) -> None:
    # Each figure the reference shows is committed and drawn by its script from the built
    # model (`make docs` draws them again; the bytes depend on matplotlib's version).
    figure = DOCS / "figures" / f"{name}.svg"
    assert figure.is_file()
    assert f"figures/{name}.svg" in file_format_reference()
    out = tmp_path / f"{name}.svg"
    draw = runpy.run_path(str(DOCS / "figures" / f"{name}.py"))["draw"]
    draw(out)
    assert out.read_text(encoding="utf-8").lstrip().startswith("<?xml")


def test_the_worked_examples_quote_the_shipped_files() -> None:
    # The reference quotes the example files as shipped (a line of each part it explains).
    reference = file_format_reference()
    quoted = [
        ("extension_crane", "machine.yaml", "    - name: extension"),
        ("extension_crane", "machine.yaml", "    base_end: {link: jib, point: [0.20 m"),
        ("extension_crane", "task.yaml", "  redundancy:"),
        ("forestry_crane", "machine.yaml", "      rod_end:"),
        ("forestry_crane", "machine.yaml", "        frame: parent"),
    ]
    for example, name, start in quoted:
        lines = example_text(name, example).splitlines()
        line = next(line for line in lines if line.startswith(start))
        assert line.rstrip() in reference, line
