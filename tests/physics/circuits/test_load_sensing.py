"""The load-sensing circuit against hand formulas: the counterbalance valve's inlet pressure
when lowering, the pump's pressure over the moving sections, and its bands (the scaling
bound and the solver's rows) exact where a section's inlet pressure meets its cap."""

from __future__ import annotations

import math

import numpy as np
import pytest
from load_sensing_cases import MAST, MAST_TASK, mast_case, read

from hydrotraj import api
from hydrotraj.files.build import case_from_dicts
from hydrotraj.limits import PumpPressure
from hydrotraj.physics.circuits import LoadSensingCircuit
from hydrotraj.physics.state import demand_along

G = 9.81
PAYLOAD_KG = 1000.0 + 80.0
"""The mast lifts its 1 t load and its own 80 kg tube."""


def _lowering_task() -> dict:
    task = read(MAST_TASK)
    task["path"] = [
        {"name": "B", "joints": {"slew": "0 deg", "mast": "1.0 m"}},
        {"name": "C", "joints": {"slew": "0 deg", "mast": "0.2 m"}},
    ]
    return task


def test_counterbalance_inlet_pressure_when_lowering_is_the_valve_formula() -> None:
    # The mast cylinder holds 1 080 kg on its piston side through a counterbalance valve
    # (pilot ratio 4, setting 200 bar) and lowers it 0.8 m in 8 s, trapezoidal: at constant
    # speed in the cruise, the rod force is the weight alone.
    case = mast_case(task=_lowering_task())
    run = api.check(case, 8.0, shortest=False)
    t = run.t
    cruise = (t > 8.0 / 3 + 0.05) & (t < 16.0 / 3 - 0.05)
    assert cruise.sum() > 100
    weight = PAYLOAD_KG * G
    np.testing.assert_allclose(run.actuators["mast_cylinder"].force[cruise], weight, rtol=1e-9)

    # By hand: retracting, so the inlet is the rod side (A_r) and the outlet the held piston
    # side (A_p); the load overruns, F_m = -η_m F; the valve modulates at
    # p_A + ψ p_B = p_s with p_B A_r - p_A A_p = F_m (force along the motion), so
    # p_B = (F_m + p_s A_p) / (A_r + ψ A_p).
    a_p, a_r = math.pi * 0.08**2 / 4, math.pi * (0.08**2 - 0.05**2) / 4
    eta, psi, p_s = 0.95, 4.0, 200e5
    f_m = -eta * weight
    p_b = (f_m + p_s * a_p) / (a_r + psi * a_p)
    p_a = p_s - psi * p_b
    assert p_b * a_r - p_a * a_p == pytest.approx(f_m, rel=1e-12)  # the force balance
    assert 35e5 < p_b < 40e5 and p_a > weight / a_p  # the valve raises the held chamber

    circuit = run.circuit("pump")
    assert isinstance(circuit, LoadSensingCircuit)
    section = run.state.sections()["mast_cylinder"]
    lever, way = section.demand.lever, section.direction
    inlet = circuit.section_pressure(section.model, section.drive, lever, way)
    np.testing.assert_allclose(inlet[cruise], p_b, rtol=1e-9)
    # The slew stands still: the pump holds the margin (18 bar) above the mast's inlet.
    np.testing.assert_allclose(run.pumps["pump"].pressure[cruise], p_b + 18e5, rtol=1e-9)
    # The cylinder's relief sees the held chamber's pressure the valve sets, not the weight's.
    loaded = (weight / eta) / a_p
    np.testing.assert_allclose(run.actuators["mast_cylinder"].pressure[cruise], p_a, rtol=1e-9)
    assert p_a > loaded
    # The valve's throttling, Q_out (p_A - p_t), is the energy of lowering less what the
    # inlet puts in: per second in the cruise.
    speed = 0.8 / (16.0 / 3)
    power = run.power_flow().sections["mast_cylinder"]["counterbalance"]
    np.testing.assert_allclose(power[cruise], a_p * speed * p_a, rtol=1e-9)


def test_without_the_valve_lowering_needs_only_the_return_pressure() -> None:
    machine = read(MAST)
    del machine["pumps"][0]["sections"]["mast_cylinder"]["counterbalance"]
    machine["actuators"][1]["return_pressure"] = "3 bar"
    case = case_from_dicts(machine, _lowering_task())
    run = api.check(case, 8.0, shortest=False)
    cruise = (run.t > 8.0 / 3 + 0.05) & (run.t < 16.0 / 3 - 0.05)
    # Overrunning: the inlet is refilled from the return line (3 bar) and the piston side
    # holds the load, throttled by the metering edge: p_A = (p_t A_r + η F) / A_p.
    np.testing.assert_allclose(run.pumps["pump"].pressure[cruise], 3e5 + 18e5, rtol=1e-9)
    a_p, a_r = math.pi * 0.08**2 / 4, math.pi * (0.08**2 - 0.05**2) / 4
    p_a = (3e5 * a_r + 0.95 * PAYLOAD_KG * G) / a_p
    speed = 0.8 / (16.0 / 3)
    metering = run.power_flow().sections["mast_cylinder"]["metering"]
    q_in = run.actuators["mast_cylinder"].flow[cruise]
    np.testing.assert_allclose(metering[cruise], q_in * 10e5 + a_p * speed * (p_a - 3e5), rtol=1e-9)


def test_pump_pressure_is_the_highest_moving_inlet_plus_margin_standby_at_rest() -> None:
    case = mast_case()
    state = demand_along(case.plant, case.params, case.trajectory(8.0))
    circuit = state.circuits[0]
    inlets = np.array(
        [
            circuit.section_pressure(s.model, s.drive, s.demand.lever, s.direction)
            for s in state.sections().values()
        ]
    )
    # Both joints move from the first instant to the last (where they start and stop, the
    # one-sided limits count): the pump is the margin (18 bar) above the highest inlet, the
    # mast's (1 080 kg on its piston side), never the slew's.
    assert np.all(np.isfinite(inlets[1]))
    pressure = state.pumps["pump"].pressure
    np.testing.assert_allclose(pressure, np.max(inlets, axis=0) + 18e5, rtol=1e-12)
    assert np.all(inlets[1] > inlets[0])
    # A task that does not move: no section in the maximum, standby (22 bar) throughout.
    task = read(MAST_TASK)
    task["path"][1]["joints"] = dict(task["path"][0]["joints"])
    still = case_from_dicts(read(MAST), task)
    resting = demand_along(still.plant, still.params, still.trajectory(8.0))
    np.testing.assert_array_equal(resting.pumps["pump"].pressure, 22e5)
    np.testing.assert_array_equal(resting.pumps["pump"].power, 0.0)


def test_scale_bound_of_the_pump_pressure_is_exact() -> None:
    # Stretched by the pump-pressure bound, the same samples put the mast's inlet pressure at
    # relief - margin at one of them and below it at every other (a lowered relief binds).
    from hydrotraj.motion.timelaw import UniformTimeLaw
    from hydrotraj.motion.trajectory import sample

    case = mast_case().replace("pumps.pump.relief_pressure", "42 bar")
    run = api.check(case, 8.0, shortest=False)
    (limit,) = [lim for lim in run.limits if isinstance(lim, PumpPressure)]
    bound = limit.scale_bound(0.0)
    assert 0.0 < bound.k < math.inf
    trajectory = sample(case.path(), UniformTimeLaw(8.0 * bound.k), 100.0, t=run.t * bound.k)
    state = demand_along(case.plant, case.params, trajectory)
    assert np.max(state.pumps["pump"].pressure) / 42e5 == pytest.approx(1.0, abs=1e-9)
