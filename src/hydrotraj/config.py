"""Machine and task files: YAML -> validated, SI-valued specifications.

This is one of the three modules that touch the outside world (with ``report`` and ``cli``).
Every quantity may carry a unit string (``"230 bar"``); bare numbers are SI. Every error is an
:class:`~hydrotraj.errors.InputError` naming the file, the YAML path of the field, what was
found and what was expected.
"""

from __future__ import annotations

import difflib
import itertools
from functools import partial
from importlib import resources
from pathlib import Path
from typing import Annotated, Any, Literal

import numpy as np
import yaml
from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    ValidationError,
    model_validator,
)

from hydrotraj.errors import InputError, format_location
from hydrotraj.units import KINDS, UnitError, to_si


def _si(kind: str, value: Any) -> float:
    try:
        return to_si(value, kind)
    except UnitError as err:
        raise ValueError(str(err)) from None


def _quantity(kind: str) -> Any:
    return BeforeValidator(partial(_si, kind))


Length = Annotated[float, _quantity("length")]
PositiveLength = Annotated[float, _quantity("length"), Field(gt=0)]
NonNegativeLength = Annotated[float, _quantity("length"), Field(ge=0)]
Mass = Annotated[float, _quantity("mass"), Field(gt=0)]
Angle = Annotated[float, _quantity("angle")]
Duration = Annotated[float, _quantity("time"), Field(gt=0)]
Time = Annotated[float, _quantity("time"), Field(ge=0)]
Frequency = Annotated[float, _quantity("frequency"), Field(gt=0)]
Pressure = Annotated[float, _quantity("pressure"), Field(gt=0)]
NonNegativePressure = Annotated[float, _quantity("pressure"), Field(ge=0)]
Flow = Annotated[float, _quantity("flow"), Field(gt=0)]
Power = Annotated[float, _quantity("power"), Field(gt=0)]
InertiaValue = Annotated[float, _quantity("inertia")]
Displacement = Annotated[float, _quantity("displacement"), Field(gt=0)]
Acceleration = Annotated[float, _quantity("acceleration")]
Efficiency = Annotated[float, _quantity("dimensionless"), Field(gt=0, le=1)]
PositiveNumber = Annotated[float, _quantity("dimensionless"), Field(gt=0)]
Number = Annotated[float, _quantity("dimensionless")]
Fraction = Annotated[float, _quantity("dimensionless"), Field(ge=0, le=1)]
Name = Annotated[str, Field(min_length=1, pattern=r"^[A-Za-z_][A-Za-z0-9_\-]*$")]

Vector3 = tuple[Length, Length, Length]
Box = tuple[PositiveLength, PositiveLength, PositiveLength]


class Strict(BaseModel):
    """Unknown fields are errors: a misspelt field must not be silently ignored."""

    model_config = ConfigDict(extra="forbid", frozen=True)


class InertiaSpec(Strict):
    """Inertia tensor about the centre of mass, in the link frame's axes (kg·m²)."""

    ixx: InertiaValue
    iyy: InertiaValue
    izz: InertiaValue
    ixy: InertiaValue = 0.0
    ixz: InertiaValue = 0.0
    iyz: InertiaValue = 0.0

    def matrix(self) -> np.ndarray:
        """(3, 3) symmetric tensor in kg·m²."""
        return np.array(
            [
                [self.ixx, self.ixy, self.ixz],
                [self.ixy, self.iyy, self.iyz],
                [self.ixz, self.iyz, self.izz],
            ]
        )

    @model_validator(mode="after")
    def _physical(self) -> InertiaSpec:
        check_inertia(self.matrix())
        return self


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


class MassSpec(Strict):
    """Mass, centre of mass and inertia (about the centre of mass) in a link's frame."""

    mass: Mass
    com: Vector3 = (0.0, 0.0, 0.0)
    box: Box | None = None
    inertia: InertiaSpec | None = None

    @model_validator(mode="after")
    def _one_inertia(self) -> MassSpec:
        if (self.box is None) == (self.inertia is None):
            raise ValueError("give exactly one of 'box: [a, b, c]' or 'inertia: {ixx: ...}'")
        check_inertia(self.inertia_matrix())
        if not all(abs(c) < 1e6 for c in self.com):
            raise ValueError(
                f"centre of mass {list(self.com)} m is implausibly far from its link frame"
            )
        return self

    def inertia_matrix(self) -> np.ndarray:
        """(3, 3) inertia about the centre of mass in kg·m²."""
        if self.box is not None:
            return box_inertia(self.mass, self.box)
        assert self.inertia is not None
        return self.inertia.matrix()


