"""Joint profiles through the waypoints, at rest at both ends, as functions of the path
parameter s (a time normalised by the duration: s = t / T for uniform timing).

- ``cubic-via`` (the study's method): one cubic per segment and joint, with velocities at the
  via points chosen so the acceleration is continuous there: a clamped cubic spline with zero
  end slopes. For one via point the via slope is the closed form
  q'_M = 3[(q_M − q_S) h2² + (q_E − q_M) h1²] / (2 h1 h2 (h1 + h2)).
- ``quintic``: one quintic per segment matching value, slope and curvature at both ends; via
  slopes and curvatures from the clamped spline, zero at the ends.
- ``trapezoidal``: linear segments with parabolic blends, passing through every path point.
  Blends of width f·Δ (f = ``blend_fraction``) are centred on the via points and start/end
  the motion; the segment slopes solve a tridiagonal system so the path points are hit.
- ``s-curve``: the same segments and blends, each blend jerk-limited (its curvature a
  triangle), so the acceleration is continuous and starts and ends at 0: what a
  proportional valve can follow.

Every profile is invariant under an affine change of its parameter, so a profile in s
sampled at s = t / T is exactly the same profile built in time over the knots f·T.

Shapes: knots (P,), waypoints (P, n), s (N,); each profile returns value, first and second
derivative with respect to s, each (N, n).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from hydrotraj.splines import (
    PiecewisePolynomial,
    clamped_spline,
    hermite_quintic,
    solve_tridiagonal,
)


def cubic_via(knots: np.ndarray, waypoints: np.ndarray) -> PiecewisePolynomial:
    """Clamped cubic spline through (P, n) waypoints at (P,) knots, at rest at both ends."""
    return clamped_spline(knots, waypoints)


def quintic(knots: np.ndarray, waypoints: np.ndarray) -> PiecewisePolynomial:
    """Piecewise quintic through the waypoints with the spline's via slopes and curvatures."""
    spline = clamped_spline(knots, waypoints)
    slope, curvature = spline(knots, 1), spline(knots, 2)
    slope[[0, -1]] = 0.0
    curvature[[0, -1]] = 0.0
    return hermite_quintic(knots, waypoints, slope, curvature)


def _blend_widths(knots: np.ndarray, fraction: float) -> np.ndarray:
    """(P,) blend widths: one-sided at the ends, centred at the via points."""
    span = np.diff(knots)
    blends = np.empty(len(knots))
    blends[0], blends[-1] = fraction * span[0], fraction * span[-1]
    blends[1:-1] = fraction * np.minimum(span[:-1], span[1:])
    return blends


PARABOLIC = (3.0 / 8.0, 1.0 / 8.0)
"""A parabolic blend's half beside segment j rises b (near·v_j + far·v_other)."""
S_SHAPED = (5.0 / 12.0, 1.0 / 12.0)
"""The same for a blend whose curvature is a triangle (jerk ±4Δv/b²): its slope is
v_a + Δv·2u² on the first half (u = τ/b), so the half beside v_a rises b (5 v_a + v_b)/12."""


def _segment_slopes(
    knots: np.ndarray,
    waypoints: np.ndarray,
    blends: np.ndarray,
    halves: tuple[float, float] = PARABOLIC,
) -> np.ndarray:
    """(P-1, n) cruise slopes so that the blended profile passes through every waypoint.

    Rise over segment j (knot j to j+1), with b the blend widths and (near, far) the blend
    shape's ``halves`` (parabolic: 3/8, 1/8):
    left part  v0·b0/2 (j = 0) or b_j (far·v_{j-1} + near·v_j),
    cruise     v_j (Δ_j − left width − right width),
    right part v_j·b_end/2 (last) or b_{j+1} (near·v_j + far·v_{j+1}).
    The end blends from and to rest rise v·b/2 whatever their shape (it is symmetric).
    """
    near, far = halves
    span = np.diff(knots)
    m = len(span)
    lower, diagonal, upper = np.zeros(m), np.zeros(m), np.zeros(m)
    for j in range(m):
        first, last = j == 0, j == m - 1
        left_width = blends[0] if first else blends[j] / 2
        right_width = blends[-1] if last else blends[j + 1] / 2
        diagonal[j] = span[j] - left_width - right_width
        diagonal[j] += blends[0] / 2 if first else near * blends[j]
        diagonal[j] += blends[-1] / 2 if last else near * blends[j + 1]
        if not first:
            lower[j] = far * blends[j]
        if not last:
            upper[j] = far * blends[j + 1]
    return solve_tridiagonal(lower, diagonal, upper, np.diff(waypoints, axis=0))


def trapezoidal_corners(knots: np.ndarray, blend_fraction: float = 1.0 / 3.0) -> np.ndarray:
    """(2P,) parameter values where the trapezoidal profile's curvature jumps (blend ends)."""
    blends = _blend_widths(knots, blend_fraction)
    inner = np.column_stack([knots[1:-1] - blends[1:-1] / 2, knots[1:-1] + blends[1:-1] / 2])
    return np.concatenate(
        [[knots[0], knots[0] + blends[0]], inner.ravel(), [knots[-1] - blends[-1], knots[-1]]]
    )


