"""Units at the edge: strings such as ``"230 bar"`` become SI floats, once, at load time.

A quantity is a number (optionally with an exponent) and a unit: ``"125 L/min"``,
``"80 cm3/rev"``, ``"9.81 m/s^2"``, ``"12 kg m2"``, ``"40:1"``, ``"95 %"``. Nothing else is
evaluated: no arithmetic (``"9**9**9 s"`` is refused, it would never finish), no decimal comma
(``"7,5 s"`` is refused with a hint, it would read as 75 s), no unit without a number.

Unit names come from the table below, which carries the angle as its own dimension: a radian
is not "dimensionless" here, so ``cm3/rev`` and ``rpm`` cannot pick up a silent 2π. Names the
table does not know (``psi``, ``gal``, ``hp``, ``in``) are looked up in pint, and the tests
check every entry of the table against pint.

Bare numbers (YAML numbers, not strings) are taken as SI. Reports convert back to the units
engineers read (:data:`DISPLAY`).
"""

from __future__ import annotations

import math
import numbers
import re
from dataclasses import dataclass
from functools import cache
from typing import Any

from hydrotraj.text import shown

# Dimensions: exponents of (length, mass, time, angle).
Dims = tuple[int, int, int, int]
LENGTH, MASS, TIME, ANGLE = (1, 0, 0, 0), (0, 1, 0, 0), (0, 0, 1, 0), (0, 0, 0, 1)
NONE: Dims = (0, 0, 0, 0)

# What each physical kind is, with an example shown in errors.
KINDS: dict[str, tuple[Dims, str]] = {
    "length": (LENGTH, "1.2 m"),
    "mass": (MASS, "800 kg"),
    "time": (TIME, "6 s"),
    "frequency": ((0, 0, -1, 0), "200 Hz"),
    "pressure": ((-1, 1, -2, 0), "230 bar"),
    "flow": ((3, 0, -1, 0), "125 L/min"),
    "power": ((2, 1, -3, 0), "45 kW"),
    "force": ((1, 1, -2, 0), "20 kN"),
    "inertia": ((2, 1, 0, 0), "12 kg m2"),
    "acceleration": ((1, 0, -2, 0), "9.81 m/s^2"),
    "volume": ((3, 0, 0, 0), "80 cm3"),
    "speed": ((1, 0, -1, 0), "0.2 m/s"),
    "angular_speed": ((0, 0, -1, 1), "30 deg/s"),
    "angular_acceleration": ((0, 0, -2, 1), "20 deg/s^2"),
}

EXAMPLES: dict[str, str] = {
    **{kind: example for kind, (_, example) in KINDS.items()},
    "angle": "45 deg",
    "displacement": "80 cm3/rev",
    "turn_rate": "2000 rpm",
    "dimensionless": "0.95",
}

SI_UNITS: dict[str, str] = {
    "length": "m",
    "mass": "kg",
    "time": "s",
    "frequency": "Hz",
    "pressure": "Pa",
    "flow": "m3/s",
    "power": "W",
    "force": "N",
    "inertia": "kg m2",
    "acceleration": "m/s^2",
    "volume": "m3",
    "speed": "m/s",
    "angular_speed": "rad/s",
    "angular_acceleration": "rad/s^2",
    "angle": "rad",
    "displacement": "m3/rev",
    "turn_rate": "rev/s",
}
"""The unit a bare number of each kind is in (what :func:`to_si` returns)."""

_NOUNS = {
    "dimensionless": "plain number",
    "turn_rate": "shaft speed",
    "displacement": "displacement per revolution",
}

# Display units for reports: SI value * factor = displayed value.
DISPLAY: dict[str, tuple[str, float]] = {
    "pressure": ("bar", 1e-5),
    "flow": ("L/min", 6e4),
    "force": ("kN", 1e-3),
    "torque": ("kN·m", 1e-3),
    "power": ("kW", 1e-3),
    "angle": ("deg", 180.0 / math.pi),
    "angular_speed": ("deg/s", 180.0 / math.pi),
    "angular_acceleration": ("deg/s²", 180.0 / math.pi),
    "acceleration": ("m/s²", 1.0),
    "speed": ("m/s", 1.0),
    "length": ("m", 1.0),
    "time": ("s", 1.0),
}

