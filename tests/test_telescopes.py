"""Loader cranes with telescopic extensions (prismatic DH rows with ``axis: x``).

The machines: the built-in example with an extension (src/hydrotraj/examples/extension_crane,
one stage), and the same crane with three stages written here, each with a cylinder of its
own or driven together by one cylinder (the others coupled to it, as ropes or chains do).
Every expected number comes from outside hydrotraj:

- positions: the crane is planar after its slew, so the load's centre is the closed form of
  a two-link arm whose jib is as long as its tube and the stages' travel;
- static forces: the stages slide along the jib's axis, so the cylinder of a stage carries
  the weight of everything it pushes (its stage, the stages beyond, the level link, the
  rotator and the load) times the sine of the jib's elevation, boom + jib angle; a cylinder
  pushing stages that follow it pushes each stage's load, by virtual work;
- energy: the kinetic and potential energy of every body from forward kinematics written
  here (4×4 transforms of the modified-DH rows), velocities by central differences along
  the motion; the work of the drives, ∫ drive · q̇ dt, must equal the energy gained at every
  instant, to 1e-6 of the largest energy change.
"""

from __future__ import annotations

import copy
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import quantities as u
from hand_model import box_inertia, si
from scipy.integrate import cumulative_simpson

from hydrotraj import api
from hydrotraj.case import Case
from hydrotraj.errors import InputError
from hydrotraj.evaluation import evaluate
from hydrotraj.files.build import case_from_dicts
from hydrotraj.files.examples import example_text
from hydrotraj.files.reading import parse_yaml
from hydrotraj.motion.trajectory import Trajectory

G = 9.81
PIVOT_HEIGHT, PIVOT_OUT, BOOM, TUBE, HANG = 2.0, 0.3, 3.5, 3.0, 0.6 + 0.9
"""The crane's geometry (machine.yaml): the boom's pivot, the boom, the jib from its pivot to
the level joint with the stages in, and the load's centre below the level joint."""
TIP_MASS = 60.0 + 100.0
"""The level link and the rotator, carried by the last stage."""


def _files(name: str) -> dict[str, Any]:
    return parse_yaml(example_text(name, "extension_crane"), name)


def one_stage() -> tuple[dict[str, Any], dict[str, Any]]:
    return _files("machine.yaml"), _files("task.yaml")


STAGES = ((90.0, 0.0, 0.12), (70.0, 0.05, 0.08), (50.0, 0.05, 0.04))
"""Three stages: mass (kg), where each sits along the one before (a, m) and its cylinder's
offset across the jib (y, m)."""


def three_stages(together: bool = False) -> dict[str, Any]:
    """The crane with three stages of up to 1.0 m each; ``together``: one cylinder, on the
    first, the others coupled to it (factor 1)."""
    machine = copy.deepcopy(_files("machine.yaml"))
    rows = machine["dh"]["joints"]
    at = [r["name"] for r in rows].index("extension")
    stages = []
    for k, (mass, a, _) in enumerate(STAGES, start=1):
        stages.append(
            {
                "name": f"ext{k}",
                "type": "prismatic",
                "axis": "x",
                "a": u.m(a),
                "limits": ["0 m", "1.0 m"],
                "body": {
                    "name": f"stage{k}",
                    "mass": u.kg(mass),
                    "com": ["1.5 m", "0 m", "0 m"],
                    "box": ["2.0 m", "0.2 m", "0.15 m"],
                },
            }
        )
    rows[at : at + 1] = stages
    actuators = machine["actuators"]
    index = [a["name"] for a in actuators].index("extension_cylinder")
    cylinders = []
    previous = "jib"
    for k, (_, a, y) in enumerate(STAGES, start=1):
        # Base end 0.4 m along the stage before; rod end 1.9 m along this stage: L = 1.5 + q.
        cylinders.append(
            {
                "name": f"ext{k}_cylinder",
                "type": "cylinder",
                "joint": f"ext{k}",
                "base_end": {"link": previous, "point": u.m([0.4, y, 0.0])},
                "rod_end": {"link": f"stage{k}", "point": u.m([1.9 - a, y, 0.0])},
                "bore": "63 mm",
                "rod": "40 mm",
                "closed_length": "1.5 m",
                "stroke": "1.0 m",
            }
        )
        previous = f"stage{k}"
    if together:
        cylinders = cylinders[:1]
        machine["couplings"] += [
            {"joint": "ext2", "masters": {"ext1": 1}},
            {"joint": "ext3", "masters": {"ext1": 1}},
        ]
    actuators[index : index + 1] = cylinders
    feeds = machine["pumps"][0]["feeds"]
    feeds[feeds.index("extension_cylinder") : feeds.index("extension_cylinder") + 1] = [
        c["name"] for c in cylinders
    ]
    return machine


