"""An independent time-optimal reference: phase-plane forward-backward integration.

The classical numerical method (Bobrow, Dubowsky & Gibson 1985; Shin & McKay 1985), written
for the tests without toppra and without hydrotraj's optimal package:

- the drive coefficients come from the verdict's own physics (``demand_along`` on three
  motions along the path: at rest, at unit path speed, at unit path acceleration), not from
  hydrotraj.physics.phase;
- at each grid point and squared path speed x, the admissible path accelerations
  [u_min, u_max] come from the actuators' force bands at the pressure each may reach, here
  from the hand formulas: its relief, its pump's relief minus the margin, and the pump's
  power p·Q/η ≤ P_max, which at a given x is exactly the pressure cap
  P_max·η / (F(s)·√x) − margin (no linearisation);
- the maximum velocity curve by bisection; then forward from rest at s = 0 with u_max and
  backward from rest at s = 1 with u_min, each clipped to that curve (explicit Euler in
  (s, ṡ²), which is exact for a constant u between grid points); the profile is the smaller
  of the two, and the duration Σ 2Δ/(ṡ_i + ṡ_{i+1}).

For a load-sensing pump (``type: load_sensing``) the pump's caps apply to each moving
section's inlet (meter-in) pressure instead, by the hand formulas: its direction from the
sign of q'(s) (at a point where q' = 0, from q''(s): the direction it is about to move or,
at the end, has moved), the inlet's and the outlet's areas by that direction, the force
along the motion F₀ = ±F, the hydraulic force F_m = F₀/η where it drives and F₀·η where the
load overruns, and the inlet pressure max(p_t, (F_m + p_t A_out)/A_in, with a
counterbalance valve on the outlet side (F_m + p_s A_out)/(A_in + ψ A_out)) ≤ relief −
margin and ≤ P_max η/(F √x) − margin: an upper bound on F₀, so a one-sided bound on the
drive. The actuator's own relief bounds its loaded side as for the ideal circuit and, where a
counterbalance valve modulates, both chambers (p_in and p_out = p_s − ψ p_in, or the holding
pressure) as well.

It converges at first order in the grid step; ``reference_duration`` is meant for fine grids
(10 000 steps and more).
"""

from __future__ import annotations

import math

import numpy as np

from hydrotraj.case import Case
from hydrotraj.motion.trajectory import Trajectory
from hydrotraj.physics.state import demand_along
from hydrotraj.plant.params import CylinderParams, LoadSensingPumpParams

X_CEILING = 1e8
"""ṡ² (1/s²) no motion reaches: the bisection's ceiling where nothing bounds the speed."""


def _force_functions(size):
    """(push(P), pull(P)): the largest pushing and pulling force (N, all cylinders) or torque
    (N·m, all motors) at pressure P, from the hand formulas."""
    if isinstance(size, CylinderParams):
        a_p = math.pi * size.bore_m**2 / 4
        a_r = a_p - math.pi * size.rod_m**2 / 4
        pt, eta, n = size.p_return_pa, size.eta_m, size.count
        return (
            lambda p: n * (p * a_p - pt * a_r) * eta,
            lambda p: n * (p * a_r - pt * a_p) * eta,
        )
    per_pa = size.count * size.displacement_m3 * size.gear_ratio * size.eta_m / (2 * math.pi)
    return (lambda p: p * per_pa), (lambda p: p * per_pa)


