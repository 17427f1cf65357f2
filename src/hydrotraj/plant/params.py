"""Flat parameters: every number a study may change, SI-valued, frozen and picklable.

A :class:`Params` holds, per actuator, its size (bore, rod, stroke, efficiencies, relief,
count; or a motor's displacement and gear), per pump its capacity, and the carried load. It
holds no structure (which joint a cylinder drives, which pump feeds it: that is the plant's)
and nothing derived: an actuator without its own relief pressure takes its pump's at
evaluation, so raising a pump's relief raises theirs.

:meth:`Params.replace` takes the dotted paths users write in files
(``actuators.lift_cylinder.bore``, ``pumps.main_pump.max_flow``, ``load.mass``) and a value
(a number in SI units, or a string with its unit: ``"125 mm"``), validates it as the file
loader does, and returns new parameters.

The field catalogue below (kind, bounds, meaning) is the one the file schema is built from,
so a bound is written once.
"""

from __future__ import annotations

import contextlib
import dataclasses
import difflib
import math
import numbers
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from hydrotraj.errors import DomainError
from hydrotraj.plant.obstacles import Obstacle
from hydrotraj.text import shown
from hydrotraj.units import Bounds, UnitError, bounded_si, kind_example


class ParameterError(DomainError):
    """A parameter value that is not acceptable; ``field`` is its dotted path."""


@dataclass(frozen=True)
class ParamField:
    """One number a file gives and a study may vary.

    Attributes:
        name: the field's name in the files (``bore``).
        attribute: the SI attribute it is stored in (``bore_m``).
        kind: the unit kind (see :func:`hydrotraj.units.to_si`), or ``"count"`` for a whole
            number.
        bounds: the physically sensible values (SI), with the unit they are shown in.
        optional: None is allowed, meaning ``none_means``.
        description: one line for the file-format reference.
    """

    name: str
    attribute: str
    kind: str
    bounds: Bounds
    optional: bool = False
    none_means: str = ""
    description: str = ""

    def parse(self, value: Any, path: str) -> Any:
        """The SI value of ``value`` (number or unit string), or raise :class:`ParameterError`."""
        if value is None:
            if self.optional:
                return None
            raise ParameterError(path, f"a value is required ({self.expected()})")
        if self.kind == "count":
            if not _acceptable(self, value):
                raise ParameterError(path, f"expected {self.expected()}, found {shown(value)}")
            return int(value)
        try:
            return bounded_si(value, self.kind, self.bounds)
        except UnitError as err:
            raise ParameterError(path, str(err)) from None

    def expected(self) -> str:
        what = "a whole number" if self.kind == "count" else kind_example(self.kind)
        return f"{what} {self.bounds.text()}"


def _fields(*fields: ParamField) -> dict[str, ParamField]:
    return {f.name: f for f in fields}


# The bounds, written once: physically sensible values of each quantity (SI).
BORE = Bounds(1e-3, 2.0, "mm", "length")
CYLINDER_LENGTH = Bounds(1e-3, 50.0, "m", "length")
PRESSURE = Bounds(1e5, 2e8, "bar", "pressure")
"""Relief pressures: 1 bar to 2 000 bar."""
LOW_PRESSURE = Bounds(0.0, 2e8, "bar", "pressure")
"""Return pressure, load-sensing margin: 0 to 2 000 bar."""
EFFICIENCY = Bounds(0.01, 1.0)
COUNT = Bounds(1, 16)
DISPLACEMENT = Bounds(1e-7, 0.1, "cm3/rev", "displacement")
"""0.1 cm³ to 100 L per revolution."""
GEAR_RATIO = Bounds(1e-3, 1e4)
FLOW = Bounds(0.01 / 6e4, 1e5 / 6e4, "L/min", "flow")
"""0.01 L/min to 100 000 L/min."""
SHAFT_SPEED = Bounds(0.01, 200.0, "rpm", "turn_rate")
"""0.6 rpm to 12 000 rpm (rev/s inside)."""
POWER = Bounds(1.0, 1e8, "kW", "power")
MASS = Bounds(1e-9, 1e6, "kg", "mass")
"""Up to 1 000 t; near zero for a link that only carries a frame."""
LENGTH = Bounds(-1000.0, 1000.0, "m", "length")
"""Positions and offsets: within 1 km."""
BOX_EDGE = Bounds(1e-4, 1000.0, "m", "length")
INERTIA = Bounds(-1e9, 1e9, "kg m2", "inertia")

