"""Sequential convex programming with a trust region: the plan's shape and timing improved.

From a shape θ and a profile x that meet every limit at the programme's grid
(:mod:`hydrotraj.plan.programme`), each step solves one convex quadratic programme
(:mod:`hydrotraj.plan.qp`) in the step φ of the shape (in the displacement units of
:meth:`~hydrotraj.plan.shape.ShapeLayout.scale`) and the new x together:

- the rows and speed bounds linearised in θ at the current point, exact in x (they are
  linear in (s̈, ṡ²)); the geometric ratios linearised on the sub-grid, kept ``margin``
  below 1;
- the objective's model: the duration's exact gradient and Hessian in x (it is convex in x),
  or the energy's (:mod:`hydrotraj.plan.objectives`);
- a trust region: |φ| ≤ ``radius`` (rad or m) and each x within ``speed_share`` of its value.

Rows that cannot reach their bound within the trust region are left out and added back where
the step would break them. The step's shape is then *settled* by the objective: for the
duration, the time-optimal solver's own profile on the grid (so every accepted iterate is
that solver's optimum for its shape, and meets every limit at the grid points); for the
energy, the step's profile checked against the exact rows and stretched to the duration.
The step is taken where the settled objective falls and the geometry holds; the radius
grows where the model predicted the change well and shrinks where it did not (the ratio of
the actual to the predicted change), the usual trust-region rule. The loop ends when the
radius or the predicted gain is negligible, or the last steps gained little.

Shapes: θ (V,); φ (V_m,) the moving unknowns; x (G,); rows (S, M).
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass, field

import numpy as np

from hydrotraj.plan.points import DIRECTIONS, onto_ball
from hydrotraj.plan.programme import Geometry, Programme, StageRows
from hydrotraj.plan.qp import solve_qp

X_LOW = 1e-7
"""The least ṡ² (solver units) inside the path: the motion never stops between its ends."""


@dataclass(frozen=True)
class Settings:
    """How the loop steps.

    Attributes:
        radius: the first trust region (rad or m of joint displacement).
        radius_max, radius_min: its bounds; below ``radius_min`` the loop ends.
        speed_share: how far each x may move in one step, as a share of itself.
        iterations: steps at most.
        margin: how far below 1 the geometric ratios are kept.
        filter_share: a row is left out of a step when its value plus this share of the
            most the trust region can change it stays below 0.
        settled: the loop ends when the last ``stall`` steps together gained less than
            this share of the objective, or the predicted gain is below a fifth of it.
        stall: see ``settled``.
        proximal: weight of ½|φ|² in the step's objective (solver units per rad²).
    """

    radius: float = 0.05
    radius_max: float = 1.0
    radius_min: float = 1e-3
    speed_share: float = 0.3
    iterations: int = 40
    margin: float = 1e-3
    filter_share: float = 0.1
    settled: float = 1e-3
    stall: int = 3
    proximal: float = 1e-4


@dataclass(frozen=True, eq=False)
class Iterate:
    """A point of the loop: shape θ (V,), profile x (G,), objective value (solver units),
    the constraints there (their gradients), and where the loose via points are: their
    offsets (L, 3) (m) and charts (L, n_ind, 3) (:mod:`hydrotraj.plan.points`)."""

    theta: np.ndarray
    x: np.ndarray
    value: float
    rows: StageRows
    geometry: Geometry
    offsets: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    charts: np.ndarray = field(default_factory=lambda: np.zeros((0, 0, 3)))


@dataclass(frozen=True)
class Model:
    """The objective's quadratic model in the step, its own rows and its own unknowns.

    The step's unknowns are (φ, δx, e): the shape's step, the free x's and E unknowns of the
    objective's own (an energy's epigraph: one per maximum it bounds from above).

    Attributes:
        g_x: (X,) gradient in the free x; h_x: (X, X) scipy sparse Hessian (PSD).
        g_theta: (V,) gradient in θ (zeros where the objective depends on x alone).
        rows: (R, V + G + E) the objective's rows in (δθ, δx over all G, e), dense:
            ``rows @ (δθ, δx, e) + values ≤ 0``; values: (R,).
        g_extra: (E,) gradient in its own unknowns (their Hessian is zero, their bounds
            none).
    """

    g_x: np.ndarray
    h_x: object
    g_theta: np.ndarray
    rows: np.ndarray
    values: np.ndarray
    g_extra: np.ndarray = field(default_factory=lambda: np.zeros(0))
    geometry: bool = True
    """False where the objective's own rows take the geometric limits' place."""


class Objective(ABC):
    """What the loop minimises (see :mod:`hydrotraj.plan.objectives`).

    Attributes:
        free_ends: x at s = 0 and 1 is free (the motion may be under way there: its path
            then starts and ends with zero slope); else 0 (rest to rest at ṡ = 0).
        moving: (V_m,) indices of the unknowns of θ the loop moves.
    """

    free_ends: bool
    moving: np.ndarray
    enough: float = -math.inf
    """The loop ends where the value reaches this."""
    keeps_geometry: bool = True
    """False for an objective that brings a shape into the geometric limits (its steps may
    stay outside them while they come nearer)."""

    @abstractmethod
    def model(self, programme: Programme, iterate: Iterate) -> Model:
        """The objective's quadratic model at ``iterate``."""

    @abstractmethod
    def predicted(
        self,
        programme: Programme,
        iterate: Iterate,
        delta: np.ndarray,
        x: np.ndarray,
        extra: np.ndarray,
    ) -> float:
        """The value the model predicts after a step δθ (V,) to x (G,) with the objective's
        own unknowns at ``extra`` (E,)."""

    @abstractmethod
    def settle(
        self, programme: Programme, theta: np.ndarray, x: np.ndarray
    ) -> tuple[np.ndarray, float] | None:
        """(x, value) the objective takes at shape θ from the step's x (G,), meeting every
        row at the grid; None where there is none."""


