"""The test machines of tests/data/machines/ read and modelled without hydrotraj.

Tests check hydrotraj's numbers for these machines against what this module computes from
the same YAML files: its own small table of the units the files use, the DH chain built by
tests/reference_rnea.py (plain numpy, Craig's recursion), cylinder lengths from the two
attachment points placed by that chain, lever arms by central differences, and the hydraulic
formulas derived from first principles:

- cylinder: the rod force F of one cylinder is the drive force over the lever arm dL/dq;
  pushing, the piston side carries it, p A_p η_m = F; pulling, the annulus side,
  p A_r η_m = −F (no return pressure in these machines). The supply flow is A_p v / η_v
  extending and A_r |v| / η_v retracting, v = dL/dt.
- motor with gear i and displacement D per revolution: one motor revolution swallows D, so an
  ideal motor turns Δp·D/(2π) into shaft torque (power Δp·Q = T·ω with Q = D ω / 2π); with
  the mechanical efficiency and the gear the joint gets τ = i η_m Δp D / (2π), so
  Δp = 2π |τ| / (i D η_m); the flow is D (i q̇) / (2π η_v).
- pump: the flows of what it feeds add up, its pressure is the highest of theirs plus the
  load-sensing margin, its shaft power p Q / η_total.
"""

from __future__ import annotations

import math
import re
from pathlib import Path
from typing import Any

import numpy as np
import reference_rnea as ref
import yaml

MACHINES = Path(__file__).parent / "data" / "machines"

UNITS = {
    "m": 1.0,
    "mm": 1e-3,
    "kg": 1.0,
    "deg": math.pi / 180.0,
    "rad": 1.0,
    "s": 1.0,
    "Hz": 1.0,
    "bar": 1e5,
    "cm3/rev": 1e-6,
    "L/min": 1e-3 / 60.0,
    "kW": 1e3,
    "rpm": 1.0 / 60.0,
    "m/s^2": 1.0,
}
"""SI factor of each unit the test machines are written in (rpm: rev/s)."""


def si(value: Any) -> Any:
    """``"80 mm"`` -> 0.08; lists element by element; numbers as they are."""
    if isinstance(value, list | tuple):
        return [si(v) for v in value]
    if isinstance(value, int | float):
        return float(value)
    match = re.fullmatch(r"\s*([-+0-9.eE]+)\s*(\S+)\s*", value)
    assert match, value
    return float(match.group(1)) * UNITS[match.group(2)]


def read(name: str) -> dict:
    """A machine or task file of tests/data/machines, parsed (units left as written)."""
    return yaml.safe_load((MACHINES / name).read_text(encoding="utf-8"))


def box_inertia(mass: float, box: list[float]) -> np.ndarray:
    return ref.box_inertia(mass, box)


