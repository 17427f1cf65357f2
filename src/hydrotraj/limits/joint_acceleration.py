"""Joint acceleration: every joint with an acceleration limit (``max_acceleration`` in the
machine file) accelerates and brakes no harder than it, so that a valve can follow."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from hydrotraj.limits.base import Limit, ScaleBound
from hydrotraj.limits.path import AlongPath, PathConstraints, Rows
from hydrotraj.physics.state import PlantState
from hydrotraj.plant.plant import Plant
from hydrotraj.units import display


@dataclass(frozen=True, eq=False)
class JointAcceleration(Limit):
    """ratio = |q̈| / max acceleration (N,), for every joint (coupled ones too) with one.

    Accelerations scale as 1/k²: k ≥ √(max |q̈| / max acceleration), in closed form. Along a
    path a joint's acceleration is q''(s) ṡ² + q'(s) s̈, linear in (s̈, ṡ²): two rows per
    joint, ±(q' s̈ + q'' ṡ²) ≤ max acceleration. A design limit: no size removes it.
    """

    kind: ClassVar[str] = "joint_acceleration"
    title: ClassVar[str] = "joint acceleration"
    unresolved: ClassVar[str] = (
        "a joint's acceleration limit of the design, which only a longer duration meets"
    )

    acceleration: np.ndarray
    max_acceleration: float
    joint_kind: str

    @classmethod
    def collect(cls, plant: Plant, state: PlantState) -> list[Limit]:
        limits: list[Limit] = []
        chain = plant.chain
        assert chain.max_accelerations is not None
        for k, name in enumerate(chain.joint_names):
            top = float(chain.max_accelerations[k])
            if not math.isfinite(top):
                continue
            value = np.abs(state.qdd[:, k])
            limits.append(cls(name, name, value / top, value, top, chain.joint_kinds[k]))
        return limits

    def scale_bound(self, floor: float) -> ScaleBound:
        peak = float(np.max(self.acceleration, initial=0.0))
        return ScaleBound(math.sqrt(peak / self.max_acceleration), f"{self.component} acceleration")

    @classmethod
    def path_constraints(cls, along: AlongPath) -> PathConstraints:
        limits = along.plant.chain.max_accelerations
        pd = along.dynamics
        if limits is None or not np.isfinite(limits).any() or pd.ddq is None:
            return PathConstraints()
        coupling = along.plant.coupling
        dq = coupling.full_rate(pd.dq)[:, : len(limits)] / along.unit_s**2
        ddq = coupling.full_rate(pd.ddq)[:, : len(limits)] / along.unit_s**2
        rows = Rows.empty(along.points)
        for k, top in enumerate(limits):
            if not math.isfinite(top):
                continue
            name = along.plant.chain.joint_names[k]
            for sign, label in ((1.0, "up"), (-1.0, "down")):
                rows += Rows(
                    sign * dq[:, k : k + 1],
                    sign * ddq[:, k : k + 1],
                    np.full((along.points, 1), -float(top)),
                    (f"{name} acceleration {label}",),
                )
        return PathConstraints(rows=rows)

    def _show(self, value: float) -> str:
        if self.joint_kind == "revolute":
            return display("angular_acceleration", value)
        return display("acceleration", value)

    def demand_text(self, sample: int) -> str:
        return self._show(float(self.acceleration[sample]))

    def capacity_text(self, sample: int) -> str:
        return self._show(self.max_acceleration)
