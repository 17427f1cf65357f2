"""The plan's constraints at one shape: the time-optimal solver's own rows, and the geometry.

For a shape θ (:mod:`hydrotraj.plan.shape`) and squared path speeds x = ṡ² at the G points of
a grid in s (solver units, as :mod:`hydrotraj.limits.path`), the motion must meet

- **the stage rows**: every limit kind's constraints (:func:`~hydrotraj.optimal.rows.limit_rows`:
  the drive bands, the kinds' further rows, the pumps' power linearised at x itself, where
  its tangent is exact), written exactly as the time-optimal solver is given them
  (:mod:`hydrotraj.optimal.rows`: at both ends of every stage, the speed bound at each
  stage's midpoint, the margin near the rest-to-rest ends, unit normals). On stage i the
  path acceleration is u_i = (x_{i+1} − x_i)/(2 Δ_i) and each row reads a u_i + b x_i + c ≤ 0.
  For a fixed θ these are TOPP-RA's discretised problem, so the time-optimal solver's profile on
  the same grid is its optimum;
- **the speed bounds** x_i ≤ x_max,i(θ) of the kinds (pump flows, joint speeds), written
  x_i / x_max,i ≤ 1 so that they stay smooth where a bound is infinite;
- **the geometric kinds** (strokes, length tables, joint ranges, obstacles: any kind the
  verdict calls geometric), their ratios ≤ 1 at the points of a sub-grid finer than the
  grid, since no speed changes them.

Every kind, one added later too, is honoured with no code of its own here.

Derivatives in θ: each row at a point depends on the path's local state there (q, q', q'')
only, and that state is affine in θ (:meth:`~hydrotraj.plan.shape.ShapeLayout.basis`). So
the rows are differentiated by forward differences in the 3 n local components, all points
at once (one batched pass of the path dynamics over 3 n + 1 copies of the grid), and chained
with the basis; the geometric ratios likewise in the n joint positions. In (u, x) the rows
are linear.

Shapes: grid (G,); stages S = G − 1; rows (S, M); gradients (S, M, V); sub-grid (P,);
geometric ratios (P, L), their gradients (P, L, V).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hydrotraj import limits
from hydrotraj.limits.path import AlongPath
from hydrotraj.motion.trajectory import Trajectory
from hydrotraj.optimal.rows import limit_rows, midpoint_rows, stage_rows, tightened
from hydrotraj.optimal.solve import END_MARGIN, END_ZONE
from hydrotraj.physics.phase import PathDynamics, path_dynamics, path_motion
from hydrotraj.physics.state import demand_along
from hydrotraj.plan.shape import ShapeLayout
from hydrotraj.plant.params import Params
from hydrotraj.plant.plant import Plant

STEP = 1e-6
"""Forward-difference step in the local path state (rad or m, per unit s or s²)."""
BROKEN = 10.0
"""The ratio a geometric limit is given where it is undefined (a NaN: a linkage that does not
close): far beyond 1, so the planner keeps away."""


@dataclass(frozen=True, eq=False)
class StageRows:
    """The rows of every stage at one (θ, x), with their gradients in θ.

    Attributes:
        a, b, c: (S, M) a u_i + b x_i + c ≤ 0 on stage i, unit normals |(a, b)| = 1 but the
            last (the midpoint speed bound, divided by that bound); rows a kind switches off
            there have a = b = 0, c = −1.
        value: (S, M) their values at the (u, x) they were linearised at.
        gradient: (S, M, V) ∂value/∂θ there.
        speed: (G,) 1/x_max (solver units); speed_gradient (G, V) its gradient in θ.
        labels: (M,) whose each row is.
        batch: the path dynamics of the shapes the gradients were taken from, one copy of
            the grid after another: θ itself first, then each local component moved by
            :data:`STEP` (kind-major: q, q', q'' of joint 0, 1, …).
    """

    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    value: np.ndarray
    gradient: np.ndarray
    speed: np.ndarray
    speed_gradient: np.ndarray
    labels: tuple[str, ...]
    batch: PathDynamics


@dataclass(frozen=True, eq=False)
class Geometry:
    """The geometric limits' ratios on the sub-grid of one θ.

    Attributes:
        ratio: (P, L) ratios (≤ 1 holds); gradient: (P, L, V) in θ, or None.
        names: (L,) (kind, component) of each column.
    """

    ratio: np.ndarray
    gradient: np.ndarray | None
    names: tuple[tuple[str, str], ...]

    @property
    def worst(self) -> float:
        return float(np.max(self.ratio)) if self.ratio.size else 0.0


class Programme:
    """The plan's constraints for one plant, parameters, shape layout and grid.

    Attributes:
        grid: (G,) values of s, from 0 to 1; spans: (S,) its steps; mids: (S,) midpoints.
        sub: (P,) the geometric limits' points.
        loose: the via points the plan may pass near
            (:class:`~hydrotraj.plan.points.LoosePoint`), whose joint values are in θ.
        margin: (G,) the share of its rest margin each point's rows keep: the solver's near
            the rest-to-rest ends (unless ``end_margin`` is False), at least ``margin``.
    """

    def __init__(
        self,
        plant: Plant,
        params: Params,
        layout: ShapeLayout,
        unit_s: float,
        grid: np.ndarray,
        sub: np.ndarray,
        end_margin: bool = True,
        margin: float = 0.0,
        loose: tuple = (),
    ) -> None:
        self.plant, self.params, self.layout, self.unit_s = plant, params, layout, unit_s
        self.loose = loose
        self.grid = np.asarray(grid, dtype=float)
        self.spans = np.diff(self.grid)
        self.mids = 0.5 * (self.grid[:-1] + self.grid[1:])
        self.sub = np.asarray(sub, dtype=float)
        self.basis = layout.basis(self.grid)
        self.mid_basis = layout.basis(self.mids)
        self.sub_basis = layout.basis(self.sub)
        self._components = self.basis.components()
        self._mid_components = self.mid_basis.components()
        near_end = (self.grid <= END_ZONE) | (self.grid >= 1.0 - END_ZONE)
        self.margin = np.maximum(np.where(near_end & end_margin, END_MARGIN, 0.0), margin)

    @property
    def stages(self) -> int:
        return len(self.spans)

    # --- the stage rows --------------------------------------------------------------------

    def _dynamics(self, state: np.ndarray, copies: int) -> PathDynamics:
        """The path dynamics of (3, copies·G, n) local states, each copy the whole grid."""
        s = np.tile(self.grid, copies)
        # The copies follow each other: instants increasing so that a linkage error names
        # a sample, not a time.
        t = np.arange(len(s), dtype=float)
        return path_dynamics(self.plant, self.params, s, state[0], state[1], state[2], t=t)

    def _rows(
        self, pd: PathDynamics, mid_state: np.ndarray, x: np.ndarray, copies: int
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, tuple[str, ...]]:
        """(copies, S, M) a, b, c and (copies, G) 1/x_max of ``copies`` shapes at once."""
        plant, params, unit = self.plant, self.params, self.unit_s
        G = len(self.grid)
        along = AlongPath(plant, params, unit, pd)
        rows = limit_rows(along)
        if limits.linearised(plant, params):
            at = np.tile(x, copies)
            rows = rows + limit_rows(AlongPath(plant, params, unit, pd, at))
        x_all = limits.speed_limit(along).reshape(copies, G)
        s_mid = np.tile(self.mids, copies)
        motion = path_motion(plant, params, s_mid, mid_state[0], mid_state[1])
        x_mid = limits.speed_limit(AlongPath(plant, params, unit, motion)).reshape(copies, -1)
        parts = []
        for k in range(copies):
            own = tightened(rows.take(np.arange(k * G, (k + 1) * G)), self.margin)
            staged = stage_rows(own, own, self.spans)
            parts.append((staged.a[:-1], staged.b[:-1], staged.c[:-1]))
        a, b, c = (np.stack([p[i] for p in parts]) for i in range(3))
        # The speed bound at each stage's midpoint (:func:`midpoint_rows`), x + Δ u ≤ x_mid,
        # divided by x_mid: the same row, but smooth in θ where x_mid is huge or infinite
        # (a flow that vanishes at a rest-to-rest end).
        # The margin holds these below their bounds too (a stage's share: its first point's).
        keep = 1.0 - self.margin[:-1]
        inverse = 1.0 / x_mid
        a = np.concatenate([a, (self.spans * inverse)[:, :, None]], axis=2)
        b = np.concatenate([b, inverse[:, :, None]], axis=2)
        c = np.concatenate(
            [c, np.broadcast_to(-keep[None, :, None], (copies, len(keep), 1))], axis=2
        )
        labels = (
            stage_rows(own, own, self.spans).labels + midpoint_rows(self.spans, x_mid[0]).labels
        )
        return a, b, c, 1.0 / (x_all * (1.0 - self.margin)), labels

    def rows(self, theta: np.ndarray, x: np.ndarray, gradient: bool = True) -> StageRows:
        """The stage rows at θ (V,) and x (G,) with their gradients in θ (see the module
        docstring); without ``gradient``, zeros in their place."""
        n = self.layout.n
        state = self.basis.at(theta)
        mid_state = self.mid_basis.at(theta)
        states, mid_states = [state], [mid_state]
        for kind in range(3 if gradient else 0):
            for joint in range(n):
                moved, moved_mid = state.copy(), mid_state.copy()
                moved[kind, :, joint] += STEP
                moved_mid[kind, :, joint] += STEP
                states.append(moved)
                mid_states.append(moved_mid)
        copies = len(states)
        pd = self._dynamics(np.concatenate(states, axis=1), copies)
        a, b, c, speed, labels = self._rows(pd, np.concatenate(mid_states, axis=1), x, copies)
        u = np.diff(x) / (2.0 * self.spans)
        values = a * u[None, :, None] + b * x[None, :-1, None] + c
        if not gradient:
            size = self.layout.size
            return StageRows(
                a[0],
                b[0],
                c[0],
                values[0],
                np.zeros((*values[0].shape, size)),
                speed[0],
                np.zeros((len(x), size)),
                labels,
                pd,
            )
        local = (values[1:] - values[0]) / STEP  # (3n, S, M)
        # A row that a kind switches on or off between the copies (a pump's power row where
        # its flow crosses zero) has no derivative there: held at its value.
        flat = np.hypot(a, b) == 0.0
        local = np.where(np.any(flat, axis=0) & ~flat[0], 0.0, local)
        gradient = self._chain(local, labels)
        d_speed = (speed[1:] - speed[0]) / STEP  # (3n, G)
        speed_gradient = np.einsum("cg,cgv->gv", d_speed, self._components)
        return StageRows(
            a[0],
            b[0],
            c[0],
            values[0],
            gradient,
            speed[0],
            speed_gradient,
            labels,
            pd,
        )

    def _chain(self, local: np.ndarray, labels: tuple[str, ...]) -> np.ndarray:
        """(S, M, V) θ-gradients from (3n, S, M) local ones: a stage's start rows depend on
        the state at its first point, its end rows on its last, its midpoint row on the
        midpoint (the order of :func:`stage_rows` and :func:`midpoint_rows`)."""
        m = (len(labels) - 1) // 2
        comp, mid = self._components, self._mid_components
        start = np.einsum("csj,csv->sjv", local[:, :, :m], comp[:, :-1])
        end = np.einsum("csj,csv->sjv", local[:, :, m : 2 * m], comp[:, 1:])
        middle = np.einsum("cs,csv->sv", local[:, :, 2 * m], mid)
        return np.concatenate([start, end, middle[:, None, :]], axis=1)

    def dynamics(self, theta: np.ndarray) -> PathDynamics:
        """The path dynamics at the grid of θ alone."""
        return self._dynamics(self.basis.at(theta), 1)

    def row_values(self, theta: np.ndarray, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(S, M) the rows' values and (G,) x / x_max at θ and x, no derivatives: the exact
        check of a candidate (the power rows' tangents at x itself)."""
        state = self.basis.at(theta)
        pd = self._dynamics(state, 1)
        a, b, c, speed, _ = self._rows(pd, self.mid_basis.at(theta), x, 1)
        u = np.diff(x) / (2.0 * self.spans)
        return a[0] * u[:, None] + b[0] * x[:-1, None] + c[0], speed[0] * x

    # --- the geometric limits -------------------------------------------------------------

    def geometry(self, theta: np.ndarray, gradient: bool = True) -> Geometry:
        """The geometric kinds' ratios on the sub-grid at θ, with their gradients."""
        q = self.sub_basis.at(theta)[0]
        n = self.layout.n
        copies = [q]
        if gradient:
            for joint in range(n):
                moved = q.copy()
                moved[:, joint] += STEP
                copies.append(moved)
        ratio, names = self._ratios(np.vstack(copies))
        ratio = ratio.reshape(len(copies), len(self.sub), -1)
        if not gradient:
            return Geometry(ratio[0], None, names)
        local = (ratio[1:] - ratio[0]) / STEP  # (n, P, L)
        positions = self.sub_basis.matrix[0]  # (P, n, V)
        return Geometry(ratio[0], np.einsum("jpl,pjv->plv", local, positions), names)

    def _ratios(self, q: np.ndarray) -> tuple[np.ndarray, tuple[tuple[str, str], ...]]:
        """(N, L) every geometric kind's ratios at (N, n) positions (at rest: the geometric
        kinds depend on where the machine is, not how fast it moves)."""
        rest = np.zeros_like(q)
        t = np.arange(len(q), dtype=float)
        state = demand_along(self.plant, self.params, Trajectory.from_arrays(t, q, rest, rest))
        found = [
            limit
            for kind in limits.LIMIT_KINDS
            if kind.geometric and kind.pointwise
            for limit in kind.collect(self.plant, state)
        ]
        names = tuple((limit.kind, limit.component) for limit in found)
        if not found:
            return np.zeros((len(q), 0)), names
        ratios = np.stack([limit.ratio for limit in found], axis=1)
        return np.nan_to_num(ratios, nan=BROKEN, posinf=BROKEN, neginf=BROKEN), names
