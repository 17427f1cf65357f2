"""The machine as a drawing: its links, cylinders and load at chosen instants of a run.

Computed from the run alone (its joint positions and the chain's fixed kinematics it
carries), so a result from a worker can be drawn too. Everything is in the base frame (m);
the side and top views are projections of the same points (see :func:`side_view`,
:func:`top_view`), and the 3D view of the HTML report gets the same points as JSON, so every
picture of the machine shows one geometry. The tests hold the joints to Pinocchio's forward
kinematics and each cylinder's drawn length to the length the physics used.

Shapes: points (3,) or (K, 3) m; a segment (2, 3) m.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from hydrotraj.limits import limit_name
from hydrotraj.plant.geometry import PointGeometry
from hydrotraj.plant.kinematics import FixedChain, Placements, joint_base, placements
from hydrotraj.plant.linkage import FourBarGeometry

if TYPE_CHECKING:
    from hydrotraj.result import Result


@dataclass(frozen=True)
class Pose:
    """The machine at one instant.

    Attributes:
        label: ``"S"``, ``"M"``, ``"E"`` for a path point; what was exceeded for the worst
            instant of the worst violation.
        t: the instant (s); sample: its index in the run.
        joints: (n, 3) origins of the machine's joints after their motion, in q order (the
            brackets of four-bar linkages included).
        links: (M, 2, 3) the links drawn as segments: base → first joint → … → the load
            link's origin, and each bracket from its pivot to its common pin.
        cylinders: name -> (2, 3) base end and rod end of each cylinder whose ends are known
            (two-point and four-bar cylinders; a length table has none).
        motors: name -> (3,) where each motor turns its joint.
        load: (3,) the load point (the load's centre of mass, or the load link's origin).
        worst: True for the worst instant of the worst violation.
        load_axes: (3, 3) the load's axes (columns) in the base frame: its link's joint
            frame, which the load's box is given in.
    """

    label: str
    t: float
    sample: int
    joints: np.ndarray
    links: np.ndarray
    cylinders: dict[str, np.ndarray]
    motors: dict[str, np.ndarray]
    load: np.ndarray
    worst: bool = False
    load_axes: np.ndarray | None = None


@dataclass(frozen=True)
class MachineDrawing:
    """The poses to draw, the load's path and how the views look at them.

    Attributes:
        poses: at each path point and, if the run has a violation, at its worst instant.
        load_path: (N, 3) the load point at every sample.
        up: (3,) unit vector against gravity.
        pivot: (3,) a point of the side view's plane: the slewing joint's axis, or the base.
        slew_axis: True when the first joint turns the machine about the vertical: the side
            view's plane then turns with it (through the axis and the load); otherwise the
            plane is fixed, ``side_direction`` (3,) its horizontal direction.
        notes: what the drawing leaves out (cylinders given by a length table).
    """

    poses: tuple[Pose, ...]
    load_path: np.ndarray
    up: np.ndarray
    pivot: np.ndarray
    slew_axis: bool
    side_direction: np.ndarray
    notes: tuple[str, ...]


VERTICAL = 1.0 - 1e-6
"""|cos| between a joint axis and the vertical from which the joint is a slew."""


def machine_drawing(run: Result) -> MachineDrawing:
    """The machine at the run's path points and at the worst instant of its worst violation."""
    poses = [
        (name, run.sample_at(float(t)), False)
        for name, t in zip(run.trajectory.point_names, run.trajectory.knots, strict=True)
    ]
    violations = run.verdict.violations
    if violations:
        v = violations[0]
        what = f"worst: {limit_name(v.limit, v.component)} {v.worst_ratio * 100:.0f} %"
        poses.append((f"{what} at {v.t_worst:.2f} s", v.sample, True))
    chain = run.state.load_point.chain
    frames = placements(chain, run.q[[sample for _, sample, _ in poses]])
    drawn = tuple(
        _pose(run, frames, i, label, sample, worst)
        for i, (label, sample, worst) in enumerate(poses)
    )
    tables = [a.name for a in run.layout.actuators if a.kind == "cylinder_table"]
    notes = (f"drawn without its cylinder (a length table): {', '.join(tables)}",) if tables else ()
    slew, pivot, direction = _side_plane(chain, run.load_position)
    return MachineDrawing(drawn, run.load_position, chain.up.copy(), pivot, slew, direction, notes)


