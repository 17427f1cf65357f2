"""The schema of machine and task files: parsed YAML -> validated, SI-valued specifications.

Every dimensional quantity carries its unit (``"230 bar"``, ``"100 mm"``): a bare number is
refused unless it is 0 (or dimensionless: efficiencies, counts, factors). Every error is an
:class:`~hydrotraj.errors.InputError` naming the file, the YAML path of the field, what was
found and what was expected. The numbers a study varies (actuator, pump and load fields) take
their kinds and bounds from the parameter catalogue of :mod:`hydrotraj.plant.params`, and
their rules across fields from its parameter classes, so a file and
:meth:`Params.replace <hydrotraj.plant.params.Params.replace>` accept exactly the same values.
"""

from __future__ import annotations

import difflib
import itertools
import math
from functools import partial
from typing import Annotated, Any, Literal, get_args

import numpy as np
from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Discriminator,
    Field,
    Tag,
    ValidationError,
    field_validator,
    model_validator,
)

from hydrotraj.errors import InputError, format_location
from hydrotraj.files.reading import field_name, refuse_unrecognised
from hydrotraj.motion.task import PROFILES
from hydrotraj.plant.params import (
    BOX_EDGE,
    COUNTERBALANCE_FIELDS,
    CYLINDER_FIELDS,
    INERTIA,
    LENGTH,
    LOAD_FIELDS,
    LOAD_SENSING_FIELDS,
    MOTOR_FIELDS,
    PUMP_FIELDS,
    SECTION_FIELDS,
    CounterbalanceParams,
    CylinderParams,
    LoadParams,
    LoadSensingPumpParams,
    MotorParams,
    ParamField,
    PumpParams,
    SectionParams,
    check_inertia,
    inertia_matrix,
)
from hydrotraj.text import shown
from hydrotraj.units import Bounds, UnitError, bounded_si, kind_example


def _si(kind: str, bounds: Bounds, value: Any) -> float:
    try:
        return bounded_si(value, kind, bounds, unit_required=True)
    except UnitError as err:
        raise ValueError(str(err)) from None


