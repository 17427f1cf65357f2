"""The kinematic and inertial model: a Pinocchio open chain with hydrotraj's names and limits.

Pinocchio keeps the fixed ``Model`` apart from the scratch ``Data``; so does hydrotraj. A
:class:`Chain` is the open chain (every joint free) built from a DH table or from a
Pinocchio model read elsewhere (URDF). :func:`attach_load` returns a copy of the model with
a load fixed to a link.

Array conventions (docs/architecture.md): q (N, nq), v/a/tau (N, nv), limits (nq, 2).
Serial chains of one-degree-of-freedom joints only, so nq == nv; joint k of hydrotraj is
Pinocchio joint k + 1.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np
import pinocchio as pin

from hydrotraj.errors import DomainError

UNLIMITED = 1e9
"""Limits at or beyond this magnitude (rad or m) count as none."""


@dataclass(frozen=True)
class Body:
    """A rigid body in its link's frame: mass (kg), centre of mass (3,) m, inertia (3, 3) kg·m²
    about the centre of mass."""

    name: str
    mass_kg: float
    com_m: tuple[float, float, float]
    inertia_kgm2: np.ndarray

    def spatial_inertia(self) -> pin.Inertia:
        return pin.Inertia(self.mass_kg, np.asarray(self.com_m, dtype=float), self.inertia_kgm2)


@dataclass(frozen=True)
class DHRow:
    """One row of a Denavit-Hartenberg table (SI).

    Revolute: theta + q + offset about z, d fixed. Prismatic: d + q + offset along z, theta
    fixed; or, with ``axis`` "x", q + offset along the x axis of the frame the row's fixed
    part (a, alpha, theta, d) reaches: a telescopic stage that slides along the link it
    extends.
    ``limits`` (lower, upper) in the joint variable; None: unlimited. ``max_speed``: the
    largest |q̇| (rad/s or m/s), ``max_acceleration`` the largest |q̈| (rad/s² or m/s²);
    None: unlimited.
    """

    name: str
    kind: str
    a: float
    alpha: float
    d: float
    theta: float
    offset: float
    limits: tuple[float, float] | None
    body: Body
    max_speed: float | None = None
    axis: str = "z"
    max_acceleration: float | None = None


@dataclass(frozen=True)
class LinkFrame:
    """Where a named link sits: the joint it moves with (q index; -1 the base) and its
    placement in that joint's frame."""

    joint: int
    placement: pin.SE3


@dataclass(frozen=True, eq=False)
class Chain:
    """An open serial chain of one-DOF joints, built on a Pinocchio model.

    Attributes:
        model: Pinocchio model of the bare machine (no load).
        joint_names: (nq,) names in q order.
        joint_kinds: (nq,) ``"revolute"`` or ``"prismatic"``.
        axes: (nq, 3) unit joint axes in each joint's own frame.
        limits: (nq, 2) lower/upper in rad or m; ``±inf`` where unlimited.
        links: link name (body or joint name) -> :class:`LinkFrame`.
        default_load_link: the link a load is fixed to unless the machine says otherwise.
        max_speeds: (nq,) largest |q̇| in rad/s or m/s; inf where unlimited (None: all).
        max_accelerations: (nq,) largest |q̈| in rad/s² or m/s²; inf where unlimited.
        dh: the DH convention and rows it was built from (None: read from a URDF), for the
            report of the inputs.
    """

    model: pin.Model
    joint_names: tuple[str, ...]
    joint_kinds: tuple[str, ...]
    axes: np.ndarray
    limits: np.ndarray
    links: dict[str, LinkFrame]
    default_load_link: str
    max_speeds: np.ndarray | None = None
    dh: tuple[str, tuple[DHRow, ...]] | None = None
    max_accelerations: np.ndarray | None = None

    def __post_init__(self) -> None:
        if self.max_speeds is None:
            object.__setattr__(self, "max_speeds", np.full(len(self.joint_names), math.inf))
        if self.max_accelerations is None:
            unlimited = np.full(len(self.joint_names), math.inf)
            object.__setattr__(self, "max_accelerations", unlimited)
        self.max_accelerations.setflags(write=False)  # type: ignore[union-attr]
        # Shared by every thread and memo: the arrays must not change under them.
        self.axes.setflags(write=False)
        self.limits.setflags(write=False)
        self.max_speeds.setflags(write=False)  # type: ignore[union-attr]

    @property
    def nq(self) -> int:
        return len(self.joint_names)

    def index(self, joint: str) -> int:
        return self.joint_names.index(joint)

    def parent_joint(self, k: int) -> int:
        """q index of the joint whose body carries joint k's base (-1: the fixed base)."""
        return int(self.model.parents[k + 1]) - 1


def _rot_x(angle: float) -> pin.SE3:
    return pin.SE3(pin.utils.rotate("x", angle), np.zeros(3))


def _rot_z(angle: float) -> pin.SE3:
    return pin.SE3(pin.utils.rotate("z", angle), np.zeros(3))


