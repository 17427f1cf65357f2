"""The Pinocchio model: DH (modified and standard) vs a hand-written URDF vs numpy references.

The references here are independent of hydrotraj: homogeneous transforms written out in numpy,
a hand-written URDF of the example crane, the potential energy differentiated by complex
step, and a small world-frame recursive Newton-Euler.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin
import pytest
import quantities as u

from hydrotraj.case import Case
from hydrotraj.files.build import build_plant, load_plant
from hydrotraj.files.schema import MachineSpec
from hydrotraj.files.urdf import read_urdf
from hydrotraj.plant.chain import Chain, LoadedModel, attach_load, chain_from_model
from hydrotraj.plant.params import LoadParams
from hydrotraj.plant.plant import Plant

DATA = Path(__file__).parents[1] / "data"
G = 9.81
GRAVITY = np.array([0.0, 0.0, -G])
HALF_PI = math.pi / 2

# The example crane, typed in from machine.yaml.
# Modified DH rows: (alpha_{i-1}, a_{i-1}, d_i); theta_i = q_i (no offsets).
MODIFIED_ROWS = [(0.0, 0.0, 2.0), (HALF_PI, 0.3, 0.0), (0.0, 3.5, 0.0), (0.0, 3.0, 0.0),
                 (HALF_PI, 0.0, 0.6)]  # fmt: skip
# Bodies in their modified-DH link frames: (name, mass, com, box edges along x, y, z).
BODIES = [
    ("column", 350.0, (0.1, 0.0, -1.0), (0.5, 0.5, 2.0)),
    ("boom", 400.0, (1.75, 0.1, 0.0), (3.5, 0.35, 0.3)),
    ("jib", 250.0, (1.5, 0.0, 0.0), (3.0, 0.3, 0.25)),
    ("level_link", 60.0, (0.0, -0.3, 0.0), (0.15, 0.6, 0.15)),
    ("rotator", 100.0, (0.0, 0.0, 0.3), (0.3, 0.3, 0.6)),
]
BODY_NAMES = [b[0] for b in BODIES]

# The same crane as a standard-DH table, derived by hand. Standard link frame i is modified
# link frame i followed by Tx(a_i) Rx(alpha_i) (a_i, alpha_i from the next modified row), so
# rows are (d_i, a_i, alpha_i) and each body moves into that frame:
#   com_std = Rx(alpha_i)^T (com_mod - (a_i, 0, 0)); Rx(90 deg) maps box (a, b, c) to (a, c, b).
STANDARD_ROWS = [(2.0, 0.3, HALF_PI), (0.0, 3.5, 0.0), (0.0, 3.0, 0.0), (0.0, 0.0, HALF_PI),
                 (0.6, 0.0, 0.0)]  # fmt: skip
STANDARD_BODIES = [
    ("column", 350.0, (-0.2, -1.0, 0.0), (0.5, 2.0, 0.5)),
    ("boom", 400.0, (-1.75, 0.1, 0.0), (3.5, 0.35, 0.3)),
    ("jib", 250.0, (-1.5, 0.0, 0.0), (3.0, 0.3, 0.25)),
    ("level_link", 60.0, (0.0, 0.0, 0.3), (0.15, 0.15, 0.6)),
    ("rotator", 100.0, (0.0, 0.0, 0.3), (0.3, 0.3, 0.6)),
]
JOINTS = ["slew", "boom", "jib", "level", "rotator"]


# --- independent references ------------------------------------------------------------------


def _rx(angle: complex) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1]], dtype=complex)


def _rz(angle: complex) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]], dtype=complex)


def _tx(x: float) -> np.ndarray:
    t = np.eye(4, dtype=complex)
    t[0, 3] = x
    return t


def _tz(z: float) -> np.ndarray:
    t = np.eye(4, dtype=complex)
    t[2, 3] = z
    return t


def modified_frames(q: np.ndarray) -> list[np.ndarray]:
    """World transforms (4, 4) of the modified-DH link frames (complex q allowed)."""
    frames, t = [], np.eye(4, dtype=complex)
    for (alpha, a, d), qi in zip(MODIFIED_ROWS, q, strict=True):
        t = t @ _rx(alpha) @ _tx(a) @ _rz(qi) @ _tz(d)
        frames.append(t)
    return frames


def standard_frames(q: np.ndarray) -> list[np.ndarray]:
    """World transforms of the standard-DH link frames: T = Rz(q) Tz(d) Tx(a) Rx(alpha)."""
    frames, t = [], np.eye(4, dtype=complex)
    for (d, a, alpha), qi in zip(STANDARD_ROWS, q, strict=True):
        t = t @ _rz(qi) @ _tz(d) @ _tx(a) @ _rx(alpha)
        frames.append(t)
    return frames


def box(mass: float, edges: tuple[float, float, float]) -> np.ndarray:
    a, b, c = edges
    return mass / 12 * np.diag([b * b + c * c, a * a + c * c, a * a + b * b])


def potential_energy(q: np.ndarray) -> complex:
    """Σ m g z_com over the bodies, from the numpy FK."""
    total = 0.0
    for frame, (_, mass, com, _) in zip(modified_frames(q), BODIES, strict=True):
        total += mass * G * (frame @ np.array([*com, 1.0]))[2]
    return total


def gravity_torque_by_complex_step(q: np.ndarray) -> np.ndarray:
    """dV/dq to machine precision: V(q + i h e_j).imag / h."""
    h = 1e-30
    return np.array([potential_energy(q + 1j * h * e).imag / h for e in np.eye(len(q))])


def newton_euler(q: np.ndarray, v: np.ndarray, a: np.ndarray) -> np.ndarray:
    """Textbook world-frame recursive Newton-Euler for the modified-DH crane (revolute z)."""
    frames = [f.real for f in modified_frames(q)]
    n = len(q)
    omega, alpha = np.zeros(3), np.zeros(3)
    acc_origin, origin = -GRAVITY, np.zeros(3)  # base accelerating upwards replaces gravity
    forces, moments, coms = [], [], []
    for i in range(n):
        rot, p = frames[i][:3, :3], frames[i][:3, 3]
        z = rot[:, 2]
        r = p - origin
        acc_origin = acc_origin + np.cross(alpha, r) + np.cross(omega, np.cross(omega, r))
        alpha = alpha + z * a[i] + np.cross(omega, z * v[i])
        omega = omega + z * v[i]
        _, mass, com, edges = BODIES[i]
        c = rot @ np.array(com)
        acc_com = acc_origin + np.cross(alpha, c) + np.cross(omega, np.cross(omega, c))
        inertia = rot @ box(mass, edges) @ rot.T
        forces.append(mass * acc_com)
        moments.append(inertia @ alpha + np.cross(omega, inertia @ omega))
        coms.append(c)
        origin = p
    tau = np.zeros(n)
    f_next, n_next, p_next = np.zeros(3), np.zeros(3), None
    for i in reversed(range(n)):
        rot, p = frames[i][:3, :3], frames[i][:3, 3]
        moment = moments[i] + n_next + np.cross(coms[i], forces[i])
        if p_next is not None:
            moment += np.cross(p_next - p, f_next)
        f_next, n_next, p_next = forces[i] + f_next, moment, p
        tau[i] = rot[:, 2] @ moment
    return tau


# --- helpers -------------------------------------------------------------------------------


def _placement(chain: Chain, q: np.ndarray, body: str) -> np.ndarray:
    data = chain.model.createData()
    pin.forwardKinematics(chain.model, data, q)
    frame = chain.model.getFrameId(body, pin.FrameType.BODY)
    return pin.updateFramePlacement(chain.model, data, frame).homogeneous


def _rnea(chain: Chain, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> np.ndarray:
    return pin.rnea(chain.model, chain.model.createData(), q, v, a).copy()


def _assert_rel(actual: np.ndarray, expected: np.ndarray, rel: float = 1e-9) -> None:
    scale = max(1.0, float(np.max(np.abs(expected))))
    assert np.max(np.abs(np.asarray(actual) - np.asarray(expected))) <= rel * scale


def _states(count: int = 50, seed: int = 7) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    rng = np.random.default_rng(seed)
    return [
        (rng.uniform(-math.pi, math.pi, 5), rng.uniform(-2, 2, 5), rng.uniform(-3, 3, 5))
        for _ in range(count)
    ]


def _dh_chain(dh: dict[str, Any]) -> Chain:
    """The chain of a DH table as a machine file writes it (no actuators: kinematics only)."""
    spec = MachineSpec.model_validate({"gravity": u.m_s2(G), "dh": dh})
    assert spec.gravity_vector() == pytest.approx(GRAVITY)
    return build_plant(spec, "dh.yaml").chain


Row = tuple[float, float, float]
BodyRow = tuple[str, float, Row, Row]


def _dh_table(convention: str, rows: list[Row], bodies: list[BodyRow]) -> dict[str, Any]:
    joints = []
    for name, row, (body, mass, com, edges) in zip(JOINTS, rows, bodies, strict=True):
        if convention == "modified":
            alpha, a, d = row
        else:
            d, a, alpha = row
        joints.append(
            {"name": name, "a": u.m(a), "alpha": u.rad(alpha), "d": u.m(d),
             "body": {"name": body, "mass": u.kg(mass), "com": u.m(com), "box": u.m(edges)}}
        )  # fmt: skip
    return {"convention": convention, "joints": joints}


@pytest.fixture(scope="module")
def urdf_chain() -> Chain:
    model, mimic = read_urdf(DATA / "loader_crane.urdf", "loader_crane.urdf")
    assert mimic == []
    return chain_from_model(model, GRAVITY)


@pytest.fixture(scope="module")
def standard_chain() -> Chain:
    return _dh_chain(_dh_table("standard", STANDARD_ROWS, STANDARD_BODIES))


# --- DH vs URDF vs numpy ---------------------------------------------------------------------


def test_urdf_chain_has_the_example_joints_and_limits(
    example_plant: Plant, urdf_chain: Chain
) -> None:
    assert urdf_chain.joint_names == tuple(JOINTS)
    assert example_plant.chain.joint_names == tuple(JOINTS)
    assert urdf_chain.joint_kinds == ("revolute",) * 5
    assert urdf_chain.axes == pytest.approx(np.tile([0.0, 0.0, 1.0], (5, 1)))
    expected = np.radians([[-180, 180], [-10, 85], [-165, 0]])
    assert urdf_chain.limits[:3] == pytest.approx(expected, rel=1e-12)
    assert example_plant.chain.limits[:3] == pytest.approx(expected, rel=1e-12)
    assert np.all(np.isinf(urdf_chain.limits[3:]))
    assert np.all(np.isinf(example_plant.chain.limits[3:]))
    assert urdf_chain.default_load_link == example_plant.chain.default_load_link == "rotator"


def test_dh_and_urdf_frames_match_numpy_transforms(example_plant: Plant, urdf_chain: Chain) -> None:
    for q, _, _ in _states(20):
        expected = modified_frames(q)
        for body, frame in zip(BODY_NAMES, expected, strict=True):
            assert _placement(example_plant.chain, q, body) == pytest.approx(frame.real, abs=1e-12)
            assert _placement(urdf_chain, q, body) == pytest.approx(frame.real, abs=1e-12)


def test_dh_and_urdf_inverse_dynamics_agree(example_plant: Plant, urdf_chain: Chain) -> None:
    for q, v, a in _states(50):
        _assert_rel(_rnea(example_plant.chain, q, v, a), _rnea(urdf_chain, q, v, a))


def test_inverse_dynamics_matches_independent_newton_euler(example_plant: Plant) -> None:
    for q, v, a in _states(50, seed=11):
        _assert_rel(_rnea(example_plant.chain, q, v, a), newton_euler(q, v, a))


def test_static_torque_is_the_potential_energy_gradient(example_plant: Plant) -> None:
    zero = np.zeros(5)
    for q, _, _ in _states(20, seed=3):
        _assert_rel(_rnea(example_plant.chain, q, zero, zero), gravity_torque_by_complex_step(q))


def test_body_masses_and_total_mass(example_plant: Plant, urdf_chain: Chain) -> None:
    for chain in (example_plant.chain, urdf_chain):
        assert pin.computeTotalMass(chain.model) == pytest.approx(1160.0, rel=1e-12)


# --- standard vs modified DH -----------------------------------------------------------------


def test_standard_dh_frames_are_modified_frames_shifted(
    example_plant: Plant, standard_chain: Chain
) -> None:
    for q, _, _ in _states(20, seed=5):
        modified = modified_frames(q)
        standard = standard_frames(q)
        # Hand relation: standard frame i = modified frame i · Tx(a_i) Rx(alpha_i).
        for i, (d, a, alpha) in enumerate(STANDARD_ROWS):
            assert d == MODIFIED_ROWS[i][2]
            shifted = modified[i] @ _tx(a) @ _rx(alpha)
            assert standard[i].real == pytest.approx(shifted.real, abs=1e-12)
        for body, frame in zip(BODY_NAMES, standard, strict=True):
            assert _placement(standard_chain, q, body) == pytest.approx(frame.real, abs=1e-12)


def test_standard_and_modified_dh_give_the_same_torques(
    example_plant: Plant, standard_chain: Chain
) -> None:
    for q, v, a in _states(50, seed=9):
        _assert_rel(_rnea(standard_chain, q, v, a), _rnea(example_plant.chain, q, v, a))


def test_standard_dh_joint_offsets() -> None:
    # Two-link planar arm, standard DH, theta offset 90 deg on the first joint: at q = 0 the
    # tip sits at (0, 1 + 0.5, 0) instead of (1.5, 0, 0).
    chain = _dh_chain(
        {"convention": "standard", "joints": [
            {"name": "j1", "a": "1.0 m", "offset": "90 deg",
             "body": {"name": "l1", "mass": "1.0 kg", "box": ["1.0 m", "0.1 m", "0.1 m"]}},
            {"name": "j2", "a": "0.5 m",
             "body": {"name": "l2", "mass": "1.0 kg", "box": ["0.5 m", "0.1 m", "0.1 m"]}},
        ]}
    )  # fmt: skip
    tip = _placement(chain, np.zeros(2), "l2")[:3, 3]
    assert tip == pytest.approx([0.0, 1.5, 0.0], abs=1e-12)
    tip = _placement(chain, np.array([-HALF_PI, HALF_PI]), "l2")[:3, 3]
    assert tip == pytest.approx([1.0, 0.5, 0.0], abs=1e-12)


# --- textbook case ---------------------------------------------------------------------------


def test_single_link_pendulum_closed_form() -> None:
    # Link about a horizontal axis (alpha = 90 deg turns z to -y): com at distance l along x.
    # tau = (I_zz + m l²) qdd + m g l cos q.
    mass, length, edges = 20.0, 1.5, (0.4, 0.1, 0.2)
    chain = _dh_chain(
        {"convention": "modified", "joints": [{"name": "j", "alpha": "90 deg", "body": {
            "name": "l", "mass": u.kg(mass), "com": u.m([length, 0, 0]), "box": u.m(edges)}}]}
    )  # fmt: skip
    izz = mass / 12 * (edges[0] ** 2 + edges[1] ** 2)
    for q, v, a in [(0.0, 0.0, 0.0), (0.7, 1.3, -2.0), (-2.0, -0.5, 4.0)]:
        expected = (izz + mass * length**2) * a + mass * G * length * math.cos(q)
        tau = _rnea(chain, np.array([q]), np.array([v]), np.array([a]))
        assert tau[0] == pytest.approx(expected, rel=1e-12)


# --- couplings -------------------------------------------------------------------------------


def test_example_coupling_keeps_the_load_level(example_plant: Plant) -> None:
    coupling = example_plant.coupling
    assert example_plant.independent_names == ("slew", "boom", "jib", "rotator")
    expected_g = np.array(
        [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, -1, -1, 0], [0, 0, 0, 1]], dtype=float
    )
    assert pytest.approx(expected_g) == coupling.G
    assert coupling.q0 == pytest.approx(np.zeros(5))
    rng = np.random.default_rng(1)
    q_ind = rng.uniform(-1, 1, (10, 4))
    q = coupling.full(q_ind)
    assert q.shape == (10, 5)
    assert q[:, 3] == pytest.approx(-(q_ind[:, 1] + q_ind[:, 2]))
    assert q[:, [0, 1, 2, 4]] == pytest.approx(q_ind)
    # With the pantograph the rotator axis stays vertical (its z axis points down).
    for row in q:
        rotator = modified_frames(row)[4].real
        assert rotator[:3, 2] == pytest.approx([0.0, 0.0, -1.0], abs=1e-12)
    # Virtual work: the drives supply Gᵀ tau.
    tau = np.array([[1.0, 2.0, 3.0, 4.0, 5.0]])
    assert coupling.drive(tau) == pytest.approx(np.array([[1.0, -2.0, -1.0, 5.0]]))
    assert coupling.full_rate(np.array([[0.1, 0.2, 0.3, 0.4]])) == pytest.approx(
        np.array([[0.1, 0.2, 0.3, -0.5, 0.4]])
    )


def test_urdf_mimic_tag_gives_a_coupling() -> None:
    plant = load_plant(DATA / "two_link_mimic.yaml")
    coupling = plant.coupling
    assert plant.chain.joint_names == ("shoulder", "elbow")
    assert plant.independent_names == ("shoulder",)
    # <mimic joint="shoulder" multiplier="-0.5" offset="0.25"/>
    assert pytest.approx(np.array([[1.0], [-0.5]])) == coupling.G
    assert coupling.q0 == pytest.approx([0.0, 0.25])
    assert coupling.full(np.array([[0.4]])) == pytest.approx(np.array([[0.4, 0.05]]))
    assert plant.chain.limits == pytest.approx(np.array([[-1.0, 1.5], [-3.0, 3.0]]))
    assert plant.load_link == "lower"


# --- the load --------------------------------------------------------------------------------


def _attach(chain: Chain, link: str, load: LoadParams) -> LoadedModel:
    return attach_load(chain, link, load.mass_kg, load.com_m, load.inertia_matrix())


@pytest.mark.parametrize("via", ["attach_load", "plant.loaded_model"])
def test_attach_load_adds_mass_at_the_load_com(
    example_plant: Plant, example_case: Case, example_loaded: LoadedModel, via: str
) -> None:
    load = example_case.params.load
    if via == "attach_load":
        loaded = _attach(example_plant.chain, example_plant.load_link, load)
    else:
        loaded = example_loaded
    assert load.mass_kg == 800.0
    assert pin.computeTotalMass(loaded.model) == pytest.approx(1160.0 + 800.0, rel=1e-12)
    assert pin.computeTotalMass(example_plant.chain.model) == pytest.approx(1160.0)
    assert loaded.load_link == "rotator"
    # At q = 0 the jib tip is at (0.3 + 3.5 + 3.0, 0, 2.0); the load com hangs 0.6 + 0.9 m below.
    data = loaded.model.createData()
    pin.forwardKinematics(loaded.model, data, np.zeros(5))
    com = pin.updateFramePlacement(loaded.model, data, loaded.load_frame).translation
    assert com == pytest.approx([6.8, 0.0, 0.5], abs=1e-12)
    # Static torque on the slew-free crane at q = 0 grows by the load's weight times its lever:
    # boom axis at x = 0.3, jib axis at x = 3.8, level axis at x = 6.8 (horizontal axes -y).
    zero = np.zeros(5)
    extra = pin.rnea(loaded.model, loaded.model.createData(), zero, zero, zero) - _rnea(
        example_plant.chain, zero, zero, zero
    )
    weight = 800.0 * G
    assert extra == pytest.approx([0.0, weight * 6.5, weight * 3.0, 0.0, 0.0], abs=1e-8)


def test_load_with_offset_com_and_inertia(example_plant: Plant) -> None:
    load = LoadParams(
        mass_kg=100.0, com_m=(0.2, 0.0, 0.5), inertia_kgm2=(2.0, 3.0, 4.0, 0.0, 0.0, 0.0)
    )
    assert list(load.problems()) == []
    loaded = _attach(example_plant.chain, "rotator", load)
    data = loaded.model.createData()
    pin.forwardKinematics(loaded.model, data, np.zeros(5))
    com = pin.updateFramePlacement(loaded.model, data, loaded.load_frame).translation
    # Rotator frame at (6.8, 0, 1.4) with x along base x and z down.
    assert com == pytest.approx([7.0, 0.0, 0.9], abs=1e-12)


def test_urdf_joint_about_a_negative_axis(tmp_path: Path) -> None:
    """A boom turning about -y (Pinocchio's unaligned revolute joint) is read with its axis."""
    urdf = tmp_path / "arm.urdf"
    urdf.write_text(
        """<robot name="arm">
  <link name="base"/>
  <link name="boom"><inertial><origin xyz="1 0 0"/><mass value="100"/>
    <inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="lift" type="revolute"><parent link="base"/><child link="boom"/>
    <axis xyz="0 -1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>"""
    )
    model, couplings = read_urdf(urdf, "arm.yaml")
    assert couplings == []
    chain = chain_from_model(model, np.array([0.0, 0.0, -9.81]))
    assert chain.joint_kinds == ("revolute",)
    np.testing.assert_allclose(chain.axes[0], [0.0, -1.0, 0.0])
    # Turning about -y by +q lifts a point on +x: gravity torque about the joint is +m g l cos q.
    data = chain.model.createData()
    tau = pin.computeGeneralizedGravity(chain.model, data, np.array([0.3]))
    assert tau[0] == pytest.approx(100 * 9.81 * 1.0 * np.cos(0.3), rel=1e-12)
