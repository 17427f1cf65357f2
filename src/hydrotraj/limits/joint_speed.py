"""Joint speed: every joint with a speed limit (``max_speed`` in the machine file) moves no
faster than it along the whole trajectory."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from hydrotraj.limits.base import Limit, ScaleBound
from hydrotraj.physics.state import PlantState
from hydrotraj.plant.plant import Plant
from hydrotraj.units import display


@dataclass(frozen=True, eq=False)
class JointSpeed(Limit):
    """ratio = |q̇| / max speed (N,), for every joint (coupled ones too) with a speed limit.
    Speeds scale as 1/k: k ≥ max |q̇| / max speed, in closed form."""

    kind: ClassVar[str] = "joint_speed"
    title: ClassVar[str] = "joint speed"

    speed: np.ndarray
    max_speed: float
    joint_kind: str

    @classmethod
    def collect(cls, plant: Plant, state: PlantState) -> list[Limit]:
        limits: list[Limit] = []
        chain = plant.chain
        assert chain.max_speeds is not None
        for k, name in enumerate(chain.joint_names):
            top = float(chain.max_speeds[k])
            if not math.isfinite(top):
                continue
            speed = np.abs(state.qd[:, k])
            limits.append(cls(name, name, speed / top, speed, top, chain.joint_kinds[k]))
        return limits

    def scale_bound(self, floor: float) -> ScaleBound:
        return ScaleBound(float(np.max(self.speed)) / self.max_speed, f"{self.component} speed")

    def _show(self, value: float) -> str:
        if self.joint_kind == "revolute":
            return display("angular_speed", value)
        return f"{value:.3f} m/s"

    def demand_text(self, sample: int) -> str:
        return self._show(float(self.speed[sample]))

    def capacity_text(self, sample: int) -> str:
        return self._show(self.max_speed)