class HandMachine:
    """A machine file's chain and actuators, with the task's load on the last link."""

    def __init__(self, machine: dict, load: dict | None) -> None:
        self.machine = machine
        joints = machine["dh"]["joints"]
        self.names = [j["name"] for j in joints]
        self.kinds = [j.get("type", "revolute") for j in joints]
        self.link_of = {"base": -1}
        rows = []
        for k, j in enumerate(joints):
            self.link_of[j["name"]] = self.link_of[j["body"]["name"]] = k
            body = j["body"]
            mass = si(body["mass"])
            bodies = [(mass, si(body["com"]), box_inertia(mass, si(body["box"])))]
            if load is not None and k == len(joints) - 1:
                load_mass = si(load["mass"])
                bodies.append((load_mass, si(load["com"]), box_inertia(load_mass, si(load["box"]))))
            rows.append(
                {
                    "type": self.kinds[k],
                    "a": si(j.get("a", 0.0)),
                    "alpha": si(j.get("alpha", 0.0)),
                    "d": si(j.get("d", 0.0)),
                    "theta": si(j.get("theta", 0.0)),
                    "offset": si(j.get("offset", 0.0)),
                    "bodies": bodies,
                }
            )
        assert machine["dh"]["convention"] == "modified"
        gravity = si(machine.get("gravity", "9.81 m/s^2"))
        self.chain = ref.chain_from_dh("modified", rows, [0.0, 0.0, -gravity])
        self.load_com = np.zeros(3) if load is None else np.array(si(load["com"]))
        self.actuators = {a["name"]: a for a in machine["actuators"]}

    # --- kinematics ----------------------------------------------------------------------

    def frames(self, q: np.ndarray) -> list[np.ndarray]:
        """(4, 4) placement of every link frame in the base frame (modified DH: the joint
        frames)."""
        return ref.forward(self.chain, q)

    def point(self, q: np.ndarray, link: str, point: list[float]) -> np.ndarray:
        """(3,) base-frame position of a point given in a link's frame."""
        k = self.link_of[link]
        T = np.eye(4) if k < 0 else self.frames(q)[k]
        return T[:3, :3] @ np.asarray(point, dtype=float) + T[:3, 3]

    def load_pose(self, q: np.ndarray) -> tuple[np.ndarray, float, float]:
        """The load's centre of mass (3,), and the yaw and pitch (rad) of the last link's x
        axis: its angle about the base z axis and above the horizontal."""
        T = self.frames(q)[-1]
        x = T[:3, 0]
        return (
            T[:3, :3] @ self.load_com + T[:3, 3],
            math.atan2(x[1], x[0]),
            math.atan2(x[2], math.hypot(x[0], x[1])),
        )

    def cylinder_length(self, name: str, q: np.ndarray) -> float:
        a = self.actuators[name]
        base = self.point(q, a["base_end"]["link"], si(a["base_end"]["point"]))
        rod = self.point(q, a["rod_end"]["link"], si(a["rod_end"]["point"]))
        return float(np.linalg.norm(rod - base))

    def cylinder_lever(self, name: str, q: np.ndarray, h: float = 1e-6) -> float:
        """dL/dq of the cylinder's own joint, by central differences."""
        k = self.names.index(self.actuators[name]["joint"])
        up, down = np.array(q, dtype=float), np.array(q, dtype=float)
        up[k] += h
        down[k] -= h
        return (self.cylinder_length(name, up) - self.cylinder_length(name, down)) / (2 * h)

    # --- dynamics ------------------------------------------------------------------------

    def tau(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
        """(n,) joint forces by the reference RNEA."""
        return ref.rnea(self.chain, q, qd, qdd)[0]

    def tau_static(self, q: np.ndarray) -> np.ndarray:
        zero = np.zeros(len(q))
        return self.tau(q, zero, zero)

    def potential_gradient(self, q: np.ndarray, h: float = 1e-6) -> np.ndarray:
        """∂V/∂q by central differences of the potential energy: the static joint forces."""
        grad = np.empty(len(q))
        for k in range(len(q)):
            up, down = np.array(q, dtype=float), np.array(q, dtype=float)
            up[k] += h
            down[k] -= h
            grad[k] = (
                ref.potential_energy(self.chain, up) - ref.potential_energy(self.chain, down)
            ) / (2 * h)
        return grad

    # --- hydraulics ----------------------------------------------------------------------

    def cylinder_pressure(self, name: str, force: float) -> float:
        """Loaded-side pressure (Pa) for the rod force of one cylinder (no return pressure)."""
        a = self.actuators[name]
        bore, rod = si(a["bore"]), si(a["rod"])
        eta_m = float(a.get("eta_m", 1.0))
        piston = math.pi * bore**2 / 4
        annulus = piston - math.pi * rod**2 / 4
        return force / (eta_m * piston) if force >= 0 else -force / (eta_m * annulus)

    def cylinder_flow(self, name: str, speed: float) -> float:
        a = self.actuators[name]
        bore, rod = si(a["bore"]), si(a["rod"])
        eta_v = float(a.get("eta_v", 1.0))
        piston = math.pi * bore**2 / 4
        annulus = piston - math.pi * rod**2 / 4
        return (piston * speed if speed >= 0 else -annulus * speed) / eta_v

    def motor_pressure(self, name: str, torque: float) -> float:
        a = self.actuators[name]
        D, i = si(a["displacement"]), float(a["gear_ratio"])
        return 2 * math.pi * abs(torque) / (i * D * float(a.get("eta_m", 1.0)))

    def motor_flow(self, name: str, rate: float) -> float:
        a = self.actuators[name]
        D, i = si(a["displacement"]), float(a["gear_ratio"])
        return D * i * abs(rate) / (2 * math.pi * float(a.get("eta_v", 1.0)))


def hand_machine(machine_file: str, task_file: str | None) -> HandMachine:
    """The machine of ``machine_file`` carrying the load of ``task_file`` (None: no load)."""
    load = None if task_file is None else read(task_file).get("load")
    return HandMachine(read(machine_file), load)


# --- the one-joint arm (arm_1dof.yaml, arm_1dof_task.yaml) by hand --------------------------

G = 9.81
"""m/s², the machines' gravity."""
ARM_MASS, ARM_COM, ARM_BOX = 120.0, 1.0, (2.0, 0.2, 0.2)
LOAD_MASS, LOAD_COM, LOAD_BOX = 150.0, 2.0, (0.4, 0.4, 0.4)
MOTOR_D, MOTOR_GEAR, MOTOR_ETA_M, MOTOR_ETA_V = 80e-6, 50.0, 0.9, 0.95
RELIEF_1, MAX_FLOW_1, MAX_POWER_1, ETA_TOTAL_1 = 200e5, 60e-3 / 60, 20e3, 0.85
# About the pivot axis (the link's z): a box's own m (a² + b²) / 12 plus m r² (Steiner).
ARM_INERTIA = ARM_MASS * (ARM_BOX[0] ** 2 + ARM_BOX[1] ** 2) / 12 + ARM_MASS * ARM_COM**2
LOAD_INERTIA = LOAD_MASS * (LOAD_BOX[0] ** 2 + LOAD_BOX[1] ** 2) / 12 + LOAD_MASS * LOAD_COM**2


def one_joint_torque(q: np.ndarray, qdd: np.ndarray, loaded: bool = True) -> np.ndarray:
    """Pendulum about a horizontal axis: τ = I q̈ + g (m_arm r_arm + m_load r_load) cos q."""
    inertia = ARM_INERTIA + (LOAD_INERTIA if loaded else 0.0)
    moment = ARM_MASS * ARM_COM + (LOAD_MASS * LOAD_COM if loaded else 0.0)
    return inertia * qdd + G * moment * np.cos(q)


def one_joint_pressure(torque: np.ndarray) -> np.ndarray:
    """Δp = 2π |τ| / (i D η_m): see the module's docstring for the derivation."""
    return 2 * math.pi * np.abs(torque) / (MOTOR_GEAR * MOTOR_D * MOTOR_ETA_M)