@dataclass(frozen=True)
class Outcome:
    """Where the loop ended: the best iterate, its steps (taken and tried) and why it ended."""

    best: Iterate
    steps: int
    taken: int
    reason: str
    history: tuple[float, ...]


def improve(
    programme: Programme,
    objective: Objective,
    theta: np.ndarray,
    x: np.ndarray,
    value: float,
    settings: Settings | None = None,
    offsets: np.ndarray | None = None,
) -> Outcome:
    """The trust-region loop from a point that meets every limit (see the module
    docstring); ``offsets`` (L, 3): where the loose points are (at theirs by default)."""
    settings = settings or Settings()
    if offsets is None:
        offsets = np.zeros((len(programme.loose), 3))
    current = _iterate(programme, theta, x, value, offsets)
    if objective.keeps_geometry and current.geometry.worst > 1.0 - 0.5 * settings.margin:
        return Outcome(current, 0, 0, "the start leaves a geometric limit", (value,))
    radius, history, taken, reason = settings.radius, [value], 0, "the step limit"
    scale = programme.layout.scale()
    steps = 0
    while steps < settings.iterations:
        if current.value <= objective.enough:
            reason = "done"
            break
        steps += 1
        found = _step(programme, objective, current, radius, settings, scale)
        if found is None:
            radius *= 0.25
            if radius < settings.radius_min:
                reason = "no step the programme could solve"
                break
            continue
        delta, x_step, predicted, size, offsets = found
        gain_predicted = current.value - predicted
        candidate = _candidate(programme, objective, current, delta, x_step, offsets, settings)
        gain = -math.inf if candidate is None else current.value - candidate.value
        ratio = gain / gain_predicted if gain_predicted > 0 else -1.0
        if candidate is not None and gain > 1e-12 * abs(current.value):
            current, taken = candidate, taken + 1
            history.append(current.value)
        if ratio > 0.75 and size > 0.9 * radius:
            radius = min(2.0 * radius, settings.radius_max)
        elif ratio < 0.25:
            radius *= 0.25 if ratio < 0.0 else 0.5
        if radius < settings.radius_min:
            reason = "the trust region closed"
            break
        if 0 <= gain_predicted < 0.2 * settings.settled * abs(current.value) and ratio > 0:
            reason = "the predicted gain vanished"
            break
        if len(history) > settings.stall:
            recent = history[-settings.stall - 1] - history[-1]
            if recent < settings.settled * abs(current.value):
                reason = "the last steps gained little"
                break
    return Outcome(current, steps, taken, reason, tuple(history))