def three_stage_task(together: bool = False) -> dict[str, Any]:
    task = copy.deepcopy(_files("task.yaml"))
    path = task["path"]
    if together:
        path[0]["joints"] = {"ext1": "0.4 m"}
        path[2]["joints"] = {"ext1": "0.1 m"}
        task["ik"]["redundancy"] = {"ext1": "hold"}
    else:
        # S gives two stages (the third starts at the middle of its range), M none, E two.
        path[0]["joints"] = {"ext1": "0.8 m", "ext2": "0.3 m"}
        path[2]["joints"] = {"ext1": "0.1 m", "ext2": "0.0 m"}
        task["ik"]["redundancy"] = {"ext1": "hold", "ext2": "hold", "ext3": "hold"}
    return task


def _case(machine: dict[str, Any], task: dict[str, Any]) -> Case:
    return case_from_dicts(machine, task)


def _extensions(case: Case, q_ind: np.ndarray) -> float:
    """The stages' total travel at (n_ind,) plus where they sit along each other (m)."""
    plant = case.plant
    q = plant.coupling.full(q_ind[None, :])[0]
    travel = sum(q[k] for k, kind in enumerate(plant.chain.joint_kinds) if kind == "prismatic")
    rows = plant.chain.dh[1]
    return float(travel) + sum(row.a for row in rows if row.axis == "x")


def closed_form(position: tuple[float, ...], yaw: float, jib_length: float) -> list[float]:
    """Slew, boom, jib, rotator (rad) of the knuckle-down crane reaching ``position``."""
    x, y, z = position
    slew = math.atan2(y, x)
    r, h = math.hypot(x, y) - PIVOT_OUT, z - PIVOT_HEIGHT + HANG
    jib = -math.acos((r * r + h * h - BOOM**2 - jib_length**2) / (2 * BOOM * jib_length))
    boom = math.atan2(h, r) - math.atan2(
        jib_length * math.sin(jib), BOOM + jib_length * math.cos(jib)
    )
    return [slew, boom, jib, slew - yaw]


CASES = {
    "one stage": lambda: _case(*one_stage()),
    "three stages": lambda: _case(three_stages(), three_stage_task()),
    "three stages together": lambda: _case(three_stages(True), three_stage_task(True)),
}


@pytest.mark.parametrize("name", list(CASES))
def test_position_points_are_solved_with_the_extension_given_or_held(name: str) -> None:
    # Each point's slew, boom, jib and rotator are the closed form for a jib as long as its
    # tube and the stages' travel there; a stage a point does not give keeps its value from
    # the point before, the first point's the middle of its range (said in a note).
    case = CASES[name]()
    plant, task = case.plant, case.task
    waypoints = case.path().waypoints
    names = plant.independent_names
    revolute = [names.index(j) for j in ("slew", "boom", "jib", "rotator")]
    stages = [j for j, kind in enumerate(plant.independent_kinds) if kind == "prismatic"]
    for i, target in enumerate(task.targets):
        given = dict(target.joints or ())
        for j in stages:
            if names[j] in given:
                expected = given[names[j]]
            elif i > 0:
                expected = waypoints[i - 1, j]
            else:
                lo, hi = plant.independent_limits[j]
                expected = (lo + hi) / 2
            assert waypoints[i, j] == pytest.approx(expected, abs=1e-15), (target.name, j)
        length = TUBE + _extensions(case, waypoints[i])
        assert target.yaw is not None and target.position is not None
        want = closed_form(target.position, target.yaw, length)
        got = waypoints[i, revolute]
        assert np.max(np.abs(np.angle(np.exp(1j * (got - want))))) < 1e-8, target.name
    first_held = [n for n in case.path().notes if "middle of its range" in n]
    assert bool(first_held) == (name == "three stages"), case.path().notes


