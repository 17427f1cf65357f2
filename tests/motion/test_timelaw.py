"""Time laws: the uniform law and the grid law of a time-optimal profile, against closed
forms of constant path acceleration."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hydrotraj.motion.timelaw import GridTimeLaw, TimeLawError, UniformTimeLaw


def test_constant_acceleration_from_rest_is_the_closed_form() -> None:
    """ṡ² = 2 u s from rest: s = u t²/2, so s = 1 at T = √(2/u), whatever the grid."""
    u = 0.5
    grid = np.sort(np.r_[0.0, np.random.default_rng(3).uniform(0, 1, 40), 1.0])
    law = GridTimeLaw(grid, 2 * u * grid)
    assert law.duration_s == pytest.approx(math.sqrt(2 / u), rel=1e-12)
    t = np.linspace(0.0, law.duration_s, 101)
    s, sd, sdd = law.at(t)
    assert np.allclose(s, u * t**2 / 2, atol=1e-12)
    assert np.allclose(sd, u * t, atol=1e-12)
    assert np.allclose(sdd, u)
    assert np.allclose(law.instants(s), t, atol=1e-12)


def test_accelerate_then_brake_gives_both_sides_at_the_switch() -> None:
    """Up at u = 1 to s = ½, down at u = −1: T = 2 √(2·½/1) = 2 s; at the switch the left
    limit of s̈ is +1 and the right −1."""
    grid = np.array([0.0, 0.25, 0.5, 0.75, 1.0])
    law = GridTimeLaw(grid, 2 * np.minimum(grid, 1 - grid))
    assert law.duration_s == pytest.approx(2.0)
    assert np.allclose(law.jump_instants(), law.grid_instants[1:-1])
    _, _, sdd = law.at(np.array([1.0, 1.0]))
    assert list(sdd) == [1.0, -1.0]


def test_stretching_divides_rates_by_k() -> None:
    grid = np.linspace(0.0, 1.0, 11)
    law = GridTimeLaw(grid, 0.3 + 0.1 * np.sin(grid))
    slow = law.scaled(2.0)
    assert slow.duration_s == pytest.approx(2 * law.duration_s)
    t = np.linspace(0.0, law.duration_s, 7)
    s, sd, sdd = law.at(t)
    s2, sd2, sdd2 = slow.at(2 * t)
    assert np.allclose(s2, s) and np.allclose(sd2, sd / 2) and np.allclose(sdd2, sdd / 4)


def test_the_uniform_law_has_no_jumps() -> None:
    assert UniformTimeLaw(3.0).jump_instants().shape == (0,)


@pytest.mark.parametrize(
    ("grid", "x", "field"),
    [
        ([0.0, 1.0], [0.0, 0.0], "x"),
        ([0.0, 0.5, 1.0], [0.1, -0.1, 0.1], "x"),
        ([0.0, 0.5, 1.0], [0.1, math.nan, 0.1], "x"),
        ([0.0, 0.7, 0.5, 1.0], [0.1, 0.1, 0.1, 0.1], "grid"),
        ([0.1, 1.0], [0.1, 0.1], "grid"),
    ],
)
def test_a_profile_that_is_no_motion_is_refused(grid, x, field: str) -> None:
    with pytest.raises(TimeLawError) as err:
        GridTimeLaw(np.array(grid), np.array(x))
    assert err.value.field == field
