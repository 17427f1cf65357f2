"""The four-bar linkage's closed form (FourBarGeometry.solve) against an independent solve.

The reference here shares no code with hydrotraj's linkage: the common pin C is found by
scipy's root finder (MINPACK hybrj) on the three constraints of the loop in 3-D,

    n·(C − P_b) = 0,   |C − P_b|² = l1²,   |Π (C − P_j(q))|² = l2²     (Π = I − n nᵀ),

started from the drawn pin and continued in small steps of the joint angle (so it stays on the
drawing's branch); C' and C'' come from differentiating those constraints implicitly (a 3×3
linear solve each), and the brackets' angles, slopes and curvatures from the vectors
P_b → C and P_j → C by the general formulas of a rotating vector. The cylinder's length is
|C − A| and its lever arm dL/dq = (C − A)·C'/L.

What hydrotraj documents is what is checked: the pin keeps the drawn pin's height along the
joint axis (a shaft the rod end acts on, whatever the pivots' heights), the rocker's angle is
relative to the parent and the coupler's relative to the child, both bracket body frames have
x towards the common pin and z along the joint axis (schema.BracketSpec), and ``assembly`` +1
is the side of axis × (P_j − P_b).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pytest
from scipy.optimize import root

from hydrotraj.plant.linkage import FourBarGeometry, FourBarState, LinkageError

MAX_STEP = 0.02
"""Continuation step of the reference (rad): the pin moves a few mm, well inside the basin."""


# --- the independent reference ---------------------------------------------------------------


def rotation(axis: np.ndarray, angle: float) -> np.ndarray:
    """Rodrigues' rotation matrix about the unit ``axis``."""
    k = np.asarray(axis, dtype=float)
    K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + math.sin(angle) * K + (1.0 - math.cos(angle)) * (K @ K)


@dataclass
class LoopPoint:
    """The loop at one joint angle: the pin and its derivatives, the coupler's pivot and
    its derivatives (all (3,), in the frame the loop is written in)."""

    q: float
    pin: np.ndarray
    dpin: np.ndarray
    ddpin: np.ndarray
    pivot: np.ndarray
    dpivot: np.ndarray
    ddpivot: np.ndarray


class Loop:
    """The common pin of a rocker pivoted at ``rocker`` (fixed) and a coupler pivoted at
    ``coupler_at(q)`` (moving with the joint), solved numerically.

    ``coupler_at(q)`` returns the coupler's pivot and its first two derivatives in q.
    The brackets' lengths are the drawing's, measured in the plane perpendicular to ``axis``.
    """

    def __init__(
        self,
        rocker: np.ndarray,
        coupler_at: Callable[[float], tuple[np.ndarray, np.ndarray, np.ndarray]],
        pin_drawn: np.ndarray,
        q_drawn: float,
        axis: np.ndarray,
    ) -> None:
        self.n = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
        self.plane = np.eye(3) - np.outer(self.n, self.n)
        self.rocker = np.asarray(rocker, dtype=float)
        self.coupler_at = coupler_at
        self.q_drawn = q_drawn
        pivot, _, _ = coupler_at(q_drawn)
        drawn = np.asarray(pin_drawn, dtype=float)
        self.pin_drawn = drawn
        self.l1 = float(np.linalg.norm(self.plane @ (self.pin_drawn - self.rocker)))
        self.l2 = float(np.linalg.norm(self.plane @ (self.pin_drawn - pivot)))
        self.side = self._side(self.pin_drawn, pivot)

    def _side(self, pin: np.ndarray, pivot: np.ndarray) -> float:
        return float(self.n @ np.cross(pivot - self.rocker, pin - self.rocker))

    def residual(self, c: np.ndarray, pivot: np.ndarray) -> np.ndarray:
        u, w = self.plane @ (c - self.rocker), self.plane @ (c - pivot)
        return np.array([self.n @ (c - self.pin_drawn), u @ u - self.l1**2, w @ w - self.l2**2])

    def jacobian(self, c: np.ndarray, pivot: np.ndarray) -> np.ndarray:
        u, w = self.plane @ (c - self.rocker), self.plane @ (c - pivot)
        return np.array([self.n, 2.0 * u, 2.0 * w])

    def pin(self, q: float, guess: np.ndarray) -> np.ndarray:
        """The pin at q by the root finder from ``guess``, checked to close the loop."""
        pivot, _, _ = self.coupler_at(q)
        sol = root(self.residual, guess, args=(pivot,), jac=self.jacobian, method="hybr", tol=1e-15)
        scale = self.l1**2 + self.l2**2
        assert np.max(np.abs(self.residual(sol.x, pivot))) < 1e-13 * scale, sol.message
        return sol.x

    def at(self, q: float, guess: np.ndarray) -> LoopPoint:
        """The pin at q and C', C'' from the constraints differentiated once and twice:
        n·C' = 0, u·C' = 0, w·C' = w·P_j' (u, w = Π(C − P_b), Π(C − P_j)); then
        n·C'' = 0, u·C'' = −|C'|², w·C'' = w·P_j'' − |Π(C' − P_j')|²."""
        c = self.pin(q, guess)
        pivot, dpivot, ddpivot = self.coupler_at(q)
        J = self.jacobian(c, pivot)
        w = self.plane @ (c - pivot)
        dc = np.linalg.solve(J, np.array([0.0, 0.0, 2.0 * w @ dpivot]))
        rel = self.plane @ (dc - dpivot)
        rhs = np.array([0.0, -2.0 * dc @ dc, 2.0 * w @ ddpivot - 2.0 * rel @ rel])
        ddc = np.linalg.solve(J, rhs)
        return LoopPoint(q, c, dc, ddc, pivot, dpivot, ddpivot)

    def track(self, qs: np.ndarray) -> list[LoopPoint]:
        """The loop at each of ``qs`` in order, continued from the drawing in steps of at
        most MAX_STEP (a first-order predictor), never changing branch."""
        points = []
        q_now, c_now = self.q_drawn, self.pin_drawn.copy()
        dc_now = self.at(q_now, c_now).dpin
        for q_next in np.asarray(qs, dtype=float):
            steps = max(1, math.ceil(abs(q_next - q_now) / MAX_STEP))
            for q in np.linspace(q_now, q_next, steps + 1)[1:]:
                point = self.at(float(q), c_now + dc_now * (q - q_now))
                assert self._side(point.pin, point.pivot) * self.side > 0, "branch changed"
                q_now, c_now, dc_now = float(q), point.pin, point.dpin
            points.append(point)
        return points


