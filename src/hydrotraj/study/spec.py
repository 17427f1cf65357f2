"""The study file: a base machine and task, and the axes to vary; its cases.

```yaml
machine: machine.yaml            # relative to the study file
task: task.yaml
axes:
  - path: task.load.mass         # a load field, a machine parameter, or task.duration
    grid: {from: 200 kg, to: 1600 kg, steps: 15}
  - path: task.duration
    values: [5 s, 6 s, 8 s, 10 s]
  - path: pumps.main_pump.max_flow
    random: {from: 100 L/min, to: 200 L/min, count: 20, seed: 1}
batch: 50                        # cases per Dask task
```

Every axis is checked before any case runs: its path exists, every value it gives passes
the same validation as the files (bounds, units), and it is not empty. The cases are the
product of the axes, numbered in order (the last axis fastest); a case is its number and
its values, SI.

Shapes: an axis's values (K,); cases (C,) = the product of the K.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any

import numpy as np
from pydantic import Field, ValidationError, model_validator

from hydrotraj.case import Case
from hydrotraj.errors import InputError
from hydrotraj.files.build import load_case
from hydrotraj.files.reading import parse_yaml, read_input
from hydrotraj.files.schema import Strict
from hydrotraj.plant.params import ParameterError
from hydrotraj.units import UnitError, bounded_si

MAX_CASES = 1_000_000
"""Cases one study may have."""
MAX_AXIS_VALUES = 100_000
DURATION = "task.duration"
"""The axis path of the total duration."""


class GridSpec(Strict):
    """Equally spaced values from ``from`` to ``to``, both included."""

    start: Any = Field(alias="from")
    """The first value, with its unit (``200 kg``)."""
    stop: Any = Field(alias="to")
    """The last value."""
    steps: Annotated[int, Field(ge=1, le=MAX_AXIS_VALUES, strict=True)]
    """How many values."""


class RandomSpec(Strict):
    """Values drawn uniformly between ``from`` and ``to`` with a seed (reproducible)."""

    start: Any = Field(alias="from")
    """The lowest value, with its unit."""
    stop: Any = Field(alias="to")
    """The highest value."""
    count: Annotated[int, Field(ge=1, le=MAX_AXIS_VALUES, strict=True)]
    """How many values."""
    seed: Annotated[int, Field(ge=0, strict=True)] = 0
    """The random generator's seed."""


class PositionsSpec(Strict):
    """A grid of positions of one path point (the load's centre of mass, base frame)."""

    x: GridSpec
    """Along the base x axis."""
    y: GridSpec
    """Along the base y axis."""
    z: GridSpec | None = None
    """Along the base z axis; none: the path point's own height."""


class AxisSpec(Strict):
    """One varied quantity: its path and exactly one of values, grid, random or positions."""

    path: Annotated[str, Field(min_length=1, max_length=200)]
    """``task.duration``, ``task.load.<field>`` or a machine parameter
    (``actuators.<name>.<field>``, ``pumps.<name>.<field>``)."""
    values: list[Any] | None = Field(default=None, max_length=MAX_AXIS_VALUES)
    """The values, each with its unit."""
    grid: GridSpec | None = None
    """Equally spaced values."""
    random: RandomSpec | None = None
    """Random values."""
    positions: PositionsSpec | None = None
    """A grid of positions, for ``task.path.<point>.position`` (a workspace map)."""

    @model_validator(mode="after")
    def _one_kind(self) -> AxisSpec:
        kinds = ("values", "grid", "random", "positions")
        given = [k for k in kinds if getattr(self, k) is not None]
        if len(given) != 1:
            raise ValueError("give exactly one of 'values', 'grid', 'random' or 'positions'")
        if self.values is not None and not self.values:
            raise ValueError("'values' is empty: give at least one value")
        return self


class StudySpec(Strict):
    """A study file."""

    machine: str
    """The machine file, relative to the study file."""
    task: str
    """The task file, relative to the study file."""
    axes: list[AxisSpec] = Field(min_length=1, max_length=8)
    """The quantities to vary; the cases are their product."""
    batch: Annotated[int, Field(ge=1, le=10_000, strict=True)] = 50
    """Cases per Dask task."""


