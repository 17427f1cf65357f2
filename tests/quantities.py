"""SI numbers written as the quantity strings machine and task files require: ``m(0.5)``.

A file refuses a bare number where a dimension is expected (``bore: 0.1`` may mean 0.1 m or a
slip for 0.1 mm). Tests that build machine and task data from SI numbers write each as its
``repr`` and the SI unit of its kind, which reads back as exactly the same float (checked
here): their numbers stay what they were, bit for bit.

    import quantities as u
    {"a": u.m(1.0), "alpha": u.rad(math.pi / 2), "body": {"mass": u.kg(3.0), "box": u.m(box)}}
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import overload

from hydrotraj.units import to_si

SI_UNITS: dict[str, str] = {
    "length": "m",
    "mass": "kg",
    "time": "s",
    "frequency": "Hz",
    "pressure": "Pa",
    "flow": "m^3/s",
    "power": "W",
    "force": "N",
    "inertia": "kg m2",
    "acceleration": "m/s^2",
    "volume": "m3",
    "angle": "rad",
    # A bare volume is a volume per revolution, and a bare 1/time is revolutions per second:
    # both exact, where 'm3/rev' and 'rev/s' would multiply and divide by 2π.
    "displacement": "m3",
    "turn_rate": "Hz",
}
"""The unit each kind of :func:`hydrotraj.units.to_si` is SI in, as a file writes it."""


def quantity(value: float, kind: str) -> str:
    """``quantity(0.1, "length")`` -> ``'0.1 m'``: an SI number with its unit, exactly."""
    if isinstance(value, bool | str):
        raise TypeError(f"expected an SI number, found {value!r}")
    number = float(value)
    text = f"{number!r} {SI_UNITS[kind]}"
    assert to_si(text, kind) == number, f"{text!r} does not read back as {number!r}"
    return text


class Unit:
    """Writes SI numbers of one kind with their unit: one number, or each of a sequence."""

    def __init__(self, kind: str) -> None:
        self.kind = kind

    @overload
    def __call__(self, value: float) -> str: ...

    @overload
    def __call__(self, value: Iterable[float]) -> list[str]: ...

    def __call__(self, value: float | Iterable[float]) -> str | list[str]:
        if isinstance(value, Iterable) and not isinstance(value, str):
            return [quantity(v, self.kind) for v in value]
        return quantity(value, self.kind)


# Other kinds: quantity(value, kind).
m = Unit("length")
kg = Unit("mass")
rad = Unit("angle")
kg_m2 = Unit("inertia")
m_s2 = Unit("acceleration")
