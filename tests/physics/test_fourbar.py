"""The four-bar cylinder (type: cylinder_fourbar) against an independent model of the machine.

The reference model here shares no code with hydrotraj: it reads the machine file's numbers
itself (a few units: m, mm, kg, deg), moves every body by its own forward kinematics (4×4
transforms of the modified-DH table, or of the URDF's joint origins and axes), and closes the
linkage's loop numerically with scipy's root finder on the loop's three constraints in the
parent body's frame,

    n·(C − P_b) = 0,   |C − P_b|² = l1²,   |Π (C − P_j(q))|² = l2²     (Π = I − n nᵀ),

continued from the drawn pin in small steps. C' comes from differentiating the constraints
implicitly, so L = |C − A| and dL/dq = (C − A)·C'/L. Each bracket's body sits where the schema
says (BracketSpec): its frame's origin at its pivot, x towards the common pin, z along the
joint axis. From these:

- statics: the generalized gravity force on each independent joint is ∂V/∂q of the total
  potential energy V (links, load, both brackets), by central differences of order 8; the
  cylinder's force is τ_jib / (dL/dq) (hydrotraj's force is the rod force of one cylinder,
  before the efficiency η_m, which enters the pressure only: p = F / (η_m A_piston));
- dynamics: Lagrange's equations, τ_j = d/dt ∂T/∂q̇_j − ∂T/∂q_j + ∂V/∂q_j, with the kinetic
  energy T of every body (brackets included) from velocities differentiated numerically along
  the motion, and the power balance Σ actuator power = d(T + V)/dt.

What is checked, each against the reference at the issue's tolerance, forces to 1e-6
relative (measured agreement: statics ~1e-12, dynamics ~1e-9, the finite differences' noise):

1. the data file's crane (tests/data/fourbar, the example with a four-bar jib cylinder) along
   the example task: static drives, forces and pressures; forces held still across the jib's
   whole range; dynamic drives and forces; the power balance; the same crane with its lift
   cylinder through a four-bar too; a URDF arm with an unaligned axis, pivots off the plane,
   a full inertia tensor and a linkage on the base; and the crane as a standard-DH table;
2. the four-bar with massless brackets against a cylinder_table of the reference's L(q), to
   the table's interpolation error;
3. a loop that opens on the path and one that passes a dead point: an InputError (exit 2 from
   the command) naming actuators[1].linkage, the sample's time and the jib's angle;
4. linkages as drawings give them: the rod end 22 mm off the common pin on either bracket
   (static forces at three poses against the reference, whose rod end turns with its
   bracket's own loop solve: 1e-9 relative, measured ~1.5e-12); bracket bodies given in the
   parent link's frame at the drawn pose, converted here, against the same bodies in bracket
   frames (1e-12, measured ~2e-16); bracket lengths that disagree with the drawn pins, and a
   drawn pin the given lengths' loop misses, refused at their fields with the distance.
"""

from __future__ import annotations

import copy
import math
import re
import subprocess
import sys
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import quantities as u
import yaml
from scipy.optimize import root

from hydrotraj import api
from hydrotraj.case import Case
from hydrotraj.errors import InputError
from hydrotraj.evaluation import evaluate
from hydrotraj.files.build import case_from_specs
from hydrotraj.files.reading import parse_yaml
from hydrotraj.files.schema import machine_from_dict, task_from_dict
from hydrotraj.motion import ik
from hydrotraj.motion.trajectory import Trajectory
from hydrotraj.result import Result

DATA = Path(__file__).parents[1] / "data" / "fourbar"
MACHINE_FILE = DATA / "machine.yaml"
TASK_FILE = DATA / "task.yaml"
FORCE_RTOL = 1e-6
"""The issue's tolerance for forces from the independent model."""
MAX_STEP = 0.02
"""Continuation step of the reference loop solve (rad)."""


# --- the files' numbers, read without hydrotraj ----------------------------------------------

UNITS = {"m": 1.0, "mm": 1e-3, "kg": 1.0, "deg": math.pi / 180.0, "rad": 1.0, "m/s^2": 1.0}


def si(text: Any) -> float:
    """``"3.20 m"`` -> 3.2, ``"90 deg"`` -> π/2 (the few units the files here use)."""
    number, _, unit = str(text).strip().partition(" ")
    return float(number) * UNITS[unit.strip()]


def vec(values: list[Any]) -> np.ndarray:
    return np.array([si(v) for v in values])


def box_inertia(mass: float, edges: np.ndarray) -> np.ndarray:
    a, b, c = edges
    return mass / 12.0 * np.diag([b * b + c * c, a * a + c * c, a * a + b * b])


# --- transforms ------------------------------------------------------------------------------


def rotation(axis: np.ndarray, angle: float) -> np.ndarray:
    """Rodrigues' rotation matrix about the unit ``axis``."""
    k = np.asarray(axis, dtype=float)
    K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + math.sin(angle) * K + (1.0 - math.cos(angle)) * (K @ K)


def homogeneous(R: np.ndarray | None = None, p: Any = (0.0, 0.0, 0.0)) -> np.ndarray:
    T = np.eye(4)
    if R is not None:
        T[:3, :3] = R
    T[:3, 3] = p
    return T


X, Y, Z = np.eye(3)


def apply(T: np.ndarray, p: np.ndarray) -> np.ndarray:
    return T[:3, :3] @ p + T[:3, 3]


# --- the loop, solved numerically ------------------------------------------------------------