class PhasePlane:
    """The admissible (s̈) at (s, ṡ²) along a case's path on a fine grid."""

    def __init__(self, case: Case, steps: int) -> None:
        plant, params = case.plant, case.params
        self.s = np.linspace(0.0, 1.0, steps + 1)
        q, dq, ddq = case.path().evaluate(self.s)
        self.last = len(self.s) - 1
        zero = np.zeros_like(q)

        def state(qd, qdd):
            return demand_along(plant, params, Trajectory.from_arrays(self.s, q, qd, qdd))

        rest, speed, accel = state(zero, zero), state(dq, ddq), state(zero, dq)
        self.x_flow = np.full(len(self.s), np.inf)
        self.actuators = []
        self.sections = []  # load-sensing sections, by hand (see _section)
        self.power = []  # (alpha (G,), margin) per power-limited pump, by actuator index
        pump_of = {}
        for layout in plant.pumps:
            pump = params.pump(layout.name)
            flow = speed.pumps[layout.name].flow
            with np.errstate(divide="ignore"):
                self.x_flow = np.minimum(
                    self.x_flow, np.where(flow > 0, (pump.capacity_flow_m3s / flow) ** 2, np.inf)
                )
            for name in layout.feeds:
                pump_of[name] = (pump, flow)
        for layout in plant.actuators:
            pump = pump_of.get(layout.name, (None,))[0]
            if isinstance(pump, LoadSensingPumpParams):
                self.sections.append(
                    _section(
                        plant, params, layout, rest, speed, accel, pump_of[layout.name], dq, ddq
                    )
                )
                continue
            j = layout.column
            c = rest.dynamics.drive[:, j]
            size = params.actuator(layout.name)
            lever = rest.actuators[layout.name].lever
            caps = [] if size.p_relief_pa is None else [size.p_relief_pa]
            power = None
            if layout.name in pump_of:
                pump, flow = pump_of[layout.name]
                caps.append(pump.p_relief_pa - pump.margin_pa)
                if size.p_relief_pa is None:
                    caps.append(pump.p_relief_pa)
                if pump.max_power_w is not None:
                    with np.errstate(divide="ignore"):
                        alpha = np.where(flow > 0, pump.max_power_w * pump.eta_total / flow, np.inf)
                    power = (alpha, pump.margin_pa)
            push, pull = _force_functions(size)
            if power is not None:
                power = (power[0].tolist(), power[1])
            self.actuators.append(
                (
                    (speed.dynamics.drive[:, j] - c).tolist(),
                    (accel.dynamics.drive[:, j] - c).tolist(),
                    c.tolist(),
                    (np.ones(len(self.s)) if lever is None else lever).tolist(),
                    min(caps),
                    power,
                    push,
                    pull,
                )
            )
        self.x_flow = self.x_flow.tolist()

    def u_range(self, k: int, x: float) -> tuple[float, float]:
        """[u_min, u_max] admissible at grid point k and ṡ² = x; (inf, -inf) if none."""
        lo_u, hi_u = -math.inf, math.inf
        if x > self.x_flow[k] * (1 + 1e-12):
            return math.inf, -math.inf
        bands = [section.band(k, x) for section in self.sections]
        for (d_lo, d_hi), section in zip(bands, self.sections, strict=True):
            b, a, c = section.b[k], section.a[k], section.c[k]
            if d_lo > d_hi:
                return math.inf, -math.inf
            rest = b * x + c
            if a == 0.0:
                if not d_lo <= rest <= d_hi:
                    return math.inf, -math.inf
                continue
            u1, u2 = (d_lo - rest) / a, (d_hi - rest) / a
            lo_u, hi_u = max(lo_u, min(u1, u2)), min(hi_u, max(u1, u2))
        for b, a, c, lever, cap, power, push, pull in self.actuators:
            p = cap
            if power is not None and x > 0:
                alpha, margin = power
                p = min(p, alpha[k] / math.sqrt(x) - margin)
            f_hi, f_lo = push(p), -pull(p)
            if f_hi < 0 and f_lo > 0:
                return math.inf, -math.inf
            f_hi, f_lo = max(f_hi, 0.0), min(f_lo, 0.0)
            r = lever[k]
            d_lo, d_hi = (f_lo * r, f_hi * r) if r >= 0 else (f_hi * r, f_lo * r)
            rest = b[k] * x + c[k]
            if a[k] == 0.0:
                if not d_lo <= rest <= d_hi:
                    return math.inf, -math.inf
                continue
            u1, u2 = (d_lo - rest) / a[k], (d_hi - rest) / a[k]
            lo_u, hi_u = max(lo_u, min(u1, u2)), min(hi_u, max(u1, u2))
        return lo_u, hi_u

    def limit(self, k: int, hi: float) -> float:
        """The largest ṡ² ≤ ``hi`` at which some s̈ is admissible at k (bisection; the
        admissible ṡ² at a point form an interval from 0)."""
        hi = min(hi, self.x_flow[k], X_CEILING)
        if self._feasible(k, hi):
            return hi
        lo = 0.0
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if self._feasible(k, mid) else (lo, mid)
        return lo

    def _feasible(self, k: int, x: float) -> bool:
        u_lo, u_hi = self.u_range(k, x)
        return u_lo <= u_hi

    def profile(self) -> np.ndarray:
        """(G,) the time-optimal ṡ², rest to rest: forward with u_max, backward with u_min,
        each held below the maximum velocity curve, and the smaller of the two."""
        n = len(self.s)
        step = np.diff(self.s).tolist()
        forward = [0.0] * n
        for k in range(n - 1):
            u_hi = self.u_range(k, forward[k])[1]
            forward[k + 1] = self.limit(k + 1, max(forward[k] + 2 * step[k] * u_hi, 0.0))
        backward = [0.0] * n
        for k in range(n - 1, 0, -1):
            u_lo = self.u_range(k, backward[k])[0]
            backward[k - 1] = self.limit(k - 1, max(backward[k] - 2 * step[k - 1] * u_lo, 0.0))
        return np.minimum(forward, backward)


