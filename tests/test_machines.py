"""Machines of 1, 2, 3, 5 and 6 independent joints, revolute and prismatic, each with a task
it can reach (tests/data/machines/), and one of 8 (the most allowed), checked against numbers
computed without hydrotraj.

Where the expected numbers come from:

- the one-joint arm and the slewing telescopic mast: formulas by hand in the docstrings
  (a pendulum's torque I q̈ + m g r cos q; a vertical slide's force m (g + z̈); a slew about
  a vertical axis I_z s̈, with I_z from the box inertias and Steiner's theorem);
- the 3-, 5-, 6- and 8-joint machines: the reference RNEA of tests/reference_rnea.py (plain numpy,
  Craig's recursion) on hydrotraj's own samples, the potential energy's gradient, cylinder
  lengths from the attachment points placed by that chain, lever arms by central differences
  and the hydraulic formulas derived in tests/hand_model.py.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hand_model import (
    ETA_TOTAL_1,
    MACHINES,
    MAX_FLOW_1,
    MOTOR_D,
    MOTOR_ETA_V,
    MOTOR_GEAR,
    RELIEF_1,
    G,
    HandMachine,
    hand_machine,
    one_joint_pressure,
    one_joint_torque,
    read,
    si,
)

from hydrotraj import api
from hydrotraj.case import Case
from hydrotraj.errors import InputError
from hydrotraj.files.build import build_plant, case_from_specs
from hydrotraj.files.schema import machine_from_dict, task_from_dict
from hydrotraj.motion.ik import load_poses
from hydrotraj.result import Result

FILES = {
    1: ("arm_1dof.yaml", "arm_1dof_task.yaml"),
    2: ("mast_2dof.yaml", "mast_2dof_task.yaml"),
    3: ("crane_3dof.yaml", "crane_3dof_task.yaml"),
    5: ("crane_5dof.yaml", "crane_5dof_task.yaml"),
    6: ("crane_6dof.yaml", "crane_6dof_task.yaml"),
}
DURATION = {1: 4.0, 2: 8.0, 3: 8.0, 5: 10.0, 6: 12.0}
"""The duration each machine is checked at here (one of its task's)."""


@pytest.fixture(scope="module")
def cases() -> dict[int, Case]:
    return {n: api.load_case(MACHINES / m, MACHINES / t) for n, (m, t) in FILES.items()}


@pytest.fixture(scope="module")
def runs(cases: dict[int, Case]) -> dict[int, Result]:
    return {n: api.check(case, DURATION[n]) for n, case in cases.items()}


def _hand(n: int) -> HandMachine:
    return hand_machine(*FILES[n])


def _samples(run: Result, count: int = 9) -> np.ndarray:
    """Indices of ``count`` samples spread over the run, both ends included."""
    return np.unique(np.linspace(0, len(run.t) - 1, count).round().astype(int))


# --- every machine ------------------------------------------------------------------------


@pytest.mark.parametrize("n", sorted(FILES))
def test_every_array_is_two_dimensional_with_one_column_per_joint(
    runs: dict[int, Result], cases: dict[int, Case], n: int
) -> None:
    """docs/architecture.md: arrays are (N, n) always, also for n = 1."""
    run, case = runs[n], cases[n]
    N = len(run.t)
    P = len(case.task.targets)
    assert case.plant.independent_names == tuple(
        j["name"] for j in read(FILES[n][0])["dh"]["joints"]
    )
    assert run.t.shape == (N,)
    traj = run.trajectory
    for array in (traj.q, traj.qd, traj.qdd, run.dynamics.drive, run.dynamics.drive_static):
        assert array.shape == (N, n)
    for array in (run.q, run.qd, run.qdd, run.dynamics.tau, run.dynamics.tau_static):
        assert array.shape == (N, n)  # no couplings: every joint is independent
    assert traj.waypoints.shape == (P, n)
    assert case.path().waypoints.shape == (P, n)
    assert len(run.actuators) == n
    for demand in run.actuators.values():
        assert demand.pressure.shape == demand.flow.shape == demand.pressure_static.shape == (N,)
    for limit in run.limits:
        assert limit.ratio.shape == (N,)
    assert run.verdict.duration_s == DURATION[n]
    assert set(run.to_pandas().columns) >= {f"q.{name}" for name in case.plant.independent_names}


# --- one joint: a boom turned by a motor ---------------------------------------------------


def test_one_joint_arm_path_points_by_hand(cases: dict[int, Case]) -> None:
    """Low (2, 0, 0) m and high 2 m · (cos 60°, 0, sin 60°): the boom at 0 and 60 deg."""
    waypoints = cases[1].path().waypoints
    assert waypoints.shape == (2, 1)
    assert waypoints[:, 0] == pytest.approx([0.0, math.atan2(1.7320508075688772, 1.0)], abs=1e-9)


def test_one_joint_arm_torque_pressure_and_flow_by_hand(runs: dict[int, Result]) -> None:
    """τ = I q̈ + g (120 kg · 1 m + 150 kg · 2 m) cos q with I = 764.4 kg·m² (the two boxes
    about the pivot), Δp = 2π |τ| / (i D η_m), Q = D i |q̇| / (2π η_v), on the run's samples."""
    run = runs[1]
    q, qd, qdd = run.trajectory.q[:, 0], run.trajectory.qd[:, 0], run.trajectory.qdd[:, 0]
    torque = one_joint_torque(q, qdd)
    static = one_joint_torque(q, np.zeros_like(q))
    np.testing.assert_allclose(run.dynamics.drive[:, 0], torque, rtol=1e-9)
    np.testing.assert_allclose(run.dynamics.tau[:, 0], torque, rtol=1e-9)
    np.testing.assert_allclose(run.dynamics.drive_static[:, 0], static, rtol=1e-9)
    motor = run.actuators["boom_motor"]
    np.testing.assert_allclose(motor.pressure, one_joint_pressure(torque), rtol=1e-9)
    np.testing.assert_allclose(motor.pressure_static, one_joint_pressure(static), rtol=1e-9)
    flow = MOTOR_D * MOTOR_GEAR * np.abs(qd) / (2 * math.pi * MOTOR_ETA_V)
    np.testing.assert_allclose(motor.flow, flow, rtol=1e-12, atol=1e-15)
    # Its only pump: the same flow and pressure, and p Q / η_total of shaft power.
    pump = run.pumps["pump"]
    np.testing.assert_allclose(pump.flow, flow, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(pump.pressure, one_joint_pressure(torque), rtol=1e-9)
    np.testing.assert_allclose(
        pump.power, one_joint_pressure(torque) * flow / ETA_TOTAL_1, rtol=1e-9, atol=1e-9
    )
    ratios = {(m.limit, m.component): m.worst_ratio for m in run.verdict.limits}
    assert ratios["actuator_pressure", "boom_motor"] == pytest.approx(
        np.max(one_joint_pressure(torque)) / RELIEF_1, rel=1e-9
    )
    assert ratios["pump_flow", "pump"] == pytest.approx(np.max(flow) / MAX_FLOW_1, rel=1e-9)
    # At rest at the top (60 deg, t = T) only gravity is left: 9.81 · 420 · cos 60° N·m.
    assert run.dynamics.drive_static[-1, 0] == pytest.approx(G * 420.0 * 0.5, rel=1e-9)


def test_one_joint_arm_shortest_duration_by_hand(runs: dict[int, Result]) -> None:
    """The cubic from rest to rest over Δ = 60 deg peaks at q̇ = 1.5 Δ / T; the pump's
    60 L/min then sets T ≥ 1.5 Δ D i / (2π η_v Q_max) = 1.053 s (pressure and power stay
    within theirs there: 148 bar at the start, 7 kW at the peak flow)."""
    verdict = runs[1].verdict
    delta = math.pi / 3
    expected = 1.5 * delta * MOTOR_D * MOTOR_GEAR / (2 * math.pi * MOTOR_ETA_V * MAX_FLOW_1)
    assert verdict.feasible
    assert verdict.shortest_duration_s == pytest.approx(expected, rel=2e-3)
    assert verdict.shortest_duration_s >= expected * (1 - 1e-9)
    assert "pump" in verdict.shortest_reason and "flow" in verdict.shortest_reason


# --- two joints: slew and a vertical telescopic mast ---------------------------------------

MAST_MOVING_MASS = 80.0 + 1000.0  # the tube and the load ride on the mast joint
MAST_BORE, MAST_ETA_M, MAST_ETA_V = 0.08, 0.95, 0.98
SLEW_INERTIA = (
    200.0 * (0.4**2 + 0.4**2) / 12  # column box, on the axis
    + 80.0 * (0.8**2 + 0.2**2) / 12 + 80.0 * 0.3**2  # tube box, its com 0.3 m out
    + 1000.0 * (1.0**2 + 0.8**2) / 12 + 1000.0 * 1.2**2  # load box, 1.2 m out
)  # fmt: skip
"""About the vertical slew axis, kg·m² (the mast slides along it: I_z stays the same)."""


def test_mast_path_points_by_hand(cases: dict[int, Case]) -> None:
    """slew = atan2(y, x); mast = z − (1.0 m column + 0.5 m offset), the load com at the
    tube frame's height."""
    np.testing.assert_allclose(
        cases[2].path().waypoints, [[0.0, 1.7 - 1.5], [math.pi / 2, 2.5 - 1.5]], atol=1e-9
    )


def test_prismatic_mast_cylinder_carries_weight_plus_inertia(runs: dict[int, Result]) -> None:
    """A vertical slide: F = m (g + z̈), whatever the slew does (its centripetal and Coriolis
    forces are horizontal); the cylinder lies along the slide, L = 1.1 m + q, dL/dq = 1."""
    run = runs[2]
    q, qd, qdd = (x[:, 1] for x in (run.trajectory.q, run.trajectory.qd, run.trajectory.qdd))
    assert np.ptp(run.trajectory.q[:, 0]) > 1.0  # the slew does turn meanwhile
    force = MAST_MOVING_MASS * (G + qdd)
    np.testing.assert_allclose(run.dynamics.drive[:, 1], force, rtol=1e-9)
    np.testing.assert_allclose(run.dynamics.drive_static[:, 1], MAST_MOVING_MASS * G, rtol=1e-9)
    cylinder = run.actuators["mast_cylinder"]
    np.testing.assert_allclose(cylinder.length, 1.1 + q, rtol=1e-12)
    np.testing.assert_allclose(cylinder.lever, 1.0, rtol=1e-12)
    np.testing.assert_allclose(cylinder.force, force, rtol=1e-9)
    np.testing.assert_allclose(cylinder.force_static, MAST_MOVING_MASS * G, rtol=1e-9)
    piston = math.pi * MAST_BORE**2 / 4
    np.testing.assert_allclose(cylinder.pressure, force / (MAST_ETA_M * piston), rtol=1e-9)
    assert np.all(qd >= -1e-12)  # the mast only rises: the piston side takes the flow
    np.testing.assert_allclose(cylinder.flow, piston * qd / MAST_ETA_V, rtol=1e-9, atol=1e-15)


def test_slew_about_a_vertical_axis_needs_inertia_torque_only(runs: dict[int, Result]) -> None:
    """τ_slew = I_z s̈ and no gravity torque: its static pressure is zero throughout."""
    run = runs[2]
    np.testing.assert_allclose(
        run.dynamics.drive[:, 0], SLEW_INERTIA * run.trajectory.qdd[:, 0], rtol=1e-9, atol=1e-6
    )
    np.testing.assert_allclose(run.dynamics.drive_static[:, 0], 0.0, atol=1e-6)
    np.testing.assert_allclose(run.actuators["slew_motor"].pressure_static, 0.0, atol=1e-2)


# --- 3, 5 and 6 joints against the reference model ----------------------------------------


@pytest.mark.parametrize("n", [3, 5, 6])
def test_joint_forces_match_the_reference_rnea(runs: dict[int, Result], n: int) -> None:
    run, hand = runs[n], _hand(n)
    traj = run.trajectory
    for i in _samples(run):
        expected = hand.tau(traj.q[i], traj.qd[i], traj.qdd[i])
        np.testing.assert_allclose(run.dynamics.drive[i], expected, rtol=1e-9, atol=1e-6)
        static = hand.tau_static(traj.q[i])
        np.testing.assert_allclose(run.dynamics.drive_static[i], static, rtol=1e-9, atol=1e-6)
        # Gravity alone is the potential energy's gradient.
        gradient = hand.potential_gradient(traj.q[i])
        np.testing.assert_allclose(run.dynamics.drive_static[i], gradient, rtol=1e-6, atol=1e-3)


@pytest.mark.parametrize("n", [3, 5, 6])
def test_cylinders_and_motors_match_the_hand_formulas(runs: dict[int, Result], n: int) -> None:
    run, hand = runs[n], _hand(n)
    traj = run.trajectory
    kinds = {a["name"]: a["type"] for a in hand.machine["actuators"]}
    for name, demand in run.actuators.items():
        k = hand.names.index(demand.joint)
        for i in _samples(run):
            q, rate = traj.q[i], traj.qd[i, k]
            drive, static = run.dynamics.drive[i, k], run.dynamics.drive_static[i, k]
            if kinds[name] == "motor":
                assert demand.pressure[i] == pytest.approx(hand.motor_pressure(name, drive))
                assert demand.pressure_static[i] == pytest.approx(hand.motor_pressure(name, static))
                assert demand.flow[i] == pytest.approx(hand.motor_flow(name, rate), abs=1e-12)
                continue
            lever = hand.cylinder_lever(name, q)
            assert demand.length[i] == pytest.approx(hand.cylinder_length(name, q), rel=1e-12)
            assert demand.lever[i] == pytest.approx(lever, rel=1e-7)
            assert demand.force[i] == pytest.approx(drive / lever, rel=1e-7)
            assert demand.force_static[i] == pytest.approx(static / lever, rel=1e-7)
            assert demand.pressure[i] == pytest.approx(
                hand.cylinder_pressure(name, drive / lever), rel=1e-7
            )
            assert demand.pressure_static[i] == pytest.approx(
                hand.cylinder_pressure(name, static / lever), rel=1e-7
            )
            assert demand.flow[i] == pytest.approx(
                hand.cylinder_flow(name, lever * rate), rel=1e-7, abs=1e-12
            )


def test_pumps_of_the_five_joint_crane_by_hand(runs: dict[int, Result]) -> None:
    """main_pump: Σ flows, max pressure + 15 bar margin, p Q / 0.85; slew_pump sized by
    displacement × speed × η_v = 18 cm³ · 1500/60 rev/s · 0.95 = 25.65 L/min."""
    run = runs[5]
    fed = ["lift_cylinder", "jib_cylinder", "tilt_cylinder", "rotator_motor"]
    flows = np.sum([run.actuators[a].flow for a in fed], axis=0)
    pressure = np.max([run.actuators[a].pressure for a in fed], axis=0) + 15e5
    main = run.pumps["main_pump"]
    np.testing.assert_allclose(main.flow, flows, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(main.pressure, pressure, rtol=1e-12)
    np.testing.assert_allclose(main.power, pressure * flows / 0.85, rtol=1e-12, atol=1e-9)
    slew_max = 18e-6 * 1500 / 60 * 0.95
    ratio = run.limit("pump_flow", "slew_pump").ratio
    np.testing.assert_allclose(ratio, run.actuators["slew_motor"].flow / slew_max, rtol=1e-12)
    assert 0.0 < np.max(ratio) < 1.0


# --- path points of the larger machines ----------------------------------------------------


def test_three_joint_ik_is_the_closed_form_knuckle_down_solution(cases: dict[int, Case]) -> None:
    """slew = atan2(y, x); in the arm's plane a two-link arm of 3.0 m and 2.5 m from the boom
    pivot (0.2 m out, 1.5 m up), jib ≤ 0 (ik.branch)."""
    waypoints = cases[3].path().waypoints
    for (x, y, z), q in zip(
        [(4.0, -1.5, 0.5), (3.0, 1.0, 3.0), (1.5, 3.5, 1.5)], waypoints, strict=True
    ):
        r, h = math.hypot(x, y) - 0.2, z - 1.5
        jib = -math.acos((r * r + h * h - 3.0**2 - 2.5**2) / (2 * 3.0 * 2.5))
        boom = math.atan2(h, r) - math.atan2(2.5 * math.sin(jib), 3.0 + 2.5 * math.cos(jib))
        assert q == pytest.approx([math.atan2(y, x), boom, jib], abs=1e-8)


def test_five_joint_path_points_give_position_yaw_and_pitch(cases: dict[int, Case]) -> None:
    """The solved poses, placed by the reference chain: the first point as its joints, the
    others at their position, yaw and pitch."""
    case, hand = cases[5], _hand(5)
    task = read(FILES[5][1])
    waypoints = case.path().waypoints
    first = task["path"][0]["joints"]
    np.testing.assert_allclose(waypoints[0], [si(first[j]) for j in hand.names], atol=1e-15)
    for point, q in zip(task["path"][1:], waypoints[1:], strict=True):
        position, yaw, pitch = hand.load_pose(q)
        np.testing.assert_allclose(position, si(point["position"]), atol=1e-9)
        assert yaw == pytest.approx(si(point["yaw"]), abs=1e-9)
        assert pitch == pytest.approx(si(point["pitch"]), abs=1e-9)
        limits = [si(j["limits"]) for j in hand.machine["dh"]["joints"]]
        assert all(lo <= v <= hi for v, (lo, hi) in zip(q, limits, strict=True))


def test_six_joint_joint_space_points_are_taken_as_given(cases: dict[int, Case]) -> None:
    hand = _hand(6)
    points = read(FILES[6][1])["path"]
    expected = [[si(p["joints"][j]) for j in hand.names] for p in points]
    np.testing.assert_allclose(cases[6].path().waypoints, expected, rtol=1e-15, atol=1e-15)
    assert cases[6].plant.independent_kinds[1] == "prismatic"


def test_six_joint_verdicts_at_both_durations(cases: dict[int, Case]) -> None:
    """At 6 s the main pump cannot keep up; at 12 s everything holds (the shortest duration
    lies between them)."""
    fast, slow = api.check(cases[6], 6.0), api.check(cases[6], 12.0)
    assert not fast.verdict.feasible
    assert ("pump_flow", "main_pump") in {(v.limit, v.component) for v in fast.verdict.violations}
    assert slow.verdict.feasible
    # Found from either run's samples: the same duration to well within its 0.01 s display.
    assert fast.verdict.shortest_duration_s == pytest.approx(
        slow.verdict.shortest_duration_s, rel=1e-4
    )
    assert 6.0 < slow.verdict.shortest_duration_s < 12.0


# --- the DH table's d and theta are not silently dropped -----------------------------------


def _last_frame_at_zero(machine: dict) -> tuple[np.ndarray, float]:
    """The last link's origin (3,) and yaw (rad) with every joint at zero."""
    plant = build_plant(machine_from_dict(machine, "m.yaml"), "m.yaml")
    position, angles = load_poses(plant.loaded_model(None), np.zeros((1, plant.chain.nq)))
    return position[0], float(angles[0, 0])


def test_a_prismatic_joints_d_is_added_to_its_variable() -> None:
    """The schema documents ``d`` as "for a prismatic joint: added to its variable"; as in
    DH, the joint slides by d + q + offset there: a ``d`` given must not vanish silently."""
    machine = read("mast_2dof.yaml")
    assert _last_frame_at_zero(machine)[0][2] == pytest.approx(1.5)  # 1.0 m + 0.5 m offset
    machine["dh"]["joints"][1]["d"] = "0.7 m"
    position, _ = _last_frame_at_zero(machine)
    assert position[2] == pytest.approx(1.5 + 0.7), "d of a prismatic joint was ignored"


def test_a_revolute_joints_theta_is_added_to_its_variable() -> None:
    """Likewise ``theta`` of a revolute joint ("for a revolute joint: added to its
    variable"): the slew of the three-joint crane given theta = 90 deg points the arm along
    y at q = 0."""
    machine = read("crane_3dof.yaml")
    assert _last_frame_at_zero(machine)[1] == pytest.approx(0.0, abs=1e-12)
    machine["dh"]["joints"][0]["theta"] = "90 deg"
    _, yaw = _last_frame_at_zero(machine)
    assert yaw == pytest.approx(math.pi / 2), "theta of a revolute joint was ignored"


# --- the most joints a machine may have ----------------------------------------------------


def _chain_of(n: int) -> tuple[dict, dict]:
    """n revolute joints, every second one twisted 90 deg, each turned by a motor with its
    own relief (no pumps), and a task through two joint-space points."""
    joints = [
        {
            "name": f"j{k}",
            "a": "0.5 m" if k else "0 m",
            "alpha": "90 deg" if k % 2 else "0 deg",
            "d": "0.3 m",
            "limits": ["-170 deg", "170 deg"],
            "body": {
                "name": f"b{k}",
                "mass": "20 kg",
                "com": ["0.25 m", "0 m", "0 m"],
                "box": ["0.5 m", "0.1 m", "0.1 m"],
            },
        }
        for k in range(n)
    ]
    motors = [
        {
            "name": f"m{k}",
            "type": "motor",
            "joint": f"j{k}",
            "displacement": "20 cm3/rev",
            "gear_ratio": 50,
            "relief_pressure": "200 bar",
        }
        for k in range(n)
    ]
    task = {
        "path": [
            {"name": "A", "joints": {f"j{k}": "0 deg" for k in range(n)}},
            {"name": "B", "joints": {f"j{k}": f"{10 * (k + 1)} deg" for k in range(n)}},
        ],
        "timing": {"times": ["0 s", "3 s"]},
    }
    return {"dh": {"convention": "modified", "joints": joints}, "actuators": motors}, task


def _case_of(machine: dict, task: dict) -> Case:
    return case_from_specs(machine_from_dict(machine, "m.yaml"), task_from_dict(task, "t.yaml"))


def test_eight_independent_joints_run_and_match_the_reference() -> None:
    machine, task = _chain_of(8)
    run = api.check(_case_of(machine, task), 3.0)
    assert run.dynamics.drive.shape == (len(run.t), 8)
    hand = HandMachine(machine, None)
    traj = run.trajectory
    for i in _samples(run, 5):
        expected = hand.tau(traj.q[i], traj.qd[i], traj.qdd[i])
        np.testing.assert_allclose(run.dynamics.drive[i], expected, rtol=1e-9, atol=1e-6)
    assert run.verdict.notes == (
        "the machine has no pumps: pump flow, pressure and power were not checked",
    )


def test_nine_independent_joints_are_refused() -> None:
    machine, task = _chain_of(9)
    with pytest.raises(InputError) as caught:
        _case_of(machine, task)
    assert caught.value.field == "dh.joints"
    assert "9 independent joints" in caught.value.problem and "1 to 8" in caught.value.problem


def test_a_motor_cannot_drive_a_telescope() -> None:
    machine = read("mast_2dof.yaml")
    machine["actuators"][1] = {
        "name": "mast_motor", "type": "motor", "joint": "mast",
        "displacement": "20 cm3/rev", "gear_ratio": 10,
    }  # fmt: skip
    machine["pumps"][0]["feeds"] = ["slew_motor", "mast_motor"]
    with pytest.raises(InputError) as caught:
        build_plant(machine_from_dict(machine, "m.yaml"), "m.yaml")
    assert caught.value.field == "actuators[1].joint"
    assert "slides" in caught.value.problem