@dataclass(frozen=True)
class Axis:
    """A checked axis: its path (as the study names it), the parameter path it sets (None
    for the duration and for positions), the path point whose position it sets (None
    otherwise), and its (K,) values in SI (positions: (x, y, z) in m)."""

    path: str
    parameter: str | None
    values: tuple
    target: str | None = None

    @property
    def column(self) -> str:
        """Its column in the results (``task.load.mass`` -> ``load.mass``); a position
        axis has three (:attr:`columns`), this is the first."""
        return self.columns[0]

    @property
    def columns(self) -> tuple[str, ...]:
        if self.target is not None:
            return tuple(f"{self.target}.{c}" for c in "xyz")
        return (self.parameter or "duration_s",)

    @property
    def is_duration(self) -> bool:
        return self.parameter is None and self.target is None


@dataclass(frozen=True, eq=False)
class Study:
    """A checked study: the base case, the axes, the batch size, where it came from."""

    case: Case
    axes: tuple[Axis, ...]
    batch: int
    source: str

    @property
    def count(self) -> int:
        return math.prod(len(a.values) for a in self.axes)

    def case_values(self, number: int) -> tuple[float, ...]:
        """The axes' values of case ``number`` (the last axis fastest)."""
        values = []
        for axis in reversed(self.axes):
            number, i = divmod(number, len(axis.values))
            values.append(axis.values[i])
        return tuple(reversed(values))


def _si(value: Any, kind: str, bounds, where: str, source: str) -> float:
    try:
        return bounded_si(value, kind, bounds, unit_required=True)
    except UnitError as err:
        raise InputError(source, where, str(err)) from None


def _position_axis(spec: AxisSpec, index: int, case: Case, source: str) -> Axis:
    """``task.path.<point>.position`` over a grid of positions."""
    from hydrotraj.plant.params import LENGTH as LENGTH_BOUNDS

    where = f"axes[{index}]"
    parts = spec.path.split(".")
    names = [t.name for t in case.task.targets]
    if len(parts) != 4 or parts[:2] != ["task", "path"] or parts[3] != "position":
        raise InputError(source, f"{where}.path", "positions are for task.path.<point>.position")
    if parts[2] not in names:
        raise InputError(
            source, f"{where}.path", f"no path point {parts[2]!r}; the task has {', '.join(names)}"
        )
    target = case.task.targets[names.index(parts[2])]
    if target.position is None:
        raise InputError(source, f"{where}.path", f"path point {target.name} gives joint angles")
    assert spec.positions is not None
    grids = [g for g in (spec.positions.x, spec.positions.y, spec.positions.z) if g is not None]
    count = math.prod(g.steps for g in grids)
    if count > MAX_AXIS_VALUES:
        raise InputError(
            source, f"{where}.positions", f"{count:,} positions; at most {MAX_AXIS_VALUES:,}"
        )
    coordinates = []
    for axis, grid in zip(
        "xyz", (spec.positions.x, spec.positions.y, spec.positions.z), strict=True
    ):
        if grid is None:
            coordinates.append([target.position[2]])
            continue
        at = f"{where}.positions.{axis}"
        lo = _si(grid.start, "length", LENGTH_BOUNDS, f"{at}.from", source)
        hi = _si(grid.stop, "length", LENGTH_BOUNDS, f"{at}.to", source)
        coordinates.append(list(np.linspace(lo, hi, grid.steps)))
    values = tuple(
        (float(x), float(y), float(z))
        for x in coordinates[0]
        for y in coordinates[1]
        for z in coordinates[2]
    )
    _distinct(values, f"{where}.positions", source)
    return Axis(spec.path, None, values, target.name)


