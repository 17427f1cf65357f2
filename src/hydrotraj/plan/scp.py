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
from dataclasses import dataclass

import numpy as np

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
    and the constraints there (their gradients)."""

    theta: np.ndarray
    x: np.ndarray
    value: float
    rows: StageRows
    geometry: Geometry


@dataclass(frozen=True)
class Model:
    """The objective's quadratic model in the step's x and φ, and its own extra rows.

    Attributes:
        g_x: (X,) gradient in the free x; h_x: (X, X) scipy sparse Hessian (PSD).
        g_theta: (V,) gradient in θ (zeros where the objective depends on x alone).
        rows: (R, V + G) extra linearised rows in (δθ, δx) (dense), ``rows @ δ + values ≤ 0``;
            values: (R,).
    """

    g_x: np.ndarray
    h_x: object
    g_theta: np.ndarray
    rows: np.ndarray
    values: np.ndarray


class Objective(ABC):
    """What the loop minimises (see :mod:`hydrotraj.plan.objectives`).

    Attributes:
        free_ends: x at s = 0 and 1 is free (the motion may be under way there: its path
            then starts and ends with zero slope); else 0 (rest to rest at ṡ = 0).
        moving: (V_m,) indices of the unknowns of θ the loop moves.
    """

    free_ends: bool
    moving: np.ndarray

    @abstractmethod
    def model(self, programme: Programme, iterate: Iterate) -> Model:
        """The objective's quadratic model at ``iterate``."""

    @abstractmethod
    def predicted(
        self, programme: Programme, iterate: Iterate, delta: np.ndarray, x: np.ndarray
    ) -> float:
        """The value the model predicts after a step δθ (V,) to x (G,)."""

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
) -> Outcome:
    """The trust-region loop from a point that meets every limit (see the module
    docstring)."""
    settings = settings or Settings()
    current = _iterate(programme, theta, x, value)
    if current.geometry.worst > 1.0 - 0.5 * settings.margin:
        return Outcome(current, 0, 0, "the start leaves a geometric limit", (value,))
    radius, history, taken, reason = settings.radius, [value], 0, "the step limit"
    scale = programme.layout.scale()
    steps = 0
    while steps < settings.iterations:
        steps += 1
        found = _step(programme, objective, current, radius, settings, scale)
        if found is None:
            radius *= 0.25
            if radius < settings.radius_min:
                reason = "no step the programme could solve"
                break
            continue
        delta, x_step, predicted, size = found
        gain_predicted = current.value - predicted
        candidate = _candidate(programme, objective, current, delta, x_step, settings)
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


def _iterate(programme: Programme, theta: np.ndarray, x: np.ndarray, value: float) -> Iterate:
    return Iterate(theta, x, value, programme.rows(theta, x), programme.geometry(theta))


def _candidate(
    programme: Programme,
    objective: Objective,
    current: Iterate,
    delta: np.ndarray,
    x_step: np.ndarray,
    settings: Settings,
) -> Iterate | None:
    """The step's shape settled by the objective, or None where it leaves a geometric limit
    or the objective finds no motion."""
    theta = current.theta + delta
    try:
        geometry = programme.geometry(theta, gradient=False)
        if geometry.worst > 1.0 - 0.5 * settings.margin:
            return None
        settled = objective.settle(programme, theta, x_step)
        if settled is None:
            return None
        x, value = settled
        return Iterate(theta, x, value, programme.rows(theta, x), programme.geometry(theta))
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
) -> tuple[np.ndarray, np.ndarray, float, float] | None:
    """(δθ (V,), x (G,), predicted value, |φ|∞) of the step's programme, or None."""
    import scipy.sparse as sparse

    moving = objective.moving
    G = len(programme.grid)
    free_x = np.arange(G) if objective.free_ends else np.arange(1, G - 1)
    x = current.x
    model = objective.model(programme, current)
    lower_dx = np.maximum(-settings.speed_share * x[free_x], X_LOW - x[free_x])
    upper_dx = settings.speed_share * x[free_x] + 1e-4
    lower = np.r_[np.full(len(moving), -radius), lower_dx]
    upper = np.r_[np.full(len(moving), radius), upper_dx]
    values, matrix = _linear_rows(programme, current, model, moving, free_x, scale, settings)
    span = np.abs(matrix) @ (upper - lower)
    keep = values + settings.filter_share * span > -1e-9
    hessian = sparse.block_diag(
        [sparse.identity(len(moving)) * settings.proximal, model.h_x], format="csc"
    )
    g = np.r_[model.g_theta[moving] * scale[moving], model.g_x]
    matrix = sparse.csr_matrix(matrix)
    for _ in range(4):
        solved = solve_qp(hessian, g, matrix[keep], -values[keep], lower, upper)
        if not solved.success:
            return None
        broken = (matrix @ solved.z + values > 1e-7) & ~keep
        if not broken.any():
            break
        keep |= broken
    z = solved.z
    delta = np.zeros(len(current.theta))
    delta[moving] = z[: len(moving)] * scale[moving]
    x_new = x.copy()
    x_new[free_x] = np.maximum(x[free_x] + z[len(moving) :], 0.0)
    predicted = objective.predicted(programme, current, delta, x_new)
    return delta, x_new, predicted, float(np.max(np.abs(z[: len(moving)]), initial=0.0))


