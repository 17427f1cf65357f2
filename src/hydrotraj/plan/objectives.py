"""What a plan minimises: the duration, or the pump energy in a given duration.

The duration of a profile x (G,) on a grid is Σ 2 Δ_i / (√x_i + √x_{i+1}) (s̈ constant on
each stage): convex in x, with an exact gradient and Hessian (each stage's term depends on
two neighbours, so the Hessian is tridiagonal).

Shapes: x (G,); spans Δ (S,) = (G − 1,).
"""

from __future__ import annotations

import numpy as np

from hydrotraj.physics.phase import PathDynamics
from hydrotraj.plan.programme import STEP, Programme
from hydrotraj.plan.scp import Iterate, Model, Objective
from hydrotraj.plan.shape import ShapeLayout


def duration(x: np.ndarray, spans: np.ndarray) -> float:
    """The duration (solver units) of squared path speeds x (G,) on stages ``spans`` (S,)."""
    speed = np.sqrt(np.maximum(x, 0.0))
    return float(np.sum(2.0 * spans / (speed[:-1] + speed[1:])))


def duration_model(x: np.ndarray, spans: np.ndarray, free: np.ndarray) -> tuple[np.ndarray, object]:
    """The duration's gradient (X,) and Hessian (X, X) (scipy sparse, positive semidefinite:
    the duration is convex in x) in the free x (indices ``free``, (X,)); a point at rest
    (x = 0) contributes none, its derivatives being unbounded there."""
    import scipy.sparse as sparse

    speed = np.sqrt(np.maximum(x, 0.0))
    total = speed[:-1] + speed[1:]
    f = 2.0 * spans
    with np.errstate(divide="ignore"):
        half = np.where(speed > 0, 0.5 / speed, 0.0)  # d√x/dx
        quarter = np.where(speed > 0, 0.25 / speed**3, 0.0)  # −d²√x/dx²
    grad = np.zeros(len(x))
    grad[:-1] -= f / total**2 * half[:-1]
    grad[1:] -= f / total**2 * half[1:]
    # d²(f/S)/dx_j dx_k = 2 f/S³ S_j S_k − f/S² S_jk with S_j = d√x_j/dx_j.
    first = 2.0 * f / total**3
    diagonal = np.zeros(len(x))
    diagonal[:-1] += first * half[:-1] ** 2 + f / total**2 * quarter[:-1]
    diagonal[1:] += first * half[1:] ** 2 + f / total**2 * quarter[1:]
    off = first * half[:-1] * half[1:]
    full = sparse.diags([diagonal, off, off], [0, 1, -1], format="csc")
    return grad[free], full[free][:, free]


class Duration(Objective):
    """The shortest motion: rest to rest (x = 0 at both ends), every unknown of the shape
    free; a step's shape is settled by the time-optimal solver on the programme's grid."""

    free_ends = False

    def __init__(self, layout: ShapeLayout, profile_on_grid) -> None:
        self.moving = np.arange(layout.size)
        self._profile = profile_on_grid

    def model(self, programme: Programme, iterate: Iterate) -> Model:
        free = np.arange(1, len(programme.grid) - 1)
        g_x, h_x = duration_model(iterate.x, programme.spans, free)
        empty = np.zeros((0, programme.layout.size + len(programme.grid)))
        return Model(g_x, h_x, np.zeros(programme.layout.size), empty, np.zeros(0))

    def predicted(
        self,
        programme: Programme,
        iterate: Iterate,
        delta: np.ndarray,
        x: np.ndarray,
        extra: np.ndarray,
    ) -> float:
        return duration(x, programme.spans)

    def settle(
        self, programme: Programme, theta: np.ndarray, x: np.ndarray
    ) -> tuple[np.ndarray, float] | None:
        found = self._profile(theta)
        if found is None:
            return None
        return found, duration(found, programme.spans)


