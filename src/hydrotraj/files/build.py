"""Validated specs -> the plant, its parameters and the task; files -> a :class:`Case`.

Cross-references (joint and link names, who feeds whom) are checked here, with errors that
name the file and the field, since pydantic alone cannot see across sections of a file. The
stages below get plain objects and never see a file name.
"""

from __future__ import annotations

import dataclasses
import itertools
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from hydrotraj.case import Case, Project
from hydrotraj.errors import DomainError, InputError
from hydrotraj.files import examples
from hydrotraj.files.provenance import InputFile, example_input, in_order
from hydrotraj.files.reading import check_size, parse_yaml, read_input
from hydrotraj.files.schema import (
    ANGLE,
    LENGTH,
    MAX_JOINTS,
    AttachmentSpec,
    BracketSpec,
    CylinderSpec,
    FourBarCylinderSpec,
    LinkageSpec,
    MachineSpec,
    MassSpec,
    MotorSpec,
    ObstacleSpec,
    PathPointSpec,
    RodEndSpec,
    TableCylinderSpec,
    TaskSpec,
    machine_from_dict,
    task_from_dict,
)
from hydrotraj.files.urdf import read_urdf
from hydrotraj.motion.task import Target, Task
from hydrotraj.plant.chain import (
    Body,
    BracketJoint,
    Chain,
    DHRow,
    chain_from_dh,
    chain_from_model,
    with_brackets,
)
from hydrotraj.plant.coupling import Coupling, CouplingRow, build_coupling
from hydrotraj.plant.geometry import TableGeometry, point_geometry
from hydrotraj.plant.linkage import FourBarGeometry, LinkageError, assembly_of, bracket_angles
from hydrotraj.plant.obstacles import Box, Cylinder, Ground, Obstacle
from hydrotraj.plant.params import ParameterError, Params
from hydrotraj.plant.plant import ActuatorLayout, Linkage, Plant, PumpLayout
from hydrotraj.units import UnitError, bounded_si

MAX_INDEPENDENT_JOINTS = 8
"""Driven joints of a machine: loader, forestry and excavator arms have up to six."""


def build_plant(
    spec: MachineSpec,
    source: str,
    base_dir: Path | None = None,
    record: list[InputFile] | None = None,
) -> Plant:
    """Resolve a validated machine spec into a :class:`Plant`; ``base_dir`` anchors a URDF,
    whose record (path, size, hash) is appended to ``record`` if given."""
    gravity = spec.gravity_vector()
    if spec.dh is not None:
        _check_unique_dh_names(spec, source)
        try:
            chain = chain_from_dh(_dh_rows(spec), spec.dh.convention, gravity)
        except ValueError as err:  # Pinocchio's own checks of what it is given
            raise InputError(
                source, "dh", f"the model cannot be built from this table ({err})"
            ) from None
        rows = [
            _coupling_row(c, chain, source, f"couplings[{i}]") for i, c in enumerate(spec.couplings)
        ]
        fields = [f"couplings[{i}]" for i in range(len(rows))]
    else:
        assert spec.urdf is not None
        urdf_path = (base_dir or Path(".")) / spec.urdf.file
        model, mimic = read_urdf(urdf_path, source, record)
        try:
            chain = chain_from_model(model, gravity)
        except DomainError as err:
            raise InputError(source, "urdf.file", f"{urdf_path} {err.problem}") from None
        rows = mimic + [
            _coupling_row(c, chain, source, f"couplings[{i}]") for i, c in enumerate(spec.couplings)
        ]
        fields = [f"urdf.file (<mimic> of joint '{c.joint}')" for c in mimic]
        fields += [f"couplings[{i}]" for i in range(len(spec.couplings))]
    coupling = _coupling(chain, rows, fields, source)
    _check_joint_counts(
        chain, coupling, source, "dh.joints" if spec.dh is not None else "urdf.file"
    )
    load_link = spec.load_link or chain.default_load_link
    if load_link not in chain.links:
        raise InputError(source, "load_link", _unknown_link(load_link, chain))
    _check_component_names(spec, chain, source)
    pumps = _pump_layouts(spec, source)
    actuators = tuple(
        _actuator(a, chain, coupling, source, f"actuators[{i}]")
        for i, a in enumerate(spec.actuators)
    )
    _check_one_drive_per_joint(actuators, chain, coupling, source)
    chain, coupling, linkages = _with_linkages(spec, chain, coupling, actuators, source)
    return Plant(
        name=spec.name,
        chain=chain,
        coupling=coupling,
        actuators=actuators,
        pumps=pumps,
        load_link=load_link,
        linkages=linkages,
        collisions=_collisions(spec),
    )