def _iterate(
    programme: Programme, theta: np.ndarray, x: np.ndarray, value: float, offsets: np.ndarray
) -> Iterate:
    charts = np.array([point.chart(theta[point.values]) for point in programme.loose]).reshape(
        len(programme.loose), programme.layout.n, 3
    )
    rows, geometry = programme.rows(theta, x), programme.geometry(theta)
    return Iterate(theta, x, value, rows, geometry, offsets, charts)


def _candidate(
    programme: Programme,
    objective: Objective,
    current: Iterate,
    delta: np.ndarray,
    x_step: np.ndarray,
    offsets: np.ndarray,
    settings: Settings,
) -> Iterate | None:
    """The step's shape settled by the objective, or None where it leaves a geometric limit
    or the objective finds no motion."""
    theta = current.theta + delta
    try:
        geometry = programme.geometry(theta, gradient=False)
        if objective.keeps_geometry and geometry.worst > 1.0 - 0.5 * settings.margin:
            return None
        settled = objective.settle(programme, theta, x_step)
        if settled is None:
            return None
        x, value = settled
        return _iterate(programme, theta, x, value, offsets)
    except ArithmeticError:
        return None
    except ValueError:  # a path the physics refuses (a linkage that does not close)
        return None


def _step(
    programme: Programme,
    objective: Objective,
    current: Iterate,
    radius: float,
    settings: Settings,
    scale: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, float, float, np.ndarray] | None:
    """(δθ (V,), x (G,), predicted value, the step's size, the loose points' offsets) of
    the step's programme, or None."""
    model = objective.model(programme, current)
    found = _solve_step(
        programme,
        current,
        model,
        objective.moving,
        objective.free_ends,
        radius,
        settings,
        scale,
        programme.loose,
    )
    if found is None:
        return None
    delta, x_new, size, extra, offsets = found
    predicted = objective.predicted(programme, current, delta, x_new, extra)
    return delta, x_new, predicted, size, offsets


def nearest_feasible(
    programme: Programme,
    theta: np.ndarray,
    x: np.ndarray,
    free_ends: bool,
    rows: np.ndarray,
    values: np.ndarray,
    settings: Settings,
) -> np.ndarray | None:
    """(G,) the profile nearest x (relative squared distance) that meets every row at shape
    θ exactly (they are linear in x there; the pumps' power by its tangent at x, an inner
    bound) and the extra rows ``rows`` (R, V + G) @ (0, δx) + ``values`` ≤ 0; None where
    the step's programme finds none within ``settings.speed_share`` of x."""
    import scipy.sparse as sparse

    G = len(x)
    free = np.arange(G) if free_ends else np.arange(1, G - 1)
    here = Iterate(theta, x, math.nan, programme.rows(theta, x, gradient=False), _no_geometry())
    weight = 1.0 / np.maximum(x[free], X_LOW) ** 2
    model = Model(
        np.zeros(len(free)), sparse.diags(weight, format="csc"), np.zeros(len(theta)), rows, values
    )
    found = _solve_step(
        programme, here, model, np.zeros(0, int), free_ends, 0.0, settings, np.ones(len(theta))
    )
    return None if found is None else found[1]


def _no_geometry() -> Geometry:
    return Geometry(np.zeros((0, 0)), None, ())


