"""Forward and inverse kinematics of the load at the path points.

A path point fixes any of: the load's centre of mass (x, y, z) in the base frame, its yaw (the
angle of the load link's x axis about the base z axis), its pitch (the angle of that axis above
the horizontal: a bucket's or fork's tilt), and the values of some independent joints (a
telescopic extension beside the load's position); the task's ``ik.redundancy`` rules fix
the joints it does not give (``hold``: as at the point before). The IK solves the others, in
the independent coordinates (couplings applied), to a residual below 1e-9 m and 1e-9 rad,
inside the joint limits, on the branch the task asks for.

- A point that fixes fewer components than it leaves joints free is refused, saying what else
  to give: an angle that would set a joint, or which joints beside it would be enough. One
  that fixes more is solved in the least-squares sense and accepted only if every component
  is met (a yaw that matches the position on a machine without a rotator); otherwise the
  error says which component the machine cannot choose, and the value that would match.
- All seeds are solved; where several solutions remain inside the limits and on the branch,
  the one nearest the previous point's solution is taken and a note says so.
- An unreachable point is solved once more with the joints held inside their limits: the error
  gives the true distance from the reachable workspace and the joints that block it; where
  the point fixes joints itself, also the values of those joints that would reach it.
- Where the machine is a slewing crane with a planar boom and jib
  (:mod:`hydrotraj.motion.ik_closed`), a point of the forms it solves has every solution in
  closed form; they are filtered and chosen among as the search's are. A point without one
  inside the limits, and every other machine or form, is left to the search (and its errors);
  :func:`numerical_only` forces the search (the cross-check, the benchmark).

Never a silent least-squares answer: :class:`UnreachableError` (field ``path[i]``) says why.
"""

from __future__ import annotations

import contextlib
import itertools
import math
from collections.abc import Iterator
from contextvars import ContextVar
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from hydrotraj.errors import DomainError
from hydrotraj.motion import ik_closed
from hydrotraj.motion.ik_closed import crane_of
from hydrotraj.motion.task import Target
from hydrotraj.plant.chain import LoadedModel
from hydrotraj.plant.plant import Plant

TOLERANCE = 1e-9
"""IK residual bound, in m for position and rad for yaw and pitch."""
SEEDS = 24
"""Deterministic starting points per path point (the previous point's solution first)."""
DISTINCT = 1e-4
"""Solutions closer than this (rad or m, every joint) are one solution: at a singular pose
(an arm at full stretch) the residual tolerance leaves the joints free by ~√(1e-9 m / 1 m)."""


_CLOSED_FORM: ContextVar[bool] = ContextVar("closed_form", default=True)


@contextlib.contextmanager
def numerical_only() -> Iterator[None]:
    """Within this block (this thread or task), every point is solved by the numerical
    search, also where the closed form would answer (the cross-check, the benchmark)."""
    token = _CLOSED_FORM.set(False)
    try:
        yield
    finally:
        _CLOSED_FORM.reset(token)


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


@dataclass(frozen=True, eq=False)
class _Space:
    """The coordinates one path point is solved in: the independent joints it leaves free;
    the others fixed, at the values the point gives or a redundancy rule holds.

    Attributes:
        plant: the machine. free: (n,) columns of q_ind that are solved (all of them where
            nothing is fixed). fixed: column -> value (rad or m) of the others. held: the
            fixed columns a rule holds (the others the point gives).
        G: (nq, n) and q0: (nq,), the joints q = q0 + G x of the free coordinates x (n,).
        limits: (n, 2) of the free joints; names, kinds: theirs; turnable: (n,) those whose
            angle may move by whole turns without moving the load.
    """

    plant: Plant
    free: tuple[int, ...]
    fixed: dict[int, float] = field(default_factory=dict)
    held: frozenset[int] = frozenset()

    @classmethod
    def of(
        cls, plant: Plant, fixed: dict[int, float] | None = None, held: frozenset[int] = frozenset()
    ) -> _Space:
        fixed = dict(sorted((fixed or {}).items()))
        free = tuple(j for j in range(len(plant.independent_names)) if j not in fixed)
        return cls(plant, free, fixed, held)

    @property
    def G(self) -> np.ndarray:  # noqa: N802 (the coupling's matrix, as in the papers)
        return self.plant.coupling.G[:, list(self.free)]

    @property
    def q0(self) -> np.ndarray:
        coupling = self.plant.coupling
        if not self.fixed:
            return coupling.q0
        columns = list(self.fixed)
        return coupling.q0 + coupling.G[:, columns] @ np.array(list(self.fixed.values()))

    @property
    def limits(self) -> np.ndarray:
        return self.plant.independent_limits[list(self.free)]

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(self.plant.independent_names[j] for j in self.free)

    @property
    def kinds(self) -> tuple[str, ...]:
        return tuple(self.plant.independent_kinds[j] for j in self.free)

    @property
    def turnable(self) -> np.ndarray:
        return _turnable(self.plant)[list(self.free)]

    def full(self, x: np.ndarray) -> np.ndarray:
        """(n_ind,) every independent joint from the (n,) free ones."""
        q_ind = np.empty(len(self.plant.independent_names))
        q_ind[list(self.free)] = x
        for column, value in self.fixed.items():
            q_ind[column] = value
        return q_ind

    def joints(self, x: np.ndarray) -> np.ndarray:
        """(nq,) every joint (coupled ones filled in) from the (n,) free ones."""
        return self.q0 + self.G @ x

    def fixed_text(self) -> str:
        """``"; extension given, jib held"``: what the point fixes beside what it solves."""
        names = self.plant.independent_names
        given = [names[j] for j in self.fixed if j not in self.held]
        held = [names[j] for j in self.fixed if j in self.held]
        parts = [f"{', '.join(given)} given"] if given else []
        parts += [f"{', '.join(held)} held (ik.redundancy)"] if held else []
        return f"; {', '.join(parts)}" if parts else ""