class Clearing(Objective):
    """The shape brought into every geometric limit (clear of the obstacles, inside the
    strokes and ranges) from one that leaves some: the sum over the sub-grid of how far
    each ratio is above 1 less the margin, each bounded by an unknown of the step's (an
    elastic row in place of the limit's own). A step's shape is timed by the time-optimal
    solver as for :class:`Duration`, so the shape found can be traversed."""

    free_ends = False
    keeps_geometry = False
    enough = 0.0

    def __init__(self, layout: ShapeLayout, profile_on_grid, margin: float) -> None:
        self.moving = np.arange(layout.size)
        self._profile, self.margin = profile_on_grid, margin

    def excess(self, ratio: np.ndarray) -> float:
        """Σ max(0, ratio − (1 − margin)) of (P, L) ratios."""
        return float(np.sum(np.maximum(ratio - (1.0 - self.margin), 0.0)))

    def model(self, programme: Programme, iterate: Iterate) -> Model:
        import scipy.sparse as sparse

        size, G = programme.layout.size, len(programme.grid)
        geometry = iterate.geometry
        ratio = geometry.ratio.ravel()
        gradient = geometry.gradient.reshape(len(ratio), -1)
        near = np.flatnonzero(ratio > 1.0 - self.margin - CLEARING_BAND)
        count = len(near)
        rows = np.zeros((2 * count, size + G + count))
        rows[:count, :size] = gradient[near]
        rows[np.arange(count), size + G + np.arange(count)] = -1.0
        rows[count + np.arange(count), size + G + np.arange(count)] = -1.0  # e ≥ 0
        values = np.r_[ratio[near] - (1.0 - self.margin), np.zeros(count)]
        free = np.arange(1, G - 1)
        h_x = sparse.diags(np.full(len(free), 1e-6), format="csc")
        return Model(
            np.zeros(len(free)), h_x, np.zeros(size), rows, values, np.ones(count), geometry=False
        )

    def predicted(
        self,
        programme: Programme,
        iterate: Iterate,
        delta: np.ndarray,
        x: np.ndarray,
        extra: np.ndarray,
    ) -> float:
        return float(np.sum(extra))

    def settle(
        self, programme: Programme, theta: np.ndarray, x: np.ndarray
    ) -> tuple[np.ndarray, float] | None:
        found = self._profile(theta)
        if found is None:
            return None
        return found, self.excess(programme.geometry(theta, gradient=False).ratio)


CLEARING_BAND = 0.05
"""How far below its bound a geometric ratio gets an elastic row while the shape is brought
into the limits (those further inside are held only by the trust region)."""


DURATION_SLACK = 1e-4
"""Share of the duration a step's linearised duration stays below it: the duration is convex
in x, so the step's true duration lies above its linearisation; each step is stretched to the
duration exactly afterwards (slower, which every row allows)."""
X_PROXIMAL = 1e-3
"""Weight of each x's relative change squared in an energy step (the energy's model is
linear; the trust region and this keep its steps where it holds)."""
HUGE = 1e12
"""What an undefined power counts as (W per 1/s: far beyond any pump's)."""
CRAWL = 1e-9
"""The least path speed (1/s) the energy per unit path speed is taken at."""
ROW_TOLERANCE = 1e-9
"""How far past its bound a row may be in a settled step (the rows have unit normals)."""


def energy(pd: PathDynamics, unit_s: float, x: np.ndarray, spans: np.ndarray) -> float:
    """The pumps' input energy (J) of profile x (G,) (solver units) on the grid of ``pd``:
    ∫ P dt = ∫ P/ṡ ds, trapezoidal in s, each stage with its own path acceleration at both
    its ends; each pump's power the circuit's at its fed actuators' pressures and flows."""
    pairs = _pairs(pd)
    per_speed = _ends(pd, unit_s, np.diff(x) / (2.0 * spans), x, pairs)[:, 0]  # (2, S, K)
    total = sum(np.max(per_speed[:, :, mine], axis=2) for mine in _by_pump(pairs).values())
    return float(np.sum(0.5 * spans * (total[0] + total[1])))


