"""URDF machines: the XML file -> a Pinocchio model and its ``<mimic>`` couplings.

URDF keeps its own convention: SI numbers without units. Pinocchio models a ``continuous``
joint with (cos, sin) coordinates (nq = 2); hydrotraj keeps nq == nv, so such a joint becomes
a revolute joint whose limits count as none.

urdfdom skips what it cannot parse with a line on stderr (an ``<inertial>`` whose mass reads
``400 kg`` leaves the link massless, and the verdict wrong). So every link's ``<inertial>`` is
read here first with the rules of the YAML bodies (finite numbers, mass and inertia in their
bounds, a physically possible tensor), whatever urdfdom writes is captured, and the model it
builds is compared with the file: anything skipped is an error naming the link.
"""

from __future__ import annotations

import contextlib
import math
import os
import sys
import tempfile
import xml.etree.ElementTree as ET
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pinocchio as pin

from hydrotraj.errors import InputError
from hydrotraj.files.provenance import InputFile
from hydrotraj.files.reading import read_input
from hydrotraj.plant.chain import UNLIMITED
from hydrotraj.plant.coupling import CouplingRow
from hydrotraj.plant.params import INERTIA, LENGTH, MASS, check_inertia
from hydrotraj.text import shown


class _RefusedError(Exception):
    """A value of the URDF file that hydrotraj refuses; the text says which and why."""


def _number(element: ET.Element, attribute: str, where: str, default: str | None = None) -> float:
    text = element.get(attribute, default)
    if text is None:
        raise _RefusedError(f"{where} has no {attribute}")
    try:
        value = float(text)
    except ValueError:
        raise _RefusedError(
            f"{where} {attribute}={shown(text)} is not a number (SI, no unit)"
        ) from None
    if not math.isfinite(value):
        raise _RefusedError(f"{where} {attribute}={shown(text)} is not finite")
    return value


def _vector(element: ET.Element | None, attribute: str, where: str) -> np.ndarray:
    text = "0 0 0" if element is None else element.get(attribute, "0 0 0")
    parts = text.split()
    if len(parts) != 3:
        raise _RefusedError(f"{where} {attribute}={shown(text)} is not three numbers")
    values = []
    for part in parts:
        try:
            values.append(float(part))
        except ValueError:
            raise _RefusedError(f"{where} {attribute}={shown(text)} is not three numbers") from None
    if not all(math.isfinite(v) and LENGTH.contains(v) for v in values):
        raise _RefusedError(f"{where} {attribute}={shown(text)} must be finite, within 1 km")
    return np.array(values)


def _link_masses(root: ET.Element) -> dict[str, float]:
    """Every link's mass (kg), its ``<inertial>`` checked as a YAML body is."""
    masses = {}
    for link in root.iter("link"):
        name = link.get("name", "?")
        inertial = link.find("inertial")
        if inertial is None:
            continue
        where = f"link '{name}': <inertial>"
        mass_element = inertial.find("mass")
        if mass_element is None:
            raise _RefusedError(f"{where} has no <mass>")
        mass = _number(mass_element, "value", f"{where}<mass>")
        if not MASS.contains(mass):
            raise _RefusedError(f"{where}<mass> value={mass:g} kg is not {MASS.text()}")
        _vector(inertial.find("origin"), "xyz", f"{where}<origin>")
        inertia_element = inertial.find("inertia")
        if inertia_element is None:
            raise _RefusedError(f"{where} has no <inertia>")
        tensor = {
            k: _number(inertia_element, k, f"{where}<inertia>", "0")
            for k in ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")
        }
        if not all(INERTIA.contains(v) for v in tensor.values()):
            raise _RefusedError(f"{where}<inertia> has a component not {INERTIA.text()}")
        matrix = np.array(
            [
                [tensor["ixx"], tensor["ixy"], tensor["ixz"]],
                [tensor["ixy"], tensor["iyy"], tensor["iyz"]],
                [tensor["ixz"], tensor["iyz"], tensor["izz"]],
            ]
        )
        try:
            check_inertia(matrix)
        except ValueError as err:
            raise _RefusedError(f"{where}<inertia>: {err}") from None
        masses[name] = mass
    return masses


