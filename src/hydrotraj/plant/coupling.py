"""Passive joints that follow others: reduced coordinates ``q = q0 + G q_ind``.

A pantograph or parallel linkage that keeps the load level is a linear constraint
q_dep = offset + Σ k_j q_j; the drives then supply the generalized forces Gᵀ tau (virtual
work: the ideal linkage stores no energy).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hydrotraj.errors import DomainError


@dataclass(frozen=True)
class CouplingRow:
    """q[joint] = offset + Σ factor · q[master]; offset in the joint's variable (rad or m)."""

    joint: str
    offset: float
    masters: dict[str, float]


@dataclass(frozen=True, eq=False)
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

    def __post_init__(self) -> None:
        # Shared by every thread and memo: the arrays must not change under them.
        self.G.setflags(write=False)
        self.q0.setflags(write=False)

    def full(self, q_ind: np.ndarray) -> np.ndarray:
        """(N, n_ind) independent coordinates -> (N, nq) all coordinates."""
        return self.q0 + np.asarray(q_ind) @ self.G.T

    def full_rate(self, qd_ind: np.ndarray) -> np.ndarray:
        """(N, n_ind) rates -> (N, nq) rates (also for accelerations)."""
        return np.asarray(qd_ind) @ self.G.T

    def drive(self, tau: np.ndarray) -> np.ndarray:
        """(N, nv) open-chain forces -> (N, n_ind) generalized forces the drives supply (Gᵀ tau)."""
        return np.asarray(tau) @ self.G

    def with_passive(self, count: int) -> Coupling:
        """The same coupling for a model with ``count`` more joints that follow the others
        nonlinearly (linkage brackets): rows of zeros, filled in by their linkages."""
        G = np.vstack([self.G, np.zeros((count, self.G.shape[1]))])
        return Coupling(
            G=G, q0=np.concatenate([self.q0, np.zeros(count)]), independent=self.independent
        )


def build_coupling(joint_names: tuple[str, ...], rows: list[CouplingRow]) -> Coupling:
    """Reduced coordinates from the coupling rows; masters must be independent joints.

    Raises:
        DomainError: with field ``[i].joint`` or ``[i].masters.<name>`` of the offending row.
    """
    dependent: dict[str, int] = {}
    for i, row in enumerate(rows):
        if row.joint not in joint_names:
            raise DomainError(f"[{i}].joint", unknown_joint(row.joint, joint_names))
        if row.joint in dependent:
            raise DomainError(f"[{i}].joint", f"joint '{row.joint}' is coupled twice")
        dependent[row.joint] = i
    independent = tuple(k for k, name in enumerate(joint_names) if name not in dependent)
    column_of = {joint_names[k]: col for col, k in enumerate(independent)}
    G = np.zeros((len(joint_names), len(independent)))
    q0 = np.zeros(len(joint_names))
    for col, k in enumerate(independent):
        G[k, col] = 1.0
    for name, i in dependent.items():
        k = joint_names.index(name)
        q0[k] = rows[i].offset
        for master, factor in rows[i].masters.items():
            if master not in column_of:
                problem = (
                    f"master '{master}' is itself coupled; couple to independent joints only"
                    if master in dependent
                    else unknown_joint(master, joint_names)
                )
                raise DomainError(f"[{i}].masters.{master}", problem)
            G[k, column_of[master]] += factor
    return Coupling(G=G, q0=q0, independent=independent)


def unknown_joint(name: str, known: tuple[str, ...] | list[str]) -> str:
    return f"unknown joint '{name}'; expected one of: {', '.join(known)}"
