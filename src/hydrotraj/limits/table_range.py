"""Length table range: a cylinder given by a length table is not extrapolated silently."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from hydrotraj.limits.base import GeometricLimit, Limit, nearer_stop
from hydrotraj.physics.state import PlantState
from hydrotraj.plant.geometry import TableGeometry
from hydrotraj.plant.plant import Plant
from hydrotraj.units import joint_value


@dataclass(frozen=True, eq=False)
class TableRange(GeometricLimit):
    """ratio = |q − table middle| / half the table's span (N,): above 1 the table would be
    extrapolated."""

    kind: ClassVar[str] = "table_range"
    title: ClassVar[str] = "length table"
    unresolved: ClassVar[str] = "the path leaves the cylinder's length table at any speed"

    table: TableGeometry
    position: np.ndarray
    joint_kind: str

    @classmethod
    def collect(cls, plant: Plant, state: PlantState) -> list[Limit]:
        limits: list[Limit] = []
        kinds = dict(zip(plant.independent_names, plant.independent_kinds, strict=True))
        for model in state.models:
            geometry = model.layout.geometry
            if not isinstance(geometry, TableGeometry):
                continue
            q = state.trajectory.q[:, model.layout.column]
            joint = model.layout.joint
            limits.append(
                cls(model.name, joint, geometry.range_ratio(q), geometry, q, kinds[joint])
            )
        return limits

    def demand_text(self, sample: int) -> str:
        return joint_value(self.joint_kind, float(self.position[sample]))

    def capacity_text(self, sample: int) -> str:
        lo = joint_value(self.joint_kind, float(self.table.angle[0]))
        hi = joint_value(self.joint_kind, float(self.table.angle[-1]))
        return f"table {lo}…{hi}"

    @property
    def stop_quantity(self) -> str:
        return self.joint_kind

    def stop_distance(self, sample: int) -> tuple[float, str]:
        """Signed distance (rad, or m for a prismatic joint) to the nearer end of the table's
        joint column: beyond it the length would be extrapolated."""
        return nearer_stop(
            float(self.position[sample]),
            float(self.table.angle[0]),
            float(self.table.angle[-1]),
            ("table's lower", "table's upper"),
        )