ANIMATION_FRAMES = 160
"""Instants of a run the 3D view's time slider steps through (evenly over the run)."""


def animation(run: Result, count: int = ANIMATION_FRAMES) -> tuple[Pose, ...]:
    """The machine at ``count`` instants evenly over the run (fewer for a run of fewer
    samples), first and last included: what the 3D view plays."""
    samples = np.unique(np.round(np.linspace(0, len(run.t) - 1, count)).astype(int))
    frames = placements(run.state.load_point.chain, run.q[samples])
    return tuple(_pose(run, frames, i, "", int(s), False) for i, s in enumerate(samples))


def _side_plane(chain: FixedChain, load_path: np.ndarray) -> tuple[bool, np.ndarray, np.ndarray]:
    """(slewing, pivot, direction) of the side view. A first joint turning about the vertical
    is a slew: the plane turns with the machine, through its axis. Otherwise the plane is
    fixed: perpendicular to the first revolute joint's axis (the plane an arm of horizontal
    joints moves in), facing the load's start; the base's x axis made horizontal if there is
    no such joint."""
    east, _ = horizontal_basis(chain.up)
    first_axis = chain.rotation[0] @ chain.axis[0]  # a machine has one joint at least
    if not chain.prismatic[0] and abs(first_axis @ chain.up) > VERTICAL:
        return True, chain.translation[0].copy(), east
    revolute = [k for k in range(len(chain.parent)) if not chain.prismatic[k]]
    direction = east
    if revolute:
        frames = placements(chain, np.zeros((1, len(chain.parent))), list(range(revolute[0] + 1)))
        axis = frames.rotation[0, revolute[0]] @ chain.axis[revolute[0]]
        across = np.cross(chain.up, axis)
        if np.linalg.norm(across) > 1e-6:
            direction = across / np.linalg.norm(across)
    if len(load_path) and float(load_path[0] @ direction) < 0.0:
        direction = -direction
    return False, np.zeros(3), direction


def _pose(run: Result, frames: Placements, i: int, label: str, sample: int, worst: bool) -> Pose:
    point = run.state.load_point
    chain = point.chain
    joints = frames.origin[i]
    brackets = _bracket_joints(run)
    segments = []
    for k in chain.ancestors(point.joint):
        parent = int(chain.parent[k])
        start = np.zeros(3) if parent < 0 else joints[parent]
        segments.append((start, joints[k]))
    link_end = frames.rotation[i, point.joint] @ point.link_origin + joints[point.joint]
    load = run.load_position[sample]
    segments += [(joints[point.joint], link_end), (link_end, load)]
    cylinders: dict[str, np.ndarray] = {}
    motors: dict[str, np.ndarray] = {}
    names = run.layout.joint_names
    for act in run.layout.actuators:
        k = names.index(act.joint)
        geometry = act.geometry
        if isinstance(geometry, PointGeometry | FourBarGeometry):
            rotation, origin = joint_base(chain, frames, k)
            base = rotation[i] @ geometry.base_point + origin[i]
        if isinstance(geometry, PointGeometry):
            rod = frames.rotation[i, k] @ geometry.rod_point + joints[k]
            cylinders[act.name] = np.array([base, rod])
        elif isinstance(geometry, FourBarGeometry):
            rocker, coupler = brackets[act.name]
            pin = _common_pin(geometry, frames, i, rocker)
            bracket, local = geometry.rod_end_in_bracket()
            carrier = rocker if bracket == "rocker" else coupler
            rod = _on_bracket(geometry, frames, i, carrier, local)
            cylinders[act.name] = np.array([base, rod])
            segments += [(joints[rocker], pin), (joints[coupler], pin)]
            if geometry.rod_bracket is not None:  # the rod end on the bracket's plate
                segments += [(joints[carrier], rod), (rod, pin)]
        elif act.kind == "motor":
            motors[act.name] = joints[k].copy()
    return Pose(
        label=label,
        t=float(run.t[sample]),
        sample=sample,
        joints=joints.copy(),
        links=np.array(segments, dtype=float).reshape(-1, 2, 3),
        cylinders=cylinders,
        motors=motors,
        load=load.copy(),
        worst=worst,
        load_axes=frames.rotation[i, point.joint].copy(),
    )