def _axis(spec: AxisSpec, index: int, case: Case, source: str) -> Axis:
    where = f"axes[{index}]"
    if spec.positions is not None:
        return _position_axis(spec, index, case, source)
    if spec.path.endswith(".position"):
        raise InputError(source, f"{where}", "a path point's position is varied by 'positions'")
    if spec.path in (DURATION, "task.durations"):
        from hydrotraj.files.schema import DURATION as DURATION_BOUNDS

        kind, bounds, parameter = "time", DURATION_BOUNDS, None
    else:
        parameter = spec.path.removeprefix("task.")
        if spec.path.startswith("load."):
            raise InputError(source, f"{where}.path", "a load field is 'task.load.<field>'")
        try:
            entry = case.params.field(parameter)
        except ParameterError as err:
            raise InputError(source, f"{where}.path", err.problem) from None
        except KeyError:
            raise InputError(
                source, f"{where}.path", f"{spec.path} is not a number a study can vary"
            ) from None
        if entry.kind in ("count",) or parameter.startswith(("load.com", "load.box")):
            raise InputError(source, f"{where}.path", f"{spec.path} is not a number to sweep")
        kind, bounds = entry.kind, entry.bounds
    if spec.values is not None:
        values = [
            _si(v, kind, bounds, f"{where}.values[{i}]", source) for i, v in enumerate(spec.values)
        ]
    else:
        ranged = spec.grid or spec.random
        assert ranged is not None
        name = "grid" if spec.grid is not None else "random"
        lo = _si(ranged.start, kind, bounds, f"{where}.{name}.from", source)
        hi = _si(ranged.stop, kind, bounds, f"{where}.{name}.to", source)
        if spec.grid is not None:
            values = list(np.linspace(lo, hi, spec.grid.steps))
        else:
            assert spec.random is not None
            rng = np.random.default_rng(spec.random.seed)
            values = list(rng.uniform(min(lo, hi), max(lo, hi), spec.random.count))
    _distinct(tuple(values), where, source)
    if parameter is not None:
        for i, value in enumerate(values):
            try:
                case.params.replace(parameter, float(value))
            except ParameterError as err:
                raise InputError(source, f"{where}.values[{i}]", err.problem) from None
    return Axis(spec.path, parameter, tuple(float(v) for v in values))


def _distinct(values: tuple, where: str, source: str) -> None:
    """An axis whose values repeat would run the same cases twice."""
    if len(set(values)) != len(values):
        raise InputError(source, where, "its values repeat; give each value once")


def _field(loc: tuple) -> str:
    """pydantic's location as the project writes fields: ``axes[0].grid.steps``."""
    text = ""
    for part in loc:
        text += f"[{part}]" if isinstance(part, int) else (f".{part}" if text else str(part))
    return text


def load_study(path: Path) -> Study:
    """Read and check a study file, its machine and its task.

    Raises:
        InputError: the file, a field and what was expected (before any case runs).
    """
    source = str(path)
    text, study_file = read_input(path, "study")
    data = parse_yaml(text, source)
    try:
        spec = StudySpec.model_validate(data)
    except ValidationError as err:
        first = err.errors()[0]
        raise InputError(source, _field(first["loc"]), first["msg"]) from None
    base = path.resolve().parent
    for field in ("machine", "task"):
        given = base / getattr(spec, field)
        if not given.is_file():
            raise InputError(source, field, f"expected a {field} file, found no file {given}")
    # The count first: a study over the cap is refused before any value is validated.
    count = math.prod(_value_count(a, i, source) for i, a in enumerate(spec.axes))
    if count > MAX_CASES:
        raise InputError(source, "axes", f"{count:,} cases; a study runs at most {MAX_CASES:,}")
    case = load_case(base / spec.machine, base / spec.task)
    case = dataclasses.replace(case, inputs=(study_file, *case.inputs))
    axes = tuple(_axis(a, i, case, source) for i, a in enumerate(spec.axes))
    if sum(a.is_duration for a in axes) > 1:
        raise InputError(source, "axes", "the duration is varied by one axis at most")
    if len({a.path for a in axes}) != len(axes):
        raise InputError(source, "axes", "each path is varied by one axis only")
    return Study(case, axes, spec.batch, source)


def _value_count(spec: AxisSpec, index: int, source: str) -> int:
    """How many values an axis gives, from its spec alone (nothing validated yet).

    Raises:
        InputError: a grid of more than :data:`MAX_AXIS_VALUES` positions.
    """
    if spec.values is not None:
        return len(spec.values)
    if spec.grid is not None:
        return spec.grid.steps
    if spec.random is not None:
        return spec.random.count
    assert spec.positions is not None
    grids = (spec.positions.x, spec.positions.y, spec.positions.z)
    count = math.prod(g.steps for g in grids if g is not None)
    if count > MAX_AXIS_VALUES:
        raise InputError(
            source, f"axes[{index}].positions", f"{count:,} positions; at most {MAX_AXIS_VALUES:,}"
        )
    return count
