"""The machine and the task as read, as tables of text in the units engineers read.

Pure: strings from a :class:`~hydrotraj.case.Case`, nothing printed or written. Every value
is the case's own (SI, as the files gave it once units were read) converted to its display
unit, with ten significant digits, so a table shows the file's numbers: ``bore: 100 mm`` is
``100`` under ``bore (mm)``, ``max_flow: 125 L/min`` is ``125`` under ``max_flow (L/min)``.
The parameter columns come from the field catalogue of :mod:`hydrotraj.plant.params`, so a
new parameter appears here by itself; their headers are the files' field names.
Pressures in bar, flows in L/min, powers in kW, angles in deg (:data:`hydrotraj.units.DISPLAY`);
cylinder sizes and prismatic joints in mm; masses in kg, positions in m.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from hydrotraj.plant.params import (
    CYLINDER_FIELDS,
    INERTIA_FIELDS,
    LOAD_FIELDS,
    MOTOR_FIELDS,
    PUMP_FIELDS,
    ParamField,
)
from hydrotraj.units import DISPLAY, to_si

if TYPE_CHECKING:
    from hydrotraj.case import Case
    from hydrotraj.plant.params import LoadParams, Params
    from hydrotraj.plant.plant import Plant

SIGNIFICANT = 10
"""Digits shown: enough for any value written in a file, few enough to hide round-off."""
DERIVED = 4
"""Significant digits of a value computed from the file's (a box's inertia: 123.958333 kg·m²
is shown 124): what the inputs mean, not the arithmetic's digits."""
NONE_TEXT = "none"
"""A limit or speed that is not given (unlimited)."""

_PRETTY_UNITS = {"cm3/rev": "cm³/rev", "kg m2": "kg·m²"}
_DEG = DISPLAY["angle"][1]
_MM = 1e3


@dataclass(frozen=True)
class InputTable:
    """One titled table of text cells: ``head`` has one cell per column, each row as many.

    ``note``: a line that says how to read it (frames, what a blank means); may be empty.
    """

    title: str
    head: tuple[str, ...]
    rows: tuple[tuple[str, ...], ...]
    note: str = ""


def input_tables(case: Case, durations_s: Sequence[float] | None = None) -> list[InputTable]:
    """The machine's tables (overview, joints, bodies, cylinders, motors, pumps), then the
    task's (load, path points, timing and trajectory) for the durations run (None: the
    task's); a section without items is left out."""
    tables = machine_tables(case) + task_tables(case, durations_s)
    return [t for t in tables if t.rows]


# --- numbers ----------------------------------------------------------------------------------


def number(value: float, digits: int = SIGNIFICANT) -> str:
    """A display value as text: ``100``, ``0.95``, ``2.4``; ten significant digits, so a
    file's value comes back as written and round-off (``100.00000000000001``) does not show;
    ``digits`` fewer for what is computed from the file's values (:data:`DERIVED`)."""
    if not math.isfinite(value):
        return NONE_TEXT
    return f"{float(value) + 0.0:.{digits}g}"  # + 0.0: no "-0"


def numbers(values: Iterable[float], factor: float = 1.0, digits: int = SIGNIFICANT) -> str:
    """``0, 0, 0.9``: a vector in a display unit (SI values times ``factor``); a component
    below 1e-12 of the largest is round-off of a frame change (3.06e-18) and shown as 0."""
    scaled = [v * factor for v in values]
    tiny = 1e-12 * max((abs(v) for v in scaled), default=0.0)
    return ", ".join(number(0.0 if abs(v) < tiny else v, digits) for v in scaled)


def field_unit(field: ParamField, section: str) -> tuple[str, float]:
    """(unit shown, factor: SI × factor = shown) of a parameter field."""
    if field.kind in ("count", "dimensionless"):
        return "", 1.0
    if field.kind == "length" and section == "actuators":
        return "mm", _MM  # cylinder sizes as on a data sheet
    if field.kind in DISPLAY:
        return DISPLAY[field.kind]
    unit = field.bounds.unit  # kg, cm3/rev, rpm: the unit the files' bounds are written in
    return _PRETTY_UNITS.get(unit, unit), 1.0 / to_si(f"1 {unit}", field.kind)


def _field_head(field: ParamField, section: str) -> str:
    unit, _ = field_unit(field, section)
    return f"{field.name} ({unit})" if unit else field.name


