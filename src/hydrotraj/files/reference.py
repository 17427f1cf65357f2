"""The file-format reference, generated from the schema: every field of the machine and task
files with its type, unit kind and bounds, default and a one-line description.

``docs/file-format.md`` is this module's output (``hydrotraj file-format``); a test keeps it
current. Descriptions are the fields' docstrings in :mod:`hydrotraj.files.schema`, or, for the
numbers a study varies, the catalogue's (:mod:`hydrotraj.plant.params`).
"""

from __future__ import annotations

import ast
import functools
import inspect
import itertools
import math
import textwrap
import types
import typing
from collections.abc import Iterator
from dataclasses import dataclass
from functools import partial
from typing import Any, Literal

from pydantic import BaseModel
from pydantic.fields import FieldInfo

from hydrotraj.files import examples, schema
from hydrotraj.plant.params import ParamField
from hydrotraj.units import EXAMPLES, SI_UNITS, Bounds

_NOUNS = {
    "dimensionless": "number",
    "displacement": "displacement per revolution",
    "turn_rate": "shaft speed",
}

INTRO = """\
# File format

hydrotraj reads two YAML files: a **machine file** (the chain of links and joints, the
actuators that drive it, the pumps that feed them) and a **task file** (the load, the path
points, their timing). `hydrotraj example --write DIR` writes the built-in example to start
from. This reference is generated from the schema (`hydrotraj file-format`); a test keeps it
current.

## Units

Every dimensional quantity carries its unit, as a string: `100 mm`, `230 bar`, `125 L/min`,
`45 kW`, `80 cm3/rev`, `2000 rpm`, `45 deg`, `800 kg`, `12 kg m2`, `6 s`, `200 Hz`. A bare
number is refused (`bore: 100` would otherwise be a 100 m bore), except 0 and the plain numbers
(efficiencies, counts, ratios, coupling factors). The usual SI prefixes apply (`mm`, `kN`,
`MPa`); `bar`, `psi`, `L/min`, `gpm`, `rpm`, `deg`, `in`, `lb` are known. No arithmetic:
`2*3 m` is refused. Every quantity is bounded to physically sensible values (the *type* column
gives the bounds); what lies outside is reported as a likely slip of a unit or an exponent.
URDF files keep URDF's own convention (SI numbers, no units).

## Frames

The base frame has z up; gravity acts along -z unless `gravity` gives a vector. A DH row's
centre of mass, box and inertia, and every cylinder pin on that link, are in the row's link
frame, DH frame i:

- `modified` (Craig): frame i sits on joint i's axis (z along it) after the row's `alpha`
  and `a`: it is the frame the joint turns, x along the next row's `a`;
- `standard`: frame i is reached from joint i's axis by the row's `theta`, `d`, `a`, `alpha`:
  it sits on the *next* joint's axis (z along that axis), x along this row's `a`.

A cylinder's `base_end` is on the driven joint's parent link and its `rod_end` on the joint's
own link. The load's centre of mass is in the frame of the load link (the last joint's,
unless `load_link` says otherwise); the path points are in the base frame.

![The frames of the example crane](figures/frames.svg)

*The example crane (modified DH) at boom 30°, jib -60°: each link's frame (x red, z blue),
the bodies' centres of mass (●), the cylinders' pins (○) and the load's centre of mass (■).*
"""


def _excerpt(example: str, name: str, first: str, stop: str | None = None) -> str:
    """The lines of a built-in example's file from the one starting with ``first`` to the one
    before the one starting with ``stop`` (the file's end), as a YAML block: the reference
    quotes the files as shipped, so the two cannot drift apart."""
    lines = examples.example_text(name, example).splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith(first))
    end = len(lines)
    if stop is not None:
        end = next(
            i for i, line in enumerate(lines[start + 1 :], start + 1) if line.startswith(stop)
        )
    body = "\n".join(line.rstrip() for line in lines[start:end]).rstrip()
    return f"```yaml\n{body}\n```"


