"""Inverse dynamics against closed forms, an independent RNEA and energy conservation."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pinocchio as pin
import pytest
import quantities as u
import reference_rnea as ref
from scipy.integrate import trapezoid

from hydrotraj.case import Case
from hydrotraj.files.build import build_plant
from hydrotraj.files.schema import InertiaSpec, MachineSpec, MassSpec, machine_from_dict
from hydrotraj.motion.path import JointPath
from hydrotraj.motion.timelaw import UniformTimeLaw
from hydrotraj.motion.trajectory import Trajectory, sample, sample_times
from hydrotraj.physics.dynamics import DynamicsResult, inverse_dynamics
from hydrotraj.plant.params import LoadParams
from hydrotraj.plant.plant import Plant

G = 9.81
TINY_MASS = 1e-9
TINY_BOX = [1e-3, 1e-3, 1e-3]
NO_LOAD = LoadParams(mass_kg=0.0, box_m=(1.0, 1.0, 1.0), name="nothing")
"""A load of no mass: attached, it adds no body, so the loaded model is the bare machine."""


# --- helpers -------------------------------------------------------------------------------


def _spec(
    joints: list[dict[str, Any]], convention: str = "modified", gravity: Any = G
) -> MachineSpec:
    """A DH machine of these joints (written with their units); gravity in m/s² (a magnitude or
    a vector)."""
    data = {
        "name": "test",
        "gravity": u.m_s2(gravity),
        "dh": {"convention": convention, "joints": joints},
    }
    return machine_from_dict(data, "<test>")


def _plant(joints: list[dict[str, Any]], convention: str = "modified", gravity: Any = G) -> Plant:
    return build_plant(_spec(joints, convention, gravity), "<test>")


def _load(mass: float, com: Any, box: Any) -> LoadParams:
    return LoadParams(mass_kg=mass, com_m=tuple(com), box_m=tuple(box))


def _random_states(
    rng: np.random.Generator,
    n: int,
    nq: int,
    span: float = math.pi,
    rate: float = 1.5,
    accel: float = 3.0,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    q = rng.uniform(-span, span, (n, nq))
    qd = rng.normal(0.0, rate, (n, nq))
    qdd = rng.normal(0.0, accel, (n, nq))
    return q, qd, qdd


def _box_izz(mass: float, box: Any) -> float:
    a, b, _ = box
    return mass * (a * a + b * b) / 12.0


def _assert_close_scaled(actual: np.ndarray, expected: np.ndarray, rtol: float) -> None:
    """Element-wise agreement to ``rtol`` of the largest magnitude (near-zero entries safe)."""
    scale = float(np.max(np.abs(expected)))
    np.testing.assert_allclose(actual, expected, rtol=rtol, atol=rtol * scale)


def test_a_load_of_no_mass_leaves_the_bare_machine() -> None:
    body = {"name": "arm", "mass": u.kg(3.0), "box": u.m(TINY_BOX)}
    plant = _plant([{"name": "j", "a": u.m(1.0), "body": body}])
    loaded = plant.loaded_model(NO_LOAD)
    assert loaded.model.nbodies == plant.chain.model.nbodies
    masses = [loaded.model.inertias[i].mass for i in range(loaded.model.njoints)]
    assert sum(masses) == pytest.approx(3.0, rel=1e-15)


# --- 1. point mass on a (nearly) massless link ----------------------------------------------


@pytest.mark.parametrize(("mass", "arm"), [(1.0, 1.0), (800.0, 2.5), (35.0, 0.4)])
def test_point_mass_on_massless_link_modified_dh(mass: float, arm: float) -> None:
    # One revolute joint whose fixed placement is Rx(90 deg): the joint axis is -y of the base,
    # horizontal, and the link's x axis is (cos q, 0, sin q), so a mass at x = l in the link
    # frame is at height l sin q: V = m g l sin q, tau = dV/dq + (m l² + Izz) qdd.
    plant = _plant(
        [
            {
                "name": "j",
                "alpha": "90 deg",
                "body": {"name": "arm", "mass": u.kg(TINY_MASS), "box": u.m(TINY_BOX)},
            }
        ]
    )
    load_box = [0.02, 0.01, 0.03]
    load = _load(mass, (arm, 0, 0), load_box)
    rng = np.random.default_rng(1)
    q, qd, qdd = _random_states(rng, 64, 1)
    result = inverse_dynamics(plant, load, q, qd, qdd, wrenches=True)

    izz = _box_izz(mass, load_box) + _box_izz(TINY_MASS, TINY_BOX)
    expected = mass * G * arm * np.cos(q) + (mass * arm**2 + izz) * qdd
    np.testing.assert_allclose(result.tau, expected, rtol=1e-10, atol=1e-10 * mass * G * arm)
    np.testing.assert_allclose(
        result.tau_static, mass * G * arm * np.cos(q), rtol=1e-10, atol=1e-10 * mass * G * arm
    )
    np.testing.assert_allclose(result.drive, result.tau, rtol=0, atol=0)

    # Wrench at the joint, in the link frame: gravity there is (-g sin q, -g cos q, 0) and the
    # com accelerates by (-l qd², l qdd, 0), so f = m (a - g); n = l f_y z + Izz qdd z.
    assert result.wrenches is not None
    f = result.wrenches[:, 0, :3]
    n = result.wrenches[:, 0, 3:]
    fx = mass * (-arm * qd[:, 0] ** 2 + G * np.sin(q[:, 0]))
    fy = mass * (arm * qdd[:, 0] + G * np.cos(q[:, 0]))
    scale = mass * (G + arm * 20)
    np.testing.assert_allclose(f[:, 0], fx, rtol=1e-9, atol=1e-9 * scale)
    np.testing.assert_allclose(f[:, 1], fy, rtol=1e-9, atol=1e-9 * scale)
    np.testing.assert_allclose(f[:, 2], 0.0, atol=1e-9 * scale)
    np.testing.assert_allclose(n[:, :2], 0.0, atol=1e-9 * scale * arm)
    np.testing.assert_allclose(n[:, 2], expected[:, 0], rtol=1e-9, atol=1e-9 * scale * arm)


def test_point_mass_standard_dh_with_gravity_vector() -> None:
    # Standard DH: the joint turns about the base z axis; gravity along -y of the base (a full
    # vector). The link frame sits at Tx(l) after the joint, and a load at its origin is at
    # (l cos q, l sin q, 0): V = m g l sin q again.
    mass, arm = 12.0, 1.7
    body = {"name": "arm", "mass": u.kg(TINY_MASS), "box": u.m(TINY_BOX)}
    plant = _plant(
        [{"name": "j", "a": u.m(arm), "body": body}],
        convention="standard",
        gravity=[0.0, -G, 0.0],
    )
    load = _load(mass, (0, 0, 0), TINY_BOX)
    rng = np.random.default_rng(2)
    q, qd, qdd = _random_states(rng, 32, 1)
    result = inverse_dynamics(plant, load, q, qd, qdd, wrenches=False)
    # The tiny link body sits at the link-frame origin too, at distance l from the axis.
    m_all = mass + TINY_MASS
    izz = _box_izz(mass, TINY_BOX) + _box_izz(TINY_MASS, TINY_BOX)
    expected = m_all * G * arm * np.cos(q) + (m_all * arm**2 + izz) * qdd
    np.testing.assert_allclose(result.tau, expected, rtol=1e-10, atol=1e-10 * mass * G * arm)
    assert result.wrenches is None


# --- 2. two-link planar arm: the textbook closed form ---------------------------------------


def _two_link_closed_form(
    p: dict[str, Any], q: np.ndarray, qd: np.ndarray, qdd: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Spong's planar two-link arm, gravity -g along the in-plane vertical, angles from it."""
    m1, m2, l1, lc1, lc2, i1, i2 = (p[k] for k in ("m1", "m2", "l1", "lc1", "lc2", "i1", "i2"))
    q1, q2 = q[:, 0], q[:, 1]
    qd1, qd2 = qd[:, 0], qd[:, 1]
    qdd1, qdd2 = qdd[:, 0], qdd[:, 1]
    c2 = np.cos(q2)
    m11 = m1 * lc1**2 + m2 * (l1**2 + lc2**2 + 2 * l1 * lc2 * c2) + i1 + i2
    m12 = m2 * (lc2**2 + l1 * lc2 * c2) + i2
    m22 = m2 * lc2**2 + i2
    h = -m2 * l1 * lc2 * np.sin(q2)
    g1 = (m1 * lc1 + m2 * l1) * G * np.cos(q1) + m2 * lc2 * G * np.cos(q1 + q2)
    g2 = m2 * lc2 * G * np.cos(q1 + q2)
    tau1 = m11 * qdd1 + m12 * qdd2 + h * (2 * qd1 * qd2 + qd2**2) + g1
    tau2 = m12 * qdd1 + m22 * qdd2 - h * qd1**2 + g2
    return np.column_stack([tau1, tau2]), np.column_stack([g1, g2])


