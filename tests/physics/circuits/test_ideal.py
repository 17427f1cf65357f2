"""The ideal circuit against the design's formulas: the sum of the flows, the highest
pressure plus the load-sensing margin, and the input power p·Q/η."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from hydrotraj.case import Case
from hydrotraj.files import examples
from hydrotraj.files.build import case_from_specs
from hydrotraj.files.reading import parse_yaml
from hydrotraj.files.schema import TaskSpec, machine_from_dict
from hydrotraj.limits import PumpFlow, PumpPower, PumpPressure
from hydrotraj.physics.actuators import actuator_models
from hydrotraj.physics.circuits import Circuit, IdealCircuit, Section, circuit_models
from hydrotraj.physics.state import demand_along

SOURCE = examples.MACHINE_SOURCE


def _all_demands(
    case: Case, q: np.ndarray, qd: np.ndarray, drive: np.ndarray
) -> dict[str, Section]:
    """Every actuator as its circuit sees it from (N, n_ind) independent positions, rates and
    drive forces."""
    out = {}
    for model in actuator_models(case.plant, case.params):
        j = model.layout.column
        demand = model.demand(q[:, j], qd[:, j], drive[:, j])
        out[model.name] = Section(model, demand, drive[:, j], qd[:, j])
    return out


def _circuit(case: Case, name: str) -> Circuit:
    (circuit,) = [c for c in circuit_models(case.plant, case.params) if c.name == name]
    assert isinstance(circuit, IdealCircuit)
    return circuit


def _limit(limits: list[Any], component: str) -> Any:
    (limit,) = [lim for lim in limits if lim.component == component]
    return limit


def test_pump_demand_sums_flow_and_takes_highest_pressure(example_task_spec: TaskSpec) -> None:
    data = parse_yaml(examples.example_text("machine.yaml"), SOURCE)
    data["pumps"][0]["load_sensing_margin"] = "20 bar"
    case = case_from_specs(machine_from_dict(data, SOURCE), example_task_spec, SOURCE)
    # The example task at 6 s.
    state = demand_along(case.plant, case.params, case.trajectory(6.0))
    traj = state.trajectory
    demands = _all_demands(case, traj.q, traj.qd, state.dynamics.drive)
    main = case.plant.pumps[0]
    assert main.name == "main_pump"
    fed = ["lift_cylinder", "jib_cylinder", "rotator_motor"]
    assert list(main.feeds) == fed
    pd = _circuit(case, "main_pump").demand(demands)
    flow = sum(demands[n].demand.flow for n in fed)
    pressure = np.maximum.reduce([demands[n].demand.pressure for n in fed]) + 20e5
    np.testing.assert_allclose(pd.flow, flow, rtol=1e-12)
    np.testing.assert_allclose(pd.pressure, pressure, rtol=1e-12)
    np.testing.assert_allclose(pd.power, pressure * flow / 0.85, rtol=1e-12)
    assert pd.flow.max() > 0
    # The state's pump demand is the same, and the pump limits are these over 125 L/min,
    # 230 bar and 45 kW.
    along = state.pumps["main_pump"]
    np.testing.assert_allclose(along.flow, flow, rtol=1e-12)
    np.testing.assert_allclose(along.pressure, pressure, rtol=1e-12)
    np.testing.assert_allclose(along.power, pressure * flow / 0.85, rtol=1e-12)
    plant = case.plant
    flow_limit = _limit(PumpFlow.collect(plant, state), "main_pump")
    pressure_limit = _limit(PumpPressure.collect(plant, state), "main_pump")
    power_limit = _limit(PumpPower.collect(plant, state), "main_pump")
    np.testing.assert_allclose(flow_limit.ratio, flow / (125e-3 / 60), rtol=1e-12)
    np.testing.assert_allclose(pressure_limit.ratio, pressure / 230e5, rtol=1e-12)
    np.testing.assert_allclose(power_limit.ratio, pressure * flow / 0.85 / 45e3, rtol=1e-12)

    slew = case.plant.pumps[1]
    assert slew.name == "slew_pump"
    sd = _circuit(case, "slew_pump").demand(demands)
    np.testing.assert_allclose(sd.flow, demands["slew_motor"].demand.flow, rtol=1e-12)
    np.testing.assert_allclose(sd.pressure, demands["slew_motor"].demand.pressure, rtol=1e-12)
    slew_flow = _limit(PumpFlow.collect(plant, state), "slew_pump")
    np.testing.assert_allclose(slew_flow.ratio, sd.flow / (30e-3 / 60), rtol=1e-12)


finite = st.floats(-1e5, 1e5, allow_nan=False, allow_infinity=False)
rates = st.floats(-2.0, 2.0, allow_nan=False, allow_infinity=False)


@settings(max_examples=60, deadline=None)
@given(
    q_frac=arrays(np.float64, (8, 4), elements=st.floats(0.0, 1.0)),
    qd=arrays(np.float64, (8, 4), elements=rates),
    drive=arrays(np.float64, (8, 4), elements=finite),
)
def test_pump_demand_non_negative_and_flow_linear_in_speed(
    example_case: Case, q_frac: np.ndarray, qd: np.ndarray, drive: np.ndarray
) -> None:
    # Flow, pressure and power are non-negative, so are their ratios to the (positive)
    # capacities the pump limits divide by.
    plant, params = example_case.plant, example_case.params
    lo, hi = plant.independent_limits.T
    lo, hi = np.where(np.isfinite(lo), lo, -math.pi), np.where(np.isfinite(hi), hi, math.pi)
    q = lo + (hi - lo) * q_frac
    demands = _all_demands(example_case, q, qd, drive)
    doubled = _all_demands(example_case, q, 2.0 * qd, drive)
    for layout in plant.pumps:
        pump = params.pump(layout.name)
        assert pump.capacity_flow_m3s > 0 and pump.p_relief_pa > 0
        assert pump.max_power_w is not None and pump.max_power_w > 0
        circuit = _circuit(example_case, layout.name)
        pd, pd2 = circuit.demand(demands), circuit.demand(doubled)
        assert np.all(pd.flow >= 0)
        assert np.all(pd.pressure >= 0)
        assert np.all(pd.power >= 0)
        np.testing.assert_allclose(pd2.flow, 2.0 * pd.flow, rtol=1e-12, atol=1e-300)
        np.testing.assert_allclose(pd2.pressure, pd.pressure, rtol=1e-12)
        np.testing.assert_allclose(pd2.power, 2.0 * pd.power, rtol=1e-12, atol=1e-300)