class Energy(Objective):
    """The least pump input energy in a given duration: ṡ free at both ends (the path then
    starts and ends with zero slope, held at the task's: the machine at rest there), every
    other unknown of the shape free. Values are in units of a reference energy (J / J) so
    that the step's numbers are of order one.

    The energy is ∫ P/ṡ ds: per unit path speed each pump's power depends on the motion
    through its pressure alone (for the ideal circuit it is p·F(s)/η), nearly linear in
    (s̈, ṡ²); the pump's pressure is the highest of its fed actuators' plus a constant (the
    circuits' contract), its power increasing in it, so each pump's share at each point is
    the largest of what each fed actuator alone would make it: an unknown of the step's
    bounds each from above (an epigraph), and the step sees which actuator sets the
    pressure where.

    A step's profile is settled by stretching it to the duration and checking every row at
    its shape exactly; where a row is broken (the rows are linearised in θ), the nearest
    profile that meets them all at that shape is taken
    (:func:`~hydrotraj.plan.scp.nearest_feasible`), then stretched."""

    free_ends = True

    def __init__(
        self, layout: ShapeLayout, unit_s: float, duration: float, reference_j: float
    ) -> None:
        self.moving = np.setdiff1d(np.arange(layout.size), layout.end_slopes())
        self.unit_s, self.target, self.reference_j = unit_s, duration, reference_j
        self._models: dict[int, Model] = {}

    def value(self, programme: Programme, theta: np.ndarray, x: np.ndarray) -> float:
        """The energy of (θ, x) on the programme's grid, in units of the reference."""
        pd = programme.dynamics(theta)
        return energy(pd, self.unit_s, x, programme.spans) / self.reference_j

    def model(self, programme: Programme, iterate: Iterate) -> Model:
        import scipy.sparse as sparse

        x, spans, unit = iterate.x, programme.spans, self.unit_s
        size, G, S = programme.layout.size, len(x), len(spans)
        u = np.diff(x) / (2.0 * spans)
        pairs = _pairs(iterate.rows.batch)
        pumps = list(_by_pump(pairs))
        K, P = len(pairs), len(pumps)
        # (side, copies, S, K): each pair's energy per unit path speed at both stage ends.
        alone = _ends(iterate.rows.batch, unit, u, x, pairs) / self.reference_j
        base = alone[:, 0]  # (2, S, K)
        local = (alone[:, 1:] - alone[:, :1]) / STEP  # (2, 3n, S, K)
        comp = programme.basis.components()
        d_theta = np.stack(
            [
                np.einsum("csk,csv->skv", local[0], comp[:, :-1]),
                np.einsum("csk,csv->skv", local[1], comp[:, 1:]),
            ]
        )  # (2, S, K, V)
        pd = programme.dynamics(iterate.theta)
        h_u = 1e-6 * max(1.0, float(np.max(np.abs(u), initial=0.0)))
        h_x = 1e-6 * np.maximum(x, 1e-3)
        d_u = (_ends(pd, unit, u + h_u, x, pairs)[:, 0] / self.reference_j - base) / h_u
        moved = _ends(pd, unit, u, x + h_x, pairs)[:, 0] / self.reference_j
        d_x = (moved - base) / np.stack([h_x[:-1], h_x[1:]])[:, :, None]
        # Unknowns e (side, stage, pump), each at least every fed actuator's share there.
        extra = 2 * S * P
        e_index = np.arange(extra).reshape(2, S, P)
        rows = np.zeros((2 * S * K, size + G + extra))
        values = np.zeros(2 * S * K)
        stage = np.repeat(np.arange(S), K)
        pair = np.tile(np.arange(K), S)
        which = np.array([pumps.index(pump) for pump, _, _ in pairs])[pair]
        inv = 1.0 / (2.0 * spans[stage])
        for side in range(2):
            r = np.arange(side * S * K, (side + 1) * S * K)
            rows[r, :size] = d_theta[side].reshape(S * K, size)
            rows[r, size + stage] -= d_u[side, stage, pair] * inv
            rows[r, size + stage + 1] += d_u[side, stage, pair] * inv
            rows[r, size + stage + side] += d_x[side, stage, pair]
            rows[r, size + G + e_index[side, stage, which]] = -1.0
            values[r] = base[side].reshape(S * K)
        g_extra = np.broadcast_to((0.5 * spans)[None, :, None], (2, S, P)).ravel().copy()
        h_x = sparse.diags(X_PROXIMAL / np.maximum(x, 1e-6) ** 2, format="csc")
        d_time, _ = duration_model(x, spans, np.arange(G))
        row = np.zeros((1, size + G + extra))
        row[0, size : size + G] = d_time
        limit = duration(x, spans) - self.target * (1.0 - DURATION_SLACK)
        model = Model(
            np.zeros(G),
            h_x,
            np.zeros(size),
            np.vstack([rows, row]),
            np.r_[values, limit],
            g_extra,
        )
        self._models = {id(iterate): model}
        return model

    def predicted(
        self,
        programme: Programme,
        iterate: Iterate,
        delta: np.ndarray,
        x: np.ndarray,
        extra: np.ndarray,
    ) -> float:
        return float(self._models[id(iterate)].g_extra @ extra)

    def settle(
        self, programme: Programme, theta: np.ndarray, x: np.ndarray
    ) -> tuple[np.ndarray, float] | None:
        from hydrotraj.plan.scp import Settings, nearest_feasible

        stretched = self._stretched(programme, x)
        if not self.meets(programme, theta, stretched):
            G = len(x)
            d_time, _ = duration_model(stretched, programme.spans, np.arange(G))
            row = np.zeros((1, programme.layout.size + G))
            row[0, programme.layout.size :] = d_time
            limit = duration(stretched, programme.spans) - self.target * (1.0 - DURATION_SLACK)
            found = nearest_feasible(
                programme, theta, stretched, True, row, np.array([limit]), Settings()
            )
            if found is None:
                return None
            stretched = self._stretched(programme, found)
            if not self.meets(programme, theta, stretched):
                return None
        return stretched, self.value(programme, theta, stretched)

    def _stretched(self, programme: Programme, x: np.ndarray) -> np.ndarray:
        """x scaled uniformly so that the motion takes the duration exactly."""
        return x * (duration(x, programme.spans) / self.target) ** 2

    @staticmethod
    def meets(programme: Programme, theta: np.ndarray, x: np.ndarray) -> bool:
        """True where (θ, x) meets every row and speed bound at the programme's grid."""
        values, speed = programme.row_values(theta, x)
        return bool(
            np.max(values, initial=-1.0) <= ROW_TOLERANCE and np.max(speed) <= 1.0 + ROW_TOLERANCE
        )


