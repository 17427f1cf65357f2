"""Hydraulic demand: joint forces and motion -> cylinder/motor pressure and flow -> pump load.

Every function is batched over N time samples and returns (N,) arrays in SI units
(m, N, Pa, m³/s, W). Sign conventions: a cylinder force F > 0 pushes (extends), rod speed
v > 0 extends; a drive's generalized force is what the actuator must supply (Gᵀ tau).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hydrotraj.splines import table_spline


@dataclass(frozen=True)
class CylinderSize:
    """Bore, rod, stroke and efficiencies shared by every kind of cylinder (SI units).

    ``count`` identical cylinders work in parallel (twin lift cylinders): they share the
    drive force, see the same pressure, and draw ``count`` times the flow of one.
    """

    bore_m: float
    rod_m: float
    closed_length_m: float
    stroke_m: float
    eta_m: float
    eta_v: float
    p_relief_pa: float
    p_return_pa: float
    count: int = 1

    @property
    def piston_area_m2(self) -> float:
        return math.pi * self.bore_m**2 / 4.0

    @property
    def annulus_area_m2(self) -> float:
        return math.pi * (self.bore_m**2 - self.rod_m**2) / 4.0

    @property
    def push_capacity_n(self) -> float:
        """Largest extending force at relief pressure, after mechanical losses."""
        return (
            self.p_relief_pa * self.piston_area_m2 - self.p_return_pa * self.annulus_area_m2
        ) * self.eta_m

    @property
    def pull_capacity_n(self) -> float:
        """Largest retracting force (magnitude) at relief pressure, after mechanical losses."""
        return (
            self.p_relief_pa * self.annulus_area_m2 - self.p_return_pa * self.piston_area_m2
        ) * self.eta_m


@dataclass(frozen=True)
class PointCylinder:
    """A cylinder between point A on the driven joint's parent body and point B on its child.

    Attributes:
        base_point: (3,) A in the driven joint's frame at zero joint motion (m).
        rod_point: (3,) B in the driven joint's moving frame (m).
        axis: (3,) unit joint axis in the joint frame.
        prismatic: True if the driven joint slides along ``axis``.
    """

    name: str
    joint: str
    column: int
    size: CylinderSize
    base_point: np.ndarray
    rod_point: np.ndarray
    axis: np.ndarray
    prismatic: bool = False

    def geometry(self, q_joint: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Length L (N,) in m and lever arm r = dL/dq (N,) in m/rad (or m/m) at (N,) positions."""
        q = np.asarray(q_joint, dtype=float)[:, None]
        b, u, a = self.rod_point, self.axis, self.base_point
        if self.prismatic:
            span = (b - a) + u * q
            d_span = np.broadcast_to(u, span.shape)
        else:
            # Rodrigues: B(q) = b cos q + (u × b) sin q + u (u·b)(1 − cos q), and
            # dB/dq = u × B(q) = (u × b) cos q + (u (u·b) − b) sin q.
            c, w = np.cross(u, b), u * np.dot(u, b)
            cos, sin = np.cos(q), np.sin(q)
            span = (w - a) + (b - w) * cos + c * sin
            d_span = c * cos + (w - b) * sin
        length = np.sqrt(np.sum(span * span, axis=1))
        lever = np.sum(span * d_span, axis=1) / length
        return length, lever