def _random_arm(rng: np.random.Generator) -> dict[str, Any]:
    l1 = rng.uniform(0.5, 3.0)
    boxes = [rng.uniform(0.05, 1.0, 3) for _ in range(2)]
    p = {
        "m1": rng.uniform(1.0, 500.0),
        "m2": rng.uniform(1.0, 500.0),
        "l1": l1,
        "lc1": rng.uniform(-0.2, 1.0) * l1,
        "lc2": rng.uniform(-0.5, 2.0),
        "box1": boxes[0],
        "box2": boxes[1],
    }
    p["i1"] = _box_izz(p["m1"], boxes[0])
    p["i2"] = _box_izz(p["m2"], boxes[1])
    return p


def _two_link_plant(p: dict[str, Any], convention: str) -> Plant:
    if convention == "modified":
        # Rx(90 deg) first: both joint axes are -y of the base, the arm moves in x-z.
        rows: list[dict[str, Any]] = [
            {"name": "j1", "alpha": u.rad(math.pi / 2), "com": [p["lc1"], 0, 0]},
            {"name": "j2", "a": u.m(p["l1"]), "com": [p["lc2"], 0, 0]},
        ]
        gravity: Any = G
    else:
        # Standard: axes along base z, link frame k at the end of link k; gravity along -y.
        rows = [
            {"name": "j1", "a": u.m(p["l1"]), "com": [p["lc1"] - p["l1"], 0, 0]},
            {"name": "j2", "a": u.m(1.0), "com": [p["lc2"] - 1.0, 0, 0]},
        ]
        gravity = [0.0, -G, 0.0]
    joints = []
    for k, row in enumerate(rows, start=1):
        com = row.pop("com")
        row["body"] = {
            "name": f"link{k}",
            "mass": u.kg(p[f"m{k}"]),
            "com": u.m(com),
            "box": u.m(p[f"box{k}"]),
        }
        joints.append(row)
    return _plant(joints, convention, gravity)