def _collisions(spec: MachineSpec) -> tuple[tuple[str, float], ...]:
    """(joint, radius) of the DH rows with a collision capsule."""
    if spec.dh is None:
        return ()
    return tuple(
        (joint.name, joint.collision.radius) for joint in spec.dh.joints if joint.collision
    )


def _with_linkages(
    spec: MachineSpec,
    chain: Chain,
    coupling: Coupling,
    actuators: tuple[ActuatorLayout, ...],
    source: str,
) -> tuple[Chain, Coupling, tuple[Linkage, ...]]:
    """The four-bar linkages' brackets added to the model as passive joints after the chain."""
    brackets: list[BracketJoint] = []
    linkages = []
    for i, (act, layout) in enumerate(zip(spec.actuators, actuators, strict=True)):
        if not isinstance(act, FourBarCylinderSpec):
            continue
        geometry, pair = _fourbar(act, chain, source, f"actuators[{i}]")
        first = chain.nq + len(brackets)
        linkages.append(Linkage(layout.name, layout.column, first, first + 1, geometry))
        brackets += pair
    if not brackets:
        return chain, coupling, ()
    return with_brackets(chain, brackets), coupling.with_passive(len(brackets)), tuple(linkages)


def build_params(spec: MachineSpec, task: TaskSpec | None) -> Params:
    """The numbers of the machine's actuators and pumps and the task's load (SI); without a
    task (None), no load."""
    load = None if task is None or task.load is None else task.load.as_load(task.load.name)
    return Params(
        actuators=tuple(a.as_params() for a in spec.actuators),
        pumps=tuple(p.as_params() for p in spec.pumps),
        load=load,
        obstacles=() if task is None else tuple(_obstacle(o) for o in task.obstacles),
    )


def _obstacle(spec: ObstacleSpec) -> Obstacle:
    """An obstacle of the task file, SI."""
    if spec.box is not None:
        return Box(spec.name, spec.box.min, spec.box.max, spec.clearance)
    if spec.cylinder is not None:
        c = spec.cylinder
        return Cylinder(spec.name, c.center, c.radius, c.z[0], c.z[1], spec.clearance)
    assert spec.ground is not None
    return Ground(spec.name, spec.ground.z, spec.clearance)


def build_task(spec: TaskSpec, plant: Plant, source: str = "<task>") -> Task:
    """The task as plain values (joint angles in SI by each joint's kind)."""
    held = _held_joints(spec, plant, source)
    return Task(
        name=spec.name,
        targets=tuple(_target(p, i, plant, source, held) for i, p in enumerate(spec.path)),
        fractions=tuple(float(f) for f in spec.timing.point_fractions()),
        durations_s=tuple(spec.timing.total_durations()),
        profile=spec.trajectory.profile,
        sample_rate_hz=spec.trajectory.sample_rate,
        blend_fraction=spec.trajectory.blend_fraction,
        branch=tuple(spec.ik.branch.items()),
        redundancy=tuple(spec.ik.redundancy.items()),
    )


def _held_joints(spec: TaskSpec, plant: Plant, source: str) -> set[str]:
    """The joints ``ik.redundancy`` names, each an independent joint."""
    for name in spec.ik.redundancy:
        if name not in plant.independent_names:
            raise InputError(
                source,
                f"ik.redundancy.{name}",
                f"unknown or coupled joint '{name}'; expected one of: "
                f"{', '.join(plant.independent_names)}",
            )
    return set(spec.ik.redundancy)


def _joint_si(value: object, joint_kind: str) -> float:
    """A joint position from a file: an angle (rad) for a revolute joint, a length (m) for a
    prismatic one, with its unit and within the bounds of its kind."""
    if joint_kind == "revolute":
        return bounded_si(value, "angle", ANGLE, unit_required=True)
    return bounded_si(value, "length", LENGTH, unit_required=True)


def _target(point: PathPointSpec, index: int, plant: Plant, source: str, held: set[str]) -> Target:
    """A path point's target; its joints named and valued by each joint's kind. A point of
    joints alone gives every independent joint the task's ``ik.redundancy`` does not hold."""
    if point.joints is None:
        return Target(point.name, point.position, point.yaw, point.pitch, within=point.within)
    kinds = dict(zip(plant.independent_names, plant.independent_kinds, strict=True))
    joints = []
    for name, value in point.joints.items():
        field = f"path[{index}].joints.{name}"
        if name not in kinds:
            names = ", ".join(plant.independent_names)
            raise InputError(
                source, field, f"unknown or coupled joint '{name}'; expected one of: {names}"
            )
        try:
            joints.append((name, _joint_si(value, kinds[name])))
        except UnitError as err:
            raise InputError(source, field, str(err)) from None
    missing = [j for j in plant.independent_names if j not in point.joints and j not in held]
    alone = point.position is None and point.yaw is None and point.pitch is None
    if alone and missing:
        raise InputError(
            source,
            f"path[{index}].joints",
            f"give every independent joint; missing {', '.join(missing)} (or beside the "
            "joints the load's position, yaw or pitch that fixes them)",
        )
    return Target(
        point.name, point.position, point.yaw, point.pitch, tuple(joints), within=point.within
    )


