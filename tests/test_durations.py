"""Worst ratios over durations: the scaling laws of uniform time scaling, the shortest
duration marked where the checks put it."""

from __future__ import annotations

import numpy as np
import pytest

from hydrotraj import api
from hydrotraj.case import Case
from hydrotraj.durations import scan_grid
from hydrotraj.errors import InputError
from hydrotraj.report.figures import limits_vs_duration


@pytest.fixture(scope="module")
def scan():
    return api.scan_durations(api.load_case(None, None), [6.0, 10.0], around=True)


def test_by_default_exactly_the_durations_asked(example_case: Case) -> None:
    scan = api.scan_durations(example_case, [14.0, 8.0, 10.0, 12.0, 10.0])
    assert scan.durations_s.tolist() == [8.0, 10.0, 12.0, 14.0]
    assert scan.worst_ratio.shape == (4, len(scan.limits))
    dense = api.scan_durations(example_case, [8.0, 10.0, 12.0, 14.0], around=True)
    assert len(dense.durations_s) == 40 + 4 + 1  # the grid, those asked, the shortest


def test_grid_spans_the_asked_durations_and_the_shortest() -> None:
    grid = scan_grid([6.0, 10.0], 8.23)
    assert grid[0] == pytest.approx(0.85 * 6.0) and grid[-1] == pytest.approx(1.15 * 10.0)
    assert {6.0, 10.0, 8.23} <= set(grid.tolist())
    assert np.all(np.diff(grid) > 0)


def test_flow_ratio_scales_as_one_over_the_duration(scan) -> None:
    """Pump flow is proportional to the joint rates, which scale as 1/T: ratio × T is one
    number (to the sampling: the peak falls between samples by up to ~1e-4)."""
    j = scan.limits.index(("pump_flow", "main_pump"))
    product = scan.worst_ratio[:, j] * scan.durations_s
    np.testing.assert_allclose(product, product[0], rtol=1e-3)


def test_geometric_limits_do_not_depend_on_the_duration(scan) -> None:
    j = scan.limits.index(("stroke", "lift_cylinder"))
    np.testing.assert_allclose(scan.worst_ratio[:, j], scan.worst_ratio[0, j], rtol=1e-4)


def test_agrees_with_the_checks(scan, example_case: Case) -> None:
    """At the asked durations the ratios are the checks'; feasibility flips at the shortest."""
    for duration in (6.0, 10.0):
        run = api.check(example_case, duration, shortest=False)
        i = int(np.flatnonzero(scan.durations_s == duration)[0])
        for m in run.verdict.limits:
            j = scan.limits.index((m.limit, m.component))
            assert scan.worst_ratio[i, j] == pytest.approx(m.worst_ratio, rel=1e-12)
        assert bool(scan.feasible[i]) == run.verdict.feasible
    shortest = api.check(example_case, 6.0).verdict.shortest_duration_s
    assert np.all(scan.feasible[scan.durations_s >= shortest])
    assert not np.any(scan.feasible[scan.durations_s < shortest * 0.999])
    frame = scan.to_pandas()
    assert list(frame.columns[:1]) == ["duration_s"] and len(frame) == len(scan.durations_s)


def test_figure_marks_the_shortest(scan) -> None:
    drawn = limits_vs_duration(scan)
    ax = drawn.figure.axes[0]
    (marker,) = [line for line in ax.lines if line.get_label() == "shortest feasible"]
    assert np.all(np.asarray(marker.get_xdata(), dtype=float) == scan.shortest_s)
    assert f"{scan.shortest_s:.2f} s" in drawn.title


def test_no_duration_is_refused(example_case: Case) -> None:
    with pytest.raises(InputError, match="at least one duration"):
        api.scan_durations(example_case, [])
    with pytest.raises(InputError, match="positive finite"):
        api.scan_durations(example_case, [float("nan")])


def test_a_limit_no_duration_helps_is_drawn_first_at_the_top() -> None:
    """An infinite ratio (a dead point) ranks first and is drawn at the scale's top; with no
    feasible duration the title is red and says why; NaN columns do not break the scale."""
    from hydrotraj.durations import DurationScan
    from hydrotraj.report.figures import LIMIT_COLOR

    d = np.array([4.0, 5.0, 6.0])
    ratios = np.array([[0.9, np.inf, np.nan], [0.6, np.inf, np.nan], [0.5, np.inf, np.nan]])
    keys = (("pump_flow", "p"), ("actuator_pressure", "c"), ("stroke", "s"))
    scan = DurationScan(d, keys, ratios, (4.0, 6.0), None, "the path passes a dead point")
    drawn = limits_vs_duration(scan)
    ax = drawn.figure.axes[0]
    first = ax.lines[0]
    assert first.get_label() == "c pressure (beyond the scale)"
    top = ax.get_ylim()[1]
    assert np.all(np.asarray(first.get_ydata(), dtype=float) == top)
    assert top == pytest.approx(110.0)
    assert "none feasible (the path passes a dead point)" in drawn.title
    assert ax.get_title(loc="left").startswith("worst ratio")
    # matplotlib keeps the left-hand title as its own Text; its colour is what is drawn.
    assert ax._left_title.get_color() == LIMIT_COLOR