def _held_still(case: Case, waypoints: np.ndarray) -> Any:
    rest = np.zeros_like(waypoints)
    held = Trajectory.from_arrays(np.arange(len(waypoints), dtype=float), waypoints, rest, rest)
    return evaluate(case.plant, case.params, held)


def _load_mass(task: dict[str, Any]) -> float:
    return si(task["load"]["mass"])


@pytest.mark.parametrize("name", list(CASES))
def test_a_stages_cylinder_carries_the_weight_it_pushes_along_the_jib(name: str) -> None:
    # Held still at each path point and at poses across the jib's range (the jib pointing
    # up, level and down), each stage cylinder's force is the weight it pushes times the
    # sine of the jib's elevation: (its stage, the stages beyond it, the level link, the
    # rotator and the load) m g sin(boom + jib); one cylinder pushing stages that follow it
    # pushes the sum of theirs.
    case = CASES[name]()
    task = one_stage()[1] if name == "one stage" else three_stage_task()
    payload = TIP_MASS + _load_mass(task)
    masses = [110.0] if name == "one stage" else [m for m, _, _ in STAGES]
    beyond = [sum(masses[k:]) + payload for k in range(len(masses))]
    waypoints = case.path().waypoints
    names = case.plant.independent_names
    boom, jib = names.index("boom"), names.index("jib")
    poses = np.vstack([waypoints, waypoints[:1], waypoints[:1], waypoints[:1]])
    poses[-3:, boom], poses[-3:, jib] = np.radians(80.0), np.radians([-20.0, -80.0, -160.0])
    result = _held_still(case, poses)
    sine = np.sin(poses[:, boom] + poses[:, jib])
    cylinders = [a.name for a in case.plant.actuators if a.joint.startswith("ext")]
    if name == "three stages together":
        expected = {cylinders[0]: sum(beyond) * G * sine}
    else:
        expected = {c: w * G * sine for c, w in zip(cylinders, beyond, strict=True)}
    for cylinder, force in expected.items():
        demand = result.actuators[cylinder]
        np.testing.assert_allclose(demand.force, force, rtol=1e-9)
        np.testing.assert_allclose(demand.lever, 1.0, rtol=1e-14)  # pins along the axis
    assert np.any(sine > 0.5) and np.any(sine < -0.5)  # pushing and pulling both checked


def test_a_stages_flow_is_its_area_times_its_speed() -> None:
    # Along the one-stage task at 12 s: A_piston v extending, A_annulus |v| retracting (the
    # extension's q̇; η_v = 1), the cylinder's length 1.7 m + q.
    case = _case(*one_stage())
    run = api.check(case, 12.0, shortest=False)
    j = case.plant.independent_names.index("extension")
    speed, travel = run.trajectory.qd[:, j], run.trajectory.q[:, j]
    piston, annulus = math.pi / 4 * 0.063**2, math.pi / 4 * (0.063**2 - 0.040**2)
    expected = np.where(speed >= 0, piston * speed, annulus * -speed)
    demand = run.actuators["extension_cylinder"]
    np.testing.assert_allclose(demand.flow, expected, rtol=1e-12, atol=1e-18)
    np.testing.assert_allclose(demand.length, 1.7 + travel, rtol=1e-12)
    assert speed.min() < -0.05  # the extension is drawn in on the way to E


# --- energy ------------------------------------------------------------------------------


def _rx(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1.0]])


def _moved(x: float = 0.0, z: float = 0.0) -> np.ndarray:
    T = np.eye(4)
    T[0, 3], T[2, 3] = x, z
    return T


def _rz(angle: np.ndarray) -> np.ndarray:
    """(N, 4, 4) turns about z."""
    T = np.tile(np.eye(4), (len(angle), 1, 1))
    c, s = np.cos(angle), np.sin(angle)
    T[:, 0, 0], T[:, 0, 1], T[:, 1, 0], T[:, 1, 1] = c, -s, s, c
    return T


