"""Forward and inverse kinematics of the load: centre-of-mass position and yaw about z.

A path point is the load's centre of mass (x, y, z) in the base frame and, optionally, its
yaw: the angle of the load link's x axis about the base z axis. IK is solved in the
independent coordinates (couplings applied), to a residual below 1e-9 m and 1e-9 rad, inside
the joint limits, on the branch the task asks for; an unreachable point raises
:class:`UnreachableError` saying why (its field is ``path[i]``), never a silent
least-squares answer.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterator

import numpy as np
import pinocchio as pin

from hydrotraj.errors import DomainError
from hydrotraj.motion.task import Target
from hydrotraj.plant.chain import LoadedModel
from hydrotraj.plant.plant import Plant

TOLERANCE = 1e-9
"""IK residual bound, in m for position and rad for yaw."""


class UnreachableError(DomainError):
    """A path point the machine cannot reach; ``field`` is ``path[i]``, the problem says why."""

    def __init__(self, index: int, point: str, reason: str) -> None:
        self.index = index
        self.point = point
        self.reason = reason
        super().__init__(f"path[{index}]", f"path point {point} is unreachable: {reason}")


def wrap_angle(angle: np.ndarray | float) -> np.ndarray | float:
    """Map angles (rad) to [-π, π)."""
    return (np.asarray(angle) + math.pi) % (2.0 * math.pi) - math.pi


def load_pose(loaded: LoadedModel, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Load centre-of-mass position (N, 3) in m and yaw (N,) in rad at (N, nq) configurations."""
    q = np.atleast_2d(q)
    data = loaded.data
    position = np.empty((len(q), 3))
    yaw = np.empty(len(q))
    for i, qi in enumerate(q):
        pin.forwardKinematics(loaded.model, data, qi)
        placement = pin.updateFramePlacement(loaded.model, data, loaded.load_frame)
        position[i] = placement.translation
        x_axis = placement.rotation[:, 0]
        yaw[i] = math.atan2(x_axis[1], x_axis[0])
    return position, yaw


