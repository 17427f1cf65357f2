"""The units of a sweep's results: each Parquet column's SI unit in its schema, and the
report's axis table in the units engineers read."""

from __future__ import annotations

import json
from pathlib import Path

import pyarrow.parquet as pq

from hydrotraj.files.examples import write_example
from hydrotraj.study.spec import load_study
from hydrotraj.study.store import Store
from hydrotraj.study.sweep import evaluate_batch

STUDY = """
machine: machine.yaml
task: task.yaml
axes:
  - path: pumps.main_pump.max_flow
    values: [60 L/min, 160 L/min]
  - path: task.load.mass
    values: [500 kg]
  - path: task.duration
    values: [8 s]
"""


def _study(tmp_path: Path):
    write_example(tmp_path, False)
    (tmp_path / "study.yaml").write_text(STUDY)
    return load_study(tmp_path / "study.yaml")


def test_parquet_columns_carry_their_unit(tmp_path: Path) -> None:
    study = _study(tmp_path)
    store = Store(tmp_path / "out", study)
    cases = [(n, values) for n, values in enumerate(((0.001, 500.0, 8.0), (0.0026, 500.0, 8.0)))]
    part = store.write(evaluate_batch(study.case, study.axes, cases))
    schema = pq.read_schema(part)
    unit = {f.name: (f.metadata or {}).get(b"unit", b"-").decode() for f in schema}
    assert unit["pumps.main_pump.max_flow"] == "m3/s"
    assert unit["load.mass"] == "kg"
    assert unit["duration_s"] == "s" and unit["shortest_duration_s"] == "s"
    assert unit["worst_ratio"] == ""
    assert unit["worst_component"] == "-"  # a name has no unit
    listed = json.loads(schema.metadata[b"hydrotraj.units"])
    assert listed["pumps.main_pump.max_flow"] == "m3/s"
    assert len(store.frame()) == 2


def test_the_reports_axis_table_is_in_display_units(tmp_path: Path) -> None:
    from hydrotraj.report.html import render_study_html

    study = _study(tmp_path)
    store = Store(tmp_path / "out", study)
    page = render_study_html(study, store.frame(), [])
    assert "60 … 160 L/min" in page
    assert "500 kg" in page and "8 s" in page
    assert "(SI)" not in page
