"""The load chart against hand statics of the example crane, and against ``size``.

Expected numbers by hand, from the example's machine.yaml and task.yaml alone (no Pinocchio,
no hydrotraj): with the slew at 0 the crane is planar in the x-z plane. The load's centre of
mass hangs 1.5 m under the level joint (rotator d = 0.6 m, the load's com 0.9 m down its
axis), so the level joint is 1.5 m above the position; the boom pivot is at (0.3, 0, 2.0) m;
the boom (3.5 m) and the jib (3.0 m) reach it with the knuckle folded down (law of cosines).
The pantograph holds the level link's angle (level = −(boom + jib)), so the level link, the
rotator and the load translate with the level joint: a boom or jib turn raises them by the
horizontal distance of the level joint from the turning axis. The moment balance of each
cylinder about its joint (virtual work: the weights' moments about the axis, those of the
translating parts at the level joint) gives its drive; the cylinder's lever arm dL/dq comes
from its two pins (analytically); its rod force is drive / lever, and it holds within
230 bar on its loaded side (η_m 0.95, no return pressure, no margin): the largest load is
where the first cylinder reaches its capacity, linear in the load's mass.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from hydrotraj import api
from hydrotraj.loadchart import OUT_OF_REACH

G = 9.81
RELIEF = 230e5
ETA_M = 0.95
BOOM_PIVOT = np.array([0.3, 2.0])
BOOM, JIB = 3.5, 3.0
TRANSLATING = 60.0 + 100.0  # level link and rotator: they move with the level joint


def _pose(outreach: float, height: float) -> tuple[float, float]:
    """(boom, jib) angles (rad) that put the load's centre of mass at (outreach, height)."""
    dx, dz = outreach - BOOM_PIVOT[0], height + 1.5 - BOOM_PIVOT[1]
    cos_jib = (dx * dx + dz * dz - BOOM**2 - JIB**2) / (2 * BOOM * JIB)
    jib = -math.acos(cos_jib)
    boom = math.atan2(dz, dx) - math.atan2(JIB * math.sin(jib), BOOM + JIB * math.cos(jib))
    return boom, jib


def _unit(angle: float) -> tuple[np.ndarray, np.ndarray]:
    """A link's x and y axes in the (x, z) plane at ``angle`` from the horizontal."""
    return np.array([math.cos(angle), math.sin(angle)]), np.array(
        [-math.sin(angle), math.cos(angle)]
    )


def _drives(boom: float, jib: float, load_kg: float) -> tuple[float, float]:
    """(boom, jib) static drives (N·m): the weights' moments about each joint's axis."""
    phi = boom + jib
    boom_x, boom_y = _unit(boom)
    boom_com = 1.75 * boom_x + 0.1 * boom_y  # [1.75, 0.1, 0] m in the boom's frame
    outboard = TRANSLATING + load_kg
    on_boom = (
        400.0 * boom_com[0]
        + 250.0 * (BOOM * math.cos(boom) + 1.5 * math.cos(phi))
        + outboard * (BOOM * math.cos(boom) + JIB * math.cos(phi))
    )
    on_jib = 250.0 * 1.5 * math.cos(phi) + outboard * JIB * math.cos(phi)
    return G * on_boom, G * on_jib


def _cylinders(boom: float, jib: float) -> dict[str, tuple[float, float]]:
    """name -> (length m, lever arm dL/dq m/rad) from the pins in the machine file."""
    boom_x, boom_y = _unit(boom)
    jib_x, jib_y = _unit(boom + jib)
    base = np.array([0.4, 0.8])  # slew frame [0.40, 0, -1.20] m, 2.0 m up
    rod = BOOM_PIVOT + 0.4 * boom_x - 0.3 * boom_y
    lift = rod - base
    lift_rate = 0.4 * boom_y + 0.3 * boom_x
    jib_base = BOOM_PIVOT + 1.7 * boom_x - 0.3 * boom_y
    jib_rod = BOOM_PIVOT + BOOM * boom_x + 0.45 * jib_x - 0.1 * jib_y
    span = jib_rod - jib_base
    span_rate = 0.45 * jib_y + 0.1 * jib_x
    return {
        "lift_cylinder": (
            float(np.linalg.norm(lift)),
            float(lift @ lift_rate / np.linalg.norm(lift)),
        ),
        "jib_cylinder": (
            float(np.linalg.norm(span)),
            float(span @ span_rate / np.linalg.norm(span)),
        ),
    }