def _bracket_joints(run: Result) -> dict[str, tuple[int, int]]:
    """Four-bar actuator -> q indices of its rocker and coupler joints (named after it)."""
    names = run.layout.joint_names
    return {
        a.name: (names.index(f"{a.name}.rocker"), names.index(f"{a.name}.coupler"))
        for a in run.layout.actuators
        if a.kind == "cylinder_fourbar"
    }


def _common_pin(geometry: FourBarGeometry, frames: Placements, i: int, rocker: int) -> np.ndarray:
    """(3,) the four-bar's common pin: the rocker's length along the rocker body's x axis
    (which points from its pivot to the pin), at the pin's height along the joint axis."""
    height = 0.0
    if geometry.pin_height is not None:
        height = geometry.pin_height - float(geometry.rocker_pivot @ geometry.axis)
    return _on_bracket(geometry, frames, i, rocker, np.array([geometry.rocker_length, 0, height]))


def _on_bracket(
    geometry: FourBarGeometry, frames: Placements, i: int, joint: int, local: np.ndarray
) -> np.ndarray:
    """(3,) a point (3,) of a bracket's body frame (x from its pivot to the common pin, z
    along the axis) in the base frame, the bracket being joint ``joint``."""
    in_joint = geometry.body_rotation() @ local
    return frames.rotation[i, joint] @ in_joint + frames.origin[i, joint]


# --- views: projections of the base-frame points ----------------------------------------------


def horizontal_basis(up: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit horizontal vectors (east, north): the base x axis made horizontal (its y
    axis where x is vertical), and up × east. With z up they are x and y."""
    east = np.array([1.0, 0.0, 0.0]) - up[0] * up
    if np.linalg.norm(east) < 1e-9:
        east = np.array([0.0, 1.0, 0.0]) - up[1] * up
    east /= np.linalg.norm(east)
    return east, np.cross(up, east)


def z_up(up: np.ndarray) -> bool:
    """Whether the vertical is the base's z axis (then the views' axes are x, y, z)."""
    return bool(up[2] > VERTICAL)


def top_view(drawing: MachineDrawing, points: np.ndarray) -> np.ndarray:
    """(K, 2) points seen from above: their horizontal coordinates (m) along east, north."""
    east, north = horizontal_basis(drawing.up)
    points = np.atleast_2d(points)
    return np.column_stack([points @ east, points @ north])


def side_view(drawing: MachineDrawing, points: np.ndarray, toward: np.ndarray) -> np.ndarray:
    """(K, 2) points seen from the side: (reach, m; height, m). For a slewing machine the
    plane is the vertical one through the slew axis and ``toward`` (3,) (the load; (K, 3),
    one per point, for a path that turns with the machine), reach measured from the axis;
    otherwise the drawing's fixed plane. Points behind the axis (or the base) get a negative
    reach."""
    points = np.atleast_2d(points)
    if drawing.slew_axis:
        east, north = horizontal_basis(drawing.up)
        rel = np.broadcast_to(toward, points.shape) - drawing.pivot
        angle = np.arctan2(rel @ north, rel @ east)
        direction = np.cos(angle)[:, None] * east + np.sin(angle)[:, None] * north
    else:
        direction = np.broadcast_to(drawing.side_direction, points.shape)
    reach = np.sum((points - drawing.pivot) * direction, axis=1)
    return np.column_stack([reach, points @ drawing.up])