CYLINDER_FIELDS = _fields(
    ParamField("bore", "bore_m", "length", BORE, description="piston diameter"),
    ParamField("rod", "rod_m", "length", BORE, description="rod diameter"),
    ParamField(
        "closed_length", "closed_length_m", "length", CYLINDER_LENGTH,
        description="pin-to-pin length fully retracted",
    ),
    ParamField(
        "stroke", "stroke_m", "length", CYLINDER_LENGTH,
        description="stroke; shorter than the closed length, which holds the stroke plus the "
        "rod guide, the piston and both ends",
    ),
    ParamField("eta_m", "eta_m", "dimensionless", EFFICIENCY, description="force efficiency"),
    ParamField("eta_v", "eta_v", "dimensionless", EFFICIENCY, description="flow efficiency"),
    ParamField(
        "relief_pressure", "p_relief_pa", "pressure", PRESSURE, optional=True,
        none_means="its pump's relief pressure", description="largest pressure on either side",
    ),
    ParamField(
        "return_pressure", "p_return_pa", "pressure", LOW_PRESSURE,
        description="pressure on the side that is not loaded",
    ),
    ParamField("count", "count", "count", COUNT, description="identical cylinders in parallel"),
)  # fmt: skip

MOTOR_FIELDS = _fields(
    ParamField(
        "displacement", "displacement_m3", "displacement", DISPLACEMENT,
        description="volume per motor revolution",
    ),
    ParamField(
        "gear_ratio", "gear_ratio", "dimensionless", GEAR_RATIO,
        description="motor turns per joint turn",
    ),
    ParamField("eta_m", "eta_m", "dimensionless", EFFICIENCY, description="torque efficiency"),
    ParamField("eta_v", "eta_v", "dimensionless", EFFICIENCY, description="flow efficiency"),
    ParamField(
        "relief_pressure", "p_relief_pa", "pressure", PRESSURE, optional=True,
        none_means="its pump's relief pressure", description="largest pressure difference",
    ),
    ParamField("count", "count", "count", COUNT, description="identical motors on one gear"),
)  # fmt: skip

PUMP_FIELDS = _fields(
    ParamField(
        "max_flow", "max_flow_m3s", "flow", FLOW, optional=True,
        none_means="displacement × speed × eta_v", description="largest delivered flow",
    ),
    ParamField(
        "displacement", "displacement_m3", "displacement", DISPLACEMENT, optional=True,
        description="volume per pump revolution",
    ),
    ParamField(
        "speed", "speed_rps", "turn_rate", SHAFT_SPEED, optional=True, description="shaft speed"
    ),
    ParamField("eta_v", "eta_v", "dimensionless", EFFICIENCY, description="flow efficiency"),
    ParamField(
        "relief_pressure", "p_relief_pa", "pressure", PRESSURE, description="relief pressure"
    ),
    ParamField(
        "max_power", "max_power_w", "power", POWER, optional=True, none_means="unlimited",
        description="largest input (shaft) power",
    ),
    ParamField(
        "eta_total", "eta_total", "dimensionless", EFFICIENCY,
        description="hydraulic power / shaft power",
    ),
    ParamField(
        "load_sensing_margin", "margin_pa", "pressure", LOW_PRESSURE,
        description="pump pressure above the highest actuator pressure (load sensing: the "
        "highest moving inlet pressure; typically 15-25 bar)",
    ),
)  # fmt: skip

STANDBY_PRESSURE = Bounds(0.0, 1e8, "bar", "pressure")
"""A load-sensing pump's standby pressure: 0 to 1 000 bar."""
PILOT_RATIO = Bounds(0.5, 100.0)
"""A counterbalance valve's pilot ratio (pilot area / load area)."""

LOAD_SENSING_FIELDS = PUMP_FIELDS | _fields(
    ParamField(
        "standby_pressure", "standby_pa", "pressure", STANDBY_PRESSURE,
        description="pump pressure when no section moves (typically 20-30 bar)",
    ),
)  # fmt: skip

SECTION_FIELDS = _fields(
    ParamField(
        "metering_pressure_drop", "metering_pa", "pressure", LOW_PRESSURE,
        description="pressure drop across the section's metering edge (typically 5-15 bar)",
    ),
)  # fmt: skip

COUNTERBALANCE_FIELDS = _fields(
    ParamField(
        "pilot_ratio", "pilot_ratio", "dimensionless", PILOT_RATIO,
        description="pilot area over load area (typically 3-10, booms 3-4.5)",
    ),
    ParamField(
        "setting", "setting_pa", "pressure", PRESSURE,
        description="cracking pressure without pilot (typically 1.3x the highest holding "
        "pressure)",
    ),
)  # fmt: skip

