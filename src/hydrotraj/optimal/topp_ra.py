"""TOPP-RA on the rows of :mod:`hydrotraj.optimal.rows`, each stage's LP solved in closed form.

The discretised problem (Pham & Pham, "A new approach to time-optimal path parameterization
based on reachability analysis", 2018): at the grid points s_0 … s_N the squared path speed
x_i = ṡ², on stage i a constant path acceleration u_i, so x_{i+1} = x_i + 2 Δ_i u_i; at point
i the rows a·u + b·x + c ≤ 0 (the interpolation discretisation of :func:`.rows.stage_rows`:
they already hold each stage at both its ends), 0 ≤ x ≤ x_max and, as toppra's seidel
solver has them, 0 ≤ x ≤ :data:`X_BOX` and |u| ≤ :data:`U_BOX`. The controllable sets K_i
come backwards from rest at the end (K_N = {0}): x is in K_i when some u keeps stage i
within its rows and lands y = x + 2 Δ_i u in K_{i+1}; then the greedy pass goes forwards
from rest with the largest such y. This is toppra's ``TOPPRA(...).compute_parameterization``
without its per-stage Python and LP set-up.

**Each stage's LP.** The (u, x) that satisfy stage i's rows form a convex polygon P_i. Seen
in (x, y), its largest x at a given y is a concave function g_i(y) and its least a convex
h_i(y), so

- max K_i is g_i at the point of [min K_{i+1}, max K_{i+1}] (cut to P_i's range of y) nearest
  to P_i's top (the range of y along its highest points), min K_i likewise h_i nearest to
  its bottom;
- the greedy step from x is the largest y of P_i at x, a concave function of x.

Each of these functions is the least (or greatest) of one line per polygon edge, so once a
stage's edges are known a query is a few float operations over its 2–4 edges, and the
sequential passes are tight loops over Python floats.

**The edges** (:func:`stage_sets`) are walked counterclockwise around every P_i at once
(numpy over (G, m) per step, some 5–8 steps): from the right end of the floor x = 0 along
the current edge's line to the first row it meets, until the floor is met again. A step
that meets two rows at once may take the wrong one first; the right one then cuts it after
a zero-length edge, so the walk needs no tie rule. A polygon that does not reach x = 0 (a
power linearisation above the optimum can leave no rest) is walked from its lowest point,
found by Seidel's incremental LP (:func:`_extreme`, every stage at once); where a walk
does not go round, that LP gives the ranges and every row is kept as an edge.

The answers are exact to round-off: toppra's seidel LP, with its tolerances of 1e-10, comes
within 1e-4 of them in the first and last 2e-5 of a path, where the rows hardly depend on
u and the polygons are 1e5 wide (tests/optimal/test_topp_ra.py holds them to HiGHS'
answers, test_optimal.py to toppra's profiles). Rows are expected with unit normals
(:meth:`~hydrotraj.limits.path.Rows.normalized`): the tolerances below are distances in
(u, x).

Shapes: grid (G,) with N = G − 1 stages; rows (G, m); x_max (G,); the profile x (G,);
feasible (G, 2). Numbers in the solver's units (u, x in 1/unit², see :mod:`.rows`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hydrotraj.limits.path import Rows

U_BOX = 1e8
"""|u| bound on every stage, as toppra's seidel solver has it. Near a rest-to-rest end the
rows hardly depend on u (a = M q' → 0), so it is what bounds the polygons there: the first
and last stage of a quintic path reach x = 2 Δ U_BOX."""

X_BOX = 1e8
"""Upper bound of x on every stage (toppra's likewise), below the speed limits' NO_BOUND."""

CURVE_BOX = 1e4
"""The feasible sets (the limit curve) are computed within |x| ≤ and |x + 2 Δ u| ≤ this, as
toppra's ``compute_feasible_sets`` does: where no limit bounds the speed (the rest-to-rest
ends of a quintic) the figure shows this cap."""

STEP_MARGIN = 1e-8
"""The greedy step lands this far (in x) below the largest x it can reach, or
:data:`STEP_SHARE` of it below 1e-4: toppra's margin against round-off, kept so that both
solvers give the same profile (without it this one is up to 5e-7 faster on the tests'
paths). Landing lower brakes harder: a braking step exceeds a binding row by up to
STEP_MARGIN / 2Δ in u (5e-6 on the uniform steps), far inside the re-check's stretch."""
STEP_SHARE = 1e-4

SAME = 1e-9
"""Sets closer than this (relative to 1 + their size) are taken to touch: round-off, not a
gap."""

PARALLEL = 1e-12
"""Rows whose direction differs from a query line's by less than this (relative) do not
bound the query there: they bound the range of the query variable instead, which the
polygon's vertices carry."""

LEVEL = 1e-12
"""Vertices whose x differ by less than this (relative) are at one level: a polygon's top
or bottom edge."""

BOX = 4
"""Rows :func:`with_box` adds after the stage's own: the floor x ≥ h (h = 0 unless lifted),
x ≤ min(x_max, X_BOX), u ≤ U_BOX, −u ≤ U_BOX."""


@dataclass(frozen=True)
class Solved:
    """A solver's answer: ``x`` (G,) ṡ² in solver units, or None with ``reason``;
    ``feasible`` (G, 2) the feasible sets of ṡ² (the limit curve: x_max at each point)."""

    x: np.ndarray | None
    reason: str
    feasible: np.ndarray | None = None


@dataclass(frozen=True, eq=False)
class StageSets:
    """Each stage's polygon P_i in (u, x), as the TOPP-RA passes query it.

    Attributes:
        delta: (G,) Δ_i = s_{i+1} − s_i (0 for the last point).
        empty: (G,) whether P_i is empty.
        x_lo, x_hi: (G,) the range of x over P_i.
        y_lo, y_hi: (G,) the range of y = x + 2 Δ u over P_i.
        top, bottom: (G, 2) the range of y over P_i's points at x = x_hi, at x = x_lo.
        stage, a, b, c: (E,) P_i's edges (every row where P_i was not walked), by stage:
            the rows a·u + b·x + c ≤ 0 of stage ``stage``, in stage order.
    """

    delta: np.ndarray
    empty: np.ndarray
    x_lo: np.ndarray
    x_hi: np.ndarray
    y_lo: np.ndarray
    y_hi: np.ndarray
    top: np.ndarray
    bottom: np.ndarray
    stage: np.ndarray
    a: np.ndarray
    b: np.ndarray
    c: np.ndarray

    def upper_lines(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The edges that bound x from above along a line y = η: x ≤ p η + q; returns
        (stage, p, q) (L,)."""
        gamma, scale = self._gamma()
        return self._lines(gamma < -scale, gamma)

    def lower_lines(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The edges that bound x from below along y = η: x ≥ p η + q; (stage, p, q)."""
        gamma, scale = self._gamma()
        return self._lines(gamma > scale, gamma)

    def step_lines(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The edges that bound y = x + 2 Δ u from above at a given x = ξ: y ≤ p ξ + q
        (the rows with a > 0: u ≤ (−c − b ξ)/a); (stage, p, q)."""
        d2 = 2.0 * self.delta[self.stage]
        keep = self.a > PARALLEL
        gamma = self.a - d2 * self.b
        return self.stage[keep], gamma[keep] / self.a[keep], -(d2 * self.c)[keep] / self.a[keep]

    def _gamma(self) -> tuple[np.ndarray, np.ndarray]:
        # On y = η, x = η − 2Δu: a row reads (a − 2Δb) u ≤ −(b η + c).
        d2 = 2.0 * self.delta[self.stage]
        return self.a - d2 * self.b, PARALLEL * (np.abs(self.a) + d2 * np.abs(self.b))

    def _lines(
        self, keep: np.ndarray, gamma: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        # Solving a u + b x + c = 0 with x + 2Δu = η: x = (a η + 2Δ c) / (a − 2Δ b).
        d2 = 2.0 * self.delta[self.stage]
        g = gamma[keep]
        return self.stage[keep], self.a[keep] / g, (d2 * self.c)[keep] / g


def with_box(rows: Rows, x_max: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(G, m + 4) rows: ``rows``, then x ≥ 0 (the floor), x ≤ min(x_max, X_BOX), u ≤ U_BOX,
    −u ≤ U_BOX."""
    g, m = rows.a.shape
    a, b, c = np.zeros((g, m + BOX)), np.zeros((g, m + BOX)), np.zeros((g, m + BOX))
    a[:, :m], b[:, :m], c[:, :m] = rows.a, rows.b, rows.c
    b[:, m], b[:, m + 1], c[:, m + 1] = -1.0, 1.0, -np.minimum(x_max, X_BOX)
    a[:, m + 2], a[:, m + 3], c[:, m + 2 :] = 1.0, -1.0, -U_BOX
    return a, b, c


def stage_sets(rows: Rows, x_max: np.ndarray, delta: np.ndarray, walk: bool = True) -> StageSets:
    """Every stage's polygon under ``rows`` (G, m, unit normals) and 0 ≤ x ≤ ``x_max``
    (G,); ``delta`` (G,) the stages' lengths (0 for the last point). ``walk=False``: every
    stage from the LP routine alone, all rows kept (slower: the walk's cross-check)."""
    a, b, c = with_box(rows, x_max)
    g = len(delta)
    empty = np.zeros(g, dtype=bool)
    if walk:
        floor = _floor(a, b, c)
        lifted = np.flatnonzero(~floor[2])
        if lifted.size:
            # A polygon above x = 0 (or none): the walk starts from its lowest point.
            low = _extreme(a[lifted], b[lifted], c[lifted], _direction(lifted.size, 0.0, -1.0))
            empty[lifted] = np.isnan(low[:, 1])
            c[lifted, -BOX] = np.where(empty[lifted], 0.0, low[:, 1])
            floor = _floor(a, b, c)
        polygons = _walk(a, b, c, floor, ~empty)
    else:
        polygons = _Walked.none(g, a.shape[1])
    x_lo, x_hi, y_lo, y_hi, top, bottom = polygons.ranges(delta)
    edges = polygons.edges
    rest = np.flatnonzero(~polygons.closed & ~empty)
    if rest.size:
        # Where no walk went round: the ranges from the LP routine, every row kept.
        ar, br, cr, d = a[rest], b[rest], c[rest], delta[rest]
        n = rest.size
        lowest = _extreme(ar, br, cr, _direction(n, 0.0, -1.0))
        highest = _extreme(ar, br, cr, _direction(n, 0.0, 1.0))
        y_low = _extreme(ar, br, cr, np.column_stack([-2.0 * d, -np.ones(n)]))
        y_high = _extreme(ar, br, cr, np.column_stack([2.0 * d, np.ones(n)]))
        x_lo[rest], x_hi[rest] = lowest[:, 1], highest[:, 1]
        y_lo[rest] = y_low[:, 1] + 2.0 * d * y_low[:, 0]
        y_hi[rest] = y_high[:, 1] + 2.0 * d * y_high[:, 0]
        empty[rest] = np.isnan(lowest[:, 1])
        top[rest] = _slice(ar, br, cr, highest[:, 1], d)
        bottom[rest] = _slice(ar, br, cr, lowest[:, 1], d)
        edges[rest] = True
    edges[empty] = False
    stage, row = np.nonzero(edges)
    return StageSets(
        delta,
        empty,
        x_lo,
        x_hi,
        y_lo,
        y_hi,
        top,
        bottom,
        stage,
        a[stage, row],
        b[stage, row],
        c[stage, row],
    )


def _direction(n: int, du: float, dx: float) -> np.ndarray:
    return np.tile([du, dx], (n, 1))


@dataclass(frozen=True, eq=False)
class _Walked:
    """The walks: vertices vu, vx (G, S) in walking order (NaN where a stage's walk ended or
    did not go round), edges (G, m + 4) which rows are edges, closed (G,) whether the walk
    went round."""

    vu: np.ndarray
    vx: np.ndarray
    edges: np.ndarray
    closed: np.ndarray

    @staticmethod
    def none(g: int, rows: int) -> _Walked:
        nan = np.full((g, 1), np.nan)
        return _Walked(nan, nan, np.zeros((g, rows), dtype=bool), np.zeros(g, dtype=bool))

    def ranges(self, delta: np.ndarray) -> tuple[np.ndarray, ...]:
        """(G,) x_lo, x_hi, y_lo, y_hi over the vertices; (G, 2) the ranges of y over the
        highest and the lowest vertices (NaN where no walk went round)."""
        vy = self.vx + 2.0 * delta[:, None] * self.vu
        with np.errstate(invalid="ignore"):
            x_lo, x_hi = np.fmin.reduce(self.vx, axis=1), np.fmax.reduce(self.vx, axis=1)
            y_lo, y_hi = np.fmin.reduce(vy, axis=1), np.fmax.reduce(vy, axis=1)
            levels = []
            for level, sign in ((x_hi, 1.0), (x_lo, -1.0)):
                tol = LEVEL * (1.0 + np.abs(level))
                at = np.where(sign * (self.vx - level[:, None]) >= -tol[:, None], vy, np.nan)
                ends = np.fmin.reduce(at, axis=1), np.fmax.reduce(at, axis=1)
                levels.append(np.column_stack(ends))
        return x_lo, x_hi, y_lo, y_hi, levels[0], levels[1]


def _walk(
    a: np.ndarray,
    b: np.ndarray,
    c: np.ndarray,
    floor: tuple[np.ndarray, np.ndarray, np.ndarray],
    wanted: np.ndarray,
) -> _Walked:
    """The ``wanted`` (G,) polygons that reach their ``floor`` (the row x ≥ h after their own
    rows, as :func:`_floor` gives it), walked counterclockwise from the floor's right end:
    along the current edge (direction (−b, a), the polygon on its left) to the first row
    whose value rises along it, until the floor (or the first edge) comes again."""
    g, m = a.shape
    height = c[:, -BOX]
    start, first, reaches = floor
    floor_row = m - BOX
    closed = reaches & wanted
    live = np.flatnonzero(closed)
    vu, vx = [np.where(closed, start, np.nan)], [np.where(closed, height, np.nan)]
    edges = np.zeros((g, m), dtype=bool)
    edges[live, floor_row] = True
    edges[live, first[live]] = True
    k = k0 = first[live]
    cu, cx = start[live], height[live]
    # The live stages' rows and their values at the current vertex (updated along each step).
    a_, b_ = a[live], b[live]
    s_ = a_ * cu[:, None] + b_ * cx[:, None] + c[live]
    done = np.zeros(g, dtype=bool)
    for _ in range(m + 1):
        if live.size == 0:
            break
        rows = np.arange(live.size)
        du, dx = -b_[rows, k], a_[rows, k]
        rise = a_ * du[:, None]
        rise += b_ * dx[:, None]
        # The step to row j is −s_j / rise_j where its value rises: the least is the
        # largest s_j / rise_j (s ≤ 0 inside).
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            ratio = np.where(rise > 0.0, s_ / rise, -np.inf)
        nxt = ratio.argmax(axis=1)
        t = np.maximum(-ratio[rows, nxt], 0.0)
        cu, cx = cu + t * du, cx + t * dx
        s_ += t[:, None] * rise
        vu.append(_scattered(g, live, cu))
        vx.append(_scattered(g, live, cx))
        edges[live, nxt] = True
        finite = np.isfinite(t)
        ends = (nxt == floor_row) | (nxt == k0) | ~finite
        done[live[ends & finite]] = True
        if ends.any():
            go = ~ends
            live, k, k0, cu, cx = live[go], nxt[go], k0[go], cu[go], cx[go]
            a_, b_, s_ = a_[go], b_[go], s_[go]
        else:
            k = nxt
    closed &= done
    edges[~closed] = False
    vx_all = np.column_stack(vx)
    vx_all[~closed] = np.nan
    return _Walked(np.column_stack(vu), vx_all, edges, closed)


def _scattered(g: int, where: np.ndarray, values: np.ndarray) -> np.ndarray:
    out = np.full(g, np.nan)
    out[where] = values
    return out


def _floor(
    a: np.ndarray, b: np.ndarray, c: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Along each polygon's floor x = h (points (t, h), h from the floor row): (G,) the right
    end of the polygon's part of it, the row that ends it there, and whether the polygon
    reaches the floor at all."""
    height = c[:, -BOX]
    level = c + b * height[:, None]  # each row's value at (0, h)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        t = -level / a
    right = np.where(a > 0.0, t, np.inf)
    first = right.argmin(axis=1)
    t_hi = right[np.arange(len(a)), first]
    t_lo = np.where(a < 0.0, t, -np.inf).max(axis=1)
    level_ok = ~((a == 0.0) & (level > SAME)).any(axis=1)
    reaches = level_ok & (t_lo <= t_hi + SAME * (1.0 + np.abs(t_hi)))
    return t_hi, first, reaches


def _extreme(a: np.ndarray, b: np.ndarray, c: np.ndarray, w: np.ndarray) -> np.ndarray:
    """(n, 2) the point (u, x) of each polygon {a·u + b·x + c ≤ 0} (n, m + 4, the box last)
    furthest along w (n, 2), ties broken along w turned a quarter counterclockwise; NaN
    where the polygon is empty. Seidel's incremental LP, every polygon at once: from the
    box's best corner, each row in turn; where the best point so far violates it, the new
    best lies on its line: a one-variable LP along the line over the rows before it."""
    m = a.shape[1]
    w_u, w_x = w[:, 0], w[:, 1]
    v_u, v_x = -w_x, w_u  # the tie-break direction
    bottom, top = c[:, -BOX], -c[:, 1 - BOX]
    u = np.where((w_u > 0) | ((w_u == 0) & (v_u > 0)), U_BOX, -U_BOX)
    x = np.where((w_x > 0) | ((w_x == 0) & (v_x > 0)), top, bottom)
    alive = top >= bottom
    box = np.arange(m - BOX, m)
    for k in range(m - BOX):
        at = np.flatnonzero(alive & (a[:, k] * u + b[:, k] * x + c[:, k] > SAME))
        if at.size == 0:
            continue
        ak, bk, ck = a[at, k], b[at, k], c[at, k]
        norm2 = ak * ak + bk * bk
        flat = norm2 == 0.0
        safe = np.where(flat, 1.0, norm2)
        p_u, p_x = -ck * ak / safe, -ck * bk / safe  # the line's point nearest the origin
        d_u, d_x = -bk, ak
        cols = np.r_[np.arange(k), box]
        ac, bc, cc = a[at][:, cols], b[at][:, cols], c[at][:, cols]
        rise = ac * d_u[:, None] + bc * d_x[:, None]
        value = ac * p_u[:, None] + bc * p_x[:, None] + cc
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            t = -value / rise
        t_hi = np.where(rise > 0.0, t, np.inf).min(axis=1)
        t_lo = np.where(rise < 0.0, t, -np.inf).max(axis=1)
        clash = ((rise == 0.0) & (value > SAME)).any(axis=1)
        gone = flat | clash | (t_lo > t_hi + SAME * (1.0 + np.abs(t_hi)))
        gain = w_u[at] * d_u + w_x[at] * d_x
        tie = v_u[at] * d_u + v_x[at] * d_x
        forward = (gain > 0.0) | ((gain == 0.0) & (tie > 0.0))
        t_best = np.where(forward, np.maximum(t_hi, t_lo), np.minimum(t_lo, t_hi))
        u[at], x[at] = p_u + t_best * d_u, p_x + t_best * d_x
        alive[at[gone]] = False
    return np.where(alive[:, None], np.column_stack([u, x]), np.nan)


def _slice(
    a: np.ndarray, b: np.ndarray, c: np.ndarray, x: np.ndarray, delta: np.ndarray
) -> np.ndarray:
    """(n, 2) the range of y = x + 2 Δ u over the polygons' points at the given x (n,)."""
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        t = -(c + b * x[:, None]) / a
    u_hi = np.where(a > 0.0, t, np.inf).min(axis=1)
    u_lo = np.where(a < 0.0, t, -np.inf).max(axis=1)
    # A slice at the polygon's very top or bottom may come out reversed by round-off.
    mid = 0.5 * (u_lo + u_hi)
    u_lo, u_hi = np.where(u_lo > u_hi, mid, u_lo), np.where(u_lo > u_hi, mid, u_hi)
    return np.column_stack([x + 2.0 * delta * u_lo, x + 2.0 * delta * u_hi])


def x_range(sets: StageSets, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """(G, 2) the least and largest x over P_i ∩ {lo_i ≤ x + 2 Δ_i u ≤ hi_i} for (G,) bands
    ``lo``, ``hi``; NaN where that is empty. The stage LP of the controllable sets and the
    feasible sets, for every stage at once."""
    band_lo, band_hi = np.maximum(lo, sets.y_lo), np.minimum(hi, sets.y_hi)
    touch = band_lo <= band_hi + SAME * (1.0 + np.abs(band_hi))
    band_lo = np.minimum(band_lo, band_hi)
    top = _at_nearest(sets.top, band_lo, band_hi, sets.x_hi, sets.upper_lines(), np.minimum)
    low = _at_nearest(sets.bottom, band_lo, band_hi, sets.x_lo, sets.lower_lines(), np.maximum)
    low = np.maximum(low, sets.x_lo)
    top = np.minimum(top, sets.x_hi)
    ok = touch & ~sets.empty & (low <= top + SAME * (1.0 + np.abs(top)))
    low = np.minimum(low, top)
    return np.where(ok[:, None], np.column_stack([low, top]), np.nan)


def _at_nearest(
    level: np.ndarray,
    lo: np.ndarray,
    hi: np.ndarray,
    x_level: np.ndarray,
    lines: tuple[np.ndarray, np.ndarray, np.ndarray],
    pick: np.ufunc,
) -> np.ndarray:
    """The polygons' x at the point of [lo, hi] nearest to ``level`` (G, 2), the range of y
    where x is ``x_level``: that x where they overlap, else the edges' bound at the nearer
    end (``pick``: np.minimum for the upper edges, np.maximum for the lower)."""
    eta = np.where(level[:, 0] > hi, hi, np.where(level[:, 1] < lo, lo, np.nan))
    stage, p, q = lines
    at = ~np.isnan(eta[stage])
    out = np.full(len(lo), np.inf if pick is np.minimum else -np.inf)
    pick.at(out, stage[at], p[at] * eta[stage[at]] + q[at])
    return np.where(np.isnan(eta), x_level, np.where(np.isfinite(out), out, x_level))


def feasible_sets(sets: StageSets) -> np.ndarray:
    """(G, 2) toppra's feasible sets: the range of x at each point such that some u
    satisfies its rows, within :data:`CURVE_BOX` (in x and, but at the last point, in
    x + 2 Δ u); NaN where there is none. Column 1 is the limit curve."""
    g = len(sets.delta)
    box = np.full(g, CURVE_BOX)
    box[-1] = np.inf  # the last point has no next one
    found = x_range(sets, -box, box)
    high = np.minimum(found[:, 1], CURVE_BOX)
    none = ~(found[:, 0] <= CURVE_BOX)
    return np.where(none[:, None], np.nan, np.column_stack([np.maximum(found[:, 0], 0.0), high]))


def solve_topp_ra(
    grid: np.ndarray, rows: Rows, x_max: np.ndarray, limit_curve: bool = False
) -> Solved:
    """The time-optimal rest-to-rest profile on ``grid`` (G,) under ``rows`` (G, m, unit
    normals) and 0 ≤ x ≤ ``x_max`` (G,), with the feasible sets if ``limit_curve``."""
    delta = np.r_[np.diff(grid), 0.0]
    sets = stage_sets(rows, x_max, delta)
    feasible = feasible_sets(sets) if limit_curve else None
    k_lo, k_hi, stuck = controllable_sets(sets)
    if stuck is not None:
        return Solved(None, _no_speed(grid, stuck), feasible)
    if k_lo[0] > SAME:
        return Solved(None, _no_speed(grid, 0), feasible)
    x, stuck = _greedy(sets, k_lo, k_hi)
    if x is None:
        s = grid[stuck]
        why = f"the forward pass found no step into the controllable set near s = {s:.3f}"
        return Solved(None, why, feasible)
    return Solved(x, "", feasible)


def _no_speed(grid: np.ndarray, stage: int) -> str:
    return f"no speed along the path satisfies every limit near s = {grid[stage]:.3f}"


def _grouped(lines: tuple[np.ndarray, np.ndarray, np.ndarray], g: int):
    """Lines by stage as Python floats: p, q (L,) and (G + 1,) offsets."""
    stage, p, q = lines
    offsets = np.r_[0, np.cumsum(np.bincount(stage, minlength=g))]
    return p.tolist(), q.tolist(), offsets.tolist()


def controllable_sets(sets: StageSets) -> tuple[list[float], list[float], int | None]:
    """The controllable sets [k_lo, k_hi] (G,) backwards from rest at the last point, and the
    stage where one is empty (None: none is). One stage at a time: the bounds of K_{i+1}
    cut to P_i's range of y, then P_i's largest x at the point of that band nearest to its
    top, its least nearest to its bottom."""
    g = len(sets.delta)
    up_p, up_q, up_at = _grouped(sets.upper_lines(), g)
    lo_p, lo_q, lo_at = _grouped(sets.lower_lines(), g)
    y_lo, y_hi = sets.y_lo.tolist(), sets.y_hi.tolist()
    top_lo, top_hi = sets.top[:, 0].tolist(), sets.top[:, 1].tolist()
    bot_lo, bot_hi = sets.bottom[:, 0].tolist(), sets.bottom[:, 1].tolist()
    x_lo, x_hi = sets.x_lo.tolist(), sets.x_hi.tolist()
    empty = sets.empty.tolist()
    k_lo, k_hi = [0.0] * g, [0.0] * g
    for i in range(g - 2, -1, -1):
        if empty[i]:
            return k_lo, k_hi, i
        lo, hi = k_lo[i + 1], k_hi[i + 1]
        if y_lo[i] > lo:
            lo = y_lo[i]
        if y_hi[i] < hi:
            hi = y_hi[i]
        if lo > hi:
            if lo - hi > SAME * (1.0 + abs(hi)):
                return k_lo, k_hi, i
            lo = hi
        # The largest x: P_i's top if the band reaches it, else its upper edges there.
        if top_lo[i] > hi or top_hi[i] < lo:
            eta = hi if top_lo[i] > hi else lo
            high = x_hi[i]
            for j in range(up_at[i], up_at[i + 1]):
                v = up_p[j] * eta + up_q[j]
                if v < high:
                    high = v
        else:
            high = x_hi[i]
        if bot_lo[i] > hi or bot_hi[i] < lo:
            eta = hi if bot_lo[i] > hi else lo
            low = x_lo[i]
            for j in range(lo_at[i], lo_at[i + 1]):
                v = lo_p[j] * eta + lo_q[j]
                if v > low:
                    low = v
        else:
            low = x_lo[i]
        if low > high:
            if low - high > SAME * (1.0 + abs(high)):
                return k_lo, k_hi, i
            low = high
        k_lo[i], k_hi[i] = (low if low > 0.0 else 0.0), high
    return k_lo, k_hi, None


def _greedy(sets: StageSets, k_lo: list[float], k_hi: list[float]) -> tuple[np.ndarray | None, int]:
    """The forward pass from rest: at each stage the largest y = x + 2 Δ u that P_i allows at
    x, within K_{i+1} (toppra's margin :data:`STEP_MARGIN` inside it). Returns (x (G,), -1),
    or (None, the stage) should a step miss K_{i+1} (round-off beyond :data:`SAME`)."""
    g = len(sets.delta)
    st_p, st_q, st_at = _grouped(sets.step_lines(), g)
    xs = [0.0] * g
    x = 0.0
    keep = 1.0 - STEP_SHARE
    for i in range(g - 1):
        y = k_hi[i + 1]
        for j in range(st_at[i], st_at[i + 1]):
            v = st_p[j] * x + st_q[j]
            if v < y:
                y = v
        lo = k_lo[i + 1]
        if y < lo:
            if lo - y > SAME * (1.0 + lo):
                return None, i
            y = lo
        y = max(y - STEP_MARGIN, keep * y)
        x = y if y > lo else lo
        xs[i + 1] = x
    return np.array(xs), -1