def _field_cell(field: ParamField, section: str, value: object) -> str:
    """A parameter's value in its display unit; an optional one not given says what it
    means (``its pump's relief pressure``, ``unlimited``)."""
    if value is None:
        return field.none_means or "—"
    if field.kind == "count":
        return str(value)
    _, factor = field_unit(field, section)
    if isinstance(value, tuple):
        return numbers(value, factor)
    return number(float(value) * factor)  # type: ignore[arg-type]


def joint_quantity(kind: str, value: float, rate: bool = False, accel: bool = False) -> str:
    """A joint position (or speed, with ``rate``; acceleration, with ``accel``) with its unit:
    ``85 deg``, ``250 mm``, ``30 deg/s``, ``20 deg/s²``; ``none`` where unlimited."""
    if not math.isfinite(value):
        return NONE_TEXT
    unit, factor = ("deg", _DEG) if kind == "revolute" else ("mm", _MM)
    per = "/s²" if accel else "/s" if rate else ""
    return f"{number(value * factor)} {unit}{per}"


# --- the machine ------------------------------------------------------------------------------


def machine_tables(case: Case) -> list[InputTable]:
    """Overview, joints, bodies, cylinders, motors and pumps of the case's machine."""
    return machine_tables_of(case.plant, case.params, case.machine_source)


def machine_tables_of(plant: Plant, params: Params, source: str) -> list[InputTable]:
    """:func:`machine_tables` of a machine without a task: its plant, its parameters and
    the file it was read from."""
    return [
        _machine_table(plant, source),
        _joints_table(plant),
        _dh_table(plant),
        _bodies_table(plant),
        _actuator_table(plant, params, cylinders=True),
        _actuator_table(plant, params, cylinders=False),
        _pumps_table(plant, params),
    ]


def load_table(load: LoadParams | None) -> InputTable:
    """The load as read (none: the bare machine)."""
    return _load_table(load)


def _machine_table(plant: Plant, source: str) -> InputTable:
    gravity = np.asarray(plant.chain.model.gravity.linear, dtype=float)
    rows = (
        ("name", plant.name),
        ("read from", source),
        ("joints", f"{plant.chain.nq} ({len(plant.coupling.independent)} driven)"),
        ("load link", plant.load_link),
        ("gravity (m/s²)", numbers(gravity)),
    )
    return InputTable("Machine", ("item", "value"), rows)


def _joint_role(plant: Plant, k: int) -> str:
    """What moves joint ``k``: its actuator, the joints it follows, or its linkage."""
    name = plant.chain.joint_names[k]
    if k in plant.coupling.independent:
        drivers = [a.name for a in plant.actuators if a.joint == name]
        return f"driven by {', '.join(drivers)}" if drivers else "not driven"
    for linkage in plant.linkages:
        if k in (linkage.rocker, linkage.coupler):
            return f"bracket of {linkage.actuator}'s four-bar linkage"
    return "follows " + _coupling_text(plant, k)


def _coupling_text(plant: Plant, k: int) -> str:
    """``-1 × boom - 1 × jib``, plus the offset if any: joint k's row of q = q0 + G q_ind."""
    chain, coupling = plant.chain, plant.coupling
    text = ""
    for column, j in enumerate(coupling.independent):
        factor = float(coupling.G[k, column])
        if factor == 0.0:
            continue
        term = f"{number(abs(factor))} × {chain.joint_names[j]}"
        if not text:
            text = f"-{term}" if factor < 0 else term
        else:
            text += f" - {term}" if factor < 0 else f" + {term}"
    offset = float(coupling.q0[k])
    if offset != 0.0 or not text:
        shown = joint_quantity(chain.joint_kinds[k], abs(offset))
        text += f" {'-' if offset < 0 else '+'} {shown}" if text else shown
    return text


