"""timeseries.csv in SI (names as they are, a units sidecar) and in display units (each
header with its unit): the display form read back and converted by the units table gives
the SI values, and ``check --trajectory`` reads both forms back."""

from __future__ import annotations

import csv
import json
import re

import numpy as np
import pytest

from hydrotraj import api
from hydrotraj.report.files import UNITS_SIDECAR, write_timeseries_csv
from hydrotraj.units import parse_quantity


@pytest.fixture(scope="module")
def run():
    case = api.load_case(None, None)
    return api.check(case, 6.0, wrenches=True, shortest=False)


def _read(path):
    with path.open(newline="", encoding="utf-8") as handle:
        rows = list(csv.reader(handle))
    return rows[0], np.array(rows[1:], dtype=float)


def test_display_round_trip_gives_si_to_1e_9(run, tmp_path):
    (tmp_path / "si").mkdir()
    (tmp_path / "display").mkdir()
    write_timeseries_csv(run, tmp_path / "si" / "timeseries.csv")
    write_timeseries_csv(run, tmp_path / "display" / "timeseries.csv", "display")
    si_head, si = _read(tmp_path / "si" / "timeseries.csv")
    shown_head, shown = _read(tmp_path / "display" / "timeseries.csv")
    assert si_head == list(run.columns())  # the SI names stay as they were
    assert "pressure.lift_cylinder [bar]" in shown_head
    assert "flow.main_pump [L/min]" in shown_head
    assert "force.lift_cylinder [kN]" in shown_head
    assert "q.boom [deg]" in shown_head
    back = np.empty_like(shown)
    for j, cell in enumerate(shown_head):
        name, unit = re.fullmatch(r"(.*?)(?: \[(.*)\])?", cell).groups()
        assert name == si_head[j]
        factor = 1.0 if unit is None else parse_quantity(f"1 {unit}")[0]
        back[:, j] = shown[:, j] * factor
    scale = np.maximum(np.abs(si), np.abs(si).max(axis=0, keepdims=True) * 1e-12)
    assert np.max(np.abs(back - si) / np.where(scale > 0, scale, 1.0)) < 1e-9
    # Converted, a pressure of 248 bar and a flow of 171 L/min are what the verdict said.
    p = shown_head.index("pressure.lift_cylinder [bar]")
    assert shown[:, p].max() == pytest.approx(run.actuators["lift_cylinder"].pressure.max() / 1e5)


def test_units_sidecar_says_each_columns_unit(run, tmp_path):
    write_timeseries_csv(run, tmp_path / "timeseries.csv")
    sidecar = json.loads((tmp_path / UNITS_SIDECAR).read_text())
    assert sidecar["units"] == "SI"
    assert sidecar["columns"]["pressure.lift_cylinder"] == "Pa"
    assert sidecar["columns"]["flow.main_pump"] == "m3/s"
    assert sidecar["columns"]["q.boom"] == "rad"
    assert sidecar["columns"]["tau.boom"] == "N·m"
    assert sidecar["columns"]["ratio.lift_cylinder"] == ""
    assert list(sidecar["columns"]) == list(run.columns())


@pytest.mark.parametrize("units", ["si", "display"])
def test_check_trajectory_reads_both_forms_back(run, tmp_path, units):
    case = api.load_case(None, None)
    write_timeseries_csv(run, tmp_path / "timeseries.csv", units)
    _, motion = api.load_motion(case, tmp_path / "timeseries.csv")
    np.testing.assert_allclose(motion.q, run.trajectory.q, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(motion.qdd, run.trajectory.qdd, rtol=1e-9, atol=1e-9)


def test_units_option_of_the_commands(tmp_path):
    import subprocess
    import sys

    command = [sys.executable, "-m", "hydrotraj", "demo", "--duration", "6s", "--no-figures"]
    done = subprocess.run(
        [*command, "--out", str(tmp_path), "--units", "display"], capture_output=True, text=True
    )
    assert done.returncode == 0, done.stderr
    header = (tmp_path / "6s" / "timeseries.csv").read_text().splitlines()[0]
    assert "pressure.lift_cylinder [bar]" in header.split(",")
    refused = subprocess.run([*command, "--units", "metric"], capture_output=True, text=True)
    assert refused.returncode == 2 and "--units" in refused.stderr
    assert "Traceback" not in refused.stderr
