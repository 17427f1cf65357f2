"""URDF machines: the XML file -> a Pinocchio model and its ``<mimic>`` couplings.

URDF keeps its own convention: SI numbers without units. Pinocchio models a ``continuous``
joint with (cos, sin) coordinates (nq = 2); hydrotraj keeps nq == nv, so such a joint becomes
a revolute joint whose limits count as none.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import pinocchio as pin

from hydrotraj.errors import InputError
from hydrotraj.plant.chain import UNLIMITED
from hydrotraj.plant.coupling import CouplingRow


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


def _mimic_couplings(root: ET.Element, source: str) -> list[CouplingRow]:
    couplings = []
    for joint in root.iter("joint"):
        mimic = joint.find("mimic")
        if mimic is None:
            continue
        name = joint.get("name", "")
        try:
            offset = float(mimic.get("offset", 0.0))
            factor = float(mimic.get("multiplier", 1.0))
        except ValueError:
            raise InputError(
                source,
                "urdf.file",
                f"the <mimic> of joint '{name}' has a value that is not a number",
            ) from None
        couplings.append(
            CouplingRow(joint=name, offset=offset, masters={mimic.get("joint", ""): factor})
        )
    return couplings


def read_urdf(path: Path, source: str) -> tuple[pin.Model, list[CouplingRow]]:
    """The Pinocchio model of a URDF file and its ``<mimic>`` tags as couplings.

    Errors name ``source`` (the machine file) and its field ``urdf.file``.
    """
    try:
        root = ET.fromstring(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise InputError(source, "urdf.file", f"URDF file not found: {path}") from None
    except (ET.ParseError, OSError, UnicodeDecodeError) as err:
        raise InputError(
            source, "urdf.file", f"{path} is not a readable URDF file ({err})"
        ) from None
    try:
        model = pin.buildModelFromXML(_with_bounded_continuous(root))
    except Exception as err:  # Pinocchio raises plain RuntimeError/ValueError for bad URDF
        raise InputError(
            source, "urdf.file", f"{path} could not be built into a model ({err})"
        ) from None
    return model, _mimic_couplings(root, source)