def _joints_table(plant: Plant) -> InputTable:
    chain = plant.chain
    unlimited = np.full(chain.nq, math.inf)
    speeds = chain.max_speeds if chain.max_speeds is not None else unlimited
    accels = chain.max_accelerations if chain.max_accelerations is not None else unlimited
    # The acceleration column only where a joint has a limit: most machines give none.
    with_accel = bool(np.isfinite(accels).any())
    rows = tuple(
        (
            name,
            kind,
            joint_quantity(kind, float(chain.limits[k, 0])),
            joint_quantity(kind, float(chain.limits[k, 1])),
            joint_quantity(kind, float(speeds[k]), rate=True),
            *((joint_quantity(kind, float(accels[k]), accel=True),) if with_accel else ()),
            _joint_role(plant, k),
        )
        for k, (name, kind) in enumerate(zip(chain.joint_names, chain.joint_kinds, strict=True))
    )
    head = ("joint", "kind", "lower limit", "upper limit", "max speed")
    return InputTable(
        "Joints",
        (*head, *(("max acceleration",) if with_accel else ()), "moved by"),
        rows,
        "Revolute joints in deg, prismatic ones in mm; none: unlimited.",
    )


def _dh_table(plant: Plant) -> InputTable:
    """The Denavit-Hartenberg table the chain was built from (none for a URDF machine)."""
    if plant.chain.dh is None:
        return InputTable("Denavit-Hartenberg table", ("joint",), ())
    convention, dh_rows = plant.chain.dh
    rows = tuple(
        (
            row.name,
            row.kind if row.axis == "z" else f"{row.kind} along x",
            number(row.a),
            number(row.alpha * _DEG),
            number(row.d),
            number(row.theta * _DEG),
            joint_quantity(row.kind, row.offset),
        )
        for row in dh_rows
    )
    head = ("joint", "kind", "a (m)", "alpha (deg)", "d (m)", "theta (deg)", "offset")
    note = (
        "Modified (Craig): Rx(alpha) Tx(a) Rz(theta + q) Tz(d)."
        if convention == "modified"
        else "Standard: Rz(theta + q) Tz(d) Tx(a) Rx(alpha)."
    )
    return InputTable(f"Denavit-Hartenberg table ({convention})", head, rows, note)


def _bodies_table(plant: Plant) -> InputTable:
    """Each joint's rigid body: the links that move with it (merged, as the model holds
    them), their mass, centre of mass and inertia in the first link's frame."""
    model = plant.chain.model
    rows = []
    for jid in range(1, model.njoints):
        # The links (BODY frames), not the joints' own frames.
        frames = [f for f in model.frames if f.parentJoint == jid and f.type == pin.FrameType.BODY]
        inertia = model.inertias[jid]
        com = np.asarray(inertia.lever, dtype=float)
        rotation = np.eye(3)
        if frames:
            com = np.asarray(frames[0].placement.actInv(com), dtype=float)
            rotation = np.asarray(frames[0].placement.rotation, dtype=float)
        about_com = rotation.T @ np.asarray(inertia.inertia, dtype=float) @ rotation
        names = ", ".join(f.name for f in frames) or model.names[jid]
        rows.append(
            (
                names,
                model.names[jid],
                number(float(inertia.mass)),
                numbers(com),
                numbers(np.diag(about_com), digits=DERIVED),
                numbers(about_com[[0, 0, 1], [1, 2, 2]], digits=DERIVED),
            )
        )
    head = (
        "body", "moves with joint", "mass (kg)", "com x, y, z (m)",
        "inertia xx, yy, zz (kg·m²)", "products xy, xz, yz (kg·m²)",
    )  # fmt: skip
    return InputTable(
        "Links and bodies",
        head,
        tuple(rows),
        "Centre of mass and inertia (about the centre of mass) in the body's own frame; links "
        "fixed to each other are one body.",
    )


def _actuator_table(plant: Plant, params: Params, cylinders: bool) -> InputTable:
    fields = CYLINDER_FIELDS if cylinders else MOTOR_FIELDS
    head = ["name", "type", "joint", "fed by"] if cylinders else ["name", "joint", "fed by"]
    head += [_field_head(f, "actuators") for f in fields.values()]
    rows = []
    for layout, values in zip(plant.actuators, params.actuators, strict=True):
        if (layout.kind == "motor") == cylinders:
            continue
        pump = plant.pump_of(layout.name)
        cells = [layout.name, layout.kind] if cylinders else [layout.name]
        cells += [layout.joint, pump.name if pump is not None else "no pump"]
        cells += [_field_cell(f, "actuators", values.value(n)) for n, f in fields.items()]
        rows.append(tuple(cells))
    title = "Cylinders" if cylinders else "Motors"
    return InputTable(title, tuple(head), tuple(rows))