LOAD_FIELDS = _fields(
    ParamField("mass", "mass_kg", "mass", MASS, description="mass"),
    ParamField(
        "com", "com_m", "length", LENGTH, description="centre of mass in the load link's frame"
    ),
    ParamField(
        "box",
        "box_m",
        "length",
        BOX_EDGE,
        optional=True,
        none_means="the inertia given",
        description="edges of a solid box",
    ),
)
INERTIA_FIELDS = ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")
"""The six components of an inertia tensor about the centre of mass (kg·m²)."""


def check_inertia(inertia: np.ndarray) -> None:
    """Raise ValueError unless (3, 3) ``inertia`` is a physically possible rigid-body tensor."""
    if not np.all(np.isfinite(inertia)):
        raise ValueError("inertia must be finite")
    principal = np.linalg.eigvalsh(inertia)
    scale = max(float(np.max(np.abs(principal))), 1e-300)
    if principal[0] <= 1e-12 * scale:
        raise ValueError(
            f"inertia tensor must be positive definite (principal moments {principal.tolist()})"
        )
    i1, i2, i3 = principal
    if i1 + i2 < i3 * (1 - 1e-9):
        raise ValueError(
            "inertia violates the triangle inequality I1 + I2 >= I3 "
            f"(principal moments {principal.tolist()})"
        )


def box_inertia(mass_kg: float, box_m: tuple[float, float, float]) -> np.ndarray:
    """(3, 3) inertia of a solid box of edges a, b, c (m) along x, y, z about its centre."""
    a, b, c = box_m
    return (mass_kg / 12.0) * np.diag([b * b + c * c, a * a + c * c, a * a + b * b])


def inertia_matrix(components: tuple[float, ...]) -> np.ndarray:
    """(3, 3) symmetric tensor from (ixx, iyy, izz, ixy, ixz, iyz) in kg·m²."""
    ixx, iyy, izz, ixy, ixz, iyz = components
    return np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]], dtype=float)


def _acceptable(spec: ParamField, value: Any) -> bool:
    """A value of the field's type, finite, within its bounds."""
    if spec.kind == "count":
        return (
            isinstance(value, numbers.Integral)
            and not isinstance(value, bool)
            and (spec.bounds.contains(int(value)))
        )
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        return False
    return math.isfinite(float(value)) and spec.bounds.contains(float(value))


def _acceptable_inertia(value: Any) -> bool:
    return (
        isinstance(value, numbers.Real)
        and not isinstance(value, bool)
        and math.isfinite(float(value))
        and INERTIA.contains(float(value))
    )


class _Component:
    """What every component's parameters share: a name, fields, and replacing one of them."""

    FIELDS: ClassVar[dict[str, ParamField]]
    name: str

    def problems(self) -> Iterator[tuple[str, str]]:
        """(field, problem) for every field out of its bounds, then every rule across fields.

        The bounds are checked again here, not only where a value is parsed, so parameters
        made another way (``dataclasses.replace``, the constructor) are refused as well.
        """
        for name, spec in self.FIELDS.items():
            value = getattr(self, spec.attribute)
            if value is None and spec.optional:
                continue
            vector = isinstance(value, tuple)
            for v in value if vector else (value,):
                if not _acceptable(spec, v):
                    yield name, f"expected {spec.expected()}, found {shown(value)}"
                    break
        yield from self.rules()

    def rules(self) -> Iterator[tuple[str, str]]:
        """(field, problem) for every rule across this component's fields that fails."""
        return iter(())

    def value(self, field: str) -> Any:
        return getattr(self, self.FIELDS[field].attribute)

    def replaced(self, field: str, value: Any, path: str) -> Any:
        spec = self.FIELDS[field]
        return dataclasses.replace(self, **{spec.attribute: spec.parse(value, path)})


@dataclass(frozen=True)
class CylinderParams(_Component):
    """A hydraulic cylinder's size (SI). ``count`` identical cylinders work in parallel.

    ``p_relief_pa`` None: the relief pressure of the pump that feeds it.
    """

    FIELDS: ClassVar[dict[str, ParamField]] = CYLINDER_FIELDS
    name: str
    bore_m: float
    rod_m: float
    closed_length_m: float
    stroke_m: float
    eta_m: float = 1.0
    eta_v: float = 1.0
    p_relief_pa: float | None = None
    p_return_pa: float = 0.0
    count: int = 1

    @property
    def piston_area_m2(self) -> float:
        return math.pi * self.bore_m**2 / 4.0

    @property
    def annulus_area_m2(self) -> float:
        return math.pi * (self.bore_m**2 - self.rod_m**2) / 4.0

    def rules(self) -> Iterator[tuple[str, str]]:
        if not self.rod_m < self.bore_m:
            yield "rod", f"rod ({self.rod_m} m) must be smaller than bore ({self.bore_m} m)"
        if not self.stroke_m < self.closed_length_m:
            # The closed (pin-to-pin) length holds the stroke plus the rod guide, the piston
            # and both ends: a stroke as long is a slip (closed length and stroke swapped, an
            # extended length given as closed).
            problem = (
                f"stroke ({self.stroke_m:g} m) must be shorter than the closed length "
                f"({self.closed_length_m:g} m): a cylinder's closed pin-to-pin length holds "
                "the stroke plus the rod guide, the piston and both ends"
            )
            yield "stroke", problem