@pytest.mark.parametrize("convention", ["modified", "standard"])
def test_two_link_planar_arm_matches_textbook(convention: str) -> None:
    rng = np.random.default_rng(3 if convention == "modified" else 4)
    for _ in range(6):
        p = _random_arm(rng)
        plant = _two_link_plant(p, convention)
        q, qd, qdd = _random_states(rng, 50, 2)
        result = inverse_dynamics(plant, NO_LOAD, q, qd, qdd, wrenches=True)
        tau, gravity = _two_link_closed_form(p, q, qd, qdd)
        _assert_close_scaled(result.tau, tau, 1e-10)
        _assert_close_scaled(result.tau_static, gravity, 1e-10)
        # The moment about the joint axis is the joint torque.
        assert result.wrenches is not None
        _assert_close_scaled(result.wrenches[..., 5], tau, 1e-10)


# --- 3. an independent RNEA on the example crane --------------------------------------------


@pytest.fixture(scope="module")
def crane(example_case: Case, example_machine_spec: MachineSpec) -> dict[str, Any]:
    """Example plant, its spec, its load, the example case and the loaded model."""
    return {
        "spec": example_machine_spec,
        "case": example_case,
        "plant": example_case.plant,
        "load": example_case.params.load,
        "loaded": example_case.plant.loaded_model(example_case.params.load),
    }