def signed_angle(v: np.ndarray, n: np.ndarray, e1: np.ndarray) -> float:
    """Angle of v about n, measured from e1 (v, e1 perpendicular to n)."""
    return math.atan2(float(n @ np.cross(e1, v)), float(e1 @ v))


def vector_rates(v: np.ndarray, dv: np.ndarray, ddv: np.ndarray, n: np.ndarray) -> tuple:
    """dθ/dq and d²θ/dq² of the angle θ of an in-plane vector v(q) about n:
    θ' = n·(v × v')/|v|², θ'' = n·(v × v'')/|v|² − 2 θ' (v·v')/|v|²."""
    vv = v @ v
    slope = float(n @ np.cross(v, dv)) / vv
    curvature = float(n @ np.cross(v, ddv)) / vv - 2.0 * slope * float(v @ dv) / vv
    return slope, curvature


@dataclass
class Reference:
    """The reference solution at M angles: length, lever, and the brackets' unit x axes,
    slopes and curvatures (rocker relative to the parent, coupler relative to the child)."""

    length: np.ndarray
    lever: np.ndarray
    rocker_x: np.ndarray
    rocker_slope: np.ndarray
    rocker_curvature: np.ndarray
    coupler_x: np.ndarray
    coupler_slope: np.ndarray
    coupler_curvature: np.ndarray
    sine: np.ndarray
    """|sin| of the angle between the brackets: well away from a dead point."""


def reference(loop: Loop, base: np.ndarray, qs: np.ndarray) -> Reference:
    n = loop.n
    rows = []
    for p in loop.track(qs):
        span = p.pin - base
        length = float(np.linalg.norm(span))
        u = loop.plane @ (p.pin - loop.rocker)
        v = loop.plane @ (p.pin - p.pivot)
        dv, ddv = loop.plane @ (p.dpin - p.dpivot), loop.plane @ (p.ddpin - p.ddpivot)
        rocker = vector_rates(u, p.dpin, p.ddpin, n)
        coupler = vector_rates(v, dv, ddv, n)
        sine = float(np.linalg.norm(np.cross(u, v))) / (loop.l1 * loop.l2)
        rows.append(
            (
                length,
                float(span @ p.dpin) / length,
                u / np.linalg.norm(u),
                rocker[0],
                rocker[1],
                v / np.linalg.norm(v),
                coupler[0] - 1.0,  # the child itself turns by q
                coupler[1],
                sine,
            )
        )
    columns = [np.array(c) for c in zip(*rows, strict=True)]
    return Reference(*columns)