def _areas(bore: float, rod: float) -> tuple[float, float]:
    piston = math.pi * bore**2 / 4
    return piston, piston - math.pi * rod**2 / 4


AREAS = {"lift_cylinder": _areas(0.100, 0.060), "jib_cylinder": _areas(0.080, 0.045)}
STROKES = {"lift_cylinder": (1.00, 1.65), "jib_cylinder": (1.40, 2.05)}


def hand_capacity(outreach: float, height: float) -> tuple[float, str]:
    """The largest load (kg) the example holds at rest at the position, and which cylinder
    sets it."""
    boom, jib = _pose(outreach, height)
    empty, heavy = _drives(boom, jib, 0.0), _drives(boom, jib, 1.0)
    best, which = math.inf, ""
    for k, (name, (length, lever)) in enumerate(_cylinders(boom, jib).items()):
        closed, extended = STROKES[name]
        assert closed <= length <= extended, f"{name} outside its stroke there"
        per_kg = (heavy[k] - empty[k]) / lever  # rod force per kg of load (N/kg)
        force = empty[k] / lever  # rod force of the crane alone (N)
        piston, annulus = AREAS[name]
        # The side the load pushes the rod towards carries it at relief.
        limit = RELIEF * ETA_M * (piston if per_kg > 0 else -annulus)
        mass = (limit - force) / per_kg
        if mass < best:
            best, which = mass, name
    return best, which


POSITIONS = [(2.5, 1.5), (4.5, 2.5), (6.0, -0.5)]
"""(outreach, height) m of the chart's grid the example reaches."""


@pytest.fixture(scope="module")
def chart():
    return api.loadchart(api.load_case(None, None))


@pytest.mark.parametrize(("outreach", "height"), POSITIONS)
def test_capacity_is_the_hand_moment_balance(chart, outreach, height):
    expected, cylinder = hand_capacity(outreach, height)
    r = int(np.argmin(np.abs(chart.outreach_m - outreach)))
    h = int(np.argmin(np.abs(chart.height_m - height)))
    assert chart.outreach_m[r] == pytest.approx(outreach)
    assert chart.height_m[h] == pytest.approx(height)
    assert chart.capacity_kg[0, h, r] == pytest.approx(expected, rel=1e-6)
    assert chart.limiting[0, h, r] == f"{cylinder} pressure"
    boom, jib = _pose(outreach, height)
    names = list(chart.joint_names)
    assert chart.q[0, h, r, names.index("boom")] == pytest.approx(boom, abs=1e-7)
    assert chart.q[0, h, r, names.index("jib")] == pytest.approx(jib, abs=1e-7)


def test_the_three_positions_are_not_all_set_by_one_cylinder():
    """The check covers both cylinders' balances: the positions differ in what limits."""
    assert {hand_capacity(*p)[1] for p in POSITIONS} == {"lift_cylinder", "jib_cylinder"}


def test_capacity_equals_sizes_largest_load_at_that_position(chart):
    """A task that holds the load at one position: ``size``'s largest load (a bisection over
    full evaluations, 1e-4) brackets the chart's closed form."""
    case = api.load_case(None, None)
    outreach, height = POSITIONS[1]
    point = {"position": [f"{outreach} m", "0 m", f"{height} m"], "yaw": "0 deg"}
    import yaml

    from hydrotraj.files.examples import example_text

    machine = yaml.safe_load(example_text("machine.yaml"))
    task = yaml.safe_load(example_text("task.yaml"))
    task["path"] = [{"name": "A", **point}, {"name": "B", **point}]
    task["timing"] = {"fractions": [0, 1], "durations": ["5 s"]}
    held = api.case_from_dicts(machine, task)
    found = api.size(held, 5.0)
    r = int(np.argmin(np.abs(chart.outreach_m - outreach)))
    h = int(np.argmin(np.abs(chart.height_m - height)))
    capacity = float(chart.capacity_kg[0, h, r])
    assert found.largest_load_kg <= capacity * (1 + 1e-9)
    assert found.largest_load_kg == pytest.approx(capacity, rel=2e-4)
    assert case.params.load.mass_kg < capacity  # the task's own load is held there