@dataclass(frozen=True)
class MotorParams(_Component):
    """A hydraulic motor with a gear (SI): displacement per motor revolution, ratio i."""

    FIELDS: ClassVar[dict[str, ParamField]] = MOTOR_FIELDS
    name: str
    displacement_m3: float
    gear_ratio: float
    eta_m: float = 1.0
    eta_v: float = 1.0
    p_relief_pa: float | None = None
    count: int = 1

    @property
    def torque_per_pa(self) -> float:
        """Joint torque per pascal of pressure difference (N·m/Pa), all motors, after losses."""
        return self.count * self.displacement_m3 / (2.0 * math.pi) * self.gear_ratio * self.eta_m


ActuatorParams = CylinderParams | MotorParams


@dataclass(frozen=True)
class PumpParams(_Component):
    """A pump's capacity (SI): ``max_flow_m3s``, or displacement × speed × eta_v.

    The parameters of the circuit type ``type`` (``ideal``: see
    :mod:`hydrotraj.physics.circuits`)."""

    FIELDS: ClassVar[dict[str, ParamField]] = PUMP_FIELDS
    type: ClassVar[str] = "ideal"
    """The circuit type these parameters are for."""
    name: str
    p_relief_pa: float
    max_flow_m3s: float | None = None
    displacement_m3: float | None = None
    speed_rps: float | None = None
    eta_v: float = 1.0
    max_power_w: float | None = None
    eta_total: float = 1.0
    margin_pa: float = 0.0

    @property
    def capacity_flow_m3s(self) -> float:
        """Largest delivered flow in m³/s."""
        if self.max_flow_m3s is not None:
            return self.max_flow_m3s
        assert self.displacement_m3 is not None and self.speed_rps is not None
        return self.displacement_m3 * self.speed_rps * self.eta_v

    @property
    def power_limit_w(self) -> float:
        """Largest input power in W; inf when not limited."""
        return math.inf if self.max_power_w is None else self.max_power_w

    def rules(self) -> Iterator[tuple[str, str]]:
        by_speed = self.displacement_m3 is not None and self.speed_rps is not None
        partly = (self.displacement_m3 is None) != (self.speed_rps is None)
        if (self.max_flow_m3s is not None) == by_speed or partly:
            yield "max_flow", "give either 'max_flow' or both 'displacement' and 'speed', not both"

    def entry(self, field: str) -> ParamField:
        """The catalogue entry of a field (``max_flow``)."""
        return self.FIELDS[field]

    def has(self, field: str) -> bool:
        """True if ``field`` is one of this pump's fields."""
        return field in self.FIELDS

    def fields(self) -> list[str]:
        """Every field :meth:`replaced` takes, in order."""
        return list(self.FIELDS)

    def replaced(self, field: str, value: Any, path: str) -> PumpParams:
        new = super().replaced(field, value, path)
        # A pump is sized one way or the other: a new maximum flow replaces displacement ×
        # speed, and a displacement or a speed replaces the maximum flow (give both, with
        # Params.replace_many, to switch a pump that had a maximum flow).
        if field == "max_flow" and new.max_flow_m3s is not None:
            return dataclasses.replace(new, displacement_m3=None, speed_rps=None)
        if field in ("displacement", "speed") and value is not None:
            return dataclasses.replace(new, max_flow_m3s=None)
        return new


@dataclass(frozen=True)
class CounterbalanceParams(_Component):
    """A counterbalance (overcentre) valve on one side of a cylinder (SI).

    It holds that side's chamber closed and opens when p_side + pilot_ratio · p_other =
    setting: lowering a load through it needs an inlet pressure that the setting and the
    pilot ratio set (see :mod:`hydrotraj.physics.circuits.load_sensing`).

    Attributes:
        side: ``"piston"`` or ``"rod"``: the chamber it holds.
    """

    FIELDS: ClassVar[dict[str, ParamField]] = COUNTERBALANCE_FIELDS
    side: str
    pilot_ratio: float
    setting_pa: float
    name: str = "counterbalance"

    def rules(self) -> Iterator[tuple[str, str]]:
        if self.side not in SIDES:
            yield "side", f"expected one of {', '.join(map(repr, SIDES))}, found {shown(self.side)}"


