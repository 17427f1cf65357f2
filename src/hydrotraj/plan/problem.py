"""The plan as one nonlinear programme: the path's shape and its timing together.

Unknowns z = (θ, x): the shape θ of the free path (:mod:`hydrotraj.plan.shape`) and the
squared path speed x = ṡ² at the G points of a grid in s, 0 at both ends (rest to rest), in
the solver's time unit ``unit_s``. On stage i the path acceleration is u_i =
(x_{i+1} − x_i)/(2 Δ_i), TOPP-RA's discretisation; the duration is Σ 2 Δ_i/(√x_i + √x_{i+1}).

Every limit kind constrains the motion through what it already gives the time-optimal solver
(:mod:`hydrotraj.limits.path`): its rows a(θ) u + b(θ) x + c(θ) ≤ 0 at both ends of every
stage, its bound x ≤ x_max(θ), and the linearised ones (the pumps' power) linearised at the
current x itself, where the tangent is exact in value and in slope. The geometric kinds (a
stroke, a joint range), which no speed changes, bound the path itself: their ratio ≤ 1 at
every grid point. So the planner honours every kind, one added later too, with no code of
its own per kind.

Derivatives: in x exactly (the rows are linear in (u, x)); in θ by forward differences, all
unknowns of one kind (a value, a slope or a curvature of one joint) at every other knot moved
at once, since a knot's unknowns move the path only on the two intervals beside it; the
perturbed paths are evaluated in one batched pass of the path dynamics.

Shapes: grid (G,); rows (G, m); constraints (C,); Jacobian entries (E,).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hydrotraj import limits
from hydrotraj.limits.path import AlongPath, Rows
from hydrotraj.motion.trajectory import Trajectory
from hydrotraj.optimal.rows import limit_rows
from hydrotraj.physics.phase import path_dynamics
from hydrotraj.physics.state import demand_along
from hydrotraj.plan.shape import ShapeLayout
from hydrotraj.plant.params import Params
from hydrotraj.plant.plant import Plant

X_CAP = 1e4
"""The largest ṡ² (solver units) a speed bound is written with: beyond any motion."""
X_LOW = 1e-6
"""The least ṡ² (solver units) inside the path: the motion never stops between its ends."""
STEP = 1e-7
"""Relative step of the forward differences in θ."""


@dataclass(frozen=True, eq=False)
class Evaluated:
    """The limits at the grid for B shapes, the first one the point itself.

    Attributes:
        a, b, c: (B, G, m) the rows, aligned to the problem's labels; x_max: (B, G) the speed
            bounds; geometric: (B, G, L) the geometric kinds' ratios.
    """

    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    x_max: np.ndarray
    geometric: np.ndarray


class PlanProblem:
    """The programme for one plant, parameters and layout (see the module docstring).

    Attributes:
        grid: (G,) values of s: every knot interval in ``sub`` equal steps.
        labels: (m,) whose each row is; scale: (m,) its largest |(a, b)| at the start.
        geometric_names: (L,) (kind, component) of the geometric ratios.
        rows, cols: (E,) the Jacobian's structural nonzeros, column-major.
    """

    def __init__(
        self,
        plant: Plant,
        params: Params,
        layout: ShapeLayout,
        unit_s: float,
        theta0: np.ndarray,
        sub: int = 6,
    ) -> None:
        self.plant, self.params, self.layout, self.unit_s = plant, params, layout, unit_s
        knots = layout.knots
        pieces = [a + (b - a) * np.arange(sub) / sub for a, b in zip(knots[:-1], knots[1:], strict=True)]
        self.grid = np.concatenate([*pieces, [1.0]])
        self.sub = sub
        self.delta = np.diff(self.grid)
        rows, _, geometric, names = self._batch([theta0], np.ones(len(self.grid)))
        self.labels = rows.labels
        self.geometric_names = names
        norm = np.max(np.hypot(rows.a, rows.b), axis=0)
        self.scale = np.where(norm > 0, norm, 1.0)
        self.theta_size = layout.size
        self.size = layout.size + len(self.grid) - 2
        self._groups()
        self._pattern(geometric.shape[1])

    # --- the unknowns ----------------------------------------------------------------------

    def split(self, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """z -> θ (V,), x (G,) with the ends at rest."""
        x = np.zeros(len(self.grid))
        x[1:-1] = z[self.theta_size :]
        return z[: self.theta_size], x

    def join(self, theta: np.ndarray, x: np.ndarray) -> np.ndarray:
        return np.concatenate([theta, x[1:-1]])

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """(lower, upper) (Z,) of the unknowns: θ free, X_LOW ≤ x ≤ X_CAP."""
        lower = np.r_[np.full(self.theta_size, -np.inf), np.full(len(self.grid) - 2, X_LOW)]
        upper = np.r_[np.full(self.theta_size, np.inf), np.full(len(self.grid) - 2, X_CAP)]
        return lower, upper

    # --- evaluation ------------------------------------------------------------------------

    def _batch(
        self, thetas: list[np.ndarray], x: np.ndarray
    ) -> tuple[Rows, np.ndarray, np.ndarray, tuple[tuple[str, str], ...]]:
        """Rows (B·G, m), speed bounds (B, G), geometric ratios (B·G, L) and their names for B
        shapes at the grid, in one batched pass."""
        count = len(thetas)
        s = np.tile(self.grid, count)
        parts = [self.layout.evaluate(theta, self.grid) for theta in thetas]
        q, dq, ddq = (np.vstack([p[k] for p in parts]) for k in range(3))
        t = np.arange(len(s), dtype=float)
        plant, params = self.plant, self.params
        pd = path_dynamics(plant, params, s, q, dq, ddq, t=t)
        along = AlongPath(plant, params, self.unit_s, pd)
        rows = limit_rows(along)
        if limits.linearised(plant, params):
            at = np.tile(np.maximum(x, X_LOW), count)
            rows = rows + limit_rows(AlongPath(plant, params, self.unit_s, pd, at))
        x_max = np.minimum(limits.speed_limit(along), X_CAP).reshape(count, -1)
        state = demand_along(plant, params, Trajectory.from_arrays(t, q, dq, ddq))
        found = [
            limit
            for kind in limits.LIMIT_KINDS
            if kind.geometric
            for limit in kind.collect(plant, state)
        ]
        names = tuple((limit.kind, limit.component) for limit in found)
        ratios = np.array([lim.ratio for lim in found]).reshape(len(found), -1).T
        return rows, x_max, np.nan_to_num(ratios, nan=10.0, posinf=10.0), names

    def evaluate(self, thetas: list[np.ndarray], x: np.ndarray) -> Evaluated:
        rows, x_max, geometric, names = self._batch(thetas, x)
        if names != self.geometric_names:
            raise RuntimeError(f"the geometric limits changed: {names}")
        index = {label: k for k, label in enumerate(rows.labels)}
        take = np.array([index.get(label, -1) for label in self.labels])
        shape = (len(thetas), len(self.grid), len(self.labels))

        def aligned(values: np.ndarray, missing: float) -> np.ndarray:
            out = np.where(take >= 0, values[:, np.maximum(take, 0)], missing)
            return out.reshape(shape)

        return Evaluated(
            aligned(rows.a, 0.0),
            aligned(rows.b, 0.0),
            aligned(rows.c, -1.0),  # a row this shape does not have binds nothing
            x_max,
            geometric.reshape(len(thetas), len(self.grid), -1),
        )

    def objective(self, z: np.ndarray) -> float:
        """The duration (solver units)."""
        _, x = self.split(z)
        speed = np.sqrt(x)
        return float(np.sum(2 * self.delta / (speed[:-1] + speed[1:])))

    def objective_gradient(self, z: np.ndarray) -> np.ndarray:
        _, x = self.split(z)
        speed = np.sqrt(x)
        per_stage = -2 * self.delta / (speed[:-1] + speed[1:]) ** 2
        d_speed = np.zeros(len(x))
        d_speed[:-1] += per_stage
        d_speed[1:] += per_stage
        grad = np.zeros(self.size)
        grad[self.theta_size :] = d_speed[1:-1] / (2 * speed[1:-1])
        return grad

    def constraints(self, z: np.ndarray) -> np.ndarray:
        """(C,) every constraint, each ≤ 0 when met (see :meth:`_pattern` for the order)."""
        theta, x = self.split(z)
        ev = self.evaluate([theta], x)
        return self._values(ev, 0, x)

    def _values(self, ev: Evaluated, k: int, x: np.ndarray) -> np.ndarray:
        a, b, c = ev.a[k], ev.b[k], ev.c[k]
        u = np.diff(x) / (2 * self.delta)
        start = (a[:-1] * u[:, None] + b[:-1] * x[:-1, None] + c[:-1]) / self.scale
        end = (a[1:] * u[:, None] + b[1:] * x[1:, None] + c[1:]) / self.scale
        speed = x[1:-1] - ev.x_max[k, 1:-1]
        values = np.concatenate(
            [start.ravel(), end.ravel(), speed, (ev.geometric[k] - 1.0).ravel()]
        )
        # Far inside a limit nothing binds; a row that switches off (a pump that delivers no
        # flow has no power row) must not leave a jump for the derivatives.
        return np.maximum(values, -1.0)

    # --- derivatives -----------------------------------------------------------------------

    def _groups(self) -> None:
        """Unknowns moved together in a forward difference: one (value/slope/curvature,
        joint) at every other knot; ``owner[p]`` (G,) the knot of parity p that moves each
        grid point (−1: none)."""
        knot, kind = self.layout.knot_of()
        self.unknown_knot, self.unknown_kind = knot, kind
        kinds = 3 * self.layout.n
        self.unknown_at = np.full((len(self.layout.knots), kinds), -1)
        self.unknown_at[knot, kind] = np.arange(len(knot))
        interval = np.minimum(np.arange(len(self.grid)) // self.sub, len(self.layout.knots) - 2)
        on_knot = (np.arange(len(self.grid)) % self.sub == 0) | (np.arange(len(self.grid)) == len(self.grid) - 1)
        at_knot = np.where(np.arange(len(self.grid)) == len(self.grid) - 1, len(self.layout.knots) - 1, interval)
        self.owner = np.full((2, len(self.grid)), -1)
        for parity in (0, 1):
            left = np.where(interval % 2 == parity, interval, interval + 1)
            self.owner[parity] = np.where(on_knot, np.where(at_knot % 2 == parity, at_knot, -1), left)
        self.groups = [(parity, kj) for parity in (0, 1) for kj in range(kinds)]

    def _group_columns(self) -> np.ndarray:
        """(Γ, G) the unknown each group moves at each grid point (−1: none)."""
        cols = np.full((len(self.groups), len(self.grid)), -1)
        for g, (parity, kj) in enumerate(self.groups):
            owner = self.owner[parity]
            valid = owner >= 0
            cols[g, valid] = self.unknown_at[owner[valid], kj]
        return cols

    def _pattern(self, geometric: int) -> None:
        """The Jacobian's structural nonzeros. Constraints, in order: stage starts (G−1, m),
        stage ends (G−1, m), speed bounds (G−2,), geometric ratios (G, L). Each depends on
        the unknowns moving one grid point (its source) and on one or two x."""
        G, m, V = len(self.grid), len(self.labels), self.theta_size
        self.columns = self._group_columns()
        source = np.concatenate(
            [
                np.repeat(np.arange(G - 1), m),
                np.repeat(np.arange(1, G), m),
                np.arange(1, G - 1),
                np.repeat(np.arange(G), geometric),
            ]
        )
        self.count = len(source)
        self.source = source
        rows, cols, what = [], [], []
        for g in range(len(self.groups)):
            col = self.columns[g, source]
            keep = np.flatnonzero(col >= 0)
            rows.append(keep)
            cols.append(col[keep])
            what.append(np.stack([np.full(len(keep), g), keep], axis=1))
        n_stage = (G - 1) * m
        stage = np.repeat(np.arange(G - 1), m)
        x_rows, x_cols = [], []
        for offset in (0, n_stage):
            for shift in (0, 1):
                index = stage + shift
                keep = (index >= 1) & (index <= G - 2)
                x_rows.append(offset + np.flatnonzero(keep))
                x_cols.append(V + index[keep] - 1)
        speed_rows = 2 * n_stage + np.arange(G - 2)
        x_rows.append(speed_rows)
        x_cols.append(V + np.arange(G - 2))
        self.theta_entries = np.concatenate(what)
        all_rows = np.concatenate([*rows, *x_rows])
        all_cols = np.concatenate([*cols, *x_cols])
        order = np.lexsort((all_rows, all_cols))
        self.rows, self.cols = all_rows[order], all_cols[order]
        self.order = order
        self.theta_count = len(self.theta_entries)

    def jacobian(self, z: np.ndarray) -> np.ndarray:
        """(E,) the Jacobian's values at the structural nonzeros (column-major)."""
        theta, x = self.split(z)
        steps = STEP * np.maximum(1.0, np.abs(theta))
        moved = []
        for parity, kj in self.groups:
            unknowns = self.unknown_at[:, kj]
            unknowns = unknowns[(unknowns >= 0) & (np.arange(len(unknowns)) % 2 == parity)]
            shifted = theta.copy()
            shifted[unknowns] += steps[unknowns]
            moved.append(shifted)
        ev = self.evaluate([theta, *moved], x)
        base = self._values(ev, 0, x)
        theta_values = np.empty(self.theta_count)
        for g in range(len(self.groups)):
            mine = self.theta_entries[:, 0] == g
            constraint = self.theta_entries[mine, 1]
            delta = self._values(ev, g + 1, x)[constraint] - base[constraint]
            unknown = self.columns[g, self.source[constraint]]
            theta_values[mine] = delta / steps[unknown]
        x_values = self._x_values(ev, x)
        return np.concatenate([theta_values, x_values])[self.order]

    def _x_values(self, ev: Evaluated, x: np.ndarray) -> np.ndarray:
        """The x-derivatives in the pattern's x order (see :meth:`_pattern`)."""
        G, m = len(self.grid), len(self.labels)
        a, b = ev.a[0] / self.scale, ev.b[0] / self.scale
        two_delta = (2 * self.delta)[:, None]
        parts = []
        # stage starts: ∂/∂x_i = −a_i/(2Δ) + b_i, ∂/∂x_{i+1} = a_i/(2Δ)
        # stage ends:   ∂/∂x_i = −a_{i+1}/(2Δ), ∂/∂x_{i+1} = a_{i+1}/(2Δ) + b_{i+1}
        blocks = (
            (-a[:-1] / two_delta + b[:-1], a[:-1] / two_delta),
            (-a[1:] / two_delta, a[1:] / two_delta + b[1:]),
        )
        stage = np.repeat(np.arange(G - 1), m)
        for first, second in blocks:
            for shift, values in ((0, first), (1, second)):
                index = stage + shift
                keep = (index >= 1) & (index <= G - 2)
                parts.append(values.ravel()[keep])
        parts.append(np.ones(G - 2))
        return np.concatenate(parts)
