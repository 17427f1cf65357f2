"""The limits along a path as the solver's rows on (u, x) = (s̈, ṡ²) at each grid point.

Every limit kind states its constraints at the points of a path (:mod:`hydrotraj.limits.path`):
drive bands, a bound on ṡ², further rows. Here they become what the TOPP-RA solver takes: the
bands intersected per actuator and written as two rows each (:func:`limit_rows`), the rows
of each stage at both its ends (:func:`stage_rows`), the speed bound at each stage's
midpoint as a row (:func:`midpoint_rows`), a margin near the rest-to-rest ends
(:func:`tightened`).

Rows are written a·u + b·x + c ≤ 0 and given to the solver with unit normals
(:meth:`Rows.normalized`; TOPP-RA's solver works with absolute tolerances). ``unit_s`` is
the time unit the solver works in: u and x are in 1/unit², so that they are of order one
whatever the duration.

Shapes: (G, m) for G grid points and m rows; bands and bounds (G,).
"""

from __future__ import annotations

import numpy as np

from hydrotraj import limits
from hydrotraj.limits.path import AlongPath, Rows
from hydrotraj.physics.phase import PathDynamics


def limit_rows(along: AlongPath) -> Rows:
    """Every limit kind's constraints at the points of ``along`` as rows: two per actuator
    band, then the kinds' further rows."""
    bands, rows = limits.path_constraints(along)
    return band_rows(along.dynamics, bands, along.unit_s) + rows


def band_rows(
    pd: PathDynamics, bands: dict[str, tuple[np.ndarray, np.ndarray]], unit_s: float
) -> Rows:
    """Two rows per actuator: a u + b x + c ≤ hi and ≥ lo (an unbounded side: no row)."""
    rows = Rows.empty(len(pd.s))
    for model in pd.models:
        if model.name not in bands:
            continue
        j = model.layout.column
        lo, hi = bands[model.name]
        a, b, c = pd.a[:, j] / unit_s**2, pd.b[:, j] / unit_s**2, pd.c[:, j]
        for sign, bound, label in ((1.0, hi, "upper"), (-1.0, lo, "lower")):
            finite = np.isfinite(bound)
            if not finite.any():
                continue
            rhs = np.where(finite, bound, 0.0)
            rows += Rows(
                np.where(finite, sign * a, 0.0)[:, None],
                np.where(finite, sign * b, 0.0)[:, None],
                np.where(finite, sign * (c - rhs), -1.0)[:, None],
                (f"{model.name} {label}",),
            )
    return rows


def midpoint_rows(spans: np.ndarray, x_mid: np.ndarray) -> Rows:
    """(G, 1) rows holding each stage's ṡ² within the speed bound at its midpoint as well:
    x + Δ_i u ≤ x_max(s_i + Δ_i/2). A bound like (capacity / F(s))², convex where F grows
    from zero at a rest-to-rest end, lies below the straight line ṡ² follows between two
    grid points; the last point has none."""
    a = np.r_[spans, 0.0][:, None]
    b = np.r_[np.ones(len(spans)), 0.0][:, None]
    c = np.r_[-x_mid, -1.0][:, None]
    return Rows(a, b, c, ("speed bound at the stage midpoint",))


def tightened(rows: Rows, margin: np.ndarray) -> Rows:
    """Each row at point k tightened by ``margin[k]`` (G,) of what it leaves at rest:
    c -> c + margin |c|, so a band [lo, hi] around a static drive d becomes
    [lo + m (d − lo), hi − m (hi − d)]; holding still stays possible."""
    return Rows(rows.a, rows.b, rows.c + margin[:, None] * np.abs(rows.c), rows.labels)


def stage_rows(start: Rows, end: Rows, spans: np.ndarray) -> Rows:
    """TOPP-RA's interpolation discretisation: stage i holds its rows at its start (s_i, x,
    u) and at its end (s_{i+1}, x + 2 Δ_i u, u), so a constraint holds on both sides of
    every grid instant where s̈ jumps. ``start``: rows at the (G,) points (right limits);
    ``end``: the same rows at the points seen from the left. Returns (G, 2m) rows; the last
    point keeps its own rows twice."""
    a_end = end.a.copy()
    a_end[1:] += 2.0 * spans[:, None] * end.b[1:]
    shifted = Rows(
        np.vstack([a_end[1:], a_end[-1:]]),
        np.vstack([end.b[1:], end.b[-1:]]),
        np.vstack([end.c[1:], end.c[-1:]]),
        tuple(f"{label} (stage end)" for label in end.labels),
    )
    last = Rows(start.a[-1:], start.b[-1:], start.c[-1:], start.labels)
    shifted = Rows(
        np.vstack([shifted.a[:-1], last.a]),
        np.vstack([shifted.b[:-1], last.b]),
        np.vstack([shifted.c[:-1], last.c]),
        shifted.labels,
    )
    return (start + shifted).normalized()
