"""A motion made elsewhere, as a CSV file: a logged motion of a real crane, another planner's.

One row per sample; a header row names the columns: ``t`` and ``q.<joint>`` for every
independent joint of the machine, optionally ``qd.<joint>`` and ``qdd.<joint>`` (all of them
or none). A column name may carry its unit in brackets, ``t [ms]``, ``q.slew [deg]``,
``q.extension [mm]``; without one it is SI (s, rad or m, rad/s or m/s, rad/s² or m/s²).
Other columns are ignored, so a ``timeseries.csv`` written by hydrotraj reads back as it is.

Bounded like every input: a regular file of at most :data:`MAX_MOTION_BYTES`, at most
:data:`~hydrotraj.motion.trajectory.MAX_SAMPLES` rows; every value finite; the instants
non-decreasing (strictly increasing where only positions are given, since the motion is
then a spline through them).

Shapes: t (N,); q, qd, qdd (N, n_ind) in the machine's order of independent joints.
"""

from __future__ import annotations

import csv
import io
import math
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from hydrotraj.errors import InputError
from hydrotraj.files.provenance import InputFile, input_file
from hydrotraj.files.reading import decode_text, read_bytes
from hydrotraj.motion.trajectory import MAX_SAMPLES
from hydrotraj.plant.plant import Plant
from hydrotraj.text import shown
from hydrotraj.units import ANGLE, LENGTH, TIME, Dims, UnitError, parse_quantity

MAX_MOTION_BYTES = 64_000_000
"""A motion file's size at most: 200 000 rows of a dozen columns fit many times over."""

ORDERS = ("q", "qd", "qdd")
_HEADER = re.compile(r"^\s*(?P<name>[^\[\]]*?)\s*(?:\[(?P<unit>[^\[\]]*)\])?\s*$")


@dataclass(frozen=True, eq=False)
class GivenMotion:
    """A motion as a file gave it, in SI, the machine's independent joints in order.

    Attributes:
        source: the file's path as given.
        t: (N,) instants (s), as in the file (not necessarily from 0).
        q: (N, n_ind) positions (rad or m); qd, qdd: rates and accelerations, or None
            where the file gives only positions.
        read: the file's record (path, size, sha256).
    """

    source: str
    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray | None
    qdd: np.ndarray | None
    read: InputFile


def _dims(order: str, kind: str) -> Dims:
    """The dimensions of a joint column: an angle or a length, per second^order."""
    base = ANGLE if kind == "revolute" else LENGTH
    per_second = ORDERS.index(order)
    return (base[0], base[1], -per_second, base[3])


def _unit_factor(unit: str | None, expected: Dims, source: str, column: str) -> float:
    """SI per unit of a column's bracketed unit (1 without one)."""
    if unit is None or not unit.strip():
        return 1.0
    try:
        factor, dims, _ = parse_quantity(f"1 {unit.strip()}")
    except UnitError as err:
        raise InputError(source, column, f"cannot read its unit: {err}") from None
    if dims != expected:
        raise InputError(source, column, f"its unit {shown(unit)} is not of this column's kind")
    return factor


def _columns(header: list[str], source: str) -> dict[str, tuple[int, str | None]]:
    """Column name -> (index, unit or None); a name given twice is an error."""
    found: dict[str, tuple[int, str | None]] = {}
    for index, cell in enumerate(header):
        match = _HEADER.match(cell)
        name, unit = (match.group("name"), match.group("unit")) if match else (cell, None)
        if name in found:
            raise InputError(source, name, "is given twice in the header")
        found[name] = (index, unit)
    return found


