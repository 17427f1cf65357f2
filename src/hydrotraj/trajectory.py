"""Joint trajectories through the path-point waypoints, at rest at the start and the end.

Profiles (all return positions, rates and accelerations at the sample instants):

- ``cubic-via`` (the study's method): one cubic per segment and joint, velocities at the via
  points chosen so the acceleration is continuous there: a clamped cubic spline in time with
  zero end velocities. For one via point this is the closed form
  qd_M = 3[(q_M − q_S) t2² + (q_E − q_M) t1²] / (2 t1 t2 (t1 + t2)).
- ``quintic``: one quintic per segment matching position, velocity and acceleration at both
  ends; via velocities and accelerations from the clamped spline, zero at the ends.
- ``trapezoidal``: linear segments with parabolic blends, passing through every path point.
  Blends of duration f·Δ (f = ``blend_fraction``) are centred on the via points and start/end
  the motion; the segment speeds solve a tridiagonal system so the path points are hit.

Shapes: t (N,), waypoints (P, n), q/qd/qdd (N, n).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from hydrotraj.splines import clamped_spline, hermite_quintic


@dataclass(frozen=True)
class Trajectory:
    """Sampled joint motion.

    Attributes:
        t: (N,) sample instants in s, non-decreasing, including every path-point instant; an
            instant where the acceleration jumps (trapezoidal blends) appears twice, for its
            left and right limits.
        q, qd, qdd: (N, n) positions (rad or m), rates and accelerations.
        knots: (P,) path-point instants in s.
    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    knots: np.ndarray


MIN_SAMPLES_PER_SEGMENT = 50
"""However low the rate, each segment gets this many intervals: peaks between samples are
then within ~0.05 % for the smooth profiles."""


def segment_sample_counts(knots: np.ndarray, sample_rate_hz: float) -> np.ndarray:
    """(P − 1,) sampling intervals per segment: the rate, but no fewer than the minimum."""
    spans = np.diff(np.asarray(knots, dtype=float))
    counts = np.ceil(spans * sample_rate_hz - 1e-9)
    return np.maximum(counts, MIN_SAMPLES_PER_SEGMENT)


def sample_times(knots: np.ndarray, sample_rate_hz: float) -> np.ndarray:
    """(N,) instants at no less than ``sample_rate_hz`` in every segment, knots included."""
    pieces = []
    counts = segment_sample_counts(knots, sample_rate_hz).astype(int)
    for (start, end), count in zip(itertools.pairwise(knots), counts, strict=True):
        pieces.append(np.linspace(start, end, count + 1)[:-1])
    pieces.append(knots[-1:])
    return np.concatenate(pieces)


def cubic_via(knots: np.ndarray, waypoints: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, ...]:
    """Clamped cubic spline at rest at both ends: (q, qd, qdd), each (N, n)."""
    spline = clamped_spline(knots, waypoints)
    return spline(t), spline(t, 1), spline(t, 2)


def quintic(knots: np.ndarray, waypoints: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, ...]:
    """Piecewise quintic through the waypoints with the spline's via rates and accelerations."""
    spline = clamped_spline(knots, waypoints)
    velocity, acceleration = spline(knots, 1), spline(knots, 2)
    velocity[[0, -1]] = 0.0
    acceleration[[0, -1]] = 0.0
    poly = hermite_quintic(knots, waypoints, velocity, acceleration)
    return poly(t), poly(t, 1), poly(t, 2)


def _blend_durations(knots: np.ndarray, fraction: float) -> np.ndarray:
    """(P,) blend durations: one-sided at the ends, centred at the via points."""
    span = np.diff(knots)
    blends = np.empty(len(knots))
    blends[0], blends[-1] = fraction * span[0], fraction * span[-1]
    blends[1:-1] = fraction * np.minimum(span[:-1], span[1:])
    return blends


def _segment_speeds(knots: np.ndarray, waypoints: np.ndarray, blends: np.ndarray) -> np.ndarray:
    """(P-1, n) cruise speeds so that the blended profile passes through every waypoint.

    Displacement over segment j (knot j to j+1), with b the blend durations:
    left part  v0·b0/2 (j = 0) or b_j (v_{j-1} + 3 v_j)/8,
    cruise     v_j (Δ_j − left width − right width),
    right part v_j·b_end/2 (last) or b_{j+1} (3 v_j + v_{j+1})/8.
    """
    span = np.diff(knots)
    m = len(span)
    matrix = np.zeros((m, m))
    for j in range(m):
        first, last = j == 0, j == m - 1
        left_width = blends[0] if first else blends[j] / 2
        right_width = blends[-1] if last else blends[j + 1] / 2
        matrix[j, j] = span[j] - left_width - right_width
        matrix[j, j] += blends[0] / 2 if first else 3 * blends[j] / 8
        matrix[j, j] += blends[-1] / 2 if last else 3 * blends[j + 1] / 8
        if not first:
            matrix[j, j - 1] = blends[j] / 8
        if not last:
            matrix[j, j + 1] = blends[j + 1] / 8
    return np.linalg.solve(matrix, np.diff(waypoints, axis=0))