class BodySpec(MassSpec):
    """A link's rigid body, in the frame of the link it belongs to."""

    name: Name


class DHJointSpec(Strict):
    """One row of a Denavit-Hartenberg table.

    Revolute: theta = q + offset, d fixed. Prismatic: d = q + offset, theta fixed.
    Limits are in the joint variable (rad or m); ``None`` means unlimited.
    """

    name: Name
    type: Literal["revolute", "prismatic"] = "revolute"
    a: Length = 0.0
    alpha: Angle = 0.0
    d: Length = 0.0
    theta: Angle = 0.0
    offset: Any = 0.0
    limits: tuple[Any, Any] | None = None
    body: BodySpec

    @model_validator(mode="after")
    def _joint_variable_units(self) -> DHJointSpec:
        kind = "angle" if self.type == "revolute" else "length"
        offset = _si(kind, self.offset)
        limits = None
        if self.limits is not None:
            lo, hi = (_si(kind, v) for v in self.limits)
            if not lo < hi:
                raise ValueError(
                    f"limits must be [lower, upper] with lower < upper, found {lo}, {hi}"
                )
            limits = (lo, hi)
        object.__setattr__(self, "offset", offset)
        object.__setattr__(self, "limits", limits)
        return self


class DHSpec(Strict):
    convention: Literal["standard", "modified"]
    joints: list[DHJointSpec] = Field(min_length=1)


class URDFSpec(Strict):
    file: str
    """Path of the URDF file, relative to the machine file."""


class CouplingSpec(Strict):
    """A passive joint that follows others: q[joint] = offset + Σ k · q[master]."""

    joint: Name
    offset: Any = 0.0
    """In the coupled joint's variable: an angle, or a length for a prismatic joint."""
    masters: dict[Name, Number] = Field(min_length=1)


class AttachmentSpec(Strict):
    link: Name
    """The link (body or joint name) the point is fixed to."""
    point: Vector3
    """Position in that link's frame (m)."""


class CylinderBase(Strict):
    name: Name
    joint: Name
    bore: PositiveLength
    rod: PositiveLength
    closed_length: PositiveLength
    stroke: PositiveLength
    eta_m: Efficiency = 1.0
    eta_v: Efficiency = 1.0
    relief_pressure: Pressure | None = None
    return_pressure: NonNegativePressure = 0.0
    count: Annotated[int, Field(ge=1, le=16, strict=True)] = 1
    """Identical cylinders in parallel on this joint (twin lift cylinders: 2)."""

    @model_validator(mode="after")
    def _rod_in_bore(self) -> CylinderBase:
        if not self.rod < self.bore:
            raise ValueError(f"rod ({self.rod} m) must be smaller than bore ({self.bore} m)")
        return self


class CylinderSpec(CylinderBase):
    """A cylinder between a point on the driven joint's parent body and one on its child."""

    type: Literal["cylinder"]
    base_end: AttachmentSpec
    rod_end: AttachmentSpec


class LengthTableSpec(Strict):
    angle: list[Any] = Field(min_length=4)
    length: list[PositiveLength] = Field(min_length=4)


class TableCylinderSpec(CylinderBase):
    """A cylinder whose length is a table of the joint variable (linkages, four-bars)."""

    type: Literal["cylinder_table"]
    table: LengthTableSpec


class MotorSpec(Strict):
    """A hydraulic motor with a gear: slewing and rotator drives."""

    name: Name
    type: Literal["motor"]
    joint: Name
    displacement: Displacement
    gear_ratio: PositiveNumber
    eta_m: Efficiency = 1.0
    eta_v: Efficiency = 1.0
    relief_pressure: Pressure | None = None
    count: Annotated[int, Field(ge=1, le=16, strict=True)] = 1
    """Identical motors on the same gear (twin slew motors: 2)."""


ActuatorSpec = Annotated[CylinderSpec | TableCylinderSpec | MotorSpec, Field(discriminator="type")]