def _solve_step(
    programme: Programme,
    current: Iterate,
    model: Model,
    moving: np.ndarray,
    free_ends: bool,
    radius: float,
    settings: Settings,
    scale: np.ndarray,
    loose: tuple = (),
) -> tuple[np.ndarray, np.ndarray, float, np.ndarray, np.ndarray] | None:
    """(δθ (V,), x (G,), the step's size (rad or m), the objective's own unknowns (E,), the
    loose points' offsets (L, 3)) of the step's quadratic programme, or None.

    The step's unknowns: φ for the moving unknowns of θ (the loose points' joint values
    aside), ψ (3 per loose point) moving their offsets along their charts, then δx and the
    objective's own."""
    import scipy.sparse as sparse

    G = len(programme.grid)
    free_x = np.arange(G) if free_ends else np.arange(1, G - 1)
    x = current.x
    extra = len(model.g_extra)
    if loose:
        moving = np.setdiff1d(moving, np.concatenate([p.values for p in loose]))
    reduce = _Reduction(moving, scale, loose, current.charts)
    shape = reduce.width
    lower_dx = np.maximum(-settings.speed_share * x[free_x], X_LOW - x[free_x])
    upper_dx = settings.speed_share * x[free_x] + 1e-4
    lower = np.r_[np.full(shape, -radius), lower_dx, np.full(extra, -np.inf)]
    upper = np.r_[np.full(shape, radius), upper_dx, np.full(extra, np.inf)]
    rows = _linear_rows(programme, current, model, reduce, free_x, radius, settings)
    width = np.minimum(upper - lower, UNBOUNDED)
    keep = rows.values + settings.filter_share * rows.span(width) > -1e-9
    keep[rows.always] = True
    hessian = sparse.block_diag(
        [
            sparse.identity(shape) * settings.proximal,
            model.h_x,
            sparse.csc_matrix((extra, extra)),
        ],
        format="csc",
    )
    g = np.r_[reduce(model.g_theta[None, :])[0], model.g_x, model.g_extra]
    for _ in range(4):
        # Each row divided by its largest coefficient: the solver's tolerances are absolute,
        # and a row's gradient in θ can be large where its x's are small (near the ends).
        matrix = rows.matrix(keep)
        size = np.maximum(abs(matrix).max(axis=1).toarray().ravel(), 1e-12)
        matrix = sparse.diags(1.0 / size) @ matrix
        solved = solve_qp(hessian, g, matrix, -rows.values[keep] / size, lower, upper)
        if not solved.success:
            return None
        broken = (rows.times(solved.z) + rows.values > 1e-7) & ~keep
        if not broken.any():
            break
        keep |= broken
    z = solved.z
    delta = np.zeros(len(current.theta))
    delta[moving] = z[: len(moving)] * scale[moving]
    offsets = current.offsets.copy()
    for k, point in enumerate(loose):
        psi = z[len(moving) + 3 * k : len(moving) + 3 * k + 3]
        offsets[k] = onto_ball(current.offsets[k] + psi, point.within)
        here = current.theta[point.values]
        found = point.solve(offsets[k], here + current.charts[k] @ psi)
        if found is None:
            return None
        delta[point.values] = found - here
    x_new = x.copy()
    x_new[free_x] = np.maximum(x[free_x] + z[shape : shape + len(free_x)], 0.0)
    size = float(np.max(np.abs(z[:shape]), initial=0.0))
    return delta, x_new, size, z[shape + len(free_x) :], offsets


@dataclass(frozen=True, eq=False)
class _Reduction:
    """θ-gradients (R, V) as the step's (R, V_m + 3 L): the moving unknowns per unit of φ,
    each loose point's joint values through its chart."""

    moving: np.ndarray
    scale: np.ndarray
    loose: tuple
    charts: np.ndarray

    @property
    def width(self) -> int:
        return len(self.moving) + 3 * len(self.loose)

    def __call__(self, gradient: np.ndarray) -> np.ndarray:
        parts = [gradient[:, self.moving] * self.scale[self.moving]]
        parts += [gradient[:, p.values] @ c for p, c in zip(self.loose, self.charts, strict=True)]
        return np.hstack(parts)


UNBOUNDED = 1e6
"""The width a row filter gives an unknown without bounds (the objective's own)."""


@dataclass(frozen=True, eq=False)
class _Linear:
    """Linearised rows ``values + theta φ + (x part) δx ≤ 0`` of a step.

    Attributes:
        values: (R,); theta: (R, V_m) dense (zeros where a row's points do not reach);
        x_row, x_col, x_value: the entries of the x part and the objective's own unknowns
            (columns after φ; a limit's row touches at most two x).
        width: the step's unknowns; always: (R,) rows never left out (the objective's).
    """

    values: np.ndarray
    theta: np.ndarray
    x_row: np.ndarray
    x_col: np.ndarray
    x_value: np.ndarray
    width: int
    always: np.ndarray

    def span(self, width: np.ndarray) -> np.ndarray:
        """(R,) the most each row can change over a box of ``width`` (Z,) (φ first)."""
        moving = self.theta.shape[1]
        change = np.abs(self.theta) @ width[:moving]
        np.add.at(change, self.x_row, np.abs(self.x_value) * width[moving + self.x_col])
        return change

    def times(self, z: np.ndarray) -> np.ndarray:
        """(R,) the rows' change for a step z (Z,)."""
        moving = self.theta.shape[1]
        change = self.theta @ z[:moving]
        np.add.at(change, self.x_row, self.x_value * z[moving + self.x_col])
        return change

    def matrix(self, keep: np.ndarray):
        """The kept rows as a scipy sparse matrix (K, Z)."""
        import scipy.sparse as sparse

        index = np.full(len(self.values), -1)
        index[keep] = np.arange(int(keep.sum()))
        moving = self.theta.shape[1]
        r, c = np.nonzero(self.theta[keep])
        mine = keep[self.x_row]
        rows = np.concatenate([r, index[self.x_row[mine]]])
        cols = np.concatenate([c, moving + self.x_col[mine]])
        data = np.concatenate([self.theta[keep][r, c], self.x_value[mine]])
        shape = (int(keep.sum()), self.width)
        return sparse.csc_matrix((data, (rows, cols)), shape=shape)