class Loop:
    """The common pin C of a rocker pivoted at ``rocker`` (fixed) and a coupler pivoted at
    ``coupler_at(q)`` (turning with the joint about ``axis``), in the parent body's frame.

    The brackets' lengths are the drawing's, in the plane perpendicular to the axis; the pin
    is a shaft along the axis, so C keeps the drawn pin's height along it (where the rod end
    acts), whatever the heights of the two pivots (stacked brackets).
    """

    def __init__(
        self,
        rocker: np.ndarray,
        coupler_at: Callable[[float], tuple[np.ndarray, np.ndarray]],
        pin_drawn: np.ndarray,
        q_drawn: float,
        axis: np.ndarray,
    ) -> None:
        self.n = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
        self.plane = np.eye(3) - np.outer(self.n, self.n)
        self.rocker = np.asarray(rocker, dtype=float)
        self.coupler_at = coupler_at
        pivot, _ = coupler_at(q_drawn)
        drawn = np.asarray(pin_drawn, dtype=float)
        self.q_drawn = q_drawn
        self.pin_drawn = drawn
        self.l1 = float(np.linalg.norm(self.plane @ (self.pin_drawn - self.rocker)))
        self.l2 = float(np.linalg.norm(self.plane @ (self.pin_drawn - pivot)))
        self.side = self._side(self.pin_drawn, pivot)

    def _side(self, pin: np.ndarray, pivot: np.ndarray) -> float:
        return float(self.n @ np.cross(pivot - self.rocker, pin - self.rocker))

    def residual(self, c: np.ndarray, pivot: np.ndarray) -> np.ndarray:
        u, w = self.plane @ (c - self.rocker), self.plane @ (c - pivot)
        return np.array([self.n @ (c - self.pin_drawn), u @ u - self.l1**2, w @ w - self.l2**2])

    def jacobian(self, c: np.ndarray, pivot: np.ndarray) -> np.ndarray:
        u, w = self.plane @ (c - self.rocker), self.plane @ (c - pivot)
        return np.array([self.n, 2.0 * u, 2.0 * w])

    def pin(self, q: float, guess: np.ndarray) -> np.ndarray:
        """C at joint angle q by MINPACK's hybrj from ``guess``, checked to close the loop and
        to stay on the drawing's side."""
        pivot, _ = self.coupler_at(q)
        sol = root(self.residual, guess, args=(pivot,), jac=self.jacobian, method="hybr", tol=1e-15)
        assert np.max(np.abs(self.residual(sol.x, pivot))) < 1e-13, sol.message
        assert self._side(sol.x, pivot) * self.side > 0, "the reference changed branch"
        return sol.x

    def pin_and_rate(self, q: float, guess: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """C and C' = dC/dq: n·C' = 0, u·C' = 0, w·C' = w·P_j' with u = Π(C − P_b) and
        w = Π(C − P_j)."""
        c = self.pin(q, guess)
        pivot, dpivot = self.coupler_at(q)
        w = self.plane @ (c - pivot)
        dc = np.linalg.solve(self.jacobian(c, pivot), np.array([0.0, 0.0, 2.0 * w @ dpivot]))
        return c, dc

    def track(self, qs: np.ndarray) -> np.ndarray:
        """(M, 3) pins at the angles ``qs`` in order, continued from the drawing in steps of at
        most MAX_STEP with a first-order predictor."""
        q_now, c_now = self.q_drawn, self.pin_drawn.copy()
        _, dc_now = self.pin_and_rate(q_now, c_now)
        pins = []
        for q_next in np.asarray(qs, dtype=float):
            steps = max(1, math.ceil(abs(q_next - q_now) / MAX_STEP))
            for q in np.linspace(q_now, q_next, steps + 1)[1:]:
                c_now, dc_now = self.pin_and_rate(float(q), c_now + dc_now * (q - q_now))
                q_now = float(q)
            pins.append(c_now)
        return np.array(pins)


# --- the reference machine -------------------------------------------------------------------


@dataclass(frozen=True)
class Body:
    """A rigid body in a frame: mass, centre of mass (3,), inertia about it (3, 3)."""

    mass: float
    com: np.ndarray
    inertia: np.ndarray


@dataclass(frozen=True)
class FourBar:
    """The linkage of cylinder ``name`` on the joint of q index ``joint`` (its parent:
    ``joint − 1``), the independent column ``column``: A, P_b and the drawn pin on the parent
    link, the coupler's pivot on the child link (each in its link's frame)."""

    name: str
    joint: int
    column: int
    base: np.ndarray
    rocker: np.ndarray
    coupler: np.ndarray
    pin: np.ndarray
    q_drawn: float
    rocker_body: Body | None
    coupler_body: Body | None
    rod_end: tuple[str, np.ndarray] | None = None
    """The bracket the rod end is on and its drawn point on the parent link; None: the pin."""


@dataclass(frozen=True)
class TwoPointCylinder:
    """A cylinder from a point on one link to a point on another (links by q index)."""

    name: str
    column: int
    base_link: int
    base: np.ndarray
    rod_link: int
    rod: np.ndarray


Pose = tuple[float, np.ndarray, np.ndarray, np.ndarray]
"""(mass, centre of mass in the world, body axes in the world (3, 3), inertia in body axes)."""


@dataclass
class Machine:
    """A serial chain: joint k's frame is ``placements[k]`` (in joint k − 1's frame, at zero)
    turned about its own ``axes[k]`` by q_k; every body in its joint's frame; q = G q_ind.

    Every link frame is its joint's frame (modified DH; URDF links with origin-less frames).
    """

    placements: list[np.ndarray]
    axes: list[np.ndarray]
    G: np.ndarray
    bodies: list[tuple[int, Body]]
    gravity: np.ndarray
    fourbars: list[FourBar]
    cylinders: list[TwoPointCylinder] = field(default_factory=list)
    loops: list[Loop] = field(init=False)

    def __post_init__(self) -> None:
        self.loops = [self._loop(fb) for fb in self.fourbars]

    def _loop(self, fb: FourBar) -> Loop:
        P, a = self.placements[fb.joint], self.axes[fb.joint]
        n, o = P[:3, :3] @ a, P[:3, 3]

        def coupler_at(q: float) -> tuple[np.ndarray, np.ndarray]:
            pivot = apply(P, rotation(a, q) @ fb.coupler)
            return pivot, np.cross(n, pivot - o)

        return Loop(fb.rocker, coupler_at, fb.pin, fb.q_drawn, n)

    def index(self, name: str) -> int:
        return [fb.name for fb in self.fourbars].index(name)

    def track(self, q_ind: np.ndarray) -> np.ndarray:
        """(N, F, 3) every linkage's pin along (N, n_ind) positions, continued from its
        drawing sample to sample: the guesses for everything else at those samples."""
        pairs = zip(self.fourbars, self.loops, strict=True)
        return np.stack([loop.track(q_ind[:, fb.column]) for fb, loop in pairs], axis=1)

    @property
    def n_ind(self) -> int:
        return self.G.shape[1]

    def frames(self, q_ind: np.ndarray) -> list[np.ndarray]:
        """World transforms of every joint's frame (the base is the world)."""
        q = self.G @ q_ind
        T, out = np.eye(4), []
        for P, a, qk in zip(self.placements, self.axes, q, strict=True):
            T = T @ P @ homogeneous(rotation(a, qk))
            out.append(T)
        return out

    def parent_frame(self, frames: list[np.ndarray], joint: int) -> np.ndarray:
        return np.eye(4) if joint == 0 else frames[joint - 1]

    def bracket_poses(self, frames: list[np.ndarray], f: int, q_joint: float, c: np.ndarray):
        """Linkage f's brackets: each body's frame at its pivot, x towards the pin C, z along
        the axis (in the parent link's frame, then the world's)."""
        fb, loop = self.fourbars[f], self.loops[f]
        Tp = self.parent_frame(frames, fb.joint)
        pivot, _ = loop.coupler_at(q_joint)
        poses = []
        for origin, body in ((fb.rocker, fb.rocker_body), (pivot, fb.coupler_body)):
            if body is None:
                continue
            x = loop.plane @ (c - origin)
            x /= np.linalg.norm(x)
            R = np.column_stack([x, np.cross(loop.n, x), loop.n])
            poses.append(
                (body.mass, apply(Tp, origin + R @ body.com), Tp[:3, :3] @ R, body.inertia)
            )
        return poses

    def poses(self, q_ind: np.ndarray, guess: np.ndarray) -> list[Pose]:
        """Every body (links, load, brackets) at q_ind; the pins solved from ``guess`` (F, 3)."""
        frames = self.frames(q_ind)
        poses = [
            (b.mass, apply(frames[k], b.com), frames[k][:3, :3], b.inertia) for k, b in self.bodies
        ]
        for f, (fb, loop) in enumerate(zip(self.fourbars, self.loops, strict=True)):
            q_joint = float(q_ind[fb.column])
            poses += self.bracket_poses(frames, f, q_joint, loop.pin(q_joint, guess[f]))
        return poses

    def potential(self, q_ind: np.ndarray, guess: np.ndarray) -> float:
        return -sum(m * float(self.gravity @ p) for m, p, _, _ in self.poses(q_ind, guess))

    def kinetic(self, q_ind: np.ndarray, qd_ind: np.ndarray, guess: np.ndarray) -> float:
        """Σ ½ m v² + ½ ω·I ω, with v and Ṙ (ω̂ = Ṙ Rᵀ) differentiated along q + s q̇ at s = 0
        (central differences of order 4, step 1e-4 s)."""
        h = 1e-4
        at = {k: self.poses(q_ind + k * h * qd_ind, guess) for k in (-2, -1, 1, 2)}
        total = 0.0
        for i, (m, _, R, inertia) in enumerate(self.poses(q_ind, guess)):
            v = derivative4({k: at[k][i][1] for k in at}, h)
            Rd = derivative4({k: at[k][i][2] for k in at}, h)
            W = Rd @ R.T
            w = np.array([W[2, 1] - W[1, 2], W[0, 2] - W[2, 0], W[1, 0] - W[0, 1]]) / 2.0
            total += 0.5 * m * v @ v + 0.5 * w @ (R @ inertia @ R.T) @ w
        return total

    def gravity_forces(self, q_ind: np.ndarray, guess: np.ndarray) -> np.ndarray:
        """(n_ind,) ∂V/∂q_ind: what the drives must supply to hold the machine still."""
        return np.array(
            [
                derivative8(lambda h, j=j: self.potential(q_ind + h * unit(self.n_ind, j), guess))
                for j in range(self.n_ind)
            ]
        )

    def drive_forces(
        self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray, guess: np.ndarray
    ) -> np.ndarray:
        """(n_ind,) Lagrange: d/dt ∂T/∂q̇_j − ∂T/∂q_j + ∂V/∂q_j. T is quadratic in q̇, so
        ∂T/∂q̇_j is the exact central difference of step 1; its time derivative is taken along
        (q + s q̇, q̇ + s q̈), the motion's tangent."""
        out = self.gravity_forces(q, guess)
        for j in range(self.n_ind):
            e = unit(self.n_ind, j)

            def momentum(s: float, e: np.ndarray = e) -> float:
                qs, qds = q + s * qd, qd + s * qdd
                return (self.kinetic(qs, qds + e, guess) - self.kinetic(qs, qds - e, guess)) / 2

            out[j] += derivative4(momentum, 1e-3)
            out[j] -= derivative4(lambda h, e=e: self.kinetic(q + h * e, qd, guess), 1e-3)
        return out

    def energy_rate(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray, guess: np.ndarray):
        """d(T + V)/dt along the motion's tangent."""
        return derivative4(
            lambda s: (
                self.kinetic(q + s * qd, qd + s * qdd, guess) + self.potential(q + s * qd, guess)
            ),
            1e-3,
        )

    def fourbar_length(self, name: str, q_ind: np.ndarray, guess: np.ndarray) -> tuple:
        """Linkage ``name``'s cylinder: L and dL/dq at q_ind (``guess``: (F, 3) pins); with
        the rod end on a bracket, dL/dq by central differences of order 8 of L(q), each L
        from the loop solved anew."""
        f = self.index(name)
        fb, loop = self.fourbars[f], self.loops[f]
        q = float(q_ind[fb.column])
        c, dc = loop.pin_and_rate(q, guess[f])
        if fb.rod_end is None:
            span = c - fb.base
            length = float(np.linalg.norm(span))
            return length, float(span @ dc) / length

        def at(h: float) -> float:
            pin = loop.pin(q + h, c + dc * h) if h else c
            return float(np.linalg.norm(self.rod_end_at(f, q + h, pin) - fb.base))

        return at(0.0), derivative8(at)

    def rod_end_at(self, f: int, q_joint: float, c: np.ndarray) -> np.ndarray:
        """Linkage f's rod end with its pin at C: the drawn point turned with its bracket
        about the bracket's pivot, by the angle between the bracket's drawn and present
        directions (pivot to pin, across the axis)."""
        fb, loop = self.fourbars[f], self.loops[f]
        assert fb.rod_end is not None
        bracket, drawn = fb.rod_end
        if bracket == "rocker":
            drawn_pivot = pivot = fb.rocker
        else:
            drawn_pivot, pivot = loop.coupler_at(fb.q_drawn)[0], loop.coupler_at(q_joint)[0]
        before = loop.plane @ (loop.pin_drawn - drawn_pivot)
        after = loop.plane @ (c - pivot)
        angle = math.atan2(float(loop.n @ np.cross(before, after)), float(before @ after))
        return pivot + rotation(loop.n, angle) @ (drawn - drawn_pivot)

    def cylinder_length(self, cyl: TwoPointCylinder, q_ind: np.ndarray) -> float:
        frames = self.frames(q_ind)
        a = apply(self.parent_frame(frames, cyl.base_link + 1), cyl.base)
        b = apply(frames[cyl.rod_link], cyl.rod)
        return float(np.linalg.norm(b - a))


def unit(n: int, j: int) -> np.ndarray:
    e = np.zeros(n)
    e[j] = 1.0
    return e


def derivative4(f: Any, h: float) -> Any:
    """f'(0) by central differences of order 4 (``f`` a function, or its values at ±h, ±2h)."""
    v = f if isinstance(f, dict) else {k: f(k * h) for k in (-2, -1, 1, 2)}
    return (v[-2] - 8.0 * v[-1] + 8.0 * v[1] - v[2]) / (12.0 * h)


def derivative8(f: Callable[[float], float], h: float = 1e-3) -> float:
    """f'(0) by central differences of order 8."""
    weights = (4 / 5, -1 / 5, 4 / 105, -1 / 280)
    return sum(w * (f(k * h) - f(-k * h)) for k, w in enumerate(weights, start=1)) / h


# --- the crane of the data file, as the reference reads it -----------------------------------


def _mass(spec: dict[str, Any] | None) -> Body | None:
    if spec is None:
        return None
    assert set(spec) <= {"name", "mass", "com", "box"}, spec
    mass = si(spec["mass"])
    return Body(mass, vec(spec.get("com", ["0 m"] * 3)), box_inertia(mass, vec(spec["box"])))


def crane_reference(machine: dict[str, Any], task: dict[str, Any]) -> Machine:
    """The modified-DH crane: T(k−1, k) = Rx(α) Tx(a) Rz(q) Tz(d), bodies in link frames, the
    load on the last link, the couplings as G, the four-bar and two-point cylinders."""
    assert machine["dh"]["convention"] == "modified"
    rows = machine["dh"]["joints"]
    names: dict[str, int] = {}
    placements, bodies = [], []
    for k, row in enumerate(rows):
        assert set(row) <= {"name", "a", "alpha", "d", "limits", "body"}, row  # no offsets
        names[row["name"]] = names[row["body"]["name"]] = k
        placements.append(
            homogeneous(rotation(X, si(row["alpha"])))
            @ homogeneous(p=(si(row["a"]), 0.0, 0.0))
            @ homogeneous(p=(0.0, 0.0, si(row["d"])))
        )
        bodies.append((k, _mass(row["body"])))
    if task.get("load") is not None:
        bodies.append((len(rows) - 1, _mass(task["load"])))
    coupled = {c["joint"]: c for c in machine.get("couplings", [])}
    independent = [r["name"] for r in rows if r["name"] not in coupled]
    G = np.zeros((len(rows), len(independent)))
    for k, row in enumerate(rows):
        if row["name"] in coupled:
            assert si(coupled[row["name"]].get("offset", "0 deg")) == 0.0
            for master, factor in coupled[row["name"]]["masters"].items():
                G[k, independent.index(master)] = float(factor)
        else:
            G[k, independent.index(row["name"])] = 1.0
    fourbars, cylinders = [], []
    for act in machine["actuators"]:
        if act["type"] == "cylinder_fourbar":
            k, link = names[act["joint"]], act["linkage"]
            assert names[act["base_end"]["link"]] == k - 1
            assert names[link["rocker"]["pivot"]["link"]] == names[link["pin"]["link"]] == k - 1
            assert names[link["coupler"]["pivot"]["link"]] == k
            fourbar = FourBar(
                name=act["name"],
                joint=k,
                column=independent.index(act["joint"]),
                base=vec(act["base_end"]["point"]),
                rocker=vec(link["rocker"]["pivot"]["point"]),
                coupler=vec(link["coupler"]["pivot"]["point"]),
                pin=vec(link["pin"]["point"]),
                q_drawn=si(link.get("drawn_at", "0 deg")),
                rocker_body=_mass(link["rocker"].get("body")),
                coupler_body=_mass(link["coupler"].get("body")),
                rod_end=None
                if "rod_end" not in link
                else (link["rod_end"]["bracket"], vec(link["rod_end"]["point"])),
            )
            assert "rod_end" not in link or names[link["rod_end"]["link"]] == k - 1
            assert all("frame" not in link[b] for b in ("rocker", "coupler"))
            fourbars.append(fourbar)
        elif act["type"] == "cylinder":
            cylinders.append(
                TwoPointCylinder(
                    act["name"],
                    independent.index(act["joint"]),
                    names[act["base_end"]["link"]],
                    vec(act["base_end"]["point"]),
                    names[act["rod_end"]["link"]],
                    vec(act["rod_end"]["point"]),
                )
            )
    gravity = np.array([0.0, 0.0, -si(machine["gravity"])])
    return Machine(placements, [Z] * len(rows), G, bodies, gravity, fourbars, cylinders)


def _files() -> tuple[dict[str, Any], dict[str, Any]]:
    machine = parse_yaml(MACHINE_FILE.read_text(), str(MACHINE_FILE))
    task = parse_yaml(TASK_FILE.read_text(), str(TASK_FILE))
    return machine, task


def _case(machine: dict[str, Any], task: dict[str, Any], source: str = str(MACHINE_FILE)) -> Case:
    spec = machine_from_dict(copy.deepcopy(machine), source)
    return case_from_specs(spec, task_from_dict(copy.deepcopy(task), str(TASK_FILE)), source)


@dataclass
class Run:
    """A case, its reference, a trajectory, hydrotraj's result, and the reference's pins."""

    case: Case
    ref: Machine
    trajectory: Trajectory
    result: Result
    pins: np.ndarray

    def column(self, name: str) -> int:
        return self.case.plant.independent_names.index(name)


def _run(machine: dict[str, Any], task: dict[str, Any], duration: float) -> Run:
    case = _case(machine, task)
    ref = crane_reference(machine, task)
    trajectory = case.trajectory(duration)
    result = evaluate(case.plant, case.params, trajectory)
    return Run(case, ref, trajectory, result, ref.track(trajectory.q))


@pytest.fixture(scope="module")
def crane() -> Run:
    """The data file's crane along the example task at 6 s (1201 samples)."""
    return _run(*_files(), 6.0)


def _drive_names(run: Run) -> list[str]:
    """The actuator driving each independent joint, in column order."""
    by_joint = {a.joint: a.name for a in run.case.plant.actuators}
    return [by_joint[j] for j in run.case.plant.independent_names]


def _assert_rel(actual: np.ndarray, expected: np.ndarray, rtol: float) -> float:
    """Element-wise agreement to ``rtol``; returns the largest relative error."""
    np.testing.assert_allclose(actual, expected, rtol=rtol)
    return float(np.max(np.abs(np.asarray(actual) / np.asarray(expected) - 1.0)))


def _assert_scaled(actual: np.ndarray, expected: np.ndarray, rtol: float) -> None:
    """Agreement to ``rtol`` of each column's largest magnitude (columns through zero), or of
    a thousandth of the largest of all where a column is all but zero (the static torques of
    the vertical slew and rotator axes)."""
    scale = np.max(np.abs(expected), axis=0)
    scale = np.maximum(scale, 1e-3 * scale.max())
    assert np.all(np.abs(actual - expected) <= rtol * scale), (actual - expected) / scale


# --- 1a. statics -----------------------------------------------------------------------------


def test_static_force_is_the_gravity_gradient_over_the_lever(crane: Run) -> None:
    # At every 40th sample of the example trajectory (31 poses, jib −57 deg … −118 deg), the
    # static columns against the reference: drive_static = ∂V/∂q for every independent joint,
    # force_static = τ_jib / (dL/dq) for the four-bar, and the static pressure from it,
    # p = F / (η_m A_piston) for a pushing cylinder (η_m = 0.95, bore 80 mm, no return pressure).
    ref, result, j = crane.ref, crane.result, crane.column("jib")
    jib = result.actuators["jib_cylinder"]
    samples = np.arange(0, len(crane.trajectory.t), 40)
    expected_drive, expected_force, expected_length = [], [], []
    for i in samples:
        q, pin = crane.trajectory.q[i], crane.pins[i]
        tau = ref.gravity_forces(q, pin)
        length, lever = ref.fourbar_length("jib_cylinder", q, pin)
        expected_drive.append(tau)
        expected_force.append(tau[j] / lever)
        expected_length.append(length)
    expected_force = np.array(expected_force)
    _assert_scaled(result.dynamics.drive_static[samples], np.array(expected_drive), FORCE_RTOL)
    _assert_rel(jib.force_static[samples], expected_force, FORCE_RTOL)
    np.testing.assert_allclose(jib.length[samples], expected_length, rtol=1e-12)
    assert np.all(expected_force > 0)  # pushing all along
    area = math.pi * 0.080**2 / 4
    _assert_rel(jib.pressure_static[samples], expected_force / (0.95 * area), FORCE_RTOL)


def test_the_brackets_weigh_on_the_jib_and_the_boom(crane: Run) -> None:
    # The check above is sensitive to the brackets: without their 35 kg the reference's static
    # forces differ from hydrotraj's by far more than the tolerance (the rocker rides on the
    # boom, so the boom's drive carries it too).
    machine, task = _files()
    for bracket in ("rocker", "coupler"):
        del machine["actuators"][1]["linkage"][bracket]["body"]
    bare = crane_reference(machine, task)
    i = len(crane.trajectory.t) // 2
    q, pin = crane.trajectory.q[i], crane.pins[i]
    with_brackets = crane.result.dynamics.drive_static[i]
    without = bare.gravity_forces(q, pin)
    for name in ("boom", "jib"):
        k = crane.column(name)
        assert abs(without[k] / with_brackets[k] - 1.0) > 1e3 * FORCE_RTOL, name


def test_held_still_across_the_jibs_range(crane: Run) -> None:
    # The crane held still (q̇ = q̈ = 0) at poses across the jib's whole range, −165 deg … 0 deg,
    # as a given trajectory: the force and its static part are the same and are the reference's
    # τ_jib / (dL/dq).
    jib_angles = np.radians([-165.0, -140.0, -110.0, -80.0, -50.0, -25.0, -5.0, 0.0])
    q = np.column_stack(
        [
            np.radians(np.linspace(-60.0, 120.0, len(jib_angles))),  # slew
            np.radians(np.linspace(70.0, -5.0, len(jib_angles))),  # boom
            jib_angles,
            np.radians(np.linspace(0.0, 90.0, len(jib_angles))),  # rotator
        ]
    )
    rest = np.zeros_like(q)
    held = Trajectory.from_arrays(np.arange(len(q), dtype=float), q, rest, rest)
    result = evaluate(crane.case.plant, crane.case.params, held)
    jib = result.actuators["jib_cylinder"]
    ref, j = crane.ref, crane.column("jib")
    pins = ref.track(q)
    expected = []
    for qi, pin in zip(q, pins, strict=True):
        _, lever = ref.fourbar_length("jib_cylinder", qi, pin)
        expected.append(ref.gravity_forces(qi, pin)[j] / lever)
    np.testing.assert_array_equal(jib.force, jib.force_static)
    _assert_rel(jib.force, np.array(expected), FORCE_RTOL)


# --- 1b. dynamics ----------------------------------------------------------------------------


def test_dynamic_forces_obey_lagrange(crane: Run) -> None:
    # At every 100th sample of the example trajectory at 6 s: every drive against Lagrange's
    # equations of the reference (all bodies, brackets included), and the four-bar's force
    # against τ_jib / (dL/dq), to 1e-6 relative. The motion is fast enough for the dynamic part
    # to matter (it moves the jib force by more than 10 %).
    ref, result, j = crane.ref, crane.result, crane.column("jib")
    jib = result.actuators["jib_cylinder"]
    samples = np.arange(0, len(crane.trajectory.t), 100)
    drives, forces = [], []
    for i in samples:
        traj, pin = crane.trajectory, crane.pins[i]
        tau = ref.drive_forces(traj.q[i], traj.qd[i], traj.qdd[i], pin)
        _, lever = ref.fourbar_length("jib_cylinder", traj.q[i], pin)
        drives.append(tau)
        forces.append(tau[j] / lever)
    _assert_scaled(result.dynamics.drive[samples], np.array(drives), FORCE_RTOL)
    _assert_rel(jib.force[samples], np.array(forces), FORCE_RTOL)
    dynamic = np.abs(jib.force - jib.force_static) / np.abs(jib.force)
    assert dynamic.max() > 0.1


def test_actuator_power_is_the_rate_of_energy() -> None:
    # With every efficiency 1, what the actuators deliver is what the machine's energy gains:
    # Σ F · dL/dt over the cylinders (dL/dt from the reference's own L(q): the loop for the
    # four-bar, the two points for the lift cylinder) + Σ torque · q̇ over the motors
    # = d(T + V)/dt of the reference, at every 100th sample, to 1e-6 of the largest power.
    machine, task = _files()
    for act in machine["actuators"]:
        for key in ("eta_m", "eta_v"):
            if key in act:
                act[key] = 1.0
    run = _run(machine, task, 6.0)
    ref, traj, result = run.ref, run.trajectory, run.result
    linkages = [fb.name for fb in ref.fourbars]
    two_point = {c.name: c for c in ref.cylinders}
    assert set(_drive_names(run)) == {*linkages, *two_point, "slew_motor", "rotator_motor"}
    samples = np.arange(0, len(traj.t), 100)
    delivered, gained = [], []
    for i in samples:
        q, qd, pin = traj.q[i], traj.qd[i], run.pins[i]
        power = 0.0
        for name, column in zip(_drive_names(run), range(ref.n_ind), strict=True):
            force = result.actuators[name].force
            if name in linkages:
                _, lever = ref.fourbar_length(name, q, pin)
                power += force[i] * lever * qd[column]
            elif name in two_point:
                e, cyl = unit(ref.n_ind, column), two_point[name]
                lever = derivative8(lambda h, e=e, q=q, c=cyl: ref.cylinder_length(c, q + h * e))
                power += force[i] * lever * qd[column]
            else:  # a motor: its torque is the joint's drive
                power += result.dynamics.drive[i, column] * qd[column]
        delivered.append(power)
        gained.append(ref.energy_rate(q, qd, traj.qdd[i], pin))
    delivered, gained = np.array(delivered), np.array(gained)
    scale = np.max(np.abs(gained))
    assert scale > 1e4  # tens of kW: a meaningful check
    np.testing.assert_allclose(delivered, gained, rtol=0.0, atol=FORCE_RTOL * scale)


def _plane_pin(rocker: np.ndarray, pivot: np.ndarray, l1: float, l2: float, side: int):
    """Where brackets of l1 (from ``rocker``) and l2 (from ``pivot``) meet in a plane, on the
    ``side`` (+1: left of rocker → pivot)."""
    d = pivot - rocker
    D = float(np.linalg.norm(d))
    a = (l1 * l1 - l2 * l2 + D * D) / (2 * D)
    h = math.sqrt(l1 * l1 - a * a)
    return rocker + a * d / D + side * h * np.array([-d[1], d[0]]) / D


def _with_lift_linkage(machine: dict[str, Any]) -> dict[str, Any]:
    """The crane with its lift cylinder driving the boom through a four-bar too. Drawn in the
    boom joint's plane (x, y) at q = 0: A = (0.1, −1.2) (the file's base end), the rocker's
    pivot (0.4, −0.5), the coupler's (0.3, −0.3), brackets of 0.4 m meeting on the +1 side;
    on the column's link a plane point is (x + 0.3, 0, y) (the boom joint is Rx(90°) Tx(0.3)).
    L runs 0.50 m … 1.09 m over the boom's −10 deg … 85 deg, the brackets never nearer a line
    than |sin| 0.47."""
    machine = copy.deepcopy(machine)
    rocker, coupler = np.array([0.4, -0.5]), np.array([0.3, -0.3])
    pin = _plane_pin(rocker, coupler, 0.4, 0.4, +1)

    def on_column(p: np.ndarray) -> list[str]:
        return u.m([float(p[0]) + 0.3, 0.0, float(p[1])])

    lift = machine["actuators"][0]
    assert lift["name"] == "lift_cylinder"
    del lift["rod_end"]
    lift.update(
        type="cylinder_fourbar",
        closed_length="0.50 m",  # a real cylinder: its stroke shorter than its closed length
        stroke="0.45 m",
        linkage={
            "rocker": {
                "pivot": {"link": "column", "point": on_column(rocker)},
                "body": {"mass": "10 kg", "com": u.m([0.2, 0.0, 0.01]),
                         "box": u.m([0.4, 0.06, 0.06])},
            },
            "coupler": {
                "pivot": {"link": "boom", "point": u.m([0.3, -0.3, 0.0])},
                "body": {"mass": "12 kg", "com": u.m([0.2, -0.01, 0.0]),
                         "box": u.m([0.4, 0.06, 0.05])},
            },
            "pin": {"link": "slew", "point": on_column(pin)},
        },
    )  # fmt: skip
    return machine


def test_two_linkages_on_one_machine() -> None:
    # The lift cylinder through a four-bar as well (its brackets on the column and the boom):
    # every static drive and both linkages' static forces at every 100th sample, and the
    # dynamic ones at every 200th, against the reference (which knows nothing of the order of
    # the brackets' joints in the model), to 1e-6 relative.
    machine, task = _files()
    run = _run(_with_lift_linkage(machine), task, 6.0)
    plant, ref, traj = run.case.plant, run.ref, run.trajectory
    assert [link.actuator for link in plant.linkages] == ["lift_cylinder", "jib_cylinder"]
    names = ("lift_cylinder", "jib_cylinder")
    for every, forces in ((100, "force_static"), (200, "force")):
        samples = np.arange(0, len(traj.t), every)
        drives, expected = [], {name: [] for name in names}
        for i in samples:
            q, pin = traj.q[i], run.pins[i]
            if forces == "force_static":
                tau = ref.gravity_forces(q, pin)
            else:
                tau = ref.drive_forces(q, traj.qd[i], traj.qdd[i], pin)
            drives.append(tau)
            for name in names:
                _, lever = ref.fourbar_length(name, q, pin)
                column = ref.fourbars[ref.index(name)].column
                expected[name].append(tau[column] / lever)
        dyn = run.result.dynamics
        drive = dyn.drive_static if forces == "force_static" else dyn.drive
        _assert_scaled(drive[samples], np.array(drives), FORCE_RTOL)
        for name in names:
            actual = getattr(run.result.actuators[name], forces)[samples]
            _assert_rel(actual, np.array(expected[name]), FORCE_RTOL)


def _standard(machine: dict[str, Any]) -> dict[str, Any]:
    """The same crane as a standard-DH table (as in tests/plant/test_chain.py): standard link
    frame i is modified frame i moved by Tx(a) Rx(alpha) with the next modified row's a and
    alpha, so rows become (d_i, a_{i+1}, alpha_{i+1}), and every centre of mass, box and
    attachment moves into its standard frame: p_std = Rx(alpha)ᵀ (p_mod − (a, 0, 0)), a box
    (x, y, z) turned by Rx(90 deg) has edges (x, z, y)."""
    machine = copy.deepcopy(machine)
    rows = machine["dh"]["joints"]
    machine["dh"]["convention"] = "standard"
    after = [(si(r["a"]), si(r["alpha"])) for r in rows[1:]] + [(0.0, 0.0)]
    moves = {}
    for row, (a, alpha) in zip(rows, after, strict=True):
        moves[row["name"]] = moves[row["body"]["name"]] = (a, alpha)

    def moved(link: str, point: list[Any]) -> list[str]:
        a, alpha = moves[link]
        p = rotation(X, alpha).T @ (vec(point) - np.array([a, 0.0, 0.0]))
        return u.m([float(c) + 0.0 for c in np.round(p, 15)])

    for row, (a, alpha) in zip(rows, after, strict=True):
        assert alpha in (0.0, math.pi / 2)
        row.update(a=u.m(a), alpha=u.rad(alpha))
        body = row["body"]
        body["com"] = moved(row["name"], body["com"])
        if alpha:
            x, y, z = body["box"]
            body["box"] = [x, z, y]
    for act in machine["actuators"]:
        ends = [act.get("base_end"), act.get("rod_end")]
        if "linkage" in act:
            linkage = act["linkage"]
            ends += [linkage["rocker"]["pivot"], linkage["coupler"]["pivot"], linkage["pin"]]
        for end in filter(None, ends):
            end["point"] = moved(end["link"], end["point"])
    return machine


def test_a_standard_dh_table_gives_the_same_forces(crane: Run) -> None:
    # The builder places the linkage from the parent's and the child's link frames, whichever
    # the convention: the crane written as a standard-DH table has the same lengths, forces
    # and drives along the same trajectory, to round-off (measured ~3e-15; asserted 1e-12).
    machine, task = _files()
    case = _case(_standard(machine), task)
    result = evaluate(case.plant, case.params, crane.trajectory)
    for name in ("jib_cylinder", "lift_cylinder"):
        for part in ("length", "force", "force_static"):
            expected = getattr(crane.result.actuators[name], part)
            np.testing.assert_allclose(getattr(result.actuators[name], part), expected, rtol=1e-12)
    for part in ("drive", "drive_static"):
        _assert_scaled(getattr(result.dynamics, part), getattr(crane.result.dynamics, part), 1e-12)


# --- 1c. a URDF arm: an unaligned axis, pivots off the plane, a drawing at −0.5 rad ----------

ARM_AXIS = np.array([0.0, 0.6, 0.8])
"""The jib's axis in its own frame: a Pinocchio RevoluteUnaligned joint."""
ARM_JIB_ORIGIN = (np.array([3.0, 0.0, 0.0]), (0.2, 0.0, 0.0))
"""The jib joint's origin in the boom's frame: xyz and rpy (a roll of 0.2 rad)."""
ARM_DRAWN = -0.5


def _arm_points() -> dict[str, np.ndarray]:
    """The arm's linkage in the jib joint's frame: the plane's directions e1 = x, e2 = n × x,
    every point off the rocker's plane along n. The drawn pin is where brackets of 0.4 m and
    0.5 m meet on the −1 side, then moved 0.07 m along the axis (which must not matter)."""
    e1 = X
    e2 = np.cross(ARM_AXIS, e1)

    def at(x: float, y: float, z: float) -> np.ndarray:
        return x * e1 + y * e2 + z * ARM_AXIS

    rocker, coupler, base = at(-0.3, -0.1, 0.05), at(0.2, 0.1, -0.04), at(-1.8, -0.3, 0.1)
    pivot = rotation(ARM_AXIS, ARM_DRAWN) @ coupler
    b, c = np.array([rocker @ e1, rocker @ e2]), np.array([pivot @ e1, pivot @ e2])
    d = c - b
    D = float(np.linalg.norm(d))
    a = (0.4**2 - 0.5**2 + D * D) / (2 * D)
    h = math.sqrt(0.4**2 - a * a)
    pin2 = b + a * d / D - h * np.array([-d[1], d[0]]) / D
    pin = at(pin2[0], pin2[1], 0.05 + 0.07)
    return {"rocker": rocker, "coupler": coupler, "base": base, "pin": pin}


def _rpy(roll: float, pitch: float, yaw: float) -> np.ndarray:
    return rotation(Z, yaw) @ rotation(Y, pitch) @ rotation(X, roll)


ARM_BODIES = {
    # link: (mass, com, (ixx, iyy, izz, ixy, ixz, iyz))
    "boom_link": (300.0, (1.5, 0.0, 0.1), (5.0, 200.0, 201.0, 0.0, 1.0, 0.0)),
    "jib_link": (200.0, (1.2, 0.1, -0.05), (3.0, 100.0, 101.0, 0.5, 0.0, 0.2)),
}
ARM_ROCKER = (15.0, (0.2, 0.03, 0.02), (0.02, 0.2, 0.21, 0.004, 0.002, 0.001))
ARM_COUPLER = (20.0, (0.25, -0.02, 0.03), (0.5, 0.08, 0.06))  # a box


def _arm_lift() -> dict[str, np.ndarray]:
    """The arm's lift linkage, on the base (the boom's parent is the world): the lift linkage
    of _with_lift_linkage drawn in the boom joint's plane, whose directions are x and
    y × x = −z (the boom turns about y), so a plane point (a, b) is (a, 0, −b) + (0, 0, 1.5) on
    the base, the coupler's (a, 0, −b) on the boom."""
    rocker, coupler = np.array([0.4, -0.5]), np.array([0.3, -0.3])
    pin = _plane_pin(rocker, coupler, 0.4, 0.4, +1)
    lift = np.array([0.0, 0.0, 1.5])

    def at(p: np.ndarray) -> np.ndarray:
        return np.array([p[0], 0.0, -p[1]])

    return {
        "base": at(np.array([0.1, -1.2])) + lift,
        "rocker": at(rocker) + lift,
        "coupler": at(coupler),
        "pin": at(pin) + lift,
    }


ARM_LIFT = _arm_lift()
ARM_LIFT_ROCKER = (10.0, (0.2, 0.01, 0.0), (0.4, 0.06, 0.06))  # boxes
ARM_LIFT_COUPLER = (12.0, (0.2, 0.0, 0.01), (0.4, 0.06, 0.05))


def _box_body(spec: tuple) -> Body:
    mass, com, edges = spec
    return Body(mass, np.array(com), box_inertia(mass, np.array(edges)))


def _tensor(values: tuple[float, ...]) -> np.ndarray:
    ixx, iyy, izz, ixy, ixz, iyz = values
    return np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])


