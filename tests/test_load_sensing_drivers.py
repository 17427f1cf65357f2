"""The drivers with a load-sensing machine: sizing through the circuit's seam (a bore that
keeps the inlet pressure within the pump's share, exactly), a sweep's row (the energy and
the achieved cycle time, equal to a check's), and the views (terminal, report)."""

from __future__ import annotations

import io
import math

import numpy as np
import pytest
from load_sensing_cases import DATA
from rich.console import Console

from hydrotraj import api
from hydrotraj.limits import PumpPressure
from hydrotraj.physics.state import demand_along
from hydrotraj.report.html import render_html
from hydrotraj.report.terminal import run_view
from hydrotraj.study.sweep import ENERGY_COLUMNS, case_row

MACHINE = DATA / "load_sensing" / "machine.yaml"


@pytest.fixture(scope="module")
def case():
    return api.load_case(MACHINE, None)


def test_sizing_holds_the_inlet_pressure_within_the_pump_share(case) -> None:
    run = api.check(case, 6.0)
    (limit,) = [
        lim for lim in run.limits if isinstance(lim, PumpPressure) and lim.component == "main_pump"
    ]
    needs = {n.parameter: n for n in limit.held(case.plant, case.params)}
    bore = needs["actuators.lift_cylinder.bore"].needed_si
    # With exactly that bore, the lift section's highest inlet pressure is the pump's
    # relief less its margin (230 - 20 bar): the bisection solved the circuit's formula.
    params = case.params.replace("actuators.lift_cylinder.bore", bore)
    state = demand_along(case.plant, params, run.trajectory)
    circuit = next(c for c in state.circuits if c.name == "main_pump")
    section = state.sections()["lift_cylinder"]
    inlet = circuit.section_pressure(
        section.model, section.drive, section.demand.lever, section.direction
    )
    assert float(np.max(inlet)) == pytest.approx(210e5, rel=1e-9)
    sized = api.size(case, 6.0)
    assert sized.proposal is not None and sized.proposal.result.verdict.feasible
    assert "actuators.lift_cylinder.bore" in sized.proposal.changes


def test_a_sweep_row_has_the_check_s_energy_and_achieved_time(case) -> None:
    row = case_row(case, (), 0, ())
    run = api.check(case, 6.0)
    assert row["pump_energy_kj"] == pytest.approx(run.energy.shaft_j / 1e3, rel=1e-12)
    assert row["achieved_duration_s"] == pytest.approx(run.achieved.duration_s, rel=1e-12)
    for column in ENERGY_COLUMNS:
        assert isinstance(row[column], float) and math.isfinite(row[column])
    ideal = case_row(api.load_case(None, None), (), 0, ())
    assert math.isnan(ideal["achieved_duration_s"])  # the ideal circuit: verdict only


def test_views_show_the_energy_and_the_achieved_motion(case) -> None:
    run = api.check(case, 6.0)
    buffer = io.StringIO()
    Console(file=buffer, width=80, color_system=None).print(run_view(case, run))
    text = buffer.getvalue()
    words = " ".join(text.split())
    assert "Achieved with flow sharing (main_pump saturated)" in words
    assert "6.34 s instead of 6 s" in words
    assert "Energy per cycle" in text and "counterbalance valves" in text
    assert max(len(line) for line in text.splitlines()) <= 80
    page = render_html(case, [run], {})
    assert "<h3>Energy per cycle</h3>" in page and "Achieved</strong> (flow sharing" in page
    kinds = run.figure_kinds()
    assert ("energy", None) in kinds and ("achieved", None) in kinds
    figure = run.plot("achieved")
    assert "6.34 s" in figure.axes[0].get_title(loc="left")
    # The ideal circuit draws no achieved motion.
    ideal = api.check(api.load_case(None, None), 6.0)
    assert ideal.achieved is None and ("achieved", None) not in ideal.figure_kinds()
