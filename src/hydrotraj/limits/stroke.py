"""Cylinder stroke: the length must stay between fully retracted and fully extended."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from hydrotraj.limits.base import GeometricLimit, Limit, nearer_stop
from hydrotraj.physics.state import PlantState
from hydrotraj.plant.params import CylinderParams
from hydrotraj.plant.plant import Plant


@dataclass(frozen=True, eq=False)
class Stroke(GeometricLimit):
    """ratio = |L − mid-stroke length| / half the stroke (N,), for every cylinder."""

    kind: ClassVar[str] = "stroke"
    title: ClassVar[str] = "stroke"
    unresolved: ClassVar[str] = "the path leaves the cylinder's stroke at any speed"

    size: CylinderParams
    length: np.ndarray

    @classmethod
    def collect(cls, plant: Plant, state: PlantState) -> list[Limit]:
        limits: list[Limit] = []
        for model in state.models:
            length = state.actuators[model.name].length
            if length is None or not isinstance(model.size, CylinderParams):
                continue
            half = model.size.stroke_m / 2.0
            ratio = np.abs(length - (model.size.closed_length_m + half)) / half
            limits.append(cls(model.name, model.layout.joint, ratio, model.size, length))
        return limits

    def demand_text(self, sample: int) -> str:
        return f"{self.length[sample]:.3f} m"

    def capacity_text(self, sample: int) -> str:
        lo = self.size.closed_length_m
        return f"{lo:.3f}–{lo + self.size.stroke_m:.3f} m"

    @property
    def stop_quantity(self) -> str:
        return "prismatic"

    def stop_distance(self, sample: int) -> tuple[float, str]:
        """Signed length (m) to the nearer end: fully retracted at the closed length, fully
        extended a stroke beyond it."""
        closed = self.size.closed_length_m
        return nearer_stop(
            float(self.length[sample]),
            closed,
            closed + self.size.stroke_m,
            ("retracted", "extended"),
        )