def _slide(axis: str, q: np.ndarray) -> np.ndarray:
    T = np.tile(np.eye(4), (len(q), 1, 1))
    T[:, 0 if axis == "x" else 2, 3] = q
    return T


class Reference:
    """The machine file's modified-DH chain, its bodies and the load, read here."""

    def __init__(self, machine: dict[str, Any], task: dict[str, Any]) -> None:
        self.rows = machine["dh"]["joints"]
        self.bodies = []  # (joint index, mass, com (3,), inertia (3, 3)) in the joint frame
        for k, row in enumerate(self.rows):
            body = row["body"]
            mass = si(body["mass"])
            edges = [si(e) for e in body["box"]]
            self.bodies.append((k, mass, np.array(si(body["com"])), box_inertia(mass, edges)))
        load = task["load"]
        mass = si(load["mass"])
        edges = [si(e) for e in load["box"]]
        self.bodies.append(
            (len(self.rows) - 1, mass, np.array(si(load["com"])), box_inertia(mass, edges))
        )

    def frames(self, q: np.ndarray) -> list[np.ndarray]:
        """(N, 4, 4) world transform of each joint's frame at (N, nq) q: Rx(α) Tx(a) Rz(θ)
        Tz(d), then Rz(q) (revolute), Tz(q) or Tx(q) (prismatic)."""
        T = np.tile(np.eye(4), (len(q), 1, 1))
        out = []
        for k, row in enumerate(self.rows):
            fixed = (
                _rx(si(row.get("alpha", "0 deg")))
                @ _moved(x=si(row.get("a", "0 m")))
                @ _rz(np.array([si(row.get("theta", "0 deg"))]))[0]
                @ _moved(z=si(row.get("d", "0 m")))
            )
            if row.get("type", "revolute") == "revolute":
                motion = _rz(q[:, k])
            else:
                motion = _slide(row.get("axis", "z"), q[:, k])
            T = T @ fixed @ motion
            out.append(T)
        return out

    def energy(self, q: np.ndarray, qd: np.ndarray, h: float = 1e-6) -> np.ndarray:
        """(N,) kinetic + potential energy of every body at (N, nq) q, qd (J); velocities
        and angular velocities by central differences of the frames along q̇."""
        now, ahead, behind = self.frames(q), self.frames(q + h * qd), self.frames(q - h * qd)
        total = np.zeros(len(q))
        for k, mass, com, inertia in self.bodies:
            position = now[k][:, :3, :3] @ com + now[k][:, :3, 3]
            forward = ahead[k][:, :3, :3] @ com + ahead[k][:, :3, 3]
            backward = behind[k][:, :3, :3] @ com + behind[k][:, :3, 3]
            velocity = (forward - backward) / (2 * h)
            R = now[k][:, :3, :3]
            W = (ahead[k][:, :3, :3] - behind[k][:, :3, :3]) / (2 * h) @ np.transpose(R, (0, 2, 1))
            omega = np.stack([W[:, 2, 1] - W[:, 1, 2], W[:, 0, 2] - W[:, 2, 0],
                              W[:, 1, 0] - W[:, 0, 1]], axis=1) / 2  # fmt: skip
            world = R @ inertia @ np.transpose(R, (0, 2, 1))
            spin = np.einsum("ni,nij,nj->n", omega, world, omega)
            total += 0.5 * mass * np.sum(velocity**2, axis=1) + 0.5 * spin
            total += mass * G * position[:, 2]
        return total


def _moving_task(task: dict[str, Any], ends: list[dict[str, str]]) -> dict[str, Any]:
    """A rest-to-rest quintic between two points of the task's with these joints given."""
    task = copy.deepcopy(task)
    task["path"] = [task["path"][0], task["path"][2]]
    for point, joints in zip(task["path"], ends, strict=True):
        point["joints"] = joints
    task["timing"] = {"times": ["0 s", "6 s"]}
    task["trajectory"] = {"profile": "quintic", "sample_rate": "1000 Hz"}
    return task