def _arm_files(folder: Path) -> Path:
    """The arm's URDF and machine file in ``folder``; returns the machine file."""

    def inertial(mass: float, com: tuple, inertia: tuple) -> str:
        names = ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")
        tensor = " ".join(f'{k}="{v!r}"' for k, v in zip(names, inertia, strict=True))
        xyz = " ".join(repr(float(c)) for c in com)
        return (
            f'<inertial><origin xyz="{xyz}" rpy="0 0 0"/><mass value="{mass!r}"/>'
            f"<inertia {tensor}/></inertial>"
        )

    xyz, rpy = ARM_JIB_ORIGIN
    text = f"""<?xml version="1.0"?>
<robot name="arm">
  <link name="base"/>
  <link name="boom_link">{inertial(*ARM_BODIES["boom_link"])}</link>
  <joint name="boom" type="revolute">
    <parent link="base"/><child link="boom_link"/>
    <origin xyz="0 0 1.5" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="1.5" effort="1e6" velocity="10"/>
  </joint>
  <link name="jib_link">{inertial(*ARM_BODIES["jib_link"])}</link>
  <joint name="jib" type="revolute">
    <parent link="boom_link"/><child link="jib_link"/>
    <origin xyz="{" ".join(repr(float(c)) for c in xyz)}" rpy="{" ".join(map(repr, rpy))}"/>
    <axis xyz="{" ".join(repr(float(c)) for c in ARM_AXIS)}"/>
    <limit lower="-2.5" upper="0.5" effort="1e6" velocity="10"/>
  </joint>
</robot>
"""
    (folder / "arm.urdf").write_text(text)
    points = _arm_points()
    to_boom = homogeneous(_rpy(*rpy), xyz)
    m, rocker_i = ARM_ROCKER[0], ARM_ROCKER[2]
    machine = {
        "name": "URDF arm with a four-bar",
        "gravity": "9.81 m/s^2",
        "urdf": {"file": "arm.urdf"},
        "actuators": [
            {
                "name": "lift",
                "type": "cylinder_fourbar",
                "joint": "boom",
                "base_end": {"link": "base", "point": u.m(ARM_LIFT["base"])},
                "linkage": {
                    "rocker": {
                        "pivot": {"link": "base", "point": u.m(ARM_LIFT["rocker"])},
                        "body": {
                            "mass": "10 kg",
                            "com": u.m(ARM_LIFT_ROCKER[1]),
                            "box": u.m(ARM_LIFT_ROCKER[2]),
                        },
                    },
                    "coupler": {
                        "pivot": {"link": "boom_link", "point": u.m(ARM_LIFT["coupler"])},
                        "body": {
                            "mass": "12 kg",
                            "com": u.m(ARM_LIFT_COUPLER[1]),
                            "box": u.m(ARM_LIFT_COUPLER[2]),
                        },
                    },
                    "pin": {"link": "base", "point": u.m(ARM_LIFT["pin"])},
                },
                "bore": "100 mm",
                "rod": "60 mm",
                "closed_length": "0.75 m",
                "stroke": "0.7 m",
                "relief_pressure": "300 bar",
            },
            {
                "name": "fold",
                "type": "cylinder_fourbar",
                "joint": "jib",
                "base_end": {"link": "boom_link", "point": u.m(apply(to_boom, points["base"]))},
                "linkage": {
                    "rocker": {
                        "pivot": {
                            "link": "boom_link",
                            "point": u.m(apply(to_boom, points["rocker"])),
                        },
                        "body": {
                            "mass": u.kg(m),
                            "com": u.m(ARM_ROCKER[1]),
                            "inertia": {
                                k: u.kg_m2(v)
                                for k, v in zip(
                                    ("ixx", "iyy", "izz", "ixy", "ixz", "iyz"),
                                    rocker_i,
                                    strict=True,
                                )
                            },
                        },
                    },
                    "coupler": {
                        "pivot": {"link": "jib_link", "point": u.m(points["coupler"])},
                        "body": {
                            "mass": u.kg(ARM_COUPLER[0]),
                            "com": u.m(ARM_COUPLER[1]),
                            "box": u.m(ARM_COUPLER[2]),
                        },
                    },
                    "pin": {"link": "boom_link", "point": u.m(apply(to_boom, points["pin"]))},
                    "drawn_at": u.rad(ARM_DRAWN),
                },
                "bore": "80 mm",
                "rod": "45 mm",
                "closed_length": "1.6 m",
                "stroke": "1.5 m",
                "relief_pressure": "300 bar",
            },
        ],
    }
    path = folder / "machine.yaml"
    path.write_text(yaml.safe_dump(machine, sort_keys=False))
    return path