def _pairs(pd: PathDynamics) -> list[tuple[str, str, int]]:
    """(pump, actuator, side) for every actuator a pump feeds and each side of its drive
    (0: the drive ≥ 0 side of its band, 1: the ≤ 0 side), in the pumps' order."""
    return [
        (circuit.name, name, side)
        for circuit in pd.circuits
        for name in circuit.feeds
        for side in (0, 1)
    ]


def _by_pump(pairs: list[tuple[str, str, int]]) -> dict[str, list[int]]:
    """Each pump's pairs (indices into ``pairs``), in the pumps' order."""
    found: dict[str, list[int]] = {}
    for k, (pump, _, _) in enumerate(pairs):
        found.setdefault(pump, []).append(k)
    return found


def _ends(
    pd: PathDynamics,
    unit_s: float,
    u: np.ndarray,
    x: np.ndarray,
    pairs: list[tuple[str, str, int]],
) -> np.ndarray:
    """(2, copies, S, K): for each pair (:func:`_pairs`), the pump's input energy per unit
    path speed (J per unit s) were that actuator alone, on that side of its band, to set its
    pressure, at the start and the end of every stage with the stage's path acceleration u
    (S,), on each copy of the grid ``pd`` holds."""
    G = len(x)
    copies = len(pd.s) // G
    out = np.empty((2, copies, G - 1, len(pairs)))
    for side, at in enumerate((np.r_[u, u[-1]], np.r_[u[0], u])):
        found = _alone(pd, unit_s, np.tile(at, copies), np.tile(x, copies), pairs)
        found = found.reshape(copies, G, len(pairs))
        out[side] = found[:, :-1] if side == 0 else found[:, 1:]
    return out


def _alone(
    pd: PathDynamics,
    unit_s: float,
    u: np.ndarray,
    x: np.ndarray,
    pairs: list[tuple[str, str, int]],
) -> np.ndarray:
    """(N, K) each pair's power over the path speed at the points of ``pd`` (see
    :func:`_ends`): the circuit's power at the pressure the actuator needs on that side of
    its band (the band is affine in the pressure, ``drive_band_affine``: the side's pressure
    is affine in the drive, and the larger of the two sides is the actuator's pressure,
    exactly where the return pressure is nil and above it otherwise) and at the fed
    actuators' flows, divided by ṡ (taken at least :data:`CRAWL`)."""
    u_si, x_si = u / unit_s**2, x / unit_s**2
    speed = np.maximum(np.sqrt(np.maximum(x_si, 0.0)), CRAWL)
    sides, flows = {}, {}
    for model in pd.models:
        j = model.layout.column
        drive = pd.a[:, j] * u_si + pd.b[:, j] * x_si + pd.c[:, j]
        unit = pd.unit[model.name]
        lever = unit.lever if unit.lever is not None else unit.drive_min
        lo0, lo1, hi0, hi1 = model.drive_band_affine(lever)
        with np.errstate(divide="ignore", invalid="ignore"):
            sides[model.name] = ((drive - hi0) / hi1, (drive - lo0) / lo1)
        flows[model.name] = unit.flow * speed
    out = np.empty((len(u), len(pairs)))
    circuits = {circuit.name: circuit for circuit in pd.circuits}
    nobody = np.full(len(u), -np.inf)
    for k, (pump, actuator, side) in enumerate(pairs):
        circuit = circuits[pump]
        fed = np.array([sides[n][side] if n == actuator else nobody for n in circuit.feeds])
        flow = circuit.flow(np.array([flows[n] for n in circuit.feeds]))
        with np.errstate(invalid="ignore"):
            out[:, k] = circuit.power(circuit.pressure(fed), flow) / speed
    return np.nan_to_num(out, nan=HUGE, posinf=HUGE, neginf=0.0)
