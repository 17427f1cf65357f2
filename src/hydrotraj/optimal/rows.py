"""The limits along a path as linear constraints on (u, x) = (s̈, ṡ²) at each grid point.

Every limit of the verdict that depends on the speed becomes, at a grid point:

- **a drive band** (actuator pressure within its relief, pump pressure within relief minus
  the margin): lo ≤ a u + b x + c ≤ hi, with the band the actuator delivers at that pressure;
- **a speed bound** (pump flow, joint speed): x ≤ x_max, since a flow is (flow at ṡ = 1)·ṡ
  and a joint speed |q'(s)|·ṡ;
- **a pump's input power**, p·Q/η ≤ P_max with Q = F(s)·ṡ: at a given x this caps every fed
  actuator's pressure at P_max η / (F √x) − margin, which is convex in x. Its tangent at a
  linearisation point x0 lies below it, so the band at the tangent's pressure is an inner,
  linear approximation that is exact at x0 (:func:`power_rows`). Re-linearised at the
  solution, it settles on the exact limit from the feasible side.

Rows are written a·u + b·x + c ≤ 0 and given to the solver with unit normals
(:meth:`Rows.normalized`; TOPP-RA's solver works with absolute tolerances). ``unit_s`` is
the time unit the solver works in: u and x are in 1/unit², so that they are of order one
whatever the duration.

Shapes: (G, m) for G grid points and m rows; bands and bounds (G,).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hydrotraj.physics.phase import PathDynamics
from hydrotraj.plant.params import Params
from hydrotraj.plant.plant import Plant

NO_BOUND = 1e12
"""ṡ² bound (in solver units) standing for none: beyond any motion a machine makes."""


@dataclass(frozen=True, eq=False)
class Rows:
    """a u + b x + c ≤ 0 at G points: a, b, c (G, m); ``labels`` (m,) say whose row it is."""

    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    labels: tuple[str, ...]

    @staticmethod
    def empty(points: int) -> Rows:
        none = np.zeros((points, 0))
        return Rows(none, none, none, ())

    def __add__(self, other: Rows) -> Rows:
        return Rows(
            np.hstack([self.a, other.a]),
            np.hstack([self.b, other.b]),
            np.hstack([self.c, other.c]),
            self.labels + other.labels,
        )

    def take(self, index: np.ndarray) -> Rows:
        """The rows at the points ``index`` (K,)."""
        return Rows(self.a[index], self.b[index], self.c[index], self.labels)

    def normalized(self) -> Rows:
        """Each row divided by |(a, b)|, so that its normal is a unit vector: toppra's solver
        works with absolute tolerances and a bounded search, and a row whose coefficients
        are tiny (near the ends of a rest-to-rest path, on a slow path) would read as
        infeasible. A row with a = b = 0 keeps only the sign of c (−1: always met)."""
        norm = np.hypot(self.a, self.b)
        flat = norm == 0.0
        safe = np.where(flat, 1.0, norm)
        c = np.where(flat, np.where(self.c > 0, 1.0, -1.0), self.c / safe)
        return Rows(self.a / safe, self.b / safe, c, self.labels)


def pressure_bands(
    plant: Plant, params: Params, pd: PathDynamics
) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Per actuator the (lo, hi) (G,) drive band within its own relief and within its pump's
    relief minus the margin: the actuator-pressure and pump-pressure limits together."""
    bands = {}
    for model in pd.models:
        unit = pd.unit[model.name]
        lo, hi = unit.drive_min, unit.drive_max
        pump = plant.pump_of(model.name)
        if pump is not None:
            p = params.pump(pump.name)
            lever = unit.lever if unit.lever is not None else unit.drive_min
            p_lo, p_hi = model.drive_band(lever, p.p_relief_pa - p.margin_pa)
            lo, hi = np.maximum(lo, p_lo), np.minimum(hi, p_hi)
        bands[model.name] = (lo, hi)
    return bands


def band_rows(
    pd: PathDynamics, bands: dict[str, tuple[np.ndarray, np.ndarray]], unit_s: float
) -> Rows:
    """Two rows per actuator: a u + b x + c ≤ hi and ≥ lo (an unbounded side: no row)."""
    rows = Rows.empty(len(pd.s))
    for model in pd.models:
        j = model.layout.column
        lo, hi = bands[model.name]
        a, b, c = pd.a[:, j] / unit_s**2, pd.b[:, j] / unit_s**2, pd.c[:, j]
        for sign, bound, label in ((1.0, hi, "upper"), (-1.0, lo, "lower")):
            finite = np.isfinite(bound)
            if not finite.any():
                continue
            rhs = np.where(finite, bound, 0.0)
            rows += Rows(
                np.where(finite, sign * a, 0.0)[:, None],
                np.where(finite, sign * b, 0.0)[:, None],
                np.where(finite, sign * (c - rhs), -1.0)[:, None],
                (f"{model.name} {label}",),
            )
    return rows


