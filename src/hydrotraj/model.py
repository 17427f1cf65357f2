"""The kinematic and inertial model: a Pinocchio open chain, couplings, and the carried load.

Pinocchio keeps the fixed ``Model`` apart from the scratch ``Data``; so does hydrotraj. A
:class:`Chain` is the open chain (every joint free) with hydrotraj's names, kinds and limits.
:class:`Coupling` holds the reduced coordinates ``q = q0 + G q_ind`` of passive joints.
:func:`attach_load` returns a copy of the chain's model with the task's load fixed to a link.

Array conventions (docs/architecture.md): q (N, nq), v/a/tau (N, nv), limits (nq, 2).
This package supports serial chains of one-degree-of-freedom joints, so nq == nv.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

from hydrotraj.config import CouplingSpec, DHSpec, LoadSpec, MassSpec
from hydrotraj.errors import InputError
from hydrotraj.units import UnitError, to_si

UNLIMITED = 1e9
"""Limits at or beyond this magnitude (rad or m) count as none."""


@dataclass(frozen=True)
class LinkFrame:
    """Where a named link sits: the joint it moves with (q index) and its placement there."""

    joint: int
    placement: pin.SE3


@dataclass(frozen=True)
class Chain:
    """An open serial chain with one-DOF joints, built on a Pinocchio model.

    Attributes:
        model: Pinocchio model of the bare machine (no load); joint ``k`` of hydrotraj is
            Pinocchio joint ``k + 1``.
        joint_names: (nq,) names in q order.
        joint_kinds: (nq,) ``"revolute"`` or ``"prismatic"``.
        axes: (nq, 3) unit joint axes in each joint's own frame.
        limits: (nq, 2) lower/upper in rad or m; ``±inf`` where unlimited.
        links: link name (body or joint name) -> :class:`LinkFrame`; joint -1 is the fixed base.
        default_load_link: the link a load is fixed to unless the machine says otherwise.
    """

    model: pin.Model
    joint_names: tuple[str, ...]
    joint_kinds: tuple[str, ...]
    axes: np.ndarray
    limits: np.ndarray
    links: dict[str, LinkFrame]
    default_load_link: str

    @property
    def nq(self) -> int:
        return len(self.joint_names)

    def index(self, joint: str) -> int:
        return self.joint_names.index(joint)


def _rot_x(angle: float) -> pin.SE3:
    return pin.SE3(pin.utils.rotate("x", angle), np.zeros(3))


def _rot_z(angle: float) -> pin.SE3:
    return pin.SE3(pin.utils.rotate("z", angle), np.zeros(3))


def _trans(x: float = 0.0, z: float = 0.0) -> pin.SE3:
    return pin.SE3(np.eye(3), np.array([x, 0.0, z]))


def spatial_inertia(body: MassSpec) -> pin.Inertia:
    """Pinocchio inertia of a body whose com and tensor are given in its link frame."""
    return pin.Inertia(body.mass, np.asarray(body.com, dtype=float), body.inertia_matrix())


def chain_from_dh(dh: DHSpec, gravity: np.ndarray) -> Chain:
    """Build the chain from a DH table, standard or modified (Craig).

    Modified: T(i-1, i) = Rx(alpha_{i-1}) Tx(a_{i-1}) Rz(theta_i) Tz(d_i); the joint frame is
    the link frame. Standard: T(i-1, i) = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i); joint i turns
    about z_{i-1}, and link i's frame sits at a fixed placement in joint i's body.
    """
    model = pin.Model()
    model.gravity = pin.Motion(np.asarray(gravity, dtype=float), np.zeros(3))
    links: dict[str, LinkFrame] = {}
    links: dict[str, LinkFrame] = {"base": LinkFrame(-1, pin.SE3.Identity())}
    limits = np.full((len(dh.joints), 2), [-math.inf, math.inf])
    kinds: list[str] = []
    previous_link = pin.SE3.Identity()
    for k, row in enumerate(dh.joints):
        revolute = row.type == "revolute"
        theta = row.offset if revolute else row.theta
        d = row.d if revolute else row.offset
        if dh.convention == "modified":
            joint_placement = _rot_x(row.alpha) * _trans(x=row.a) * _rot_z(theta) * _trans(z=d)
            link = pin.SE3.Identity()
        else:
            joint_placement = previous_link
            link = _rot_z(theta) * _trans(z=d) * _trans(x=row.a) * _rot_x(row.alpha)
        joint_model = pin.JointModelRZ() if revolute else pin.JointModelPZ()
        joint_id = model.addJoint(k, joint_model, joint_placement, row.name)
        model.appendBodyToJoint(joint_id, spatial_inertia(row.body), link)
        model.addFrame(pin.Frame(row.body.name, joint_id, link, pin.FrameType.BODY))
        links[row.name] = links[row.body.name] = LinkFrame(k, link)
        if row.limits is not None:
            limits[k] = row.limits
        kinds.append(row.type)
        previous_link = link
    axes = np.tile([0.0, 0.0, 1.0], (len(dh.joints), 1))
    return Chain(
        model=model,
        joint_names=tuple(j.name for j in dh.joints),
        joint_kinds=tuple(kinds),
        axes=axes,
        limits=limits,
        links=links,
        default_load_link=dh.joints[-1].body.name,
    )


_AXIS_OF = {"RX": (1, 0, 0), "RY": (0, 1, 0), "RZ": (0, 0, 1)}
_PRISMATIC_AXIS_OF = {"PX": (1, 0, 0), "PY": (0, 1, 0), "PZ": (0, 0, 1)}


def _joint_kind_and_axis(
    joint_model: pin.JointModel, name: str, source: str
) -> tuple[str, np.ndarray]:
    short = joint_model.shortname().removeprefix("JointModel")
    if short in _AXIS_OF:
        return "revolute", np.array(_AXIS_OF[short], dtype=float)
    if short in _PRISMATIC_AXIS_OF:
        return "prismatic", np.array(_PRISMATIC_AXIS_OF[short], dtype=float)
    if short in ("RevoluteUnaligned", "PrismaticUnaligned"):
        # The generic JointModel hides the axis; the concrete joint model has it.
        axis = np.asarray(joint_model.extract().axis, dtype=float)
        return ("revolute" if short.startswith("Revolute") else "prismatic"), axis / np.linalg.norm(
            axis
        )
    raise InputError(
        source,
        "",
        f"joint '{name}' is a {short} joint; only revolute and prismatic joints are supported",
    )


def _urdf_xml_with_bounded_continuous(root: ET.Element) -> str:
    # Pinocchio models a 'continuous' joint with (cos, sin) coordinates (nq = 2); hydrotraj
    # keeps nq == nv, so it becomes a revolute joint whose limits count as none.
    for joint in root.iter("joint"):
        if joint.get("type") == "continuous":
            joint.set("type", "revolute")
            limit = joint.find("limit")
            if limit is None:
                limit = ET.SubElement(joint, "limit", effort="0", velocity="0")
            limit.set("lower", str(-10 * UNLIMITED))
            limit.set("upper", str(10 * UNLIMITED))
    return ET.tostring(root, encoding="unicode")


def _urdf_mimic_couplings(root: ET.Element) -> list[CouplingSpec]:
    couplings = []
    for joint in root.iter("joint"):
        mimic = joint.find("mimic")
        if mimic is not None:
            couplings.append(
                CouplingSpec(
                    joint=joint.get("name", ""),
                    offset=float(mimic.get("offset", 0.0)),
                    masters={mimic.get("joint", ""): float(mimic.get("multiplier", 1.0))},
                )
            )
    return couplings


def chain_from_urdf(
    path: Path, gravity: np.ndarray, source: str
) -> tuple[Chain, list[CouplingSpec]]:
    """Build the chain from a URDF file; its ``<mimic>`` tags are returned as couplings."""
    try:
        root = ET.fromstring(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise InputError(source, "urdf.file", f"URDF file not found: {path}") from None
    except (ET.ParseError, OSError, UnicodeDecodeError) as err:
        raise InputError(
            source, "urdf.file", f"{path} is not a readable URDF file ({err})"
        ) from None
    try:
        model = pin.buildModelFromXML(_urdf_xml_with_bounded_continuous(root))
    except Exception as err:  # Pinocchio raises plain RuntimeError/ValueError for bad URDF
        raise InputError(
            source, "urdf.file", f"{path} could not be built into a model ({err})"
        ) from None
    if model.nq != model.nv or model.njoints < 2:
        raise InputError(
            source, "urdf.file", f"{path} must describe a serial chain of revolute/prismatic joints"
        )
    model.gravity = pin.Motion(np.asarray(gravity, dtype=float), np.zeros(3))
    names = tuple(model.names[1:])
    kinds, axes = [], []
    for jid in range(1, model.njoints):
        if model.parents[jid] != jid - 1:
            raise InputError(source, "urdf.file", f"{path} is a tree, not a serial chain")
        kind, axis = _joint_kind_and_axis(model.joints[jid], names[jid - 1], source)
        kinds.append(kind)
        axes.append(axis)
    limits = np.column_stack([model.lowerPositionLimit, model.upperPositionLimit]).astype(float)
    limits[np.abs(limits) >= UNLIMITED] = np.copysign(math.inf, limits[np.abs(limits) >= UNLIMITED])
    links: dict[str, LinkFrame] = {}
    last_body = ""
    for frame in model.frames:
        if frame.type in (pin.FrameType.BODY, pin.FrameType.JOINT):
            links.setdefault(frame.name, LinkFrame(frame.parentJoint - 1, pin.SE3(frame.placement)))
            if (
                frame.type == pin.FrameType.BODY
                and frame.parentJoint == model.njoints - 1
                and not last_body
            ):
                last_body = frame.name
    chain = Chain(
        model=model,
        joint_names=names,
        joint_kinds=tuple(kinds),
        axes=np.array(axes),
        limits=limits,
        links=links,
        default_load_link=last_body or names[-1],
    )
    return chain, _urdf_mimic_couplings(root)


@dataclass(frozen=True)
class Coupling:
    """Reduced coordinates of a chain with passive joints: ``q = q0 + G @ q_ind``.

    Attributes:
        G: (nq, n_ind) map from independent to all joint coordinates.
        q0: (nq,) offsets (rad or m).
        independent: (n_ind,) q indices of the independent joints.
    """

    G: np.ndarray
    q0: np.ndarray
    independent: tuple[int, ...]

    def full(self, q_ind: np.ndarray) -> np.ndarray:
        """(N, n_ind) independent coordinates -> (N, nq) all coordinates."""
        return self.q0 + np.asarray(q_ind) @ self.G.T

    def full_rate(self, qd_ind: np.ndarray) -> np.ndarray:
        """(N, n_ind) rates -> (N, nq) rates (also for accelerations)."""
        return np.asarray(qd_ind) @ self.G.T

    def drive(self, tau: np.ndarray) -> np.ndarray:
        """(N, nv) open-chain forces -> (N, n_ind) generalized forces the drives supply (Gᵀ tau)."""
        return np.asarray(tau) @ self.G


def build_coupling(
    chain: Chain, couplings: list[CouplingSpec], source: str, fields: list[str] | None = None
) -> Coupling:
    """Reduced coordinates from the coupling list; masters must be independent joints.

    ``fields`` names where each coupling came from, for errors (default ``couplings[i]``).
    """
    fields = fields or [f"couplings[{i}]" for i in range(len(couplings))]
    dependent = {}
    for i, c in enumerate(couplings):
        if c.joint not in chain.joint_names:
            raise InputError(source, f"{fields[i]}.joint", _unknown(c.joint, chain.joint_names))
        if c.joint in dependent:
            raise InputError(source, f"{fields[i]}.joint", f"joint '{c.joint}' is coupled twice")
        dependent[c.joint] = (i, c)
    independent = tuple(k for k, name in enumerate(chain.joint_names) if name not in dependent)
    column_of = {chain.joint_names[k]: col for col, k in enumerate(independent)}
    G = np.zeros((chain.nq, len(independent)))
    q0 = np.zeros(chain.nq)
    for col, k in enumerate(independent):
        G[k, col] = 1.0
    for name, (i, c) in dependent.items():
        row = chain.index(name)
        kind = "angle" if chain.joint_kinds[row] == "revolute" else "length"
        try:
            q0[row] = to_si(c.offset, kind)
        except UnitError as err:
            raise InputError(source, f"{fields[i]}.offset", str(err)) from None
        for master, factor in c.masters.items():
            if master not in column_of:
                problem = (
                    f"master '{master}' is itself coupled; couple to independent joints only"
                    if master in dependent
                    else _unknown(master, chain.joint_names)
                )
                raise InputError(source, f"{fields[i]}.masters.{master}", problem)
            G[row, column_of[master]] += factor
    return Coupling(G=G, q0=q0, independent=independent)


def _unknown(name: str, known: tuple[str, ...] | list[str]) -> str:
    return f"unknown joint '{name}'; expected one of: {', '.join(known)}"


@dataclass(frozen=True)
class LoadedModel:
    """The machine's Pinocchio model with the task's load fixed to a link.

    Attributes:
        model: Pinocchio model including the load's inertia.
        load_frame: frame id of the load's centre of mass (axes of the load link).
        load_link: name of the link carrying the load.
    """

    model: pin.Model
    load_frame: int
    load_link: str


def attach_load(chain: Chain, load: LoadSpec, load_link: str) -> LoadedModel:
    """Copy the chain's model and fix the load (mass, com, inertia in ``load_link``'s frame)."""
    model = pin.Model(chain.model)
    link = chain.links[load_link]
    joint_id = link.joint + 1
    model.appendBodyToJoint(joint_id, spatial_inertia(load), link.placement)
    com = link.placement * pin.SE3(np.eye(3), np.asarray(load.com, dtype=float))
    frame = model.addFrame(pin.Frame(f"{load.name}_com", joint_id, com, pin.FrameType.OP_FRAME))
    return LoadedModel(model=model, load_frame=frame, load_link=load_link)