def _trans(x: float = 0.0, z: float = 0.0) -> pin.SE3:
    return pin.SE3(np.eye(3), np.array([x, 0.0, z]))


def chain_from_dh(rows: list[DHRow], convention: str, gravity: np.ndarray) -> Chain:
    """Build the chain from a DH table, ``convention`` "standard" or "modified" (Craig).

    Modified: T(i-1, i) = Rx(alpha_{i-1}) Tx(a_{i-1}) Rz(theta_i) Tz(d_i); the joint frame is
    the link frame. Standard: T(i-1, i) = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i); joint i turns
    about z_{i-1}, and link i's frame sits at a fixed placement in joint i's body. A prismatic
    row with axis x slides by q + offset along x: modified, of the frame Rx Tx Rz Tz reaches
    (the previous link's x where theta = alpha = 0); standard, of the previous link's frame,
    followed by Tx(offset) Rz(theta) Tz(d) Tx(a) Rx(alpha).

    Raises:
        ValueError: Pinocchio refuses what it is given.
    """
    model = pin.Model()
    model.gravity = pin.Motion(np.asarray(gravity, dtype=float), np.zeros(3))
    links: dict[str, LinkFrame] = {"base": LinkFrame(-1, pin.SE3.Identity())}
    limits = np.full((len(rows), 2), [-math.inf, math.inf])
    previous_link = pin.SE3.Identity()
    axes = np.tile([0.0, 0.0, 1.0], (len(rows), 1))
    for k, row in enumerate(rows):
        revolute, along_x = row.kind == "revolute", row.axis == "x"
        # The joint variable q adds to theta (revolute) or d (prismatic), as does the offset;
        # a stage sliding along x takes its offset along x, where it slides.
        theta = row.theta + (row.offset if revolute else 0.0)
        d = row.d + (0.0 if revolute or along_x else row.offset)
        slide = _trans(x=row.offset) if along_x else pin.SE3.Identity()
        if convention == "modified":
            joint_placement = (
                _rot_x(row.alpha) * _trans(x=row.a) * _rot_z(theta) * _trans(z=d) * slide
            )
            link = pin.SE3.Identity()
        else:
            joint_placement = previous_link
            link = slide * _rot_z(theta) * _trans(z=d) * _trans(x=row.a) * _rot_x(row.alpha)
        if revolute:
            joint_model = pin.JointModelRZ()
        elif along_x:
            joint_model = pin.JointModelPX()
            axes[k] = (1.0, 0.0, 0.0)
        else:
            joint_model = pin.JointModelPZ()
        try:
            joint_id = model.addJoint(k, joint_model, joint_placement, row.name)
            model.appendBodyToJoint(joint_id, row.body.spatial_inertia(), link)
        except RuntimeError as err:
            raise ValueError(str(err)) from None
        model.addFrame(pin.Frame(row.body.name, joint_id, link, pin.FrameType.BODY))
        links[row.name] = links[row.body.name] = LinkFrame(k, link)
        if row.limits is not None:
            limits[k] = row.limits
        previous_link = link
    return Chain(
        model=model,
        joint_names=tuple(r.name for r in rows),
        joint_kinds=tuple(r.kind for r in rows),
        axes=axes,
        limits=limits,
        links=links,
        default_load_link=rows[-1].body.name,
        max_speeds=np.array([math.inf if r.max_speed is None else r.max_speed for r in rows]),
        dh=(convention, tuple(rows)),
        max_accelerations=np.array(
            [math.inf if r.max_acceleration is None else r.max_acceleration for r in rows]
        ),
    )


_AXIS_OF = {"RX": (1, 0, 0), "RY": (0, 1, 0), "RZ": (0, 0, 1)}
_PRISMATIC_AXIS_OF = {"PX": (1, 0, 0), "PY": (0, 1, 0), "PZ": (0, 0, 1)}


def _joint_kind_and_axis(joint_model: pin.JointModel, name: str) -> tuple[str, np.ndarray]:
    short = joint_model.shortname().removeprefix("JointModel")
    if short in _AXIS_OF:
        return "revolute", np.array(_AXIS_OF[short], dtype=float)
    if short in _PRISMATIC_AXIS_OF:
        return "prismatic", np.array(_PRISMATIC_AXIS_OF[short], dtype=float)
    if short in ("RevoluteUnaligned", "PrismaticUnaligned"):
        # The generic JointModel hides the axis; the concrete joint model has it.
        axis = np.asarray(joint_model.extract().axis, dtype=float)
        kind = "revolute" if short.startswith("Revolute") else "prismatic"
        return kind, axis / np.linalg.norm(axis)
    raise DomainError(
        "", f"joint '{name}' is a {short} joint; only revolute and prismatic joints are supported"
    )


