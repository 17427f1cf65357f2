"""Forward and inverse kinematics of the load at the path points.

A path point fixes either the joint angles directly, or the load's centre of mass (x, y, z) in
the base frame and, optionally, its yaw (the angle of the load link's x axis about the base z
axis) and its pitch (the angle of that axis above the horizontal: a bucket's or fork's tilt).
The IK solves what the point fixes, in the independent coordinates (couplings applied), to a
residual below 1e-9 m and 1e-9 rad, inside the joint limits, on the branch the task asks for.

- A point that fixes fewer components than the machine has independent joints leaves joints
  free: refused, saying what else to give. One that fixes more is solved in the least-squares
  sense and accepted only if every component is met (a yaw that matches the position on a
  machine without a rotator); otherwise the error says which component the machine cannot
  choose, and the value that would match.
- All seeds are solved; where several solutions remain inside the limits and on the branch,
  the one nearest the previous point's solution is taken and a note says so.
- An unreachable point is solved once more with the joints held inside their limits: the error
  gives the true distance from the reachable workspace and the joints that block it.

Never a silent least-squares answer: :class:`UnreachableError` (field ``path[i]``) says why.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from hydrotraj.errors import DomainError
from hydrotraj.motion.task import Target
from hydrotraj.plant.chain import LoadedModel
from hydrotraj.plant.plant import Plant

TOLERANCE = 1e-9
"""IK residual bound, in m for position and rad for yaw and pitch."""
SEEDS = 24
"""Deterministic starting points per path point (the previous point's solution first)."""
DISTINCT = 1e-6
"""Solutions closer than this (rad or m, every joint) are one solution."""


class PathPointError(DomainError):
    """A path point that cannot be solved as given; ``field`` is ``path[i]``."""

    def __init__(self, index: int, point: str, problem: str) -> None:
        self.index = index
        self.point = point
        super().__init__(f"path[{index}]", problem)


class UnreachableError(PathPointError):
    """A path point the machine cannot reach; the problem says why."""

    def __init__(self, index: int, point: str, reason: str) -> None:
        self.reason = reason
        super().__init__(index, point, f"path point {point} is unreachable: {reason}")


def wrap_angle(angle: np.ndarray | float) -> np.ndarray | float:
    """Map angles (rad) to [-π, π)."""
    return (np.asarray(angle) + math.pi) % (2.0 * math.pi) - math.pi


def _yaw_pitch(x_axis: np.ndarray) -> tuple[float, float]:
    horizontal = math.hypot(x_axis[0], x_axis[1])
    return math.atan2(x_axis[1], x_axis[0]), math.atan2(x_axis[2], horizontal)


def load_pose(loaded: LoadedModel, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Load centre-of-mass position (N, 3) in m and yaw (N,) in rad at (N, nq) configurations."""
    position, angles = load_poses(loaded, q)
    return position, angles[:, 0]


def load_poses(loaded: LoadedModel, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Load centre-of-mass position (N, 3) in m and (yaw, pitch) (N, 2) in rad at (N, nq)."""
    q = np.atleast_2d(q)
    data = loaded.data
    position = np.empty((len(q), 3))
    angles = np.empty((len(q), 2))
    for i, qi in enumerate(q):
        pin.forwardKinematics(loaded.model, data, qi)
        placement = pin.updateFramePlacement(loaded.model, data, loaded.load_frame)
        position[i] = placement.translation
        angles[i] = _yaw_pitch(placement.rotation[:, 0])
    return position, angles


class _Problem:
    """Residual and Jacobian of one target's components in the independent coordinates."""

    def __init__(
        self, plant: Plant, loaded: LoadedModel, target: Target, components: tuple[str, ...]
    ) -> None:
        self.model, self.frame = loaded.model, loaded.load_frame
        self.data = loaded.data
        self.G, self.q0 = plant.coupling.G, plant.coupling.q0
        self.position = np.asarray(target.position, dtype=float)
        self.angles = {c: float(getattr(target, c)) for c in components}
        self.components = components
        self.size = 3 + len(components)

    def residual_and_jacobian(self, q_ind: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Residual (m,) in m and rad and its Jacobian (m, n_ind): position, then each angle.

        Where the load's x axis is vertical its yaw is undefined: the residual is inf there,
        so no step goes that way.
        """
        q = self.q0 + self.G @ q_ind
        frame_jacobian = pin.computeFrameJacobian(
            self.model, self.data, q, self.frame, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        )  # also places the frame: data.oMf[frame]
        # Pinocchio returns a (6,) array for a one-joint model: every Jacobian is (6, nq).
        J6 = np.reshape(frame_jacobian, (6, -1)) @ self.G
        placement = self.data.oMf[self.frame]
        if not self.components:
            return placement.translation - self.position, J6[:3]
        residual = np.empty(self.size)
        J = np.empty((self.size, J6.shape[1]))
        residual[:3] = placement.translation - self.position
        J[:3] = J6[:3]
        x0, x1, x2 = placement.rotation[:, 0]
        horizontal = x0 * x0 + x1 * x1
        for row, component in enumerate(self.components, start=3):
            if horizontal < 1e-12:
                residual[row], J[row] = math.inf, 0.0
                continue
            if component == "yaw":
                residual[row] = wrap_angle(math.atan2(x1, x0) - self.angles["yaw"])
                # d(yaw)/dt for x' = ω × x, projected on the horizontal plane.
                J[row] = J6[5] - x2 * (x0 * J6[3] + x1 * J6[4]) / horizontal
            else:
                residual[row] = math.atan2(x2, math.sqrt(horizontal)) - self.angles["pitch"]
                # d(pitch)/dt = (ω × x)_z / |x horizontal| = (ω_x x_y − ω_y x_x) / h.
                J[row] = (J6[3] * x1 - J6[4] * x0) / math.sqrt(horizontal)
        return residual, J


BASIN = 0.1
"""A seed whose iterate comes this close (rad or m, every joint) to a solution already found
is in that solution's basin: it is not followed to the end."""


def _newton(
    problem: _Problem,
    seed: np.ndarray,
    bounds: np.ndarray | None = None,
    iterations: int = 60,
    known: list[np.ndarray] | None = None,
    turnable: np.ndarray | None = None,
) -> tuple[np.ndarray, float]:
    """Damped Gauss-Newton (Levenberg-Marquardt) from ``seed``; returns (q_ind, |residual|∞).

    Least squares where there are more equations than joints. With ``bounds`` (n, 2) every
    step is projected into them (the closest the machine gets within its limits). An iterate
    that enters the basin of a ``known`` solution stops there with an infinite residual.
    """
    q = seed.copy() if bounds is None else np.clip(seed, bounds[:, 0], bounds[:, 1])
    r, J = problem.residual_and_jacobian(q)
    error = float(np.max(np.abs(r)))
    damping = 1e-3
    for _ in range(iterations):
        if error < TOLERANCE:
            break
        free = _free_joints(q, J.T @ r, bounds)
        Jf = J[:, free]
        try:
            # (JᵀJ + λI) δ = Jᵀ r: the normal equations, for any number of rows, in the joints
            # not pressed against a limit (a step there would be clipped away, and the rest of
            # it would then not be the best step for the others).
            step = np.zeros_like(q)
            step[free] = np.linalg.solve(Jf.T @ Jf + damping * np.eye(Jf.shape[1]), Jf.T @ r)
        except np.linalg.LinAlgError:  # a Jacobian so large the damping vanishes beside it
            damping *= 10.0
            if damping > 1e6:
                break
            continue
        candidate = q - step
        if bounds is not None:
            candidate = np.clip(candidate, bounds[:, 0], bounds[:, 1])
        r_new, J_new = problem.residual_and_jacobian(candidate)
        error_new = float(np.max(np.abs(r_new)))
        if _better(r_new, r, error_new, error):
            q, r, J, error = candidate, r_new, J_new, error_new
            damping = max(damping * 0.1, 1e-12)
            if known and error >= TOLERANCE and _near(q, known, turnable):
                return q, math.inf
        else:
            damping *= 10.0
            if damping > 1e6:
                break
    return q, error


def _free_joints(q: np.ndarray, gradient: np.ndarray, bounds: np.ndarray | None) -> np.ndarray:
    """(n,) joints that may move: all but those at a bound that descent would push beyond."""
    if bounds is None:
        return np.ones(len(q), dtype=bool)
    at_low = (q <= bounds[:, 0]) & (gradient > 0)
    at_high = (q >= bounds[:, 1]) & (gradient < 0)
    return ~(at_low | at_high)


def _near(q: np.ndarray, known: list[np.ndarray], turnable: np.ndarray | None) -> bool:
    """Whether ``q`` lies within BASIN of a known solution, whole turns of the turnable
    joints aside (they give the same pose)."""
    for s in known:
        d = q - s
        if turnable is not None:
            d = np.where(turnable, wrap_angle(d), d)
        if np.max(np.abs(d)) < BASIN:
            return True
    return False


def _better(r_new: np.ndarray, r: np.ndarray, error_new: float, error: float) -> bool:
    """Least squares on the sum of squares; the max norm breaks ties near convergence."""
    if not np.all(np.isfinite(r_new)):
        return False
    return bool(r_new @ r_new < r @ r or error_new < error)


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


def _seed_box(limits: np.ndarray, branch_sign: np.ndarray) -> np.ndarray:
    """(n, 2) where seeds are drawn: the limits (a turn for unlimited joints), on the branch."""
    lo = np.where(np.isfinite(limits[:, 0]), limits[:, 0], -math.pi)
    hi = np.where(np.isfinite(limits[:, 1]), limits[:, 1], math.pi)
    lo = np.where(branch_sign > 0, np.maximum(lo, 0.0), lo)
    hi = np.where(branch_sign < 0, np.minimum(hi, 0.0), hi)
    return np.column_stack([lo, hi])


def _seeds(limits: np.ndarray, branch_sign: np.ndarray, count: int) -> Iterator[np.ndarray]:
    """``count`` deterministic (n,) seeds over the limits, on the requested branch, made as
    they are needed: the middle of the ranges first, then a fixed pseudo-random spread."""
    box = _seed_box(limits, branch_sign)
    lo, hi = box[:, 0], box[:, 1]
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


@dataclass(frozen=True)
class PointSolution:
    """The IK solution of one path point, and a note when it was a choice among several."""

    q_ind: np.ndarray
    note: str = ""


def _components(target: Target) -> tuple[str, ...]:
    return tuple(c for c in ("yaw", "pitch") if getattr(target, c) is not None)


def solve_point(
    plant: Plant,
    loaded: LoadedModel,
    index: int,
    target: Target,
    branch_sign: np.ndarray,
    previous: np.ndarray | None = None,
    seeds: int = SEEDS,
) -> np.ndarray:
    """IK for one target: (n_ind,) independent coordinates, or raise :class:`PathPointError`."""
    return solve_point_with_note(plant, loaded, index, target, branch_sign, previous, seeds).q_ind


def solve_point_with_note(
    plant: Plant,
    loaded: LoadedModel,
    index: int,
    target: Target,
    branch_sign: np.ndarray,
    previous: np.ndarray | None = None,
    seeds: int = SEEDS,
) -> PointSolution:
    """IK for one target, with a note when several solutions were left to choose from."""
    if target.joints is not None:
        return PointSolution(_joint_space(plant, index, target))
    n = len(plant.coupling.independent)
    components = _components(target)
    if 3 + len(components) < n:
        raise PathPointError(index, target.name, _underdetermined(plant, loaded, target, n))
    problem = _Problem(plant, loaded, target, components)
    limits = plant.independent_limits
    bounds = np.where(np.isfinite(limits), limits, np.array([-np.inf, np.inf]))
    revolute = _turnable(plant)
    free = revolute & ~np.isfinite(limits).any(axis=1)
    candidates = _seeds(limits, branch_sign, seeds)
    if previous is not None:
        candidates = itertools.chain([previous], candidates)
    solutions: list[np.ndarray] = []
    reasons: list[tuple[str, str]] = []
    raw: list[np.ndarray] = []  # converged iterates, before normalization: the known basins
    closest: tuple[float, np.ndarray] | None = None
    for seed in candidates:
        # Held inside the limits, a seed cannot wander off to whole turns outside them, and
        # where nothing inside them reaches the point, the iterate is the closest they allow.
        q, error = _newton(problem, seed, bounds, known=raw, turnable=revolute)
        if error >= TOLERANCE:
            if math.isfinite(error) and (closest is None or error < closest[0]):
                closest = (error, q)
            continue
        raw.append(q.copy())
        q = _into_limits(q, limits, revolute)
        reference = previous if previous is not None else seed
        # An unlimited joint takes the turn nearest the reference: no needless spin.
        q[free] = reference[free] + wrap_angle(q[free] - reference[free])
        reason = _violation(plant, q, branch_sign)
        if reason is not None:
            reasons.append(reason)
        elif all(np.max(np.abs(q - s)) > DISTINCT for s in solutions):
            solutions.append(q)
    if solutions:
        return _chosen(plant, index, target, solutions, previous, limits, branch_sign)
    if reasons:
        # A solution inside the limits but on the other branch (or beyond a coupled joint's
        # limits) is the more useful news.
        _, text = min(reasons, key=lambda reason: reason[0] != "branch")
        raise UnreachableError(index, target.name, text)
    mismatch = _unchoosable(plant, loaded, target, components, branch_sign)
    if mismatch:
        raise PathPointError(index, target.name, mismatch)
    raise UnreachableError(index, target.name, _out_of_reach(plant, problem, bounds, closest))


def _chosen(
    plant: Plant,
    index: int,
    target: Target,
    solutions: list[np.ndarray],
    previous: np.ndarray | None,
    limits: np.ndarray,
    branch_sign: np.ndarray,
) -> PointSolution:
    """One solution: the only one, or the one nearest the previous point's (the middle of the
    seed box for the first point), with a note naming the joint where they differ most."""
    if len(solutions) == 1:
        return PointSolution(solutions[0])
    box = _seed_box(limits, branch_sign)
    reference = previous if previous is not None else 0.5 * (box[:, 0] + box[:, 1])
    solutions.sort(key=lambda q: float(np.linalg.norm(q - reference)))
    taken, other = solutions[0], solutions[1]
    j = int(np.argmax(np.abs(taken - other)))
    name, kind = plant.independent_names[j], plant.independent_kinds[j]
    against = "the previous point's" if previous is not None else "the middle of the ranges"
    note = (
        f"path point {target.name} (path[{index}]) has {len(solutions)} solutions inside the "
        f"limits{' on the asked branch' if np.any(branch_sign) else ''}; the one nearest "
        f"{against} was taken ({name} {_show(taken[j], kind)}; another has "
        f"{_show(other[j], kind)}: choose with ik.branch, or give the joint angles)"
    )
    return PointSolution(taken, note)


def _joint_space(plant: Plant, index: int, target: Target) -> np.ndarray:
    """The joint angles a point gives, for every independent joint, inside every limit."""
    assert target.joints is not None
    given = dict(target.joints)
    names = plant.independent_names
    unknown = [j for j in given if j not in names]
    if unknown:
        raise PathPointError(
            index,
            target.name,
            f"joints: unknown or coupled joint '{unknown[0]}'; expected: {', '.join(names)}",
        )
    missing = [j for j in names if j not in given]
    if missing:
        raise PathPointError(
            index,
            target.name,
            f"joints: give every independent joint; missing {', '.join(missing)}",
        )
    q = np.array([given[j] for j in names], dtype=float)
    reason = _violation(plant, q, np.zeros(len(names)))
    if reason is not None:
        raise UnreachableError(index, target.name, reason[1])
    return q


def _ranks(plant: Plant, loaded: LoadedModel, target: Target) -> dict[str, int]:
    """Ranks of the position rows alone and with each angle, at the middle of the ranges and
    at two fixed configurations (a component is settable where its row adds to the rank)."""
    limits = plant.independent_limits
    probe = Target(target.name, target.position or (0.0, 0.0, 0.0), 0.0, 0.0)
    problem = _Problem(plant, loaded, probe, ("yaw", "pitch"))
    ranks = {"position": 0, "yaw": 0, "pitch": 0}
    for q in itertools.islice(_seeds(limits, np.zeros(len(limits)), 3), 3):
        _, J = problem.residual_and_jacobian(q)
        if not np.all(np.isfinite(J)):
            continue
        position = np.linalg.matrix_rank(J[:3], tol=1e-9)
        ranks["position"] = max(ranks["position"], position)
        for row, name in ((3, "yaw"), (4, "pitch")):
            gain = np.linalg.matrix_rank(J[[0, 1, 2, row]], tol=1e-9) - position
            ranks[name] = max(ranks[name], gain)
    return ranks


def _underdetermined(plant: Plant, loaded: LoadedModel, target: Target, n: int) -> str:
    ranks = _ranks(plant, loaded, target)
    settable = [c for c in ("yaw", "pitch") if ranks[c] and getattr(target, c) is None]
    also = f"also give its {' and '.join(settable)}, or" if settable else "give"
    names = ", ".join(plant.independent_names)
    return (
        f"path point {target.name} fixes {3 + len(_components(target))} of the {n} independent "
        f"joints ({names}), so the others are free: {also} the joint angles "
        "(joints: {joint: angle, ...})"
    )


def _unchoosable(
    plant: Plant,
    loaded: LoadedModel,
    target: Target,
    components: tuple[str, ...],
    branch_sign: np.ndarray,
) -> str:
    """For a point that gives more than the machine can set: which angle it cannot choose,
    and the value of it that would match the position; "" if that is not the trouble."""
    ranks = _ranks(plant, loaded, target)
    for component in components:
        if ranks[component]:
            continue
        rest = tuple(c for c in components if c != component)
        reduced = Target(target.name, target.position, *(
            getattr(target, c) if c in rest else None for c in ("yaw", "pitch")
        ))  # fmt: skip
        try:
            q = solve_point(plant, loaded, 0, reduced, branch_sign)
        except PathPointError:
            return ""
        _, angles = load_poses(loaded, plant.coupling.q0 + plant.coupling.G @ q)
        value = math.degrees(angles[0, 0 if component == "yaw" else 1])
        return (
            f"this machine cannot choose the {component} of path point {target.name}: its "
            f"joints set it with the position. Leave the {component} out, or give the one that "
            f"matches the position ({value:.2f} deg)"
        )
    return ""


def _out_of_reach(
    plant: Plant,
    problem: _Problem,
    bounds: np.ndarray,
    closest: tuple[float, np.ndarray] | None,
) -> str:
    """How far the target lies from what the joints reach inside their limits (the closest
    iterate of the seeds, each held inside them), and which joints hold it back (at a limit,
    pulled beyond it by the remaining error)."""
    if closest is None:
        return "out of reach: no configuration inside the joint limits places the load there"
    q = closest[1]
    r, J = problem.residual_and_jacobian(q)
    # Where each joint would move to get closer, as the cosine between its motion and the
    # remaining error: a joint at a limit that barely helps (a stretched arm's knuckle) is no
    # block.
    scale = np.linalg.norm(J, axis=0) * np.linalg.norm(r)
    pull = -(J.T @ r) / np.where(scale > 0, scale, 1.0)
    blocking = []
    for j, name in enumerate(plant.independent_names):
        lo, hi = bounds[j]
        kind = plant.independent_kinds[j]
        if q[j] >= hi - 1e-9 and pull[j] > 0.01:
            blocking.append(f"'{name}' at its upper limit {_show(hi, kind)}")
        elif q[j] <= lo + 1e-9 and pull[j] < -0.01:
            blocking.append(f"'{name}' at its lower limit {_show(lo, kind)}")
    angles = [
        f"{math.degrees(abs(v)):.1f} deg of {c}"
        for c, v in zip(problem.components, r[3:], strict=True)
        if math.degrees(abs(v)) >= 0.05
    ]
    gap = f"{float(np.linalg.norm(r[:3])):.3f} m" + (f" and {', '.join(angles)}" if angles else "")
    held = (
        f"; held back by {' and '.join(blocking)}" if blocking else "; beyond the machine's reach"
    )
    return (
        f"out of reach: inside the joint limits the load's centre of mass comes no closer "
        f"than {gap} to it{held}"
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
    return solve_path_with_notes(plant, loaded, targets, branch_sign)[0]


def solve_path_with_notes(
    plant: Plant,
    loaded: LoadedModel,
    targets: tuple[Target, ...],
    branch_sign: np.ndarray,
) -> tuple[np.ndarray, tuple[str, ...]]:
    """IK at every path point: (P, n_ind) waypoints, and the notes of the choices made."""
    waypoints, notes = [], []
    previous = None
    for index, target in enumerate(targets):
        solution = solve_point_with_note(plant, loaded, index, target, branch_sign, previous)
        previous = solution.q_ind
        waypoints.append(previous)
        if solution.note:
            notes.append(solution.note)
    return np.array(waypoints), tuple(notes)