class PumpSpec(Strict):
    """A pump and the actuators it feeds. Give ``max_flow`` or displacement × speed."""

    name: Name
    max_flow: Flow | None = None
    displacement: Displacement | None = None
    speed: Annotated[float, _quantity("turn_rate"), Field(gt=0, le=200)] | None = None
    """Shaft speed, rev/s (``2000 rpm``); above 200 rev/s (12 000 rpm) is taken for a slip."""
    eta_v: Efficiency = 1.0
    relief_pressure: Pressure
    max_power: Power | None = None
    eta_total: Efficiency = 1.0
    load_sensing_margin: NonNegativePressure = 0.0
    feeds: list[Name] = Field(min_length=1)

    @model_validator(mode="after")
    def _flow_given_once(self) -> PumpSpec:
        by_speed = self.displacement is not None and self.speed is not None
        if (self.max_flow is not None) == by_speed:
            raise ValueError("give either 'max_flow' or both 'displacement' and 'speed'")
        return self

    def capacity_flow(self) -> float:
        """Maximum delivered flow in m³/s."""
        if self.max_flow is not None:
            return self.max_flow
        assert self.displacement is not None and self.speed is not None
        return self.displacement * self.speed * self.eta_v


class MachineSpec(Strict):
    name: str = "machine"
    gravity: Acceleration | tuple[Acceleration, Acceleration, Acceleration] = 9.81
    """Magnitude along -z of the base frame, or the full vector (m/s²)."""
    dh: DHSpec | None = None
    urdf: URDFSpec | None = None
    load_link: Name | None = None
    """Link the task's load is fixed to; default: the body of the last joint."""
    couplings: list[CouplingSpec] = []
    actuators: list[ActuatorSpec] = []
    pumps: list[PumpSpec] = []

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


class PathPointSpec(Strict):
    """Target for the load's centre of mass in the base frame, and its yaw about z."""

    name: Name
    position: Vector3
    yaw: Angle | None = None


class TimingSpec(Strict):
    """Either absolute ``times`` (one duration) or ``fractions`` of each of ``durations``."""

    times: Annotated[list[Time], Field(min_length=2)] | None = None
    fractions: Annotated[list[Fraction], Field(min_length=2)] | None = None
    durations: Annotated[list[Duration], Field(min_length=1)] | None = None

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
        raise ValueError(f"{what} must be strictly increasing, found {values}")


class TrajectorySpec(Strict):
    profile: Literal["cubic-via", "quintic", "trapezoidal"] = "cubic-via"
    sample_rate: Frequency = 200.0
    blend_fraction: Annotated[float, Field(gt=0, le=0.5)] = 1.0 / 3.0
    """Trapezoidal only: blend duration as a fraction of the adjacent segment's duration."""


class IKSpec(Strict):
    branch: dict[Name, Literal["positive", "negative"]] = {}
    """Sign a joint must have where the IK has two branches (``{jib: negative}``)."""


class TaskSpec(Strict):
    name: str = "task"
    load: LoadSpec
    path: list[PathPointSpec] = Field(min_length=2)
    timing: TimingSpec
    trajectory: TrajectorySpec = TrajectorySpec()
    ik: IKSpec = IKSpec()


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
    return task


# --- reading files -------------------------------------------------------------------------

_SCHEMAS: tuple[type[BaseModel], ...] = (
    InertiaSpec, MassSpec, BodySpec, DHJointSpec, DHSpec, URDFSpec, CouplingSpec, AttachmentSpec,
    CylinderSpec, TableCylinderSpec, LengthTableSpec, MotorSpec, PumpSpec, MachineSpec,
    LoadSpec, PathPointSpec, TimingSpec, TrajectorySpec, IKSpec, TaskSpec,
)  # fmt: skip
_KNOWN_FIELDS = sorted({name for schema in _SCHEMAS for name in schema.model_fields})
_TAGS = {"cylinder", "cylinder_table", "motor"}


_EXAMPLES = {
    **{kind: example for kind, (_, example) in KINDS.items()},
    "angle": "45 deg",
    "displacement": "80 cm3/rev",
    "turn_rate": "2000 rpm",
    "dimensionless": "0.95",
}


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
        kind = kinds.pop()
        article = "an" if kind[0] in "aeiou" else "a"
        return f"{article} {kind.replace('_', ' ')} such as '{_EXAMPLES[kind]}'"
    if name == "name":
        return "a name such as 'boom'"
    return ""


