"""Cylinder and motor demand against hand derivations and the design's formulas."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np
import pinocchio as pin
import pytest

from hydrotraj.case import Case
from hydrotraj.files import examples
from hydrotraj.files.build import case_from_specs
from hydrotraj.files.reading import parse_yaml
from hydrotraj.files.schema import CylinderSpec, MachineSpec, TaskSpec, machine_from_dict
from hydrotraj.limits import ActuatorPressure, Stroke
from hydrotraj.motion.trajectory import Trajectory
from hydrotraj.physics.actuators import (
    ActuatorModel,
    CylinderModel,
    MotorModel,
    actuator_models,
)
from hydrotraj.physics.state import PlantState, demand_along
from hydrotraj.plant.geometry import PointGeometry
from hydrotraj.plant.params import CylinderParams, MotorParams
from hydrotraj.plant.plant import ActuatorLayout, Plant

SOURCE = examples.MACHINE_SOURCE


def _example_data() -> dict[str, Any]:
    return parse_yaml(examples.example_text("machine.yaml"), SOURCE)


def _variant(edit: Callable[[dict[str, Any]], None], task: TaskSpec) -> Case:
    """The example case with ``edit(data)`` applied to the machine's parsed YAML."""
    data = _example_data()
    edit(data)
    return case_from_specs(machine_from_dict(data, SOURCE), task, SOURCE)


def _models(case: Case) -> dict[str, ActuatorModel]:
    return {m.name: m for m in actuator_models(case.plant, case.params)}


def _cylinder(case: Case, name: str) -> CylinderModel:
    model = _models(case)[name]
    assert isinstance(model, CylinderModel)
    return model


def _motor(case: Case, name: str) -> MotorModel:
    model = _models(case)[name]
    assert isinstance(model, MotorModel)
    return model


