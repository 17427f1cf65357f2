"""Piecewise polynomials through knots: clamped cubic splines and quintic Hermite segments.

A few dozen lines of numpy instead of scipy.interpolate, whose import alone costs ~0.4 s of
every command's start (measured in benchmarks/bench_cold_start.py). The linear systems are
tridiagonal and solved as such, in O(P).

Shapes: knots (P,), values (P, n); evaluation at t (N,) returns (N, n).
"""

from __future__ import annotations

from dataclasses import dataclass
from math import factorial

import numpy as np


@dataclass(frozen=True)
class PiecewisePolynomial:
    """y(t) = Σ_j coeffs[k, j] (t − knots[k])^j on segment k (clamped to the end segments).

    Attributes:
        knots: (P,) strictly increasing breakpoints.
        coeffs: (P − 1, degree + 1, n) power-basis coefficients per segment.
    """

    knots: np.ndarray
    coeffs: np.ndarray

    def __call__(self, t: np.ndarray, nu: int = 0) -> np.ndarray:
        """(N, n) values of the ``nu``-th derivative at (N,) instants."""
        return self.derivatives(t, (nu,))[0]

    def derivatives(self, t: np.ndarray, orders: tuple[int, ...] = (0, 1, 2)) -> list[np.ndarray]:
        """(N, n) values of each derivative in ``orders`` at (N,) instants, from one lookup of
        the segments and their coefficients."""
        t = np.asarray(t, dtype=float)
        segment = np.clip(np.searchsorted(self.knots, t, side="right") - 1, 0, len(self.coeffs) - 1)
        s = (t - self.knots[segment])[:, None]
        coeffs = self.coeffs[segment]  # (N, degree + 1, n)
        degree = self.coeffs.shape[1] - 1
        out = []
        for nu in orders:
            result = np.zeros((len(t), self.coeffs.shape[2]))
            for j in range(degree, nu - 1, -1):  # Horner on the differentiated polynomial
                result = result * s + coeffs[:, j] * (factorial(j) / factorial(j - nu))
            out.append(result)
        return out


def hermite_cubic(knots: np.ndarray, values: np.ndarray, slopes: np.ndarray) -> PiecewisePolynomial:
    """Cubic segments matching (P, n) values and slopes at every knot."""
    h = np.diff(knots)[:, None]
    secant = np.diff(values, axis=0) / h
    m0, m1 = slopes[:-1], slopes[1:]
    coeffs = np.stack(
        [values[:-1], m0, (3 * secant - 2 * m0 - m1) / h, (m0 + m1 - 2 * secant) / h**2], axis=1
    )
    return PiecewisePolynomial(np.asarray(knots, dtype=float), coeffs)


def hermite_quintic(
    knots: np.ndarray, values: np.ndarray, slopes: np.ndarray, curvatures: np.ndarray
) -> PiecewisePolynomial:
    """Quintic segments matching (P, n) values, first and second derivatives at every knot."""
    h = np.diff(knots)[:, None]
    rise = np.diff(values, axis=0)
    v0, v1, a0, a1 = slopes[:-1], slopes[1:], curvatures[:-1], curvatures[1:]
    c3 = (20 * rise - (8 * v1 + 12 * v0) * h - (3 * a0 - a1) * h**2) / (2 * h**3)
    c4 = (-30 * rise + (14 * v1 + 16 * v0) * h + (3 * a0 - 2 * a1) * h**2) / (2 * h**4)
    c5 = (12 * rise - 6 * (v1 + v0) * h - (a0 - a1) * h**2) / (2 * h**5)
    coeffs = np.stack([values[:-1], v0, a0 / 2, c3, c4, c5], axis=1)
    return PiecewisePolynomial(np.asarray(knots, dtype=float), coeffs)


def solve_tridiagonal(
    lower: np.ndarray, diagonal: np.ndarray, upper: np.ndarray, rhs: np.ndarray
) -> np.ndarray:
    """Solve a tridiagonal system (Thomas algorithm) for (P, n) right-hand sides.

    ``diagonal`` (P,); ``lower`` (P,) with lower[k] multiplying x[k-1] (lower[0] unused);
    ``upper`` (P,) with upper[k] multiplying x[k+1] (upper[-1] unused). O(P) time and memory,
    stable for the diagonally dominant systems of splines (a dense solve of a 200 000-row
    length table would need 300 GB).
    """
    count = len(diagonal)
    c = np.zeros(count)
    d = np.array(rhs, dtype=float, copy=True)
    c[0] = upper[0] / diagonal[0] if count > 1 else 0.0
    d[0] = d[0] / diagonal[0]
    for k in range(1, count):
        denominator = diagonal[k] - lower[k] * c[k - 1]
        if k < count - 1:
            c[k] = upper[k] / denominator
        d[k] = (d[k] - lower[k] * d[k - 1]) / denominator
    for k in range(count - 2, -1, -1):
        d[k] -= c[k] * d[k + 1]
    return d


def spline_slopes(
    knots: np.ndarray, values: np.ndarray, start: np.ndarray, end: np.ndarray
) -> np.ndarray:
    """(P, n) knot slopes of the C² cubic spline with the given end slopes (n,).

    Continuity of the second derivative at interior knot k gives
    h_k m_{k-1} + 2 (h_{k-1} + h_k) m_k + h_{k-1} m_{k+1}
        = 3 [h_k (y_k − y_{k-1}) / h_{k-1} + h_{k-1} (y_{k+1} − y_k) / h_k].
    """
    values = np.asarray(values, dtype=float)
    count = len(knots)
    h = np.diff(knots)
    lower, diagonal, upper = np.zeros(count), np.ones(count), np.zeros(count)
    lower[1:-1], diagonal[1:-1], upper[1:-1] = h[1:], 2 * (h[:-1] + h[1:]), h[:-1]
    rhs = np.zeros_like(values)
    rhs[0], rhs[-1] = start, end
    secant = np.diff(values, axis=0) / h[:, None]
    rhs[1:-1] = 3 * (h[1:, None] * secant[:-1] + h[:-1, None] * secant[1:])
    return solve_tridiagonal(lower, diagonal, upper, rhs)


def clamped_spline(
    knots: np.ndarray,
    values: np.ndarray,
    start: np.ndarray | None = None,
    end: np.ndarray | None = None,
) -> PiecewisePolynomial:
    """C² cubic spline through (P, n) values with end slopes ``start``/``end`` (default 0)."""
    values = np.asarray(values, dtype=float)
    zero = np.zeros(values.shape[1])
    slopes = spline_slopes(
        knots, values, zero if start is None else start, zero if end is None else end
    )
    return hermite_cubic(knots, values, slopes)


def _end_slope(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Slope at x[0] of the parabola through three points (exact for quadratics)."""
    h0, h1 = x[1] - x[0], x[2] - x[1]
    return (
        -(2 * h0 + h1) / (h0 * (h0 + h1)) * y[0]
        + (h0 + h1) / (h0 * h1) * y[1]
        - h0 / (h1 * (h0 + h1)) * y[2]
    )


def table_spline(x: np.ndarray, y: np.ndarray) -> PiecewisePolynomial:
    """C² cubic spline through a table (M ≥ 3 rows), end slopes from the end parabolas."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float).reshape(len(x), -1)
    start = _end_slope(x[:3], y[:3])
    end = -_end_slope(-x[::-1][:3], y[::-1][:3])
    return clamped_spline(x, y, start, end)
