"""Forward kinematics batched over samples: where every joint frame and a link's point are.

Pinocchio's ``forwardKinematics`` takes one configuration per call; the load's path, its
speed and the drawings need every sample, so the chain's placements are composed here in
numpy over all N samples at once (the same composition Pinocchio does: a joint's frame is its
parent's, then its fixed placement, then its motion about or along its axis). The tests hold
this to Pinocchio's ``forwardKinematics`` at 1e-12 m.

Shapes: q (N, nq) rad or m; rotations (N, nq, 3, 3); origins (N, nq, 3) m; points (N, 3) m.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hydrotraj.plant.chain import Chain


@dataclass(frozen=True, eq=False)
class Placements:
    """Every joint frame, after its motion, in the base frame at N samples.

    Attributes:
        rotation: (N, nq, 3, 3) orientation of joint k's frame.
        origin: (N, nq, 3) its origin (m).
    """

    rotation: np.ndarray
    origin: np.ndarray

    def point(self, joint: int, local: np.ndarray) -> np.ndarray:
        """(N, 3) a point fixed in joint ``joint``'s frame (-1: the base) at ``local`` (3,)."""
        local = np.asarray(local, dtype=float)
        if joint < 0:
            return np.broadcast_to(local, (len(self.origin), 3)).copy()
        return self.rotation[:, joint] @ local + self.origin[:, joint]


def _axis_rotations(axis: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """(N, 3, 3) rotations by (N,) angles about a unit (3,) axis (Rodrigues)."""
    x, y, z = axis
    k = np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])
    s, c = np.sin(angle)[:, None, None], np.cos(angle)[:, None, None]
    return np.eye(3) + s * k + (1.0 - c) * (k @ k)


@dataclass(frozen=True, eq=False)
class FixedChain:
    """The fixed part of a chain's kinematics as plain arrays (it pickles in a few hundred
    bytes, so a result can carry it back from a worker and compute positions when asked).

    Attributes:
        rotation, translation: (nq, 3, 3), (nq, 3) each joint's placement in its parent's
            frame (m).
        parent: (nq,) q index of each joint's parent (-1: the base).
        axis: (nq, 3) unit joint axes in the joints' own frames.
        prismatic: (nq,) True where the joint slides along its axis.
        up: (3,) unit vector against gravity (z when there is none): what "vertical" means
            in drawings.
    """

    rotation: np.ndarray
    translation: np.ndarray
    parent: np.ndarray
    axis: np.ndarray
    prismatic: np.ndarray
    up: np.ndarray

    def __post_init__(self) -> None:
        # Shared by every result of the plant: the arrays must not change under them.
        for array in (self.rotation, self.translation, self.parent, self.axis, self.prismatic):
            array.setflags(write=False)
        self.up.setflags(write=False)

    @classmethod
    def of(cls, chain: Chain) -> FixedChain:
        model, nq = chain.model, chain.nq
        fixed = [model.jointPlacements[k + 1] for k in range(nq)]
        return cls(
            rotation=np.array([p.rotation for p in fixed]).reshape(nq, 3, 3),
            translation=np.array([p.translation for p in fixed]).reshape(nq, 3),
            parent=np.array([int(model.parents[k + 1]) - 1 for k in range(nq)], dtype=int),
            axis=np.array(chain.axes, dtype=float).reshape(nq, 3),
            prismatic=np.array([kind == "prismatic" for kind in chain.joint_kinds], dtype=bool),
            up=_up(np.asarray(model.gravity.linear, dtype=float)),
        )

    def ancestors(self, joint: int) -> list[int]:
        """q indices of the joints that move joint ``joint``'s body, itself included, base
        first."""
        found = []
        while joint >= 0:
            found.append(joint)
            joint = int(self.parent[joint])
        return found[::-1]


def _up(gravity: np.ndarray) -> np.ndarray:
    norm = float(np.linalg.norm(gravity))
    return np.array([0.0, 0.0, 1.0]) if norm == 0.0 else -gravity / norm


def joint_base(chain: FixedChain, frames: Placements, k: int) -> tuple[np.ndarray, np.ndarray]:
    """(N, 3, 3), (N, 3) joint k's frame before its own motion: its parent's frame (from
    ``frames``) and its fixed placement; points of the parent's body given in joint k's frame
    sit there (a cylinder's base end)."""
    parent = chain.parent[k]
    n = len(frames.origin)
    if parent < 0:
        return (
            np.broadcast_to(chain.rotation[k], (n, 3, 3)),
            np.broadcast_to(chain.translation[k], (n, 3)),
        )
    rotation = frames.rotation[:, parent]
    return rotation @ chain.rotation[k], rotation @ chain.translation[k] + frames.origin[:, parent]


def placements(chain: FixedChain, q: np.ndarray, joints: list[int] | None = None) -> Placements:
    """Joint frames at (N, nq) configurations: every joint's, or only ``joints`` (a list
    closed under parents, base first; the others' entries are left undefined)."""
    q = np.atleast_2d(np.asarray(q, dtype=float))
    n, nq = q.shape
    frames = Placements(np.empty((n, nq, 3, 3)), np.empty((n, nq, 3)))
    for k in range(nq) if joints is None else joints:
        base_rotation, base_origin = joint_base(chain, frames, k)
        if chain.prismatic[k]:
            frames.rotation[:, k] = base_rotation
            frames.origin[:, k] = base_origin + q[:, k, None] * (base_rotation @ chain.axis[k])
        else:
            frames.rotation[:, k] = base_rotation @ _axis_rotations(chain.axis[k], q[:, k])
            frames.origin[:, k] = base_origin
    return frames


BLOCK_SAMPLES = 10_000
"""Samples a body point's motion is computed for at once: its frames cost ~100 B a joint and
sample, so a run of 200 000 samples never holds them all."""


@dataclass(frozen=True, eq=False)
class BodyPoint:
    """A point fixed to a joint's body: ``local`` (3,) m in joint ``joint``'s frame (-1: the
    base), on a chain; ``link_origin`` (3,) m, in the same frame, is the origin of the link it
    belongs to (for the load: the end of the link that carries it)."""

    chain: FixedChain
    joint: int
    local: np.ndarray
    link_origin: np.ndarray

    def __post_init__(self) -> None:
        self.local.setflags(write=False)
        self.link_origin.setflags(write=False)

    def motion(self, q: np.ndarray, qd: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Position (N, 3) in m and velocity (N, 3) in m/s at (N, nq) q and rates qd: the
        velocity sums, over the joints that carry the point, ω × r (revolute) or the axis
        times the rate (prismatic)."""
        q, qd = np.atleast_2d(q), np.atleast_2d(qd)
        position, velocity = np.empty((len(q), 3)), np.empty((len(q), 3))
        for start in range(0, len(q), BLOCK_SAMPLES):
            block = slice(start, start + BLOCK_SAMPLES)
            position[block], velocity[block] = self._motion(q[block], qd[block])
        return position, velocity

    def _motion(self, q: np.ndarray, qd: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        carriers = self.chain.ancestors(self.joint)
        frames = placements(self.chain, q, carriers)
        position = frames.point(self.joint, self.local)
        velocity = np.zeros_like(position)
        for k in carriers:
            axis = frames.rotation[:, k] @ self.chain.axis[k]
            if self.chain.prismatic[k]:
                velocity += qd[:, k, None] * axis
            else:
                velocity += qd[:, k, None] * np.cross(axis, position - frames.origin[:, k])
        return position, velocity
