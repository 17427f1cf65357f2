"""A cylinder that drives its joint through a four-bar (bracket) linkage.

Loader, forestry and excavator booms often drive a joint through two brackets: a rocker
pinned to the parent body, a coupler pinned to the child, and a common pin where they meet and
where the cylinder's rod end pushes. For a joint angle q the common pin C is where two circles
meet, about the rocker's pivot P_b (radius l1, fixed in the parent) and the coupler's pivot
P_j(q) (radius l2, turning with the child), on the side the assembly names:

    d = P_j − P_b, D = |d|, a = (l1² − l2² + D²) / (2D), h = √(l1² − a²),
    C = P_b + a d/D + σ h ⊥(d)/D        (σ = +1: the side of axis × d),

in the plane perpendicular to the joint axis; along the axis the pin keeps the height it
was drawn at (it is a shaft through both brackets). The derivatives follow from the two
circle constraints, (C − P_b)·C' = 0 and (C − P_j)·(C' − P_j') = 0 (and once more for C''), a
2×2 system that is singular exactly at a dead point, where the two brackets line up.

The rod end R acts at the common pin, or at a point of one bracket (a plate: the rod end of
a forestry crane's tilt cylinder a few centimetres off the pin): fixed in that bracket's
frame (origin at its pivot O, x towards C), it turns with the bracket's angle ψ about O,
R' = O' + ψ' axis × (R − O). The cylinder's length is L = |R − A|, its lever arm
r = (R − A)·R'/L.

The brackets' own angles, φ(q) (the rocker's relative to the parent, the coupler's relative to
the child) with φ' and φ'', make them passive joints of the Pinocchio model with a nonlinear
coupling: their inertia and weight reach the independent joints by virtual work, τ_q += φ' τ_φ.

Shapes: q (N,) joint angles (rad); points (3,) in the driven joint's frame (m).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from hydrotraj.errors import DomainError

DEAD_POINT_SINE = 1e-3
"""The brackets count as lined up (a dead point) below this sine of the angle between them."""


class LinkageError(DomainError):
    """A linkage that does not close, or passes a dead point, at a sample of a trajectory.

    Attributes:
        sample: the index of the first such sample; reason: what happens there.
    """

    def __init__(self, field: str, sample: int, reason: str) -> None:
        self.sample = sample
        self.reason = reason
        super().__init__(field, reason)


@dataclass(frozen=True)
class BracketMotion:
    """A bracket's angle about the joint axis and its derivatives with respect to q, (N,)."""

    angle: np.ndarray
    slope: np.ndarray
    curvature: np.ndarray


@dataclass(frozen=True)
class FourBarState:
    """The linkage at N joint angles: the cylinder's length and lever arm, the brackets."""

    length: np.ndarray
    lever: np.ndarray
    rocker: BracketMotion
    coupler: BracketMotion


def _basis(axis: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit vectors e1, e2 = axis × e1 spanning the plane perpendicular to ``axis``; e1 is
    the frame's x axis where the axis is z."""
    x = np.array([1.0, 0.0, 0.0])
    e1 = x - (x @ axis) * axis
    if np.linalg.norm(e1) < 1e-9:
        y = np.array([0.0, 1.0, 0.0])
        e1 = y - (y @ axis) * axis
    e1 /= np.linalg.norm(e1)
    return e1, np.cross(axis, e1)


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]


def _dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.sum(a * b, axis=1)


def _perp(v: np.ndarray) -> np.ndarray:
    return np.column_stack([-v[:, 1], v[:, 0]])


def _short_length(value: float) -> str:
    """``"0.012 m"``, or ``"0.0034 mm"`` below a millimetre."""
    return f"{value:.3f} m" if value >= 1e-3 else f"{value * 1e3:.2g} mm"