def arm_reference() -> Machine:
    """The arm by its URDF: joint k's frame is origin(xyz, rpy) turned about its axis."""
    xyz, rpy = ARM_JIB_ORIGIN
    points = _arm_points()
    to_boom = homogeneous(_rpy(*rpy), xyz)
    bodies = [
        (k, Body(m, np.array(com), _tensor(inertia)))
        for k, (m, com, inertia) in enumerate(ARM_BODIES.values())
    ]
    lift = FourBar(
        name="lift",
        joint=0,
        column=0,
        base=ARM_LIFT["base"],
        rocker=ARM_LIFT["rocker"],
        coupler=ARM_LIFT["coupler"],
        pin=ARM_LIFT["pin"],
        q_drawn=0.0,
        rocker_body=_box_body(ARM_LIFT_ROCKER),
        coupler_body=_box_body(ARM_LIFT_COUPLER),
    )
    fold = FourBar(
        name="fold",
        joint=1,
        column=1,
        base=apply(to_boom, points["base"]),
        rocker=apply(to_boom, points["rocker"]),
        coupler=points["coupler"],
        pin=apply(to_boom, points["pin"]),
        q_drawn=ARM_DRAWN,
        rocker_body=Body(ARM_ROCKER[0], np.array(ARM_ROCKER[1]), _tensor(ARM_ROCKER[2])),
        coupler_body=_box_body(ARM_COUPLER),
    )
    placements = [homogeneous(p=(0.0, 0.0, 1.5)), to_boom]
    return Machine(placements, [Y, ARM_AXIS], np.eye(2), bodies, -9.81 * Z, [lift, fold])