def _geometry(model: CylinderModel, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    assert model.layout.geometry is not None
    return model.layout.geometry.length_and_lever(q)


@pytest.fixture(scope="module")
def motion(example_case: Case) -> dict[str, Any]:
    """The example task at 6 s: independent q, qd (N, 4), drive forces (N, 4), the state."""
    state = demand_along(example_case.plant, example_case.params, example_case.trajectory(6.0))
    return {
        "q": state.trajectory.q,
        "qd": state.trajectory.qd,
        "drive": state.dynamics.drive,
        "state": state,
    }


def _cylinders(plant: Plant) -> list[ActuatorLayout]:
    return [a for a in plant.actuators if a.kind == "cylinder"]


def _joint_range(plant: Plant, layout: ActuatorLayout) -> np.ndarray:
    lo, hi = plant.chain.limits[plant.chain.index(layout.joint)]
    return np.linspace(lo, hi, 97)


def _limit(limits: list[Any], component: str) -> Any:
    (limit,) = [lim for lim in limits if lim.component == component]
    return limit


# --- geometry -------------------------------------------------------------------------------


def test_lift_cylinder_length_by_hand(example_case: Case) -> None:
    # Boom joint placement Rx(90 deg) Tx(0.3) in the slew frame: the base end (0.40, 0, -1.20)
    # is at Rx(-90 deg) (0.40 - 0.30, 0, -1.20) = (0.10, -1.20, 0) in the boom joint frame; the
    # rod end (0.40, -0.30, 0) turns about z by q. At q = 13.18 deg (cos 0.973658, sin 0.228003)
    # B = (0.457862, -0.200895), B - A = (0.357862, 0.999105), L = 1.061265 m, and
    # r = (B - A)·dB/dq / L with dB/dq = (-0.4 s + 0.3 c, 0.4 c + 0.3 s) = 0.498792 m/rad.
    lift = _cylinder(example_case, "lift_cylinder")
    boom = math.radians(13.18)
    length, lever = _geometry(lift, np.array([boom]))
    assert length[0] == pytest.approx(1.061265, abs=2e-6)
    assert lever[0] == pytest.approx(0.498792, abs=2e-6)
    demand = lift.demand(np.array([boom]), np.zeros(1), np.ones(1))
    assert demand.length is not None
    # Stroke ratio: |L - (closed + stroke/2)| / (stroke/2) = |1.061265 - 1.325| / 0.325.
    size = example_case.params.actuator("lift_cylinder")
    assert (size.closed_length_m, size.stroke_m) == pytest.approx((1.00, 0.65), rel=1e-15)
    by_hand = abs(demand.length[0] - (1.00 + 0.65 / 2)) / (0.65 / 2)
    assert by_hand == pytest.approx(0.811492, abs=1e-5)
    # The stroke limit of the machine held at that pose says the same.
    q = np.array([[0.0, boom, 0.0, 0.0]] * 2)
    rest = np.zeros_like(q)
    held = Trajectory.from_arrays(np.array([0.0, 1.0]), q, rest, rest)
    state = demand_along(example_case.plant, example_case.params, held)
    stroke = _limit(Stroke.collect(example_case.plant, state), "lift_cylinder")
    assert stroke.ratio == pytest.approx([0.811492, 0.811492], abs=1e-5)


@pytest.mark.parametrize("name", ["lift_cylinder", "jib_cylinder"])
def test_lever_is_derivative_of_length(example_case: Case, name: str) -> None:
    cyl = _cylinder(example_case, name)
    q = _joint_range(example_case.plant, cyl.layout)
    h = 1e-5
    length, lever = _geometry(cyl, q)
    plus, _ = _geometry(cyl, q + h)
    minus, _ = _geometry(cyl, q - h)
    np.testing.assert_allclose(lever, (plus - minus) / (2 * h), rtol=1e-7, atol=1e-9)
    assert np.all(length > 0)


def test_lever_matches_world_geometry(
    example_plant: Plant, example_machine_spec: MachineSpec
) -> None:
    # L from the attachment points moved by the chain's own forward kinematics (Pinocchio data),
    # independent of the cylinder's Rodrigues formula.
    chain = example_plant.chain
    model = chain.model
    data = model.createData()
    specs = {a.name: a for a in example_machine_spec.actuators}
    cylinders = _cylinders(example_plant)
    assert [c.name for c in cylinders] == ["lift_cylinder", "jib_cylinder"]
    for cyl in cylinders:
        aspec = specs[cyl.name]
        assert isinstance(aspec, CylinderSpec)
        assert isinstance(cyl.geometry, PointGeometry)
        k = chain.index(cyl.joint)
        qs = _joint_range(example_plant, cyl)[::8]
        for qk in qs:
            q = np.zeros(model.nq)
            q[k] = qk
            pin.forwardKinematics(model, data, q)
            points = []
            for end in (aspec.base_end, aspec.rod_end):
                link = chain.links[end.link]
                placement = data.oMi[link.joint + 1] * link.placement
                points.append(placement.act(np.asarray(end.point, dtype=float)))
            length, _ = cyl.geometry.length_and_lever(np.array([qk]))
            assert length[0] == pytest.approx(np.linalg.norm(points[1] - points[0]), abs=1e-12)


# --- cylinder pressure and flow -------------------------------------------------------------


@pytest.mark.parametrize("name", ["lift_cylinder", "jib_cylinder"])
def test_cylinder_pressure_times_area_times_lever_is_drive(
    example_case: Case, motion: dict[str, Any], name: str
) -> None:
    cyl = _cylinder(example_case, name)
    size = example_case.params.actuator(name)
    piston = math.pi * size.bore_m**2 / 4
    annulus = math.pi * (size.bore_m**2 - size.rod_m**2) / 4
    column = cyl.layout.column
    q = np.concatenate([motion["q"][:, column], _joint_range(example_case.plant, cyl.layout)])
    # The example's own drive forces, then both signs over the whole joint range.
    drive = np.concatenate([motion["drive"][:, column], np.linspace(-8e4, 8e4, 97)])
    qd = np.zeros_like(q)
    demand = cyl.demand(q, qd, drive)
    _, lever = _geometry(cyl, q)
    pushing = drive / lever >= 0
    assert pushing.any() and (~pushing).any()
    area = np.where(pushing, piston, annulus)
    sign = np.where(pushing, 1.0, -1.0)
    np.testing.assert_allclose(
        sign * demand.pressure * area * lever * size.eta_m, drive, rtol=1e-12
    )
    assert np.all(demand.pressure >= 0)
    assert demand.force is not None
    np.testing.assert_allclose(demand.force * lever, drive, rtol=1e-12)
    # The cylinder has no relief of its own: it is bounded by its pump's 230 bar, and its
    # pressure limit along the example motion is the pressure over that.
    assert cyl.p_relief_pa == 230e5
    state: PlantState = motion["state"]
    limit = _limit(ActuatorPressure.collect(example_case.plant, state), name)
    np.testing.assert_allclose(limit.ratio, state.actuators[name].pressure / 230e5, rtol=1e-12)
    np.testing.assert_allclose(
        state.actuators[name].pressure, demand.pressure[: len(state.t)], rtol=1e-12
    )


def test_cylinder_pressure_by_hand(example_case: Case) -> None:
    # Lift cylinder: bore 100 mm, rod 60 mm, eta_m 0.95. A drive of 10 kN·m at r = 0.5 m is a
    # 20 kN push: p = 20000 / 0.95 / (π 0.1²/4) = 2.680504 MPa; pulling, on the annulus
    # π (0.1² - 0.06²)/4: p = 20000 / 0.95 / 5.026548e-3 = 4.188288 MPa.
    lift = _cylinder(example_case, "lift_cylinder")
    q = np.array([math.radians(13.18)])
    _, lever = _geometry(lift, q)
    drive = np.array([1e4, -1e4]) * lever[0] / 0.5
    demand = lift.demand(np.repeat(q, 2), np.zeros(2), drive)
    assert demand.force is not None
    np.testing.assert_allclose(demand.force, [2e4, -2e4], rtol=1e-12)
    np.testing.assert_allclose(demand.pressure, [2.680504e6, 4.188288e6], rtol=1e-6)
    # Capacity at 230 bar: push 230e5 π 0.1²/4 0.95 = 171609.5 N, pull on the annulus 109830.1 N.
    assert lift.p_relief_pa == 230e5
    assert lift.push_capacity_n(230e5) == pytest.approx(171609.4987, rel=1e-9)
    assert lift.pull_capacity_n(230e5) == pytest.approx(109830.0792, rel=1e-9)
    np.testing.assert_allclose(demand.drive_max, 171609.4987 * lever[0], rtol=1e-9)
    np.testing.assert_allclose(demand.drive_min, -109830.0792 * lever[0], rtol=1e-9)


def test_cylinder_pressure_with_return_pressure(example_task_spec: TaskSpec) -> None:
    # Design: loaded side p with return pressure p_t on the other side gives
    # push: (p A_p - p_t A_r) eta_m = F; pull: (p A_r - p_t A_p) eta_m = |F|.
    def edit(data: dict[str, Any]) -> None:
        data["actuators"][0]["return_pressure"] = "5 bar"

    case = _variant(edit, example_task_spec)
    lift = _cylinder(case, "lift_cylinder")
    s = case.params.actuator("lift_cylinder")
    assert s.p_return_pa == pytest.approx(5e5, rel=1e-15)
    q = np.full(2, 0.3)
    _, lever = _geometry(lift, q)
    force = np.array([3e4, -3e4])
    demand = lift.demand(q, np.zeros(2), force * lever)
    piston, annulus = math.pi * 0.1**2 / 4, math.pi * (0.1**2 - 0.06**2) / 4
    push = (demand.pressure[0] * piston - 5e5 * annulus) * s.eta_m
    pull = (demand.pressure[1] * annulus - 5e5 * piston) * s.eta_m
    assert push == pytest.approx(3e4, rel=1e-12)
    assert pull == pytest.approx(3e4, rel=1e-12)


@pytest.mark.parametrize("name", ["lift_cylinder", "jib_cylinder"])
def test_cylinder_flow(example_task_spec: TaskSpec, name: str) -> None:
    def edit(data: dict[str, Any]) -> None:
        for act in data["actuators"]:
            if act["type"] == "cylinder":
                act["eta_v"] = 0.9

    case = _variant(edit, example_task_spec)
    cyl = _cylinder(case, name)
    size = case.params.actuator(name)
    piston = math.pi * size.bore_m**2 / 4
    annulus = math.pi * (size.bore_m**2 - size.rod_m**2) / 4
    q = _joint_range(case.plant, cyl.layout)
    qd = np.linspace(-0.4, 0.4, len(q))
    demand = cyl.demand(q, qd, np.full(len(q), 1e4))
    _, lever = _geometry(cyl, q)
    v = lever * qd
    assert (v > 0).any() and (v < 0).any()
    expected = np.where(v >= 0, piston * v, annulus * -v) / 0.9
    np.testing.assert_allclose(demand.flow, expected, rtol=1e-12, atol=1e-15)
    assert np.all(demand.flow >= 0)


# --- motors ---------------------------------------------------------------------------------


def test_motor_demand_by_hand(example_case: Case) -> None:
    # Slew: D = 80 cm³/rev, i = 40, eta_m 0.90, eta_v 0.95.
    # 1000 N·m -> Δp = 1000 / (8e-5/(2π) · 40 · 0.9) = 2.181662 MPa;
    # 0.1 rad/s -> Q = 0.1 · 40 · 8e-5/(2π) / 0.95 = 5.361009e-5 m³/s.
    slew = _motor(example_case, "slew_motor")
    still = np.zeros(2)  # a motor's demand does not depend on the joint's position
    demand = slew.demand(still, np.array([0.1, -0.1]), np.array([1000.0, -1000.0]))
    np.testing.assert_allclose(demand.pressure, 2.1816616e6, rtol=1e-7)
    np.testing.assert_allclose(demand.flow, 5.361009e-5, rtol=1e-6)
    # Rotator: D = 20 cm³/rev, i = 8: 250 N·m -> 10.908308 MPa; 0.5 rad/s -> 1.340252e-5 m³/s.
    rotator = _motor(example_case, "rotator_motor")
    demand = rotator.demand(np.zeros(1), np.array([0.5]), np.array([-250.0]))
    assert demand.pressure[0] == pytest.approx(10.908308e6, rel=1e-7)
    assert demand.flow[0] == pytest.approx(1.340252e-5, rel=1e-6)
    # Its pressure ratio is over the relief of the main pump that feeds it, 230 bar.
    assert rotator.p_relief_pa == 230e5
    assert demand.pressure[0] / rotator.p_relief_pa == pytest.approx(10.908308e6 / 230e5, rel=1e-7)
    cap = 230e5 * 2e-5 / (2 * math.pi) * 8 * 0.9
    assert demand.drive_max[0] == pytest.approx(cap, rel=1e-12)
    assert demand.drive_min[0] == pytest.approx(-cap, rel=1e-12)


@pytest.mark.parametrize("name", ["slew_motor", "rotator_motor"])
def test_motor_demand_formula(example_case: Case, motion: dict[str, Any], name: str) -> None:
    motor = _motor(example_case, name)
    size = example_case.params.actuator(name)
    column = motor.layout.column
    q, qd, drive = (motion[key][:, column] for key in ("q", "qd", "drive"))
    demand = motor.demand(q, qd, drive)
    per_rad = size.displacement_m3 / (2 * math.pi)
    np.testing.assert_allclose(
        demand.pressure, np.abs(drive) / (per_rad * size.gear_ratio * size.eta_m), rtol=1e-12
    )
    np.testing.assert_allclose(
        demand.flow, np.abs(qd) * size.gear_ratio * per_rad / size.eta_v, rtol=1e-12
    )
    # Along the example motion, the pressure limit is that pressure over the pump's 230 bar.
    state: PlantState = motion["state"]
    limit = _limit(ActuatorPressure.collect(example_case.plant, state), name)
    np.testing.assert_allclose(limit.ratio, demand.pressure / 230e5, rtol=1e-12)


# --- the band as an affine function of the pressure (time-optimal rows) ----------------------


@pytest.mark.parametrize("lever", [0.35, -0.2])
def test_affine_band_is_the_band_where_both_sides_deliver(lever: float) -> None:
    """lo0 + lo1 p and hi0 + hi1 p equal drive_band at every pressure above p_t A_p / A_r
    (a return pressure of 5 bar), for a lever of either sign, and lie inside it below."""
    size = CylinderParams("c", 0.1, 0.06, 1.0, 0.65, eta_m=0.95, p_return_pa=5e5, count=2)
    model = CylinderModel(ActuatorLayout("c", "cylinder", "j", 0), size, 230e5)
    levers = np.array([lever])
    lo0, lo1, hi0, hi1 = model.drive_band_affine(levers)
    threshold = 5e5 * size.piston_area_m2 / size.annulus_area_m2
    for p in (threshold * 1.0001, 50e5, 230e5, 400e5):
        lo, hi = model.drive_band(levers, p)
        assert lo0 + lo1 * p == pytest.approx(lo, rel=1e-12)
        assert hi0 + hi1 * p == pytest.approx(hi, rel=1e-12)
    p = 0.5 * threshold
    lo, hi = model.drive_band(levers, p)
    assert lo0 + lo1 * p >= lo[0] - 1e-9 and hi0 + hi1 * p <= hi[0] + 1e-9


def test_affine_band_of_a_motor_is_its_torque_per_pressure() -> None:
    size = MotorParams("m", 80e-6, 40.0, eta_m=0.9)
    model = MotorModel(ActuatorLayout("m", "motor", "j", 0), size, 230e5)
    lo0, lo1, hi0, hi1 = model.drive_band_affine(np.zeros(3))
    per_pa = 80e-6 * 40.0 * 0.9 / (2 * math.pi)
    assert np.allclose(hi1, per_pa) and np.allclose(lo1, -per_pa)
    assert np.allclose(lo0, 0.0) and np.allclose(hi0, 0.0)


def test_a_dead_point_between_samples_is_seen() -> None:
    """The six-joint test crane with its tilt cylinder pinned as it once was: the lever arm
    changes sign at 71.6 deg of tilt, between two samples of the path. The verdict sees
    the dead point (no torque at any pressure there), at any duration."""
    from pathlib import Path

    from hydrotraj import api

    machines = Path(__file__).parents[1] / "data" / "machines"
    text = (machines / "crane_6dof.yaml").read_text()
    old = text.replace("point: [2.1 m, 0.5 m, 0 m]", "point: [1.9 m, 0.2 m, 0 m]").replace(
        "point: [-0.2 m, 0.25 m, 0 m]", "point: [0 m, 0.25 m, 0 m]"
    )
    assert old != text
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        machine = Path(tmp) / "m.yaml"
        machine.write_text(old)
        case = api.load_case(machine, machines / "crane_6dof_task.yaml")
        run = api.check(case, 12.0)
    lever = run.state.actuators["tilt_cylinder"].lever
    assert np.any(lever == 0.0)
    assert ("actuator_pressure", "tilt_cylinder") in {
        (v.limit, v.component) for v in run.verdict.violations
    }
    assert run.verdict.shortest_duration_s is None
    assert "dead point" in run.verdict.shortest_reason
