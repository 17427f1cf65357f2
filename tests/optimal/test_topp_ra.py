"""The closed-form TOPP-RA (:mod:`hydrotraj.optimal.topp_ra`) against linear programs solved by
scipy's HiGHS: each stage's polygon and its LPs on random small polygons (walked, lifted off
x = 0, or from the LP routine alone), and the whole recursion on random short paths. The
agreement with toppra on the real problems is in test_optimal.py."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import linprog

from hydrotraj import api
from hydrotraj.limits.path import Rows
from hydrotraj.optimal import topp_ra
from hydrotraj.optimal.topp_ra import STEP_MARGIN, STEP_SHARE, U_BOX, X_BOX
from hydrotraj.optimal.toppra_solve import solve_toppra

HIGHS = {"primal_feasibility_tolerance": 1e-10, "dual_feasibility_tolerance": 1e-10}


def _lp(objective: list[float], a, b, c, x_top: float, band=None, x_fixed=None) -> float | None:
    """max objective · (u, x) over a u + b x + c ≤ 0 (m,), the box, and lo ≤ x + 2Δu ≤ hi
    (``band``: (Δ, lo, hi)); None where infeasible."""
    rows = np.column_stack([a, b])
    rhs = -np.asarray(c)
    if band is not None:
        delta, lo, hi = band
        rows = np.vstack([rows, [2 * delta, 1.0]])
        rhs = np.r_[rhs, hi]
        if np.isfinite(lo):
            rows = np.vstack([rows, [-2 * delta, -1.0]])
            rhs = np.r_[rhs, -lo]
    x_bounds = (0.0, min(x_top, X_BOX)) if x_fixed is None else (x_fixed, x_fixed)
    found = linprog(
        -np.asarray(objective),
        A_ub=rows,
        b_ub=rhs,
        bounds=[(-U_BOX, U_BOX), x_bounds],
        method="highs",
        options=HIGHS,
    )
    return -found.fun if found.status == 0 else None


@st.composite
def polygons(draw, stages: int | None = None):
    """(rows (G, m) unit normals, x_max (G,), delta (G,), (G, 2) a point inside each
    polygon): rows around an inner point, each at its own distance from it."""
    g = stages or draw(st.integers(1, 4))
    m = draw(st.integers(1, 6))
    turn = st.floats(0.0, 2 * math.pi, exclude_max=True)
    angle = draw(st.lists(turn, min_size=g * m, max_size=g * m))
    gap = draw(st.lists(st.floats(1e-3, 3.0), min_size=g * m, max_size=g * m))
    inner_u = draw(st.lists(st.floats(-3.0, 3.0), min_size=g, max_size=g))
    inner_x = draw(st.lists(st.floats(0.05, 4.0), min_size=g, max_size=g))
    head = draw(st.lists(st.one_of(st.floats(1e-3, 6.0), st.just(1e12)), min_size=g, max_size=g))
    delta = draw(st.lists(st.one_of(st.floats(1e-5, 0.2), st.just(0.0)), min_size=g, max_size=g))
    theta = np.reshape(angle, (g, m))
    a, b = np.cos(theta), np.sin(theta)
    inner = np.column_stack([inner_u, inner_x])
    c = -(a * inner[:, :1] + b * inner[:, 1:]) - np.reshape(gap, (g, m))
    x_max = inner[:, 1] + np.asarray(head)
    labels = tuple(f"row {j}" for j in range(m))
    return Rows(a, b, c, labels), x_max, np.asarray(delta), inner


def _close(found: float, expected: float | None) -> bool:
    return expected is not None and abs(found - expected) <= 1e-7 * (1.0 + abs(expected))


@pytest.mark.parametrize("walk", [True, False])
@settings(max_examples=60, deadline=None)
@given(problem=polygons(), spread=st.tuples(st.floats(0.0, 5.0), st.floats(0.0, 5.0)))
def test_each_stage_lp_agrees_with_linprog(problem, spread, walk: bool) -> None:
    """The polygon's ranges of x and of y = x + 2Δu, and the least and largest x within a
    band of y around an inner point (the controllable sets' stage LP), as HiGHS finds them.
    Polygons well above x = 0 are lifted; ``walk=False`` uses the LP routine alone."""
    rows, x_max, delta, inner = problem
    sets = topp_ra.stage_sets(rows, x_max, delta, walk=walk)
    y_inner = inner[:, 1] + 2 * delta * inner[:, 0]
    lo, hi = y_inner - spread[0], y_inner + spread[1]
    found = topp_ra.x_range(sets, lo, hi)
    assert not sets.empty.any()
    for i in range(len(x_max)):
        row = (rows.a[i], rows.b[i], rows.c[i], x_max[i])
        d = delta[i]
        assert _close(sets.x_hi[i], _lp([0, 1], *row))
        assert _close(sets.x_lo[i], -_lp([0, -1], *row))
        assert _close(sets.y_hi[i], _lp([2 * d, 1], *row))
        assert _close(sets.y_lo[i], -_lp([-2 * d, -1], *row))
        band = (d, lo[i], hi[i])
        assert _close(found[i, 1], _lp([0, 1], *row, band=band))
        assert _close(found[i, 0], -_lp([0, -1], *row, band=band))


@settings(max_examples=30, deadline=None)
@given(problem=polygons())
def test_a_band_that_misses_a_polygon_leaves_it_empty(problem) -> None:
    rows, x_max, delta, _ = problem
    sets = topp_ra.stage_sets(rows, x_max, delta)
    above = topp_ra.x_range(sets, sets.y_hi + 1.0, sets.y_hi + 2.0)
    assert np.isnan(above).all()
    for i in range(len(x_max)):
        band = (delta[i], sets.y_hi[i] + 1.0, sets.y_hi[i] + 2.0)
        assert _lp([0, 1], rows.a[i], rows.b[i], rows.c[i], x_max[i], band=band) is None


def test_rows_no_point_satisfies_make_the_stage_empty() -> None:
    """x ≥ 2 and x ≤ 1 at the second of three points: that stage is empty, the others are
    not, and the solver names where."""
    a = np.zeros((3, 2))
    b = np.array([[-1.0, 1.0], [-1.0, 1.0], [-1.0, 1.0]])
    c = np.array([[0.0, -1.0], [2.0, -1.0], [0.0, -1.0]])
    rows = Rows(a, b, c, ("low", "high"))
    grid = np.array([0.0, 0.5, 1.0])
    sets = topp_ra.stage_sets(rows, np.full(3, 10.0), np.r_[np.diff(grid), 0.0])
    assert sets.empty.tolist() == [False, True, False]
    solved = topp_ra.solve_topp_ra(grid, rows, np.full(3, 10.0))
    assert solved.x is None
    assert solved.reason == "no speed along the path satisfies every limit near s = 0.500"
    toppra = solve_toppra(api.load_case(None, None).path(), grid, rows, np.full(3, 10.0))
    assert toppra.x is None and toppra.reason.startswith(solved.reason + " (")


@st.composite
def paths(draw):
    """A short random problem that can hold still everywhere: rows around points strictly
    inside, with (0, 0) strictly inside too (c < 0), on a grid of 2–7 points."""
    g = draw(st.integers(2, 7))
    steps = draw(st.lists(st.floats(0.02, 1.0), min_size=g - 1, max_size=g - 1))
    grid = np.r_[0.0, np.cumsum(steps)] / np.sum(steps)
    m = draw(st.integers(1, 5))
    angle = draw(st.lists(st.floats(0.0, 2 * math.pi), min_size=g * m, max_size=g * m))
    gap = draw(st.lists(st.floats(0.05, 3.0), min_size=g * m, max_size=g * m))
    theta = np.reshape(angle, (g, m))
    a, b = np.cos(theta), np.sin(theta)
    c = -np.reshape(gap, (g, m))
    head = draw(st.lists(st.one_of(st.floats(0.05, 6.0), st.just(1e12)), min_size=g, max_size=g))
    return grid, Rows(a, b, c, tuple(f"row {j}" for j in range(m))), np.asarray(head)


@settings(max_examples=40, deadline=None)
@given(problem=paths())
def test_the_recursion_agrees_with_one_lp_per_stage(problem) -> None:
    """Controllable sets backwards from rest, each by two HiGHS LPs over the stage and the
    next set; the greedy pass forwards, each step the largest x + 2Δu HiGHS finds at the
    solver's x, within the next set, with toppra's margin."""
    grid, rows, x_max = problem
    g = len(grid)
    delta = np.diff(grid)
    sets = topp_ra.stage_sets(rows, x_max, np.r_[delta, 0.0])
    k_lo, k_hi, stuck = topp_ra.controllable_sets(sets)
    assert stuck is None
    expected = np.zeros((g, 2))
    for i in range(g - 2, -1, -1):
        row = (rows.a[i], rows.b[i], rows.c[i], x_max[i])
        band = (delta[i], expected[i + 1, 0], expected[i + 1, 1])
        expected[i] = [-_lp([0, -1], *row, band=band), _lp([0, 1], *row, band=band)]
    assert np.allclose(k_hi, expected[:, 1], rtol=1e-7, atol=1e-9)
    assert np.allclose(k_lo, expected[:, 0], rtol=1e-7, atol=1e-9)
    solved = topp_ra.solve_topp_ra(grid, rows, x_max)
    assert solved.x is not None and solved.x[0] == 0.0 and solved.x[-1] == 0.0
    x = solved.x
    for i in range(g - 1):
        row = (rows.a[i], rows.b[i], rows.c[i], x_max[i])
        u = _lp([1, 0], *row, band=(delta[i], -np.inf, k_hi[i + 1]), x_fixed=x[i])
        assert u is not None
        y = min(x[i] + 2 * delta[i] * u, k_hi[i + 1])
        y = max(y - STEP_MARGIN, (1 - STEP_SHARE) * y, k_lo[i + 1])
        assert x[i + 1] == pytest.approx(y, rel=1e-7, abs=1e-9)
        # The step keeps the stage's rows, but for the margin: landing lower brakes harder,
        # by the margin over 2Δ in u.
        u_step = (x[i + 1] - x[i]) / (2 * delta[i])
        margin = max(STEP_MARGIN, STEP_SHARE * y) / (2 * delta[i])
        value = rows.a[i] * u_step + rows.b[i] * x[i] + rows.c[i]
        assert np.all(value <= 1e-9 + np.abs(rows.a[i]) * margin)