@dataclass(frozen=True)
class TableCylinder:
    """A cylinder whose length is tabulated against the joint variable (linkages).

    Attributes:
        angle: (M,) joint variable, strictly increasing (rad or m).
        length: (M,) cylinder length there (m); a C² cubic spline interpolates it, with end
            slopes from the parabolas through the three end rows.
    """

    name: str
    joint: str
    column: int
    size: CylinderSize
    angle: np.ndarray
    length: np.ndarray

    def geometry(self, q_joint: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Length L (N,) in m and lever arm r = dL/dq (N,) at (N,) joint positions."""
        spline = table_spline(self.angle, self.length)
        q = np.asarray(q_joint, dtype=float)
        return spline(q, 0)[:, 0], spline(q, 1)[:, 0]

    def range_ratio(self, q_joint: np.ndarray) -> np.ndarray:
        """(N,) |q − table middle| / half its span: above 1 the table is extrapolated."""
        lo, hi = self.angle[0], self.angle[-1]
        return np.abs(np.asarray(q_joint, dtype=float) - 0.5 * (lo + hi)) / (0.5 * (hi - lo))


Cylinder = PointCylinder | TableCylinder


@dataclass(frozen=True)
class Motor:
    """A hydraulic motor with gear: ``displacement_m3`` per motor revolution, ratio i.

    ``count`` identical motors drive the same gear ring (twin slew motors): they share the
    torque at one pressure and draw ``count`` times the flow of one.
    """

    name: str
    joint: str
    column: int
    displacement_m3: float
    gear_ratio: float
    eta_m: float
    eta_v: float
    p_relief_pa: float
    count: int = 1

    @property
    def torque_per_pa(self) -> float:
        """Joint torque per pascal of pressure difference (N·m/Pa), all motors, after losses."""
        return self.count * self.displacement_m3 / (2.0 * math.pi) * self.gear_ratio * self.eta_m


Actuator = PointCylinder | TableCylinder | Motor


def relief_pressure_pa(act: Actuator) -> float:
    """The relief pressure that bounds an actuator's loaded side (Pa)."""
    return act.p_relief_pa if isinstance(act, Motor) else act.size.p_relief_pa


@dataclass(frozen=True)
class Pump:
    """A pump and the actuators it feeds (names). ``max_power_w`` is inf when not limited."""

    name: str
    max_flow_m3s: float
    p_relief_pa: float
    max_power_w: float
    eta_total: float
    load_sensing_margin_pa: float
    feeds: tuple[str, ...]


@dataclass(frozen=True)
class ActuatorDemand:
    """What one actuator must do at each of N samples (all (N,) arrays, SI).

    Attributes:
        pressure: loaded-side pressure (Pa). flow: supply flow (m³/s).
        ratio: pressure / relief pressure. drive_min, drive_max: the generalized force the
        actuator can deliver at each pose (N·m or N), for plots and capacity checks.
        length, lever, force, stroke_ratio: cylinders only (m, m/rad, N per cylinder,
            |L - mid| / half stroke). table_ratio: table cylinders only, see
            :meth:`TableCylinder.range_ratio`.
    """

    name: str
    joint: str
    pressure: np.ndarray
    flow: np.ndarray
    ratio: np.ndarray
    drive_min: np.ndarray
    drive_max: np.ndarray
    length: np.ndarray | None = None
    lever: np.ndarray | None = None
    force: np.ndarray | None = None
    stroke_ratio: np.ndarray | None = None
    table_ratio: np.ndarray | None = None


def cylinder_pressure(size: CylinderSize, force: np.ndarray) -> np.ndarray:
    """(N,) loaded-side pressure (Pa) for (N,) rod forces (N, > 0 pushing); inf where undefined."""
    s = size
    pressure = np.where(
        force >= 0,
        (force / s.eta_m + s.p_return_pa * s.annulus_area_m2) / s.piston_area_m2,
        (-force / s.eta_m + s.p_return_pa * s.piston_area_m2) / s.annulus_area_m2,
    )
    return np.where(np.isfinite(pressure), pressure, np.inf)


def motor_pressure(motor: Motor, drive: np.ndarray) -> np.ndarray:
    """(N,) pressure difference (Pa) for (N,) joint torques (N·m)."""
    return np.abs(np.asarray(drive)) / motor.torque_per_pa


def cylinder_demand(
    cyl: Cylinder, q_joint: np.ndarray, qd_joint: np.ndarray, drive: np.ndarray
) -> ActuatorDemand:
    """Cylinder force, pressure and flow from the joint's position, rate and drive force (N,).

    ``force`` is the rod force of one cylinder; ``flow`` is that of all ``count`` cylinders.
    """
    s = cyl.size
    length, lever = cyl.geometry(q_joint)
    with np.errstate(divide="ignore", invalid="ignore"):
        force = np.asarray(drive) / (lever * s.count)
    speed = lever * np.asarray(qd_joint)
    pressure = cylinder_pressure(s, force)
    one = np.where(speed >= 0, s.piston_area_m2 * speed, s.annulus_area_m2 * -speed) / s.eta_v
    flow = s.count * one
    push_drive = s.count * s.push_capacity_n * lever
    pull_drive = -s.count * s.pull_capacity_n * lever
    half = s.stroke_m / 2.0
    return ActuatorDemand(
        name=cyl.name,
        joint=cyl.joint,
        pressure=pressure,
        flow=flow,
        ratio=pressure / s.p_relief_pa,
        drive_min=np.minimum(push_drive, pull_drive),
        drive_max=np.maximum(push_drive, pull_drive),
        length=length,
        lever=lever,
        force=force,
        stroke_ratio=np.abs(length - (s.closed_length_m + half)) / half,
        table_ratio=cyl.range_ratio(q_joint) if isinstance(cyl, TableCylinder) else None,
    )


def motor_demand(motor: Motor, qd_joint: np.ndarray, drive: np.ndarray) -> ActuatorDemand:
    """Motor pressure difference and flow from the joint rate and drive torque (N,)."""
    pressure = motor_pressure(motor, drive)
    flow = (
        motor.count
        * np.abs(np.asarray(qd_joint))
        * motor.gear_ratio
        * motor.displacement_m3
        / (2.0 * math.pi)
        / motor.eta_v
    )
    capacity = np.full(pressure.shape, motor.p_relief_pa * motor.torque_per_pa)
    return ActuatorDemand(
        name=motor.name,
        joint=motor.joint,
        pressure=pressure,
        flow=flow,
        ratio=pressure / motor.p_relief_pa,
        drive_min=-capacity,
        drive_max=capacity,
    )


def actuator_demand(
    act: Actuator, q_ind: np.ndarray, qd_ind: np.ndarray, drive: np.ndarray
) -> ActuatorDemand:
    """Demand of one actuator from (N, n_ind) independent positions, rates and drive forces."""
    j = act.column
    if isinstance(act, Motor):
        return motor_demand(act, qd_ind[:, j], drive[:, j])
    return cylinder_demand(act, q_ind[:, j], qd_ind[:, j], drive[:, j])


@dataclass(frozen=True)
class PumpDemand:
    """A pump's load at N samples: flow (m³/s), pressure (Pa), input power (W), and ratios."""

    name: str
    flow: np.ndarray
    pressure: np.ndarray
    power: np.ndarray
    flow_ratio: np.ndarray
    pressure_ratio: np.ndarray
    power_ratio: np.ndarray


def pump_demand(pump: Pump, demands: dict[str, ActuatorDemand]) -> PumpDemand:
    """Sum the flows of the pump's actuators; its pressure is the highest any of them needs."""
    fed = [demands[name] for name in pump.feeds]
    flow = np.sum([d.flow for d in fed], axis=0)
    pressure = np.max([d.pressure for d in fed], axis=0) + pump.load_sensing_margin_pa
    with np.errstate(invalid="ignore"):
        power = np.where(flow > 0, pressure * flow, 0.0) / pump.eta_total
    return PumpDemand(
        name=pump.name,
        flow=flow,
        pressure=pressure,
        power=power,
        flow_ratio=flow / pump.max_flow_m3s,
        pressure_ratio=pressure / pump.p_relief_pa,
        power_ratio=power / pump.max_power_w,
    )