class _Problem:
    """Residual and Jacobian of one target's components in a space's free coordinates."""

    def __init__(
        self,
        space: _Space,
        loaded: LoadedModel,
        target: Target,
        components: tuple[str, ...],
        position_weight: float = 1.0,
        position: bool | None = None,
    ) -> None:
        self.model, self.frame = loaded.model, loaded.load_frame
        self.data = loaded.data
        self.G, self.q0 = space.G, space.q0
        # Whether the position rows come first (the target's position, unless told).
        self.has_position = target.position is not None if position is None else position
        self.position = np.asarray(target.position or (0.0, 0.0, 0.0), dtype=float)
        self.angles = {c: float(getattr(target, c)) for c in components}
        self.components = components
        self.first_angle = 3 if self.has_position else 0
        self.size = self.first_angle + len(components)
        # Where the position must hold while an angle is brought as close as it goes.
        self.position_weight = position_weight

    def residual_and_jacobian(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Residual (m,) in m and rad and its Jacobian (m, n) at one configuration."""
        residual, jacobian = self.residuals(x[None, :])
        return residual[0], jacobian[0]

    def residuals(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Residuals (S, m) in m and rad and Jacobians (S, m, n) at (S, n) configurations:
        the position (where the target has one), then each angle.

        Where the load's x axis is vertical its yaw and pitch are undefined: their residuals
        are inf there, so no step goes that way.
        """
        q = self.q0 + x @ self.G.T
        count = len(q)
        J6 = np.empty((count, 6, self.model.nv))
        origin = np.empty((count, 3))
        x_axis = np.empty((count, 3))
        for i, qi in enumerate(q):
            # Also places the frame (data.oMf). Pinocchio returns a (6,) array for a one-joint
            # model: every Jacobian is (6, nq).
            J6[i] = np.reshape(
                pin.computeFrameJacobian(
                    self.model, self.data, qi, self.frame, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
                ),
                (6, -1),
            )
            placement = self.data.oMf[self.frame]
            origin[i] = placement.translation
            x_axis[i] = placement.rotation[:, 0]
        J6 = J6 @ self.G
        residual = np.empty((count, self.size))
        J = np.empty((count, self.size, J6.shape[2]))
        if self.has_position:
            residual[:, :3] = (origin - self.position) * self.position_weight
            J[:, :3] = J6[:, :3] * self.position_weight
        if not self.components:
            return residual, J
        x0, x1, x2 = x_axis[:, 0:1], x_axis[:, 1:2], x_axis[:, 2:3]
        horizontal = x0 * x0 + x1 * x1
        vertical = horizontal[:, 0] < 1e-12
        horizontal = np.where(vertical[:, None], 1.0, horizontal)
        for row, component in enumerate(self.components, start=self.first_angle):
            if component == "yaw":
                residual[:, row] = wrap_angle(np.arctan2(x1, x0)[:, 0] - self.angles["yaw"])
                # d(yaw)/dt for x' = ω × x, projected on the horizontal plane.
                J[:, row] = J6[:, 5] - x2 * (x0 * J6[:, 3] + x1 * J6[:, 4]) / horizontal
            else:
                level = np.sqrt(horizontal)
                residual[:, row] = np.arctan2(x2, level)[:, 0] - self.angles["pitch"]
                # d(pitch)/dt = (ω × x)_z / |x horizontal| = (ω_x x_y − ω_y x_x) / h.
                J[:, row] = (J6[:, 3] * x1 - J6[:, 4] * x0) / level
        residual[vertical, self.first_angle :] = math.inf
        J[vertical, self.first_angle :] = 0.0
        return residual, J


BASIN = 0.1
"""A seed whose iterate comes this close (rad or m, every joint) to a solution already found
is in that solution's basin: it is not followed to the end."""
ITERATIONS = 30
"""Levenberg-Marquardt iterations per seed at most (a reachable target is met in fewer; the
closest approach to an unreachable one is then refined with POLISH more)."""
POLISH = 300
POLISHED = 4
"""The closest iterates of the first round carried into the wider search."""
RETRY_SEEDS = 96
RETRY_SEED = 20261213
"""The wider search for a point the first round did not solve: this many other seeds."""
CRAWL = 1e-3
"""A step that lowers the sum of squares by less than this fraction ends the seed's search."""
OUT_OF_REACH = "out of reach (no solution from the seeds inside the limits, on the branch)"
"""The reason of a point a quick search (:func:`solve_point_with_note`) did not solve."""
STATIONARY = 1e-12
"""A gradient of the half sum of squares below this (m², every free joint) is a minimum."""


def _levenberg_marquardt(
    problem: _Problem,
    seeds: np.ndarray,
    bounds: np.ndarray,
    turnable: np.ndarray,
    iterations: int = ITERATIONS,
    crawl: float = CRAWL,
) -> tuple[np.ndarray, np.ndarray]:
    """Damped Gauss-Newton from (S, n) seeds at once: (S, n) iterates, (S,) |residual|∞.

    Least squares where there are more equations than joints. Every step stays inside the
    (n, 2) ``bounds``: a joint pressed against a bound by the descent direction leaves the
    step (an active set), so the others take the best step without it, and where nothing
    inside the bounds reaches the target the iterate is the closest they allow. A seed whose
    iterate enters the basin of a solution another seed has found stops there, with an
    infinite residual.
    """
    q = np.clip(seeds, bounds[:, 0], bounds[:, 1])
    r, J = problem.residuals(q)
    error = np.max(np.abs(r), axis=1)
    squares = np.sum(r * r, axis=1)
    damping = np.full(len(q), 1e-3)
    # A seed where the residual is undefined (the load's axis vertical) has nowhere to go.
    active = np.isfinite(error) & (error >= TOLERANCE)
    error[~np.isfinite(error)] = math.inf
    n = q.shape[1]
    eye = np.eye(n)
    for _ in range(iterations):
        rows = np.flatnonzero(active)
        if rows.size == 0:
            break
        qa, ra, Ja = q[rows], r[rows], J[rows]
        gradient = np.einsum("smn,sm->sn", Ja, ra)
        free = ~(((qa <= bounds[:, 0]) & (gradient > 0)) | ((qa >= bounds[:, 1]) & (gradient < 0)))
        pair = free[:, :, None] & free[:, None, :]
        # (JᵀJ + λI) δ = Jᵀ r in the free joints; a held joint's row is the identity, δ = 0.
        normal = np.where(pair, np.einsum("smi,smj->sij", Ja, Ja), 0.0)
        normal += damping[rows, None, None] * eye + (~free)[:, :, None] * eye
        try:
            step = np.linalg.solve(normal, np.where(free, gradient, 0.0)[:, :, None])[:, :, 0]
        except np.linalg.LinAlgError:  # a Jacobian so large the damping vanishes beside it
            damping[rows] *= 10.0
            active &= damping <= 1e6
            continue
        # A seed at a local minimum that misses the target (or held there by the bounds) has
        # no descent left: its iterate is final.
        stuck = np.max(np.abs(np.where(free, gradient, 0.0)), axis=1) < STATIONARY
        active[rows[stuck]] = False
        candidate = np.clip(qa - step, bounds[:, 0], bounds[:, 1])
        r_new, J_new = problem.residuals(candidate)
        finite = np.all(np.isfinite(r_new), axis=1)
        with np.errstate(invalid="ignore"):
            error_new = np.max(np.abs(r_new), axis=1)
            squares_new = np.sum(r_new * r_new, axis=1)
        # Least squares on the sum of squares; the max norm breaks ties near convergence.
        better = finite & ((squares_new < squares[rows]) | (error_new < error[rows]))
        # A seed that gains less than this per step slides along a limit or into a minimum
        # that misses the target: it cannot meet the tolerance within the iterations left.
        crawling = better & (squares_new > (1.0 - crawl) * squares[rows])
        active[rows[crawling]] = False
        taken, refused = rows[better], rows[~better]
        q[taken], r[taken], J[taken] = candidate[better], r_new[better], J_new[better]
        error[taken], squares[taken] = error_new[better], squares_new[better]
        damping[taken] = np.maximum(damping[taken] * 0.1, 1e-12)
        damping[refused] *= 10.0
        active &= (error >= TOLERANCE) & (damping <= 1e6)
        found = q[error < TOLERANCE]
        moving = taken[active[taken]]
        if len(found) and len(moving):
            basin = moving[_near(q[moving], found, turnable)]
            error[basin], active[basin] = math.inf, False
    return q, error


def _near(q: np.ndarray, known: np.ndarray, turnable: np.ndarray) -> np.ndarray:
    """(S,) whether each of the (S, n) ``q`` lies within BASIN of one of the (K, n) ``known``
    solutions, whole turns of the turnable joints aside (they give the same pose)."""
    d = q[:, None, :] - known[None, :, :]
    d = np.where(turnable, wrap_angle(d), d)
    return np.any(np.max(np.abs(d), axis=2) < BASIN, axis=1)


def _into_limits(
    q: np.ndarray, limits: np.ndarray, turnable: np.ndarray, reference: np.ndarray
) -> np.ndarray:
    """Each turnable angle moved by whole turns to the one inside its limits nearest the
    reference (the previous point's solution): a slew with more than a turn of range takes
    the short way, an unlimited one never spins needlessly. Where no turn fits, the angle
    is left for the limit check to report."""
    q = q.copy()
    for j in np.flatnonzero(turnable):
        lo, hi = limits[j]
        base = reference[j] + wrap_angle(q[j] - reference[j])
        low = math.ceil((lo - 1e-12 - base) / (2 * math.pi)) if math.isfinite(lo) else -1
        high = math.floor((hi + 1e-12 - base) / (2 * math.pi)) if math.isfinite(hi) else 1
        if low <= 0 <= high:
            q[j] = base
        elif low <= high:  # every turn that fits is on one side: the nearest of them
            q[j] = base + 2 * math.pi * (low if low > 0 else high)
    return q


def _turnable(plant: Plant) -> np.ndarray:
    """(n_ind,) independent joints whose angle may move by whole turns without moving the load.

    A turn of an independent revolute joint turns each coupled joint by k turns (k its factor
    in G): the pose stays the same only if every such k is a whole number.
    """
    return plant.scratch.memo(("turnable",), lambda: _turnable_of(plant))


def _turnable_of(plant: Plant) -> np.ndarray:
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


def _seeds(
    limits: np.ndarray, branch_sign: np.ndarray, count: int, seed: int = 20261212
) -> np.ndarray:
    """(count, n) deterministic seeds over the limits, on the requested branch: the middle
    of the ranges first, then a fixed pseudo-random spread."""
    box = _seed_box(limits, branch_sign)
    lo, hi = box[:, 0], box[:, 1]
    rng = np.random.default_rng(seed)
    spread = lo + (hi - lo) * rng.random((count - 1, len(lo)))
    return np.vstack([0.5 * (lo + hi), spread])


def _violation(space: _Space, x: np.ndarray, branch_sign: np.ndarray) -> tuple[str, str] | None:
    """Why a solved configuration is not acceptable: ("limit" | "branch", text), or None.
    ``branch_sign`` (n,) is for the free joints (a joint the point gives is on no branch)."""
    chain = space.plant.chain
    q = space.joints(x)
    for k, name in enumerate(chain.joint_names):
        lo, hi = chain.limits[k]
        if not lo - 1e-12 <= q[k] <= hi + 1e-12:
            kind = chain.joint_kinds[k]
            return "limit", (
                f"joint '{name}' would need {_show(q[k], kind)}, "
                f"outside its limits [{_show(lo, kind)}, {_show(hi, kind)}]"
            )
    for j, sign in enumerate(branch_sign):
        if sign and np.sign(x[j]) not in (sign, 0):
            asked, found = ("positive", "negative") if sign > 0 else ("negative", "positive")
            return "branch", (
                f"only reachable with joint '{space.names[j]}' {found} "
                f"({math.degrees(x[j]):.1f} deg), "
                f"but the task asks for the {asked} branch (ik.branch)"
            )
    return None


def _show(value: float, kind: str) -> str:
    """``"30.00 deg"``, ``"0.8000 m"``; never ``"-0.00"`` (a round-off's sign is no news)."""
    if not math.isfinite(value):
        return f"{value}"
    if kind == "revolute":
        return f"{round(math.degrees(value), 2) + 0.0:.2f} deg"
    return f"{round(value, 4) + 0.0:.4f} m"


def _file_value(value: float, kind: str) -> str:
    """A joint value as a file writes it: ``30 deg``, ``0.8 m``."""
    if kind == "revolute":
        return f"{round(math.degrees(value), 4) + 0.0:g} deg"
    return f"{round(value, 4) + 0.0:g} m"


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
    held: dict[int, float] | None = None,
) -> np.ndarray:
    """IK for one target: (n_ind,) independent coordinates, or raise :class:`PathPointError`."""
    return solve_point_with_note(
        plant, loaded, index, target, branch_sign, previous, seeds, held
    ).q_ind


