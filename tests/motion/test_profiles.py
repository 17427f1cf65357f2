"""Joint profiles: closed-form via velocities, continuity, rest at the ends, sampling.

The profiles are paths q(s) in the path parameter s in [0, 1]; a trajectory through
waypoints at instants ``knots`` (s) is the path through them at s = knots / T, traversed by
the uniform time law s = t / T (T = knots[-1]) and sampled by
:func:`~hydrotraj.motion.trajectory.sample`. Where a test looks at instants that are not a
trajectory's samples (not starting at 0, a single instant), it evaluates the path at s = t / T
and applies the uniform law's chain rule by hand: dq/dt = q'(s) / T, d²q/dt² = q''(s) / T².
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from hydrotraj.motion.path import JointPath
from hydrotraj.motion.profiles import (
    Trapezoid,
    cubic_via,
    quintic,
    s_curve,
    trapezoidal_corners,
)
from hydrotraj.motion.task import PROFILES
from hydrotraj.motion.timelaw import UniformTimeLaw
from hydrotraj.motion.trajectory import (
    MIN_SAMPLES_PER_SEGMENT,
    SamplingError,
    Trajectory,
    sample,
    sample_times,
)

EPS = 1e-7


def _path(
    waypoints: np.ndarray, knots: np.ndarray, profile: str, blend_fraction: float
) -> JointPath:
    knots = np.asarray(knots, dtype=float)
    return JointPath(knots / knots[-1], waypoints, profile, blend_fraction)


def plan(
    waypoints: np.ndarray,
    knots: np.ndarray,
    profile: str = "cubic-via",
    sample_rate_hz: float = 200.0,
    blend_fraction: float = 1.0 / 3.0,
    t: np.ndarray | None = None,
) -> Trajectory:
    """The trajectory through (P, n) ``waypoints`` at (P,) instants ``knots`` (from 0 s)."""
    path = _path(waypoints, knots, profile, blend_fraction)
    return sample(path, UniformTimeLaw(float(knots[-1])), sample_rate_hz, t)


def at(
    waypoints: np.ndarray,
    knots: np.ndarray,
    profile: str,
    t: np.ndarray,
    blend_fraction: float = 1.0 / 3.0,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """q, dq/dt, d²q/dt² (N, n) of the same motion at any (N,) instants t (s)."""
    duration = float(knots[-1])
    path = _path(waypoints, knots, profile, blend_fraction)
    q, dq, ddq = path.evaluate(np.asarray(t, dtype=float) / duration)
    return q, dq / duration, ddq / duration**2


@st.composite
def path(draw: st.DrawFn, min_points: int = 2, max_points: int = 7) -> tuple[np.ndarray, ...]:
    """(P, n) waypoints and (P,) increasing knots starting at 0."""
    p = draw(st.integers(min_points, max_points))
    n = draw(st.integers(1, 3))
    spans = draw(hnp.arrays(float, p - 1, elements=st.floats(0.2, 5.0)))
    waypoints = draw(hnp.arrays(float, (p, n), elements=st.floats(-3.0, 3.0)))
    return waypoints, np.concatenate([[0.0], np.cumsum(spans)])


def _hermite(q0: float, q1: float, v0: float, v1: float, h: float, s: np.ndarray) -> np.ndarray:
    """The cubic with q(0) = q0, q(h) = q1, q'(0) = v0, q'(h) = v1, at s in [0, h]."""
    c2 = (3 * (q1 - q0) / h - 2 * v0 - v1) / h
    c3 = (2 * (q0 - q1) / h + v0 + v1) / h**2
    return q0 + v0 * s + c2 * s**2 + c3 * s**3


def _scale(*arrays: np.ndarray) -> float:
    return max(1.0, *(float(np.max(np.abs(a))) for a in arrays))


# --- cubic-via -------------------------------------------------------------------------------


def test_one_via_point_velocity_closed_form() -> None:
    q_s, q_m, q_e = 0.2, 1.1, -0.4
    t1, t2 = 2.4, 3.6
    expected = 3 * ((q_m - q_s) * t2**2 + (q_e - q_m) * t1**2) / (2 * t1 * t2 * (t1 + t2))
    knots = np.array([0.0, t1, t1 + t2])
    traj = plan(np.array([[q_s], [q_m], [q_e]]), knots, "cubic-via", t=knots)
    assert traj.qd[1, 0] == pytest.approx(expected, rel=1e-12)
    assert traj.qd[[0, 2], 0] == pytest.approx([0.0, 0.0], abs=1e-12)
    # The same closed form in the path parameter: s = t / T, so q'(s) = T dq/dt.
    fractions = knots / knots[-1]
    h1, h2 = fractions[1], 1.0 - fractions[1]
    expected_s = 3 * ((q_m - q_s) * h2**2 + (q_e - q_m) * h1**2) / (2 * h1 * h2 * (h1 + h2))
    slope = cubic_via(fractions, np.array([[q_s], [q_m], [q_e]]))(fractions, 1)
    assert slope[1, 0] == pytest.approx(expected_s, rel=1e-12)
    assert expected_s == pytest.approx(expected * knots[-1], rel=1e-12)


@settings(max_examples=80, deadline=None)
@given(path(min_points=3))
def test_cubic_via_velocities_satisfy_acceleration_continuity(data: tuple[np.ndarray, ...]) -> None:
    # With one Hermite cubic per segment (durations h), the acceleration at the end of segment
    # k-1 equals that at the start of segment k iff
    #   v[k-1]/h[k-1] + 2 v[k] (1/h[k-1] + 1/h[k]) + v[k+1]/h[k]
    #     = 3 ((q[k] - q[k-1])/h[k-1]² + (q[k+1] - q[k])/h[k]²),
    # with v = 0 at both ends (rest to rest).
    waypoints, knots = data
    h = np.diff(knots)
    v = plan(waypoints, knots, "cubic-via", t=knots).qd
    assert v[[0, -1]] == pytest.approx(np.zeros((2, waypoints.shape[1])), abs=1e-12)
    for k in range(1, len(knots) - 1):
        lhs = v[k - 1] / h[k - 1] + 2 * v[k] * (1 / h[k - 1] + 1 / h[k]) + v[k + 1] / h[k]
        rhs = 3 * (
            (waypoints[k] - waypoints[k - 1]) / h[k - 1] ** 2
            + (waypoints[k + 1] - waypoints[k]) / h[k] ** 2
        )
        assert np.max(np.abs(lhs - rhs)) <= 1e-9 * _scale(rhs, lhs)
    # Each segment is the cubic through its end positions and velocities.
    for k in range(len(h)):
        s = np.linspace(0.0, h[k], 7)
        inside, _, _ = at(waypoints, knots, "cubic-via", knots[k] + s)
        for j in range(waypoints.shape[1]):
            expected = _hermite(waypoints[k, j], waypoints[k + 1, j], v[k, j], v[k + 1, j], h[k], s)
            assert np.max(np.abs(inside[:, j] - expected)) <= 1e-9 * _scale(expected)


# --- every profile ---------------------------------------------------------------------------


@pytest.mark.parametrize("profile", PROFILES)
@settings(max_examples=40, deadline=None)
@given(data=path())
def test_profiles_pass_waypoints_at_rest_and_with_continuous_acceleration(
    profile: str, data: tuple[np.ndarray, ...]
) -> None:
    waypoints, knots = data
    at_knots = plan(waypoints, knots, profile, t=knots)
    scale = _scale(waypoints)
    assert np.max(np.abs(at_knots.q - waypoints)) <= 1e-9 * scale
    ends = plan(waypoints, knots, profile, t=knots[[0, -1]])
    assert np.max(np.abs(ends.qd)) <= 1e-9 * scale
    if profile == "quintic":
        assert np.max(np.abs(ends.qdd)) <= 1e-9 * scale
    via = knots[1:-1]
    if len(via):
        _, left_qd, left_qdd = at(waypoints, knots, profile, via - EPS)
        _, right_qd, right_qdd = at(waypoints, knots, profile, via + EPS)
        qdd_scale = _scale(plan(waypoints, knots, profile, sample_rate_hz=50).qdd)
        assert np.max(np.abs(right_qdd - left_qdd)) <= 1e-4 * qdd_scale
        assert np.max(np.abs(right_qd - left_qd)) <= 1e-4 * qdd_scale


@pytest.mark.parametrize("profile", PROFILES)
def test_default_sampling_hits_waypoints(profile: str) -> None:
    waypoints = np.array([[0.0, 1.0], [0.5, -1.0], [2.0, 0.0], [1.0, 0.3]])
    knots = np.array([0.0, 1.3, 2.0, 4.1])
    traj = plan(waypoints, knots, profile, sample_rate_hz=37.0)
    assert traj.knots == pytest.approx(knots)
    # Every path-point instant is itself a sample, and the motion is at the waypoint there.
    index = [int(np.flatnonzero(traj.t == k)[0]) for k in traj.knots]
    assert traj.q[index] == pytest.approx(waypoints, abs=1e-12)
    assert traj.qd[[0, -1]] == pytest.approx(np.zeros((2, 2)), abs=1e-12)


@pytest.mark.parametrize("profile", PROFILES)
def test_uniform_time_scaling(profile: str) -> None:
    # Stretching the knots by k keeps the path and gives qd/k and qdd/k² at matching instants.
    waypoints = np.array([[0.0], [0.8], [-0.3], [1.0]])
    knots = np.array([0.0, 1.0, 2.5, 3.0])
    base = plan(waypoints, knots, profile, sample_rate_hz=20)
    k = 2.5
    slow = plan(waypoints, k * knots, profile, t=k * base.t)
    assert slow.q == pytest.approx(base.q, abs=1e-12)
    assert slow.qd == pytest.approx(base.qd / k, abs=1e-12)
    assert slow.qdd == pytest.approx(base.qdd / k**2, abs=1e-12)


@pytest.mark.parametrize("profile", PROFILES)
@settings(max_examples=30, deadline=None)
@given(data=path(), blend=st.floats(0.1, 0.5))
def test_a_path_in_s_sampled_uniformly_is_the_profile_built_in_time(
    profile: str, data: tuple[np.ndarray, ...], blend: float
) -> None:
    # The profiles are invariant under an affine change of parameter: built directly over the
    # knots in seconds, they give the same motion as the path in s at s = t / T.
    waypoints, knots = data
    traj = plan(waypoints, knots, profile, sample_rate_hz=30, blend_fraction=blend)
    t = traj.t
    if profile == "trapezoidal":
        q, qd, qdd = Trapezoid(knots, waypoints, blend)(t)
    else:
        shape = (
            s_curve(knots, waypoints, blend)
            if profile == "s-curve"
            else (cubic_via if profile == "cubic-via" else quintic)(knots, waypoints)
        )
        q, qd, qdd = shape(t), shape(t, 1), shape(t, 2)
    assert np.max(np.abs(traj.q - q)) <= 1e-9 * _scale(q)
    assert np.max(np.abs(traj.qd - qd)) <= 1e-9 * _scale(qd)
    assert np.max(np.abs(traj.qdd - qdd)) <= 1e-9 * _scale(qdd)


def test_quintic_zero_end_accelerations() -> None:
    traj = plan(np.array([[0.0], [1.0], [3.0]]), np.array([0.0, 1.0, 3.0]), "quintic")
    assert traj.qdd[[0, -1], 0] == pytest.approx([0.0, 0.0], abs=1e-12)


def test_unknown_profile_is_rejected() -> None:
    with pytest.raises(ValueError, match="profile"):
        plan(np.array([[0.0], [1.0]]), np.array([0.0, 1.0]), "linear")


# --- trapezoidal -----------------------------------------------------------------------------


def test_trapezoidal_single_segment_by_hand() -> None:
    # Blends of T/3 at each end: Δq = v (T - T/3), so v = 1.5 Δq / T; a = v / (T/3).
    dq, T = 2.0, 6.0
    cruise, accel = 1.5 * dq / T, 4.5 * dq / T**2
    t = np.array([0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0])
    traj = plan(
        np.array([[0.0], [dq]]), np.array([0.0, T]), "trapezoidal", t=t, blend_fraction=1 / 3
    )
    assert traj.qd[:, 0] == pytest.approx([0, accel, cruise, cruise, cruise, accel, 0], abs=1e-12)
    assert traj.q[[2, 3, 4], 0] == pytest.approx([dq / 4, dq / 2, 3 * dq / 4], abs=1e-12)
    assert traj.qdd[[0, 1], 0] == pytest.approx([accel, accel])
    assert traj.qdd[5, 0] == pytest.approx(-accel)
    assert np.max(traj.qd) == pytest.approx(cruise)


def test_trapezoidal_half_blends_make_a_triangle() -> None:
    # blend_fraction 0.5 (the largest allowed): no cruise, peak speed Δq / (T/2) at T/2.
    dq, T = 3.0, 2.0
    t = np.linspace(0.0, T, 9)
    traj = plan(np.array([[0.0], [dq]]), np.array([0.0, T]), "trapezoidal", t=t, blend_fraction=0.5)
    for array in (traj.q, traj.qd, traj.qdd):
        assert np.all(np.isfinite(array))
    assert traj.qd[4, 0] == pytest.approx(2 * dq / T)
    assert traj.q[4, 0] == pytest.approx(dq / 2)
    assert traj.q[-1, 0] == pytest.approx(dq)


@settings(max_examples=40, deadline=None)
@given(path(), st.floats(0.1, 0.5))
def test_trapezoidal_acceleration_is_piecewise_constant(
    data: tuple[np.ndarray, ...], blend: float
) -> None:
    waypoints, knots = data
    traj = plan(waypoints, knots, "trapezoidal", sample_rate_hz=400, blend_fraction=blend)
    at_knots = plan(waypoints, knots, "trapezoidal", t=knots, blend_fraction=blend)
    assert np.max(np.abs(at_knots.q - waypoints)) <= 1e-9 * _scale(waypoints)
    assert np.all(np.isfinite(traj.qdd))
    # The acceleration changes only at the 2P velocity corners (two per blend).
    p = len(knots)
    for j in range(waypoints.shape[1]):
        jumps = np.count_nonzero(np.abs(np.diff(traj.qdd[:, j])) > 1e-9 * _scale(traj.qdd))
        assert jumps <= 2 * p - 2
        # Between corners the velocity is linear in time: qd' = qdd exactly on each piece.
        assert len(np.unique(np.round(traj.qdd[:, j], 9))) <= 2 * p - 1


# --- sampling and shapes ---------------------------------------------------------------------


@settings(max_examples=60, deadline=None)
@given(path(), st.floats(1.0, 500.0))
def test_sample_times_include_knots_at_the_requested_rate(
    data: tuple[np.ndarray, ...], rate: float
) -> None:
    _, knots = data
    t = sample_times(knots, rate)
    assert np.all(np.isin(knots, t))
    assert t[0] == knots[0]
    assert t[-1] == knots[-1]
    assert np.all(np.diff(t) > 0)
    assert np.max(np.diff(t)) <= 1.0 / rate * (1 + 1e-9)
    # However low the rate, every segment has at least MIN_SAMPLES_PER_SEGMENT intervals.
    for start, end in itertools.pairwise(knots):
        inside = np.count_nonzero((t >= start) & (t < end))
        assert inside >= MIN_SAMPLES_PER_SEGMENT


def test_trapezoidal_samples_both_sides_of_every_acceleration_jump() -> None:
    waypoints = np.array([[0.0], [1.0], [0.5]])
    knots = np.array([0.0, 1.0, 2.0])
    traj = plan(waypoints, knots, "trapezoidal", sample_rate_hz=10, blend_fraction=0.25)
    # Blends of 0.25 s at the ends and 0.25 s centred on the via point.
    for corner in (0.25, 0.875, 1.125, 1.75):
        at_corner = np.flatnonzero(np.isclose(traj.t, corner, atol=1e-12, rtol=0))
        assert len(at_corner) == 2, corner
        left, right = traj.qdd[at_corner, 0]
        assert left != right
        assert traj.q[at_corner[0], 0] == pytest.approx(traj.q[at_corner[1], 0], abs=1e-12)


def test_a_repeated_instant_that_is_no_corner_is_one_point() -> None:
    """t given twice away from any blend end: the same value twice, not a left limit."""
    dq, T = 2.0, 6.0
    t = np.array([0.0, 3.0, 3.0, 6.0])
    traj = plan(np.array([[0.0], [dq]]), np.array([0.0, T]), "trapezoidal", t=t)
    # Mid-cruise of the single-segment profile by hand: q = Δq/2, v = 1.5 Δq / T, a = 0.
    assert traj.q[1:3, 0] == pytest.approx([dq / 2, dq / 2], abs=1e-12)
    assert traj.qd[1:3, 0] == pytest.approx([1.5 * dq / T] * 2, abs=1e-12)
    assert traj.qdd[1:3, 0] == pytest.approx([0.0, 0.0], abs=1e-12)


def test_half_blends_have_both_sides_at_the_peak() -> None:
    """blend_fraction 0.5: the two blend ends meet at T/2, where the acceleration jumps from
    +a to −a (a = Δq / (T/2)²); the peak is sampled twice, once on each side."""
    dq, T = 3.0, 2.0
    traj = plan(np.array([[0.0], [dq]]), np.array([0.0, T]), "trapezoidal", 10.0, 0.5)
    peak = np.flatnonzero(np.isclose(traj.t, T / 2, atol=1e-12, rtol=0))
    accel = dq / (T / 2) ** 2
    assert traj.qdd[peak, 0] == pytest.approx([accel, -accel])


def test_the_doubled_jump_samples_count_towards_the_sample_cap() -> None:
    """999 segments of 200 intervals are 199 801 samples, under the cap of 200 000; the
    trapezoidal profile adds two samples at each of its 1 996 interior blend ends."""
    knots = np.arange(1000, dtype=float)
    waypoints = np.sin(knots)[:, None]
    assert len(plan(waypoints, knots, "cubic-via", 200.0).t) == 999 * 200 + 1
    with pytest.raises(SamplingError, match="200,000"):
        plan(waypoints, knots, "trapezoidal", 200.0)


@pytest.mark.parametrize("profile", PROFILES)
def test_shapes_are_two_dimensional(profile: str) -> None:
    waypoints = np.array([[0.0], [1.0], [0.5]])
    knots = np.array([0.0, 1.0, 2.0])
    traj = plan(waypoints, knots, profile, sample_rate_hz=100)
    n_samples = len(traj.t)
    assert n_samples == 201 + (8 if profile == "trapezoidal" else 0)
    for array in (traj.q, traj.qd, traj.qdd):
        assert array.shape == (n_samples, 1)
    # A trajectory has at least two samples from 0 s; the path itself takes a single instant.
    single = at(waypoints, knots, profile, np.array([0.5]))
    for array in single:
        assert array.shape == (1, 1)
    two_joints, _, _ = at(np.hstack([waypoints, -waypoints]), knots, profile, np.array([1.0]))
    assert two_joints.shape == (1, 2)
    assert two_joints[0] == pytest.approx([1.0, -1.0])


def test_s_curve_single_segment_by_hand() -> None:
    """Blends of T/3 from and to rest rise v·b/2 whatever their shape: v = 1.5 Δq / T as for
    the trapezoid; the curvature is a triangle with its peak 2v/b in the blend's middle, 0 at
    its ends, so the acceleration starts and ends at 0 (what a valve can follow)."""
    dq, T = 2.0, 6.0
    cruise = 1.5 * dq / T
    peak = 2 * cruise / (T / 3)
    t = np.array([0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0])
    traj = plan(np.array([[0.0], [dq]]), np.array([0.0, T]), "s-curve", t=t, blend_fraction=1 / 3)
    assert traj.qdd[:, 0] == pytest.approx([0, peak, 0, 0, 0, -peak, 0], abs=1e-12)
    assert traj.qd[:, 0] == pytest.approx([0, cruise / 2, cruise, cruise, cruise, cruise / 2, 0])
    # q at the end of the first blend: ∫ v = v·b/2; at the middle by symmetry Δq/2.
    assert traj.q[[2, 3, 4], 0] == pytest.approx([cruise, dq / 2, dq - cruise], abs=1e-12)


@settings(max_examples=40, deadline=None)
@given(data=path(), fraction=st.floats(0.05, 0.5))
def test_s_curve_acceleration_is_continuous_and_its_jerk_bounded(
    data: tuple[np.ndarray, ...], fraction: float
) -> None:
    """Differentiated numerically from its own positions (not from its coefficients): the
    slope and curvature agree with the profile's, the curvature has no jump anywhere (the
    trapezoid's jumps at every blend end) and is 0 at both ends, and the jerk is at most
    4Δv/b² of its blends (Δv: the change of slope across a blend of width b)."""
    waypoints, knots = data
    s_knots = knots / knots[-1]
    path = JointPath(s_knots, waypoints, "s-curve", fraction)
    corners = trapezoidal_corners(s_knots, fraction)
    widths = corners[1::2] - corners[0::2]
    cruise = path.evaluate(0.5 * (corners[1:-1:2] + corners[2::2]))[1]
    zero = np.zeros((1, waypoints.shape[1]))
    changes = np.abs(np.diff(np.vstack([zero, cruise, zero]), axis=0))
    top_jerk = float(np.max(4 * changes / widths[:, None] ** 2))
    s = np.linspace(0.0, 1.0, 20_001)
    h = s[1] - s[0]
    q, dq, ddq = path.evaluate(s)
    np.testing.assert_allclose(
        np.gradient(q, h, axis=0)[1:-1], dq[1:-1], rtol=0, atol=h**2 * top_jerk + 1e-9
    )
    np.testing.assert_allclose(
        np.gradient(dq, h, axis=0)[1:-1], ddq[1:-1], rtol=0, atol=2 * h * top_jerk + 1e-9
    )
    assert np.max(np.abs(ddq[[0, -1]])) <= 1e-9 * max(1.0, top_jerk)
    assert np.max(np.abs(np.diff(ddq, axis=0))) <= h * top_jerk * (1 + 1e-9) + 1e-12
