"""Actuator demand: a joint's drive force and motion -> cylinder/motor pressure and flow.

An actuator model joins where an actuator acts (the plant's layout and geometry) with its size
(the parameters) and the relief pressure that bounds it, resolved at evaluation: its own,
else its pump's. Every function is batched over N samples and returns (N,) arrays in SI
units (m, N, Pa, m³/s). Sign conventions: a cylinder force F > 0 pushes (extends), rod speed
v > 0 extends; a drive's generalized force is what the actuator must supply (Gᵀ tau).

Cylinder: F = drive / (r · count); loaded-side pressure
p = (F/η_m + p_t A_r)/A_p pushing, (−F/η_m + p_t A_p)/A_r pulling; flow A_p v extending,
A_r |v| retracting, over η_v, times count. Motor: Δp = |torque| / (count D i η_m / 2π),
flow = count D i |q̇| / (2π η_v).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from hydrotraj.plant.params import CylinderParams, MotorParams, Params
from hydrotraj.plant.plant import ActuatorLayout, Plant


@dataclass(frozen=True, eq=False)
class ActuatorDemand:
    """What one actuator must do at each of N samples (all (N,) arrays, SI).

    Attributes:
        pressure: loaded-side pressure (Pa). flow: supply flow of all ``count`` (m³/s).
        pressure_static: the pressure of the static part of the drive alone (gravity: the
            machine held still at each pose); None when no static part was given.
        drive_min, drive_max: the generalized force the actuator can deliver at each pose at
            its relief pressure (N·m or N).
        length, lever, force, force_static: cylinders only (m, m/rad, N per cylinder); None
            for motors.
        pressure_of: the pressure series at another size of the same actuator (a model ->
            (N,) Pa), where a valve of its circuit changes it (sizing solves it for a bore);
            None: the loaded side's pressure of ``force``.
    """

    name: str
    joint: str
    pressure: np.ndarray
    flow: np.ndarray
    drive_min: np.ndarray
    drive_max: np.ndarray
    pressure_static: np.ndarray | None = None
    length: np.ndarray | None = None
    lever: np.ndarray | None = None
    force: np.ndarray | None = None
    force_static: np.ndarray | None = None
    pressure_of: Callable[[CylinderModel], np.ndarray] | None = None


@dataclass(frozen=True, eq=False)
class CylinderModel:
    """A cylinder at its parameters: two-point or length-table geometry, both the same here."""

    layout: ActuatorLayout
    size: CylinderParams
    p_relief_pa: float

    @property
    def name(self) -> str:
        return self.layout.name

    def push_capacity_n(self, p_pa: float) -> float:
        """Largest extending force of one cylinder at pressure ``p_pa``, after losses."""
        s = self.size
        return (p_pa * s.piston_area_m2 - s.p_return_pa * s.annulus_area_m2) * s.eta_m

    def pull_capacity_n(self, p_pa: float) -> float:
        """Largest retracting force (magnitude) of one cylinder at ``p_pa``, after losses."""
        s = self.size
        return (p_pa * s.annulus_area_m2 - s.p_return_pa * s.piston_area_m2) * s.eta_m

    def pressure_of_force(self, force: np.ndarray) -> np.ndarray:
        """(N,) loaded-side pressure (Pa) for rod forces (N,) of one cylinder; inf if undefined."""
        s = self.size
        with np.errstate(invalid="ignore", over="ignore"):
            pressure = np.where(
                force >= 0,
                (force / s.eta_m + s.p_return_pa * s.annulus_area_m2) / s.piston_area_m2,
                (-force / s.eta_m + s.p_return_pa * s.piston_area_m2) / s.annulus_area_m2,
            )
        return np.where(np.isfinite(pressure), pressure, np.inf)

    def pressure(self, drive: np.ndarray, lever: np.ndarray | None) -> np.ndarray:
        """(N,) pressure for (N,) drive forces at (N,) lever arms."""
        with np.errstate(divide="ignore", invalid="ignore"):
            force = drive / (lever * self.size.count)
        return self.pressure_of_force(force)

    def drive_band(self, lever: np.ndarray | None, p_pa: float) -> tuple[np.ndarray, np.ndarray]:
        """(low, high) (N,) drive forces the cylinders deliver at pressure ``p_pa``.

        The rod force F of one cylinder lies in [−pull capacity, push capacity]; a side whose
        capacity is negative (a return pressure that ``p_pa`` cannot overcome) delivers no
        force on that side. When neither side can, no force is deliverable, not even zero,
        and the band is empty: low = +inf, high = −inf.
        """
        push, pull = self.push_capacity_n(p_pa), self.pull_capacity_n(p_pa)
        scale = self.size.count * np.asarray(lever, dtype=float)
        if push < 0 and pull < 0:
            return np.full(scale.shape, np.inf), np.full(scale.shape, -np.inf)
        low_force = -pull if pull >= 0 else 0.0
        high_force = push if push >= 0 else 0.0
        low = np.where(scale >= 0, low_force * scale, high_force * scale)
        high = np.where(scale >= 0, high_force * scale, low_force * scale)
        return low, high

    def drive_band_affine(self, lever: np.ndarray | None) -> tuple[np.ndarray, ...]:
        """(lo0, lo1, hi0, hi1), each (N,): the band at pressure p is (lo0 + lo1 p,
        hi0 + hi1 p), exactly :meth:`drive_band` wherever both sides deliver force
        (p ≥ p_return · A_p / A_r), and inside it below (a side that would deliver a negative
        capacity is asked to push back instead: conservative)."""
        s = self.size
        scale = s.count * s.eta_m * np.asarray(lever, dtype=float)
        pos = scale >= 0
        a_p, a_r, p_t = s.piston_area_m2, s.annulus_area_m2, s.p_return_pa
        hi1 = np.where(pos, a_p * scale, -a_r * scale)
        hi0 = np.where(pos, -p_t * a_r * scale, p_t * a_p * scale)
        lo1 = np.where(pos, -a_r * scale, a_p * scale)
        lo0 = np.where(pos, p_t * a_p * scale, -p_t * a_r * scale)
        return lo0, lo1, hi0, hi1

    def demand(
        self,
        q: np.ndarray,
        qd: np.ndarray,
        drive: np.ndarray,
        drive_static: np.ndarray | None = None,
        along_motion: bool = False,
    ) -> ActuatorDemand:
        """Force, pressure and flow from the joint's (N,) position, rate and drive force (and
        its static part, if given). ``along_motion``: the samples follow each other along a
        motion or path, so a dead point between two of them is put on one
        (:func:`with_dead_points`)."""
        s = self.size
        assert self.layout.geometry is not None
        length, lever = self.layout.geometry.length_and_lever(q)
        if along_motion:
            lever = with_dead_points(lever)
        with np.errstate(divide="ignore", invalid="ignore"):
            force = drive / (lever * s.count)
            force_static = None if drive_static is None else drive_static / (lever * s.count)
        speed = lever * qd
        one = np.where(speed >= 0, s.piston_area_m2 * speed, s.annulus_area_m2 * -speed) / s.eta_v
        low, high = self.drive_band(lever, self.p_relief_pa)
        return ActuatorDemand(
            name=self.name,
            joint=self.layout.joint,
            pressure=self.pressure_of_force(force),
            flow=s.count * one,
            drive_min=low,
            drive_max=high,
            pressure_static=None if force_static is None else self.pressure_of_force(force_static),
            length=length,
            lever=lever,
            force=force,
            force_static=force_static,
        )


@dataclass(frozen=True, eq=False)
class MotorModel:
    """A hydraulic motor with gear at its parameters."""

    layout: ActuatorLayout
    size: MotorParams
    p_relief_pa: float

    @property
    def name(self) -> str:
        return self.layout.name

    def pressure(self, drive: np.ndarray, lever: np.ndarray | None = None) -> np.ndarray:
        """(N,) pressure difference (Pa) for (N,) joint torques (N·m)."""
        return np.abs(drive) / self.size.torque_per_pa

    def drive_band(self, lever: np.ndarray | None, p_pa: float) -> tuple[np.ndarray, np.ndarray]:
        """(low, high) torques the motors deliver at pressure ``p_pa``, (N,) like ``lever``
        (a motor has no lever: any (N,) array gives the shape)."""
        capacity = np.full(np.shape(lever), p_pa * self.size.torque_per_pa)
        return -capacity, capacity

    def drive_band_affine(self, lever: np.ndarray | None) -> tuple[np.ndarray, ...]:
        """(lo0, lo1, hi0, hi1), each (N,) like ``lever``: the band at pressure p is
        (lo0 + lo1 p, hi0 + hi1 p), exactly :meth:`drive_band`."""
        zero = np.zeros(np.shape(lever))
        return zero, zero - self.size.torque_per_pa, zero, zero + self.size.torque_per_pa

    def demand(
        self,
        q: np.ndarray,
        qd: np.ndarray,
        drive: np.ndarray,
        drive_static: np.ndarray | None = None,
        along_motion: bool = False,
    ) -> ActuatorDemand:
        """Pressure difference and flow from the joint's (N,) rate and drive torque (a motor
        has no dead point: ``along_motion`` changes nothing)."""
        m = self.size
        flow = m.count * np.abs(qd) * m.gear_ratio * m.displacement_m3 / (2.0 * math.pi) / m.eta_v
        low, high = self.drive_band(drive, self.p_relief_pa)
        return ActuatorDemand(
            name=self.name,
            joint=self.layout.joint,
            pressure=self.pressure(drive),
            flow=flow,
            drive_min=low,
            drive_max=high,
            pressure_static=None if drive_static is None else self.pressure(drive_static),
        )


ActuatorModel = CylinderModel | MotorModel


def with_dead_points(lever: np.ndarray) -> np.ndarray:
    """(N,) lever arms with every dead point between two samples put on a sample.

    A lever arm that changes sign between consecutive samples passes through zero between
    them: there the cylinder delivers no torque at any pressure, which samples on either side
    would never show. The sample nearer the crossing is moved onto it (its lever arm set to
    0), so that the verdict sees the dead point (an infinite pressure, unless no drive is
    needed there).
    """
    crossing = np.flatnonzero(lever[:-1] * lever[1:] < 0)
    if crossing.size == 0:
        return lever
    lever = np.array(lever, dtype=float)
    nearer = np.where(
        np.abs(lever[crossing]) <= np.abs(lever[crossing + 1]), crossing, crossing + 1
    )
    lever[nearer] = 0.0
    return lever


def actuator_models(plant: Plant, params: Params) -> tuple[ActuatorModel, ...]:
    """Every actuator of the plant at these parameters, relief pressures resolved now."""
    models: list[ActuatorModel] = []
    for layout, size in zip(plant.actuators, params.actuators, strict=True):
        relief = plant.relief_pa(params, layout.name)
        if isinstance(size, MotorParams):
            models.append(MotorModel(layout, size, relief))
        else:
            models.append(CylinderModel(layout, size, relief))
    return tuple(models)