def _inertia_tensor(inertia: InertiaSpec) -> np.ndarray:
    """The file's six components as the symmetric tensor, written out here."""
    return np.array(
        [
            [inertia.ixx, inertia.ixy, inertia.ixz],
            [inertia.ixy, inertia.iyy, inertia.iyz],
            [inertia.ixz, inertia.iyz, inertia.izz],
        ]
    )


def _body_tuple(body: MassSpec) -> tuple[float, np.ndarray, np.ndarray]:
    if body.box:
        inertia = ref.box_inertia(body.mass, body.box)
    else:
        assert body.inertia is not None
        inertia = _inertia_tensor(body.inertia)
    return body.mass, np.asarray(body.com, dtype=float), inertia


def _load_tuple(load: LoadParams) -> tuple[float, np.ndarray, np.ndarray]:
    assert load.box_m is not None
    return (
        load.mass_kg,
        np.asarray(load.com_m, dtype=float),
        ref.box_inertia(load.mass_kg, load.box_m),
    )


def _reference_chain(
    spec: MachineSpec, load: LoadParams | None = None, load_joint: int | None = None
) -> ref.Chain:
    assert spec.dh is not None
    rows = []
    for k, joint in enumerate(spec.dh.joints):
        bodies = [_body_tuple(joint.body)]
        if load is not None and k == load_joint:
            bodies.append(_load_tuple(load))
        rows.append(
            {
                "type": joint.type,
                "a": joint.a,
                "alpha": joint.alpha,
                "d": joint.d,
                "theta": joint.theta,
                "offset": joint.offset,
                "bodies": bodies,
            }
        )
    return ref.chain_from_dh(spec.dh.convention, rows, spec.gravity_vector())


def _crane_reference(crane: dict[str, Any]) -> ref.Chain:
    assert crane["spec"].dh is not None
    names = [j.body.name for j in crane["spec"].dh.joints]
    return _reference_chain(crane["spec"], crane["load"], names.index(crane["plant"].load_link))


def test_reference_rnea_matches_example_crane_on_random_states(crane: dict[str, Any]) -> None:
    rng = np.random.default_rng(5)
    q, qd, qdd = _random_states(rng, 40, 5)
    result = inverse_dynamics(crane["plant"], crane["load"], q, qd, qdd, wrenches=True)
    chain = _crane_reference(crane)
    tau, wrenches = ref.rnea_batch(chain, q, qd, qdd)
    assert result.wrenches is not None
    _assert_close_scaled(result.tau, tau, 1e-9)
    _assert_close_scaled(result.wrenches[..., :3], wrenches[..., :3], 1e-9)
    _assert_close_scaled(result.wrenches[..., 3:], wrenches[..., 3:], 1e-9)
    static, _ = ref.rnea_batch(chain, q, np.zeros_like(q), np.zeros_like(q))
    _assert_close_scaled(result.tau_static, static, 1e-9)
    np.testing.assert_allclose(result.drive, result.tau @ crane["plant"].coupling.G, rtol=1e-12)