def _worked_examples() -> str:
    """The hand-written sections on telescopes, path points and four-bars, with the
    examples' files quoted."""
    extension, forestry = "extension_crane", "forestry_crane"
    return (
        TELESCOPES.format(
            rows=_excerpt(extension, "machine.yaml", "    - name: jib", "    - name: rotator"),
            cylinder=_excerpt(
                extension, "machine.yaml", "  - name: extension_cylinder", "  - name: slew_motor"
            ),
        )
        + POINTS.format(
            path=_excerpt(extension, "task.yaml", "path:", "timing:"),
            ik=_excerpt(extension, "task.yaml", "ik:"),
        )
        + FOURBARS.format(
            tilt=_excerpt(
                forestry, "machine.yaml", "  - name: tilt_cylinder", "  - name: extension_"
            ),
        )
    )


TELESCOPES = """\
## Telescopic extensions

A telescopic stage is a `prismatic` DH row with `axis: x`: it slides by q + `offset` along
the x axis of the frame its `a`, `alpha`, `theta` and `d` reach. With `theta` and `alpha` 0
that is the x axis of the row before it, along which that row's link runs: the stage slides
along the boom or jib it extends, and needs no turning of frames (a stage sliding along z
would take theta −90° on the jib, alpha −90° on the stage and theta +90° on the next row).
The stage's body, the pins on it and every row after it are in the stage's frame, so they
move out with it; the next row's `a` is measured from the stage's frame. In a URDF file a
stage is a `<joint type="prismatic">` whose `<axis xyz="1 0 0"/>` runs along its link.

The example loader crane with an extension (`hydrotraj example --write DIR --crane
extension`), its jib, its stage and the row at the stage's tip:

{rows}

- `jib`: the outer tube; its frame's x points along the jib (the next rows' `a`).
- `extension`: slides along the jib's x (`type: prismatic`, `axis: x`), q from 0 m to 1.6 m
  (`limits`, the stage's travel), at most 0.4 m/s (`max_speed`); with `a: 0 m` its frame is
  the jib's at q = 0. Its `body` (the inner stage) is in its own frame, so its centre of mass
  moves out with q.
- `level`: `a: 3.0 m` along the stage's frame: the stage's tip, 3.0 m + q from the jib's
  pivot.

Its cylinder is a `cylinder` whose pins lie on a line along the stage's axis: the same y and z
in the jib's frame and in the stage's (which differ by q along x), so its length is
L = 1.7 m + q and its lever arm exactly 1: its force is the stage's axial drive (the weight
of the stage and all it carries, times the sine of the jib's elevation, plus their
inertia), its flow the piston or annulus area times the extension's speed.

{cylinder}

Several stages are one row each, each with `axis: x` along the one before. Stages driven
**together** by one cylinder (ropes or chains move each stage out as far as the one before
it) are `couplings` of factor 1 (`{{joint: ext2, masters: {{ext1: 1}}}}`) with one cylinder
on the first stage, whose force is, by virtual work, the sum of the stages' axial loads.
Stages with **a cylinder each** are independent joints, each driven by its own; moved **in
sequence**, the task moves one at a time: a path point gives the stage that moves in its
`joints`, and `ik.redundancy: hold` keeps the others where they are. A circuit that sequences
the stages by itself (sequence valves, or parallel cylinders extending in the order of their
loads) is not modelled: the switch from one stage to the next is a kink in each stage's motion,
an infinite acceleration no smooth profile carries.

![The extension crane at its path points](figures/extension.svg)

*The extension crane at S, M and E (`docs/figures/extension.py`), each pose in the vertical
plane through the slew axis and the load: the path points are the load's centre of mass (■);
at S the frames of the jib, the stage (q = 1.2 m along the jib's x) and the level joint.*

"""

