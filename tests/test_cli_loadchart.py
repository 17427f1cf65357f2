"""``hydrotraj loadchart`` as a user runs it: its outputs, its JSON, its errors."""

from __future__ import annotations

import csv
import json
import math
import subprocess
import sys

import pytest

from hydrotraj.files.examples import write_example

HYDROTRAJ = [sys.executable, "-m", "hydrotraj"]


def run(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([*HYDROTRAJ, *args], capture_output=True, text=True, timeout=300)


@pytest.fixture(scope="module")
def example(tmp_path_factory) -> tuple[str, str]:
    machine, task, _ = write_example(tmp_path_factory.mktemp("loader"))
    return str(machine), str(task)


def test_out_writes_table_json_figure_and_report(example, tmp_path):
    out = tmp_path / "chart"
    result = run("loadchart", *example, "--out", str(out), "--dynamic-factor", "1.2")
    assert result.returncode == 0, result.stderr
    assert "Rated lifting moment" in result.stdout
    assert {p.name for p in out.iterdir()} >= {
        "loadchart.csv", "loadchart.json", "loadchart.png", "report.html", ".hydrotraj.json",
    }  # fmt: skip
    document = json.loads((out / "loadchart.json").read_text())
    assert document["dynamic_factor"] == 1.2
    assert document["provenance"]["inputs"][0]["role"] == "machine"
    points = document["states"][0]["points"]
    with (out / "loadchart.csv").open(newline="", encoding="utf-8") as handle:
        rows = list(csv.DictReader(handle))
    assert len(rows) == len(points)
    for row, point in zip(rows, points, strict=True):
        assert float(row["outreach [m]"]) == point["outreach_m"]
        if point["capacity_kg"] is None:  # out of reach: blank, never 0
            assert row["capacity [kg]"] == "" and row["reachable"] == "no"
        else:
            assert math.isclose(float(row["capacity [kg]"]), point["capacity_kg"], rel_tol=1e-6)
            moment = point["capacity_kg"] * 9.81 * point["outreach_m"] / 1e3
            assert math.isclose(float(row["lifting moment [kN·m]"]), moment, rel_tol=1e-5)
    page = (out / "report.html").read_text(encoding="utf-8")
    assert "Dynamic factor 1.20" in page and "data:image/png;base64," in page


def test_json_without_a_task_is_for_a_point_load(example):
    result = run("loadchart", example[0], "--json", "--step", "1 m")
    assert result.returncode == 0, result.stderr
    document = json.loads(result.stdout)
    assert document["load"]["com_m"] == [0.0, 0.0, 0.0]
    assert all(p["outreach_m"] % 1.0 == 0.0 for p in document["states"][0]["points"])
    assert document["rated"]["moment_nm"] > 0


@pytest.mark.parametrize(
    ("option", "value", "expected"),
    [("--step", "0.5", "--step"), ("--dynamic-factor", "0.8", "--dynamic-factor")],
)
def test_bad_options_exit_2_with_one_paragraph(example, option, value, expected):
    result = run("loadchart", *example, option, value)
    assert result.returncode == 2
    assert expected in result.stderr and "Traceback" not in result.stderr
    assert len(result.stderr.strip().splitlines()) <= 3