def solve_point_with_note(
    plant: Plant,
    loaded: LoadedModel,
    index: int,
    target: Target,
    branch_sign: np.ndarray,
    previous: np.ndarray | None = None,
    seeds: int = SEEDS,
    held: dict[int, float] | None = None,
    quick: bool = False,
) -> PointSolution:
    """IK for one target, with a note when several solutions were left to choose from.

    ``held``: column of q_ind -> value (rad or m) of the joints a redundancy rule fixes where
    the target does not give them; ``previous`` and ``branch_sign`` are (n_ind,).
    ``quick``: for maps of many points (a load chart), a point the first round of seeds does
    not solve is out of reach at once, without the wider search and without saying why
    (``reason`` :data:`OUT_OF_REACH`): about ten times cheaper for such a point.
    """
    given = _given(plant, index, target)
    fixed = {**{j: v for j, v in (held or {}).items() if j not in given}, **given}
    space = _Space.of(plant, fixed, frozenset(fixed) - frozenset(given))
    if target.in_joints_only:
        return PointSolution(_joint_space(space, index, target))
    if not space.free:
        raise PathPointError(
            index,
            target.name,
            f"path point {target.name} fixes every independent joint "
            f"({', '.join(plant.independent_names)}{space.fixed_text()}), and so its "
            f"{_what(target)}: leave {'that' if _count(target) == 1 else 'those'} out, or "
            "give fewer joints",
        )
    _check_given(space, index, target, given)
    free = list(space.free)
    try:
        solution = _solve_in(
            space,
            loaded,
            index,
            target,
            branch_sign[free],
            None if previous is None else previous[free],
            seeds,
            quick,
        )
    except UnreachableError as err:
        if not fixed or quick:
            raise
        hint = _freed(plant, loaded, target, space, branch_sign, previous)
        raise UnreachableError(index, target.name, err.reason + hint) from None
    return PointSolution(space.full(solution.q_ind), solution.note)


