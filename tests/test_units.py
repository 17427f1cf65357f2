"""Unit strings -> SI floats; expected values are hand conversions (1 bar = 1e5 Pa, ...)."""

from __future__ import annotations

import math

import pytest

from hydrotraj.units import UnitError, to_si


@pytest.mark.parametrize(
    ("text", "kind", "expected"),
    [
        ("230 bar", "pressure", 230 * 1e5),
        ("1 MPa", "pressure", 1e6),
        ("125 L/min", "flow", 125e-3 / 60),
        ("80 cm3/rev", "displacement", 80e-6),
        ("80 cm³/rev", "displacement", 80e-6),
        ("80 cm3", "displacement", 80e-6),
        ("45 deg", "angle", math.pi / 4),
        ("-10 deg", "angle", -math.pi / 18),
        ("0.5 rad", "angle", 0.5),
        ("100 mm", "length", 0.1),
        ("1.2 m", "length", 1.2),
        ("800 kg", "mass", 800.0),
        ("1.5 t", "mass", 1500.0),
        ("45 kW", "power", 45e3),
        ("200 Hz", "frequency", 200.0),
        ("6 s", "time", 6.0),
        ("250 ms", "time", 0.25),
        ("9.81 m/s^2", "acceleration", 9.81),
        ("12 kg m2", "inertia", 12.0),
        ("40:1", "dimensionless", 40.0),
        ("95 %", "dimensionless", 0.95),
        ("0.95", "dimensionless", 0.95),
    ],
)
def test_unit_strings_convert_to_si(text: str, kind: str, expected: float) -> None:
    assert to_si(text, kind) == pytest.approx(expected, rel=1e-12)


def test_per_radian_displacement_is_per_revolution_times_two_pi() -> None:
    # 1 cm3 per radian is 2π cm3 per revolution.
    assert to_si("1 cm3/rad", "displacement") == pytest.approx(2 * math.pi * 1e-6, rel=1e-12)


@pytest.mark.parametrize(("value", "kind"), [(1.5, "length"), (3, "mass"), (0.7, "angle")])
def test_bare_numbers_are_si(value: float, kind: str) -> None:
    assert to_si(value, kind) == value


@pytest.mark.parametrize(
    ("text", "kind"),
    [
        ("230 kg", "pressure"),
        ("100 bar", "length"),
        ("125 kW", "flow"),
        ("45 mm", "angle"),
        ("800 m", "mass"),
        ("200 s", "frequency"),
        ("80 bar/rev", "displacement"),
        ("95 kg", "dimensionless"),
        ("40:0", "dimensionless"),
        ("forty", "length"),
        ("", "length"),
    ],
)
def test_wrong_unit_raises(text: str, kind: str) -> None:
    with pytest.raises(UnitError):
        to_si(text, kind)


@pytest.mark.parametrize(
    "value",
    [math.nan, math.inf, -math.inf, "nan", "inf", "nan bar", "inf bar", "-inf bar", "1e400 bar"],
)
def test_non_finite_rejected(value: object) -> None:
    with pytest.raises(UnitError, match="finite"):
        to_si(value, "pressure")


@pytest.mark.parametrize("value", [None, True, [1.0], {"a": 1}])
def test_non_numbers_rejected(value: object) -> None:
    with pytest.raises(UnitError):
        to_si(value, "length")


@pytest.mark.parametrize(
    ("text", "rev_per_s"),
    [("2000 rpm", 2000 / 60), ("2000 rev/min", 2000 / 60), ("30 Hz", 30.0), ("30", 30.0)],
)
def test_shaft_speeds_are_turns_per_second(text: str, rev_per_s: float) -> None:
    # pint's radian is dimensionless: a careless conversion would give 2π times too much.
    assert to_si(text, "turn_rate") == pytest.approx(rev_per_s, rel=1e-12)
    assert to_si("100 rad/s", "turn_rate") == pytest.approx(100 / (2 * math.pi), rel=1e-12)


def test_prefixed_shaft_speed_units() -> None:
    assert to_si("2 krpm", "turn_rate") == pytest.approx(2000 / 60, rel=1e-12)