SIDES = ("piston", "rod")
"""The cylinder sides a counterbalance valve sits on."""
COMPENSATORS = ("pre", "post")
"""Where a section's pressure compensator sits: before its metering edge (``pre``: each
section holds its own metering drop; when the pump saturates the most loaded section
starves) or after it (``post``, flow sharing: every section slows in proportion)."""


@dataclass(frozen=True)
class SectionParams(_Component):
    """One valve section of a load-sensing circuit: the actuator it feeds (``name``), its
    compensator, its metering edge's pressure drop and an optional counterbalance valve."""

    FIELDS: ClassVar[dict[str, ParamField]] = SECTION_FIELDS
    name: str
    compensator: str
    metering_pa: float
    counterbalance: CounterbalanceParams | None = None

    def problems(self) -> Iterator[tuple[str, str]]:
        yield from super().problems()
        if self.counterbalance is not None:
            for field, problem in self.counterbalance.problems():
                yield f"counterbalance.{field}", problem

    def rules(self) -> Iterator[tuple[str, str]]:
        if self.compensator not in COMPENSATORS:
            yield (
                "compensator",
                f"expected one of {', '.join(map(repr, COMPENSATORS))}, "
                f"found {shown(self.compensator)}",
            )

    def entry(self, field: str) -> ParamField:
        """The catalogue entry of ``metering_pressure_drop`` or ``counterbalance.<field>``."""
        if field.startswith("counterbalance."):
            return COUNTERBALANCE_FIELDS[field.removeprefix("counterbalance.")]
        return self.FIELDS[field]

    def value(self, field: str) -> Any:
        if field.startswith("counterbalance."):
            if self.counterbalance is None:
                return None
            return self.counterbalance.value(field.removeprefix("counterbalance."))
        return super().value(field)

    def replaced(self, field: str, value: Any, path: str) -> SectionParams:
        if field.startswith("counterbalance."):
            if self.counterbalance is None:
                raise ParameterError(
                    path, f"section {self.name!r} has no counterbalance valve to change"
                )
            valve = self.counterbalance.replaced(field.removeprefix("counterbalance."), value, path)
            return dataclasses.replace(self, counterbalance=valve)
        return super().replaced(field, value, path)

    def fields(self) -> list[str]:
        """Every field :meth:`replaced` takes, in order."""
        valve = [] if self.counterbalance is None else list(COUNTERBALANCE_FIELDS)
        return [*SECTION_FIELDS, *(f"counterbalance.{f}" for f in valve)]