ENERGY = {
    "one stage": lambda: (
        one_stage()[0],
        _moving_task(one_stage()[1], [{"extension": "1.2 m"}, {"extension": "0.2 m"}]),
    ),
    "three stages": lambda: (
        three_stages(),
        _moving_task(
            three_stage_task(),
            [
                {"ext1": "0.8 m", "ext2": "0.3 m", "ext3": "0.9 m"},
                {"ext1": "0.1 m", "ext2": "0.7 m", "ext3": "0.2 m"},
            ],
        ),
    ),
    "three stages together": lambda: (
        three_stages(True),
        _moving_task(three_stage_task(True), [{"ext1": "0.4 m"}, {"ext1": "0.1 m"}]),
    ),
}


@pytest.mark.parametrize("name", list(ENERGY))
def test_the_drives_work_is_the_energy_gained(name: str) -> None:
    # From S to E in 6 s, every independent joint moving (stages out and in), at 1 kHz:
    # ∫ Σ drive · q̇ dt (Simpson's rule) = ΔKE + ΔPE of the reference at every instant, to
    # 1e-6 of the largest change of energy along the way.
    machine, task = ENERGY[name]()
    case = _case(machine, task)
    run = api.check(case, 6.0, shortest=False)
    traj = run.trajectory
    moved = np.ptp(traj.q, axis=0)
    assert np.all(moved > 1e-2), dict(zip(case.plant.independent_names, moved, strict=True))
    power = np.sum(run.dynamics.drive * traj.qd, axis=1)
    work = cumulative_simpson(power, x=traj.t, initial=0.0)
    q, qd = case.plant.coupling.full(traj.q), case.plant.coupling.full_rate(traj.qd)
    energy = Reference(machine, task).energy(q, qd)
    gained = energy - energy[0]
    scale = np.max(np.abs(gained))
    kinetic = energy - Reference(machine, task).energy(q, np.zeros_like(qd))
    assert np.max(kinetic) > 1e-3 * scale  # the kinetic part is part of the check
    np.testing.assert_allclose(work, gained, rtol=0, atol=1e-6 * scale)


# --- the same crane as a URDF -----------------------------------------------------------


def _urdf(machine: dict[str, Any]) -> str:
    """The modified-DH chain as URDF: each joint origin Rx(α) Tx(a) Tz(d) (θ is 0 here) is
    xyz = (a, −d sin α, d cos α), rpy = (α, 0, 0); a stage is a prismatic joint along x."""
    links, joints = ['<link name="base"/>'], []
    parent = "base"
    for row in machine["dh"]["joints"]:
        assert si(row.get("theta", "0 deg")) == 0.0 and "offset" not in row
        body = row["body"]
        mass = si(body["mass"])
        inertia = box_inertia(mass, [si(e) for e in body["box"]])
        com = " ".join(repr(float(c)) for c in si(body["com"]))
        links.append(
            f'<link name="{body["name"]}"><inertial><origin xyz="{com}" rpy="0 0 0"/>'
            f'<mass value="{mass!r}"/><inertia ixx="{float(inertia[0, 0])!r}" '
            f'iyy="{float(inertia[1, 1])!r}" izz="{float(inertia[2, 2])!r}" ixy="0" ixz="0" '
            'iyz="0"/>'
            "</inertial></link>"
        )
        a, alpha, d = (
            si(row.get(k, z)) for k, z in (("a", "0 m"), ("alpha", "0 deg"), ("d", "0 m"))
        )
        kind = row.get("type", "revolute")
        axis = "1 0 0" if row.get("axis") == "x" else "0 0 1"
        lo, hi = (si(v) for v in row.get("limits", ["-1e9 m", "1e9 m"]))
        kind = "continuous" if kind == "revolute" and "limits" not in row else kind
        limit = f'<limit lower="{lo!r}" upper="{hi!r}" effort="1e6" velocity="10"/>'
        joints.append(
            f'<joint name="{row["name"]}" type="{kind}"><parent link="{parent}"/>'
            f'<child link="{body["name"]}"/><origin xyz="{a!r} {-d * math.sin(alpha)!r} '
            f'{d * math.cos(alpha)!r}" rpy="{alpha!r} 0 0"/><axis xyz="{axis}"/>'
            f"{limit if kind != 'continuous' else ''}</joint>"
        )
        parent = body["name"]
    return '<?xml version="1.0"?>\n<robot name="crane">' + "".join(links + joints) + "</robot>"


