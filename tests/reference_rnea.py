"""An independent recursive Newton-Euler inverse dynamics, for cross-checking hydrotraj.

Plain numpy, no Pinocchio and no hydrotraj code: the chain is built here from a DH table
(standard or modified/Craig) and body data, and the textbook outward/inward recursion of
Craig (Introduction to Robotics, ch. 6) is run in the joint frames.

Frames. Every joint k has a frame J_k whose z axis is the joint axis; the joint moves J_k
relative to J_{k-1} by T(J_{k-1}, J_k)(q) = F_k · Rz(q) (revolute) or F_k · Tz(q) (prismatic),
with F_k fixed:

- modified DH, T(k-1, k) = Rx(alpha) Tx(a) Rz(theta) Tz(d): J_k is link frame k, and
  F_k = Rx(alpha) Tx(a) Rz(theta + offset) Tz(d) (revolute) or Rx(alpha) Tx(a) Rz(theta)
  Tz(d + offset) (prismatic); the link frame sits at L_k = I in J_k.
- standard DH, T(k-1, k) = Rz(theta) Tz(d) Tx(a) Rx(alpha): joint k turns about z_{k-1}, so
  J_k is link frame k-1 turned by q, F_k = L_{k-1} (F_0 = I), and link frame k sits at
  L_k = Rz(theta + offset) Tz(d) Tx(a) Rx(alpha) (revolute) or Rz(theta) Tz(d + offset) Tx(a)
  Rx(alpha) (prismatic) in J_k.

Bodies are given in their link frame (mass, com, inertia about the com) and moved into J_k.
The wrench (f_k, n_k) is the force and moment link k-1 exerts on link k (i.e. on the whole
subtree from k on), about the origin of J_k, in J_k's axes (Craig's f_i, n_i).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

Z = np.array([0.0, 0.0, 1.0])


def rot_x(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_z(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def homogeneous(rotation: np.ndarray | None = None, translation=(0.0, 0.0, 0.0)) -> np.ndarray:
    T = np.eye(4)
    if rotation is not None:
        T[:3, :3] = rotation
    T[:3, 3] = translation
    return T


def hrot_x(angle: float) -> np.ndarray:
    return homogeneous(rot_x(angle))


def hrot_z(angle: float) -> np.ndarray:
    return homogeneous(rot_z(angle))


def htrans_x(x: float) -> np.ndarray:
    return homogeneous(translation=(x, 0.0, 0.0))


def htrans_z(z: float) -> np.ndarray:
    return homogeneous(translation=(0.0, 0.0, z))


def box_inertia(mass: float, box) -> np.ndarray:
    """Solid box of edges a, b, c along x, y, z, about its centre."""
    a, b, c = box
    return mass / 12.0 * np.diag([b * b + c * c, a * a + c * c, a * a + b * b])


@dataclass
class Body:
    """Rigid body: mass (kg), com (3,) and inertia about the com (3, 3), in the joint frame."""

    mass: float
    com: np.ndarray
    inertia: np.ndarray


@dataclass
class Link:
    """One joint and the bodies that move with it."""

    fixed: np.ndarray  # (4, 4) F_k
    prismatic: bool
    link_frame: np.ndarray  # (4, 4) L_k: link frame k in J_k
    bodies: list[Body] = field(default_factory=list)

    def add_body(self, mass: float, com, inertia) -> None:
        """Add a body given in the *link* frame (moved into the joint frame here)."""
        R, p = self.link_frame[:3, :3], self.link_frame[:3, 3]
        self.bodies.append(
            Body(float(mass), R @ np.asarray(com, float) + p, R @ np.asarray(inertia) @ R.T)
        )


@dataclass
class Chain:
    links: list[Link]
    gravity: np.ndarray  # (3,) in the base frame

    @property
    def n(self) -> int:
        return len(self.links)


def chain_from_dh(convention: str, rows: list[dict], gravity) -> Chain:
    """Build from DH rows: dicts with type, a, alpha, d, theta, offset (SI), and optional
    ``bodies``: list of (mass, com, inertia) in the link frame."""
    links = []
    previous_link = np.eye(4)
    for row in rows:
        prismatic = row.get("type", "revolute") == "prismatic"
        a, alpha = row.get("a", 0.0), row.get("alpha", 0.0)
        d, theta, offset = row.get("d", 0.0), row.get("theta", 0.0), row.get("offset", 0.0)
        # The joint variable and the offset add to d (prismatic) or theta (revolute).
        fixed_rz, fixed_tz = (theta, d + offset) if prismatic else (theta + offset, d)
        if convention == "modified":
            fixed = hrot_x(alpha) @ htrans_x(a) @ hrot_z(fixed_rz) @ htrans_z(fixed_tz)
            link_frame = np.eye(4)
        elif convention == "standard":
            fixed = previous_link
            link_frame = hrot_z(fixed_rz) @ htrans_z(fixed_tz) @ htrans_x(a) @ hrot_x(alpha)
        else:
            raise ValueError(convention)
        link = Link(fixed=fixed, prismatic=prismatic, link_frame=link_frame)
        for mass, com, inertia in row.get("bodies", []):
            link.add_body(mass, com, inertia)
        links.append(link)
        previous_link = link_frame
    return Chain(links=links, gravity=np.asarray(gravity, dtype=float))


def _joint_transform(link: Link, q: float) -> tuple[np.ndarray, np.ndarray]:
    """Rotation and origin of J_k in J_{k-1} at joint position q."""
    T = link.fixed @ (htrans_z(q) if link.prismatic else hrot_z(q))
    return T[:3, :3], T[:3, 3]


def forward(chain: Chain, q) -> list[np.ndarray]:
    """(4, 4) placements of every joint frame in the base frame."""
    T = np.eye(4)
    out = []
    for link, qk in zip(chain.links, q, strict=True):
        R, p = _joint_transform(link, float(qk))
        T = T @ homogeneous(R, p)
        out.append(T)
    return out


def potential_energy(chain: Chain, q) -> float:
    """Σ -m g·c over every body (J), zero at the base origin."""
    energy = 0.0
    for link, T in zip(chain.links, forward(chain, q), strict=True):
        for body in link.bodies:
            c = T[:3, :3] @ body.com + T[:3, 3]
            energy -= body.mass * float(chain.gravity @ c)
    return energy


def rnea(chain: Chain, q, qd, qdd) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Craig's RNEA at one state. Returns tau (n,), f (n, 3), n (n, 3) (joint frames)."""
    n = chain.n
    rotations, origins = [], []
    omegas, omega_dots, accels = [], [], []
    w, wd, vd = np.zeros(3), np.zeros(3), -chain.gravity  # base: gravity as an upward accel.
    for k, link in enumerate(chain.links):
        R, p = _joint_transform(link, float(q[k]))
        Rt = R.T
        vd_new = Rt @ (np.cross(wd, p) + np.cross(w, np.cross(w, p)) + vd)
        if link.prismatic:
            w_new = Rt @ w
            wd_new = Rt @ wd
            vd_new = vd_new + 2.0 * np.cross(w_new, qd[k] * Z) + qdd[k] * Z
        else:
            w_new = Rt @ w + qd[k] * Z
            wd_new = Rt @ wd + np.cross(Rt @ w, qd[k] * Z) + qdd[k] * Z
        w, wd, vd = w_new, wd_new, vd_new
        rotations.append(R)
        origins.append(p)
        omegas.append(w)
        omega_dots.append(wd)
        accels.append(vd)

    tau = np.zeros(n)
    forces, moments = np.zeros((n, 3)), np.zeros((n, 3))
    f_next, n_next = np.zeros(3), np.zeros(3)
    R_next, p_next = np.eye(3), np.zeros(3)
    for k in range(n - 1, -1, -1):
        w, wd, vd = omegas[k], omega_dots[k], accels[k]
        f_k = R_next @ f_next
        n_k = R_next @ n_next + np.cross(p_next, R_next @ f_next)
        for body in chain.links[k].bodies:
            c = body.com
            vdc = np.cross(wd, c) + np.cross(w, np.cross(w, c)) + vd
            F = body.mass * vdc
            N = body.inertia @ wd + np.cross(w, body.inertia @ w)
            f_k = f_k + F
            n_k = n_k + N + np.cross(c, F)
        forces[k], moments[k] = f_k, n_k
        tau[k] = f_k[2] if chain.links[k].prismatic else n_k[2]
        f_next, n_next = f_k, n_k
        R_next, p_next = rotations[k], origins[k]
    return tau, forces, moments


def rnea_batch(chain: Chain, q, qd, qdd) -> tuple[np.ndarray, np.ndarray]:
    """Batched over (N, n) states: tau (N, n) and wrenches (N, n, 6) [f, n]."""
    q, qd, qdd = (np.atleast_2d(np.asarray(x, dtype=float)) for x in (q, qd, qdd))
    taus = np.empty(q.shape)
    wrenches = np.empty((*q.shape, 6))
    for i in range(len(q)):
        tau, f, m = rnea(chain, q[i], qd[i], qdd[i])
        taus[i] = tau
        wrenches[i, :, :3], wrenches[i, :, 3:] = f, m
    return taus, wrenches