@dataclass(frozen=True)
class LoadSensingPumpParams(PumpParams):
    """A load-sensing pump and its valve sections (SI): the pump holds its pressure at the
    highest inlet pressure of the moving sections plus the load-sensing margin, standby
    pressure when none moves (see :mod:`hydrotraj.physics.circuits.load_sensing`).

    Attributes:
        standby_pa: the pump's pressure when no section moves.
        sections: one per fed actuator, by the actuator's name.
    """

    FIELDS: ClassVar[dict[str, ParamField]] = LOAD_SENSING_FIELDS
    type: ClassVar[str] = "load_sensing"
    standby_pa: float = 0.0
    sections: tuple[SectionParams, ...] = ()

    def section(self, actuator: str) -> SectionParams:
        return _named(self.sections, actuator, "sections")

    def problems(self) -> Iterator[tuple[str, str]]:
        yield from super().problems()
        for section in self.sections:
            for field, problem in section.problems():
                yield f"sections.{section.name}.{field}", problem

    def rules(self) -> Iterator[tuple[str, str]]:
        yield from super().rules()
        if not self.standby_pa < self.p_relief_pa:
            yield "standby_pressure", "the standby pressure must be below the relief pressure"
        for section in self.sections:
            if section.metering_pa > self.margin_pa:
                # The compensator throttles what the margin leaves above the metering edge:
                # a drop above the margin would leave the most loaded section short of flow.
                yield (
                    f"sections.{section.name}.metering_pressure_drop",
                    f"the metering drop ({section.metering_pa / 1e5:g} bar) must not exceed "
                    f"the pump's load-sensing margin ({self.margin_pa / 1e5:g} bar)",
                )
        kinds = [section.compensator for section in self.sections]
        if len(set(kinds)) > 1:
            # A valve block is flow sharing or it is not: which section gets the flow when the
            # pump saturates is then a property of the whole block. The odd one out is named.
            odd = min(set(kinds), key=lambda kind: (kinds.count(kind), kinds.index(kind)))
            name = self.sections[kinds.index(odd)].name
            yield (
                f"sections.{name}.compensator",
                "the sections of one pump must share one compensator kind ('pre' or 'post')",
            )

    def entry(self, field: str) -> ParamField:
        parts = field.split(".")
        if parts[0] == "sections" and len(parts) >= 3:
            return self.section(parts[1]).entry(".".join(parts[2:]))
        return self.FIELDS[field]

    def has(self, field: str) -> bool:
        """True if ``field`` (``max_flow``, ``sections.<name>.metering_pressure_drop``) is one
        of this pump's fields."""
        parts = field.split(".")
        if parts[0] == "sections" and len(parts) >= 3:
            section = next((s for s in self.sections if s.name == parts[1]), None)
            return section is not None and ".".join(parts[2:]) in section.fields()
        return field in self.FIELDS

    def value(self, field: str) -> Any:
        parts = field.split(".")
        if parts[0] == "sections":
            return self.section(parts[1]).value(".".join(parts[2:]))
        return super().value(field)

    def replaced(self, field: str, value: Any, path: str) -> PumpParams:
        parts = field.split(".")
        if parts[0] == "sections":
            changed = self.section(parts[1]).replaced(".".join(parts[2:]), value, path)
            sections = tuple(changed if s.name == changed.name else s for s in self.sections)
            return dataclasses.replace(self, sections=sections)
        return super().replaced(field, value, path)

    def fields(self) -> list[str]:
        return [
            *self.FIELDS,
            *(f"sections.{s.name}.{f}" for s in self.sections for f in s.fields()),
        ]


PUMP_TYPES: dict[str, type[PumpParams]] = {
    kind.type: kind for kind in (PumpParams, LoadSensingPumpParams)
}
"""The parameters of each circuit type, by its name in the machine file."""


@dataclass(frozen=True)
class LoadParams(_Component):
    """The carried load in the load link's frame (SI): mass, centre of mass, inertia.

    The inertia about the centre of mass is that of a solid ``box_m`` (scaled with the mass,
    as in the files) or the explicit ``inertia_kgm2`` (ixx, iyy, izz, ixy, ixz, iyz).
    """

    FIELDS: ClassVar[dict[str, ParamField]] = LOAD_FIELDS
    mass_kg: float
    com_m: tuple[float, float, float] = (0.0, 0.0, 0.0)
    box_m: tuple[float, float, float] | None = None
    inertia_kgm2: tuple[float, float, float, float, float, float] | None = None
    name: str = "load"

    def __post_init__(self) -> None:
        # Hashable whatever it was given (lists, arrays): the load keys the model memo.
        for name in ("com_m", "box_m", "inertia_kgm2"):
            value = getattr(self, name)
            if value is not None and not isinstance(value, str):
                # Left as it is if it is not numbers: problems() says what is wrong with it.
                with contextlib.suppress(TypeError, ValueError):
                    object.__setattr__(self, name, tuple(float(v) for v in value))

    def inertia_matrix(self) -> np.ndarray:
        """(3, 3) inertia about the centre of mass, kg·m²."""
        if self.box_m is not None:
            return box_inertia(self.mass_kg, self.box_m)
        assert self.inertia_kgm2 is not None
        return inertia_matrix(self.inertia_kgm2)

    @property
    def key(self) -> tuple[float, ...]:
        """The ten numbers the dynamics depend on: mass, com (3), inertia (6)."""
        m = self.inertia_matrix()
        return (self.mass_kg, *self.com_m, m[0, 0], m[1, 1], m[2, 2], m[0, 1], m[0, 2], m[1, 2])

    def rules(self) -> Iterator[tuple[str, str]]:
        if self.inertia_kgm2 is not None and not (
            len(self.inertia_kgm2) == 6 and all(_acceptable_inertia(v) for v in self.inertia_kgm2)
        ):
            yield "inertia", f"expected six components {INERTIA.text()}"
            return
        if (self.box_m is None) == (self.inertia_kgm2 is None):
            yield "box", "give exactly one of 'box: [a, b, c]' or 'inertia: {ixx: ...}'"
            return
        try:
            check_inertia(self.inertia_matrix())
        except ValueError as err:
            yield ("inertia" if self.inertia_kgm2 is not None else "box"), str(err)
        if not all(LENGTH.contains(c) for c in self.com_m):
            yield "com", f"centre of mass {list(self.com_m)} m is implausibly far from its link"

    def value(self, field: str) -> Any:
        if field == "inertia":
            return (
                None
                if self.inertia_kgm2 is None
                else dict(zip(INERTIA_FIELDS, self.inertia_kgm2, strict=True))
            )
        if field.startswith("inertia."):
            return (
                None
                if self.inertia_kgm2 is None
                else self.inertia_kgm2[INERTIA_FIELDS.index(field[8:])]
            )
        return super().value(field)

    def replaced(self, field: str, value: Any, path: str) -> LoadParams:
        if field in ("box", "inertia") and value is None:
            return dataclasses.replace(
                self, **{"box_m" if field == "box" else "inertia_kgm2": None}
            )
        if field in ("com", "box"):
            vector = _vector(LOAD_FIELDS[field], value, path)
            other = {"box_m": vector, "inertia_kgm2": None} if field == "box" else {"com_m": vector}
            return dataclasses.replace(self, **other)
        if field == "inertia":
            return dataclasses.replace(self, inertia_kgm2=_inertia(value, path), box_m=None)
        if field.startswith("inertia."):
            if self.inertia_kgm2 is None:
                raise ParameterError(
                    path, "the load's inertia is that of its box; replace load.box or load.inertia"
                )
            components = list(self.inertia_kgm2)
            components[INERTIA_FIELDS.index(field[8:])] = _inertia_component(value, path)
            return dataclasses.replace(self, inertia_kgm2=tuple(components))
        return super().replaced(field, value, path)


