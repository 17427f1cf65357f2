"""Unit parsing at the edge: strings such as ``"230 bar"`` become SI floats, once, at load time.

Bare numbers are taken as SI. Everything inside hydrotraj is SI (m, kg, s, rad, N, Pa, m³/s, W);
the report converts back to the units engineers read (see :data:`DISPLAY`).
"""

from __future__ import annotations

import math
import re
from functools import cache
from typing import Any

import pint

# What each physical kind is, as a pint dimensionality, with an example shown in errors.
KINDS: dict[str, tuple[str, str]] = {
    "length": ("[length]", "1.2 m"),
    "mass": ("[mass]", "800 kg"),
    "time": ("[time]", "6 s"),
    "frequency": ("1/[time]", "200 Hz"),
    "pressure": ("[mass]/[length]/[time]**2", "230 bar"),
    "flow": ("[length]**3/[time]", "125 L/min"),
    "power": ("[mass]*[length]**2/[time]**3", "45 kW"),
    "inertia": ("[mass]*[length]**2", "12 kg m2"),
    "acceleration": ("[length]/[time]**2", "9.81 m/s^2"),
    "volume": ("[length]**3", "80 cm3/rev"),
}

ANGLE_UNITS = {"radian", "degree", "turn", "revolution", "arcminute", "arcsecond"}
TURN_RATE_UNITS = {"revolutions_per_minute", "revolutions_per_second"}

# Display units for reports: SI value * factor = displayed value.
DISPLAY: dict[str, tuple[str, float]] = {
    "pressure": ("bar", 1e-5),
    "flow": ("L/min", 6e4),
    "force": ("kN", 1e-3),
    "torque": ("kN·m", 1e-3),
    "power": ("kW", 1e-3),
    "angle": ("deg", 180.0 / math.pi),
    "length": ("m", 1.0),
    "time": ("s", 1.0),
}


class UnitError(ValueError):
    """A value that is not a number or quantity of the expected kind."""


@cache
def _registry() -> pint.UnitRegistry:
    # pint can cache its parsed definitions on disk: 0.15 s -> 0.02 s at every start.
    try:
        return pint.UnitRegistry(cache_folder=":auto:")
    except OSError:  # no writable cache folder: parse the definitions every time
        return pint.UnitRegistry()


_EXPONENT = re.compile(r"(?<=[A-Za-zµ])([23])(?![\d.])")
_REV = re.compile(r"\brev\b")
_PER_REV = re.compile(r"\s*/\s*(rev|revolution|turn)\s*$")
_PER_RAD = re.compile(r"\s*/\s*(rad|radian)\s*$")
_RATIO = re.compile(r"^\s*([0-9.eE+-]+)\s*:\s*([0-9.eE+-]+)\s*$")


def _normalise(text: str) -> str:
    """Accept the spellings engineers write: ``cm3``, ``cm³``, ``kN·m``, ``m²``."""
    text = text.replace("³", "**3").replace("²", "**2").replace("·", "*")
    return _REV.sub("revolution", _EXPONENT.sub(r"**\1", text))


def _as_finite(value: float, shown: Any) -> float:
    if not math.isfinite(value):
        raise UnitError(f"expected a finite number, found {shown!r}")
    return float(value)


def _parse_quantity(text: str, example: str) -> pint.Quantity:
    try:
        return _registry().Quantity(_normalise(text))
    except Exception as err:  # pint raises many kinds; all mean "not a quantity"
        raise UnitError(f"expected a quantity such as '{example}', found {text!r}") from err


def to_si(value: Any, kind: str) -> float:
    """Convert a YAML scalar to an SI float of the given kind.

    ``kind`` is one of :data:`KINDS`, ``"angle"`` (result in rad), ``"displacement"``
    (volume per revolution, result in m³/rev), ``"turn_rate"`` (a shaft speed, result in
    rev/s) or ``"dimensionless"``. Bare numbers are SI already (rad for angles, m³/rev for
    displacements, rev/s for shaft speeds).
    """
    if isinstance(value, bool):
        raise UnitError(f"expected a number, found {value!r}")
    if isinstance(value, int | float):
        return _as_finite(float(value), value)
    if not isinstance(value, str):
        raise UnitError(f"expected a number or a quantity string, found {value!r}")
    if kind == "displacement":
        return _parse_displacement(value)
    if kind == "turn_rate":
        return _parse_turn_rate(value)
    if kind == "dimensionless":
        return _parse_dimensionless(value)
    if kind == "angle":
        return _parse_angle(value)
    dim, example = KINDS[kind]
    q = _parse_quantity(value, example)
    if q.unitless:
        return _as_finite(float(q.magnitude), value)
    if not q.check(dim):
        raise UnitError(f"expected a {kind} such as '{example}', found {value!r}")
    return _as_finite(float(q.to_base_units().magnitude), value)


def _parse_angle(text: str) -> float:
    q = _parse_quantity(text, "45 deg")
    names = {name for name, _ in q.unit_items()}
    if not q.unitless and not names <= ANGLE_UNITS:
        raise UnitError(f"expected an angle such as '45 deg', found {text!r}")
    return _as_finite(float(q.to("radian").magnitude), text)


def _parse_dimensionless(text: str) -> float:
    ratio = _RATIO.match(text)
    if ratio:
        num, den = float(ratio.group(1)), float(ratio.group(2))
        if den == 0:
            raise UnitError(f"expected a ratio such as '40:1', found {text!r}")
        return _as_finite(num / den, text)
    q = _parse_quantity(text, "0.95")
    names = {name for name, _ in q.unit_items()}
    if not (q.unitless or names <= {"percent"}):
        raise UnitError(f"expected a plain number such as '0.95' or '95 %', found {text!r}")
    return _as_finite(float(q.to("dimensionless").magnitude), text)


def _parse_displacement(text: str) -> float:
    # pint treats the radian as dimensionless, so 'cm3/rev' would silently pick up a 2π;
    # the "per revolution" is stripped here and the rest must be a volume.
    per_rad = _PER_RAD.search(text)
    stripped = _PER_RAD.sub("", _PER_REV.sub("", text))
    volume = to_si(stripped, "volume")
    return volume * 2.0 * math.pi if per_rad else volume


def _parse_turn_rate(text: str) -> float:
    # pint's radian is dimensionless, so '2000 rpm' in base units would be rad/s (2π too
    # much for a pump). Angle units are converted to turns; a bare 1/time (Hz) means rev/s.
    q = _parse_quantity(text, "2000 rpm")
    names = {base for name, _ in q.unit_items() for _, base, _ in _registry().parse_unit_name(name)}
    if names & (ANGLE_UNITS | TURN_RATE_UNITS):
        if not q.check("1/[time]"):
            raise UnitError(f"expected a shaft speed such as '2000 rpm', found {text!r}")
        return _as_finite(float(q.to("revolution/second").magnitude), text)
    return to_si(text, "frequency")