def test_out_of_reach_is_marked_not_zero(chart):
    """Far beyond the boom and jib (6.5 m of links from the pivot) nothing is reached: the
    capacity is NaN and the position says so."""
    far = np.hypot(chart.outreach_m[None, :] - 0.3, chart.height_m[:, None] + 1.5 - 2.0) > 6.5
    assert far.any()
    assert np.all(np.isnan(chart.capacity_kg[0][far]))
    assert set(chart.limiting[0][far]) == {OUT_OF_REACH}
    assert not chart.reachable[0][far].any()
    # A position reached but beyond a stroke is out of reach too, saying which stroke.
    strokes = [w for w in chart.limiting[0].ravel() if str(w).startswith("beyond the stroke")]
    assert strokes
    frame = chart.to_pandas()
    assert frame["capacity_kg"].isna().sum() == int((~chart.reachable).sum())


def test_rated_moment_is_the_largest_load_times_outreach(chart):
    moment = chart.capacity_kg[0] * G * chart.outreach_m[None, :]
    assert chart.rated.moment_nm == pytest.approx(np.nanmax(moment), rel=1e-12)
    assert chart.rated.tonne_metres == pytest.approx(np.nanmax(moment) / G / 1000, rel=1e-12)
    expected, _ = hand_capacity(chart.rated.outreach_m, chart.rated.height_m)
    assert chart.rated.load_kg == pytest.approx(expected, rel=1e-6)


def test_dynamic_factor_divides_the_capacity(chart):
    case = api.load_case(None, None)
    dynamic = api.loadchart(case, dynamic_factor=1.25)
    assert dynamic.dynamic_factor == 1.25
    np.testing.assert_allclose(dynamic.capacity_kg, chart.capacity_kg / 1.25, rtol=1e-12)
    np.testing.assert_allclose(dynamic.static_kg, chart.static_kg, rtol=1e-12)
    assert dynamic.rated.moment_nm == pytest.approx(chart.rated.moment_nm / 1.25, rel=1e-12)


@pytest.mark.parametrize(
    ("options", "field"),
    [({"dynamic_factor": 0.5}, "--dynamic-factor"), ({"step_m": 0.001}, "--step")],
)
def test_bad_options_are_refused(options, field):
    case = api.load_case(None, None)
    with pytest.raises(api.InputError) as found:
        api.loadchart(case, **options)
    assert found.value.field == field


def test_extension_crane_has_one_chart_per_extension_state(tmp_path):
    from hydrotraj.files.examples import write_example

    machine, task = write_example(tmp_path, crane="extension")
    chart = api.loadchart(api.load_case(machine, task))
    assert [dict(s.joints) for s in chart.states] == [{"extension": 0.0}, {"extension": 1.6}]
    # Out, the stage reaches 1.6 m further; it holds less there than drawn in close by.
    reach = [chart.outreach_m[np.any(chart.reachable[s], axis=0)].max() for s in range(2)]
    assert reach[1] >= reach[0] + 1.5
    assert chart.rated_by_state[0] is not None and chart.rated_by_state[1] is not None


def test_a_chart_of_unrelated_positions_leaves_out_the_passage_between_samples() -> None:
    """The chart's grid positions are no motion: a thin wall between two of them is crossed
    by no chord, so the chart with it is the chart without it (the passage kind is not
    pointwise and is left out; the clearance kind, pointwise, finds no position in it)."""
    import dataclasses

    from hydrotraj.plant.obstacles import Box

    case = api.load_case(None, None)
    inertia = (109.33, 162.67, 138.67, 0.0, 0.0, 0.0)
    point_load = dataclasses.replace(case.params.load, box_m=None, inertia_kgm2=inertia)
    bare = dataclasses.replace(case, params=dataclasses.replace(case.params, load=point_load))
    wall = Box("wall", (3.03, -10.0, -10.0), (3.0301, 10.0, 10.0))
    walled = dataclasses.replace(bare, params=dataclasses.replace(bare.params, obstacles=(wall,)))
    without, with_wall = api.loadchart(bare), api.loadchart(walled)
    assert without.reachable.any()
    np.testing.assert_array_equal(with_wall.reachable, without.reachable)
    np.testing.assert_array_equal(with_wall.capacity_kg, without.capacity_kg)