NO_LOAD_POINT = (0.0, 0.0, 0.0)
"""Without a load, the path points are for the load link's origin."""


def load_point(load: LoadParams | None) -> tuple[float, float, float]:
    """The point of the load link the path points are for: the load's centre of mass (m)."""
    return NO_LOAD_POINT if load is None else load.com_m


def load_key(load: LoadParams | None) -> tuple[float, ...] | None:
    """What the dynamics depend on of a load (None: no load)."""
    return None if load is None else load.key


def _vector(spec: ParamField, value: Any, path: str) -> tuple[float, float, float]:
    unordered = isinstance(value, set | frozenset | dict)
    if isinstance(value, str) or unordered or not hasattr(value, "__len__") or len(value) != 3:
        raise ParameterError(
            path, f"expected three values ({spec.expected()}), found {shown(value)}"
        )
    return tuple(spec.parse(v, f"{path}[{i}]") for i, v in enumerate(value))  # type: ignore[return-value]


def _inertia_component(value: Any, path: str) -> float:
    try:
        return bounded_si(value, "inertia", INERTIA)
    except UnitError as err:
        raise ParameterError(path, str(err)) from None


def _inertia(value: Any, path: str) -> tuple[float, ...]:
    if not isinstance(value, Mapping) or not {"ixx", "iyy", "izz"} <= set(value):
        raise ParameterError(path, "expected a mapping {ixx, iyy, izz[, ixy, ixz, iyz]} in kg·m²")
    unknown = set(value) - set(INERTIA_FIELDS)
    if unknown:
        raise ParameterError(path, f"unknown inertia component(s) {sorted(unknown)}")
    return tuple(_inertia_component(value.get(k, 0.0), f"{path}.{k}") for k in INERTIA_FIELDS)


SECTIONS = ("actuators", "pumps", "load")