def read_motion_csv(path: str | Path, plant: Plant) -> GivenMotion:
    """The motion in a CSV file for ``plant``'s independent joints (see the module docstring).

    Raises:
        InputError: naming the file, the column (``q.boom``) or the row, and what was
            expected.
    """
    source = str(path)
    raw = read_bytes(path, limit=MAX_MOTION_BYTES)
    text = decode_text(raw, path)
    rows = csv.reader(io.StringIO(text))
    header = next(rows, None)
    if not header:
        raise InputError(source, "", "is empty; expected a header row such as 't,q.slew,...'")
    columns = _columns(header, source)
    names, kinds = plant.independent_names, plant.independent_kinds
    wanted = [("t", "t", TIME)]
    missing = [f"q.{n}" for n in names if f"q.{n}" not in columns]
    if "t" not in columns or missing:
        absent = (["t"] if "t" not in columns else []) + missing
        raise InputError(
            source,
            absent[0],
            f"missing: the file needs the columns t and q.<joint> of every independent joint "
            f"({', '.join(f'q.{n}' for n in names)}); missing {', '.join(absent)}",
        )
    orders = ["q"]
    for order in ("qd", "qdd"):
        given = [f"{order}.{n}" in columns for n in names]
        if any(given) and not all(given):
            absent = next(f"{order}.{n}" for n, g in zip(names, given, strict=True) if not g)
            raise InputError(source, absent, f"missing: give {order} for every joint or none")
        if all(given):
            orders.append(order)
    if orders == ["q", "qd"]:
        raise InputError(
            source,
            f"qdd.{names[0]}",
            "missing: with rates, give the accelerations too (or positions alone, which a "
            "spline then differentiates)",
        )
    for order in orders:
        for name, kind in zip(names, kinds, strict=True):
            wanted.append((f"{order}.{name}", f"{order}.{name}", _dims(order, kind)))
    factors = [_unit_factor(columns[column][1], dims, source, column) for column, _, dims in wanted]
    indices = [columns[column][0] for column, _, _ in wanted]
    values = _read_values(rows, indices, [w[0] for w in wanted], source)
    values *= np.asarray(factors)[None, :]
    return _given(source, values, len(names), orders, input_file("motion", source, raw))


def _read_values(rows, indices: list[int], names: list[str], source: str) -> np.ndarray:
    """(N, C) the wanted columns of every data row as floats, bounded and finite."""
    width = max(indices) + 1
    data: list[list[float]] = []
    for line, row in enumerate(rows, start=2):
        if not row or all(not cell.strip() for cell in row):
            continue
        if len(data) >= MAX_SAMPLES:
            raise InputError(source, "", f"has more than {MAX_SAMPLES:,} rows")
        if len(row) < width:
            raise InputError(
                source, f"row {line}", f"has {len(row)} values; the header names {width}"
            )
        parsed = []
        for index, name in zip(indices, names, strict=True):
            try:
                value = float(row[index])
            except ValueError:
                raise InputError(
                    source, f"row {line}", f"{name}: expected a number, found {shown(row[index])}"
                ) from None
            if not math.isfinite(value):
                raise InputError(source, f"row {line}", f"{name}: expected a finite number")
            parsed.append(value)
        data.append(parsed)
    if len(data) < 2:
        raise InputError(source, "", "holds fewer than two samples")
    return np.array(data, dtype=float)


def _given(
    source: str, values: np.ndarray, n: int, orders: list[str], read: InputFile
) -> GivenMotion:
    t = values[:, 0]
    steps = np.diff(t)
    strict = orders == ["q"]
    bad = np.flatnonzero(steps <= 0 if strict else steps < 0)
    if bad.size:
        first = int(bad[0])
        between = f"({t[first]:g} s, then {t[first + 1]:g} s)"
        problem = (
            f"t: instants must increase {between}; positions alone are joined by a spline, "
            "which needs distinct instants"
            if strict
            else f"t: instants must not decrease {between}"
        )
        raise InputError(source, f"row {first + 3}", problem)  # the header is row 1
    blocks = {order: values[:, 1 + i * n : 1 + (i + 1) * n] for i, order in enumerate(orders)}
    return GivenMotion(source, t, blocks["q"], blocks.get("qd"), blocks.get("qdd"), read)


def motion_csv_text(
    t: np.ndarray, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray, plant: Plant
) -> str:
    """A motion in the form :func:`read_motion_csv` reads: a header ``t,q.<joint>…,
    qd.<joint>…,qdd.<joint>…`` of the plant's independent joints, SI (s, rad or m), one row
    per sample at full precision; t (N,), q, qd, qdd (N, n_ind)."""
    names = plant.independent_names
    header = ["t"] + [f"{order}.{name}" for order in ORDERS for name in names]
    table = np.column_stack([t, q, qd, qdd])
    out = io.StringIO()
    out.write(",".join(header) + "\n")
    np.savetxt(out, table, delimiter=",", fmt="%.17g")
    return out.getvalue()