def chain_from_model(model: pin.Model, gravity: np.ndarray) -> Chain:
    """The chain of a Pinocchio model read elsewhere (URDF): names, kinds, axes, limits, links.

    Raises:
        DomainError: the model is not a serial chain of revolute and prismatic joints.
    """
    if model.nq != model.nv or model.njoints < 2:
        raise DomainError("", "must describe a serial chain of revolute/prismatic joints")
    model = pin.Model(model)
    model.gravity = pin.Motion(np.asarray(gravity, dtype=float), np.zeros(3))
    names = tuple(model.names[1:])
    kinds, axes = [], []
    for jid in range(1, model.njoints):
        if model.parents[jid] != jid - 1:
            raise DomainError("", "is a tree, not a serial chain")
        kind, axis = _joint_kind_and_axis(model.joints[jid], names[jid - 1])
        kinds.append(kind)
        axes.append(axis)
    limits = np.column_stack([model.lowerPositionLimit, model.upperPositionLimit]).astype(float)
    unlimited = np.abs(limits) >= UNLIMITED
    limits[unlimited] = np.copysign(math.inf, limits[unlimited])
    links: dict[str, LinkFrame] = {}
    last_body = ""
    for frame in model.frames:
        if frame.type in (pin.FrameType.BODY, pin.FrameType.JOINT):
            links.setdefault(frame.name, LinkFrame(frame.parentJoint - 1, pin.SE3(frame.placement)))
            last_joint = frame.parentJoint == model.njoints - 1
            if frame.type == pin.FrameType.BODY and last_joint and not last_body:
                last_body = frame.name
    return Chain(
        model=model,
        joint_names=names,
        joint_kinds=tuple(kinds),
        axes=np.array(axes),
        limits=limits,
        links=links,
        default_load_link=last_body or names[-1],
    )


@dataclass(frozen=True)
class BracketJoint:
    """A passive joint added to the model for a linkage's bracket (a rocker or a coupler).

    Attributes:
        parent: q index of the joint whose body carries it (-1: the base).
        placement: its frame in the parent joint's frame; it turns about ``axis`` (in that
            frame) by its angle.
        body: its rigid body, in the body frame ``body_placement`` (in the bracket's frame).
    """

    name: str
    parent: int
    placement: pin.SE3
    axis: np.ndarray
    body: pin.Inertia
    body_placement: pin.SE3


def with_brackets(chain: Chain, brackets: list[BracketJoint]) -> Chain:
    """The chain with bracket joints appended to its model (the model becomes a tree; the
    serial chain keeps its joint indices, the brackets come after it)."""
    model = pin.Model(chain.model)
    for bracket in brackets:
        axis = np.asarray(bracket.axis, dtype=float)
        if np.allclose(axis, [0.0, 0.0, 1.0]):
            joint_model = pin.JointModelRZ()
        else:
            joint_model = pin.JointModelRevoluteUnaligned(axis)
        joint_id = model.addJoint(bracket.parent + 1, joint_model, bracket.placement, bracket.name)
        model.appendBodyToJoint(joint_id, bracket.body, bracket.body_placement)
    count = len(brackets)
    return Chain(
        model=model,
        joint_names=chain.joint_names + tuple(b.name for b in brackets),
        joint_kinds=chain.joint_kinds + ("revolute",) * count,
        axes=np.vstack([chain.axes, np.array([b.axis for b in brackets]).reshape(count, 3)]),
        limits=np.vstack([chain.limits, np.full((count, 2), [-math.inf, math.inf])]),
        links=chain.links,
        default_load_link=chain.default_load_link,
        max_speeds=np.concatenate([chain.max_speeds, np.full(count, math.inf)]),
        dh=chain.dh,
        max_accelerations=np.concatenate([chain.max_accelerations, np.full(count, math.inf)]),
    )


@dataclass(frozen=True, eq=False)
class LoadedModel:
    """The machine's Pinocchio model with a load fixed to a link.

    Attributes:
        model: Pinocchio model including the load's inertia.
        load_frame: frame id of the load's centre of mass (axes of the load link).
        load_link: name of the link carrying the load.
    """

    model: pin.Model
    load_frame: int
    load_link: str

    @cached_property
    def data(self) -> pin.Data:
        """Scratch data for kinematics; a LoadedModel lives in one thread's plant scratch."""
        return self.model.createData()


def attach_load(
    chain: Chain,
    load_link: str,
    mass_kg: float,
    com_m: tuple[float, float, float],
    inertia_kgm2: np.ndarray,
) -> LoadedModel:
    """Copy the chain's model and fix a load (mass, com, inertia in ``load_link``'s frame)."""
    model = pin.Model(chain.model)
    link = chain.links[load_link]
    joint_id = link.joint + 1
    com = np.asarray(com_m, dtype=float)
    if mass_kg > 0:
        model.appendBodyToJoint(joint_id, pin.Inertia(mass_kg, com, inertia_kgm2), link.placement)
    placement = link.placement * pin.SE3(np.eye(3), com)
    frame = model.addFrame(pin.Frame("load_com", joint_id, placement, pin.FrameType.OP_FRAME))
    return LoadedModel(model=model, load_frame=frame, load_link=load_link)