def _what(target: Target) -> str:
    """``"position and yaw"``: what a target gives of the load's pose."""
    parts = [c for c in ("position", "yaw", "pitch") if getattr(target, c) is not None]
    return " and ".join(parts)


def _count(target: Target) -> int:
    return sum(getattr(target, c) is not None for c in ("position", "yaw", "pitch"))


def _given(plant: Plant, index: int, target: Target) -> dict[int, float]:
    """Column of q_ind -> value of each joint the target gives.

    Raises:
        PathPointError: a joint that is not independent.
    """
    names = plant.independent_names
    given = {}
    for joint, value in target.joints or ():
        if joint not in names:
            raise PathPointError(
                index,
                target.name,
                f"joints: unknown or coupled joint '{joint}'; expected: {', '.join(names)}",
            )
        given[names.index(joint)] = value
    return given


def _check_given(space: _Space, index: int, target: Target, given: dict[int, float]) -> None:
    """A joint the point gives lies inside its limits (else no solution could)."""
    plant = space.plant
    for column, value in given.items():
        lo, hi = plant.independent_limits[column]
        if not lo - 1e-12 <= value <= hi + 1e-12:
            kind = plant.independent_kinds[column]
            raise UnreachableError(
                index,
                target.name,
                f"it gives joint '{plant.independent_names[column]}' {_show(value, kind)}, "
                f"outside its limits [{_show(lo, kind)}, {_show(hi, kind)}]",
            )


def _solve_in(
    space: _Space,
    loaded: LoadedModel,
    index: int,
    target: Target,
    branch_sign: np.ndarray,
    previous: np.ndarray | None,
    seeds: int = SEEDS,
    quick: bool = False,
) -> PointSolution:
    """IK of a target's position and angles in a space's free coordinates: (n,) ``q_ind``
    of the solution (``branch_sign`` and ``previous`` are (n,) too); ``quick``: the first
    round of seeds alone (see :func:`solve_point_with_note`)."""
    closed = _closed_form(space, loaded, index, target, branch_sign, previous)
    if closed is not None:
        return closed
    ranks = _Ranks.of(space, loaded, target)
    if ranks.given < ranks.n:
        raise PathPointError(index, target.name, _underdetermined(space, target, ranks))
    components = _components(target)
    limits = space.limits
    box = _seed_box(limits, branch_sign)
    reference = previous if previous is not None else 0.5 * (box[:, 0] + box[:, 1])
    search = _Search(space, _Problem(space, loaded, target, components), branch_sign, reference)
    candidates = _seeds(limits, branch_sign, seeds)
    if previous is not None:
        candidates = np.vstack([previous, candidates])
    search.run(candidates, ITERATIONS, CRAWL)
    if quick and not search.solutions:
        raise UnreachableError(index, target.name, OUT_OF_REACH)
    if not search.solutions and not search.reasons:
        # Before calling a point unreachable, a wider search that never gives up early: a
        # seed can crawl along a limit towards a solution the first round cut short.
        wider = _seeds(limits, branch_sign, RETRY_SEEDS, seed=RETRY_SEED)
        search.run(np.vstack([wider, search.best_missed(POLISHED)]), POLISH, 0.0)
    if search.solutions:
        return _chosen(space, index, target, search.solutions, previous, reference, branch_sign)
    if search.reasons:
        # A solution inside the limits but on the other branch (or beyond a coupled joint's
        # limits) is the more useful news.
        _, text = min(search.reasons, key=lambda reason: reason[0] != "branch")
        raise UnreachableError(index, target.name, text)
    for component in components:
        if not ranks.gain[component]:
            return _set_by_position(space, loaded, index, target, component, branch_sign, previous)
    approach = _Approach.of(space, loaded, target)
    if approach.held is not None:
        # The position held, then the angles brought as close as they go: from there, a
        # solution the seeds may have missed.
        search.run(approach.held[None, :], POLISH, 0.0)
        if search.solutions:
            return _chosen(space, index, target, search.solutions, previous, reference, branch_sign)
        if search.reasons:
            raise UnreachableError(index, target.name, search.reasons[0][1])
    raise UnreachableError(index, target.name, approach.text(space, ranks))


def _closed_form(
    space: _Space,
    loaded: LoadedModel,
    index: int,
    target: Target,
    branch_sign: np.ndarray,
    previous: np.ndarray | None,
) -> PointSolution | None:
    """The point's solution from the closed form, chosen as the search chooses; None where
    the closed form does not apply or leaves no solution inside the limits and on the branch
    (the search then says why).

    The search's solutions are those its seeds reach: inside the independent joints' limits
    (its iterates are held there), each turnable angle moved by whole turns towards the
    reference (:func:`_into_limits`), then kept unless a coupled joint's limit or the branch
    refuses it (:class:`_Search`). The closed form's exact solutions go the same way.
    """
    if not _CLOSED_FORM.get():
        return None
    found = closed_solutions(space, loaded, target, branch_sign, previous)
    if not found:
        return None
    solutions, reference = found
    return _chosen(space, index, target, solutions, previous, reference, branch_sign)