def duration_of(s: np.ndarray, x: np.ndarray) -> float:
    """Σ 2Δ/(ṡ_i + ṡ_{i+1}) over a profile of ṡ² on grid s."""
    speed = np.sqrt(x)
    return float(np.sum(2 * np.diff(s) / (speed[:-1] + speed[1:])))


def reference_duration(case: Case, steps: int = 20_000) -> float:
    """The phase-plane time-optimal duration (s) of the case's path, rest to rest."""
    plane = PhasePlane(case, steps)
    return duration_of(plane.s, plane.profile())


def _directions(dq: np.ndarray, ddq: np.ndarray) -> list[tuple[int, ...]]:
    """Per grid point, the directions (+1, -1) a joint moves in just there: sign q'(s); where
    q' = 0, sign q''(s) about to move (the first point), having moved (the last: the
    opposite sign), both at a turn in between; none at rest."""
    last = len(dq) - 1
    found: list[tuple[int, ...]] = []
    for k, (d1, d2) in enumerate(zip(dq.tolist(), ddq.tolist(), strict=True)):
        if d1 != 0:
            found.append((1 if d1 > 0 else -1,))
        elif d2 == 0:
            found.append(())
        else:
            ahead = 1 if d2 > 0 else -1
            found.append((ahead,) if k == 0 else (-ahead,) if k == last else (1, -1))
    return found


def _inverse_friction(force: float, eta: float) -> float:
    """F₀ from F_m: F_m = F₀/η above 0, F₀·η below."""
    return force * eta if force >= 0 else force / eta