TURN = 2.0 * math.pi

# name -> (SI factor, dimensions); angles in radians. Prefixed forms come from PREFIXED.
UNITS: dict[str, tuple[float, Dims]] = {
    "m": (1.0, LENGTH),
    "g": (1e-3, MASS),
    "t": (1e3, MASS),
    "s": (1.0, TIME),
    "min": (60.0, TIME),
    "h": (3600.0, TIME),
    "Hz": (1.0, (0, 0, -1, 0)),
    "N": (1.0, (1, 1, -2, 0)),
    "Pa": (1.0, (-1, 1, -2, 0)),
    "bar": (1e5, (-1, 1, -2, 0)),
    "W": (1.0, (2, 1, -3, 0)),
    "J": (1.0, (2, 1, -2, 0)),
    "L": (1e-3, (3, 0, 0, 0)),
    "l": (1e-3, (3, 0, 0, 0)),
    "rad": (1.0, ANGLE),
    "deg": (math.pi / 180.0, ANGLE),
    "°": (math.pi / 180.0, ANGLE),
    "degree": (math.pi / 180.0, ANGLE),
    "degrees": (math.pi / 180.0, ANGLE),
    "arcmin": (math.pi / 10800.0, ANGLE),
    "arcsec": (math.pi / 648000.0, ANGLE),
    "rev": (TURN, ANGLE),
    "revolution": (TURN, ANGLE),
    "turn": (TURN, ANGLE),
    "rpm": (TURN / 60.0, (0, 0, -1, 1)),
    "rps": (TURN, (0, 0, -1, 1)),
    "gpm": (3.785411784e-3 / 60.0, (3, 0, -1, 0)),
    "%": (0.01, NONE),
    "percent": (0.01, NONE),
}
PREFIXES = {"µ": -6, "u": -6, "m": -3, "c": -2, "d": -1, "k": 3, "M": 6, "G": 9}
"""SI prefixes as powers of ten, kept apart so 'cm3' is exactly 1e-6 m³."""
PREFIXED = ("m", "g", "s", "N", "Pa", "bar", "W", "J", "L", "l", "Hz", "rad", "rpm")
"""Units that take an SI prefix (mm, kN, MPa, kW, mL, krpm, mrad)."""
MAX_QUANTITY_CHARS = 80
"""A quantity string longer than this is a mistake, and is not parsed."""
MAX_UNIT_NAME_CHARS = 24


class UnitError(ValueError):
    """A value that is not a number or quantity of the expected kind."""


def kind_example(kind: str) -> str:
    """What a value of ``kind`` looks like, for messages: "a length such as '1.2 m'"."""
    noun = _NOUNS.get(kind, kind.replace("_", " "))
    article = "an" if noun[0] in "aeiou" else "a"
    return f"{article} {noun} such as '{EXAMPLES[kind]}'"


_NUMBER = r"[+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?"
_QUANTITY = re.compile(rf"(?P<number>{_NUMBER}|[+-]?(?:nan|inf|infinity))\s*(?P<unit>.*)", re.I)
_RATIO = re.compile(rf"({_NUMBER})\s*:\s*({_NUMBER})")
_TERM = re.compile(r"(?P<name>[A-Za-zµ°%]+?)(?:(?:\^|\*\*)?(?P<power>-?\d|[²³]))?")
_SEPARATOR = re.compile(r"[\s*·]+|(?<=[A-Za-zµ\d²³])\.(?=[A-Za-zµ])")
"""Between unit terms: spaces, '*', '·', or a '.' between two names (``kg.m2``, ``N.m``)."""
_SUPERSCRIPT = {"²": 2, "³": 3}