def _linear_rows(
    programme: Programme,
    current: Iterate,
    model: Model,
    moving: np.ndarray,
    free_x: np.ndarray,
    scale: np.ndarray,
    settings: Settings,
) -> tuple[np.ndarray, np.ndarray]:
    """(R,) values and (R, V_m + X) dense coefficients of every linearised row in the step
    (φ, δx): the stage rows, the speed bounds, the geometric ratios, the objective's own."""
    rows, x = current.rows, current.x
    G = len(x)
    column = np.full(G, -1)
    column[free_x] = len(moving) + np.arange(len(free_x))
    width = len(moving) + len(free_x)
    per_unit = scale[moving]  # ∂θ/∂φ
    blocks, values = [], []
    # Stage rows: a (x_{i+1} − x_i)/(2Δ) + b x_i + c.
    live = np.hypot(rows.a, rows.b) > 0.0
    stage, row = np.nonzero(live)
    two_span = 2.0 * programme.spans[stage]
    a, b = rows.a[stage, row], rows.b[stage, row]
    block = np.zeros((len(stage), width))
    block[:, : len(moving)] = rows.gradient[stage, row][:, moving] * per_unit
    for point, coefficient in ((stage, -a / two_span + b), (stage + 1, a / two_span)):
        col = column[point]
        ok = col >= 0
        block[np.flatnonzero(ok), col[ok]] += coefficient[ok]
    blocks.append(block)
    values.append(rows.value[stage, row])
    # Speed bounds: x_i / x_max,i − 1.
    points = free_x
    block = np.zeros((len(points), width))
    block[:, : len(moving)] = x[points, None] * rows.speed_gradient[points][:, moving] * per_unit
    block[np.arange(len(points)), column[points]] = rows.speed[points]
    blocks.append(block)
    values.append(rows.speed[points] * x[points] - 1.0)
    # Geometric ratios on the sub-grid, kept a margin below 1.
    geometry = current.geometry
    if geometry.gradient is not None and geometry.ratio.size:
        ratio = geometry.ratio.ravel()
        gradient = geometry.gradient.reshape(len(ratio), -1)[:, moving] * per_unit
        near = ratio + np.abs(gradient).sum(axis=1) * settings.radius_max > 1.0 - settings.margin
        block = np.zeros((int(near.sum()), width))
        block[:, : len(moving)] = gradient[near]
        blocks.append(block)
        values.append(ratio[near] - (1.0 - settings.margin))
    # The objective's own rows (the energy's duration).
    if len(model.values):
        block = np.zeros((len(model.values), width))
        block[:, : len(moving)] = model.rows[:, moving] * per_unit
        x_part = model.rows[:, len(current.theta) :]
        ok = column >= 0
        block[:, column[ok]] += x_part[:, ok]
        blocks.append(block)
        values.append(model.values)
    return np.concatenate(values), np.vstack(blocks)