POINTS = """\
## What a path point fixes

A path point gives any of `position`, `yaw`, `pitch` and `joints`; together they must fix
every independent joint, each component setting a joint of its own (the IK takes the ranks of
the Jacobian's rows and says what is missing). So a knuckle-boom crane (slew, boom, jib,
rotator) takes the load's position and yaw; with a telescopic extension it has one joint
more, which the point gives beside its position, or a rule keeps:

{path}

{ik}

- `joints` beside a position, yaw or pitch give those joints (here the extension at S and E);
  the IK solves the others. Alone, `joints` give every independent joint.
- `ik.redundancy: {{extension: hold}}`: at a point that does not give the extension, it keeps
  its value from the point before (at M: 1.2 m). At the first point it starts at the middle
  of its limits (0 where it has none) and the verdict's notes say so: give it there to choose.
- A one-joint machine takes the angle its joint sets: a boom on a horizontal pivot its
  `pitch` alone, a slewing column its `yaw` alone; slew and boom, a `yaw` and a `pitch`.
- A point that fixes too little is refused with what would do: an angle that sets a joint,
  or which joints to give beside it (telescopic stages first), or the joint angles. One that
  gives more (a yaw on a machine without a rotator) is accepted only if the extra component
  matches, else the error gives the matching value. One out of reach with joints it gives or
  holds: the error gives values of those joints that reach it.

"""

FOURBARS = """\
## Four-bar linkages as drawn

A `cylinder_fourbar` takes its linkage as a drawing of it gives it: the pins at one pose of
the joint, the brackets' lengths, the rod end's pin and the brackets' bodies in the parent
boom's frame. The example forestry crane's tilt cylinder (`hydrotraj example --write DIR
--crane forestry`):

{tilt}

- `drawn_at`: the tilt joint's value at which the drawing gives the pins (0: the outer boom in
  line with the lift boom).
- `rocker.pivot`, `pin`, `rod_end`: on the lift boom's link, at the drawn pose;
  `coupler.pivot`: on the outer boom's link, in its own frame (where it is pinned to it).
- `pin`: the brackets' common pin. Across the joint axis its distances to the two pivots are
  the brackets' lengths, and its side of the line between them the way the linkage assembles.
- `length`: optional, as a drawing's table gives them. One given must agree with the drawn
  pin to 1e-6 m (else refused at that `length`, with both values); with both given, the loop
  they close at `drawn_at` must meet the drawn pin within 1e-6 m (else refused at `pin`, with
  the distance).
- `rod_end`: where the rod acts, a pin on the `rocker` (or the `coupler`), as drawn; it turns
  with that bracket. Without it, the rod acts at the common pin.
- `frame: parent`: the bracket's `body` (centre of mass and inertia tensor) is given in the
  frame of the link the `pin` is on, at the drawn pose, and converted inside; `frame:
  bracket` (the default) is the bracket's own frame: its origin at its pivot, x towards the
  common pin, z along the joint axis.

![The forestry crane's tilt linkage](figures/fourbar.svg)

*The tilt linkage in the lift boom's frame (`docs/figures/fourbar.py`): the pins as drawn
(tilt 0), the brackets' centres of mass, and the linkage at tilt −90 deg as hydrotraj closes
its loop (faint).*

"""


@dataclass(frozen=True)
class _Section:
    model: type[BaseModel]
    root: str
    paths: list[str]


def _sections(roots: tuple[tuple[str, type[BaseModel]], ...]) -> list[_Section]:
    """Every model reachable from the roots, depth first, each once (under the root it is
    first met in), with the YAML paths it appears at."""
    found: dict[type[BaseModel], _Section] = {}

    def visit(model: type[BaseModel], root: str, path: str) -> None:
        if model in found:
            if path not in found[model].paths:
                found[model].paths.append(path)
            return
        found[model] = _Section(model, root, [path])
        for name, info in model.model_fields.items():
            for inner, suffix in _models_in(info.annotation):
                visit(inner, root, f"{path}.{name}{suffix}".lstrip("."))

    for root, model in roots:
        visit(model, root, "")
    return list(found.values())


def _models_in(annotation: Any, suffix: str = "") -> Iterator[tuple[type[BaseModel], str]]:
    if inspect.isclass(annotation) and issubclass(annotation, BaseModel):
        yield annotation, suffix
        return
    origin = typing.get_origin(annotation)
    if origin is list:
        suffix += "[]"
    elif origin is dict:
        suffix += ".<name>"
    for arg in typing.get_args(annotation):
        yield from _models_in(arg, suffix)


def _anchor(model: type[BaseModel]) -> str:
    return model.__name__.removesuffix("Spec").lower()


def _link(model: type[BaseModel]) -> str:
    return f"[{_anchor(model)}](#{_anchor(model)})"