def closed_solutions(
    space: _Space,
    loaded: LoadedModel,
    target: Target,
    branch_sign: np.ndarray,
    previous: np.ndarray | None,
) -> tuple[list[np.ndarray], np.ndarray] | None:
    """The closed form's (n,) solutions inside the limits and on the branch, as the search
    would keep them, and the (n,) reference they are chosen by; None where the closed form
    does not apply, leaves none, or has one the search could answer differently."""
    if space.fixed:
        return None
    crane = crane_of(space.plant, loaded)
    if crane is None or not crane.solves(target):
        return None
    exact = crane.solutions(target)
    if not exact:
        return None
    problem = _Problem(space, loaded, target, _components(target))
    G, q0 = space.G, space.q0
    if not np.all(_residual(loaded, problem, q0 + np.array(exact) @ G.T) < ik_closed.VERIFY):
        return None  # the structure misread: the search answers instead
    limits = space.limits
    box = _seed_box(limits, branch_sign)
    reference = previous if previous is not None else 0.5 * (box[:, 0] + box[:, 1])
    turnable = space.turnable
    x = _into_limits_rows(np.array(exact), limits, turnable, reference)
    q = q0 + x @ G.T
    if _ambiguous(space, x, q, reference, branch_sign, turnable):
        return None
    # What _Search._keep keeps (inside every joint's limits, on the branch, distinct); the
    # search never reaches a solution outside the independent joints' limits, and the
    # refused ones' reasons are the search's to give.
    chain_limits = space.plant.chain.limits
    inside = np.all((chain_limits[:, 0] - 1e-12 <= q) & (q <= chain_limits[:, 1] + 1e-12), axis=1)
    on_branch = np.all((branch_sign == 0) | (np.sign(x) == branch_sign) | (x == 0), axis=1)
    solutions: list[np.ndarray] = []
    for candidate in x[inside & on_branch]:
        if all(np.max(np.abs(candidate - s)) > DISTINCT for s in solutions):
            solutions.append(candidate)
    return (solutions, reference) if solutions else None


def _into_limits_rows(
    x: np.ndarray, limits: np.ndarray, turnable: np.ndarray, reference: np.ndarray
) -> np.ndarray:
    """:func:`_into_limits` of each of the (S, n) rows at once (the same arithmetic)."""
    x = x.copy()
    cols = np.flatnonzero(turnable)
    lo, hi = limits[cols, 0], limits[cols, 1]
    base = reference[cols] + wrap_angle(x[:, cols] - reference[cols])
    turn = 2 * math.pi
    with np.errstate(invalid="ignore"):
        low = np.where(np.isfinite(lo), np.ceil((lo - 1e-12 - base) / turn), -1.0)
        high = np.where(np.isfinite(hi), np.floor((hi + 1e-12 - base) / turn), 1.0)
    side = np.where(low > 0, low, high)
    moved = np.where(low <= high, base + turn * side, x[:, cols])
    x[:, cols] = np.where((low <= 0) & (high >= 0), base, moved)
    return x


AMBIGUOUS = 1e-8
"""A closed-form solution this close (rad or m) to a joint limit, to the branch's zero or to
a tie between two whole turns leaves the point to the search: within its residual the search
may take or refuse such a solution, or find it at both turns."""
SINGULAR = 2 * BASIN
"""Closed-form solutions this close (rad or m, every joint) are ones the search may take for
one (a seed that passes within BASIN of a solution found stops), and near a singular pose
(the arm at full stretch) its residual leaves the joints loose: the search answers."""


def _ambiguous(
    space: _Space,
    x: np.ndarray,
    q: np.ndarray,
    reference: np.ndarray,
    branch_sign: np.ndarray,
    turnable: np.ndarray,
) -> bool:
    """Whether any of the (S, n) solutions ``x`` (all joints ``q`` (S, nq)) is one the search
    could answer differently within its residual (see :data:`AMBIGUOUS`, :data:`SINGULAR`)."""
    limits = space.plant.chain.limits
    with np.errstate(invalid="ignore"):
        near_limit = np.abs(q[:, :, None] - limits[None, :, :]) < AMBIGUOUS
    near_zero = (branch_sign != 0) & (np.abs(x) < AMBIGUOUS)
    tie = turnable & (np.abs(np.abs(wrap_angle(x - reference)) - math.pi) < AMBIGUOUS)
    if near_limit.any() or near_zero.any() or tie.any():
        return True
    d = x[:, None, :] - x[None, :, :]
    d = np.abs(np.where(turnable, wrap_angle(d), d)).max(axis=2)
    np.fill_diagonal(d, math.inf)  # each solution beside itself
    return bool(np.any(d < SINGULAR))


def _residual(loaded: LoadedModel, problem: _Problem, q: np.ndarray) -> np.ndarray:
    """(S,) the largest residual (m, rad) of the target's components at (S, nq) joints, by
    forward kinematics alone (no Jacobian: a check, not a step)."""
    position, angles = load_poses(loaded, q)
    worst = np.zeros(len(q))
    if problem.has_position:
        worst = np.max(np.abs(position - problem.position), axis=1)
    for component, value in problem.angles.items():
        column = 0 if component == "yaw" else 1
        off = np.abs(wrap_angle(angles[:, column] - value))
        worst = np.maximum(worst, off)
    return worst


def _freed(
    plant: Plant,
    loaded: LoadedModel,
    target: Target,
    space: _Space,
    branch_sign: np.ndarray,
    previous: np.ndarray | None,
) -> str:
    """What the fixed joints of an unreachable point would need: the point solved with the
    held ones free (else every fixed one), as advice: of its many solutions, the one whose
    fixed joints move least."""
    start = space.full(_middles(space.limits)) if previous is None else previous.copy()
    for column, value in space.fixed.items():
        start[column] = value
    search = None
    for freed in (space.held, frozenset(space.fixed)):
        if not freed or (search is not None and freed == space.held):
            continue
        given = {j: v for j, v in space.fixed.items() if j not in freed}
        wider = _Space.of(plant, given)
        free = list(wider.free)
        problem = _Problem(wider, loaded, target, _components(target))
        search = _Search(wider, problem, branch_sign[free], start[free])
        seeds = _seeds(wider.limits, branch_sign[free], SEEDS)
        search.run(np.vstack([start[free], seeds]), POLISH, 0.0)
        if search.solutions:
            break
    names, kinds = plant.independent_names, plant.independent_kinds
    columns = list(space.fixed)
    as_fixed = ", ".join(
        f"{names[j]} at {_show(space.fixed[j], kinds[j])}"
        + (" (held by ik.redundancy)" if j in space.held else " (given)")
        for j in columns
    )
    if search is None or not search.solutions:
        return f"; that is with {as_fixed}, and no other values of them reach it either"
    solutions = [wider.full(x) for x in search.solutions]
    fixed = np.array([space.fixed[j] for j in columns])
    best = min(solutions, key=lambda q: float(np.sum(np.abs(q[columns] - fixed))))
    moved = [j for j in columns if abs(best[j] - space.fixed[j]) > DISTINCT]
    if not moved:
        return f"; that is with {as_fixed}"
    values = ", ".join(f"{names[j]}: {_file_value(best[j], kinds[j])}" for j in moved)
    said = ", ".join(f"{names[j]} {_file_value(best[j], kinds[j])}" for j in moved)
    return f"; that is with {as_fixed}: it is reachable with {said} (joints: {{{values}}})"


