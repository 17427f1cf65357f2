"""A machine ready for analysis: chain + couplings + actuators + pumps, from a validated spec.

Cross-references (joint and link names, who feeds whom) are checked here, with errors that name
the file and the field, since pydantic alone cannot see across sections of the file.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from hydrotraj import config
from hydrotraj.config import (
    CylinderBase,
    CylinderSpec,
    MachineSpec,
    MotorSpec,
    PumpSpec,
    TableCylinderSpec,
)
from hydrotraj.errors import InputError
from hydrotraj.hydraulics import Actuator, CylinderSize, Motor, PointCylinder, Pump, TableCylinder
from hydrotraj.model import Chain, Coupling, build_coupling, chain_from_dh, chain_from_urdf
from hydrotraj.units import to_si


@dataclass(frozen=True)
class Machine:
    """Everything hydrotraj knows about a machine (fixed; the Pinocchio Data lives elsewhere).

    Attributes:
        chain: the open chain (Pinocchio model, names, limits).
        coupling: reduced coordinates q = q0 + G q_ind.
        actuators: drives, each acting on one independent joint.
        pumps: pumps, each feeding some actuators.
        load_link: link the task's load is fixed to.
        source: where the machine came from (file path), for error messages.
    """

    name: str
    chain: Chain
    coupling: Coupling
    actuators: tuple[Actuator, ...]
    pumps: tuple[Pump, ...]
    load_link: str
    source: str

    @property
    def independent_names(self) -> tuple[str, ...]:
        return tuple(self.chain.joint_names[k] for k in self.coupling.independent)

    @property
    def independent_limits(self) -> np.ndarray:
        """(n_ind, 2) limits of the independent joints (rad or m)."""
        return self.chain.limits[list(self.coupling.independent)]

    def actuator(self, name: str) -> Actuator:
        return next(a for a in self.actuators if a.name == name)

    def pump_of(self, actuator: str) -> Pump:
        return next(p for p in self.pumps if actuator in p.feeds)


def build_machine(spec: MachineSpec, source: str, base_dir: Path | None = None) -> Machine:
    """Resolve a validated spec into a :class:`Machine`; ``base_dir`` anchors a URDF path."""
    gravity = spec.gravity_vector()
    if spec.dh is not None:
        try:
            chain = chain_from_dh(spec.dh, gravity)
        except (RuntimeError, ValueError) as err:  # Pinocchio's own checks of what it is given
            raise InputError(
                source, "dh", f"the model cannot be built from this table ({err})"
            ) from None
        couplings = list(spec.couplings)
        fields = [f"couplings[{i}]" for i in range(len(couplings))]
        _check_unique_names(spec, source)
    else:
        assert spec.urdf is not None
        urdf_path = (base_dir or Path(".")) / spec.urdf.file
        chain, mimic = chain_from_urdf(urdf_path, gravity, source)
        couplings = mimic + list(spec.couplings)
        fields = [f"urdf.file (<mimic> of joint '{c.joint}')" for c in mimic]
        fields += [f"couplings[{i}]" for i in range(len(spec.couplings))]
    coupling = build_coupling(chain, couplings, source, fields)
    load_link = spec.load_link or chain.default_load_link
    if load_link not in chain.links:
        raise InputError(source, "load_link", _unknown_link(load_link, chain))
    _check_component_names(spec, chain, source)
    relief = _relief_by_actuator(spec, source)
    actuators = tuple(
        _actuator(a, chain, coupling, relief[a.name], source, f"actuators[{i}]")
        for i, a in enumerate(spec.actuators)
    )
    _check_one_drive_per_joint(actuators, chain, coupling, source)
    pumps = tuple(_pump(p) for p in spec.pumps)
    return Machine(
        name=spec.name,
        chain=chain,
        coupling=coupling,
        actuators=actuators,
        pumps=pumps,
        load_link=load_link,
        source=source,
    )


def load_machine(path: str | Path) -> Machine:
    """Read, validate and build a machine file."""
    path = Path(path)
    return build_machine(config.load_machine_spec(path), str(path), path.parent)


def example_machine() -> Machine:
    """The built-in 5-DOF loader crane."""
    source = "example machine.yaml"
    data = config.parse_yaml(config.example_text("machine.yaml"), source)
    return build_machine(config.machine_from_dict(data, source), source)


def _check_unique_names(spec: MachineSpec, source: str) -> None:
    """Joint and body names are link names for attachments, so they must not clash."""
    assert spec.dh is not None
    rows = spec.dh.joints
    for i, row in enumerate(rows):
        for j, other in enumerate(rows[:i]):
            if row.name == other.name or row.name == other.body.name:
                raise InputError(
                    source,
                    f"dh.joints[{i}].name",
                    f"name '{row.name}' is already used in dh.joints[{j}]",
                )
            if row.body.name in (other.name, other.body.name):
                raise InputError(
                    source,
                    f"dh.joints[{i}].body.name",
                    f"name '{row.body.name}' is already used in dh.joints[{j}]",
                )


def _check_one_drive_per_joint(
    actuators: tuple[Actuator, ...], chain: Chain, coupling: Coupling, source: str
) -> None:
    """Each independent joint is driven by exactly one actuator (none at all: kinematics only).

    A joint nobody drives would never be checked, and two separate actuators on one joint
    would each be charged the whole drive force.
    """
    if not actuators:
        return
    driver: dict[str, str] = {}
    for i, act in enumerate(actuators):
        if act.joint in driver:
            raise InputError(
                source,
                f"actuators[{i}].joint",
                f"joint '{act.joint}' is already driven by '{driver[act.joint]}'; "
                "for identical cylinders in parallel give one cylinder with 'count: 2'",
            )
        driver[act.joint] = act.name
    for k in coupling.independent:
        name = chain.joint_names[k]
        if name not in driver:
            raise InputError(
                source,
                "actuators",
                f"no actuator drives joint '{name}'; every independent joint needs one "
                "(a passive joint that follows others is a coupling)",
            )


def _unknown_link(name: str, chain: Chain) -> str:
    return f"unknown link '{name}'; expected one of: {', '.join(chain.links)}"


def _check_component_names(spec: MachineSpec, chain: Chain, source: str) -> None:
    """Joints, actuators and pumps are the components a verdict names: one name, one thing."""
    used = {name: "a joint" for name in chain.joint_names}
    for section, items in (("actuators", spec.actuators), ("pumps", spec.pumps)):
        for i, item in enumerate(items):
            if item.name in used:
                raise InputError(
                    source,
                    f"{section}[{i}].name",
                    f"'{item.name}' is already the name of {used[item.name]}; "
                    "joints, actuators and pumps need distinct names",
                )
            used[item.name] = f"{'an actuator' if section == 'actuators' else 'a pump'}"


def _relief_by_actuator(spec: MachineSpec, source: str) -> dict[str, float]:
    """Each actuator's relief pressure: its own, else its pump's. Every actuator needs one pump."""
    names = [a.name for a in spec.actuators]
    pump_of: dict[str, str] = {}
    for i, pump in enumerate(spec.pumps):
        for k, fed in enumerate(pump.feeds):
            if fed not in names:
                raise InputError(
                    source,
                    f"pumps[{i}].feeds[{k}]",
                    f"unknown actuator '{fed}'; expected one of: {', '.join(names)}",
                )
            if fed in pump_of:
                raise InputError(
                    source,
                    f"pumps[{i}].feeds[{k}]",
                    f"'{fed}' is already fed by pump '{pump_of[fed]}'",
                )
            pump_of[fed] = pump.name
    relief = {}
    for i, act in enumerate(spec.actuators):
        if act.name not in pump_of:
            raise InputError(
                source,
                f"actuators[{i}]",
                f"actuator '{act.name}' is fed by no pump; list it in a pump's 'feeds'",
            )
        pump = next(p for p in spec.pumps if p.name == pump_of[act.name])
        relief[act.name] = act.relief_pressure or pump.relief_pressure
    return relief


def _driven_column(joint: str, chain: Chain, coupling: Coupling, source: str, where: str) -> int:
    if joint not in chain.joint_names:
        raise InputError(
            source,
            f"{where}.joint",
            f"unknown joint '{joint}'; expected one of: {', '.join(chain.joint_names)}",
        )
    k = chain.index(joint)
    if k not in coupling.independent:
        raise InputError(
            source,
            f"{where}.joint",
            f"joint '{joint}' is coupled (passive); an actuator must drive an independent joint",
        )
    return coupling.independent.index(k)


def _cylinder_size(spec: CylinderBase, relief: float) -> CylinderSize:
    return CylinderSize(
        bore_m=spec.bore,
        rod_m=spec.rod,
        closed_length_m=spec.closed_length,
        stroke_m=spec.stroke,
        eta_m=spec.eta_m,
        eta_v=spec.eta_v,
        p_relief_pa=relief,
        p_return_pa=spec.return_pressure,
        count=spec.count,
    )


def _actuator(
    spec, chain: Chain, coupling: Coupling, relief: float, source: str, where: str
) -> Actuator:
    column = _driven_column(spec.joint, chain, coupling, source, where)
    if isinstance(spec, MotorSpec):
        if chain.joint_kinds[chain.index(spec.joint)] != "revolute":
            raise InputError(
                source,
                f"{where}.joint",
                f"a motor turns; joint '{spec.joint}' slides (use a cylinder)",
            )
        return Motor(
            name=spec.name,
            joint=spec.joint,
            column=column,
            displacement_m3=spec.displacement,
            gear_ratio=spec.gear_ratio,
            eta_m=spec.eta_m,
            eta_v=spec.eta_v,
            p_relief_pa=relief,
            count=spec.count,
        )
    size = _cylinder_size(spec, relief)
    if size.pull_capacity_n <= 0:
        raise InputError(
            source,
            f"{where}.return_pressure",
            "return pressure leaves the cylinder no pulling force",
        )
    if isinstance(spec, TableCylinderSpec):
        return _table_cylinder(spec, chain, column, size, source, where)
    assert isinstance(spec, CylinderSpec)
    return _point_cylinder(spec, chain, column, size, source, where)


def _point_cylinder(
    spec: CylinderSpec, chain: Chain, column: int, size: CylinderSize, source: str, where: str
) -> PointCylinder:
    k = chain.index(spec.joint)
    joint_id = k + 1
    parent = chain.model.parents[joint_id] - 1
    ends = {}
    for field, end, expected in (("base_end", spec.base_end, parent), ("rod_end", spec.rod_end, k)):
        if end.link not in chain.links:
            raise InputError(source, f"{where}.{field}.link", _unknown_link(end.link, chain))
        frame = chain.links[end.link]
        if frame.joint != expected:
            body = "parent body" if field == "base_end" else "child body"
            raise InputError(
                source,
                f"{where}.{field}.link",
                f"'{end.link}' does not move with the {body} of joint '{spec.joint}'; "
                "a two-point cylinder spans one joint (use type: cylinder_table for linkages)",
            )
        ends[field] = frame.placement.act(np.asarray(end.point, dtype=float))
    base_in_joint = chain.model.jointPlacements[joint_id].actInv(ends["base_end"])
    return PointCylinder(
        name=spec.name,
        joint=spec.joint,
        column=column,
        size=size,
        base_point=base_in_joint,
        rod_point=ends["rod_end"],
        axis=chain.axes[k],
        prismatic=chain.joint_kinds[k] == "prismatic",
    )


def _table_cylinder(
    spec: TableCylinderSpec, chain: Chain, column: int, size: CylinderSize, source: str, where: str
) -> TableCylinder:
    k = chain.index(spec.joint)
    kind = "angle" if chain.joint_kinds[k] == "revolute" else "length"
    angle = []
    for i, value in enumerate(spec.table.angle):
        try:
            angle.append(to_si(value, kind))
        except ValueError as err:
            raise InputError(source, f"{where}.table.angle[{i}]", str(err)) from None
    if len(angle) != len(spec.table.length):
        raise InputError(
            source, f"{where}.table", "'angle' and 'length' must have the same number of entries"
        )
    if any(b <= a for a, b in itertools.pairwise(angle)):
        raise InputError(source, f"{where}.table.angle", "must be strictly increasing")
    return TableCylinder(
        name=spec.name,
        joint=spec.joint,
        column=column,
        size=size,
        angle=np.array(angle),
        length=np.array(spec.table.length, dtype=float),
    )


def _pump(spec: PumpSpec) -> Pump:
    return Pump(
        name=spec.name,
        max_flow_m3s=spec.capacity_flow(),
        p_relief_pa=spec.relief_pressure,
        max_power_w=spec.max_power if spec.max_power is not None else math.inf,
        eta_total=spec.eta_total,
        load_sensing_margin_pa=spec.load_sensing_margin,
        feeds=tuple(spec.feeds),
    )