def _linear_rows(
    programme: Programme,
    current: Iterate,
    model: Model,
    reduce: _Reduction,
    free_x: np.ndarray,
    radius: float,
    settings: Settings,
) -> _Linear:
    """Every linearised row of the step (φ, δx): the stage rows, the speed bounds, the
    geometric ratios (those the trust region can bring near their bound), the objective's
    own."""
    rows, x = current.rows, current.x
    G = len(x)
    column = np.full(G, -1)
    column[free_x] = np.arange(len(free_x))
    values, thetas, x_rows, x_cols, x_values = [], [], [], [], []
    count = 0

    def add(value, theta, entries=()) -> None:
        nonlocal count
        values.append(value)
        thetas.append(theta)
        for row, point, coefficient in entries:
            col = column[point]
            ok = col >= 0
            x_rows.append(count + row[ok])
            x_cols.append(col[ok])
            x_values.append(coefficient[ok])
        count += len(value)

    # Stage rows: a (x_{i+1} − x_i)/(2Δ) + b x_i + c.
    stage, row = np.nonzero(np.hypot(rows.a, rows.b) > 0.0)
    two_span = 2.0 * programme.spans[stage]
    a, b = rows.a[stage, row], rows.b[stage, row]
    index = np.arange(len(stage))
    add(
        rows.value[stage, row],
        reduce(rows.gradient[stage, row]),
        ((index, stage, -a / two_span + b), (index, stage + 1, a / two_span)),
    )
    # Speed bounds: x_i / x_max,i − 1.
    add(
        rows.speed[free_x] * x[free_x] - 1.0,
        reduce(x[free_x, None] * rows.speed_gradient[free_x]),
        ((np.arange(len(free_x)), free_x, rows.speed[free_x]),),
    )
    # Geometric ratios on the sub-grid, kept a margin below 1.
    geometry = current.geometry
    if model.geometry and geometry.gradient is not None and geometry.ratio.size:
        ratio = geometry.ratio.ravel()
        gradient = reduce(geometry.gradient.reshape(len(ratio), -1))
        near = ratio + 2.0 * radius * np.abs(gradient).sum(axis=1) > 1.0 - settings.margin
        add(ratio[near] - (1.0 - settings.margin), gradient[near])
    # Each loose point's offset within its distance (a polytope around the ball).
    for k, point in enumerate(reduce.loose):
        theta = np.zeros((len(DIRECTIONS), reduce.width))
        start = len(reduce.moving) + 3 * k
        theta[:, start : start + 3] = DIRECTIONS
        add(DIRECTIONS @ current.offsets[k] - point.within, theta)
    # The objective's own rows (the energy's duration and epigraph), never left out.
    first = count
    if len(model.values):
        theta_size = len(current.theta)
        mine = model.rows[:, theta_size : theta_size + G]
        own = model.rows[:, theta_size + G :]
        r, point = np.nonzero(mine)
        x_entries = (r, point, mine[r, point])
        add(model.values, reduce(model.rows[:, : len(current.theta)]), (x_entries,))
        r, k = np.nonzero(own)
        x_rows.append(first + r)
        x_cols.append(len(free_x) + k)
        x_values.append(own[r, k])
    always = np.zeros(count, bool)
    always[first:] = True
    return _Linear(
        np.concatenate(values),
        np.vstack(thetas),
        np.concatenate(x_rows) if x_rows else np.zeros(0, int),
        np.concatenate(x_cols) if x_cols else np.zeros(0, int),
        np.concatenate(x_values) if x_values else np.zeros(0),
        reduce.width + len(free_x) + len(model.g_extra),
        always,
    )
