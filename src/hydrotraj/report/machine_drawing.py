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

from hydrotraj.limits import TITLES
from hydrotraj.plant.geometry import PointGeometry
from hydrotraj.plant.kinematics import Placements, placements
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


@dataclass(frozen=True)
class MachineDrawing:
    """The poses to draw, the load's path and the vertical.

    Attributes:
        poses: at each path point and, if the run has a violation, at its worst instant.
        load_path: (N, 3) the load point at every sample.
        up: (3,) unit vector against gravity; pivot: (3,) a point of the first joint's axis,
            about which the side view turns with the machine.
        notes: what the drawing leaves out (cylinders given by a length table).
    """

    poses: tuple[Pose, ...]
    load_path: np.ndarray
    up: np.ndarray
    pivot: np.ndarray
    notes: tuple[str, ...]


def machine_drawing(run: Result) -> MachineDrawing:
    """The machine at the run's path points and at the worst instant of its worst violation."""
    instants = [
        (name, float(t), False)
        for name, t in zip(run.trajectory.point_names, run.trajectory.knots, strict=True)
    ]
    violations = run.verdict.violations
    if violations:
        v = violations[0]
        what = f"worst: {TITLES.get(v.limit, v.limit)} {v.component} {v.worst_ratio * 100:.0f} %"
        instants.append((f"{what} at {v.t_worst:.2f} s", v.t_worst, True))
    samples = [_sample_at(run.t, t) for _, t, _ in instants]
    point = run.state.load_point
    frames = placements(point.chain, run.q[samples])
    poses = tuple(
        _pose(run, frames, i, label, run.t[sample], sample, worst)
        for i, ((label, _, worst), sample) in enumerate(zip(instants, samples, strict=True))
    )
    tables = [a.name for a in run.layout.actuators if a.kind == "cylinder_table"]
    notes = (f"drawn without its cylinder (a length table): {', '.join(tables)}",) if tables else ()
    first = frames.origin[0, 0] if run.q.shape[1] else np.zeros(3)
    return MachineDrawing(poses, run.load_position, point.chain.up.copy(), first.copy(), notes)


def _sample_at(t: np.ndarray, instant: float) -> int:
    return int(np.argmin(np.abs(t - instant)))


def _pose(
    run: Result,
    frames: Placements,
    i: int,
    label: str,
    t: float,
    sample: int,
    worst: bool,
) -> Pose:
    point = run.state.load_point
    chain = point.chain
    joints = frames.origin[i]
    brackets = _bracket_joints(run)
    segments = []
    for k in point.chain.ancestors(point.joint):
        parent = int(chain.parent[k])
        start = np.zeros(3) if parent < 0 else joints[parent]
        segments.append((start, joints[k]))
    hang = frames.rotation[i, point.joint] @ point.link_origin + joints[point.joint]
    segments.append((joints[point.joint], hang))
    load = frames.rotation[i, point.joint] @ point.local + joints[point.joint]
    cylinders: dict[str, np.ndarray] = {}
    motors: dict[str, np.ndarray] = {}
    names = run.layout.joint_names
    for act in run.layout.actuators:
        k = names.index(act.joint)
        geometry = act.geometry
        if isinstance(geometry, PointGeometry):
            base = _before_motion(chain, frames, i, k) @ np.append(geometry.base_point, 1.0)
            rod = frames.rotation[i, k] @ geometry.rod_point + joints[k]
            cylinders[act.name] = np.array([base, rod])
        elif isinstance(geometry, FourBarGeometry):
            rocker, coupler = brackets[act.name]
            pin = _common_pin(geometry, frames, i, rocker)
            base = _before_motion(chain, frames, i, k) @ np.append(geometry.base_point, 1.0)
            cylinders[act.name] = np.array([base, pin])
            segments += [(joints[rocker], pin), (joints[coupler], pin)]
        elif act.kind == "motor":
            motors[act.name] = joints[k].copy()
    return Pose(
        label=label,
        t=float(t),
        sample=sample,
        joints=joints.copy(),
        links=np.array(segments, dtype=float).reshape(-1, 2, 3),
        cylinders=cylinders,
        motors=motors,
        load=load,
        worst=worst,
    )


def _bracket_joints(run: Result) -> dict[str, tuple[int, int]]:
    """Four-bar actuator -> q indices of its rocker and coupler joints (named after it)."""
    names = run.layout.joint_names
    return {
        a.name: (names.index(f"{a.name}.rocker"), names.index(f"{a.name}.coupler"))
        for a in run.layout.actuators
        if a.kind == "cylinder_fourbar"
    }


def _before_motion(chain, frames: Placements, i: int, k: int) -> np.ndarray:
    """(3, 4) joint k's frame before its own motion (its parent's frame and its fixed
    placement): where points of its parent's body given in joint k's frame are."""
    parent = int(chain.parent[k])
    rotation, translation = chain.rotation[k], chain.translation[k]
    if parent >= 0:
        rotation = frames.rotation[i, parent] @ rotation
        translation = frames.rotation[i, parent] @ translation + frames.origin[i, parent]
    return np.column_stack([rotation, translation])


def _common_pin(geometry: FourBarGeometry, frames: Placements, i: int, rocker: int) -> np.ndarray:
    """(3,) the four-bar's common pin: the rocker's length along the rocker body's x axis
    (which points from its pivot to the pin), at the pin's height along the joint axis."""
    e1 = geometry.body_rotation()[:, 0]
    height = 0.0
    if geometry.pin_height is not None:
        height = geometry.pin_height - float(geometry.rocker_pivot @ geometry.axis)
    local = geometry.rocker_length * e1 + height * geometry.axis
    return frames.rotation[i, rocker] @ local + frames.origin[i, rocker]


# --- views: projections of the base-frame points ----------------------------------------------


def horizontal_basis(up: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit horizontal vectors (east, north): the base x axis made horizontal (its y
    axis where x is vertical), and up × east."""
    east = np.array([1.0, 0.0, 0.0]) - up[0] * up
    if np.linalg.norm(east) < 1e-9:
        east = np.array([0.0, 1.0, 0.0]) - up[1] * up
    east /= np.linalg.norm(east)
    return east, np.cross(up, east)


def top_view(drawing: MachineDrawing, points: np.ndarray) -> np.ndarray:
    """(K, 2) points seen from above: their horizontal coordinates (m) along east, north."""
    east, north = horizontal_basis(drawing.up)
    points = np.atleast_2d(points)
    return np.column_stack([points @ east, points @ north])


def side_view(drawing: MachineDrawing, points: np.ndarray, toward: np.ndarray) -> np.ndarray:
    """(K, 2) points seen from the side, in the vertical plane through the first joint's axis
    and ``toward`` (3,) (a point the plane contains: the load): (reach from that axis, m;
    height, m). Points behind the axis get a negative reach. ``toward`` may be (K, 3), one per
    point, for a path that turns with the machine."""
    east, north = horizontal_basis(drawing.up)
    points = np.atleast_2d(points)
    toward = np.broadcast_to(toward, points.shape)
    rel = toward - drawing.pivot
    angle = np.arctan2(rel @ north, rel @ east)
    direction = np.cos(angle)[:, None] * east + np.sin(angle)[:, None] * north
    reach = np.sum((points - drawing.pivot) * direction, axis=1)
    return np.column_stack([reach, points @ drawing.up])