def case_from_specs(
    machine: MachineSpec,
    task: TaskSpec,
    machine_source: str = "<machine>",
    task_source: str = "<task>",
    base_dir: Path | None = None,
    inputs: Sequence[InputFile] = (),
) -> Case:
    """A case from validated specs; its parameters are checked against the plant.

    ``inputs``: the records of the files the specs were read from; the URDF a machine
    refers to is recorded here, as it is read.
    """
    urdf: list[InputFile] = []
    plant = build_plant(machine, machine_source, base_dir, urdf)
    params = build_params(machine, task)
    try:
        plant.check(params)
    except ParameterError as err:
        source, field = file_field(plant, err.field, machine_source, task_source)
        raise InputError(source, field, err.problem) from None
    built = build_task(task, plant, task_source)
    read = in_order([*inputs, *urdf])
    project = Project(task.project.title, task.project.author, task.project.date)
    return Case(plant, params, built, machine_source, task_source, read, project=project)


def load_machine_spec(path: str | Path) -> MachineSpec:
    return _read_machine(path)[0]


def load_task_spec(path: str | Path) -> TaskSpec:
    return _read_task(path)[0]


def _read_machine(path: str | Path) -> tuple[MachineSpec, InputFile]:
    """The machine file's spec and its record (the path as given, the bytes parsed)."""
    text, read = read_input(path, "machine")
    source = str(Path(path))
    return machine_from_dict(parse_yaml(text, source), source), read


def _read_task(path: str | Path) -> tuple[TaskSpec, InputFile]:
    text, read = read_input(path, "task")
    source = str(Path(path))
    return task_from_dict(parse_yaml(text, source), source), read


def example_machine_spec() -> MachineSpec:
    return _example_machine()[0]


def example_task_spec() -> TaskSpec:
    return _example_task()[0]


def _example_machine() -> tuple[MachineSpec, InputFile]:
    """The built-in example's machine spec and the record of the text it was parsed from."""
    source, text = examples.MACHINE_SOURCE, examples.example_text("machine.yaml")
    spec = machine_from_dict(parse_yaml(text, source), source)
    return spec, example_input("machine", "machine.yaml", text)


def _example_task() -> tuple[TaskSpec, InputFile]:
    source, text = examples.TASK_SOURCE, examples.example_text("task.yaml")
    spec = task_from_dict(parse_yaml(text, source), source)
    return spec, example_input("task", "task.yaml", text)


def load_plant(path: str | Path) -> Plant:
    """Read, validate and build a machine file's plant."""
    path = Path(path)
    return build_plant(load_machine_spec(path), str(path), path.parent)


MACHINE_DICT_SOURCE = "<machine dict>"
TASK_DICT_SOURCE = "<task dict>"


def case_from_dicts(
    machine: Mapping[str, Any],
    task: Mapping[str, Any],
    *,
    base_dir: str | Path | None = None,
    machine_source: str = MACHINE_DICT_SOURCE,
    task_source: str = TASK_DICT_SOURCE,
) -> Case:
    """A case from a machine and a task given as Python dicts, as in a notebook.

    The dicts hold what the YAML files hold, with the same schema and the same checks:
    quantities as strings with their unit (``"100 mm"``, ``"230 bar"``), unknown or misspelt
    fields refused, every value within its bounds, cross-references resolved. So
    ``yaml.safe_load`` of a file's text gives a dict this accepts exactly when
    :func:`load_case` accepts the file. The dicts are only read: changing them afterwards
    does not change the case.

    Args:
        machine: a machine file's content (``name``, ``dh`` or ``urdf``, ``actuators``,
            ``pumps``, ...).
        task: a task file's content (``name``, ``load``, ``path``, ``timing``, ...).
        base_dir: the folder a relative ``urdf.file`` is read from (default: the working
            directory).
        machine_source, task_source: how errors and reports name the two inputs.

    Raises:
        InputError: naming ``machine_source`` or ``task_source`` and the field, as for the
            files (``<machine dict>: actuators[0].bore: ...``).
    """
    machine_spec = machine_from_dict(_top_mapping(machine, machine_source), machine_source)
    task_spec = task_from_dict(_top_mapping(task, task_source), task_source)
    anchor = None if base_dir is None else Path(base_dir)
    return case_from_specs(machine_spec, task_spec, machine_source, task_source, anchor)