# --- geometries ------------------------------------------------------------------------------


@dataclass(frozen=True)
class Drawing:
    """A four-bar as drawn, in the driven joint's frame: the axis through the origin, the
    cylinder's base A, the rocker's pivot, the coupler's pivot at q = 0, the common pin at
    ``q_drawn``; and the range of q it is checked over."""

    name: str
    axis: tuple[float, float, float]
    base: tuple[float, float, float]
    rocker: tuple[float, float, float]
    coupler: tuple[float, float, float]
    pin: tuple[float, float, float]
    q_drawn: float
    q_range: tuple[float, float]

    def loop(self) -> Loop:
        n = np.asarray(self.axis, dtype=float)
        pc = np.asarray(self.coupler, dtype=float)

        def coupler_at(q: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
            p = rotation(n, q) @ pc
            dp = np.cross(n, p)
            return p, dp, np.cross(n, dp)

        return Loop(np.asarray(self.rocker), coupler_at, np.asarray(self.pin), self.q_drawn, n)

    def geometry(self) -> FourBarGeometry:
        """hydrotraj's geometry of the drawing: lengths measured in the plane, the assembly
        from the side of axis × (P_j − P_b) the drawn pin is on."""
        loop = self.loop()
        return FourBarGeometry(
            base_point=np.asarray(self.base, dtype=float),
            rocker_pivot=np.asarray(self.rocker, dtype=float),
            coupler_pivot=np.asarray(self.coupler, dtype=float),
            rocker_length=loop.l1,
            coupler_length=loop.l2,
            assembly=1 if loop.side > 0 else -1,
            axis=np.asarray(self.axis, dtype=float),
            pin_height=float(loop.n @ np.asarray(self.pin, dtype=float)),
        )


def _in_plane_frame(axis: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit vectors spanning the plane perpendicular to ``axis`` (for writing drawings)."""
    helper = np.array([0.0, 0.0, 1.0]) if abs(axis[2]) < 0.9 else np.array([0.0, 1.0, 0.0])
    e1 = np.cross(helper, axis)
    e1 /= np.linalg.norm(e1)
    return e1, np.cross(axis, e1)


def _mirrored(rocker: np.ndarray, pivot: np.ndarray, pin: np.ndarray) -> np.ndarray:
    """The other assembly: the pin reflected across the line through the two pivots."""
    d = (pivot - rocker) / np.linalg.norm(pivot - rocker)
    u = pin - rocker
    return rocker + 2.0 * (u @ d) * d - u


# The example crane's jib linkage (tests/data/fourbar/machine.yaml) in the jib joint's frame,
# which is the boom frame moved by (3.5, 0, 0): every boom point less 3.5 m in x.
CRANE = Drawing(
    name="crane jib",
    axis=(0.0, 0.0, 1.0),
    base=(1.70 - 3.5, -0.30, 0.0),
    rocker=(3.20 - 3.5, -0.10, 0.0),
    coupler=(0.20, 0.10, 0.0),
    pin=(3.504 - 3.5, -0.360, 0.0),
    q_drawn=0.0,
    q_range=(math.radians(-165.0), 0.0),
)


def _tilted() -> Drawing:
    """A tilted axis, pivots and base off the rocker's plane, drawn at 0.4 rad, assembly +1."""
    n = np.array([1.0, -2.0, 2.0]) / 3.0
    e1, e2 = _in_plane_frame(n)

    def at(x: float, y: float, z: float) -> tuple[float, float, float]:
        return tuple(float(c) for c in x * e1 + y * e2 + z * n)

    rocker = np.array(at(-0.35, 0.05, 0.04))
    coupler = np.array(at(0.15, 0.20, -0.06))
    q0 = 0.4
    pivot = rotation(n, q0) @ coupler
    # A pin on the +1 side, 0.45 m from the rocker, 0.30 m from the coupler (in the plane).
    d = (pivot - rocker) - n * (n @ (pivot - rocker))
    dist = float(np.linalg.norm(d))
    a = (0.45**2 - 0.30**2 + dist**2) / (2 * dist)
    h = math.sqrt(0.45**2 - a * a)
    pin = rocker + a * d / dist + h * np.cross(n, d) / dist + 0.03 * n  # off-plane: projected
    return Drawing(
        "tilted axis",
        tuple(n),
        at(-1.6, -0.35, 0.12),
        tuple(rocker),
        tuple(coupler),
        tuple(float(c) for c in pin),
        q0,
        (-0.9, 1.3),
    )


TILTED = _tilted()


def _along_x() -> Drawing:
    """The axis along x, where the plane's first basis vector cannot be the projected x."""
    return Drawing(
        "axis along x",
        axis=(1.0, 0.0, 0.0),
        base=(0.05, -1.8, -0.3),
        rocker=(0.0, -0.3, -0.1),
        coupler=(0.02, 0.2, 0.1),  # 2 cm off the rocker's plane
        pin=(0.0, 0.004, -0.36),
        q_drawn=0.0,
        q_range=(-2.5, 0.0),
    )


ALONG_X = _along_x()


def _crane_mirrored() -> Drawing:
    """The crane's linkage assembled on the other side (assembly +1)."""
    points = (CRANE.rocker, CRANE.coupler, CRANE.pin)
    other = _mirrored(*(np.asarray(p, dtype=float) for p in points))
    return Drawing(
        "crane jib, other assembly",
        CRANE.axis,
        CRANE.base,
        CRANE.rocker,
        CRANE.coupler,
        tuple(float(c) for c in other),
        0.0,
        (math.radians(-165.0), 0.0),
    )


CRANE_MIRRORED = _crane_mirrored()
DRAWINGS = [CRANE, CRANE_MIRRORED, TILTED, ALONG_X]
ANGLES = 361
"""Joint angles each drawing is checked at."""


@pytest.fixture(scope="module", params=DRAWINGS, ids=[d.name for d in DRAWINGS])
def solved(request: pytest.FixtureRequest) -> tuple[Drawing, np.ndarray, FourBarState, Reference]:
    drawing: Drawing = request.param
    qs = np.linspace(*drawing.q_range, ANGLES)
    ref = reference(drawing.loop(), np.asarray(drawing.base, dtype=float), qs)
    return drawing, qs, drawing.geometry().solve(qs), ref


# --- the checks ------------------------------------------------------------------------------


def _assert_scaled(actual: np.ndarray, expected: np.ndarray, rtol: float) -> None:
    """Agreement to ``rtol`` of the series' largest magnitude (entries through zero are safe)."""
    scale = float(np.max(np.abs(expected)))
    np.testing.assert_allclose(actual, expected, rtol=0.0, atol=rtol * scale)


def test_reference_is_well_conditioned_and_consistent(solved) -> None:
    # The reference's own derivatives against central differences of its own solve
    # (O(h²) with h = 1e-5: agreement to ~1e-9), and no dead point near the checked range.
    drawing, qs, _, ref = solved
    assert np.min(ref.sine) > 0.05
    loop, base = drawing.loop(), np.asarray(drawing.base, dtype=float)
    h = 1e-5
    sample = qs[::30]
    plus = reference(loop, base, sample + h)
    minus = reference(loop, base, sample - h)
    mid = reference(loop, base, sample)
    _assert_scaled((plus.length - minus.length) / (2 * h), mid.lever, 1e-8)
    _assert_scaled((plus.rocker_slope - minus.rocker_slope) / (2 * h), mid.rocker_curvature, 1e-7)
    _assert_scaled(
        (plus.coupler_slope - minus.coupler_slope) / (2 * h), mid.coupler_curvature, 1e-7
    )


def test_length_and_lever_match_the_reference(solved) -> None:
    # Both are exact solutions of the same loop: agreement to round-off (measured ≤ 1e-14
    # relative; 1e-10 leaves room for the root finder's tolerance).
    drawing, qs, state, ref = solved
    np.testing.assert_allclose(state.length, ref.length, rtol=1e-10)
    _assert_scaled(state.lever, ref.lever, 1e-10)
    length, lever = drawing.geometry().length_and_lever(qs)
    np.testing.assert_array_equal(length, state.length)
    np.testing.assert_array_equal(lever, state.lever)


def test_bracket_slopes_and_curvatures_match_the_reference(solved) -> None:
    _, _, state, ref = solved
    _assert_scaled(state.rocker.slope, ref.rocker_slope, 1e-10)
    _assert_scaled(state.rocker.curvature, ref.rocker_curvature, 1e-9)
    _assert_scaled(state.coupler.slope, ref.coupler_slope, 1e-10)
    _assert_scaled(state.coupler.curvature, ref.coupler_curvature, 1e-9)


def test_bracket_body_frames_point_at_the_common_pin(solved) -> None:
    # The brackets' bodies are written with x from the pivot towards the common pin and z along
    # the joint axis (schema.BracketSpec). In the model, a bracket's body frame is
    # body_rotation() turned about the axis by the bracket's angle, and the coupler's joint
    # also turns with the child by q: so R(axis, φ_rocker) x̂ and R(axis, q + φ_coupler) x̂
    # must be the reference's unit vectors P_b → C and P_j → C.
    drawing, qs, state, ref = solved
    geometry = drawing.geometry()
    frame = geometry.body_rotation()
    axis = np.asarray(drawing.axis, dtype=float)
    np.testing.assert_allclose(frame.T @ frame, np.eye(3), atol=1e-15)
    assert np.linalg.det(frame) == pytest.approx(1.0, abs=1e-15)
    np.testing.assert_allclose(frame[:, 2], axis, atol=1e-15)
    for i, q in enumerate(qs):
        rocker_x = rotation(axis, state.rocker.angle[i]) @ frame[:, 0]
        coupler_x = rotation(axis, q + state.coupler.angle[i]) @ frame[:, 0]
        np.testing.assert_allclose(rocker_x, ref.rocker_x[i], atol=1e-12)
        np.testing.assert_allclose(coupler_x, ref.coupler_x[i], atol=1e-12)


def _wrapped(angle: np.ndarray) -> np.ndarray:
    """Angles into [−π, π)."""
    return (angle + math.pi) % (2 * math.pi) - math.pi


def test_angles_are_measured_from_the_joint_frames_x_axis() -> None:
    # Where the axis is z, the plane's first direction is the frame's x axis: the rocker's
    # angle is the direction of P_b → C in the parent's x-y plane, the coupler's that of
    # P_j → C in the child's (the parent's turned by q).
    qs = np.linspace(*CRANE.q_range, 91)
    state = CRANE.geometry().solve(qs)
    points = CRANE.loop().track(qs)
    z, x = np.array([0.0, 0.0, 1.0]), np.array([1.0, 0.0, 0.0])
    pb = np.asarray(CRANE.rocker)
    rocker = np.array([signed_angle(p.pin - pb, z, x) for p in points])
    coupler = np.array([signed_angle(p.pin - p.pivot, z, rotation(z, p.q) @ x) for p in points])
    np.testing.assert_allclose(_wrapped(state.rocker.angle - rocker), 0.0, atol=1e-12)
    np.testing.assert_allclose(_wrapped(state.coupler.angle - coupler), 0.0, atol=1e-12)


def test_the_drawn_pin_is_reproduced_at_the_drawn_angle() -> None:
    # At q_drawn the solved pin is the drawing's pin projected into the rocker's plane: the
    # cylinder's length is |pin − A| there.
    for drawing in DRAWINGS:
        loop = drawing.loop()
        expected = float(np.linalg.norm(loop.pin_drawn - np.asarray(drawing.base)))
        state = drawing.geometry().solve(np.array([drawing.q_drawn]))
        assert state.length[0] == pytest.approx(expected, rel=1e-13), drawing.name


def _pivot_distance(drawing: Drawing, qs: np.ndarray) -> np.ndarray:
    """|Π(P_j(q) − P_b)|: the loop closes iff |l1 − l2| ≤ this ≤ l1 + l2."""
    n = np.asarray(drawing.axis, dtype=float)
    plane = np.eye(3) - np.outer(n, n)
    pc, pb = np.asarray(drawing.coupler), np.asarray(drawing.rocker)
    return np.array([np.linalg.norm(plane @ (rotation(n, q) @ pc - pb)) for q in qs])


def test_a_loop_that_opens_names_its_first_sample() -> None:
    # The crane's pivots are farthest apart (0.5398 m) at q = −8.13 deg; brackets 0.25 m and
    # 0.26 m reach 0.51 m, so the loop opens somewhere between −60 deg (where it closes) and
    # −5 deg. The first sample that cannot close is the first whose pivot distance exceeds
    # l1 + l2 (the triangle inequality), computed here without hydrotraj.
    l1, l2 = 0.25, 0.26
    geometry = FourBarGeometry(
        base_point=np.asarray(CRANE.base),
        rocker_pivot=np.asarray(CRANE.rocker),
        coupler_pivot=np.asarray(CRANE.coupler),
        rocker_length=l1,
        coupler_length=l2,
        assembly=-1,
        axis=np.asarray(CRANE.axis),
    )
    qs = np.linspace(math.radians(-60.0), math.radians(-5.0), 400)
    distance = _pivot_distance(CRANE, qs)
    assert distance[0] < l1 + l2 < distance.max()
    first = int(np.argmax(distance > l1 + l2))
    with pytest.raises(LinkageError) as err:
        geometry.solve(qs)
    assert err.value.sample == first
    assert "cannot close" in err.value.reason
    # Every sample before it is fine.
    geometry.solve(qs[:first])


def test_a_dead_point_names_its_first_sample() -> None:
    # Brackets that just reach the pivots' largest distance (l1 + l2 = D_max (1 + 1e-9)): the
    # loop closes at every angle but the brackets line up near q* = −8.13 deg. The first sample
    # whose brackets are within the documented 1e-3 of a line (|sin| of their angle, from the
    # reference's own solve) is the one reported.
    pb, pc = np.asarray(CRANE.rocker), np.asarray(CRANE.coupler)
    d_max = float(np.linalg.norm(pb) + np.linalg.norm(pc))
    l1 = 0.25
    l2 = d_max * (1 + 1e-9) - l1
    q_star = math.atan2(-pb[1], -pb[0]) - math.atan2(pc[1], pc[0])
    qs = q_star + np.linspace(-0.01, 0.01, 201)  # q* itself is sample 100
    distance = _pivot_distance(CRANE, qs)
    assert np.all(distance <= l1 + l2)
    # The angle between the brackets where the pivots are D apart (law of cosines).
    cosine = (l1 * l1 + l2 * l2 - distance**2) / (2 * l1 * l2)
    sine = np.sqrt(np.clip(1.0 - cosine**2, 0.0, None))
    first = int(np.argmax(sine < 1e-3))
    assert 0 < first < 100 and sine[first - 1] > 1.05e-3  # clear of the threshold
    geometry = FourBarGeometry(
        base_point=np.asarray(CRANE.base),
        rocker_pivot=pb,
        coupler_pivot=pc,
        rocker_length=l1,
        coupler_length=l2,
        assembly=-1,
        axis=np.asarray(CRANE.axis),
    )
    with pytest.raises(LinkageError) as err:
        geometry.solve(qs)
    assert err.value.sample == first
    assert "dead point" in err.value.reason


def test_the_first_failing_sample_is_reported_whatever_its_kind() -> None:
    # solve() documents that it raises "at the first sample where it cannot close or passes a
    # dead point". A sweep of the crane's linkage over a full turn with brackets whose
    # difference is just under the pivots' least distance (|l1 − l2| = D_min (1 − 1e-9),
    # D_min = |P_b| − |p_c| = 0.0926 m at q = 171.87 deg) and whose sum (0.5 m) is short of the
    # largest (0.5398 m at −8.13 deg): the folded brackets line up near 171.87 deg, early in
    # the sweep, and the loop opens near the far end. The first failing sample is the dead
    # point's (index from the law of cosines, as in the test above).
    pb, pc = np.asarray(CRANE.rocker), np.asarray(CRANE.coupler)
    d_min = float(np.linalg.norm(pb) - np.linalg.norm(pc))
    total, difference = 0.5, d_min * (1 - 1e-9)
    l1, l2 = (total + difference) / 2, (total - difference) / 2
    q_far = math.atan2(-pb[1], -pb[0]) - math.atan2(pc[1], pc[0])
    qs = np.linspace(q_far + math.pi - 0.3, q_far + 2 * math.pi, 2001)
    distance = _pivot_distance(CRANE, qs)
    opens = (distance > l1 + l2) | (distance < abs(l1 - l2))
    cosine = (l1 * l1 + l2 * l2 - distance**2) / (2 * l1 * l2)
    sine = np.sqrt(np.clip(1.0 - cosine**2, 0.0, None))
    dead = ~opens & (sine < 1e-3)
    first_dead, first_open = int(np.argmax(dead)), int(np.argmax(opens))
    assert dead.any() and opens.any() and first_dead < first_open
    geometry = FourBarGeometry(
        base_point=np.asarray(CRANE.base),
        rocker_pivot=pb,
        coupler_pivot=pc,
        rocker_length=l1,
        coupler_length=l2,
        assembly=-1,
        axis=np.asarray(CRANE.axis),
    )
    with pytest.raises(LinkageError) as err:
        geometry.solve(qs)
    assert (err.value.sample, "dead point" in err.value.reason) == (first_dead, True), (
        f"reported sample {err.value.sample} ({err.value.reason}); the first failing sample is "
        f"{first_dead} (a dead point), the loop opens only at {first_open}"
    )
