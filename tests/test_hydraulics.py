"""Cylinder, motor and pump demand against hand derivations and the design's formulas."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from hydrotraj import config, kinematics, trajectory
from hydrotraj.dynamics import Dynamics, inverse_dynamics
from hydrotraj.hydraulics import (
    ActuatorDemand,
    Motor,
    PointCylinder,
    cylinder_demand,
    motor_demand,
    pump_demand,
)
from hydrotraj.machine import build_machine, example_machine
from hydrotraj.model import attach_load

SOURCE = "example machine.yaml"


def _example_data() -> dict:
    return config.parse_yaml(config.example_text("machine.yaml"), SOURCE)


def _variant(edit) -> object:
    """The example machine with ``edit(data)`` applied to its parsed YAML."""
    data = _example_data()
    edit(data)
    return build_machine(config.machine_from_dict(data, SOURCE), SOURCE)


@pytest.fixture(scope="module")
def machine():
    return example_machine()


@pytest.fixture(scope="module")
def motion(machine):
    """The example task at 6 s: independent q, qd (N, 4) and drive forces (N, 4)."""
    task = config.task_from_dict(config.parse_yaml(config.example_text("task.yaml"), "t"), "t")
    loaded = attach_load(machine.chain, task.load, machine.load_link)
    targets = [
        kinematics.Target(p.name, np.asarray(p.position, dtype=float), p.yaw) for p in task.path
    ]
    signs = kinematics.branch_signs(machine, task.ik.branch, "t")
    waypoints = kinematics.solve_path(machine, loaded, targets, signs)
    traj = trajectory.plan(waypoints, task.timing.point_fractions() * 6.0, "cubic-via", 200.0)
    c = machine.coupling
    result = inverse_dynamics(
        Dynamics(loaded),
        c,
        c.full(traj.q),
        c.full_rate(traj.qd),
        c.full_rate(traj.qdd),
        wrenches=False,
    )
    return {"q": traj.q, "qd": traj.qd, "drive": result.drive}


def _cylinders(machine) -> list[PointCylinder]:
    return [a for a in machine.actuators if isinstance(a, PointCylinder)]


def _joint_range(machine, cyl) -> np.ndarray:
    lo, hi = machine.chain.limits[machine.chain.index(cyl.joint)]
    return np.linspace(lo, hi, 97)


# --- geometry -------------------------------------------------------------------------------


def test_lift_cylinder_length_by_hand(machine):
    # Boom joint placement Rx(90 deg) Tx(0.3) in the slew frame: the base end (0.40, 0, -1.20)
    # is at Rx(-90 deg) (0.40 - 0.30, 0, -1.20) = (0.10, -1.20, 0) in the boom joint frame; the
    # rod end (0.40, -0.30, 0) turns about z by q. At q = 13.18 deg (cos 0.973658, sin 0.228003)
    # B = (0.457862, -0.200895), B - A = (0.357862, 0.999105), L = 1.061265 m, and
    # r = (B - A)·dB/dq / L with dB/dq = (-0.4 s + 0.3 c, 0.4 c + 0.3 s) = 0.498792 m/rad.
    lift = machine.actuator("lift_cylinder")
    length, lever = lift.geometry(np.array([math.radians(13.18)]))
    assert length[0] == pytest.approx(1.061265, abs=2e-6)
    assert lever[0] == pytest.approx(0.498792, abs=2e-6)
    demand = cylinder_demand(lift, np.array([math.radians(13.18)]), np.zeros(1), np.ones(1))
    # Stroke ratio: |L - (closed + stroke/2)| / (stroke/2) = |1.061265 - 1.325| / 0.325.
    assert demand.stroke_ratio[0] == pytest.approx(0.811492, abs=1e-5)


@pytest.mark.parametrize("name", ["lift_cylinder", "jib_cylinder"])
def test_lever_is_derivative_of_length(machine, name):
    cyl = machine.actuator(name)
    q = _joint_range(machine, cyl)
    h = 1e-5
    length, lever = cyl.geometry(q)
    plus, _ = cyl.geometry(q + h)
    minus, _ = cyl.geometry(q - h)
    np.testing.assert_allclose(lever, (plus - minus) / (2 * h), rtol=1e-7, atol=1e-9)
    assert np.all(length > 0)


def test_lever_matches_world_geometry(machine):
    # L from the attachment points moved by the chain's own forward kinematics (Pinocchio data),
    # independent of the cylinder's Rodrigues formula.
    model = machine.chain.model
    data = model.createData()
    spec = config.machine_from_dict(_example_data(), SOURCE)
    for i, cyl in enumerate(_cylinders(machine)):
        aspec = spec.actuators[i]
        k = machine.chain.index(cyl.joint)
        qs = _joint_range(machine, cyl)[::8]
        for qk in qs:
            q = np.zeros(model.nq)
            q[k] = qk
            pin.forwardKinematics(model, data, q)
            points = []
            for end in (aspec.base_end, aspec.rod_end):
                link = machine.chain.links[end.link]
                placement = data.oMi[link.joint + 1] * link.placement
                points.append(placement.act(np.asarray(end.point, dtype=float)))
            length, _ = cyl.geometry(np.array([qk]))
            assert length[0] == pytest.approx(np.linalg.norm(points[1] - points[0]), abs=1e-12)


# --- cylinder pressure and flow -------------------------------------------------------------


@pytest.mark.parametrize("name", ["lift_cylinder", "jib_cylinder"])
def test_cylinder_pressure_times_area_times_lever_is_drive(machine, motion, name):
    cyl = machine.actuator(name)
    size = cyl.size
    piston = math.pi * size.bore_m**2 / 4
    annulus = math.pi * (size.bore_m**2 - size.rod_m**2) / 4
    q = np.concatenate([motion["q"][:, cyl.column], _joint_range(machine, cyl)])
    # The example's own drive forces, then both signs over the whole joint range.
    drive = np.concatenate([motion["drive"][:, cyl.column], np.linspace(-8e4, 8e4, 97)])
    qd = np.zeros_like(q)
    demand = cylinder_demand(cyl, q, qd, drive)
    _, lever = cyl.geometry(q)
    pushing = drive / lever >= 0
    assert pushing.any() and (~pushing).any()
    area = np.where(pushing, piston, annulus)
    sign = np.where(pushing, 1.0, -1.0)
    np.testing.assert_allclose(
        sign * demand.pressure * area * lever * size.eta_m, drive, rtol=1e-12
    )
    assert np.all(demand.pressure >= 0)
    np.testing.assert_allclose(demand.force * lever, drive, rtol=1e-12)
    np.testing.assert_allclose(demand.ratio, demand.pressure / 230e5, rtol=1e-12)


def test_cylinder_pressure_by_hand():
    # Lift cylinder: bore 100 mm, rod 60 mm, eta_m 0.95. A drive of 10 kN·m at r = 0.5 m is a
    # 20 kN push: p = 20000 / 0.95 / (π 0.1²/4) = 2.680504 MPa; pulling, on the annulus
    # π (0.1² - 0.06²)/4: p = 20000 / 0.95 / 5.026548e-3 = 4.188288 MPa.
    machine = example_machine()
    lift = machine.actuator("lift_cylinder")
    q = np.array([math.radians(13.18)])
    _, lever = lift.geometry(q)
    drive = np.array([1e4, -1e4]) * lever[0] / 0.5
    demand = cylinder_demand(lift, np.repeat(q, 2), np.zeros(2), drive)
    np.testing.assert_allclose(demand.force, [2e4, -2e4], rtol=1e-12)
    np.testing.assert_allclose(demand.pressure, [2.680504e6, 4.188288e6], rtol=1e-6)
    # Capacity at 230 bar: push 230e5 π 0.1²/4 0.95 = 171609.5 N, pull on the annulus 109830.1 N.
    assert lift.size.push_capacity_n == pytest.approx(171609.4987, rel=1e-9)
    assert lift.size.pull_capacity_n == pytest.approx(109830.0792, rel=1e-9)
    np.testing.assert_allclose(demand.drive_max, 171609.4987 * lever[0], rtol=1e-9)
    np.testing.assert_allclose(demand.drive_min, -109830.0792 * lever[0], rtol=1e-9)


def test_cylinder_pressure_with_return_pressure():
    # Design: loaded side p with return pressure p_t on the other side gives
    # push: (p A_p - p_t A_r) eta_m = F; pull: (p A_r - p_t A_p) eta_m = |F|.
    def edit(data):
        data["actuators"][0]["return_pressure"] = "5 bar"

    machine = _variant(edit)
    lift = machine.actuator("lift_cylinder")
    s = lift.size
    q = np.full(2, 0.3)
    _, lever = lift.geometry(q)
    force = np.array([3e4, -3e4])
    demand = cylinder_demand(lift, q, np.zeros(2), force * lever)
    piston, annulus = math.pi * 0.1**2 / 4, math.pi * (0.1**2 - 0.06**2) / 4
    push = (demand.pressure[0] * piston - 5e5 * annulus) * s.eta_m
    pull = (demand.pressure[1] * annulus - 5e5 * piston) * s.eta_m
    assert push == pytest.approx(3e4, rel=1e-12)
    assert pull == pytest.approx(3e4, rel=1e-12)


@pytest.mark.parametrize("name", ["lift_cylinder", "jib_cylinder"])
def test_cylinder_flow(name):
    def edit(data):
        for act in data["actuators"]:
            if act["type"] == "cylinder":
                act["eta_v"] = 0.9

    machine = _variant(edit)
    cyl = machine.actuator(name)
    piston = math.pi * cyl.size.bore_m**2 / 4
    annulus = math.pi * (cyl.size.bore_m**2 - cyl.size.rod_m**2) / 4
    q = _joint_range(machine, cyl)
    qd = np.linspace(-0.4, 0.4, len(q))
    demand = cylinder_demand(cyl, q, qd, np.full(len(q), 1e4))
    _, lever = cyl.geometry(q)
    v = lever * qd
    assert (v > 0).any() and (v < 0).any()
    expected = np.where(v >= 0, piston * v, annulus * -v) / 0.9
    np.testing.assert_allclose(demand.flow, expected, rtol=1e-12, atol=1e-15)
    assert np.all(demand.flow >= 0)


# --- motors ---------------------------------------------------------------------------------


def test_motor_demand_by_hand(machine):
    # Slew: D = 80 cm³/rev, i = 40, eta_m 0.90, eta_v 0.95.
    # 1000 N·m -> Δp = 1000 / (8e-5/(2π) · 40 · 0.9) = 2.181662 MPa;
    # 0.1 rad/s -> Q = 0.1 · 40 · 8e-5/(2π) / 0.95 = 5.361009e-5 m³/s.
    slew = machine.actuator("slew_motor")
    assert isinstance(slew, Motor)
    demand = motor_demand(slew, np.array([0.1, -0.1]), np.array([1000.0, -1000.0]))
    np.testing.assert_allclose(demand.pressure, 2.1816616e6, rtol=1e-7)
    np.testing.assert_allclose(demand.flow, 5.361009e-5, rtol=1e-6)
    # Rotator: D = 20 cm³/rev, i = 8: 250 N·m -> 10.908308 MPa; 0.5 rad/s -> 1.340252e-5 m³/s.
    rotator = machine.actuator("rotator_motor")
    demand = motor_demand(rotator, np.array([0.5]), np.array([-250.0]))
    assert demand.pressure[0] == pytest.approx(10.908308e6, rel=1e-7)
    assert demand.flow[0] == pytest.approx(1.340252e-5, rel=1e-6)
    assert demand.ratio[0] == pytest.approx(10.908308e6 / 230e5, rel=1e-7)
    cap = 230e5 * 2e-5 / (2 * math.pi) * 8 * 0.9
    assert demand.drive_max[0] == pytest.approx(cap, rel=1e-12)
    assert demand.drive_min[0] == pytest.approx(-cap, rel=1e-12)


@pytest.mark.parametrize("name", ["slew_motor", "rotator_motor"])
def test_motor_demand_formula(machine, motion, name):
    motor = machine.actuator(name)
    qd, drive = motion["qd"][:, motor.column], motion["drive"][:, motor.column]
    demand = motor_demand(motor, qd, drive)
    per_rad = motor.displacement_m3 / (2 * math.pi)
    np.testing.assert_allclose(
        demand.pressure, np.abs(drive) / (per_rad * motor.gear_ratio * motor.eta_m), rtol=1e-12
    )
    np.testing.assert_allclose(
        demand.flow, np.abs(qd) * motor.gear_ratio * per_rad / motor.eta_v, rtol=1e-12
    )


# --- pumps ----------------------------------------------------------------------------------


def _all_demands(machine, q, qd, drive) -> dict[str, ActuatorDemand]:
    out = {}
    for act in machine.actuators:
        j = act.column
        if isinstance(act, Motor):
            out[act.name] = motor_demand(act, qd[:, j], drive[:, j])
        else:
            out[act.name] = cylinder_demand(act, q[:, j], qd[:, j], drive[:, j])
    return out


def test_pump_demand_sums_flow_and_takes_highest_pressure(motion):
    def edit(data):
        data["pumps"][0]["load_sensing_margin"] = "20 bar"

    machine = _variant(edit)
    demands = _all_demands(machine, motion["q"], motion["qd"], motion["drive"])
    main = next(p for p in machine.pumps if p.name == "main_pump")
    fed = ["lift_cylinder", "jib_cylinder", "rotator_motor"]
    pd = pump_demand(main, demands)
    flow = sum(demands[n].flow for n in fed)
    pressure = np.maximum.reduce([demands[n].pressure for n in fed]) + 20e5
    np.testing.assert_allclose(pd.flow, flow, rtol=1e-12)
    np.testing.assert_allclose(pd.pressure, pressure, rtol=1e-12)
    np.testing.assert_allclose(pd.power, pressure * flow / 0.85, rtol=1e-12)
    np.testing.assert_allclose(pd.flow_ratio, flow / (125e-3 / 60), rtol=1e-12)
    np.testing.assert_allclose(pd.pressure_ratio, pressure / 230e5, rtol=1e-12)
    np.testing.assert_allclose(pd.power_ratio, pressure * flow / 0.85 / 45e3, rtol=1e-12)
    assert pd.flow.max() > 0

    slew = next(p for p in machine.pumps if p.name == "slew_pump")
    sd = pump_demand(slew, demands)
    np.testing.assert_allclose(sd.flow, demands["slew_motor"].flow, rtol=1e-12)
    np.testing.assert_allclose(sd.pressure, demands["slew_motor"].pressure, rtol=1e-12)
    np.testing.assert_allclose(sd.flow_ratio, sd.flow / (30e-3 / 60), rtol=1e-12)


finite = st.floats(-1e5, 1e5, allow_nan=False, allow_infinity=False)
rates = st.floats(-2.0, 2.0, allow_nan=False, allow_infinity=False)


@settings(max_examples=60, deadline=None)
@given(
    q_frac=arrays(np.float64, (8, 4), elements=st.floats(0.0, 1.0)),
    qd=arrays(np.float64, (8, 4), elements=rates),
    drive=arrays(np.float64, (8, 4), elements=finite),
)
def test_pump_ratios_non_negative_and_flow_linear_in_speed(q_frac, qd, drive):
    machine = example_machine()
    lo, hi = machine.independent_limits.T
    lo, hi = np.where(np.isfinite(lo), lo, -math.pi), np.where(np.isfinite(hi), hi, math.pi)
    q = lo + (hi - lo) * q_frac
    demands = _all_demands(machine, q, qd, drive)
    doubled = _all_demands(machine, q, 2.0 * qd, drive)
    for pump in machine.pumps:
        pd, pd2 = pump_demand(pump, demands), pump_demand(pump, doubled)
        assert np.all(pd.flow_ratio >= 0)
        assert np.all(pd.pressure_ratio >= 0)
        assert np.all(pd.power_ratio >= 0)
        np.testing.assert_allclose(pd2.flow, 2.0 * pd.flow, rtol=1e-12, atol=1e-300)
        np.testing.assert_allclose(pd2.pressure, pd.pressure, rtol=1e-12)
        np.testing.assert_allclose(pd2.power, 2.0 * pd.power, rtol=1e-12, atol=1e-300)
