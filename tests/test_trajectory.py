"""Joint trajectories: closed-form via velocities, continuity, rest at the ends, sampling."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from hydrotraj.trajectory import MIN_SAMPLES_PER_SEGMENT, PROFILES, plan, sample_times

EPS = 1e-7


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
        inside = plan(waypoints, knots, "cubic-via", t=knots[k] + s).q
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
        left = plan(waypoints, knots, profile, t=via - EPS)
        right = plan(waypoints, knots, profile, t=via + EPS)
        qdd_scale = _scale(plan(waypoints, knots, profile, sample_rate_hz=50).qdd)
        assert np.max(np.abs(right.qdd - left.qdd)) <= 1e-4 * qdd_scale
        assert np.max(np.abs(right.qd - left.qd)) <= 1e-4 * qdd_scale


@pytest.mark.parametrize("profile", PROFILES)
def test_default_sampling_hits_waypoints(profile: str) -> None:
    waypoints = np.array([[0.0, 1.0], [0.5, -1.0], [2.0, 0.0], [1.0, 0.3]])
    knots = np.array([0.0, 1.3, 2.0, 4.1])
    traj = plan(waypoints, knots, profile, sample_rate_hz=37.0)
    assert traj.knots == pytest.approx(knots)
    index = [int(np.flatnonzero(traj.t == k)[0]) for k in knots]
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
        (at,) = np.flatnonzero(np.isclose(traj.t, corner, atol=1e-12, rtol=0)).reshape(1, -1)
        assert len(at) == 2, corner
        left, right = traj.qdd[at, 0]
        assert left != right
        assert traj.q[at[0], 0] == pytest.approx(traj.q[at[1], 0], abs=1e-12)


@pytest.mark.parametrize("profile", PROFILES)
def test_shapes_are_two_dimensional(profile: str) -> None:
    waypoints = np.array([[0.0], [1.0], [0.5]])
    knots = np.array([0.0, 1.0, 2.0])
    traj = plan(waypoints, knots, profile, sample_rate_hz=100)
    n_samples = len(traj.t)
    assert n_samples == 201 + (8 if profile == "trapezoidal" else 0)
    for array in (traj.q, traj.qd, traj.qdd):
        assert array.shape == (n_samples, 1)
    single = plan(waypoints, knots, profile, t=np.array([0.5]))
    for array in (single.q, single.qd, single.qdd):
        assert array.shape == (1, 1)
    two_joints = plan(np.hstack([waypoints, -waypoints]), knots, profile, t=np.array([1.0]))
    assert two_joints.q.shape == (1, 2)
    assert two_joints.q[0] == pytest.approx([1.0, -1.0])
