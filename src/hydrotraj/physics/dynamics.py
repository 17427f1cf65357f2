"""Inverse dynamics by Pinocchio's recursive Newton-Euler algorithm, batched over samples.

For every sample: the open-chain joint forces tau = RNEA(q, qd, qdd), their static part
(gravity alone, same q), the generalized forces the drives supply after the couplings
(drive = Gᵀ tau), and the 6-component reaction wrench each joint transmits.

Batching: ``pinocchio.rneaInParallel`` runs RNEA over a (nq, N) batch in C++, so there is no
per-sample Python work. The joint wrenches come from the same batched call on a companion
model in which each joint is followed by six virtual one-DOF joints (slides along and turns
about x, y, z) held at zero, at rest: they change no kinematics, all six sit at the joint's
frame, and their generalized forces are exactly the spatial force the joint transmits,
[f; m] in the joint's frame. (Six one-DOF joints run faster here than one free-flyer.)
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property

import numpy as np
import pinocchio as pin

from hydrotraj.plant.chain import LoadedModel
from hydrotraj.plant.params import LoadParams, load_key
from hydrotraj.plant.plant import Plant

_VIRTUAL_JOINTS = ("PX", "PY", "PZ", "RX", "RY", "RZ")


@dataclass(frozen=True)
class DynamicsResult:
    """Inverse dynamics at N samples (SI: N·m for revolute, N for prismatic joints).

    Attributes:
        tau: (N, nv) open-chain joint forces from RNEA.
        tau_static: (N, nv) gravity part of ``tau`` (same q, zero rates).
        drive: (N, n_ind) generalized forces the drives supply, Gᵀ tau.
        drive_static: (N, n_ind) gravity part of ``drive``.
        wrenches: (N, nv, 6) reaction wrench each joint transmits from its parent body to its
            child, [fx, fy, fz, mx, my, mz] in the joint's frame; None if not asked for.
    """

    tau: np.ndarray
    tau_static: np.ndarray
    drive: np.ndarray
    drive_static: np.ndarray
    wrenches: np.ndarray | None


def _with_wrench_joints(model: pin.Model) -> tuple[pin.Model, np.ndarray]:
    """Companion model with six virtual joints after every joint.

    Returns (model, index (nv,)): where the original joints' coordinates sit; the virtual
    joints of joint k occupy index[k] + 1 … index[k] + 6, in the order fx, fy, fz, mx, my, mz.
    """
    companion = pin.Model()
    companion.gravity = model.gravity
    carrier = {0: 0}  # original joint id -> the companion joint that carries its body
    index = []
    for jid in range(1, model.njoints):
        parent = companion.addJoint(
            carrier[model.parents[jid]], model.joints[jid], model.jointPlacements[jid],
            model.names[jid],
        )  # fmt: skip
        index.append(companion.joints[parent].idx_q)
        for axis in _VIRTUAL_JOINTS:
            joint_model = getattr(pin, f"JointModel{axis}")()
            parent = companion.addJoint(
                parent, joint_model, pin.SE3.Identity(), f"{model.names[jid]}_{axis}"
            )
        companion.appendBodyToJoint(parent, model.inertias[jid], pin.SE3.Identity())
        carrier[jid] = parent
    return companion, np.array(index)


@dataclass(frozen=True, eq=False)
class Dynamics:
    """A loaded model prepared for batched RNEA; model pools are built once and reused.

    The companion model for joint wrenches is built on first use only. A Dynamics lives in
    one thread's plant scratch (:func:`dynamics_of`): pools are not shared between threads.
    """

    loaded: LoadedModel
    threads: int = 1

    def __post_init__(self) -> None:
        if self.loaded.model.nq != self.loaded.model.nv:
            raise ValueError("hydrotraj supports one-DOF joints only (nq == nv)")

    @cached_property
    def _pool(self) -> pin.ModelPool:
        return pin.ModelPool(self.loaded.model, self.threads)

    @cached_property
    def _wrench_parts(self) -> tuple[pin.Model, np.ndarray, pin.ModelPool]:
        companion, index = _with_wrench_joints(self.loaded.model)
        return companion, index, pin.ModelPool(companion, self.threads)

    def rnea(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
        """(N, nv) RNEA torques at (N, nq) q and (N, nv) qd, qdd."""
        out = np.empty((len(q), self.loaded.model.nv))
        pin.rneaInParallel(
            self.threads, self._pool, _columns(q), _columns(qd), _columns(qdd), out.T
        )
        return out

    def rnea_with_wrenches(
        self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """(N, nv) RNEA torques and (N, nv, 6) joint wrenches, from one batched call."""
        companion, index, pool = self._wrench_parts
        n, nv_all = len(q), companion.nv
        qw, vw, aw = np.zeros((n, nv_all)), np.zeros((n, nv_all)), np.zeros((n, nv_all))
        qw[:, index], vw[:, index], aw[:, index] = q, qd, qdd
        out = np.empty((n, nv_all))
        pin.rneaInParallel(self.threads, pool, qw.T, vw.T, aw.T, out.T)
        return out[:, index], out[:, index[:, None] + np.arange(1, 7)[None, :]]


def _columns(x: np.ndarray) -> np.ndarray:
    """(N, n) C-ordered -> (n, N) Fortran-ordered view, as Pinocchio's batch API wants."""
    return np.ascontiguousarray(x, dtype=float).T


def dynamics_of(plant: Plant, load: LoadParams | None, threads: int = 1) -> Dynamics:
    """This thread's batched RNEA for the plant carrying ``load`` (built once per load)."""
    key = ("dynamics", load_key(load), threads)
    return plant.scratch.memo(key, lambda: Dynamics(plant.loaded_model(load), threads))


def inverse_dynamics(
    plant: Plant,
    load: LoadParams | None,
    q: np.ndarray,
    qd: np.ndarray,
    qdd: np.ndarray,
    wrenches: bool = False,
    threads: int = 1,
    reduce: Callable[[np.ndarray], np.ndarray] | None = None,
) -> DynamicsResult:
    """Joint forces, their static part, drive forces and (optionally) joint wrenches.

    Args:
        q: (N, nq) positions; qd, qdd: (N, nv) rates and accelerations (all joints, coupled
            ones filled in).
        wrenches: also compute the (N, nv, 6) joint reaction wrenches.
        threads: threads of Pinocchio's batched RNEA (1 keeps runs predictable and suits a
            Dask worker that runs one task per core).
        reduce: (N, nv) joint forces -> (N, n_ind) drives; default the coupling's Gᵀ tau
            (a linkage's brackets add their share by virtual work).
    """
    dynamics = dynamics_of(plant, load, threads)
    reduce = reduce or plant.coupling.drive
    if wrenches:
        tau, joint_wrenches = dynamics.rnea_with_wrenches(q, qd, qdd)
    else:
        tau, joint_wrenches = dynamics.rnea(q, qd, qdd), None
    rest = np.zeros_like(qd, dtype=float)
    tau_static = dynamics.rnea(q, rest, rest)
    return DynamicsResult(
        tau=tau,
        tau_static=tau_static,
        drive=reduce(tau),
        drive_static=reduce(tau_static),
        wrenches=joint_wrenches,
    )