class _Problem:
    """Residual and Jacobian of one target in the independent coordinates."""

    def __init__(self, plant: Plant, loaded: LoadedModel, index: int, target: Target) -> None:
        self.model, self.frame = loaded.model, loaded.load_frame
        self.data = loaded.data
        self.G, self.q0 = plant.coupling.G, plant.coupling.q0
        self.index = index
        self.target = target
        self.position = np.asarray(target.position, dtype=float)
        self.size = 3 if target.yaw is None else 4

    def residual_and_jacobian(self, q_ind: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Residual (m,) in m (and rad) and its Jacobian (m, n_ind); m = 3, or 4 with yaw."""
        q = self.q0 + self.G @ q_ind
        frame_jacobian = pin.computeFrameJacobian(
            self.model, self.data, q, self.frame, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        )  # also places the frame: data.oMf[frame]
        J6 = frame_jacobian @ self.G
        placement = self.data.oMf[self.frame]
        residual = np.empty(self.size)
        J = np.empty((self.size, J6.shape[1]))
        residual[:3] = placement.translation - self.position
        J[:3] = J6[:3]
        if self.target.yaw is not None:
            x0, x1, x2 = placement.rotation[:, 0]
            horizontal = x0 * x0 + x1 * x1
            if horizontal < 1e-12:
                raise UnreachableError(
                    self.index,
                    self.target.name,
                    "the load's x axis is vertical, so its yaw is undefined",
                )
            residual[3] = wrap_angle(math.atan2(x1, x0) - self.target.yaw)
            # d(yaw)/dt for x' = ω × x, projected on the horizontal plane.
            J[3] = J6[5] - x2 * (x0 * J6[3] + x1 * J6[4]) / horizontal
        return residual, J


def _newton(problem: _Problem, seed: np.ndarray, iterations: int = 60) -> tuple[np.ndarray, float]:
    """Damped Gauss-Newton (Levenberg-Marquardt) from ``seed``; returns (q_ind, |residual|∞)."""
    q = seed.copy()
    r, J = problem.residual_and_jacobian(q)
    error = float(np.max(np.abs(r)))
    damping = 1e-3
    identity = np.eye(len(r))
    for _ in range(iterations):
        if error < TOLERANCE:
            break
        try:
            step = J.T @ np.linalg.solve(J @ J.T + damping * identity, r)
        except np.linalg.LinAlgError:  # a Jacobian so large the damping vanishes beside it
            damping *= 10.0
            if damping > 1e6:
                break
            continue
        candidate = q - step
        r_new, J_new = problem.residual_and_jacobian(candidate)
        error_new = float(np.max(np.abs(r_new)))
        if error_new < error:
            q, r, J, error = candidate, r_new, J_new, error_new
            damping = max(damping * 0.1, 1e-12)
        else:
            damping *= 10.0
            if damping > 1e6:
                break
    return q, error


def _into_limits(q: np.ndarray, limits: np.ndarray, revolute: np.ndarray) -> np.ndarray:
    """Shift the ``revolute`` (turnable) angles by whole turns into their limits where possible."""
    q = q.copy()
    for j in np.flatnonzero(revolute):
        lo, hi = limits[j]
        centre = 0.0 if not (math.isfinite(lo) and math.isfinite(hi)) else 0.5 * (lo + hi)
        q[j] = centre + wrap_angle(q[j] - centre)
        for shift in (0.0, 2 * math.pi, -2 * math.pi):
            if lo - 1e-12 <= q[j] + shift <= hi + 1e-12:
                q[j] += shift
                break
    return q


def _turnable(plant: Plant) -> np.ndarray:
    """(n_ind,) independent joints whose angle may move by whole turns without moving the load.

    A turn of an independent revolute joint turns each coupled joint by k turns (k its factor
    in G): the pose stays the same only if every such k is a whole number.
    """
    chain, coupling = plant.chain, plant.coupling
    revolute_rows = np.array([kind == "revolute" for kind in chain.joint_kinds])
    G = coupling.G
    whole = np.all(np.isclose(G[revolute_rows], np.round(G[revolute_rows])), axis=0)
    no_slide = np.all(G[~revolute_rows] == 0, axis=0)
    independent_revolute = revolute_rows[list(coupling.independent)]
    return independent_revolute & whole & no_slide


def _seeds(limits: np.ndarray, branch_sign: np.ndarray, count: int) -> Iterator[np.ndarray]:
    """``count`` deterministic (n,) seeds over the limits, on the requested branch, made as
    they are needed: the middle of the ranges first, then a fixed pseudo-random spread."""
    lo = np.where(np.isfinite(limits[:, 0]), limits[:, 0], -math.pi)
    hi = np.where(np.isfinite(limits[:, 1]), limits[:, 1], math.pi)
    lo = np.where(branch_sign > 0, np.maximum(lo, 0.0), lo)
    hi = np.where(branch_sign < 0, np.minimum(hi, 0.0), hi)
    yield 0.5 * (lo + hi)
    rng = np.random.default_rng(20261212)
    for _ in range(count - 1):
        yield lo + (hi - lo) * rng.random(len(lo))


def _violation(plant: Plant, q_ind: np.ndarray, branch_sign: np.ndarray) -> tuple[str, str] | None:
    """Why a solved configuration is not acceptable: ("limit" | "branch", text), or None."""
    chain = plant.chain
    q = plant.coupling.q0 + plant.coupling.G @ q_ind
    for k, name in enumerate(chain.joint_names):
        lo, hi = chain.limits[k]
        if not lo - 1e-12 <= q[k] <= hi + 1e-12:
            kind = chain.joint_kinds[k]
            return "limit", (
                f"joint '{name}' would need {_show(q[k], kind)}, "
                f"outside its limits [{_show(lo, kind)}, {_show(hi, kind)}]"
            )
    names = plant.independent_names
    for j, sign in enumerate(branch_sign):
        if sign and np.sign(q_ind[j]) not in (sign, 0):
            asked, found = ("positive", "negative") if sign > 0 else ("negative", "positive")
            return "branch", (
                f"only reachable with joint '{names[j]}' {found} "
                f"({math.degrees(q_ind[j]):.1f} deg), "
                f"but the task asks for the {asked} branch (ik.branch)"
            )
    return None


def _show(value: float, kind: str) -> str:
    if not math.isfinite(value):
        return f"{value}"
    return f"{math.degrees(value):.2f} deg" if kind == "revolute" else f"{value:.4f} m"


def solve_point(
    plant: Plant,
    loaded: LoadedModel,
    index: int,
    target: Target,
    branch_sign: np.ndarray,
    previous: np.ndarray | None = None,
    seeds: int = 24,
) -> np.ndarray:
    """IK for one target: (n_ind,) independent coordinates, or raise :class:`UnreachableError`.

    Seeds are tried in order (the previous path point's solution first, so the path stays on one
    branch); the first solution with residual < 1e-9 inside all limits and on the branch wins.
    """
    problem = _Problem(plant, loaded, index, target)
    limits = plant.independent_limits
    revolute = _turnable(plant)
    candidates = _seeds(limits, branch_sign, seeds)
    if previous is not None:
        candidates = itertools.chain([previous], candidates)
    best_error, reasons = math.inf, []
    for seed in candidates:
        q, error = _newton(problem, seed)
        best_error = min(best_error, error)
        if error >= TOLERANCE:
            continue
        q = _into_limits(q, limits, revolute)
        if previous is not None:
            # An unlimited joint takes the turn nearest the previous point: no needless spin.
            free = revolute & ~np.isfinite(limits).any(axis=1)
            q[free] = previous[free] + wrap_angle(q[free] - previous[free])
        reason = _violation(plant, q, branch_sign)
        if reason is None:
            return q
        reasons.append(reason)
    if reasons:
        # A solution inside every limit but on the other branch is the more useful news.
        _, text = min(reasons, key=lambda reason: reason[0] != "branch")
        raise UnreachableError(index, target.name, text)
    raise UnreachableError(
        index,
        target.name,
        f"out of reach: the closest the solver got leaves {best_error:.3g} m (or rad of yaw) "
        "between the load's centre of mass and the target",
    )


def branch_signs(plant: Plant, branch: tuple[tuple[str, str], ...]) -> np.ndarray:
    """(n_ind,) +1, -1 or 0 per independent joint from the task's ``ik.branch`` pairs.

    Raises:
        DomainError: with field ``ik.branch.<joint>`` for a joint that is not independent.
    """
    names = plant.independent_names
    signs = np.zeros(len(names))
    for joint, side in branch:
        if joint not in names:
            raise DomainError(
                f"ik.branch.{joint}",
                f"unknown or coupled joint '{joint}'; expected one of: {', '.join(names)}",
            )
        signs[names.index(joint)] = 1.0 if side == "positive" else -1.0
    return signs


def solve_path(
    plant: Plant,
    loaded: LoadedModel,
    targets: tuple[Target, ...],
    branch_sign: np.ndarray,
) -> np.ndarray:
    """IK at every path point: (P, n_ind) independent joint waypoints."""
    waypoints = []
    previous = None
    for index, target in enumerate(targets):
        previous = solve_point(plant, loaded, index, target, branch_sign, previous)
        waypoints.append(previous)
    return np.array(waypoints)