def power_rows(
    plant: Plant,
    params: Params,
    pd: PathDynamics,
    x0: np.ndarray,
    unit_s: float,
    x_top: np.ndarray | None = None,
) -> Rows:
    """Rows of every power-limited pump's fed actuators, linearised at (G,) ``x0`` (solver
    units): the band at the tangent pressure P(x) = P_t0 − P_t1 x of the pressure cap
    P_max η / (F √x) − margin. No row where the pump delivers no flow or x0 = 0 (no cap),
    nor where even at ``x_top`` (G,), the largest ṡ² a solution can reach there, the cap is
    above the pump's relief: the pressure rows bind first, and near the rest-to-rest ends
    (F → 0) such rows would only make the solver's numbers huge."""
    rows = Rows.empty(len(pd.s))
    for layout in plant.pumps:
        pump = params.pump(layout.name)
        if pump.max_power_w is None:
            continue
        flow = pd.pump_flow[layout.name] / unit_s  # per unit of solver path speed
        active = (flow > 0) & (x0 > 0)
        if x_top is not None:
            with np.errstate(divide="ignore"):
                cap_at_top = pump.max_power_w * pump.eta_total / (flow * np.sqrt(x_top))
            active &= cap_at_top < pump.p_relief_pa
        safe_x0 = np.where(active, x0, 1.0)
        alpha = np.where(
            active, pump.max_power_w * pump.eta_total / np.where(active, flow, 1.0), 0.0
        )
        p0 = 1.5 * alpha / np.sqrt(safe_x0) - pump.margin_pa
        p1 = 0.5 * alpha / safe_x0**1.5
        for model in pd.models:
            if model.name not in layout.feeds:
                continue
            j = model.layout.column
            unit = pd.unit[model.name]
            lever = unit.lever if unit.lever is not None else unit.drive_min
            lo0, lo1, hi0, hi1 = model.drive_band_affine(lever)
            a, b, c = pd.a[:, j] / unit_s**2, pd.b[:, j] / unit_s**2, pd.c[:, j]
            upper = (a, b + hi1 * p1, c - hi0 - hi1 * p0)
            lower = (-a, -b - lo1 * p1, lo0 + lo1 * p0 - c)
            for (ra, rb, rc), label in ((upper, "upper"), (lower, "lower")):
                rows += Rows(
                    np.where(active, ra, 0.0)[:, None],
                    np.where(active, rb, 0.0)[:, None],
                    np.where(active, rc, -1.0)[:, None],
                    (f"{layout.name} power via {model.name} {label}",),
                )
    return rows


def speed_bound(
    plant: Plant,
    params: Params,
    pump_flow: dict[str, np.ndarray],
    dq: np.ndarray,
    unit_s: float,
    joint_speed_limits: np.ndarray | None = None,
) -> np.ndarray:
    """(G,) the largest x (solver units) every pump's flow and every joint's speed allow.

    Args:
        pump_flow: per pump its flow at ṡ = 1 (G,); dq: (G, n_ind) q'(s).
        joint_speed_limits: (nq,) largest |q̇| of every joint of the chain (rad/s or m/s),
            inf where none is given; coupled joints move with G q̇_ind.
    """
    x_max = np.full(len(dq), NO_BOUND)
    for layout in plant.pumps:
        flow = pump_flow[layout.name] / unit_s
        capacity = params.pump(layout.name).capacity_flow_m3s
        with np.errstate(divide="ignore"):
            x_max = np.minimum(x_max, np.where(flow > 0, (capacity / flow) ** 2, NO_BOUND))
    if joint_speed_limits is not None and np.isfinite(joint_speed_limits).any():
        rate = np.abs(plant.coupling.full_rate(dq))[:, : len(joint_speed_limits)] / unit_s
        limits = np.asarray(joint_speed_limits, dtype=float)[None, : rate.shape[1]]
        with np.errstate(divide="ignore", invalid="ignore"):
            bound = np.where((rate > 0) & np.isfinite(limits), (limits / rate) ** 2, NO_BOUND)
        x_max = np.minimum(x_max, np.min(bound, axis=1))
    return x_max


def midpoint_rows(spans: np.ndarray, x_mid: np.ndarray) -> Rows:
    """(G, 1) rows holding each stage's ṡ² within the speed bound at its midpoint as well:
    x + Δ_i u ≤ x_max(s_i + Δ_i/2). A bound like (capacity / F(s))², convex where F grows
    from zero at a rest-to-rest end, lies below the straight line ṡ² follows between two
    grid points; the last point has none."""
    a = np.r_[spans, 0.0][:, None]
    b = np.r_[np.ones(len(spans)), 0.0][:, None]
    c = np.r_[-x_mid, -1.0][:, None]
    return Rows(a, b, c, ("speed bound at the stage midpoint",))


def tightened(rows: Rows, margin: np.ndarray) -> Rows:
    """Each row at point k tightened by ``margin[k]`` (G,) of what it leaves at rest:
    c -> c + margin |c|, so a band [lo, hi] around a static drive d becomes
    [lo + m (d − lo), hi − m (hi − d)]; holding still stays possible."""
    return Rows(rows.a, rows.b, rows.c + margin[:, None] * np.abs(rows.c), rows.labels)


def stage_rows(start: Rows, end: Rows, spans: np.ndarray) -> Rows:
    """TOPP-RA's interpolation discretisation: stage i holds its rows at its start (s_i, x,
    u) and at its end (s_{i+1}, x + 2 Δ_i u, u), so a constraint holds on both sides of
    every grid instant where s̈ jumps. ``start``: rows at the (G,) points (right limits);
    ``end``: the same rows at the points seen from the left. Returns (G, 2m) rows; the last
    point keeps its own rows twice."""
    a_end = end.a.copy()
    a_end[1:] += 2.0 * spans[:, None] * end.b[1:]
    shifted = Rows(
        np.vstack([a_end[1:], a_end[-1:]]),
        np.vstack([end.b[1:], end.b[-1:]]),
        np.vstack([end.c[1:], end.c[-1:]]),
        tuple(f"{label} (stage end)" for label in end.labels),
    )
    last = Rows(start.a[-1:], start.b[-1:], start.c[-1:], start.labels)
    shifted = Rows(
        np.vstack([shifted.a[:-1], last.a]),
        np.vstack([shifted.b[:-1], last.b]),
        np.vstack([shifted.c[:-1], last.c]),
        shifted.labels,
    )
    return (start + shifted).normalized()