def _unit_name(name: str, text: str) -> tuple[float, Dims, int]:
    """Factor, dimensions and decimal exponent of its prefix of one unit name: from the
    table, a prefixed table unit, or pint."""
    if len(name) > MAX_UNIT_NAME_CHARS:
        raise UnitError(f"unknown unit {shown(name)} in {shown(text)}")
    if name in UNITS:
        return (*UNITS[name], 0)
    if len(name) > 1 and name[0] in PREFIXES and name[1:] in PREFIXED:
        return (*UNITS[name[1:]], PREFIXES[name[0]])
    return (*_pint_unit(name, text), 0)


@cache
def _pint_registry() -> Any:
    import pint  # only for unit names the table does not know

    # pint can cache its parsed definitions on disk: 0.15 s -> 0.02 s.
    try:
        return pint.UnitRegistry(cache_folder=":auto:")
    except OSError:  # no writable cache folder: parse the definitions every time
        return pint.UnitRegistry()


def _pint_unit(name: str, text: str) -> tuple[float, Dims]:
    registry = _pint_registry()
    try:
        unit = registry.parse_units(name)
    except Exception:  # pint raises several kinds; all mean "no such unit"
        raise UnitError(f"unknown unit '{name}' in {shown(text)}") from None
    base = registry.Quantity(1.0, unit).to_base_units()
    dimensionality = base.dimensionality
    if any(key not in ("[length]", "[mass]", "[time]") for key in dimensionality):
        raise UnitError(f"unit '{name}' in {shown(text)} is not one of length, mass and time")
    if any(base_name in ("radian", "revolution", "turn") for base_name in str(base.units).split()):
        raise UnitError(f"unit '{name}' in {shown(text)} hides an angle; use rad, deg or rev")
    dims = (*(int(dimensionality.get(k, 0)) for k in ("[length]", "[mass]", "[time]")), 0)
    return float(base.magnitude), dims  # type: ignore[return-value]


def _parse_unit(unit: str, text: str) -> tuple[float, Dims]:
    """Factor to SI and dimensions of a unit expression: terms joined by spaces, '*' or '·',
    with at most one '/' (everything after it divides)."""
    factor, exponent, dims = 1.0, 0, [0, 0, 0, 0]
    if unit.count("/") > 1:
        raise UnitError(f"{shown(text)} has more than one '/' in its unit; write e.g. 'm/s^2'")
    for side, part in enumerate(unit.split("/")):
        terms = [t for t in _SEPARATOR.split(part.replace("**", "^")) if t]
        if side == 0 and terms in ([], ["1"]) and "/" in unit:
            continue  # '1/min', '/s': a numerator of one
        if not terms:
            raise UnitError(f"expected a unit on both sides of '/' in {shown(text)}")
        for term in terms:
            match = _TERM.fullmatch(term)
            if match is None:
                raise UnitError(f"cannot read the unit {shown(term)} in {shown(text)}")
            power_text = match.group("power") or "1"
            power = _SUPERSCRIPT.get(power_text) or int(power_text)
            name_factor, name_dims, name_exponent = _unit_name(match.group("name"), text)
            sign = -1 if side else 1
            factor *= name_factor ** (power * sign)
            exponent += name_exponent * power * sign
            for i in range(4):
                dims[i] += name_dims[i] * power * sign
    return factor * 10.0**exponent, tuple(dims)  # type: ignore[return-value]