def _pumps_table(plant: Plant, params: Params) -> InputTable:
    head = ("name", *(_field_head(f, "pumps") for f in PUMP_FIELDS.values()), "feeds")
    rows = tuple(
        (
            values.name,
            *(_field_cell(f, "pumps", values.value(n)) for n, f in PUMP_FIELDS.items()),
            ", ".join(layout.feeds),
        )
        for layout, values in zip(plant.pumps, params.pumps, strict=True)
    )
    return InputTable("Pumps", head, rows)


# --- the task ---------------------------------------------------------------------------------


def task_tables(case: Case, durations_s: Sequence[float] | None = None) -> list[InputTable]:
    """Load, path points, timing and trajectory of the case's task, for the durations run
    (None: the task's own)."""
    run = tuple(case.task.durations_s if durations_s is None else durations_s)
    return [_load_table(case.params.load), _points_table(case, run), _timing_table(case, run)]


def _load_table(load: LoadParams | None) -> InputTable:
    if load is None:
        return InputTable("Load", ("load",), (("none: the bare machine",),))
    head = ["name", *(_field_head(f, "load") for f in LOAD_FIELDS.values())]
    cells = [load.name, *(_field_cell(f, "load", load.value(n)) for n, f in LOAD_FIELDS.items())]
    head.append("inertia (kg·m²)")
    if load.inertia_kgm2 is None:
        cells.append("that of the box")
    else:
        pairs = zip(INERTIA_FIELDS, load.inertia_kgm2, strict=True)
        cells.append(", ".join(f"{k} {number(v)}" for k, v in pairs))
    return InputTable(
        "Load",
        tuple(head),
        (tuple(cells),),
        "Centre of mass in the load link's frame; inertia about the centre of mass.",
    )


def _points_table(case: Case, durations_s: Sequence[float]) -> InputTable:
    task, plant = case.task, case.plant
    kinds = dict(zip(plant.independent_names, plant.independent_kinds, strict=True))
    rows = []
    for target, fraction in zip(task.targets, task.fractions, strict=True):
        yaw, pitch = target.yaw, target.pitch
        joints = ", ".join(
            f"{name} {joint_quantity(kinds.get(name, 'revolute'), value)}"
            for name, value in target.joints or ()
        )
        rows.append(
            (
                target.name,
                "—" if target.position is None else numbers(target.position),
                "—" if yaw is None else number(yaw * _DEG),
                "—" if pitch is None else number(pitch * _DEG),
                joints or "—",
                number(fraction),
                numbers(fraction * d for d in durations_s),
            )
        )
    head = (
        "point", "position x, y, z (m)", "yaw (deg)", "pitch (deg)", "joints", "fraction",
        f"instant at T = {numbers(durations_s)} s (s)",
    )  # fmt: skip
    return InputTable(
        "Path points",
        head,
        tuple(rows),
        f"Positions of {_load_point_words(case)} in the base frame; "
        "fraction: the point's instant as a fraction of the duration.",
    )


def _load_point_words(case: Case) -> str:
    """What the path points' positions are of: the load's centre of mass, or with no load
    the load link's origin."""
    if case.params.load is None:
        return f"the load link's origin ({case.plant.load_link}; the task has no load)"
    return "the load's centre of mass"


def _timing_table(case: Case, durations_s: Sequence[float]) -> InputTable:
    task = case.task
    rows: list[tuple[str, str]] = [
        ("name", task.name),
        ("read from", case.task_source),
        ("durations in the task (s)", numbers(task.durations_s)),
    ]
    if tuple(durations_s) != tuple(task.durations_s):
        rows.append(("durations run (s)", numbers(durations_s)))
    rows += [
        ("profile", task.profile),
        ("sample rate (Hz)", number(task.sample_rate_hz)),
    ]
    if task.profile in ("trapezoidal", "s-curve"):
        rows.append(("blend fraction", number(task.blend_fraction)))
    rows.append(("IK branch", _branch_text(task.branch)))
    if task.redundancy:
        rows.append(("IK redundancy", _branch_text(task.redundancy)))
    return InputTable("Task, timing and trajectory", ("item", "value"), tuple(rows))


def _branch_text(branch: Sequence[tuple[str, str]]) -> str:
    return ", ".join(f"{joint}: {sign}" for joint, sign in branch) or "none given"
