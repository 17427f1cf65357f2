"""Unit strings -> SI floats; expected values are hand conversions (1 bar = 1e5 Pa, ...)."""

from __future__ import annotations

import math
from typing import Any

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


# --- the parser: a number and a unit, nothing else --------------------------------------------


@pytest.mark.parametrize(
    ("text", "kind", "expected"),
    [
        ("3000 psi", "pressure", 3000 * 6894.757293168361),
        ("20 gal/min", "flow", 20 * 3.785411784e-3 / 60),
        ("4 in", "length", 4 * 0.0254),
        ("100 hp", "power", 100 * 745.6998715822702),
        ("2.5 kN", "force", 2500.0),
        ("250 kPa", "pressure", 2.5e5),
        ("3 kg·m²", "inertia", 3.0),
        ("3 kg*m^2", "inertia", 3.0),
        ("9.81 m s^-2", "acceleration", 9.81),
        ("1.5e3 L/min", "flow", 1.5 / 60),
        ("-.5 m", "length", -0.5),
        ("30 °", "angle", math.pi / 6),
        ("0.5 turn", "angle", math.pi),
        ("2000 1/min", "turn_rate", 2000 / 60),
        ("2000 /min", "turn_rate", 2000 / 60),
        ("200 1/s", "frequency", 200.0),
        ("100 μm", "length", 1e-4),
        ("12 kg.m2", "inertia", 12.0),
        ("3 N.m", "force", None),
        ("8e-5", "displacement", 8e-5),
        ("30 gpm", "flow", 30 * 3.785411784e-3 / 60),
    ],
)
def test_more_units_convert_to_si(text: str, kind: str, expected: float | None) -> None:
    """Names outside hydrotraj's own table (psi, gal, in, hp) come from pint."""
    if expected is None:  # a torque is not a force: refused, not misread
        with pytest.raises(UnitError):
            to_si(text, kind)
        return
    assert to_si(text, kind) == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize(
    ("text", "kind", "words"),
    [
        ("9**9**9 s", "time", ["number and a unit"]),
        ("10**400 s", "time", ["number and a unit"]),
        ("2*3 m", "length", ["unit"]),
        ("(1 + 2) m", "length", ["number and a unit"]),
        ("7,5 s", "time", ["comma", "'7.5 s'"]),
        ("2,5 t", "mass", ["comma", "'2.5 t'"]),
        ("1,000,000 Pa", "pressure", ["comma", "thousands"]),
        ("bar", "pressure", ["number and a unit"]),
        ("40:1:2", "dimensionless", ["number and a unit"]),
        ("1 m/s/s", "acceleration", ["more than one '/'"]),
        ("5 zorks", "length", ["unknown unit 'zorks'"]),
        ("5 cd", "length", ["not one of length, mass and time"]),
        ("95 %", "length", ["length"]),
        ("3 %", "pressure", ["pressure"]),
        ("1 m^", "length", ["cannot read"]),
        ("2 m**", "length", ["cannot read"]),
        ("1 " + "x" * 40, "length", ["unknown unit"]),
        ("1" + " " * 60_000 + "m", "length", ["number and a unit"]),
        ("5 grad", "angle", ["angle"]),
        ("1e308 kbar", "pressure", ["finite"]),
    ],
)
def test_what_is_not_a_number_and_a_unit_is_refused(text: str, kind: str, words: list[str]) -> None:
    with pytest.raises(UnitError) as caught:
        to_si(text, kind)
    for word in words:
        assert word in str(caught.value), str(caught.value)


def test_a_huge_value_is_quoted_short() -> None:
    with pytest.raises(UnitError) as caught:
        to_si("1" * 100_000 + " zz", "length")
    assert len(str(caught.value)) < 200


def test_every_table_unit_agrees_with_pint() -> None:
    """hydrotraj's own unit table, checked unit by unit against pint (radians as the angle)."""
    import pint

    from hydrotraj.units import PREFIXED, PREFIXES, UNITS, parse_quantity

    registry = pint.UnitRegistry()
    aliases = {
        "°": "degree",
        "%": "percent",
        "rev": "revolution",
        "rps": "revolution / second",
        "gpm": "gallon / minute",
    }
    names = list(UNITS) + [p + n for n in PREFIXED for p in PREFIXES if p != "u"]
    for name in names:
        factor, dims, _ = parse_quantity(f"1 {name}")
        pint_name = aliases.get(name, name.replace("µ", "micro").replace("L", "liter"))
        if name == "t":
            pint_name = "tonne"
        base = registry.Quantity(1.0, pint_name).to_base_units()
        magnitude = float(base.magnitude)
        angle = sum(
            e for u, e in base.unit_items() if u in ("radian", "revolution", "turn", "degree")
        )
        assert dims[3] == angle, name
        assert factor == pytest.approx(magnitude, rel=1e-12), name
        expected = tuple(
            int(base.dimensionality.get(k, 0)) for k in ("[length]", "[mass]", "[time]")
        )
        assert dims[:3] == expected, name


@pytest.mark.parametrize(
    ("value", "kind", "unit", "expected"),
    [
        # The usual unit first, then what the number would be in SI: 0.1 m is 100 mm, not
        # the 0.1 mm that following the first suggestion literally would give.
        (0.1, "length", "mm", "write e.g. '0.1 mm', or '0.1 m' (= '100 mm') if it was meant in SI"),
        (2.3e7, "pressure", "bar", "or '23000000.0 Pa' (= '230 bar')"),
        (0.002, "flow", "L/min", "or '0.002 m3/s' (= '120 L/min')"),
        (8e-5, "displacement", "cm3/rev", "or '8e-05 m3/rev' (= '80 cm3/rev')"),
        (30, "turn_rate", "rpm", "or '30 rev/s' (= '1800 rpm')"),
        (1.0, "angle", "deg", "or '1.0 rad' (= '57.2958 deg')"),
    ],
)
def test_a_bare_number_is_refused_with_its_unit_and_its_si_reading(
    value: float, kind: str, unit: str, expected: str
) -> None:
    with pytest.raises(UnitError) as caught:
        to_si(value, kind, unit_required=True, unit=unit)
    assert "has no unit" in str(caught.value)
    assert expected in str(caught.value)


def test_a_bare_number_in_si_units_needs_no_conversion_hint() -> None:
    with pytest.raises(UnitError) as caught:
        to_si(800, "mass", unit_required=True, unit="kg")
    assert str(caught.value) == "800 has no unit; write e.g. '800 kg'"


@pytest.mark.parametrize("value", [0, 0.0, "0", 0.95])
def test_zero_and_plain_numbers_need_no_unit(value: Any) -> None:
    kind = "length" if value in (0, "0") else "dimensionless"
    assert to_si(value, kind, unit_required=True) == float(value)