class _Search:
    """The solutions of one target found so far from batches of seeds, and why the others
    were refused: solved inside the limits and on the branch, or not."""

    def __init__(
        self, space: _Space, problem: _Problem, branch_sign: np.ndarray, reference: np.ndarray
    ) -> None:
        self.space, self.problem, self.branch_sign = space, problem, branch_sign
        self.reference = reference
        self.limits = space.limits
        self.bounds = np.where(np.isfinite(self.limits), self.limits, [-np.inf, np.inf])
        self.turnable = space.turnable
        self.solutions: list[np.ndarray] = []
        self.reasons: list[tuple[str, str]] = []
        self.missed: list[np.ndarray] = []  # iterates that stopped short of the target

    def run(self, seeds: np.ndarray, iterations: int, crawl: float) -> None:
        # Held inside the limits, a seed cannot wander off to whole turns outside them.
        iterates, errors = _levenberg_marquardt(
            self.problem, seeds, self.bounds, self.turnable, iterations, crawl
        )
        for q, error in zip(iterates, errors, strict=True):
            if error < TOLERANCE:
                self._keep(_into_limits(q, self.limits, self.turnable, self.reference))
            elif math.isfinite(error):
                self.missed.append(q)

    def _keep(self, q: np.ndarray) -> None:
        reason = _violation(self.space, q, self.branch_sign)
        if reason is not None:
            self.reasons.append(reason)
        elif all(np.max(np.abs(q - s)) > DISTINCT for s in self.solutions):
            self.solutions.append(q)

    def best_missed(self, count: int) -> np.ndarray:
        """(≤ count, n) the iterates that came closest without meeting the target."""
        if not self.missed:
            return np.empty((0, len(self.limits)))
        iterates = np.array(self.missed)
        residual, _ = self.problem.residuals(iterates)
        return iterates[np.argsort(np.sum(residual * residual, axis=1))[:count]]


def _chosen(
    space: _Space,
    index: int,
    target: Target,
    solutions: list[np.ndarray],
    previous: np.ndarray | None,
    reference: np.ndarray,
    branch_sign: np.ndarray,
) -> PointSolution:
    """One solution: the only one, or the one nearest the previous point's (the middle of the
    seed box for the first point), with a note naming the joint where they differ most."""
    if len(solutions) == 1:
        return PointSolution(solutions[0])
    solutions.sort(key=lambda q: float(np.linalg.norm(q - reference)))
    taken, other = solutions[0], solutions[1]
    # The joint where they differ most; a tie (the slew and a rotator both half a turn apart)
    # goes to the first, not to the search's round-off (up to ~1e-9; 1e-6 rad is invisible in
    # the note's 0.01 deg).
    gap = np.abs(taken - other)
    j = int(np.flatnonzero(gap >= gap.max() - 1e-6)[0])
    name, kind = space.names[j], space.kinds[j]
    against = "the previous point's" if previous is not None else "the middle of the ranges"
    note = (
        f"path point {target.name} (path[{index}]) has {len(solutions)} solutions inside the "
        f"limits{' on the asked branch' if np.any(branch_sign) else ''}; the one nearest "
        f"{against} was taken ({name} {_show(taken[j], kind)}; another has "
        f"{_show(other[j], kind)}: choose with ik.branch, or give the joint angles)"
    )
    return PointSolution(taken, note)


def _joint_space(space: _Space, index: int, target: Target) -> np.ndarray:
    """(n_ind,) the joint values a point of joints alone gives (with those a rule holds),
    for every independent joint, inside every limit."""
    if space.free:
        missing = ", ".join(space.names)
        raise PathPointError(
            index,
            target.name,
            f"joints: give every independent joint; missing {missing} (or give the load's "
            "position, yaw or pitch beside the joints, or hold them by ik.redundancy)",
        )
    q = space.full(np.empty(0))
    reason = _violation(space, np.empty(0), np.zeros(0))
    if reason is not None:
        raise UnreachableError(index, target.name, reason[1])
    return q


RANK_PROBES = 3
"""Configurations the ranks are taken at (the middle of the ranges and two spread ones): a
component the joints can set adds to the rank at almost every configuration."""
_ROWS = {"yaw": 3, "pitch": 4}
"""The angles' rows in the rank probes' Jacobians (after the position's three)."""


@dataclass(frozen=True)
class _Ranks:
    """What a space's free joints can set of a target, as ranks of the Jacobian's rows.

    Attributes:
        n: free joints; position: rank of the target's position rows alone (0 without a
        position); given: with the angles the target gives; gain: per angle, what it adds to
        the position's rank; settable: position with every angle that adds to it;
        jacobians: the (5, n) Jacobians of position, yaw and pitch at the probes.
    """

    n: int
    position: int
    given: int
    gain: dict[str, int]
    settable: int
    jacobians: tuple[np.ndarray, ...]
    has_position: bool

    @classmethod
    def of(cls, space: _Space, loaded: LoadedModel, target: Target) -> _Ranks:
        limits = space.limits
        probe = Target(target.name, target.position or (0.0, 0.0, 0.0), 0.0, 0.0)
        problem = _Problem(space, loaded, probe, ("yaw", "pitch"))
        _, jacobians = problem.residuals(_seeds(limits, np.zeros(len(limits)), RANK_PROBES))
        found = tuple(J for J in jacobians if np.all(np.isfinite(J)))
        base = [0, 1, 2] if target.position is not None else []
        given = [_ROWS[c] for c in _components(target)]
        ranks = cls(len(limits), 0, 0, {}, 0, found, target.position is not None)
        position = ranks.rank(base)
        gain = {c: ranks.rank([*base, row]) - position for c, row in _ROWS.items()}
        settable = [row for c, row in _ROWS.items() if gain[c]]
        return cls(
            n=len(limits),
            position=position,
            given=ranks.rank([*base, *given]),
            gain=gain,
            settable=ranks.rank([*base, *sorted(set(given) | set(settable))]),
            jacobians=found,
            has_position=target.position is not None,
        )

    def rank(self, rows: list[int], columns: list[int] | None = None) -> int:
        """The largest rank of the probes' Jacobians in these rows (and columns)."""
        if not rows:
            return 0
        cols = list(range(self.n)) if columns is None else columns
        return max(
            (int(np.linalg.matrix_rank(J[np.ix_(rows, cols)], tol=1e-9)) for J in self.jacobians),
            default=0,
        )

    def forms(self) -> list[str]:
        """The forms of a point that fix exactly these joints: as many components as joints,
        each one setting a joint (``"its pitch alone"``, ``"its position and yaw"``)."""
        found = []
        for has_position, angles in itertools.product((False, True), ((), *_SUBSETS)):
            rows = ([0, 1, 2] if has_position else []) + [_ROWS[c] for c in angles]
            if rows and len(rows) == self.n == self.rank(rows):
                found.append(_form_text(has_position, angles))
        return found