def test_reference_rnea_matches_example_crane_on_coupled_states(crane: dict[str, Any]) -> None:
    plant = crane["plant"]
    coupling = plant.coupling
    rng = np.random.default_rng(6)
    lo, hi = plant.independent_limits.T
    lo, hi = np.where(np.isfinite(lo), lo, -math.pi), np.where(np.isfinite(hi), hi, math.pi)
    q_ind = rng.uniform(lo, hi, (30, 4))
    qd_ind, qdd_ind = rng.normal(0, 0.5, (30, 4)), rng.normal(0, 1.0, (30, 4))
    q, qd, qdd = coupling.full(q_ind), coupling.full_rate(qd_ind), coupling.full_rate(qdd_ind)
    result = inverse_dynamics(plant, crane["load"], q, qd, qdd, wrenches=True)
    tau, wrenches = ref.rnea_batch(_crane_reference(crane), q, qd, qdd)
    assert result.wrenches is not None
    _assert_close_scaled(result.tau, tau, 1e-9)
    _assert_close_scaled(result.wrenches, wrenches, 1e-9)
    # The pantograph: level = -(boom + jib), so the boom drive carries tau_boom - tau_level.
    expected_drive = np.column_stack(
        [tau[:, 0], tau[:, 1] - tau[:, 3], tau[:, 2] - tau[:, 3], tau[:, 4]]
    )
    _assert_close_scaled(result.drive, expected_drive, 1e-9)


def test_reference_rnea_matches_mixed_standard_chain() -> None:
    # A standard-DH chain with prismatic joints, offsets and off-diagonal inertias.
    joints: list[dict[str, Any]] = [
        {"name": "j1", "d": u.m(0.7), "alpha": u.rad(0.4), "a": u.m(0.2), "offset": u.rad(0.3)},
        {"name": "j2", "type": "prismatic", "theta": u.rad(0.5), "a": u.m(0.1),
         "alpha": u.rad(-1.1), "offset": u.m(0.2)},
        {"name": "j3", "a": u.m(1.2), "alpha": u.rad(1.3), "d": u.m(-0.3)},
        {"name": "j4", "type": "prismatic", "theta": u.rad(-0.8), "alpha": u.rad(0.6)},
    ]  # fmt: skip
    components = {"ixx": 2.0, "iyy": 2.5, "izz": 3.0, "ixy": 0.3, "ixz": -0.2, "iyz": 0.1}
    inertia = {key: u.kg_m2(value) for key, value in components.items()}
    for k, joint in enumerate(joints):
        joint["body"] = {
            "name": f"b{k}",
            "mass": u.kg(10.0 + 5 * k),
            "com": u.m([0.1 * k, -0.2, 0.3]),
            "inertia": inertia,
        }
    for convention in ("standard", "modified"):
        spec = _spec(joints, convention, gravity=[1.0, -2.0, -9.0])
        plant = build_plant(spec, "<test>")
        assert plant.load_link == "b3"
        load = _load(40.0, (0.2, 0.1, -0.3), (0.3, 0.4, 0.5))
        chain = _reference_chain(spec, load, 3)
        rng = np.random.default_rng(7)
        q, qd, qdd = _random_states(rng, 30, 4)
        result = inverse_dynamics(plant, load, q, qd, qdd, wrenches=True)
        tau, wrenches = ref.rnea_batch(chain, q, qd, qdd)
        assert result.wrenches is not None
        _assert_close_scaled(result.tau, tau, 1e-9)
        _assert_close_scaled(result.wrenches, wrenches, 1e-9)


# --- 4./5. the example trajectory: energy balance and time scaling ---------------------------


@pytest.fixture(scope="module")
def waypoints(crane: dict[str, Any]) -> np.ndarray:
    return crane["case"].path().waypoints