@dataclass(frozen=True, eq=False)
class Trapezoid:
    """Linear segments with parabolic blends through every waypoint (see the module doc).

    The slope is piecewise linear through 0, v0, v0, v1, v1, …, v_last, v_last, 0 at the
    :attr:`corners`; the curvature is piecewise constant and jumps there.
    """

    knots: np.ndarray
    waypoints: np.ndarray
    blend_fraction: float = 1.0 / 3.0
    corners: np.ndarray = field(init=False)
    _slope_at: np.ndarray = field(init=False, repr=False)
    _value_at: np.ndarray = field(init=False, repr=False)
    _curvature: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        knots, waypoints = self.knots, self.waypoints
        blends = _blend_widths(knots, self.blend_fraction)
        slopes = _segment_slopes(knots, waypoints, blends)
        n = waypoints.shape[1]
        corners = trapezoidal_corners(knots, self.blend_fraction)
        zero = np.zeros((1, n))
        slope_at = np.vstack([zero, np.repeat(slopes, 2, axis=0), zero])
        width = np.diff(corners)[:, None]
        # With the largest blend fraction a cruise piece has zero width; it has no curvature.
        curvature = np.divide(
            np.diff(slope_at, axis=0), width, out=np.zeros((len(width), n)), where=width > 0
        )
        rise = np.cumsum(0.5 * (slope_at[1:] + slope_at[:-1]) * width, axis=0)
        value_at = waypoints[0] + np.vstack([np.zeros(n), rise])
        object.__setattr__(self, "corners", corners)
        object.__setattr__(self, "_slope_at", slope_at)
        object.__setattr__(self, "_value_at", value_at)
        object.__setattr__(self, "_curvature", curvature)

    def __call__(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Value, slope and curvature (N, n) at (N,) parameter values.

        Values within round-off of a corner are that corner (a scaled copy of the samples must
        land on the same side); a value given twice is the corner's left limit first.
        """
        corners = self.corners
        near = np.clip(np.searchsorted(corners, s), 0, len(corners) - 1)
        near = np.where(np.abs(corners[near - 1] - s) < np.abs(corners[near] - s), near - 1, near)
        span = max(1.0, float(self.knots[-1] - self.knots[0]))
        snapped = np.abs(corners[near] - s) <= 1e-9 * span
        s = np.where(snapped, corners[near], s)
        # Only a corner given twice has two sides; any other repeated value is one point.
        left_limit = np.r_[(s[1:] == s[:-1]) & snapped[:-1], False]
        # The left limit is the piece that ends at the corner, also where two corners meet
        # (the largest blend fraction leaves a cruise piece of zero width between them).
        piece = np.where(
            left_limit,
            np.searchsorted(corners, s, side="left") - 1,
            np.searchsorted(corners, s, side="right") - 1,
        )
        piece = np.clip(piece, 0, len(self._curvature) - 1)
        ds = (s - corners[piece])[:, None]
        curvature = self._curvature[piece]
        slope = self._slope_at[piece] + curvature * ds
        value = self._value_at[piece] + self._slope_at[piece] * ds + 0.5 * curvature * ds**2
        return value, slope, curvature


def s_curve(
    knots: np.ndarray, waypoints: np.ndarray, blend_fraction: float = 1.0 / 3.0
) -> PiecewisePolynomial:
    """Linear segments with jerk-limited blends through every waypoint, at rest at both ends.

    The blends sit where the trapezoidal profile's do (:func:`trapezoidal_corners`); in each,
    the curvature rises linearly from 0 to 2Δv/b at its middle and falls back to 0 (a
    triangle: jerk ±4Δv/b², Δv the change of slope, b the blend's width), so the curvature
    is continuous everywhere, 0 at both ends, and the jerk piecewise constant. The cruise
    slopes solve the trapezoidal profile's tridiagonal system with this blend's halves
    (:data:`S_SHAPED`). A cubic piecewise polynomial in s, (P,) knots, (P, n) waypoints.
    """
    knots = np.asarray(knots, dtype=float)
    waypoints = np.asarray(waypoints, dtype=float)
    blends = _blend_widths(knots, blend_fraction)
    slopes = _segment_slopes(knots, waypoints, blends, S_SHAPED)
    n = waypoints.shape[1]
    zero = np.zeros(n)
    # (start, end, slope before, slope after) of every blend, in order.
    ends = [(knots[0], knots[0] + blends[0], zero, slopes[0])]
    for j in range(1, len(knots) - 1):
        half = blends[j] / 2
        ends.append((knots[j] - half, knots[j] + half, slopes[j - 1], slopes[j]))
    ends.append((knots[-1] - blends[-1], knots[-1], slopes[-1], zero))
    # Pieces (start, width, slope, curvature, jerk) at their start: each blend's two halves
    # and the cruise between blends (left out where the blends meet).
    pieces: list[tuple[float, float, np.ndarray, np.ndarray, np.ndarray]] = []
    for k, (start, end, before, after) in enumerate(ends):
        width = end - start
        jerk = 4.0 * (after - before) / width**2
        peak = 2.0 * (after - before) / width
        middle = 0.5 * (before + after)
        pieces.append((start, width / 2, before, zero, jerk))
        pieces.append((start + width / 2, width / 2, middle, peak, -jerk))
        if k + 1 < len(ends) and ends[k + 1][0] - end > 0.0:
            pieces.append((end, ends[k + 1][0] - end, after, zero, zero))
    breaks = np.array([p[0] for p in pieces] + [knots[-1]])
    coeffs = np.empty((len(pieces), 4, n))
    value = waypoints[0].copy()
    for i, (_, width, slope, curvature, jerk) in enumerate(pieces):
        coeffs[i] = np.stack([value, slope, curvature / 2, jerk / 6])
        value = value + slope * width + curvature * width**2 / 2 + jerk * width**3 / 6
    return PiecewisePolynomial(breaks, coeffs)