_SUBSETS = (("yaw",), ("pitch",), ("yaw", "pitch"))


def _form_text(has_position: bool, angles: tuple[str, ...]) -> str:
    parts = (["position"] if has_position else []) + list(angles)
    if len(parts) == 1:
        return f"its {parts[0]} alone"
    return f"its {', '.join(parts[:-1])} and {parts[-1]}"


def _underdetermined(space: _Space, target: Target, ranks: _Ranks) -> str:
    """A point that leaves joints free: what else to give, only if that would be enough."""
    missing = [c for c in ("yaw", "pitch") if ranks.gain[c] and getattr(target, c) is None]
    also = f"also give its {' and '.join(missing)}, or" if missing else "give"
    if ranks.settable < ranks.n:
        also = "give"  # even every angle it can set would leave joints free
    idle = [c for c in _components(target) if not ranks.gain[c]]
    unset = ""
    if idle and target.position is not None:
        unset = f" (its {' and '.join(idle)} is set by its position)"
    elif idle:
        unset = f" (no joint of this machine turns its {' or '.join(idle)})"
    plant = space.plant
    names = ", ".join(plant.independent_names)
    fixes = ranks.given + len(space.fixed)
    return (
        f"path point {target.name} fixes {fixes} of the {len(plant.independent_names)} "
        f"independent joints ({names}{space.fixed_text()}){unset}, so the others are free: "
        f"{also} the joint angles (joints: {{joint: angle, ...}}){_beside(space, target, ranks)}"
    )


def _beside(space: _Space, target: Target, ranks: _Ranks) -> str:
    """``", or beside it 1 more joint: extension (...)"``: joints whose values, given beside
    what the point gives, would fix the rest (telescopes first, then from the tip inwards)."""
    rows = ([0, 1, 2] if ranks.has_position else []) + [_ROWS[c] for c in _components(target)]
    need = ranks.n - ranks.given
    if not rows or not need:
        return ""
    order = sorted(range(ranks.n), key=lambda j: (space.kinds[j] != "prismatic", -j))
    kept, dropped = list(range(ranks.n)), []
    for j in order:
        rest = [c for c in kept if c != j]
        if len(dropped) < need and ranks.rank(rows, rest) == ranks.given:
            kept, dropped = rest, [*dropped, j]
    if len(dropped) < need:
        return ""
    middle = _middles(space.limits)
    names = [space.names[j] for j in dropped]
    example = ", ".join(
        f"{space.names[j]}: {_file_value(middle[j], space.kinds[j])}" for j in dropped
    )
    holds = ", ".join(f"{name}: hold" for name in names)
    more = f"{need} more joint{'s' if need > 1 else ''}"
    return (
        f", or beside it {more}: {', '.join(names)} (joints: {{{example}}}, or "
        f"ik.redundancy: {{{holds}}} to keep {'it' if need == 1 else 'them'} as at the point "
        "before)"
    )


def _degrees(angle: float) -> str:
    """An angle in degrees to 1e-4, without a '-0.0000'."""
    return f"{round(math.degrees(angle), 4) + 0.0:.4f}"


MATCH = math.radians(1e-3)
"""An angle the machine cannot choose is accepted where it is within this of the one its
position sets (1e-3 deg: the matching value is quoted to 1e-4 deg), with a note."""


def _set_by_position(
    space: _Space,
    loaded: LoadedModel,
    index: int,
    target: Target,
    component: str,
    branch_sign: np.ndarray,
    previous: np.ndarray | None,
) -> PointSolution:
    """A point that gives an angle the machine cannot choose: solved without it, accepted
    with a note where the given one is within MATCH of the one the position sets, else
    refused with that value. What the point is without the angle (unreachable, another angle
    it cannot choose) is the error where there is one."""
    reduced = Target(
        target.name,
        target.position,
        *(None if c == component else getattr(target, c) for c in ("yaw", "pitch")),
        joints=target.joints,
    )
    solution = _solve_in(space, loaded, index, reduced, branch_sign, previous)
    _, angles = load_poses(loaded, space.joints(solution.q_ind))
    value = float(angles[0, 0 if component == "yaw" else 1])
    asked = float(getattr(target, component))
    setter = "the position" if target.position is not None else "what else it gives"
    if abs(wrap_angle(value - asked)) > MATCH:
        raise PathPointError(
            index,
            target.name,
            f"this machine cannot choose the {component} of path point {target.name}: its "
            f"joints set it with {setter}. Leave the {component} out, or give the one that "
            f"matches {setter} ({_degrees(value)} deg)",
        )
    note = (
        f"path point {target.name} (path[{index}]): this machine cannot choose the "
        f"{component}; {setter} sets it to {_degrees(value)} deg (asked "
        f"{_degrees(asked)} deg)"
    )
    return PointSolution(solution.q_ind, "; ".join(n for n in (solution.note, note) if n))


@dataclass(frozen=True)
class _Approach:
    """How close the joints come to a target inside their limits: the position first (in
    metres); where the position itself can be reached, how close the angles come while it is
    held (in degrees), so that metres and radians are never added up. A target of angles
    alone: how close they come.

    Attributes:
        position: (n,) the closest configuration for the position; gap: its distance (m);
        held: (n,) the closest for the angles with the position held, or None;
        problem: the residual that ``held`` (else ``position``) minimises.
    """

    position: np.ndarray
    gap: float
    held: np.ndarray | None
    problem: _Problem

    @classmethod
    def of(cls, space: _Space, loaded: LoadedModel, target: Target) -> _Approach:
        components = _components(target)
        if target.position is None:
            angles = _Problem(space, loaded, target, components)
            q = _closest_approach(space, angles)
            return cls(q, 0.0, q, angles)
        position_only = Target(target.name, target.position, None, None)
        problem = _Problem(space, loaded, position_only, ())
        q = _closest_approach(space, problem)
        gap = float(np.linalg.norm(problem.residual_and_jacobian(q)[0]))
        if gap >= TOLERANCE or not components:
            return cls(q, gap, None, problem)
        held = _Problem(space, loaded, target, components, position_weight=POSITION_WEIGHT)
        return cls(q, gap, _closest_approach(space, held, start=q), held)

    def text(self, space: _Space, ranks: _Ranks) -> str:
        """Why the target is out of reach, with the joints that hold it back."""
        if self.held is None:
            hint = ""
            if ranks.position < 3:
                forms = ranks.forms()
                alone = f"{' or '.join(forms)} fixes {_its_joints(ranks.n)}, or " if forms else ""
                hint = (
                    f"; this machine sets {ranks.position} of a position's 3 coordinates, so a "
                    f"point must lie exactly where it can reach: {alone}give the joint angles"
                )
            return (
                "out of reach: inside the joint limits the load's centre of mass comes no "
                f"closer than {_distance(self.gap)} to it"
                f"{_held_back(space, self.problem, self.position)}{hint}"
            )
        residual = self.problem.residual_and_jacobian(self.held)[0]
        components = self.problem.components
        short = " and ".join(
            f"{_small_degrees(abs(v))} deg of {c}"
            for c, v in zip(components, residual[self.problem.first_angle :], strict=True)
        )
        held_back = _held_back(space, self.problem, self.held)
        if not self.problem.has_position:
            return (
                f"out of reach: inside the joint limits it comes no closer than {short}{held_back}"
            )
        asked = " and ".join(f"this {c}" for c in components)
        return (
            f"its position can be reached, but not with {asked}: inside the joint limits it "
            f"comes no closer than {short}{held_back}"
        )