def _top_mapping(data: object, source: str) -> dict[str, Any]:
    """``data`` as a parsed file's top-level mapping, within the files' size and depth bounds
    (a dict that contains itself is refused, not followed forever)."""
    if not isinstance(data, Mapping):
        raise InputError(
            source, "", f"expected a mapping (a dict) at the top, found {type(data).__name__}"
        )
    data = dict(data)
    check_size(data, source)
    return data


def load_machine(machine_path: str | Path) -> tuple[Plant, Params, tuple[InputFile, ...]]:
    """A machine file alone: its plant, its parameters without a load, and the files read
    (the machine and its URDF), for what needs no task (a load chart).

    Raises:
        InputError: naming the file and the field of anything wrong.
    """
    source = str(machine_path)
    spec, read = _read_machine(machine_path)
    urdf: list[InputFile] = []
    plant = build_plant(spec, source, Path(machine_path).parent, urdf)
    params = build_params(spec, None)
    try:
        plant.check(params)
    except ParameterError as err:
        raise InputError(source, file_field(plant, err.field, source, "")[1], err.problem) from None
    return plant, params, in_order([read, *urdf])


def _example_folder(crane: str) -> str:
    if crane not in examples.CRANES:
        expected = ", ".join(examples.CRANES)
        raise InputError("crane", "", f"unknown example '{crane}'; expected one of: {expected}")
    return examples.CRANES[crane][0]


def example_dicts(crane: str = "loader") -> tuple[dict[str, Any], dict[str, Any]]:
    """A built-in example's machine.yaml and task.yaml as dicts (what
    :func:`case_from_dicts` takes): ``"loader"`` (the example the commands run without
    files), ``"extension"`` (the same crane with a telescopic stage) or ``"forestry"`` (a
    four-bar tilt linkage).

    Raises:
        InputError: an unknown crane.
    """
    folder = _example_folder(crane)
    machine = parse_yaml(examples.example_text("machine.yaml", folder), "machine.yaml")
    task = parse_yaml(examples.example_text("task.yaml", folder), "task.yaml")
    return machine, task


def example_case(crane: str = "loader") -> Case:
    """A built-in example as a case, read like its files (their provenance the example's):
    ``example_case()`` is ``load_case(None, None)``; ``"extension"`` and ``"forestry"`` the
    other cranes of ``hydrotraj example --crane``.

    Raises:
        InputError: an unknown crane.
    """
    folder = _example_folder(crane)
    if folder == examples.EXAMPLE:
        return load_case(None, None)
    specs, reads = [], []
    for role, name in (("machine", "machine.yaml"), ("task", "task.yaml")):
        text = examples.example_text(name, folder)
        source = f"example {crane} {name}"
        parse = machine_from_dict if role == "machine" else task_from_dict
        specs.append(parse(parse_yaml(text, source), source))
        reads.append(example_input(role, f"{crane}/{name}", text))
    machine, task = specs
    return case_from_specs(
        machine, task, f"example {crane} machine.yaml", f"example {crane} task.yaml", None, reads
    )


def load_case(machine_path: str | Path | None, task_path: str | Path | None) -> Case:
    """Read and validate both files (None: the built-in example's) into a case.

    Raises:
        InputError: naming the file and the field of anything wrong.
    """
    if machine_path is None:
        (machine, machine_read), base_dir = _example_machine(), None
        machine_source = examples.MACHINE_SOURCE
    else:
        machine_source, base_dir = str(machine_path), Path(machine_path).parent
        machine, machine_read = _read_machine(machine_path)
    if task_path is None:
        (task, task_read), task_source = _example_task(), examples.TASK_SOURCE
    else:
        (task, task_read), task_source = _read_task(task_path), str(task_path)
    inputs = (machine_read, task_read)
    return case_from_specs(machine, task, machine_source, task_source, base_dir, inputs)


def file_field(plant: Plant, path: str, machine_source: str, task_source: str) -> tuple[str, str]:
    """Where a parameter path is written: (file, field), e.g. ``actuators[0].bore``."""
    parts = path.split(".")
    if parts[0] == "load":
        return task_source, path
    if parts[0] in ("actuators", "pumps") and len(parts) >= 2:
        names = [c.name for c in (plant.actuators if parts[0] == "actuators" else plant.pumps)]
        if parts[1] in names:
            rest = ".".join(parts[2:])
            field = f"{parts[0]}[{names.index(parts[1])}]"
            return machine_source, f"{field}.{rest}" if rest else field
    return machine_source, path