@dataclass(frozen=True)
class Params:
    """Every number of a machine and its load that a study may vary (SI, frozen, picklable).

    Attributes:
        actuators: per actuator, in the plant's order: :class:`CylinderParams` for cylinders
            (two-point and table), :class:`MotorParams` for motors.
        pumps: per pump, in the plant's order.
        load: the carried load; None for the bare machine (the path points are then for the
            load link's origin).
        obstacles: the task's obstacles in the base frame (:mod:`hydrotraj.plant.obstacles`),
            which the load and the links with a collision radius must keep clear of.
    """

    actuators: tuple[ActuatorParams, ...]
    pumps: tuple[PumpParams, ...]
    load: LoadParams | None = None
    obstacles: tuple[Obstacle, ...] = ()

    def actuator(self, name: str) -> ActuatorParams:
        return _named(self.actuators, name, "actuators")

    def pump(self, name: str) -> PumpParams:
        return _named(self.pumps, name, "pumps")

    def paths(self) -> list[str]:
        """Every dotted path :meth:`replace` takes, in order."""
        paths = [f"actuators.{a.name}.{field}" for a in self.actuators for field in a.FIELDS]
        paths += [f"pumps.{p.name}.{field}" for p in self.pumps for field in p.fields()]
        if self.load is not None:
            paths += [f"load.{field}" for field in LOAD_FIELDS]
            paths += ["load.inertia", *(f"load.inertia.{k}" for k in INERTIA_FIELDS)]
        return paths

    def field(self, path: str) -> ParamField:
        """The catalogue entry (kind, bounds) of the field at a dotted path.

        Raises:
            ParameterError: an unknown path.
        """
        component, field = self._locate(path)
        if isinstance(component, PumpParams):
            return component.entry(field)
        return component.FIELDS[field.split(".")[0]]

    def get(self, path: str) -> Any:
        """The SI value at a dotted path (None where a field is not given)."""
        component, field = self._locate(path)
        return component.value(field)

    def replace(self, path: str, value: Any) -> Params:
        """New parameters with the value at ``path`` replaced, validated as the files are.

        ``value``: a number in SI units or a string with a unit (``"125 mm"``); a list of
        three for ``load.com`` and ``load.box``; a mapping for ``load.inertia``; None for an
        optional field (a relief pressure then comes from the pump).

        Raises:
            ParameterError: an unknown path, or a value the file loader would refuse.
        """
        return self.replace_many({path: value})

    def replace_many(self, changes: Mapping[str, Any]) -> Params:
        """New parameters with every change made, validated once all are made (so a pump can
        change from a maximum flow to displacement × speed: give both)."""
        new, touched = self, []
        for path, value in changes.items():
            component, field = new._locate(path)
            changed = component.replaced(field, value, path)
            new = new._with(changed)
            touched.append((path, changed.name if not isinstance(changed, LoadParams) else None))
        for path, name in touched:
            component = new.load if name is None else new._component(path)
            for field, problem in component.problems():
                raise ParameterError(_sibling(path, field), problem)
        return new

    def _component(self, path: str) -> _Component:
        return self._locate(path)[0]

    def _with(self, component: _Component) -> Params:
        if isinstance(component, LoadParams):
            return dataclasses.replace(self, load=component)
        section = "actuators" if isinstance(component, CylinderParams | MotorParams) else "pumps"
        items = tuple(
            component if item.name == component.name else item for item in getattr(self, section)
        )
        return dataclasses.replace(self, **{section: items})

    def problems(self) -> Iterator[tuple[str, str]]:
        """(path, problem) for every rule within a component that fails."""
        for section, items in (("actuators", self.actuators), ("pumps", self.pumps)):
            for item in items:
                for field, problem in item.problems():
                    yield f"{section}.{item.name}.{field}", problem
        if self.load is not None:
            for field, problem in self.load.problems():
                yield f"load.{field}", problem

    def _locate(self, path: str) -> tuple[_Component, str]:
        if not isinstance(path, str):
            raise ParameterError(str(path), "a parameter path is a string such as 'load.mass'")
        parts = path.split(".")
        if parts[0] == "load" and self.load is None:
            raise ParameterError(path, "the task carries no load; give one in the task file")
        if parts[0] == "load" and len(parts) >= 2:
            field = ".".join(parts[1:])
            if (
                field in LOAD_FIELDS
                or field == "inertia"
                or (len(parts) == 3 and parts[1] == "inertia" and parts[2] in INERTIA_FIELDS)
            ):
                return self.load, field
        elif parts[0] == "actuators" and len(parts) == 3:
            item = next((i for i in self.actuators if i.name == parts[1]), None)
            if item is not None and parts[2] in item.FIELDS:
                return item, parts[2]
        elif parts[0] == "pumps" and len(parts) >= 3:
            pump = next((i for i in self.pumps if i.name == parts[1]), None)
            field = ".".join(parts[2:])
            if pump is not None and pump.has(field):
                return pump, field
        close = difflib.get_close_matches(path, self.paths(), n=1, cutoff=0.6)
        hint = f"; did you mean '{close[0]}'?" if close else ""
        raise ParameterError(
            path,
            "unknown parameter; expected actuators.<name>.<field>, pumps.<name>.<field> or "
            f"load.<field>{hint}",
        )


def _named(items: tuple[Any, ...], name: str, section: str) -> Any:
    for item in items:
        if item.name == name:
            return item
    raise KeyError(f"no {section[:-1]} named {name!r}; expected one of {[i.name for i in items]}")


def _sibling(path: str, field: str) -> str:
    """The path of ``field`` in the same component as ``path``."""
    head = path.split(".")[:2] if not path.startswith("load.") else ["load"]
    return ".".join([*head, field])