def parse_quantity(text: str, example: str = "1.2 m") -> tuple[float, Dims, bool]:
    """``"125 L/min"`` -> (SI magnitude, dimensions, whether a unit was written); angles in
    rad. Refuses anything else."""
    if len(text) > MAX_QUANTITY_CHARS:
        raise UnitError(f"expected a number and a unit such as '{example}', found {shown(text)}")
    text = text.strip().replace("\u03bc", "µ")  # Greek mu, as written for micro
    if "," in text:
        hint = text.replace(",", ".", 1) if text.count(",") == 1 else None
        raise UnitError(
            f"found a comma in {shown(text)}; use a decimal point"
            + (f": {shown(hint)}" if hint else " and no thousands separator")
        )
    match = _QUANTITY.fullmatch(text)
    if match is None:
        raise UnitError(f"expected a number and a unit such as '{example}', found {shown(text)}")
    try:
        number = float(match.group("number"))
    except OverflowError:  # pragma: no cover - float() returns inf rather than raising
        number = math.inf
    if not math.isfinite(number):
        raise UnitError(f"expected a finite number, found {shown(text)}")
    unit = match.group("unit")
    if not unit:
        return number, NONE, False
    if not re.match(r"[A-Za-zµ°%]|1?/", unit):  # an operator or a second number: no arithmetic
        raise UnitError(f"expected a number and a unit such as '{example}', found {shown(text)}")
    factor, dims = _parse_unit(unit, text)
    value = number * factor
    if not math.isfinite(value):
        raise UnitError(f"expected a finite number, found {shown(text)}")
    return value, dims, True


def _as_finite(value: float, original: Any) -> float:
    if not math.isfinite(value):
        raise UnitError(f"expected a finite number, found {shown(original)}")
    return float(value)


def _unit_of(example: str) -> str:
    return example.split(" ", 1)[1] if " " in example else ""


def _no_unit_message(value: Any, kind: str, unit: str) -> str:
    """Say which unit to write, and what the number would be read as SI (as files written
    before units were required meant it), so that a suggestion is never taken literally to
    turn 0.1 m into 0.1 mm."""
    number = value.strip() if isinstance(value, str) else value
    si = SI_UNITS[kind]
    text = f"{shown(number)} has no unit; write e.g. '{number} {unit}'"
    if unit != si:
        converted = f"{float(number) / to_si(f'1 {unit}', kind):.6g}"
        text += f", or '{number} {si}' (= '{converted} {unit}') if it was meant in SI units"
    return text


def to_si(value: Any, kind: str, *, unit_required: bool = False, unit: str = "") -> float:
    """Convert a YAML scalar to an SI float of the given kind.

    ``kind`` is one of :data:`KINDS`, ``"angle"`` (result in rad), ``"displacement"``
    (volume per revolution, result in m³/rev), ``"turn_rate"`` (a shaft speed, result in
    rev/s) or ``"dimensionless"``. Bare numbers are SI already (rad for angles, m³/rev for
    displacements, rev/s for shaft speeds).

    With ``unit_required`` (the files), a dimensional quantity must carry its unit: a bare
    number other than 0 is refused with a suggestion (``unit``, else the kind's usual one):
    ``bore: 100`` would be a 100 m bore.
    """
    if unit_required and kind != "dimensionless" and _is_bare_number(value):
        raise UnitError(_no_unit_message(value, kind, unit or _unit_of(EXAMPLES[kind])))
    if isinstance(value, bool):
        raise UnitError(f"expected a number, found {value!r}")
    if isinstance(value, numbers.Real):  # int, float and numpy's numbers
        try:
            return _as_finite(float(value), value)
        except OverflowError:
            raise UnitError(f"expected a finite number, found {shown(value)}") from None
    if not isinstance(value, str):
        raise UnitError(f"expected a number or a quantity string, found {shown(value)}")
    if kind == "dimensionless":
        ratio = _RATIO.fullmatch(value.strip())
        if ratio:
            num, den = float(ratio.group(1)), float(ratio.group(2))
            if den == 0:
                raise UnitError(f"expected a ratio such as '40:1', found {shown(value)}")
            return _as_finite(num / den, value)
    magnitude, dims, has_unit = parse_quantity(value, EXAMPLES[kind])
    if not has_unit:
        return magnitude  # a number written as a string: SI, like a bare number
    if kind == "displacement":
        # A volume per revolution; a bare volume is taken per revolution.
        if dims == (3, 0, 0, -1):
            return magnitude * TURN
        expected = [(3, 0, 0, 0)]
    elif kind == "turn_rate":
        # A shaft speed in rev/s; a bare 1/time (Hz) means rev/s.
        if dims == (0, 0, -1, 1):
            return magnitude / TURN
        expected = [(0, 0, -1, 0)]
    elif kind == "angle":
        expected = [ANGLE]
    elif kind == "dimensionless":
        expected = [NONE]  # '95 %'
    else:
        expected = [KINDS[kind][0]]
    if dims not in expected:
        raise UnitError(f"expected {kind_example(kind)}, found {shown(value)}")
    return magnitude