def _its_joints(n: int) -> str:
    return "its joint" if n == 1 else f"its {n} joints"


POSITION_WEIGHT = 1e4
"""Residual weight of the position (per m) against the angles (per rad) while the angles are
brought as close as they go with the position held."""


def _closest_approach(
    space: _Space, problem: _Problem, start: np.ndarray | None = None
) -> np.ndarray:
    """(n,) the configuration inside the limits that comes closest to ``problem``'s target:
    the best of a spread of seeds, each followed to its minimum."""
    limits = space.limits
    bounds = np.where(np.isfinite(limits), limits, [-np.inf, np.inf])
    seeds = _seeds(limits, np.zeros(len(limits)), RETRY_SEEDS, seed=RETRY_SEED)
    if start is not None:
        seeds = np.vstack([start, seeds])
    iterates, _ = _levenberg_marquardt(problem, seeds, bounds, space.turnable, POLISH, 0.0)
    residual, _ = problem.residuals(iterates)
    return iterates[int(np.argmin(np.sum(residual * residual, axis=1)))]


def _small_degrees(angle: float) -> str:
    """``"7.50"``, or two significant digits below 0.01 deg (``"5.6e-06"``)."""
    degrees = math.degrees(angle)
    return f"{degrees:.2f}" if degrees >= 0.01 else f"{degrees:.2g}"


def _distance(metres: float) -> str:
    """``"0.125 m"``, or in mm below a centimetre (``"0.044 mm"``)."""
    return f"{metres:.3f} m" if metres >= 0.01 else f"{metres * 1e3:.3g} mm"


def _held_back(space: _Space, problem: _Problem, q: np.ndarray) -> str:
    """The joints at a limit that the remaining error pulls on (where each joint would move to
    get closer, as the cosine between its motion and the error: a joint at a limit that barely
    helps, a stretched arm's knuckle, is no block)."""
    r, J = problem.residual_and_jacobian(q)
    scale = np.linalg.norm(J, axis=0) * np.linalg.norm(r)
    pull = -(J.T @ r) / np.where(scale > 0, scale, 1.0)
    limits = space.limits
    blocking = []
    for j, name in enumerate(space.names):
        lo, hi = limits[j]
        kind = space.kinds[j]
        if q[j] >= hi - 1e-9 and pull[j] > 0.01:
            blocking.append(f"'{name}' at its upper limit {_show(hi, kind)}")
        elif q[j] <= lo + 1e-9 and pull[j] < -0.01:
            blocking.append(f"'{name}' at its lower limit {_show(lo, kind)}")
    if not blocking:
        return "; beyond the machine's reach"
    return f"; held back by {' and '.join(blocking)}"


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


def held_columns(plant: Plant, redundancy: tuple[tuple[str, str], ...]) -> tuple[int, ...]:
    """Columns of q_ind the task's ``ik.redundancy`` holds (its only rule: ``hold``).

    Raises:
        DomainError: with field ``ik.redundancy.<joint>`` for a joint that is not independent.
    """
    names = plant.independent_names
    columns = []
    for joint, _ in redundancy:
        if joint not in names:
            raise DomainError(
                f"ik.redundancy.{joint}",
                f"unknown or coupled joint '{joint}'; expected one of: {', '.join(names)}",
            )
        columns.append(names.index(joint))
    return tuple(columns)


def _middles(limits: np.ndarray) -> np.ndarray:
    """(n,) the middle of each of (n, 2) limits; 0 where one of them is unlimited."""
    finite = np.all(np.isfinite(limits), axis=1)
    return np.where(finite, 0.5 * np.where(finite[:, None], limits, 0.0).sum(axis=1), 0.0)


def first_held_value(plant: Plant, column: int) -> float:
    """Where a held joint starts when the first point does not give it: the middle of its
    limits (rad or m); 0 where one of them is unlimited."""
    return float(_middles(plant.independent_limits[column : column + 1])[0])


def solve_path(
    plant: Plant,
    loaded: LoadedModel,
    targets: tuple[Target, ...],
    branch_sign: np.ndarray,
    held: tuple[int, ...] = (),
) -> np.ndarray:
    """IK at every path point: (P, n_ind) independent joint waypoints."""
    return solve_path_with_notes(plant, loaded, targets, branch_sign, held)[0]


def solve_path_with_notes(
    plant: Plant,
    loaded: LoadedModel,
    targets: tuple[Target, ...],
    branch_sign: np.ndarray,
    held: tuple[int, ...] = (),
) -> tuple[np.ndarray, tuple[str, ...]]:
    """IK at every path point: (P, n_ind) waypoints, and the notes of the choices made.

    ``held``: columns of q_ind kept, at a point that does not give them, at their value at
    the point before (at the first point: :func:`first_held_value`, with a note).
    """
    waypoints, notes = [], []
    previous = None
    for index, target in enumerate(targets):
        values = _held_values(plant, index, target, held, previous, notes)
        solution = solve_point_with_note(
            plant, loaded, index, target, branch_sign, previous, held=values
        )
        previous = solution.q_ind
        waypoints.append(previous)
        if solution.note:
            notes.append(solution.note)
    return np.array(waypoints), tuple(notes)


def _held_values(
    plant: Plant,
    index: int,
    target: Target,
    held: tuple[int, ...],
    previous: np.ndarray | None,
    notes: list[str],
) -> dict[int, float]:
    """Column -> value of the held joints a point does not give; the first point's are noted."""
    given = {name for name, _ in target.joints or ()}
    names, kinds = plant.independent_names, plant.independent_kinds
    values = {}
    for column in held:
        if names[column] in given:
            continue
        if previous is not None:
            values[column] = float(previous[column])
            continue
        values[column] = first_held_value(plant, column)
        notes.append(
            f"path point {target.name} (path[{index}]) does not give {names[column]}, which "
            f"ik.redundancy holds: it starts at the middle of its range, "
            f"{_show(values[column], kinds[column])} (give it in the point's joints to choose)"
        )
    return values