def test_a_urdf_prismatic_joint_along_x_is_the_same_stage(tmp_path: Path) -> None:
    # The one-stage crane as a URDF (its stage a <joint type="prismatic"> with axis 1 0 0):
    # the same IK solutions (to the IK's tolerance), forces and flows along the task.
    machine, task = one_stage()
    (tmp_path / "crane.urdf").write_text(_urdf(machine))
    from_urdf = copy.deepcopy(machine)
    del from_urdf["dh"]
    from_urdf["urdf"] = {"file": "crane.urdf"}
    dh, urdf = _case(machine, task), case_from_dicts(from_urdf, task, base_dir=tmp_path)
    assert urdf.plant.independent_kinds == dh.plant.independent_kinds
    np.testing.assert_allclose(urdf.path().waypoints, dh.path().waypoints, atol=1e-9)
    a, b = api.check(dh, 12.0, shortest=False), api.check(urdf, 12.0, shortest=False)
    for name in ("extension_cylinder", "lift_cylinder", "jib_cylinder"):
        np.testing.assert_allclose(b.actuators[name].force, a.actuators[name].force, rtol=1e-7)
        flow = a.actuators[name].flow
        np.testing.assert_allclose(b.actuators[name].flow, flow, rtol=1e-7, atol=1e-9 * flow.max())


# --- what a point must give -------------------------------------------------------------


def test_a_position_and_yaw_alone_say_which_joint_would_suffice() -> None:
    # Without the redundancy rule and the extension given, S fixes 4 of 5 joints: the error
    # says so, and that the extension beside the position (or holding it) would do.
    machine, task = one_stage()
    del task["ik"]["redundancy"]
    with pytest.raises(InputError) as caught:
        api.check(_case(machine, task), 12.0)
    err = caught.value
    assert err.field == "path[1]"
    assert "fixes 4 of the 5 independent joints" in err.problem
    assert "beside it 1 more joint: extension (joints: {extension: 0.8 m}" in err.problem
    assert "ik.redundancy: {extension: hold}" in err.problem


def test_a_held_extension_that_cannot_reach_says_what_would() -> None:
    # M moved out of the reach of the crane with its extension held at 1.2 m (7.83 m from
    # the boom's pivot, which the boom and jib reach stretched out with the extension out
    # 1.33 m): the error gives an extension that reaches it; given, M is solved.
    machine, task = one_stage()
    task["path"][1]["position"] = ["8.1 m", "0.5 m", "1.0 m"]
    with pytest.raises(InputError) as caught:
        api.check(_case(machine, task), 12.0)
    err = caught.value
    assert err.field == "path[1]"
    assert "with extension at 1.2000 m (held by ik.redundancy)" in err.problem, err.problem
    value = err.problem.split("(joints: {extension: ")[1].split(" m}")[0]
    task["path"][1]["joints"] = {"extension": f"{value} m"}
    waypoints = _case(machine, task).path().waypoints
    assert waypoints[1, 3] == pytest.approx(float(value))


def test_a_rule_for_a_joint_that_is_not_independent_is_refused_at_its_field() -> None:
    machine, task = one_stage()
    task["ik"]["redundancy"] = {"level": "hold"}
    with pytest.raises(InputError) as caught:
        _case(machine, task)
    assert caught.value.field == "ik.redundancy.level"
    assert "coupled" in caught.value.problem
    task["ik"]["redundancy"] = {"extension": "least_motion"}
    with pytest.raises(InputError) as caught:
        _case(machine, task)
    assert caught.value.field == "ik.redundancy.extension"


def test_a_revolute_row_along_x_is_refused() -> None:
    machine, task = one_stage()
    machine["dh"]["joints"][2]["axis"] = "x"
    with pytest.raises(InputError) as caught:
        _case(machine, task)
    assert caught.value.field == "dh.joints[2].axis"
    assert "prismatic" in caught.value.problem