def _count(bounds: Bounds, value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or not bounds.contains(value):
        raise ValueError(f"expected a whole number {bounds.text()}, found {shown(value)}")
    return value


def _quantity(kind: str, bounds: Bounds) -> Any:
    return BeforeValidator(partial(_si, kind, bounds))


# The bounds of the quantities that are not parameters (those are in plant/params.py).
ANGLE = Bounds(-20 * math.pi, 20 * math.pi, "deg", "angle")
"""Angles and angle offsets: within ten turns."""
PITCH = Bounds(-math.pi / 2, math.pi / 2, "deg", "angle")
"""The load link's x axis above the horizontal: straight down to straight up."""
DURATION = Bounds(1e-3, 1e5, "s", "time")
TIME = Bounds(0.0, 1e5, "s", "time")
SAMPLE_RATE = Bounds(1.0, 1e5, "Hz", "frequency")
CLEARANCE = Bounds(0.0, 100.0, "m", "length")
"""The distance to keep from an obstacle."""
GRAVITY = Bounds(-100.0, 100.0, "m/s^2", "acceleration")
FACTOR = Bounds(-100.0, 100.0)
"""Coupling factors."""
FRACTION = Bounds(0.0, 1.0)
TABLE_LENGTH = Bounds(1e-3, 100.0, "m", "length")
ANGULAR_SPEED = Bounds(1e-4, 100.0, "deg/s", "angular_speed")
"""Joint speed limits of revolute joints (0.0057 deg/s to 5 730 deg/s)."""
SPEED = Bounds(1e-5, 100.0, "m/s", "speed")
"""Joint speed limits of prismatic joints."""
ANGULAR_ACCELERATION = Bounds(1e-4, 1000.0, "deg/s^2", "angular_acceleration")
"""Joint acceleration limits of revolute joints (0.0057 deg/s² to 57 300 deg/s²)."""
LINEAR_ACCELERATION = Bounds(1e-5, 1000.0, "m/s^2", "acceleration")
"""Joint acceleration limits of prismatic joints (0.01 mm/s² to 1 000 m/s²)."""

MAX_JOINTS = 16
"""Joints of a chain, coupled ones included (independent ones: MAX_INDEPENDENT_JOINTS)."""
MAX_PATH_POINTS = 1_000
MAX_TABLE_ROWS = 10_000
MAX_DURATIONS = 20
MAX_COMPONENTS = 16
"""Actuators, pumps, couplings, fed actuators, masters: each list at most this long."""

Length = Annotated[float, _quantity("length", LENGTH)]
PositiveLength = Annotated[float, _quantity("length", BOX_EDGE)]
Clearance = Annotated[float, _quantity("length", CLEARANCE)]
Angle = Annotated[float, _quantity("angle", ANGLE)]
Pitch = Annotated[float, _quantity("angle", PITCH)]
Duration = Annotated[float, _quantity("time", DURATION)]
Time = Annotated[float, _quantity("time", TIME)]
Frequency = Annotated[float, _quantity("frequency", SAMPLE_RATE)]
InertiaValue = Annotated[float, _quantity("inertia", INERTIA)]
Acceleration = Annotated[float, _quantity("acceleration", GRAVITY)]
Number = Annotated[float, _quantity("dimensionless", FACTOR)]
Fraction = Annotated[float, _quantity("dimensionless", FRACTION)]
TableLength = Annotated[float, _quantity("length", TABLE_LENGTH)]
JointValue = Annotated[Any, "a joint variable: an angle, or a length for a prismatic joint"]
JointSpeed = Annotated[Any, "a joint speed: an angular speed, or a speed for a prismatic joint"]
"""Checked where the joint's type is known (its model, or the build)."""
JointAcceleration = Annotated[
    Any, "a joint acceleration: an angular acceleration, or an acceleration for a prismatic joint"
]
"""Checked where the joint's type is known (its model, or the build)."""
Name = Annotated[str, Field(min_length=1, max_length=64, pattern=r"^[A-Za-z_][A-Za-z0-9_\-]*$")]
Title = Annotated[str, Field(max_length=200)]


def _param(spec: ParamField) -> Any:
    """The annotated type of a catalogue field: its unit kind and bounds (None if optional)."""
    if spec.kind == "count":
        annotated: Any = Annotated[int, BeforeValidator(partial(_count, spec.bounds)), spec]
    else:
        # The catalogue entry rides along for the file-format reference (files/reference.py).
        annotated = Annotated[float, _quantity(spec.kind, spec.bounds), spec]
    return annotated | None if spec.optional else annotated


class _FieldProblemError(ValueError):
    """A rule across fields that fails, raised at the model but about one of its fields."""

    def __init__(self, field: str, problem: str) -> None:
        self.field = field
        super().__init__(problem)


def _si_at(field: str, kind: str, bounds: Bounds, value: Any) -> float:
    """:func:`_si` inside a model validator: the error names ``field`` (dotted), not the
    model."""
    try:
        return bounded_si(value, kind, bounds, unit_required=True)
    except UnitError as err:
        raise _FieldProblemError(field, str(err)) from None


def _first_problem(problems: Any) -> None:
    for field, problem in problems:
        raise _FieldProblemError(field, problem)


Vector3 = tuple[Length, Length, Length]
PLANE_POINT = "[x, y], each length, e.g. `1.2 m`, between -1 000 m and 1 000 m"
"""How the file-format reference names a pair of lengths that is a horizontal point."""
MAX_OBSTACLES = 100
"""Obstacles one task may have (each costs a distance per body and sample)."""
Box = tuple[PositiveLength, PositiveLength, PositiveLength]


class Strict(BaseModel):
    """Unknown fields are errors: a misspelt field must not be silently ignored."""

    # defer_build: a model's validator is built when it is first used, not at import; the
    # two file roots build their nested models' schemas once (their own validators, never
    # used alone, are not built at all).
    model_config = ConfigDict(extra="forbid", frozen=True, defer_build=True)


class InertiaSpec(Strict):
    """Inertia tensor about the centre of mass, in the link frame's axes (kg·m²)."""

    ixx: InertiaValue
    """Moment about x."""
    iyy: InertiaValue
    """Moment about y."""
    izz: InertiaValue
    """Moment about z."""
    ixy: InertiaValue = 0.0
    """The tensor's element xy, −∫xy dm (as in URDF)."""
    ixz: InertiaValue = 0.0
    """The tensor's element xz, −∫xz dm."""
    iyz: InertiaValue = 0.0
    """The tensor's element yz, −∫yz dm."""

    @model_validator(mode="after")
    def _physical(self) -> InertiaSpec:
        check_inertia(inertia_matrix(self.components()))
        return self

    def components(self) -> tuple[float, float, float, float, float, float]:
        """(ixx, iyy, izz, ixy, ixz, iyz) in kg·m²."""
        return (self.ixx, self.iyy, self.izz, self.ixy, self.ixz, self.iyz)


class MassSpec(Strict):
    """Mass, centre of mass and inertia (about the centre of mass) in a link's frame.

    Bodies and the load obey the same rules (those of the load's parameters): exactly one of
    ``box`` and ``inertia``, a physically possible inertia tensor, a plausible centre of mass.
    """

    mass: _param(LOAD_FIELDS["mass"])
    com: Vector3 = (0.0, 0.0, 0.0)
    """Centre of mass [x, y, z] in the link's frame."""
    box: Box | None = None
    """Edges [x, y, z] of a solid box of this mass about the centre of mass: its inertia."""
    inertia: InertiaSpec | None = None
    """The inertia tensor about the centre of mass, instead of ``box``."""

    @model_validator(mode="after")
    def _physical(self) -> MassSpec:
        # An explicit inertia tensor was checked where it is written (InertiaSpec).
        _first_problem((f, p) for f, p in self.as_load().problems() if f != "inertia")
        return self

    def as_load(self, name: str = "load") -> LoadParams:
        """The same mass as load parameters (SI)."""
        return LoadParams(
            mass_kg=self.mass,
            com_m=tuple(self.com),
            box_m=None if self.box is None else tuple(self.box),
            inertia_kgm2=None if self.inertia is None else self.inertia.components(),
            name=name,
        )

    def inertia_matrix(self) -> np.ndarray:
        """(3, 3) inertia about the centre of mass in kg·m²."""
        return self.as_load().inertia_matrix()


class BodySpec(MassSpec):
    """A link's rigid body, in the frame of the link it belongs to."""

    name: Name
    """The body's name (for cylinder attachments and reports)."""


class CollisionSpec(Strict):
    """A link's collision shape: a capsule along it (see ``collision`` of a joint)."""

    radius: PositiveLength
    """The capsule's radius: the link's half thickness and anything it carries."""


class DHJointSpec(Strict):
    """One row of a Denavit-Hartenberg table.

    Revolute: the joint turns by theta + q + offset about z. Prismatic: it slides by
    d + q + offset along z.
    Limits are in the joint variable (rad or m); ``None`` means unlimited.
    """

    name: Name
    """The joint's name."""
    type: Literal["revolute", "prismatic"] = "revolute"
    """Revolute (turns about z) or prismatic (slides along its ``axis``: a telescope)."""
    axis: Literal["z", "x"] = "z"
    """Prismatic only: ``z`` slides along the row's z axis (a mast); ``x`` along the x axis
    of the frame the row's ``a``, ``alpha``, ``theta`` and ``d`` reach (with ``theta`` and
    ``alpha`` 0: the x axis of the link before it, along which its ``a`` runs), by
    q + offset: a telescopic stage along a boom or jib (see *Telescopic extensions*)."""
    a: Length = 0.0
    """Link length: along x (modified: of the previous frame; standard: of this one)."""
    alpha: Angle = 0.0
    """Link twist: about x (modified: of the previous frame; standard: of this one)."""
    d: Length = 0.0
    """Link offset along z (for a prismatic joint: added to its variable)."""
    theta: Angle = 0.0
    """Joint angle about z (for a revolute joint: added to its variable)."""
    offset: JointValue = 0.0
    """Added to the joint variable: theta + q + offset (revolute), d + q + offset
    (prismatic)."""
    limits: tuple[JointValue, JointValue] | None = None
    """[lower, upper] of the joint variable q; none: unlimited."""
    max_speed: JointSpeed | None = None
    """Largest joint speed, either way (``30 deg/s``, or ``0.2 m/s`` for a prismatic joint): a
    limit of the verdict and of the time-optimal motion; none: unlimited."""
    max_acceleration: JointAcceleration | None = None
    """Largest joint acceleration, either way (``20 deg/s^2``, or ``0.5 m/s^2`` for a
    prismatic joint), so that a valve can follow the motion: a limit of the verdict, of
    uniform time scaling, of the time-optimal motion and of the plan; none: unlimited."""
    body: BodySpec
    """The link's rigid body, in this joint's frame."""
    collision: CollisionSpec | None = None
    """For obstacles (a task's ``obstacles``): the link as a capsule of this radius around
    the segment from this joint's origin to the next joint's (the last joint's: to the
    load's centre of mass), kept outside every obstacle by the verdict and the plan."""

    @model_validator(mode="after")
    def _joint_variable_units(self) -> DHJointSpec:
        if self.type == "revolute" and self.axis != "z":
            raise _FieldProblemError(
                "axis",
                "a revolute row turns about its z axis (alpha and theta orient it); "
                "'axis: x' is for a prismatic row, a telescopic stage sliding along its link",
            )
        kind = "angle" if self.type == "revolute" else "length"
        bounds = ANGLE if kind == "angle" else LENGTH
        offset = _si_at("offset", kind, bounds, self.offset)
        limits = None
        if self.limits is not None:
            lo, hi = (_si_at(f"limits.{i}", kind, bounds, v) for i, v in enumerate(self.limits))
            if not lo < hi:
                raise _FieldProblemError(
                    "limits",
                    "limits must be [lower, upper] with lower < upper, found "
                    f"[{shown(self.limits[0])}, {shown(self.limits[1])}]",
                )
            limits = (lo, hi)
        if self.max_speed is not None:
            speed_kind, speed_bounds = (
                ("angular_speed", ANGULAR_SPEED) if kind == "angle" else ("speed", SPEED)
            )
            object.__setattr__(
                self, "max_speed", _si_at("max_speed", speed_kind, speed_bounds, self.max_speed)
            )
        if self.max_acceleration is not None:
            rate_kind, rate_bounds = (
                ("angular_acceleration", ANGULAR_ACCELERATION)
                if kind == "angle"
                else ("acceleration", LINEAR_ACCELERATION)
            )
            value = _si_at("max_acceleration", rate_kind, rate_bounds, self.max_acceleration)
            object.__setattr__(self, "max_acceleration", value)
        object.__setattr__(self, "offset", offset)
        object.__setattr__(self, "limits", limits)
        return self


class DHSpec(Strict):
    """A serial chain as a Denavit-Hartenberg table, from the base (z up) outwards."""

    convention: Literal["standard", "modified"]
    """``modified`` (Craig: a, alpha before the joint) or ``standard`` (after it)."""
    joints: list[DHJointSpec] = Field(min_length=1, max_length=MAX_JOINTS)
    """The rows, base first."""


class URDFSpec(Strict):
    """A serial chain from a URDF file (SI units, as URDF has them)."""

    file: str
    """Path of the URDF file, relative to the machine file."""


class CouplingSpec(Strict):
    """A passive joint that follows others: q[joint] = offset + Σ k · q[master]."""

    joint: Name
    """The passive joint."""
    offset: JointValue = 0.0
    """In the coupled joint's variable: an angle, or a length for a prismatic joint."""
    masters: dict[Name, Number] = Field(min_length=1, max_length=MAX_COMPONENTS)
    """Factor k of each joint it follows: ``{boom: -1, jib: -1}``."""


class AttachmentSpec(Strict):
    """A point fixed to a link (a pin)."""

    link: Name
    """The link (body or joint name) the point is fixed to."""
    point: Vector3
    """Position in that link's frame (m)."""


_C = CYLINDER_FIELDS


class CylinderBase(Strict):
    name: Name
    """The actuator's name."""
    joint: Name
    """The joint it drives."""
    bore: _param(_C["bore"])
    rod: _param(_C["rod"])
    closed_length: _param(_C["closed_length"])
    stroke: _param(_C["stroke"])
    eta_m: _param(_C["eta_m"]) = 1.0
    eta_v: _param(_C["eta_v"]) = 1.0
    relief_pressure: _param(_C["relief_pressure"]) = None
    return_pressure: _param(_C["return_pressure"]) = 0.0
    count: _param(_C["count"]) = 1
    """Identical cylinders in parallel on this joint (twin lift cylinders: 2)."""

    @model_validator(mode="after")
    def _rules(self) -> CylinderBase:
        _first_problem(self.as_params().problems())
        return self

    def as_params(self) -> CylinderParams:
        """The cylinder's size as parameters (SI)."""
        return CylinderParams(
            name=self.name, **{f.attribute: getattr(self, f.name) for f in _C.values()}
        )


class CylinderSpec(CylinderBase):
    """A cylinder between a point on the driven joint's parent body and one on its child."""

    type: Literal["cylinder"]
    """A cylinder pinned between two bodies."""
    base_end: AttachmentSpec
    """The barrel's pin, on the driven joint's parent side."""
    rod_end: AttachmentSpec
    """The rod's pin, on the driven joint's child side."""


class LengthTableSpec(Strict):
    """Pin-to-pin length against the joint variable, interpolated by a cubic spline."""

    angle: list[JointValue] = Field(min_length=4, max_length=MAX_TABLE_ROWS)
    """The joint variable (an angle; a length for a prismatic joint), increasing."""
    length: list[TableLength] = Field(min_length=4, max_length=MAX_TABLE_ROWS)
    """The cylinder's length at each entry of ``angle``."""


class TableCylinderSpec(CylinderBase):
    """A cylinder whose length is a table of the joint variable (linkages, four-bars)."""

    type: Literal["cylinder_table"]
    """A cylinder whose length is tabulated against its joint."""
    table: LengthTableSpec
    """The length table."""


_M = MOTOR_FIELDS


class BracketSpec(Strict):
    """One bracket of a four-bar linkage: its pin on a body, and its own rigid body."""

    pivot: AttachmentSpec
    """Its pin: on the driven joint's parent body (the rocker) or on its child (the coupler)."""
    length: PositiveLength | None = None
    """Pivot to common pin across the joint axis, as a drawing's table gives it; none: the
    drawn pins' distance. Given, the drawn pins must agree with it to 1e-6 m (with both
    brackets' lengths: the loop must close at the drawn pin)."""
    body: MassSpec | None = None
    """Mass, centre of mass and inertia in the frame ``frame`` says. None: a massless
    bracket."""
    frame: Literal["bracket", "parent"] = "bracket"
    """The frame of ``body``: ``bracket``, the bracket's own (origin at its pivot, x towards
    the common pin, z along the joint axis); ``parent``, the frame of the link the
    linkage's ``pin`` is given on, with the machine at the drawn pose (``drawn_at``), as a
    drawing of the whole linkage gives it."""


class RodEndSpec(Strict):
    """Where the cylinder's rod end is pinned on a bracket, as drawn."""

    bracket: Literal["rocker", "coupler"]
    """The bracket it is pinned to (it turns with it)."""
    link: Name
    """The link the drawing gives the point on: one of the driven joint's parent body, as
    for the ``pin``."""
    point: Vector3
    """Position in that link's frame with the machine at the drawn pose (m)."""


class LinkageSpec(Strict):
    """The two brackets of a four-bar linkage and the common pin, as drawn."""

    rocker: BracketSpec
    """The bracket pinned to the driven joint's parent body."""
    coupler: BracketSpec
    """The bracket pinned to the driven joint's child body."""
    pin: AttachmentSpec
    """The common pin of the brackets, on the parent body's link as drawn: across the joint
    axis it gives the brackets' lengths and the side they assemble on; along the axis, the
    height the rod end acts at (the brackets may be stacked)."""
    rod_end: RodEndSpec | None = None
    """Where the rod end acts, if not at the common pin: a point of the rocker or the
    coupler, as drawn (in the parent body's link, at ``drawn_at``). None: the common pin."""
    drawn_at: Angle = 0.0
    """The joint variable q at which the drawing's pins are given (as a path point's
    ``joints`` give it: without the DH offset or theta)."""


class FourBarCylinderSpec(CylinderBase):
    """A cylinder between a point on the driven joint's parent body and a four-bar linkage
    (two brackets) that turns the joint: at the brackets' common pin, or at a point of one
    of them."""

    type: Literal["cylinder_fourbar"]
    """A cylinder acting through a four-bar (bracket) linkage."""
    base_end: AttachmentSpec
    """The barrel's pin, on the driven joint's parent body."""
    linkage: LinkageSpec
    """The brackets, their common pin and where the rod acts."""


class MotorSpec(Strict):
    """A hydraulic motor with a gear: slewing and rotator drives."""

    name: Name
    """The motor's name."""
    type: Literal["motor"]
    """A hydraulic motor with a gear."""
    joint: Name
    """The joint it turns."""
    displacement: _param(_M["displacement"])
    gear_ratio: _param(_M["gear_ratio"])
    eta_m: _param(_M["eta_m"]) = 1.0
    eta_v: _param(_M["eta_v"]) = 1.0
    relief_pressure: _param(_M["relief_pressure"]) = None
    count: _param(_M["count"]) = 1
    """Identical motors on the same gear (twin slew motors: 2)."""

    def as_params(self) -> MotorParams:
        """The motor's size as parameters (SI)."""
        return MotorParams(
            name=self.name, **{f.attribute: getattr(self, f.name) for f in _M.values()}
        )


ActuatorSpec = Annotated[
    CylinderSpec | TableCylinderSpec | FourBarCylinderSpec | MotorSpec,
    Field(discriminator="type"),
]


_P = PUMP_FIELDS


class PumpSpec(Strict):
    """A pump and the actuators it feeds. Give ``max_flow`` or displacement × speed."""

    name: Name
    """The pump's name."""
    type: Literal["ideal"] = "ideal"
    """The circuit between the pump and its actuators. ``ideal`` (the study's model, the
    default): the pump delivers the sum of the fed actuators' flows at the highest of their
    pressures plus the load-sensing margin, with no valve losses and no flow sharing;
    ``load_sensing``: sectional valves with compensators (see below)."""
    max_flow: _param(_P["max_flow"]) = None
    displacement: _param(_P["displacement"]) = None
    speed: _param(_P["speed"]) = None
    """Shaft speed, rev/s (``2000 rpm``); above 200 rev/s (12 000 rpm) is taken for a slip."""
    eta_v: _param(_P["eta_v"]) = 1.0
    relief_pressure: _param(_P["relief_pressure"])
    max_power: _param(_P["max_power"]) = None
    eta_total: _param(_P["eta_total"]) = 1.0
    load_sensing_margin: _param(_P["load_sensing_margin"]) = 0.0
    feeds: list[Name] = Field(min_length=1, max_length=MAX_COMPONENTS)
    """The actuators it feeds (their flows add up; its pressure is their highest)."""

    @model_validator(mode="after")
    def _rules(self) -> PumpSpec:
        _first_problem(self.as_params().problems())
        return self

    def _numbers(self) -> dict[str, Any]:
        return {f.attribute: getattr(self, f.name) for f in _P.values()}

    def as_params(self) -> PumpParams:
        """The pump's capacity as parameters (SI)."""
        return PumpParams(name=self.name, **self._numbers())


_S = SECTION_FIELDS
_V = COUNTERBALANCE_FIELDS


class CounterbalanceSpec(Strict):
    """A counterbalance (overcentre) valve on one side of a cylinder: it holds that chamber
    and opens when p_held + pilot_ratio · p_other = setting, so lowering a load through it
    needs an inlet pressure that the setting and the pilot ratio set. Typical values (valve
    data sheets of PVG 32 / L90LS-class crane valves and their cartridge counterbalance
    valves): pilot ratio 3:1 to 4.5:1 on booms (up to 8:1 or 10:1 for stable loads), setting
    1.3 times the highest load-holding pressure."""

    side: Literal["piston", "rod"]
    """The chamber it holds: ``piston`` for a boom lifted by extending its cylinder (the
    load pushes on the piston side), ``rod`` for a load hanging on the rod side."""
    pilot_ratio: _param(_V["pilot_ratio"])
    setting: _param(_V["setting"])

    def as_params(self) -> CounterbalanceParams:
        return CounterbalanceParams(self.side, self.pilot_ratio, self.setting)


class SectionSpec(Strict):
    """The valve section that feeds one actuator of a load-sensing pump. Typical values (PVG 32
    / L90LS-class sectional valve data sheets): a metering drop of 5 to 15 bar at rated
    spool flow, below the pump's margin."""

    compensator: Literal["pre", "post"] = "post"
    """``post`` (flow sharing, LUDV): the compensator after the metering edge; when the pump
    saturates every section slows in proportion and the load stays on its path. ``pre``: the
    compensator before it; the section with the highest load pressure starves first. All
    sections of one pump share one kind."""
    metering_pressure_drop: _param(_S["metering_pressure_drop"])
    counterbalance: CounterbalanceSpec | None = None
    """A counterbalance valve on one of the cylinder's sides (cylinders only); none: the
    outflow of an overrunning load is throttled by the metering edge alone."""

    def as_params(self, actuator: str) -> SectionParams:
        valve = None if self.counterbalance is None else self.counterbalance.as_params()
        return SectionParams(actuator, self.compensator, self.metering_pressure_drop, valve)


class LoadSensingPumpSpec(PumpSpec):
    """A load-sensing pump feeding its actuators through pressure-compensated proportional
    sections (PVG 32 / L90LS class): its pressure is the highest inlet (meter-in) pressure of
    the sections that move plus the load-sensing margin (typically 15-25 bar), standby
    pressure when none moves; each section's metering edge drops its metering pressure and
    its compensator throttles the rest."""

    type: Literal["load_sensing"]  # type: ignore[assignment]
    """A load-sensing pump with compensated valve sections."""
    standby_pressure: _param(LOAD_SENSING_FIELDS["standby_pressure"]) = 0.0
    sections: Annotated[dict[Name, SectionSpec], Field(max_length=MAX_COMPONENTS)]
    """One per fed actuator, by its name: ``{lift_cylinder: {compensator: post,
    metering_pressure_drop: 8 bar, counterbalance: {side: piston, pilot_ratio: 3, setting:
    280 bar}}}``."""

    @model_validator(mode="after")
    def _sections_fed(self) -> LoadSensingPumpSpec:
        for name in self.sections:
            if name not in self.feeds:
                raise _FieldProblemError(
                    f"sections.{name}", f"'{name}' is not among the actuators this pump feeds"
                )
        missing = [name for name in self.feeds if name not in self.sections]
        if missing:
            raise _FieldProblemError(
                "sections",
                f"no section for {', '.join(map(repr, missing))}: give one per fed actuator",
            )
        return self

    def as_params(self) -> LoadSensingPumpParams:
        """The pump and its sections as parameters (SI), sections in the order of ``feeds``."""
        sections = tuple(self.sections[n].as_params(n) for n in self.feeds if n in self.sections)
        return LoadSensingPumpParams(
            name=self.name, standby_pa=self.standby_pressure, sections=sections, **self._numbers()
        )


def _pump_type(value: Any) -> str:
    """The circuit type a pump entry asks for (``ideal`` where it gives none)."""
    kind = value.get("type", "ideal") if isinstance(value, dict) else getattr(value, "type", None)
    return kind if isinstance(kind, str) else "ideal"


PumpEntry = Annotated[
    Annotated[PumpSpec, Tag("ideal")] | Annotated[LoadSensingPumpSpec, Tag("load_sensing")],
    Discriminator(
        _pump_type,
        custom_error_type="pump_type",
        custom_error_message="expected type 'ideal' or 'load_sensing'",
    ),
]


class MachineSpec(Strict):
    """A machine file."""

    name: Title = "machine"
    """A title for reports."""
    gravity: Acceleration | tuple[Acceleration, Acceleration, Acceleration] = 9.81
    """Magnitude along -z of the base frame, or the full vector (m/s²)."""
    dh: DHSpec | None = None
    """The chain as a DH table (give ``dh`` or ``urdf``)."""
    urdf: URDFSpec | None = None
    """The chain as a URDF file (give ``dh`` or ``urdf``)."""
    load_link: Name | None = None
    """Link the task's load is fixed to; default: the body of the last joint."""
    couplings: Annotated[list[CouplingSpec], Field(max_length=MAX_COMPONENTS)] = []
    """Passive joints that follow others (a pantograph that keeps the rotator vertical)."""
    actuators: Annotated[list[ActuatorSpec], Field(max_length=MAX_COMPONENTS)] = []
    """One per independent joint: cylinders and motors, told apart by ``type``."""
    pumps: Annotated[list[PumpEntry], Field(max_length=MAX_COMPONENTS)] = []
    """None: actuator limits alone (each actuator then needs its ``relief_pressure``)."""

    @model_validator(mode="after")
    def _one_chain(self) -> MachineSpec:
        if (self.dh is None) == (self.urdf is None):
            raise ValueError("give exactly one of 'dh' (a DH table) or 'urdf' (a URDF file)")
        return self

    def gravity_vector(self) -> np.ndarray:
        """(3,) gravity in the base frame, m/s²."""
        if isinstance(self.gravity, tuple):
            return np.array(self.gravity, dtype=float)
        return np.array([0.0, 0.0, -self.gravity])


class LoadSpec(MassSpec):
    """The carried load, in the frame of the machine's load link."""

    name: Name = "load"
    """The load's name."""


class PathPointSpec(Strict):
    """A path point: any of the load's centre of mass in the base frame, its yaw about z,
    its pitch (the load link's x axis above the horizontal) and the values of some
    independent joints, which together fix every independent joint (with the task's
    ``ik.redundancy``); or the values of every independent joint alone."""

    name: Name
    """The point's name (S, M, E)."""
    position: Vector3 | None = None
    """The load's centre of mass [x, y, z] in the base frame (z up)."""
    yaw: Angle | None = None
    """The load link's x axis about the base z axis, from the base x axis."""
    pitch: Pitch | None = None
    """The load link's x axis above the horizontal (a bucket's or fork's tilt)."""
    joints: Annotated[dict[Name, JointValue], Field(max_length=MAX_JOINTS)] | None = None
    """Angle (or length, for a sliding joint) of independent joints: every one alone
    (``{boom: 20 deg, ...}``), or beside a position, yaw or pitch those they leave free (a
    telescopic extension: ``{extension: 0.8 m}``)."""
    within: PositiveLength | None = None
    """For ``hydrotraj plan`` only, on a via point with a ``position``: the load may pass
    anywhere within this distance of it (``within: 0.3 m``); its yaw, pitch and joints stay
    as given. ``check`` and ``optimize`` pass the position itself."""

    @model_validator(mode="after")
    def _one_form(self) -> PathPointSpec:
        if self.within is not None and self.position is None:
            raise _FieldProblemError(
                "within", "needs the point's position: it is a distance from it"
            )
        if self.position is None and self.joints is None and self.yaw is self.pitch is None:
            raise ValueError(
                "give either 'position' (and beside it any of 'yaw', 'pitch', 'joints'), or "
                "'yaw', 'pitch' or 'joints' without it"
            )
        if self.yaw is not None and self.pitch is not None and abs(self.pitch) >= PITCH.high:
            raise _FieldProblemError(
                "yaw", "with a pitch of ±90 deg the load's x axis is vertical: it has no yaw"
            )
        return self


class TimingSpec(Strict):
    """Either absolute ``times`` (one duration) or ``fractions`` of each of ``durations``."""

    times: Annotated[list[Time], Field(min_length=2, max_length=MAX_PATH_POINTS)] | None = None
    """The instant of each path point, from 0 s: one duration."""
    fractions: Annotated[list[Fraction], Field(min_length=2, max_length=MAX_PATH_POINTS)] | None = (
        None
    )
    """The instant of each path point as a fraction of the duration, from 0 to 1."""
    durations: Annotated[list[Duration], Field(min_length=1, max_length=MAX_DURATIONS)] | None = (
        None
    )
    """Total durations to check, each a run (with ``fractions``)."""

    @field_validator("durations")
    @classmethod
    def _distinct(cls, durations: list[float] | None) -> list[float] | None:
        # Durations that would share a run folder (10 significant digits) are one duration.
        seen = [f"{d:.10g}" for d in durations or []]
        for i, key in enumerate(seen):
            if key in seen[:i]:
                raise ValueError(f"the duration {key} s is given twice")
        return durations

    @model_validator(mode="after")
    def _consistent(self) -> TimingSpec:
        if self.times is not None:
            if self.fractions is not None or self.durations is not None:
                raise ValueError("give 'times', or 'fractions' with 'durations', not both")
            _check_increasing(self.times, "times")
            if self.times[0] != 0:
                raise ValueError("times must start at 0 s")
        else:
            if self.fractions is None or self.durations is None:
                raise ValueError("give 'times', or both 'fractions' and 'durations'")
            _check_increasing(self.fractions, "fractions")
            if self.fractions[0] != 0 or self.fractions[-1] != 1:
                raise ValueError("fractions must run from 0 to 1")
        return self

    def point_fractions(self) -> np.ndarray:
        """(P,) path-point instants as fractions of the total duration."""
        if self.times is not None:
            return np.asarray(self.times) / self.times[-1]
        assert self.fractions is not None
        return np.asarray(self.fractions, dtype=float)

    def total_durations(self) -> list[float]:
        """Durations to study, in s."""
        if self.times is not None:
            return [self.times[-1]]
        assert self.durations is not None
        return list(self.durations)


def _check_increasing(values: list[float], what: str) -> None:
    if any(b <= a for a, b in itertools.pairwise(values)):
        raise ValueError(f"{what} must be strictly increasing, found {shown(values)}")


class TrajectorySpec(Strict):
    """How the joint trajectories are built between the path points."""

    profile: Literal[PROFILES] = "cubic-via"
    """The joint-space profile (docs/architecture.md says what each is)."""
    sample_rate: Frequency = 200.0
    """Samples per second of the checked trajectory."""
    blend_fraction: Annotated[float, Field(gt=0, le=0.5)] = 1.0 / 3.0
    """Trapezoidal and s-curve only: blend duration as a fraction of the adjacent segment's
    duration."""


class IKSpec(Strict):
    """Inverse kinematics choices."""

    branch: dict[Name, Literal["positive", "negative"]] = {}
    """Sign a joint must have where the IK has two branches (``{jib: negative}``)."""
    redundancy: dict[Name, Literal["hold"]] = {}
    """What fixes an independent joint at a path point that does not give it in its
    ``joints``: ``hold`` keeps its value from the point before (at the first point, the
    middle of its limits, 0 if it has none: a note says so). ``{extension: hold}``: the load's
    position and yaw then fix the other joints of a crane with a telescopic extension."""


class BoxObstacleSpec(Strict):
    """An axis-aligned box in the base frame."""

    min: Vector3
    """Its lowest corner [x, y, z]."""
    max: Vector3
    """Its highest corner [x, y, z]."""

    @model_validator(mode="after")
    def _ordered(self) -> BoxObstacleSpec:
        if not all(lo < hi for lo, hi in zip(self.min, self.max, strict=True)):
            raise _FieldProblemError("max", "each coordinate must be above the min's")
        return self


class CylinderObstacleSpec(Strict):
    """A vertical cylinder in the base frame."""

    center: Annotated[tuple[Length, Length], PLANE_POINT]
    """Its axis [x, y]."""
    radius: PositiveLength
    """Its radius."""
    z: tuple[Length, Length]
    """Its bottom and top heights [low, high]."""

    @model_validator(mode="after")
    def _ordered(self) -> CylinderObstacleSpec:
        if not self.z[0] < self.z[1]:
            raise _FieldProblemError("z", "the top must be above the bottom")
        return self


class GroundObstacleSpec(Strict):
    """Everything below a height."""

    z: Length
    """The ground's height in the base frame."""


class ObstacleSpec(Strict):
    """A named obstacle: exactly one of ``box``, ``cylinder``, ``ground``. The load (its
    ``box`` where the task's load has one, else its centre of mass; without a load the load
    link's point) and every link with a ``collision`` radius are kept outside it, at least
    ``clearance`` away: the verdict of ``check`` and ``optimize`` reports a motion that comes
    nearer (kind ``obstacle``) or a point that crosses it between two samples (kind
    ``obstacle_passage``), and ``plan`` plans around it. Names are unique."""

    name: Name
    """The obstacle's name (the truck's cab, a stack of logs)."""
    box: BoxObstacleSpec | None = None
    """An axis-aligned box: ``{min: [x, y, z], max: [x, y, z]}``."""
    cylinder: CylinderObstacleSpec | None = None
    """A vertical cylinder: ``{center: [x, y], radius: r, z: [low, high]}``."""
    ground: GroundObstacleSpec | None = None
    """The ground: ``{z: height}``."""
    clearance: Clearance = 0.0
    """The distance the load and the links must keep from it."""

    @model_validator(mode="after")
    def _one_shape(self) -> ObstacleSpec:
        shapes = [k for k in ("box", "cylinder", "ground") if getattr(self, k) is not None]
        if len(shapes) != 1:
            raise ValueError(
                "give exactly one of 'box', 'cylinder' and 'ground'"
                + (f", found {', '.join(shapes)}" if shapes else "")
            )
        return self


class ProjectSpec(Strict):
    """What the report's first lines say about the work (each optional; the command line's
    ``--title`` and ``--author`` take precedence)."""

    title: Title = ""
    """The report's title (empty: the machine and the task)."""
    author: Title = ""
    """Who made the study."""
    date: Title = ""
    """The study's date as written (empty: the report's own date)."""


class TaskSpec(Strict):
    """A task file."""

    name: Title = "task"
    """A title for reports."""
    project: ProjectSpec = ProjectSpec()
    """The report's title, author and date."""
    load: LoadSpec | None = None
    """None: the bare machine; the path points are then for the load link's origin."""
    path: list[PathPointSpec] = Field(min_length=2, max_length=MAX_PATH_POINTS)
    """The path points, start to end."""
    timing: TimingSpec
    """When each path point is reached."""
    trajectory: TrajectorySpec = TrajectorySpec()
    """How the motion between them is built."""
    ik: IKSpec = IKSpec()
    """Inverse kinematics choices."""
    obstacles: Annotated[list[ObstacleSpec], Field(max_length=MAX_OBSTACLES)] = []
    """Obstacles in the base frame (see ``ObstacleSpec``)."""


def _check_task(task: TaskSpec, source: str) -> TaskSpec:
    """Checks across sections, reported at the field they concern."""
    n = len(task.timing.point_fractions())
    if n != len(task.path):
        field = "timing.times" if task.timing.times is not None else "timing.fractions"
        raise InputError(source, field, f"gives {n} instants for {len(task.path)} path points")
    names = [p.name for p in task.path]
    for i, name in enumerate(names):
        if name in names[:i]:
            raise InputError(source, f"path[{i}].name", f"path point name '{name}' is used twice")
    # Limits and their re-checks are named by obstacle: two of one name would be confused.
    obstacles = [o.name for o in task.obstacles]
    for i, name in enumerate(obstacles):
        if name in obstacles[:i]:
            problem = f"obstacle name '{name}' is used twice"
            raise InputError(source, f"obstacles[{i}].name", problem)
    for i in (0, len(task.path) - 1):
        if task.path[i].within is not None:
            raise InputError(
                source,
                f"path[{i}].within",
                "the motion starts and ends at the first and the last point: 'within' is for "
                "via points",
            )
    return task


# --- reading files -------------------------------------------------------------------------

_SCHEMAS: tuple[type[BaseModel], ...] = (
    InertiaSpec, MassSpec, BodySpec, DHJointSpec, DHSpec, URDFSpec, CouplingSpec, AttachmentSpec,
    CylinderSpec, TableCylinderSpec, LengthTableSpec, MotorSpec, PumpSpec, MachineSpec,
    LoadSensingPumpSpec, SectionSpec, CounterbalanceSpec,
    BracketSpec, RodEndSpec, LinkageSpec, FourBarCylinderSpec,
    LoadSpec, PathPointSpec, TimingSpec, TrajectorySpec, IKSpec, ProjectSpec, TaskSpec,
    CollisionSpec, BoxObstacleSpec, CylinderObstacleSpec, GroundObstacleSpec, ObstacleSpec,
)  # fmt: skip
_KNOWN_FIELDS = sorted({name for schema in _SCHEMAS for name in schema.model_fields})
_TAGS = {"cylinder", "cylinder_table", "cylinder_fourbar", "motor", "ideal", "load_sensing"}


def _quantity_kind(schema: type[BaseModel], name: str) -> str | None:
    field = schema.model_fields.get(name)
    for meta in field.metadata if field is not None else ():
        func = getattr(meta, "func", None)
        if isinstance(func, partial) and func.func is _si:
            return func.args[0]
    return None


def _expected(name: str) -> str:
    """What a field holds, for 'missing' errors: "a length such as '100 mm'" (or "")."""
    kinds = {_quantity_kind(schema, name) for schema in _SCHEMAS if name in schema.model_fields}
    kinds.discard(None)  # optional fields keep their kind inside a union
    if len(kinds) == 1:
        return kind_example(kinds.pop())
    if name == "name":
        return "a name such as 'boom'"
    return ""


def _models_in(annotation: Any) -> list[type[BaseModel]]:
    """The file models an annotation can hold (through optionals, lists, unions, Annotated)."""
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return [annotation]
    return [model for arg in get_args(annotation) for model in _models_in(arg)]


def _fields_at(schema: type[BaseModel] | None, loc: list[Any]) -> list[str]:
    """The fields a mapping at ``loc`` of ``schema`` may have (every branch of a union), or
    [] where the location cannot be followed."""
    if schema is None:
        return []
    models = [schema]
    for part in loc:
        if isinstance(part, int):
            continue
        models = [
            inner
            for model in models
            if part in model.model_fields
            for inner in _models_in(model.model_fields[part].annotation)
        ]
        if not models:
            return []
    return sorted({name for model in models for name in model.model_fields})


def _describe(error: dict[str, Any], schema: type[BaseModel] | None = None) -> tuple[str, str]:
    loc = [p for i, p in enumerate(error["loc"]) if not (i > 0 and p in _TAGS)]
    loc = [p for p in loc if not (isinstance(p, str) and "function-" in p)]
    field = format_location(loc)
    kind = error["type"]
    found = error.get("input")
    if kind == "pump_type":
        given = found.get("type") if isinstance(found, dict) else found
        return format_location(
            [*loc, "type"]
        ), f"expected 'ideal' or 'load_sensing', found {shown(given)}"
    if kind == "missing":
        expected = _expected(str(loc[-1])) if loc else ""
        return field, "required field is missing" + (f"; expected {expected}" if expected else "")
    if kind == "extra_forbidden":
        if loc and field_name(loc[-1]) is None:  # perhaps a line of a file that is not YAML
            return format_location(loc[:-1]), "an unknown field whose key is not a name"
        name = str(loc[-1]) if loc else "?"
        # The fields that mapping may have, where the location leads to them: an obstacle's
        # 'sphere' is not a misspelt joint's 'speed'.
        candidates = _fields_at(schema, loc[:-1]) or _KNOWN_FIELDS
        close = difflib.get_close_matches(name, [f for f in candidates if f != name], n=1)
        if name in _KNOWN_FIELDS:
            hint = " here"
        else:
            hint = f"; did you mean '{close[0]}'?" if close else ""
        return field, f"unknown field '{name}'{hint}"
    message = error["msg"].removeprefix("Value error, ").removeprefix("Assertion failed, ")
    cause = error.get("ctx", {}).get("error")
    if isinstance(cause, _FieldProblemError):
        parts = [int(p) if p.isdigit() else p for p in cause.field.split(".")]
        return format_location([*loc, *parts]), message
    if kind in {"value_error", "assertion_error"}:
        return field, message
    return field, f"{message[0].lower()}{message[1:]}, found {shown(found)}"


def _is_branch_tag(part: Any) -> bool:
    """A location part that names a branch of a union (``tuple[...]``, ``function-...``)."""
    return isinstance(part, str) and "[" in part


def _most_specific(errors: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Of a union's branches, drop those refused for their shape where another branch took
    the shape and failed inside it: ``gravity: [0, 0, -9.81]`` is about its third entry, not
    about being a list where a number could be."""
    kept = []
    for error in errors:
        loc = error["loc"]
        if not (loc and _is_branch_tag(loc[-1])):
            kept.append(error)
            continue
        siblings = [o for o in errors if o is not error and o["loc"][: len(loc) - 1] == loc[:-1]]
        # Deeper in another branch; or only the wrong container where another branch says
        # more (a number given where a list could be).
        shallow = any(len(o["loc"]) > len(loc) for o in siblings) or (
            error["type"] in {"tuple_type", "list_type", "dict_type"} and bool(siblings)
        )
        if not shallow:
            kept.append(error)
    return kept or errors


def _input_error(
    source: str, err: ValidationError, schema: type[BaseModel] | None = None
) -> InputError:
    errors = _most_specific(err.errors(include_url=False))
    field, problem = _describe(errors[0], schema)
    if len(errors) > 1:
        more = "; ".join(
            f"{f or '(top level)'}: {p}" for f, p in (_describe(e, schema) for e in errors[1:4])
        )
        extra = f" (and {len(errors) - 4} more)" if len(errors) > 4 else ""
        problem += f". Also: {more}{extra}"
    return InputError(source, field, problem)


def _validate(schema: type[BaseModel], data: dict[str, Any], source: str, kind: str) -> Any:
    refuse_unrecognised(data, list(schema.model_fields), kind, source)
    try:
        return schema.model_validate(data)
    except ValidationError as err:
        raise _input_error(source, err, schema) from None
    except (RecursionError, OverflowError, MemoryError) as err:
        raise InputError(source, "", f"could not be read as a file of this kind ({err})") from None


def machine_from_dict(data: dict[str, Any], source: str = "<machine>") -> MachineSpec:
    """Validate parsed machine YAML; errors name ``source`` and the field."""
    return _validate(MachineSpec, data, source, "machine")


def task_from_dict(data: dict[str, Any], source: str = "<task>") -> TaskSpec:
    """Validate parsed task YAML; errors name ``source`` and the field."""
    return _check_task(_validate(TaskSpec, data, source, "task"), source)
