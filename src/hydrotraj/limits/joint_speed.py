"""Joint speed: every joint with a speed limit (``max_speed`` in the machine file) moves no
faster than it along the whole trajectory."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from hydrotraj.limits.base import Limit, ScaleBound
from hydrotraj.limits.path import NO_BOUND, AlongPath
from hydrotraj.physics.state import PlantState
from hydrotraj.plant.plant import Plant
from hydrotraj.units import display


@dataclass(frozen=True, eq=False)
class JointSpeed(Limit):
    """ratio = |q̇| / max speed (N,), for every joint (coupled ones too) with a speed limit.
    Speeds scale as 1/k: k ≥ max |q̇| / max speed, in closed form; along a path a joint's
    speed is |q'(s)|·ṡ, so ṡ² ≤ (max speed / |q'|)². A design limit: no size removes it."""

    kind: ClassVar[str] = "joint_speed"
    title: ClassVar[str] = "speed"
    unresolved: ClassVar[str] = (
        "a joint's speed limit of the design, which only a longer duration meets"
    )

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
        return ScaleBound(
            float(np.max(self.speed)) / self.max_speed, f"{self.component} {self.title}"
        )

    @classmethod
    def speed_limit(cls, along: AlongPath) -> np.ndarray | None:
        limits = along.plant.chain.max_speeds
        if limits is None or not np.isfinite(limits).any():
            return None
        rate = np.abs(along.plant.coupling.full_rate(along.motion.dq))[:, : len(limits)]
        rate = rate / along.unit_s
        top = np.asarray(limits, dtype=float)[None, : rate.shape[1]]
        with np.errstate(divide="ignore", invalid="ignore"):
            bound = np.where((rate > 0) & np.isfinite(top), (top / rate) ** 2, NO_BOUND)
        return np.min(bound, axis=1)

    def _show(self, value: float) -> str:
        if self.joint_kind == "revolute":
            return display("angular_speed", value)
        return f"{value:.3f} m/s"

    def demand_text(self, sample: int) -> str:
        return self._show(float(self.speed[sample]))

    def capacity_text(self, sample: int) -> str:
        return self._show(self.max_speed)
