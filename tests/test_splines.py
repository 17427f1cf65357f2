"""hydrotraj's splines against scipy's independent implementation and exact reproduction."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.interpolate import BPoly, CubicSpline

from hydrotraj.splines import clamped_spline, hermite_quintic, table_spline


def _knots_and_values(seed: int, count: int, width: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    knots = np.cumsum(rng.uniform(0.2, 3.0, count))
    return knots - knots[0], rng.normal(size=(count, width))


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 10_000), count=st.integers(2, 9), width=st.integers(1, 4))
def test_clamped_spline_matches_scipy(seed: int, count: int, width: int) -> None:
    knots, values = _knots_and_values(seed, count, width)
    rng = np.random.default_rng(seed + 1)
    start, end = rng.normal(size=width), rng.normal(size=width)
    ours = clamped_spline(knots, values, start, end)
    theirs = CubicSpline(knots, values, axis=0, bc_type=((1, start), (1, end)))
    t = np.linspace(knots[0], knots[-1], 157)
    for nu in (0, 1, 2, 3):
        np.testing.assert_allclose(ours(t, nu), theirs(t, nu), rtol=1e-9, atol=1e-9)


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 10_000), count=st.integers(2, 7), width=st.integers(1, 3))
def test_hermite_quintic_matches_scipy(seed: int, count: int, width: int) -> None:
    knots, values = _knots_and_values(seed, count, width)
    rng = np.random.default_rng(seed + 2)
    slopes, curvatures = rng.normal(size=values.shape), rng.normal(size=values.shape)
    ours = hermite_quintic(knots, values, slopes, curvatures)
    theirs = BPoly.from_derivatives(knots, np.stack([values, slopes, curvatures], axis=1))
    t = np.linspace(knots[0], knots[-1], 131)
    for nu in (0, 1, 2):
        np.testing.assert_allclose(
            ours(t, nu), theirs.derivative(nu)(t) if nu else theirs(t), rtol=1e-8, atol=1e-8
        )


def test_table_spline_reproduces_a_quadratic_exactly() -> None:
    x = np.array([-1.0, -0.4, 0.1, 0.9, 1.5])
    y = 1.2 + 0.3 * x - 0.7 * x**2
    spline = table_spline(x, y)
    t = np.linspace(-1.0, 1.5, 41)
    assert spline(t)[:, 0] == pytest.approx(1.2 + 0.3 * t - 0.7 * t**2, abs=1e-12)
    assert spline(t, 1)[:, 0] == pytest.approx(0.3 - 1.4 * t, abs=1e-12)


def test_output_is_two_dimensional_for_one_sample() -> None:
    spline = clamped_spline(np.array([0.0, 1.0]), np.array([[0.0], [1.0]]))
    assert spline(np.array([0.5])).shape == (1, 1)
    assert spline(np.array([0.5]))[0, 0] == pytest.approx(0.5)