ARM_TASK = {
    "name": "fold and lift",
    "path": [
        {"name": "S", "joints": {"boom": "0.2 rad", "jib": "-0.3 rad"}},
        {"name": "E", "joints": {"boom": "0.8 rad", "jib": "-1.2 rad"}},
    ],
    "timing": {"times": ["0 s", "1.5 s"]},
    "trajectory": {"profile": "quintic", "sample_rate": "100 Hz"},
}


def test_urdf_arm_with_an_unaligned_axis(tmp_path: Path) -> None:
    # A two-joint URDF arm whose jib ("fold") turns about (0, 0.6, 0.8) in a frame rolled by
    # 0.2 rad, its linkage's pivots, base and drawn pin off the rocker's plane, drawn at
    # −0.5 rad, brackets with an off-axis centre of mass and a full inertia tensor; its boom
    # ("lift") turns about y and is driven through a linkage whose rocker is on the base.
    # Along a quintic move of 1.5 s, at every 15th sample: the static and dynamic drives and
    # both linkages' forces against the reference's ∂V/∂q and Lagrange's equations, to 1e-6
    # relative.
    machine = _arm_files(tmp_path)
    (tmp_path / "task.yaml").write_text(yaml.safe_dump(ARM_TASK, sort_keys=False))
    case = api.load_case(machine, tmp_path / "task.yaml")
    trajectory = case.trajectory(1.5)
    result = evaluate(case.plant, case.params, trajectory)
    ref = arm_reference()
    pins = ref.track(trajectory.q)
    samples = np.arange(0, len(trajectory.t), 15)
    names = ("lift", "fold")
    static, dynamic = [], []
    expected = {(name, part): [] for name in names for part in ("length", "force", "static")}
    for i in samples:
        q, qd, qdd, pin = trajectory.q[i], trajectory.qd[i], trajectory.qdd[i], pins[i]
        tau_static = ref.gravity_forces(q, pin)
        tau = ref.drive_forces(q, qd, qdd, pin)
        static.append(tau_static)
        dynamic.append(tau)
        for column, name in enumerate(names):
            length, lever = ref.fourbar_length(name, q, pin)
            expected[name, "length"].append(length)
            expected[name, "static"].append(tau_static[column] / lever)
            expected[name, "force"].append(tau[column] / lever)
    _assert_scaled(result.dynamics.drive_static[samples], np.array(static), FORCE_RTOL)
    _assert_scaled(result.dynamics.drive[samples], np.array(dynamic), FORCE_RTOL)
    for name in names:
        demand = result.actuators[name]
        np.testing.assert_allclose(demand.length[samples], expected[name, "length"], rtol=1e-12)
        _assert_rel(demand.force_static[samples], np.array(expected[name, "static"]), FORCE_RTOL)
        _assert_rel(demand.force[samples], np.array(expected[name, "force"]), FORCE_RTOL)
        assert np.max(np.abs(demand.force - demand.force_static) / np.abs(demand.force)) > 0.05