def _unwrap(annotation: Any, metadata: list[Any]) -> tuple[Any, list[Any]]:
    """The bare type and all its metadata, from Annotated layers and FieldInfo inside them."""
    while typing.get_origin(annotation) is typing.Annotated:
        annotation, *extra = typing.get_args(annotation)
        for item in extra:
            metadata = [*metadata, *(item.metadata if isinstance(item, FieldInfo) else [item])]
    return annotation, metadata


def _catalogue_entry(annotation: Any, metadata: list[Any]) -> ParamField | None:
    for item in metadata:
        if isinstance(item, ParamField):
            return item
    for arg in typing.get_args(annotation):
        entry = _catalogue_entry(*_unwrap(arg, []))
        if entry is not None:
            return entry
    return None


def _quantity(metadata: list[Any]) -> tuple[str, Bounds] | None:
    for item in metadata:
        func = getattr(item, "func", None)
        if isinstance(func, partial) and func.func is schema._si:
            return func.args[0], func.args[1]
        if isinstance(func, partial) and func.func is schema._count:
            return "count", func.args[0]
    return None


def _quantity_text(kind: str, bounds: Bounds) -> str:
    if kind == "count":
        return f"whole number, {bounds.text()}"
    noun = _NOUNS.get(kind, kind)
    example = "" if kind == "dimensionless" else f", e.g. `{EXAMPLES[kind]}`"
    return f"{noun}{example}, {bounds.text()}"


def _length_text(metadata: list[Any]) -> str:
    low = next((m.min_length for m in metadata if hasattr(m, "min_length")), 0)
    high = next((m.max_length for m in metadata if hasattr(m, "max_length")), None)
    if high is None:
        return f" (at least {low})" if low else ""
    return f" ({low} to {high})" if low else f" (at most {high})"


def _comparison_text(metadata: list[Any]) -> str:
    signs = {"gt": ">", "ge": "≥", "lt": "<", "le": "≤"}
    parts = [
        f"{sign} {getattr(item, name):.10g}"
        for item in metadata
        for name, sign in signs.items()
        if getattr(item, name, None) is not None
    ]
    return f", {' and '.join(parts)}" if parts else ""


def type_text(annotation: Any, metadata: list[Any]) -> str:
    """What a field holds, in words: ``"length, e.g. `1.2 m`, between -1 000 m and 1 000 m"``."""
    annotation, metadata = _unwrap(annotation, metadata)
    quantity = _quantity(metadata)
    if quantity is not None:
        return _quantity_text(*quantity)
    described = [m for m in metadata if isinstance(m, str)]
    if described:
        return described[0]
    if inspect.isclass(annotation) and issubclass(annotation, BaseModel):
        return _link(annotation)
    origin, args = typing.get_origin(annotation), typing.get_args(annotation)
    if origin in (typing.Union, types.UnionType):
        options = [a for a in args if a is not type(None)]
        return " or ".join(type_text(a, []) for a in options)
    if origin is Literal:
        return " or ".join(f"`{a}`" for a in args)
    if origin is list:
        return f"list of {type_text(args[0], [])}{_length_text(metadata)}"
    if origin is dict:
        return f"mapping of names to {type_text(args[1], [])}{_length_text(metadata)}"
    if origin is tuple:
        names = {2: "[lower, upper]", 3: "[x, y, z]"}.get(len(args), f"{len(args)} values")
        return f"{names}, each {type_text(args[0], [])}"
    if annotation is str:
        patterned = any(getattr(m, "pattern", None) for m in metadata)
        return "name (a letter or _, then letters, digits, _ or -)" if patterned else "text"
    if annotation is float:
        return f"number{_comparison_text(metadata)}"
    return getattr(annotation, "__name__", str(annotation))


def _default_text(info: FieldInfo, entry: ParamField | None) -> str:
    if info.is_required():
        return "required"
    default = info.get_default(call_default_factory=True)
    if default is None:
        return f"none: {entry.none_means}" if entry is not None and entry.none_means else "none"
    if isinstance(default, BaseModel):
        return "its defaults"
    if default in ([], {}):
        return "none"
    bare, metadata = _unwrap(info.annotation, list(info.metadata))
    quantity = _quantity(metadata) or _first_quantity(bare)
    if isinstance(default, tuple):
        return "[" + ", ".join(_value_text(v, quantity) for v in default) + "]"
    return _value_text(default, quantity)


