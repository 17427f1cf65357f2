"""Where an actuator sits: a cylinder's length L(q) and lever arm r = dL/dq on its joint.

A two-point cylinder spans one joint: its base end is fixed to the driven joint's parent
body, its rod end to the child. Both points are expressed in the joint frame once, so L(q)
and r(q) are vectorized closed forms (Rodrigues rotation about the joint axis, or a slide
along it), with no Pinocchio call per sample. Linkages that are not two points give L as a
table of the joint variable (a C² cubic spline; r is its derivative).

Shapes: q (N,) joint positions in rad (or m); L, r (N,) in m and m/rad (or m/m).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from hydrotraj.plant.chain import Chain
from hydrotraj.splines import PiecewisePolynomial, table_spline


@dataclass(frozen=True, eq=False)
class PointGeometry:
    """A cylinder between point A on the driven joint's parent body and point B on its child.

    Attributes:
        base_point: (3,) A in the driven joint's frame at zero joint motion (m).
        rod_point: (3,) B in the driven joint's moving frame (m).
        axis: (3,) unit joint axis in the joint frame.
        prismatic: True if the driven joint slides along ``axis``.
    """

    base_point: np.ndarray
    rod_point: np.ndarray
    axis: np.ndarray
    prismatic: bool = False
    _terms: tuple[float, float, float] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        for array in (self.base_point, self.rod_point, self.axis):
            array.setflags(write=False)
        b, u, a = self.rod_point, self.axis, self.base_point
        if self.prismatic:
            # B − A = (b − a) + u q: L² = |b − a|² + 2 q u·(b − a) + q².
            d = b - a
            terms = (float(d @ d), float(u @ d), 0.0)
        else:
            # Rodrigues: B(q) = w + (b − w) cos q + (u × b) sin q with w = u (u·b); b − w and
            # u × b are perpendicular and equally long, so
            # L² = |w − a|² + |b − w|² + 2 cos q (w − a)·(b − w) + 2 sin q (w − a)·(u × b).
            w = u * float(u @ b)
            c, e = np.cross(u, b), w - a
            terms = (float(e @ e + (b - w) @ (b - w)), float(e @ (b - w)), float(e @ c))
        object.__setattr__(self, "_terms", terms)

    def length_and_lever(self, q_joint: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Length L (N,) in m and lever arm r = dL/dq (N,) in m/rad (or m/m) at (N,) positions."""
        q = np.asarray(q_joint, dtype=float)
        constant, p, r = self._terms
        if self.prismatic:
            length = np.sqrt(constant + q * (2.0 * p + q))
            return length, (p + q) / length
        cos, sin = np.cos(q), np.sin(q)
        length = np.sqrt(constant + 2.0 * (p * cos + r * sin))
        return length, (r * cos - p * sin) / length


def point_geometry(
    chain: Chain, joint: int, base_in_parent_link: np.ndarray, rod_in_child_link: np.ndarray
) -> PointGeometry:
    """The geometry of a cylinder on q index ``joint`` from its two ends.

    ``base_in_parent_link`` is already expressed in the parent joint's frame (the link frame's
    placement applied), ``rod_in_child_link`` in the driven joint's frame.
    """
    placement = chain.model.jointPlacements[joint + 1]
    return PointGeometry(
        base_point=placement.actInv(np.asarray(base_in_parent_link, dtype=float)),
        rod_point=np.asarray(rod_in_child_link, dtype=float),
        axis=chain.axes[joint],
        prismatic=chain.joint_kinds[joint] == "prismatic",
    )


@dataclass(frozen=True, eq=False)
class TableGeometry:
    """A cylinder whose length is tabulated against the joint variable (linkages).

    Attributes:
        angle: (M,) joint variable, strictly increasing (rad or m).
        length: (M,) cylinder length there (m); a C² cubic spline interpolates it, with end
            slopes from the parabolas through the three end rows.
    """

    angle: np.ndarray
    length: np.ndarray
    _spline: PiecewisePolynomial = field(init=False, repr=False)

    def __post_init__(self) -> None:
        self.angle.setflags(write=False)
        self.length.setflags(write=False)
        object.__setattr__(self, "_spline", table_spline(self.angle, self.length))

    def length_and_lever(self, q_joint: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Length L (N,) in m and lever arm r = dL/dq (N,) at (N,) joint positions."""
        q = np.asarray(q_joint, dtype=float)
        return self._spline(q, 0)[:, 0], self._spline(q, 1)[:, 0]

    def range_ratio(self, q_joint: np.ndarray) -> np.ndarray:
        """(N,) |q − table middle| / half its span: above 1 the table is extrapolated."""
        lo, hi = self.angle[0], self.angle[-1]
        return np.abs(np.asarray(q_joint, dtype=float) - 0.5 * (lo + hi)) / (0.5 * (hi - lo))


Geometry = PointGeometry | TableGeometry