def trapezoidal_corners(knots: np.ndarray, blend_fraction: float = 1.0 / 3.0) -> np.ndarray:
    """(2P,) instants where the trapezoidal profile's acceleration jumps (blend ends)."""
    blends = _blend_durations(knots, blend_fraction)
    inner = np.column_stack([knots[1:-1] - blends[1:-1] / 2, knots[1:-1] + blends[1:-1] / 2])
    return np.concatenate(
        [[knots[0], knots[0] + blends[0]], inner.ravel(), [knots[-1] - blends[-1], knots[-1]]]
    )


def with_jumps(t: np.ndarray, jumps: np.ndarray) -> np.ndarray:
    """Samples ``t`` plus each interior jump instant twice (its left and right limits)."""
    inner = jumps[(jumps > t[0]) & (jumps < t[-1])]
    return np.sort(np.concatenate([np.union1d(t, inner), inner]))


def trapezoidal(
    knots: np.ndarray, waypoints: np.ndarray, t: np.ndarray, blend_fraction: float = 1.0 / 3.0
) -> tuple[np.ndarray, ...]:
    """Linear segments with parabolic blends through every waypoint: (q, qd, qdd), (N, n)."""
    blends = _blend_durations(knots, blend_fraction)
    speeds = _segment_speeds(knots, waypoints, blends)
    n = waypoints.shape[1]
    corner_t = trapezoidal_corners(knots, blend_fraction)
    zero = np.zeros((1, n))
    # The velocity is piecewise linear: 0, v0, v0, v1, v1, ..., v_last, v_last, 0 at the corners.
    corner_v = np.vstack([zero, np.repeat(speeds, 2, axis=0), zero])
    width = np.diff(corner_t)[:, None]
    # With the largest blend fraction a cruise piece has zero width; it carries no slope.
    slope = np.divide(
        np.diff(corner_v, axis=0), width, out=np.zeros((len(width), n)), where=width > 0
    )
    corner_q = waypoints[0] + np.vstack(
        [
            np.zeros(n),
            np.cumsum(0.5 * (corner_v[1:] + corner_v[:-1]) * np.diff(corner_t)[:, None], axis=0),
        ]
    )
    # Instants within round-off of a corner are that corner (a scaled copy of the samples
    # must land on the same side); an instant given twice is the corner's left limit first.
    near = np.clip(np.searchsorted(corner_t, t), 0, len(corner_t) - 1)
    near = np.where(np.abs(corner_t[near - 1] - t) < np.abs(corner_t[near] - t), near - 1, near)
    snapped = np.abs(corner_t[near] - t) <= 1e-9 * max(1.0, float(knots[-1] - knots[0]))
    t = np.where(snapped, corner_t[near], t)
    left_limit = np.r_[t[1:] == t[:-1], False]
    piece = np.searchsorted(corner_t, t, side="right") - 1 - left_limit
    piece = np.clip(piece, 0, len(slope) - 1)
    dt = (t - corner_t[piece])[:, None]
    qdd = slope[piece]
    qd = corner_v[piece] + qdd * dt
    q = corner_q[piece] + corner_v[piece] * dt + 0.5 * qdd * dt**2
    return q, qd, qdd


PROFILES = ("cubic-via", "quintic", "trapezoidal")


def plan(
    waypoints: np.ndarray,
    knots: np.ndarray,
    profile: str = "cubic-via",
    sample_rate_hz: float = 200.0,
    blend_fraction: float = 1.0 / 3.0,
    t: np.ndarray | None = None,
) -> Trajectory:
    """Trajectory through (P, n) ``waypoints`` at (P,) instants ``knots`` (s).

    ``t`` overrides the sampling (N,) when given, e.g. to evaluate a time-scaled copy on
    exactly corresponding instants.
    """
    waypoints = np.asarray(waypoints, dtype=float)
    knots = np.asarray(knots, dtype=float)
    if t is None:
        t = sample_times(knots, sample_rate_hz)
        if profile == "trapezoidal":
            # Sampled on both sides of every jump, the peaks are caught whatever the rate.
            t = with_jumps(t, trapezoidal_corners(knots, blend_fraction))
    if profile == "cubic-via":
        q, qd, qdd = cubic_via(knots, waypoints, t)
    elif profile == "quintic":
        q, qd, qdd = quintic(knots, waypoints, t)
    elif profile == "trapezoidal":
        q, qd, qdd = trapezoidal(knots, waypoints, t, blend_fraction)
    else:
        raise ValueError(f"unknown profile {profile!r}; expected one of {PROFILES}")
    return Trajectory(t=t, q=q, qd=qd, qdd=qdd, knots=knots)