@dataclass(frozen=True)
class Bounds:
    """The physically sensible values of a quantity: [low, high] in SI, shown in ``unit``.

    Every quantity a file gives is bounded (a bore between 1 mm and 2 m, a pressure up to
    2 000 bar, lengths within 1 km): what lies outside is a mistake (a missing unit, a slip of
    the exponent) and could only overflow the physics.
    """

    low: float
    high: float
    unit: str = ""
    """The display unit the bounds are written in (``"mm"``, ``"bar"``); "" for numbers."""
    kind: str = "dimensionless"
    """The unit kind (:func:`to_si`), which says how ``unit`` converts."""

    def contains(self, value: float) -> bool:
        return self.low <= value <= self.high

    def show(self, value_si: float) -> str:
        """An SI value in the bounds' unit: ``"100 mm"``."""
        factor = to_si(f"1 {self.unit}", self.kind) if self.unit else 1.0
        number = f"{value_si / factor:,.10g}".replace(",", " ")
        return f"{number} {self.unit}".strip()

    def text(self) -> str:
        """``"between 1 mm and 2 000 mm"``."""
        return f"between {self.show(self.low)} and {self.show(self.high)}"


def _is_bare_number(value: Any) -> bool:
    """A number without a unit (0 needs none: it is 0 in every unit)."""
    if isinstance(value, bool):
        return False
    if isinstance(value, str):
        try:
            value = float(value)
        except ValueError:
            return False
    # Not finite (or too large for a float): refused as such, not for its unit.
    if isinstance(value, int) and not isinstance(value, bool):
        return value != 0 and abs(value) < 2**1023
    return isinstance(value, numbers.Real) and math.isfinite(value) and value != 0


def bounded_si(value: Any, kind: str, bounds: Bounds, unit_required: bool = False) -> float:
    """:func:`to_si`, then the value must lie within ``bounds`` (UnitError otherwise)."""
    number = to_si(value, kind, unit_required=unit_required, unit=bounds.unit)
    if not bounds.contains(number):
        raise UnitError(f"expected {kind_example(kind)} {bounds.text()}, found {shown(value)}")
    return number


def display(kind: str, value_si: float) -> str:
    """``"230.0 bar"``: an SI value in the display unit of its kind (:data:`DISPLAY`)."""
    unit, factor = DISPLAY[kind]
    if not math.isfinite(value_si):
        return "unbounded" if value_si > 0 else "undefined"
    return f"{value_si * factor:,.1f} {unit}"


WRITTEN = {
    "mm": (1e3, 1),
    "bar": (1e-5, 1),
    "L/min": (6e4, 1),
    "kW": (1e-3, 1),
    "cm3/rev": (1e6, 2),
}
"""How a value a file gives is written by hydrotraj (a proposed size): per display unit, the
factor from SI and the decimals."""


def written(value_si: float, unit: str, up: bool = True) -> str:
    """A value as a file gives it (``"125.3 mm"``) in ``unit`` (one of :data:`WRITTEN`),
    rounded up (or to nearest) to the unit's decimals: a size rounded up still suffices."""
    factor, decimals = WRITTEN[unit]
    scaled = value_si * factor * 10**decimals
    number = (math.ceil(scaled - 1e-9) if up else round(scaled)) / 10**decimals
    return f"{number:.{decimals}f} {unit}"


def joint_value(kind: str, value: float) -> str:
    """A joint position as engineers read it: degrees for revolute, metres for prismatic."""
    if not math.isfinite(value):
        return "none"
    return f"{math.degrees(value):.1f}°" if kind == "revolute" else f"{value:.3f} m"