def _run(
    crane: dict[str, Any],
    waypoints: np.ndarray,
    duration: float,
    profile: str,
    rate: float = 2000.0,
    t: np.ndarray | None = None,
) -> tuple[Trajectory, np.ndarray, np.ndarray, DynamicsResult]:
    plant = crane["plant"]
    coupling = plant.coupling
    path = JointPath(np.asarray(crane["case"].task.fractions), waypoints, profile)
    traj = sample(path, UniformTimeLaw(duration), rate, t)
    q = coupling.full(traj.q)
    qd, qdd = coupling.full_rate(traj.qd), coupling.full_rate(traj.qdd)
    result = inverse_dynamics(plant, crane["load"], q, qd, qdd, wrenches=False)
    return traj, q, qd, result


@pytest.mark.parametrize(
    ("duration", "profile"),
    [(6.0, "cubic-via"), (10.0, "cubic-via"), (6.0, "quintic"), (10.0, "quintic")],
)
def test_rest_to_rest_work_equals_potential_energy_rise(
    crane: dict[str, Any], waypoints: np.ndarray, duration: float, profile: str
) -> None:
    traj, q, qd, result = _run(crane, waypoints, duration, profile)
    assert np.allclose(traj.qd[[0, -1]], 0.0)

    chain = _crane_reference(crane)
    rise = ref.potential_energy(chain, q[-1]) - ref.potential_energy(chain, q[0])
    # Same rise from Pinocchio's centre of mass of the loaded model (total mass × g × Δz).
    model = crane["loaded"].model
    data = model.createData()
    com = [pin.centerOfMass(model, data, qi).copy() for qi in (q[0], q[-1])]
    mass = sum(model.inertias[i].mass for i in range(model.njoints))
    np.testing.assert_allclose(mass * G * (com[1][2] - com[0][2]), rise, rtol=1e-12)
    assert rise > 1e4  # the pallet goes up 1.8 m: a meaningful reference

    work_drives = trapezoid(np.sum(result.drive * traj.qd, axis=1), traj.t)
    work_joints = trapezoid(np.sum(result.tau * qd, axis=1), traj.t)
    assert work_drives == pytest.approx(rise, rel=1e-6)
    assert work_joints == pytest.approx(rise, rel=1e-6)
    # The static part alone does the same work along any path (it is the gradient of V).
    work_static = trapezoid(np.sum(result.drive_static * traj.qd, axis=1), traj.t)
    assert work_static == pytest.approx(rise, rel=1e-6)


@pytest.mark.parametrize("profile", ["cubic-via", "quintic", "trapezoidal"])
def test_static_part_independent_of_duration_and_dynamic_part_scales(
    crane: dict[str, Any], waypoints: np.ndarray, profile: str
) -> None:
    fractions = np.asarray(crane["case"].task.fractions)
    t_short = sample_times(fractions * 6.0, 200.0)
    traj1, q1, _, r1 = _run(crane, waypoints, 6.0, profile, t=t_short)
    traj2, q2, _, r2 = _run(crane, waypoints, 12.0, profile, t=2.0 * t_short)
    np.testing.assert_allclose(q2, q1, rtol=0, atol=1e-12)
    np.testing.assert_allclose(traj2.qd, traj1.qd / 2.0, rtol=1e-9, atol=1e-12)

    scale = float(np.max(np.abs(r1.drive_static)))
    np.testing.assert_allclose(r2.drive_static, r1.drive_static, rtol=0, atol=1e-10 * scale)
    np.testing.assert_allclose(r2.tau_static, r1.tau_static, rtol=0, atol=1e-10 * scale)
    dynamic1 = r1.drive - r1.drive_static
    dynamic2 = r2.drive - r2.drive_static
    assert np.max(np.abs(dynamic1)) > 1e-3 * scale  # the motion is not quasi-static
    np.testing.assert_allclose(dynamic2, dynamic1 / 4.0, rtol=0, atol=1e-9 * scale)

    # And the static part is the gravity torque of the independent RNEA.
    static, _ = ref.rnea_batch(_crane_reference(crane), q1[::50], 0 * q1[::50], 0 * q1[::50])
    _assert_close_scaled(r1.tau_static[::50], static, 1e-9)