def _first_quantity(annotation: Any) -> tuple[str, Bounds] | None:
    for arg in typing.get_args(annotation):
        bare, metadata = _unwrap(arg, [])
        found = _quantity(metadata) or _first_quantity(bare)
        if found is not None:
            return found
    return None


def _value_text(value: Any, quantity: tuple[str, Bounds] | None) -> str:
    if isinstance(value, str):
        return f"`{value}`"
    if isinstance(value, bool) or not isinstance(value, int | float):
        return f"`{value}`"
    if quantity is not None and quantity[0] not in ("count", "dimensionless"):
        kind, bounds = quantity
        if value == 0:
            return f"0 {bounds.unit or SI_UNITS[kind]}"
        return bounds.show(value) if bounds.unit else f"{value:.10g} {SI_UNITS[kind]}"
    return f"{value:.10g}" if math.isfinite(value) else str(value)


def _one_line(text: str | None) -> str:
    """Docstring text as one Markdown line: reST's ``code`` becomes `code`."""
    return " ".join((text or "").split()).replace("``", "`").replace("|", "\\|")


@functools.cache
def _attribute_docstrings(model: type) -> dict[str, str]:
    """The docstrings under a model's fields (``bore: ...`` then ``\"\"\"...\"\"\"``), its bases'
    included. Read from the source here, not by pydantic at every start-up (that costs the
    command line ~25 ms for text only this reference shows)."""
    docs: dict[str, str] = {}
    for cls in reversed(model.__mro__):
        if not (inspect.isclass(cls) and issubclass(cls, BaseModel)) or cls is BaseModel:
            continue
        body = ast.parse(textwrap.dedent(inspect.getsource(cls))).body[0].body
        for statement, following in itertools.pairwise(body):
            if (
                isinstance(statement, ast.AnnAssign)
                and isinstance(statement.target, ast.Name)
                and isinstance(following, ast.Expr)
                and isinstance(following.value, ast.Constant)
                and isinstance(following.value.value, str)
            ):
                docs[statement.target.id] = inspect.cleandoc(following.value.value)
    return docs


def _field_row(model: type[BaseModel], name: str, info: FieldInfo) -> str:
    metadata = list(info.metadata)
    entry = _catalogue_entry(info.annotation, metadata)
    description = _attribute_docstrings(model).get(name) or info.description
    if not description and entry is not None:
        description = entry.description.capitalize() + "."
    kind = type_text(info.annotation, metadata)
    return f"| `{name}` | {kind} | {_default_text(info, entry)} | {_one_line(description)} |"


def _section_text(section: _Section) -> str:
    model = section.model
    where = ", ".join(f"`{p}`" for p in section.paths) or "the top level of the file"
    title = "top level" if section.paths == [""] else f"`{section.paths[0]}`"
    tag = model.model_fields.get("type")
    if tag is not None and tag.is_required() and typing.get_origin(tag.annotation) is Literal:
        title += f" with `type: {typing.get_args(tag.annotation)[0]}`"
    lines = [f'<a id="{_anchor(model)}"></a>', "", f"### {title}", ""]
    doc = inspect.cleandoc(model.__doc__ or "")
    if doc and not doc.startswith(model.__name__ + "("):
        lines += [_one_line(doc.split("\n\n")[0]), ""]
    if len(section.paths) > 1:
        lines += [f"Used at {where}.", ""]
    lines += ["| field | type | default | description |", "|---|---|---|---|"]
    lines += [_field_row(model, name, info) for name, info in model.model_fields.items()]
    return "\n".join(lines)


def file_format_reference() -> str:
    """The whole reference, as Markdown."""
    roots = (("Machine file", schema.MachineSpec), ("Task file", schema.TaskSpec))
    sections = _sections(roots)
    parts = [INTRO, _worked_examples()]
    for title, _ in roots:
        parts.append(f"## {title}\n")
        parts += [_section_text(s) + "\n" for s in sections if s.root == title]
    return "\n".join(parts)