# --- 2. against a length table of the same loop ----------------------------------------------

TABLE_ROWS = 1000
"""Rows of the length table over the jib's range, −165 deg … 0 deg (h = 0.165 deg)."""
TABLE_RTOL = 1e-9
"""The table's interpolation error in the force along the example trajectory (max relative).
A force is drive / lever, and the C² cubic spline's lever dL/dq is O(h³) accurate inside the
table, so the error falls 8× each time the rows double. Measured against the four-bar:
250 rows 8.9e-9, 500 rows 1.1e-9, 1000 rows 1.4e-10, 2000 rows 1.8e-11 (then round-off,
~1e-11). The Richardson estimate of the 1000-row table's error from the 500- and 1000-row
tables, (1.1e-9 − 1.4e-10) / 7 = 1.4e-10, is what the four-bar shows: 1e-9 bounds the
1000-row table's error with a margin of 7, and the 500-row table's is checked at 8×."""


def _massless(machine: dict[str, Any]) -> dict[str, Any]:
    machine = copy.deepcopy(machine)
    for bracket in ("rocker", "coupler"):
        machine["actuators"][1]["linkage"][bracket].pop("body", None)
    return machine


def _tabled(machine: dict[str, Any], ref: Machine, rows: int) -> dict[str, Any]:
    """The machine with its four-bar replaced by a cylinder_table of the reference's L(q)."""
    machine = copy.deepcopy(machine)
    act = machine["actuators"][1]
    angles = np.linspace(math.radians(-165.0), 0.0, rows)
    jib = ref.fourbars[ref.index("jib_cylinder")]
    pins = ref.loops[ref.index("jib_cylinder")].track(angles[::-1])[::-1]
    lengths = np.linalg.norm(pins - jib.base, axis=1)
    del act["base_end"], act["linkage"]
    act["type"] = "cylinder_table"
    act["table"] = {"angle": u.rad(angles), "length": u.m(lengths)}
    return machine