class _Section:
    """One load-sensing section by hand: its drive coefficients, areas and valve, and the
    drive band at a grid point and squared path speed (see the module docstring)."""

    def __init__(self, **fields) -> None:
        self.__dict__.update(fields)

    def _geometry(self, k: int, way: int) -> tuple[float, float, float, bool] | None:
        """(A_in, A_out, drive per unit F₀, valve on the outlet) for direction ``way``; None
        at a dead point (no motion)."""
        if self.motor:
            extending, per = way > 0, 1.0
        else:
            r = self.lever[k]
            if r == 0.0:
                return None
            extending, per = way * r > 0, self.count * abs(r)
        a_in, a_out = (self.a_p, self.a_r) if extending else (self.a_r, self.a_p)
        valve = self.valve is not None and ((self.valve[0] == "piston") != extending)
        return a_in, a_out, per, valve

    def band(self, k: int, x: float) -> tuple[float, float]:
        """[d_lo, d_hi] the drive may take at point k and ṡ² = x."""
        d_lo, d_hi = self.own[0][k], self.own[1][k]
        cap = self.relief_share
        if self.alpha is not None and x > 0:
            cap = min(cap, self.alpha[k] / math.sqrt(x) - self.margin)
        for way in self.ways[k]:
            found = self._geometry(k, way)
            if found is None:
                continue
            a_in, a_out, per, valve = found
            p_t = self.p_t
            if p_t > cap:
                return math.inf, -math.inf
            fm_max = cap * a_in - p_t * a_out
            if valve:
                psi, p_s = self.valve[1], self.valve[2]
                fm_max = min(fm_max, cap * (a_in + psi * a_out) - p_s * a_out)
                # The actuator's relief R bounds both chambers where the valve modulates.
                r = self.relief
                upper = min(r * a_in - p_t * a_out, r * (a_in + psi * a_out) - p_s * a_out)
                lower = max(
                    p_t * a_in - r * a_out, (p_s - r) * (a_in + psi * a_out) / psi - p_s * a_out
                )
                f_lo, f_hi = _inverse_friction(lower, self.eta), _inverse_friction(upper, self.eta)
                lo, hi = (f_lo * per, f_hi * per) if way > 0 else (-f_hi * per, -f_lo * per)
                d_lo, d_hi = max(d_lo, lo), min(d_hi, hi)
            f0_max = _inverse_friction(fm_max, self.eta)
            if way > 0:
                d_hi = min(d_hi, f0_max * per)
            else:
                d_lo = max(d_lo, -f0_max * per)
        return d_lo, d_hi


def _section(plant, params, layout, rest, speed, accel, fed, dq, ddq) -> _Section:
    """A load-sensing section of actuator ``layout`` from the hand formulas."""
    pump, flow = fed
    j = layout.column
    size = params.actuator(layout.name)
    section = pump.section(layout.name)
    c = rest.dynamics.drive[:, j]
    relief = size.p_relief_pa if size.p_relief_pa is not None else pump.p_relief_pa
    motor = not isinstance(size, CylinderParams)
    if motor:
        area = size.count * size.displacement_m3 * size.gear_ratio / (2 * math.pi)
        a_p = a_r = area
        p_t, count = 0.0, 1
    else:
        a_p = math.pi * size.bore_m**2 / 4
        a_r = a_p - math.pi * size.rod_m**2 / 4
        p_t, count = size.p_return_pa, size.count
    lever = rest.actuators[layout.name].lever
    push, pull = _force_functions(size)
    # The loaded side's band at the actuator's relief, as for the ideal circuit.
    f_hi, f_lo = max(push(relief), 0.0), min(-pull(relief), 0.0)
    r = np.ones(len(c)) if lever is None else lever
    own_lo = np.where(r >= 0, f_lo * r, f_hi * r).tolist()
    own_hi = np.where(r >= 0, f_hi * r, f_lo * r).tolist()
    alpha = None
    if pump.max_power_w is not None:
        with np.errstate(divide="ignore"):
            alpha = np.where(flow > 0, pump.max_power_w * pump.eta_total / flow, np.inf).tolist()
    valve = section.counterbalance
    return _Section(
        b=(speed.dynamics.drive[:, j] - c).tolist(),
        a=(accel.dynamics.drive[:, j] - c).tolist(),
        c=c.tolist(),
        lever=None if lever is None else lever.tolist(),
        motor=motor,
        a_p=a_p,
        a_r=a_r,
        p_t=p_t,
        count=count,
        eta=size.eta_m,
        relief=relief,
        relief_share=pump.p_relief_pa - pump.margin_pa,
        margin=pump.margin_pa,
        alpha=alpha,
        valve=None if valve is None else (valve.side, valve.pilot_ratio, valve.setting_pa),
        own=(own_lo, own_hi),
        ways=_directions(dq[:, j], ddq[:, j]),
    )