# --- the chain --------------------------------------------------------------------------------


def _body(spec: MassSpec, name: str) -> Body:
    return Body(name, spec.mass, tuple(spec.com), spec.inertia_matrix())


def _dh_rows(spec: MachineSpec) -> list[DHRow]:
    assert spec.dh is not None
    return [
        DHRow(
            name=row.name,
            kind=row.type,
            a=row.a,
            alpha=row.alpha,
            d=row.d,
            theta=row.theta,
            offset=row.offset,
            limits=row.limits,
            body=_body(row.body, row.body.name),
            max_speed=row.max_speed,
            axis=row.axis,
            max_acceleration=row.max_acceleration,
        )
        for row in spec.dh.joints
    ]


def _check_unique_dh_names(spec: MachineSpec, source: str) -> None:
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


def _coupling_row(spec, chain: Chain, source: str, field: str) -> CouplingRow:
    """A coupling of the file, its offset in the coupled joint's variable (rad or m)."""
    kind = "revolute"
    if spec.joint in chain.joint_names:
        kind = chain.joint_kinds[chain.index(spec.joint)]
    try:
        offset = _joint_si(spec.offset, kind)
    except UnitError as err:
        raise InputError(source, f"{field}.offset", str(err)) from None
    return CouplingRow(joint=spec.joint, offset=offset, masters=dict(spec.masters))


def _coupling(chain: Chain, rows: list[CouplingRow], fields: list[str], source: str) -> Coupling:
    try:
        return build_coupling(chain.joint_names, rows)
    except DomainError as err:
        index = int(err.field[1 : err.field.index("]")])
        rest = err.field[err.field.index("]") + 2 :]
        field = fields[index] if fields[index].startswith("urdf") else f"{fields[index]}.{rest}"
        raise InputError(source, field, err.problem) from None


def _check_joint_counts(chain: Chain, coupling: Coupling, source: str, field: str) -> None:
    """At most MAX_JOINTS joints and MAX_INDEPENDENT_JOINTS independent ones: the memory of
    Pinocchio's working data grows with the cube of the joint count (with seven joints a
    joint in the wrench model), and no manipulator hydrotraj is for has more."""
    if chain.nq > MAX_JOINTS:
        raise InputError(
            source, field, f"has {chain.nq} joints; hydrotraj supports at most {MAX_JOINTS}"
        )
    independent = len(coupling.independent)
    if not 1 <= independent <= MAX_INDEPENDENT_JOINTS:
        raise InputError(
            source,
            field,
            f"has {independent} independent joints; hydrotraj supports 1 to "
            f"{MAX_INDEPENDENT_JOINTS} (passive joints that follow others are couplings)",
        )


def _unknown_link(name: str, chain: Chain) -> str:
    return f"unknown link '{name}'; expected one of: {', '.join(chain.links)}"


# --- actuators and pumps ----------------------------------------------------------------------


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
            used[item.name] = "an actuator" if section == "actuators" else "a pump"


def _pump_layouts(spec: MachineSpec, source: str) -> tuple[PumpLayout, ...]:
    """Which pump feeds which actuator: at most one each. An actuator fed by no pump needs a
    relief pressure of its own (its flow is then not checked)."""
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
    for i, act in enumerate(spec.actuators):
        if act.name not in pump_of and act.relief_pressure is None:
            raise InputError(
                source,
                f"actuators[{i}].relief_pressure",
                f"actuator '{act.name}' is fed by no pump and has no relief_pressure of its "
                "own; list it in a pump's 'feeds' or give its relief_pressure",
            )
    _counterbalances_on_cylinders(spec, source)
    return tuple(PumpLayout(p.name, tuple(p.feeds)) for p in spec.pumps)


def _counterbalances_on_cylinders(spec: MachineSpec, source: str) -> None:
    """A counterbalance valve holds one side of a cylinder: a section of a motor has none."""
    motors = {a.name for a in spec.actuators if isinstance(a, MotorSpec)}
    for i, pump in enumerate(spec.pumps):
        for name, section in getattr(pump, "sections", {}).items():
            if section.counterbalance is not None and name in motors:
                raise InputError(
                    source,
                    f"pumps[{i}].sections.{name}.counterbalance",
                    f"a counterbalance valve sits on a cylinder's side; '{name}' is a motor",
                )