def _describe(error: dict[str, Any]) -> tuple[str, str]:
    loc = [p for i, p in enumerate(error["loc"]) if not (i > 0 and p in _TAGS)]
    loc = [p for p in loc if not (isinstance(p, str) and "function-" in p)]
    field = format_location(loc)
    kind = error["type"]
    found = error.get("input")
    if kind == "missing":
        expected = _expected(str(loc[-1])) if loc else ""
        return field, "required field is missing" + (f"; expected {expected}" if expected else "")
    if kind == "extra_forbidden":
        name = str(loc[-1]) if loc else "?"
        close = difflib.get_close_matches(name, [f for f in _KNOWN_FIELDS if f != name], n=1)
        if name in _KNOWN_FIELDS:
            hint = " here"
        else:
            hint = f"; did you mean '{close[0]}'?" if close else ""
        return field, f"unknown field '{name}'{hint}"
    message = error["msg"].removeprefix("Value error, ").removeprefix("Assertion failed, ")
    if kind in {"value_error", "assertion_error"}:
        return field, message
    return field, f"{message[0].lower()}{message[1:]}, found {found!r}"


def _input_error(source: str, err: ValidationError) -> InputError:
    errors = err.errors(include_url=False)
    field, problem = _describe(errors[0])
    if len(errors) > 1:
        more = "; ".join(
            f"{f or '(top level)'}: {p}" for f, p in (_describe(e) for e in errors[1:4])
        )
        extra = f" (and {len(errors) - 4} more)" if len(errors) > 4 else ""
        problem += f". Also: {more}{extra}"
    return InputError(source, field, problem)


class _UniqueKeyLoader(getattr(yaml, "CSafeLoader", yaml.SafeLoader)):  # type: ignore[misc]
    """The safe loader (libyaml's when present) that refuses a key given twice in a mapping."""


_MERGE_TAG = "tag:yaml.org,2002:merge"


def _mapping_without_repeats(loader: yaml.SafeLoader, node: yaml.MappingNode) -> dict:
    # Merge keys (`<<: *anchor`) are left to construct_mapping, which flattens them and lets
    # the mapping's own keys override merged ones, as YAML intends.
    seen = set()
    for key_node, _ in node.value:
        if key_node.tag == _MERGE_TAG:
            continue
        key = loader.construct_object(key_node, deep=True)
        try:
            repeated = key in seen
        except TypeError:
            raise yaml.constructor.ConstructorError(
                None, None, "found a list or mapping where a key was expected", key_node.start_mark
            ) from None
        if repeated:
            raise yaml.constructor.ConstructorError(
                None, None, f"the key {key!r} is given twice", key_node.start_mark
            )
        seen.add(key)
    return loader.construct_mapping(node, deep=True)


_UniqueKeyLoader.add_constructor(
    yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _mapping_without_repeats
)


def parse_yaml(text: str, source: str) -> dict[str, Any]:
    """Parse YAML text that must hold a mapping; errors name the line and column."""
    try:
        data = yaml.load(text, Loader=_UniqueKeyLoader)
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None)
        where = f"line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = " ".join(str(getattr(err, "problem", None) or err).split())
        raise InputError(source, where, f"not valid YAML ({problem})") from None
    if not isinstance(data, dict):
        raise InputError(
            source, "", f"expected a YAML mapping at the top, found {type(data).__name__}"
        )
    return data


def _read(path: Path) -> str:
    try:
        return path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError(str(path), "", "file not found") from None
    except (OSError, UnicodeDecodeError) as err:
        raise InputError(str(path), "", f"cannot be read ({err})") from None


def _validate(schema: type[BaseModel], data: dict[str, Any], source: str) -> Any:
    try:
        return schema.model_validate(data)
    except ValidationError as err:
        raise _input_error(source, err) from None
    except (RecursionError, OverflowError, MemoryError) as err:
        raise InputError(source, "", f"could not be read as a file of this kind ({err})") from None


def machine_from_dict(data: dict[str, Any], source: str = "<machine>") -> MachineSpec:
    return _validate(MachineSpec, data, source)


def task_from_dict(data: dict[str, Any], source: str = "<task>") -> TaskSpec:
    return _check_task(_validate(TaskSpec, data, source), source)


def load_machine_spec(path: str | Path) -> MachineSpec:
    path = Path(path)
    return machine_from_dict(parse_yaml(_read(path), str(path)), str(path))


def load_task_spec(path: str | Path) -> TaskSpec:
    path = Path(path)
    return task_from_dict(parse_yaml(_read(path), str(path)), str(path))


EXAMPLE = "loader_crane"


def example_text(name: str) -> str:
    """Text of the built-in example's ``machine.yaml`` or ``task.yaml``."""
    return resources.files("hydrotraj").joinpath(f"examples/{EXAMPLE}/{name}").read_text("utf-8")