def _with_bounded_continuous(root: ET.Element) -> str:
    for joint in root.iter("joint"):
        if joint.get("type") == "continuous":
            joint.set("type", "revolute")
            limit = joint.find("limit")
            if limit is None:
                limit = ET.SubElement(joint, "limit", effort="0", velocity="0")
            limit.set("lower", str(-10 * UNLIMITED))
            limit.set("upper", str(10 * UNLIMITED))
    return ET.tostring(root, encoding="unicode")


def _mimic_couplings(root: ET.Element) -> list[CouplingRow]:
    couplings = []
    for joint in root.iter("joint"):
        mimic = joint.find("mimic")
        if mimic is None:
            continue
        name = joint.get("name", "")
        where = f"the <mimic> of joint {shown(name)}"
        offset = _number(mimic, "offset", where, "0")
        factor = _number(mimic, "multiplier", where, "1")
        if abs(factor) > 100 or abs(offset) > 20 * math.pi:
            raise _RefusedError(
                f"{where} has a multiplier beyond ±100 or an offset beyond ten turns"
            )
        couplings.append(
            CouplingRow(joint=name, offset=offset, masters={mimic.get("joint", ""): factor})
        )
    return couplings


@contextlib.contextmanager
def _captured_stderr() -> Iterator[list[str]]:
    """What C++ code writes on file descriptor 2 meanwhile (urdfdom's "Error:" lines)."""
    lines: list[str] = []
    sys.stderr.flush()
    saved = os.dup(2)
    with tempfile.TemporaryFile(mode="w+b") as sink:
        os.dup2(sink.fileno(), 2)
        try:
            yield lines
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            sink.seek(0)
            text = sink.read(20_000).decode("utf-8", "replace")
            lines.extend(" ".join(line.split()) for line in text.splitlines() if line.strip())


def read_urdf(
    path: Path, source: str, record: list[InputFile] | None = None
) -> tuple[pin.Model, list[CouplingRow]]:
    """The Pinocchio model of a URDF file and its ``<mimic>`` tags as couplings.

    Errors name ``source`` (the machine file) and its field ``urdf.file``. ``record``, if
    given, gets the file's :class:`~hydrotraj.files.provenance.InputFile` (role ``urdf``),
    once the model is read from it.
    """
    try:
        text, read = read_input(path, "urdf")
    except InputError as err:
        raise InputError(source, "urdf.file", f"{path} {err.problem}") from None
    try:
        root = ET.fromstring(text)
    except ET.ParseError as err:
        raise InputError(
            source, "urdf.file", f"{path} is not a readable URDF file ({err})"
        ) from None
    try:
        masses = _link_masses(root)
        couplings = _mimic_couplings(root)
    except _RefusedError as err:
        raise InputError(source, "urdf.file", f"{path}: {err}") from None
    with _captured_stderr() as complaints:
        try:
            model = pin.buildModelFromXML(_with_bounded_continuous(root))
        except Exception as err:  # Pinocchio raises plain RuntimeError/ValueError for bad URDF
            model, failure = None, err
    said = f"; urdfdom: {'; '.join(complaints)[:300]}" if complaints else ""
    if model is None:
        raise InputError(
            source, "urdf.file", f"{path} could not be built into a model ({failure}){said}"
        )
    if complaints:
        raise InputError(source, "urdf.file", f"{path} was not read completely{said}")
    modelled = sum(float(inertia.mass) for inertia in model.inertias)
    expected = sum(masses.values())
    if not math.isclose(modelled, expected, rel_tol=1e-9, abs_tol=1e-9):
        raise InputError(
            source,
            "urdf.file",
            f"{path}: the model carries {modelled:g} kg but the links' <inertial> give "
            f"{expected:g} kg; a link's <inertial> was not read",
        )
    if record is not None:
        record.append(read)
    return model, couplings