def _check_one_drive_per_joint(
    actuators: tuple[ActuatorLayout, ...], chain: Chain, coupling: Coupling, source: str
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


def _actuator(spec, chain: Chain, coupling: Coupling, source: str, where: str) -> ActuatorLayout:
    column = _driven_column(spec.joint, chain, coupling, source, where)
    if isinstance(spec, MotorSpec):
        if chain.joint_kinds[chain.index(spec.joint)] != "revolute":
            raise InputError(
                source,
                f"{where}.joint",
                f"a motor turns; joint '{spec.joint}' slides (use a cylinder)",
            )
        return ActuatorLayout(spec.name, "motor", spec.joint, column)
    if isinstance(spec, TableCylinderSpec):
        geometry = _table_geometry(spec, chain, source, where)
        return ActuatorLayout(spec.name, "cylinder_table", spec.joint, column, geometry)
    if isinstance(spec, FourBarCylinderSpec):
        geometry, _ = _fourbar(spec, chain, source, where)
        return ActuatorLayout(spec.name, "cylinder_fourbar", spec.joint, column, geometry)
    assert isinstance(spec, CylinderSpec)
    return ActuatorLayout(
        spec.name, "cylinder", spec.joint, column, _point_geometry(spec, chain, source, where)
    )


def _attached(
    end: AttachmentSpec, expected: int, joint: str, chain: Chain, source: str, field: str
) -> np.ndarray:
    """A point fixed to the body of q index ``expected`` (the driven joint's parent or child),
    in that body's joint frame."""
    if end.link not in chain.links:
        raise InputError(source, f"{field}.link", _unknown_link(end.link, chain))
    frame = chain.links[end.link]
    if frame.joint != expected:
        body = "parent body" if expected != chain.index(joint) else "child body"
        raise InputError(
            source,
            f"{field}.link",
            f"'{end.link}' does not move with the {body} of joint '{joint}'; a cylinder and "
            "its linkage span one joint (use type: cylinder_table for other linkages)",
        )
    return frame.placement.act(np.asarray(end.point, dtype=float))


def _point_geometry(spec: CylinderSpec, chain: Chain, source: str, where: str):
    k = chain.index(spec.joint)
    parent = chain.parent_joint(k)
    base = _attached(spec.base_end, parent, spec.joint, chain, source, f"{where}.base_end")
    rod = _attached(spec.rod_end, k, spec.joint, chain, source, f"{where}.rod_end")
    return point_geometry(chain, k, base, rod)


def _fourbar(
    spec: FourBarCylinderSpec, chain: Chain, source: str, where: str
) -> tuple[FourBarGeometry, list[BracketJoint]]:
    """The linkage's geometry from the drawing's pins, and its two brackets as joints."""
    k = chain.index(spec.joint)
    if chain.joint_kinds[k] != "revolute":
        raise InputError(
            source, f"{where}.joint", f"a four-bar linkage turns a joint; '{spec.joint}' slides"
        )
    parent, link = chain.parent_joint(k), spec.linkage
    placement = chain.model.jointPlacements[k + 1]

    def on_parent(end: AttachmentSpec | RodEndSpec, field: str) -> np.ndarray:
        return placement.actInv(_attached(end, parent, spec.joint, chain, source, field))

    base = on_parent(spec.base_end, f"{where}.base_end")
    rocker = on_parent(link.rocker.pivot, f"{where}.linkage.rocker.pivot")
    pin_drawn = on_parent(link.pin, f"{where}.linkage.pin")
    coupler = _attached(
        link.coupler.pivot, k, spec.joint, chain, source, f"{where}.linkage.coupler.pivot"
    )
    axis = chain.axes[k]
    q = link.drawn_at
    coupler_drawn = _turned(coupler, axis, q)

    def in_plane(v: np.ndarray) -> float:
        return float(np.linalg.norm(v - (v @ axis) * axis))

    _check_drawing(
        source,
        where,
        {
            "linkage.pin": ("the rocker's pivot", in_plane(pin_drawn - rocker)),
            "linkage.coupler.pivot": ("the common pin", in_plane(pin_drawn - coupler_drawn)),
            "linkage.rocker.pivot": ("the coupler's pivot", in_plane(coupler_drawn - rocker)),
            "base_end": ("the common pin", float(np.linalg.norm(pin_drawn - base))),
        },
    )
    if in_plane(coupler) < MIN_LINK:
        raise InputError(
            source,
            f"{where}.linkage.coupler.pivot",
            "lies on the joint's axis: turning the joint would not move it, so the cylinder "
            "could not turn the joint",
        )
    drawn = (in_plane(pin_drawn - rocker), in_plane(pin_drawn - coupler_drawn))
    lengths = _bracket_lengths(link, drawn, source, f"{where}.linkage")
    geometry = FourBarGeometry(
        base_point=base,
        rocker_pivot=rocker,
        coupler_pivot=coupler,
        rocker_length=lengths[0],
        coupler_length=lengths[1],
        assembly=assembly_of(rocker, coupler_drawn, pin_drawn, axis),
        axis=axis.copy(),
        name=spec.name,
        pin_height=float(pin_drawn @ axis),
    )
    try:
        state = geometry.solve(np.array([q]))
    except LinkageError as err:
        field = "linkage.pin" if _both_lengths(link) else "linkage"
        raise InputError(source, f"{where}.{field}", f"as drawn, {err.reason}") from None
    angles = [float(a[0]) for a in bracket_angles(state, np.array([q]))]
    if _both_lengths(link):
        _check_closure(geometry, angles[0], pin_drawn, drawn, spec.joint, q, source, where)
    if link.rod_end is not None:
        rod = on_parent(link.rod_end, f"{where}.linkage.rod_end")
        geometry = _with_rod_end(geometry, link.rod_end.bracket, rod, angles, q, source, where)
    frame = pin.SE3(geometry.body_rotation(), np.zeros(3))
    rocker_at = placement * pin.SE3(np.eye(3), rocker)
    coupler_at = pin.SE3(np.eye(3), coupler)
    drawn_child = placement * pin.SE3(_rotation(axis, q), np.zeros(3))
    # The brackets' body frames as drawn, in the parent joint's frame: where a body given
    # in the parent's link frame is taken from.
    drawn_rocker = rocker_at * pin.SE3(_rotation(axis, angles[0]), np.zeros(3)) * frame
    drawn_coupler = (
        drawn_child * coupler_at * pin.SE3(_rotation(axis, angles[1] - q), np.zeros(3)) * frame
    )
    drawing = chain.links[link.pin.link].placement
    brackets = [
        BracketJoint(f"{spec.name}.rocker", parent, rocker_at, axis,
                     _inertia(link.rocker, drawn_rocker, drawing), frame),
        BracketJoint(f"{spec.name}.coupler", k, coupler_at, axis,
                     _inertia(link.coupler, drawn_coupler, drawing), frame),
    ]  # fmt: skip
    return geometry, brackets


MIN_LINK = 1e-3
"""Pins of a four-bar closer than this (m, across the joint axis) are one pin: no linkage."""
CLOSURE = 1e-6
"""A drawing's pins must agree with the brackets' lengths to this (m)."""


def _rotation(axis: np.ndarray, angle: float) -> np.ndarray:
    """(3, 3) the turn by ``angle`` (rad) about the unit ``axis``."""
    return pin.AngleAxis(float(angle), np.asarray(axis, dtype=float)).matrix()


def _turned(point: np.ndarray, axis: np.ndarray, angle: float) -> np.ndarray:
    """``point`` (3,) turned about the unit ``axis`` through the origin by ``angle``."""
    along = axis * float(axis @ point)
    return along + (point - along) * np.cos(angle) + np.cross(axis, point) * np.sin(angle)


def _both_lengths(link: LinkageSpec) -> bool:
    return link.rocker.length is not None and link.coupler.length is not None


def _bracket_lengths(
    link: LinkageSpec, drawn: tuple[float, float], source: str, where: str
) -> tuple[float, float]:
    """The rocker's and the coupler's lengths (m): those given, else the drawn pins'
    distances. One given alone must be the drawn one to CLOSURE; with both, the loop they
    close must meet the drawn pin (checked once the linkage is solved)."""
    brackets = (("rocker", link.rocker), ("coupler", link.coupler))
    if not _both_lengths(link):
        for (name, bracket), distance in zip(brackets, drawn, strict=True):
            if bracket.length is not None and abs(bracket.length - distance) > CLOSURE:
                raise InputError(
                    source,
                    f"{where}.{name}.length",
                    f"is {bracket.length:.4f} m, but the drawn pins put the common pin "
                    f"{distance:.4f} m from the {name}'s pivot across the joint axis "
                    f"({_miss(abs(bracket.length - distance))} off): correct the pins or the "
                    "length",
                )
    rocker, coupler = (
        distance if bracket.length is None else bracket.length
        for (_, bracket), distance in zip(brackets, drawn, strict=True)
    )
    return rocker, coupler


def _check_closure(
    geometry: FourBarGeometry,
    rocker_angle: float,
    pin_drawn: np.ndarray,
    drawn: tuple[float, float],
    joint: str,
    q: float,
    source: str,
    where: str,
) -> None:
    """With both brackets' lengths given, the loop they close at ``drawn_at`` must meet the
    drawn common pin (across the axis) to CLOSURE."""
    e1, e2, axis = geometry.body_rotation().T
    closed = geometry.rocker_pivot + geometry.rocker_length * (
        np.cos(rocker_angle) * e1 + np.sin(rocker_angle) * e2
    )
    miss = closed - pin_drawn
    miss = float(np.linalg.norm(miss - (miss @ axis) * axis))
    if miss > CLOSURE:
        raise InputError(
            source,
            f"{where}.linkage.pin",
            f"the loop does not close as drawn: at {joint} {np.degrees(q):.4g} deg (drawn_at) "
            f"brackets of {geometry.rocker_length:.4f} m (rocker) and "
            f"{geometry.coupler_length:.4f} m (coupler) meet {_miss(miss)} from this pin, "
            f"which is {drawn[0]:.4f} m and {drawn[1]:.4f} m from their pivots: correct the "
            "pin, drawn_at or the lengths",
        )


def _miss(metres: float) -> str:
    return f"{metres * 1e3:.4g} mm" if metres < 0.1 else f"{metres:.4f} m"


def _with_rod_end(
    geometry: FourBarGeometry,
    bracket: str,
    rod: np.ndarray,
    angles: list[float],
    q: float,
    source: str,
    where: str,
) -> FourBarGeometry:
    """The geometry with its rod end at the drawn point ``rod`` (3,) of a bracket, held in
    that bracket's frame (origin at its pivot, x towards the common pin) as drawn."""
    e1, e2, axis = geometry.body_rotation().T
    if bracket == "rocker":
        origin, angle = geometry.rocker_pivot, angles[0]
    else:
        origin, angle = _turned(geometry.coupler_pivot, axis, q), angles[1]
    x = np.cos(angle) * e1 + np.sin(angle) * e2
    offset = rod - origin
    local = np.array([offset @ x, offset @ np.cross(axis, x), offset @ axis])
    field = f"{where}.linkage.rod_end"
    if bracket == "rocker" and float(np.hypot(local[0], local[1])) < MIN_LINK:
        raise InputError(
            source,
            field,
            f"lies on the rocker's pivot axis ({float(np.hypot(local[0], local[1])) * 1e3:.3g}"
            " mm from it): the cylinder could not turn the rocker",
        )
    if float(np.linalg.norm(rod - geometry.base_point)) < MIN_LINK:
        raise InputError(
            source, field, "is on the cylinder's base end as drawn: a cylinder of no length"
        )
    return dataclasses.replace(geometry, rod_bracket=bracket, rod_point=local)


def _check_drawing(source: str, where: str, spans: dict[str, tuple[str, float]]) -> None:
    """Refuse a drawing whose pins coincide (a bracket of no length, a cylinder of none)."""
    for field, (other, span) in spans.items():
        if not span >= MIN_LINK:
            raise InputError(
                source,
                f"{where}.{field}",
                f"is {span * 1e3:.3g} mm from {other} as drawn: at least {MIN_LINK * 1e3:g} mm "
                "apart, or the linkage has a bracket (or a cylinder) of no length",
            )


def _inertia(bracket: BracketSpec, drawn: pin.SE3, drawing: pin.SE3) -> pin.Inertia:
    """A bracket's body in its body frame; given in the drawing's link frame (``frame:
    parent``), moved from there (``drawing``, in the parent joint's frame) into the body
    frame as drawn (``drawn``, likewise)."""
    body = bracket.body
    if body is None:
        return pin.Inertia.Zero()
    inertia = pin.Inertia(body.mass, np.asarray(body.com, dtype=float), body.inertia_matrix())
    if bracket.frame == "parent":
        return (drawn.inverse() * drawing).act(inertia)
    return inertia


def _table_geometry(
    spec: TableCylinderSpec, chain: Chain, source: str, where: str
) -> TableGeometry:
    k = chain.index(spec.joint)
    angle = []
    for i, value in enumerate(spec.table.angle):
        try:
            angle.append(_joint_si(value, chain.joint_kinds[k]))
        except UnitError as err:
            raise InputError(source, f"{where}.table.angle[{i}]", str(err)) from None
    if len(angle) != len(spec.table.length):
        raise InputError(
            source, f"{where}.table", "'angle' and 'length' must have the same number of entries"
        )
    if any(b <= a for a, b in itertools.pairwise(angle)):
        raise InputError(source, f"{where}.table.angle", "must be strictly increasing")
    return TableGeometry(np.array(angle), np.array(spec.table.length, dtype=float))