@dataclass(frozen=True, eq=False)
class FourBarGeometry:
    """A four-bar linkage on a revolute joint, all points in the driven joint's frame.

    Attributes:
        base_point: (3,) the cylinder's base end A, on the parent body (fixed).
        rocker_pivot: (3,) P_b, the rocker's pin on the parent body (fixed).
        coupler_pivot: (3,) p_j, the coupler's pin on the child body at q = 0 (it turns with q).
        rocker_length, coupler_length: l1 and l2, pivot to common pin (m).
        assembly: +1 or −1, the side of the line P_b → P_j the common pin lies on (+1: the
            side of axis × (P_j − P_b)).
        axis: (3,) unit joint axis.
        pin_height: the common pin's coordinate along the axis (m): it is a shaft through
            both brackets, and the rod end acts at the height it was drawn at, whatever the
            pivots' heights (stacked brackets). None: the rocker pivot's.
        rod_bracket, rod_point: where the rod end acts: None, the common pin; else
            ``"rocker"`` or ``"coupler"`` and the (3,) point in that bracket's frame (origin
            at its pivot, x towards the common pin in the plane, z along the axis).
    """

    base_point: np.ndarray
    rocker_pivot: np.ndarray
    coupler_pivot: np.ndarray
    rocker_length: float
    coupler_length: float
    assembly: int
    axis: np.ndarray
    name: str = "linkage"
    pin_height: float | None = None
    rod_bracket: str | None = None
    rod_point: np.ndarray | None = None
    _plane: tuple[np.ndarray, np.ndarray] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        for array in (self.base_point, self.rocker_pivot, self.coupler_pivot, self.axis):
            array.setflags(write=False)
        if self.rod_point is not None:
            self.rod_point.setflags(write=False)
        object.__setattr__(self, "_plane", _basis(self.axis))

    def _in_plane(self, point: np.ndarray) -> np.ndarray:
        e1, e2 = self._plane
        return np.array([point @ e1, point @ e2])

    def solve(self, q_joint: np.ndarray) -> FourBarState:
        """The linkage at (N,) joint angles.

        Raises:
            LinkageError: at the first sample where it cannot close or passes a dead point.
        """
        # A loop that opens makes NaNs before it is reported: no warnings on the way.
        with np.errstate(invalid="ignore", divide="ignore"):
            return self._solve(q_joint)

    def _solve(self, q_joint: np.ndarray) -> FourBarState:
        q = np.asarray(q_joint, dtype=float)
        e1, e2 = self._plane
        l1, l2 = self.rocker_length, self.coupler_length
        pb = self._in_plane(self.rocker_pivot)[None, :]
        pj0 = self._in_plane(self.coupler_pivot)
        cos, sin = np.cos(q)[:, None], np.sin(q)[:, None]
        # The child turns about the axis through the frame's origin: in the plane, a rotation.
        pj = pj0[None, :] * cos + _perp(pj0[None, :]) * sin
        dpj, ddpj = _perp(pj), -pj
        d = pj - pb
        distance = np.sqrt(_dot(d, d))
        a = (l1 * l1 - l2 * l2 + distance * distance) / (2.0 * distance)
        h2 = l1 * l1 - a * a
        # Round-off leaves h² a hair below 0 where the brackets lie in line: a dead point,
        # not a loop that opens.
        opens = ~(h2 >= -1e-12 * l1 * l1)
        h = np.sqrt(np.maximum(h2, 0.0))
        c = pb + (a / distance)[:, None] * d + (self.assembly * h / distance)[:, None] * _perp(d)
        u1, v = c - pb, c - pj
        det = _cross(u1, v)
        dead = ~opens & (np.abs(det) / (l1 * l2) < DEAD_POINT_SINE)
        if np.any(opens | dead):
            i = int(np.argmax(opens | dead))
            raise LinkageError("", i, self._failure(i, distance[i], bool(opens[i])))
        # (C − P_b)·C' = 0 and (C − P_j)·(C' − P_j') = 0, by Cramer's rule.
        b2 = _dot(v, dpj)
        dc = np.column_stack([-u1[:, 1] * b2, u1[:, 0] * b2]) / det[:, None]
        b1 = -_dot(dc, dc)
        rel = dc - dpj
        b2 = -_dot(rel, rel) + _dot(v, ddpj)
        ddc = np.column_stack([v[:, 1] * b1 - u1[:, 1] * b2, -v[:, 0] * b1 + u1[:, 0] * b2])
        ddc /= det[:, None]
        dv, ddv = dc - dpj, ddc - ddpj
        if self.rod_bracket is None:
            # The common pin in 3D, at its drawn height along the axis.
            height = self.rocker_pivot @ self.axis if self.pin_height is None else self.pin_height
            rod, drod = c, dc
        elif self.rod_bracket == "rocker":
            height = self.rocker_pivot @ self.axis
            rod, drod = _on_bracket(self.rod_point, pb, np.zeros_like(pb), u1, dc, l1)
        else:
            height = self.coupler_pivot @ self.axis
            rod, drod = _on_bracket(self.rod_point, pj, dpj, v, dv, l2)
        if self.rod_point is not None:
            height = height + self.rod_point[2]
        end = rod[:, :1] * e1 + rod[:, 1:] * e2 + height * self.axis
        dend = drod[:, :1] * e1 + drod[:, 1:] * e2
        span = end - self.base_point
        length = np.sqrt(np.sum(span * span, axis=1))
        lever = np.sum(span * dend, axis=1) / length
        rocker = BracketMotion(
            np.arctan2(u1[:, 1], u1[:, 0]), _cross(u1, dc) / (l1 * l1), _cross(u1, ddc) / (l1 * l1)
        )
        # The coupler's angle relative to the child, which has turned by q.
        coupler = BracketMotion(
            np.arctan2(v[:, 1], v[:, 0]) - q,
            _cross(v, dv) / (l2 * l2) - 1.0,
            _cross(v, ddv) / (l2 * l2),
        )
        return FourBarState(length, lever, rocker, coupler)

    def _failure(self, sample: int, distance: float, opens: bool) -> str:
        """Why the linkage fails at a sample: its loop opens, or its brackets line up."""
        if not opens:
            return "the linkage passes a dead point: its two brackets line up there"
        l1, l2 = self.rocker_length, self.coupler_length
        gap = distance - (l1 + l2) if distance > l1 + l2 else abs(l1 - l2) - distance
        return (
            f"the linkage cannot close: its pivots are {distance:.3f} m apart and the brackets "
            f"({l1:.3f} m and {l2:.3f} m) miss each other by {_short_length(gap)}"
        )

    def length_and_lever(self, q_joint: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Length L (N,) in m and lever arm r = dL/dq (N,) in m/rad at (N,) joint angles."""
        state = self.solve(q_joint)
        return state.length, state.lever

    def rod_end_in_bracket(self) -> tuple[str, np.ndarray]:
        """(bracket, (3,) point in its frame): where the rod end acts, the common pin being
        the rocker's length along the rocker's x axis at the pin's height."""
        if self.rod_bracket is not None and self.rod_point is not None:
            return self.rod_bracket, self.rod_point.copy()
        height = 0.0
        if self.pin_height is not None:
            height = self.pin_height - float(self.rocker_pivot @ self.axis)
        return "rocker", np.array([self.rocker_length, 0.0, height])

    def body_rotation(self) -> np.ndarray:
        """(3, 3) the brackets' body frame in their joint frame at angle 0: x along e1, z along
        the axis (so the body's x axis points from its pivot to the common pin)."""
        e1, e2 = self._plane
        return np.column_stack([e1, e2, self.axis])


def _on_bracket(
    point: np.ndarray,
    pivot: np.ndarray,
    pivot_rate: np.ndarray,
    to_pin: np.ndarray,
    to_pin_rate: np.ndarray,
    length: float,
) -> tuple[np.ndarray, np.ndarray]:
    """(N, 2) a bracket's point in the plane and its rate d/dq: ``point`` (3,) in the
    bracket's frame, whose (N, 2) pivot moves at ``pivot_rate`` and whose x axis is
    ``to_pin`` / ``length`` (pivot to common pin), turning at cross(to_pin, to_pin_rate) / l²."""
    x = to_pin / length
    at = pivot + point[0] * x + point[1] * _perp(x)
    turn = _cross(to_pin, to_pin_rate) / (length * length)
    return at, pivot_rate + turn[:, None] * _perp(at - pivot)


def bracket_angles(state: FourBarState, q_joint: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(N,) the rocker's and the coupler's x axes (pivot to common pin) as angles in the
    plane of the joint frame (e1 at 0), at the (N,) joint angles ``state`` was solved at."""
    return state.rocker.angle, state.coupler.angle + np.asarray(q_joint, dtype=float)


def assembly_of(
    rocker_pivot: np.ndarray, coupler_pivot: np.ndarray, pin: np.ndarray, axis: np.ndarray
) -> int:
    """The assembly (+1 or −1) of a drawing's common pin: the side of P_b → P_j it lies on."""
    side = float(np.cross(coupler_pivot - rocker_pivot, pin - rocker_pivot) @ axis)
    return 1 if side >= 0 else -1