@pytest.fixture(scope="module")
def tables() -> dict[str, Any]:
    """The massless four-bar and its tables of TABLE_ROWS / 2 and TABLE_ROWS rows, evaluated
    along the example task at 6 s."""
    machine, task = _files()
    massless = _massless(machine)
    ref = crane_reference(massless, task)
    runs = {"fourbar": massless, "coarse": _tabled(massless, ref, TABLE_ROWS // 2)}
    runs["fine"] = _tabled(massless, ref, TABLE_ROWS)
    out = {}
    # The four-bar's IK is the numerical search's (its brackets are no closed-form structure),
    # the tables' would be the closed form's, 1e-12 rad apart (the search's residual): the
    # same search for all, so that every run follows the same motion.
    with ik.numerical_only():
        for key, data in runs.items():
            case = _case(data, task)
            out[key] = evaluate(case.plant, case.params, case.trajectory(6.0))
    return out


def test_massless_brackets_give_the_forces_of_a_length_table(tables: dict[str, Any]) -> None:
    # With massless brackets the linkage only shapes L(q): the four-bar's forces are those of a
    # cylinder_table of the same loop (tabulated from the reference's solve), to the table's
    # interpolation error (TABLE_RTOL; see there), and its length to the spline's O(h⁴).
    four, coarse, fine = (
        tables[k].actuators["jib_cylinder"] for k in ("fourbar", "coarse", "fine")
    )
    err_fine = _assert_rel(fine.force, four.force, TABLE_RTOL)
    err_coarse = _assert_rel(coarse.force, four.force, 8 * TABLE_RTOL)
    # The difference falls with the table's spacing as h³ (a factor ~8 for half the spacing):
    # it is the table's, not one between the models. And the four-bar is within twice the
    # Richardson estimate of the fine table's error, max |F_fine − F_coarse| / 7.
    assert err_fine < err_coarse / 4
    estimate = np.max(np.abs(fine.force - coarse.force)) / 7
    assert np.max(np.abs(fine.force - four.force)) <= 2 * estimate
    _assert_rel(fine.force_static, four.force_static, TABLE_RTOL)
    _assert_rel(fine.length, four.length, 1e-10)
    _assert_rel(fine.pressure, four.pressure, TABLE_RTOL)
    # The other actuators see exactly the same machine.
    for name in ("lift_cylinder", "slew_motor", "rotator_motor"):
        np.testing.assert_allclose(
            tables["fine"].actuators[name].pressure,
            tables["fourbar"].actuators[name].pressure,
            rtol=1e-12,
        )


# --- 3. bad geometry -------------------------------------------------------------------------

PB_JIB = np.array([3.20 - 3.5, -0.10])
"""The rocker's pivot in the jib joint's plane (the boom frame moved by 3.5 m along x)."""
PC_JIB = np.array([0.20, 0.10])
Q_FAR = math.atan2(-PB_JIB[1], -PB_JIB[0]) - math.atan2(PC_JIB[1], PC_JIB[0])
"""Where the pivots are farthest apart, D_max = |P_b| + |p_c| = 0.5398 m: −8.13 deg."""
D_MAX = float(np.linalg.norm(PB_JIB) + np.linalg.norm(PC_JIB))


def _plane_rotation(q: float, p: np.ndarray) -> np.ndarray:
    c, s = math.cos(q), math.sin(q)
    return np.array([c * p[0] - s * p[1], s * p[0] + c * p[1]])


def _pivot_distance(q: np.ndarray) -> np.ndarray:
    return np.array([np.linalg.norm(_plane_rotation(x, PC_JIB) - PB_JIB) for x in q])


def _bad_machine(l1: float, l2: float, drawn: float) -> dict[str, Any]:
    """The crane with brackets of l1 and l2 (their pin drawn on the −1 side at ``drawn``)."""
    machine, _ = _files()
    pin = _plane_pin(PB_JIB, _plane_rotation(drawn, PC_JIB), l1, l2, -1)
    linkage = machine["actuators"][1]["linkage"]
    linkage["pin"] = {"link": "boom", "point": u.m([float(pin[0]) + 3.5, float(pin[1]), 0.0])}
    linkage["drawn_at"] = u.rad(drawn)
    return machine


def _sweep(jib: list[float], times: list[float]) -> dict[str, Any]:
    """A joint-space task of the bare crane: the jib through ``jib`` (rad) at ``times`` (s)."""
    return {
        "name": "jib sweep",
        "path": [
            {
                "name": f"P{i}",
                "joints": {"slew": "0 deg", "boom": "30 deg", "jib": u.rad(x), "rotator": "0 deg"},
            }
            for i, x in enumerate(jib)
        ],
        "timing": {"times": [u.quantity(t, "time") for t in times]},
        "trajectory": {"profile": "cubic-via", "sample_rate": "200 Hz"},
    }


BAD = {
    # Brackets reaching 0.95 D_max: closed where drawn (−60 deg), open from about −45 deg on
    # the way to −2 deg.
    "opens": (0.25, 0.95 * D_MAX - 0.25, [math.radians(-60.0), math.radians(-2.0)], [0.0, 3.0]),
    # Brackets reaching D_max (1 + 1e-9): closed everywhere, lined up near −8.13 deg, which the
    # sweep passes through at t = 2 s.
    "dead point": (
        0.25,
        D_MAX * (1 + 1e-9) - 0.25,
        [math.radians(-60.0), Q_FAR, math.radians(-60.0)],
        [0.0, 2.0, 4.0],
    ),
}


def _expected_failure(kind: str, case: Case) -> tuple[float, float]:
    """(t, jib angle in deg) of the first sample where the loop cannot close (pivot distance
    beyond l1 + l2) or the brackets are within 1e-3 (|sin|) of a line, by the law of cosines."""
    l1, l2, _, times = BAD[kind]
    trajectory = case.trajectory(times[-1])
    jib = trajectory.q[:, case.plant.independent_names.index("jib")]
    distance = _pivot_distance(jib)
    if kind == "opens":
        bad = distance > l1 + l2
    else:
        assert np.all(distance <= l1 + l2)
        cosine = (l1 * l1 + l2 * l2 - distance**2) / (2 * l1 * l2)
        sine = np.sqrt(np.clip(1.0 - cosine**2, 0.0, None))
        bad = sine < 1e-3
        assert sine[np.argmax(bad) - 1] > 1.01e-3  # the threshold is no matter of round-off
    assert bad.any() and not bad[0]
    first = int(np.argmax(bad))
    return float(trajectory.t[first]), math.degrees(jib[first])


def _assert_names_the_sample(message: str, t: float, angle_deg: float) -> None:
    times = [float(x) for x in re.findall(r"t = (-?\d+(?:\.\d+)?) ?s", message)]
    angles = [float(x) for x in re.findall(r"jib (-?\d+(?:\.\d+)?) ?(?:deg|°)", message)]
    assert times and angles, message
    assert times[0] == pytest.approx(t, abs=6e-4), message  # printed to the millisecond
    assert angles[0] == pytest.approx(angle_deg, abs=6e-3), message  # to 0.01 deg


@pytest.mark.parametrize("kind", list(BAD))
def test_bad_geometry_on_the_path_is_an_input_error(kind: str, tmp_path: Path) -> None:
    # A loop that opens on the path, and one that passes a dead point, are refused at the
    # check (not when the machine is built, since both close as drawn): an InputError naming
    # the machine file, the field actuators[1].linkage, the sample's time and the jib's angle
    # there, both computed here from the pivots' distance and the brackets' lengths.
    l1, l2, jib, times = BAD[kind]
    machine_file, task_file = tmp_path / "machine.yaml", tmp_path / "task.yaml"
    machine_file.write_text(yaml.safe_dump(_bad_machine(l1, l2, math.radians(-60.0))))
    task_file.write_text(yaml.safe_dump(_sweep(jib, times)))
    case = api.load_case(machine_file, task_file)
    t, angle = _expected_failure(kind, case)
    with pytest.raises(InputError) as err:
        api.check(case, times[-1])
    assert err.value.source == str(machine_file)
    assert err.value.field == "actuators[1].linkage"
    words = "cannot close" if kind == "opens" else "dead point"
    assert words in err.value.problem
    _assert_names_the_sample(err.value.problem, t, angle)

    cli = subprocess.run(
        [sys.executable, "-m", "hydrotraj", "check", str(machine_file), str(task_file)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert cli.returncode == 2, (cli.stdout, cli.stderr)
    text = " ".join(cli.stderr.split())
    assert "actuators[1].linkage" in text and words in text, text
    _assert_names_the_sample(text, t, angle)


def test_a_drawing_at_a_dead_point_is_refused_when_built(tmp_path: Path) -> None:
    # A drawing always closes (its pin gives the brackets' lengths), but a pin drawn 10 µm off
    # the line through the two pivots, halfway between them, has its brackets lined up as
    # drawn (|sin| of their angle 7e-5): building the machine refuses it at
    # actuators[1].linkage.
    machine, _ = _files()
    pivot = _plane_rotation(0.0, PC_JIB)
    d = pivot - PB_JIB
    middle = (PB_JIB + pivot) / 2 + 1e-5 * np.array([d[1], -d[0]]) / np.linalg.norm(d)
    machine["actuators"][1]["linkage"]["pin"]["point"] = u.m(
        [float(middle[0]) + 3.5, float(middle[1]), 0.0]
    )
    path = tmp_path / "machine.yaml"
    path.write_text(yaml.safe_dump(machine))
    with pytest.raises(InputError) as err:
        api.load_case(path, TASK_FILE)
    assert err.value.source == str(path)
    assert err.value.field == "actuators[1].linkage"
    assert "dead point" in err.value.problem


# --- drawings with no linkage in them, and stacked brackets ---------------------------------


@pytest.mark.parametrize(
    ("edit", "field"),
    [
        # The common pin on the rocker's pivot: a rocker of no length.
        (lambda link, act: link["pin"].update(point=["3.20 m", "-0.10 m", "0 m"]), "linkage.pin"),
        # The rocker's pivot on the coupler's (drawn at jib 0: boom 3.70 m, 0.10 m).
        (
            lambda link, act: link["rocker"]["pivot"].update(point=["3.70 m", "0.10 m", "0 m"]),
            "linkage.rocker.pivot",
        ),
        # The cylinder's base on the common pin: a cylinder of no length.
        (
            lambda link, act: act["base_end"].update(point=["3.504 m", "-0.360 m", "0 m"]),
            "base_end",
        ),
        # The coupler's pivot on the jib's axis: turning the jib would not move it.
        (
            lambda link, act: link["coupler"]["pivot"].update(point=["0 m", "0 m", "0.1 m"]),
            "linkage.coupler.pivot",
        ),
    ],
)
def test_a_drawing_whose_pins_coincide_is_refused_at_the_pin(edit: Any, field: str) -> None:
    machine, task = _files()
    act = machine["actuators"][1]
    edit(act["linkage"], act)
    with pytest.raises(InputError) as err:
        _case(machine, task)
    assert err.value.field == f"actuators[1].{field}"


def test_stacked_brackets_act_at_the_drawn_pins_height() -> None:
    """The rocker's pivot 0.3 m up the jib's axis (the brackets stacked), the pin and the
    base end where they were: the pin is a shaft, the rod acts at its drawn height, so the
    cylinder's length as drawn is still |pin − base| of the drawing, and, the axis being
    horizontal and parallel to the boom's, no static force changes (a mass moved along a
    horizontal axis turns nothing about it)."""
    machine, task = _files()
    flat = _run(machine, task, 6.0)
    stacked = copy.deepcopy(machine)
    stacked["actuators"][1]["linkage"]["rocker"]["pivot"]["point"] = ["3.20 m", "-0.10 m", "0.3 m"]
    raised = _run(stacked, task, 6.0)
    act = machine["actuators"][1]
    drawn = np.linalg.norm(vec(act["linkage"]["pin"]["point"]) - vec(act["base_end"]["point"]))
    geometry = raised.case.plant.linkages[0].geometry
    assert geometry.solve(np.array([0.0])).length[0] == pytest.approx(drawn, rel=1e-12)
    for name in ("jib_cylinder", "lift_cylinder"):
        a = flat.result.actuators[name].force_static
        b = raised.result.actuators[name].force_static
        assert _assert_rel(b, a, 1e-9) < 1e-9


# --- 4. linkages as drawings give them ------------------------------------------------------

ROD_OFFSET = 0.022
"""The rod end's distance from the common pin on its bracket (m), as on the PATU 655's tilt
cylinder."""
STATIC_RTOL = 1e-9


def _rod_end_machine(bracket: str) -> dict[str, Any]:
    """The data file's crane with the jib cylinder's rod end 22 mm off the common pin, on a
    bracket's plate: 60 deg from the bracket's line (pivot to pin), towards the boom's side."""
    machine, _ = _files()
    link = machine["actuators"][1]["linkage"]
    pin, rocker = vec(link["pin"]["point"]), vec(link["rocker"]["pivot"]["point"])
    coupler = vec(link["coupler"]["pivot"]["point"]) + np.array([3.5, 0.0, 0.0])  # at jib 0
    pivot = rocker if bracket == "rocker" else coupler
    along = (pin - pivot) / np.linalg.norm(pin - pivot)
    point = pin + ROD_OFFSET * (rotation(Z, math.radians(60.0)) @ along)
    link["rod_end"] = {"bracket": bracket, "link": "boom", "point": u.m(point)}
    return machine


POSES = np.radians(
    [
        # slew, boom, jib, rotator: three poses held still, the jib up, across and down.
        [20.0, 70.0, -30.0, 0.0],
        [-40.0, 30.0, -80.0, 45.0],
        [90.0, 10.0, -140.0, -30.0],
    ]
)


@pytest.mark.parametrize("bracket", ["rocker", "coupler"])
def test_a_rod_end_off_the_common_pin_against_the_reference(bracket: str) -> None:
    # Held still at three poses, the jib cylinder's static force with its rod end 22 mm off
    # the pin on a bracket is the reference's ∂V/∂q_jib over its dL/dq (the drawn point
    # turned with the bracket's own loop solve, differentiated numerically), to 1e-9
    # relative; its lengths to 1e-12. The offset matters: the force at the pin differs by
    # far more.
    machine, task = _files()
    off = _rod_end_machine(bracket)
    ref, at_pin = crane_reference(off, task), crane_reference(machine, task)
    rest = np.zeros_like(POSES)
    held = Trajectory.from_arrays(np.arange(3.0), POSES, rest, rest)
    results = {}
    for key, data in (("off", off), ("pin", machine)):
        case = _case(data, task)
        results[key] = evaluate(case.plant, case.params, held).actuators["jib_cylinder"]
    j = 2  # the jib's column
    pins = ref.track(POSES)
    expected, lengths, at_the_pin = [], [], []
    for q, pin in zip(POSES, pins, strict=True):
        tau = ref.gravity_forces(q, pin)
        length, lever = ref.fourbar_length("jib_cylinder", q, pin)
        expected.append(tau[j] / lever)
        lengths.append(length)
        at_the_pin.append(at_pin.gravity_forces(q, pin)[j] / at_pin.fourbar_length(
            "jib_cylinder", q, pin)[1])  # fmt: skip
    error = _assert_rel(results["off"].force_static, np.array(expected), STATIC_RTOL)
    np.testing.assert_allclose(results["off"].length, lengths, rtol=1e-12)
    _assert_rel(results["pin"].force_static, np.array(at_the_pin), STATIC_RTOL)
    shift = np.abs(np.array(expected) / np.array(at_the_pin) - 1.0)
    assert np.all(shift > 1e3 * STATIC_RTOL), shift
    assert error < STATIC_RTOL


def _parent_frame_body(ref: Machine, f: int, bracket: str) -> dict[str, Any]:
    """Linkage f's bracket body, which the reference holds in its bracket frame, written in
    the parent link's frame at the drawn pose: com = O + R com_b, I = R I_b Rᵀ, with O the
    bracket's pivot as drawn and R = [x, n × x, n], x from O towards the drawn pin across
    the axis n."""
    fb, loop = ref.fourbars[f], ref.loops[f]
    body = fb.rocker_body if bracket == "rocker" else fb.coupler_body
    assert body is not None
    origin = fb.rocker if bracket == "rocker" else loop.coupler_at(fb.q_drawn)[0]
    x = loop.plane @ (loop.pin_drawn - origin)
    x /= np.linalg.norm(x)
    R = np.column_stack([x, np.cross(loop.n, x), loop.n])
    inertia = R @ body.inertia @ R.T
    names = {"ixx": (0, 0), "iyy": (1, 1), "izz": (2, 2), "ixy": (0, 1), "ixz": (0, 2),
             "iyz": (1, 2)}  # fmt: skip
    return {
        "mass": u.kg(body.mass),
        "com": u.m(origin + R @ body.com),
        "inertia": {k: u.kg_m2(float(inertia[i])) for k, i in names.items()},
    }


def _in_parent_frames(machine: dict[str, Any], ref: Machine) -> dict[str, Any]:
    """The machine with every bracket body given in its parent link's frame (frame: parent)."""
    machine = copy.deepcopy(machine)
    fourbars = [a for a in machine["actuators"] if a["type"] == "cylinder_fourbar"]
    for act in fourbars:
        f = ref.index(act["name"])
        for bracket in ("rocker", "coupler"):
            spec = act["linkage"][bracket]
            spec["body"] = _parent_frame_body(ref, f, bracket)
            spec["frame"] = "parent"
    return machine


def _assert_same_run(a: Result, b: Result, rtol: float) -> None:
    for name, demand in a.actuators.items():
        for part in ("force", "force_static", "pressure", "flow"):
            expected = getattr(demand, part)
            if expected is not None:
                got = getattr(b.actuators[name], part)
                np.testing.assert_allclose(got, expected, rtol=rtol, atol=0, err_msg=name)
    _assert_scaled(b.dynamics.drive, a.dynamics.drive, rtol)
    _assert_scaled(b.dynamics.drive_static, a.dynamics.drive_static, rtol)


def test_bracket_bodies_in_the_parent_frame_are_the_same_machine(tmp_path: Path) -> None:
    # The data file's crane (both linkages: the lift through one too) and the URDF arm (its
    # fold drawn at −0.5 rad about an unaligned axis, a full inertia tensor), each bracket's
    # body converted here into the parent link's frame at the drawn pose and given with
    # frame: parent: every force, pressure, flow and drive along the task, to 1e-12.
    machine, task = _files()
    crane = _with_lift_linkage(machine)
    ref = crane_reference(crane, task)
    a = _case(crane, task)
    b = _case(_in_parent_frames(crane, ref), task)
    trajectory = a.trajectory(6.0)
    _assert_same_run(
        evaluate(a.plant, a.params, trajectory), evaluate(b.plant, b.params, trajectory), 1e-12
    )
    machine_file = _arm_files(tmp_path)
    arm = yaml.safe_load(machine_file.read_text())
    (tmp_path / "parent.yaml").write_text(
        yaml.safe_dump(_in_parent_frames(arm, arm_reference()), sort_keys=False)
    )
    (tmp_path / "task.yaml").write_text(yaml.safe_dump(ARM_TASK, sort_keys=False))
    a = api.load_case(machine_file, tmp_path / "task.yaml")
    b = api.load_case(tmp_path / "parent.yaml", tmp_path / "task.yaml")
    trajectory = a.trajectory(1.5)
    _assert_same_run(
        evaluate(a.plant, a.params, trajectory), evaluate(b.plant, b.params, trajectory), 1e-12
    )


def test_a_bracket_frame_that_is_not_the_parents_changes_the_forces() -> None:
    # The same numbers read in the parent frame are another machine: the check above could
    # not pass by ignoring the frame.
    machine, task = _files()
    moved = copy.deepcopy(machine)
    for bracket in ("rocker", "coupler"):
        moved["actuators"][1]["linkage"][bracket]["frame"] = "parent"
    a, b = _case(machine, task), _case(moved, task)
    trajectory = a.trajectory(6.0)
    jib_a = evaluate(a.plant, a.params, trajectory).actuators["jib_cylinder"].force_static
    jib_b = evaluate(b.plant, b.params, trajectory).actuators["jib_cylinder"].force_static
    assert np.max(np.abs(jib_b / jib_a - 1.0)) > 1e-3


L1, L2 = math.hypot(0.304, 0.26), math.hypot(0.196, 0.46)
"""The data file's brackets as drawn: the pin (3.504, −0.360) is 0.40002 m from the rocker's
pivot (3.20, −0.10) and 0.500016 m from the coupler's (3.70, 0.10) on the boom at jib 0."""


def _with_lengths(rocker: float | None, coupler: float | None) -> dict[str, Any]:
    machine, _ = _files()
    link = machine["actuators"][1]["linkage"]
    for bracket, value in (("rocker", rocker), ("coupler", coupler)):
        if value is not None:
            link[bracket]["length"] = u.m(value)
    return machine


def test_bracket_lengths_that_agree_with_the_drawing_change_nothing() -> None:
    # Given 1e-7 m off the drawn distances (one, the other, or both as drawn), the lengths
    # are accepted and the forces change by no more than lengths 1e-7 apart can.
    machine, task = _files()
    drawn = evaluate(*_plant_params(_case(machine, task)), _case(machine, task).trajectory(6.0))
    for lengths in ((L1 + 1e-7, None), (None, L2 - 1e-7), (L1, L2)):
        case = _case(_with_lengths(*lengths), task)
        result = evaluate(case.plant, case.params, case.trajectory(6.0))
        _assert_rel(result.actuators["jib_cylinder"].force, drawn.actuators["jib_cylinder"].force,
                    1e-5)  # fmt: skip


def _plant_params(case: Case) -> tuple[Any, Any]:
    return case.plant, case.params


def test_a_bracket_length_that_disagrees_with_the_pins_is_refused_at_it() -> None:
    # A coupler of 0.475 m against the drawing's 0.5000 m, the rocker's length not given.
    task = _files()[1]
    with pytest.raises(InputError) as caught:
        _case(_with_lengths(None, 0.475), task)
    err = caught.value
    assert err.field == "actuators[1].linkage.coupler.length"
    assert "is 0.4750 m, but the drawn pins put the common pin 0.5000 m" in err.problem
    assert "(25.02 mm off)" in err.problem
    with pytest.raises(InputError) as caught:
        _case(_with_lengths(L1 + 2e-6, None), task)
    assert caught.value.field == "actuators[1].linkage.rocker.length"


def test_a_drawn_pin_where_the_loop_does_not_close_is_refused_with_its_distance() -> None:
    # Brackets of 0.4 m and 0.475 m, pivots as drawn at jib 0: they meet where two circles
    # do (computed here, on the drawn pin's side), some millimetres from the drawn pin;
    # refused at the pin with that distance. Within 1e-6 m it is accepted.
    task = _files()[1]
    pivot_b, pivot_c = np.array([3.20, -0.10]), np.array([3.70, 0.10])
    drawn = np.array([3.504, -0.360])
    d, e = pivot_c - pivot_b, drawn - pivot_b
    side = -1 if d[0] * e[1] - d[1] * e[0] < 0 else 1
    closed = _plane_pin(pivot_b, pivot_c, L1, 0.475, side)
    miss_mm = float(np.linalg.norm(closed - drawn)) * 1e3
    with pytest.raises(InputError) as caught:
        _case(_with_lengths(L1, 0.475), task)
    err = caught.value
    assert err.field == "actuators[1].linkage.pin"
    assert "the loop does not close as drawn" in err.problem
    shown = re.search(r"meet ([0-9.]+) mm from this pin", err.problem)
    assert shown, err.problem
    assert float(shown.group(1)) == pytest.approx(miss_mm, rel=1e-3)
    assert miss_mm > 1.0
    # Closing within the tolerance: the drawn pin moved 0.5 µm off the loop is accepted.
    near = _with_lengths(L1, L2)
    pin = drawn + 5e-7 * np.array([1.0, 0.0])
    near["actuators"][1]["linkage"]["pin"]["point"] = u.m([float(pin[0]), float(pin[1]), 0.0])
    _case(near, task)
    far = copy.deepcopy(near)
    pin = drawn + 5e-6 * np.array([1.0, 0.0])
    far["actuators"][1]["linkage"]["pin"]["point"] = u.m([float(pin[0]), float(pin[1]), 0.0])
    with pytest.raises(InputError) as caught:
        _case(far, task)
    assert caught.value.field == "actuators[1].linkage.pin"


def test_a_rod_end_on_the_rockers_pivot_or_the_base_is_refused() -> None:
    machine, task = _files()
    link = machine["actuators"][1]["linkage"]
    link["rod_end"] = {"bracket": "rocker", "link": "boom", "point": ["3.20 m", "-0.10 m", "0 m"]}
    with pytest.raises(InputError) as caught:
        _case(machine, task)
    assert caught.value.field == "actuators[1].linkage.rod_end"
    assert "rocker's pivot" in caught.value.problem
    link["rod_end"] = {"bracket": "coupler", "link": "jib", "point": ["0.2 m", "0.1 m", "0 m"]}
    with pytest.raises(InputError) as caught:
        _case(machine, task)
    assert caught.value.field == "actuators[1].linkage.rod_end.link"
