"""Joint range: every joint with limits stays within them along the whole trajectory."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from hydrotraj.limits.base import GeometricLimit, Limit, nearer_stop
from hydrotraj.physics.state import PlantState
from hydrotraj.plant.plant import Plant
from hydrotraj.units import joint_value


@dataclass(frozen=True, eq=False)
class JointRange(GeometricLimit):
    """ratio = |q − mid-range| / half the range (N,), for every joint (coupled ones too) with
    finite limits."""

    kind: ClassVar[str] = "joint_limit"
    title: ClassVar[str] = "joint limit"
    unresolved: ClassVar[str] = "the path leaves the joint's range at any speed"

    position: np.ndarray
    lower: float
    upper: float
    joint_kind: str

    @classmethod
    def collect(cls, plant: Plant, state: PlantState) -> list[Limit]:
        limits: list[Limit] = []
        chain = plant.chain
        for k, name in enumerate(chain.joint_names):
            lo, hi = (float(v) for v in chain.limits[k])
            if not (math.isfinite(lo) and math.isfinite(hi)):
                continue
            q = state.q[:, k]
            ratio = np.abs(q - 0.5 * (lo + hi)) / (0.5 * (hi - lo))
            limits.append(cls(name, name, ratio, q, lo, hi, chain.joint_kinds[k]))
        return limits

    def demand_text(self, sample: int) -> str:
        return joint_value(self.joint_kind, float(self.position[sample]))

    def capacity_text(self, sample: int) -> str:
        return (
            f"{joint_value(self.joint_kind, self.lower)}…{joint_value(self.joint_kind, self.upper)}"
        )

    @property
    def stop_quantity(self) -> str:
        return self.joint_kind

    def stop_distance(self, sample: int) -> tuple[float, str]:
        """Signed distance (rad, or m for a prismatic joint) to the nearer joint limit."""
        return nearer_stop(float(self.position[sample]), self.lower, self.upper, ("lower", "upper"))
