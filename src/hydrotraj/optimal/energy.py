"""The least-energy timing of a path for a given duration: a dynamic programme in the phase
plane, confirmed by the normal verdict.

The pumps' shaft energy of a traversal is E = ∫ Σ P_pump dt, P = p_pump Q / η_total, with
the drives a(s) s̈ + b(s) ṡ² + c(s) and the flows F(s) ṡ on the path
(:mod:`hydrotraj.physics.phase`), so on a grid of the path s_0 … s_K, with the path speed
ṡ on levels v_0 = 0 < v_1 < … < v_M, a stage from (s_k, v_i) to (s_{k+1}, v_j) has the
constant path acceleration u = (v_j² − v_i²) / (2 Δs) (the form a grid time law has), takes
Δt = 2 Δs / (v_i + v_j) and costs ½ (P(s_k, v_i, u) + P(s_{k+1}, v_j, u)) Δt; it is
admissible where every limit holds at both its ends: the drive bands (actuator and pump
pressures) and further rows of the limit kinds, the speed bounds (pump flow, joint speeds)
and each pump's power, p_pump Q / η ≤ P_max, exactly. The pumps' pressures come from their
circuits (:meth:`Circuit.section_pressure`, :meth:`Circuit.pressure`), so load sensing's
maximum over the moving sections, its standby and its counterbalance valves count.

The duration is held as a constraint, not by a multiplier (the energy against the time is not
convex: a multiplier would jump over the durations between two of its solutions): a forward
pass over the stages keeps, per grid point, level and bin of the time taken so far (the
target over :data:`TIME_BINS`), the least energy that reaches it and that path's exact time,
dropping paths that could no longer finish in time; the least-energy path within the target
is then stretched uniformly to it (by less than a bin) and judged by the verdict densely
(:func:`~hydrotraj.optimal.solve.confirmed`: 20 instants per grid step, both sides of each);
where a limit is exceeded between the grid points it is stretched further, and the duration
reported is the one that passed.

The levels are of the pumps' flow F(s) ṡ, evenly spaced up to ``LEVEL_TOP`` / T times the
largest flow per unit path speed: a motion at constant flow (a coast) is on one level, while
levels of ṡ would make the speed ripple between two of them, and every rise of it costs its
kinetic energy where braking is throttled. A transition changes the level by at most
:data:`BAND`. The energy converges slowly, about as the square root of the step (tests: a
single slew against its closed-form optimum, 8 %, 5.7 %, 4.2 %, 2.8 % above it at 20, 40,
80, 160 steps with 10 levels and 6 time bins per step; the default is 40): the motion found
is a feasible one within a few per cent of the least energy, never below it, and its energy
the verdict's.

Shapes: grid (G,); levels (G, M+1); a stage's transitions (P,).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from hydrotraj import limits
from hydrotraj.limits.path import AlongPath, Rows
from hydrotraj.motion.path import JointPath
from hydrotraj.optimal.solve import PRE_STRETCH, Optimal, Profile, confirmed
from hydrotraj.physics.phase import PathDynamics, path_dynamics
from hydrotraj.plant.params import Params
from hydrotraj.plant.plant import Plant

INTERVALS = 40
"""Uniform grid steps of the programme (the path points, q'' jumps and turning points added).
A level of ṡ² between two grid points' best values costs a path acceleration error of
Δx / (2 Δs), and a pulse of drive it cannot give back (an overrunning load's energy is
throttled): the levels must be fine against the steps (:data:`LEVELS`)."""
LEVELS = 400
"""Levels of ṡ above rest, evenly spaced."""
FLOW_FLOOR = 0.05
"""Near the rest-to-rest ends the levels' flow per unit path speed is held at this share of
its largest (the levels are then of ṡ there)."""
BAND = 40
"""A transition changes the level by at most this many (a larger change within one step
would need more path acceleration than a machine has: the transitions at the band's edge
are counted in the run's method, and none should be used)."""
LEVEL_TOP = 4.0
"""The highest level of ṡ is this over T: a rest-to-rest profile peaks at a few times the
mean path speed 1/T."""
TIME_BINS = 240
"""Bins of the time taken so far that the programme keeps a path per (see
:meth:`Programme.within`)."""


@dataclass(frozen=True, eq=False)
class Stage:
    """The admissible transitions of one stage, (P,) each: from level ``start`` to level
    ``end``, their energy (J) and time (s)."""

    start: np.ndarray
    end: np.ndarray
    energy: np.ndarray
    time: np.ndarray


@dataclass(frozen=True, eq=False)
class Programme:
    """A path's stages on a grid: the admissible transitions of each between the levels of
    ṡ², with their energy and time.

    Attributes:
        grid: (G,) path parameters; levels: (G, M+1) ṡ² (1/s²) of each level at each
            point, the first 0.
        stages: (G−1,) the admissible transitions of each stage.
        free_ends: True where every joint is at rest at both ends of the path whatever ṡ
            (q'(0) = q'(1) = 0, as the task's profiles are): the path speed may start and end
            at any level.
    """

    grid: np.ndarray
    levels: np.ndarray
    stages: tuple[Stage, ...]
    free_ends: bool = False

    def _start(self) -> np.ndarray:
        start = np.full(self.levels.shape[1], np.inf)
        start[: self.levels.shape[1] if self.free_ends else 1] = 0.0
        return start

    def _end(self) -> np.ndarray:
        end = np.full(self.levels.shape[1], np.inf)
        end[: self.levels.shape[1] if self.free_ends else 1] = 0.0
        return end

    def fastest(self) -> float:
        """The shortest time (s) of a rest-to-rest path through the levels (inf: none)."""
        time = self._start()
        for stage in self.stages:
            reached = np.full(self.levels.shape[1], np.inf)
            np.minimum.at(reached, stage.end, time[stage.start] + stage.time)
            time = reached
        return float(np.min(time + self._end()))

    def within(
        self, duration_s: float, bins: int = TIME_BINS
    ) -> tuple[np.ndarray, float, float] | None:
        """The levels (G,) of the rest-to-rest path least in energy among those that take at
        most ``duration_s``, with its energy (J) and time (s); None where none does.

        Each state (grid point, level) keeps, per bin of ``duration_s`` / ``bins`` of the time
        taken so far, the least energy that reaches it and that path's exact time (the bins
        decide only which of two paths is kept: times are never rounded), so the duration is
        held without a multiplier (energy against time is not convex: a multiplier jumps
        over the durations between two of its solutions)."""
        size, count = self.levels.shape[1], len(self.stages)
        width = duration_s / bins
        # The least time still needed from each grid point on: paths that could not finish
        # in time are dropped as they are found.
        rest = [self._end()]
        for stage in reversed(self.stages):
            needed = np.full(size, np.inf)
            np.minimum.at(needed, stage.start, stage.time + rest[-1][stage.end])
            rest.append(needed)
        rest.reverse()
        start = np.flatnonzero(np.isfinite(self._start()))
        level, cost, taken = start, np.zeros(len(start)), np.zeros(len(start))
        parents = []
        for k, stage in enumerate(self.stages):
            # Every state joined with every transition that leaves its level.
            order = np.argsort(level, kind="stable")
            level, cost, taken = level[order], cost[order], taken[order]
            first = np.searchsorted(level, np.arange(size), side="left")
            many = np.searchsorted(level, np.arange(size), side="right") - first
            per = many[stage.start]
            pair = np.repeat(np.arange(len(stage.start)), per)
            offset = np.arange(len(pair)) - np.repeat(np.cumsum(per) - per, per)
            source = first[stage.start][pair] + offset
            when = taken[source] + stage.time[pair]
            here = cost[source] + stage.energy[pair]
            target = stage.end[pair]
            keep = when + rest[k + 1][target] <= duration_s * (1 + 1e-12)
            source, when, here, target = source[keep], when[keep], here[keep], target[keep]
            cell = target * bins + np.minimum((when / width).astype(np.int64), bins - 1)
            best = np.full(size * bins, np.inf)
            np.minimum.at(best, cell, here)
            won = here == best[cell]
            cell, index = np.unique(cell[won], return_index=True)
            source, when, here = source[won][index], when[won][index], here[won][index]
            parents.append((level, source))
            level, cost, taken = cell // bins, here, when
        ends = np.arange(len(level)) if self.free_ends else np.flatnonzero(level == 0)
        if len(ends) == 0:
            return None
        at = int(ends[np.argmin(cost[ends])])
        energy, time = float(cost[at]), float(taken[at])
        path = np.zeros(count + 1, dtype=np.int64)
        path[count] = level[at]
        for k in range(count - 1, -1, -1):
            levels_k, source = parents[k]
            at = int(source[at])
            path[k] = levels_k[at]
        return path, energy, time


@dataclass(frozen=True, eq=False)
class LeastEnergy:
    """The least-energy traversal of a path in a target duration, confirmed by the verdict.

    Attributes:
        target_s: the duration asked for.
        optimal: the confirmed motion (law, result, profile, stretch, reason).
        programme_energy_j: the programme's own sum for its profile (before the stretch).
        grid_points, levels: the programme's size.
    """

    target_s: float
    optimal: Optimal
    programme_energy_j: float
    grid_points: int
    levels: int
    reason: str = ""
    comparison: dict[str, float | None] = field(default_factory=dict)

    @property
    def duration_s(self) -> float | None:
        return self.optimal.duration_s

    @property
    def energy_j(self) -> float | None:
        """The pumps' shaft energy of the confirmed motion (J)."""
        return None if self.optimal.result is None else self.optimal.result.energy.shaft_j

    def to_dict(self) -> dict:
        """The JSON form (energies in kJ)."""
        energy = None if self.optimal.result is None else self.optimal.result.energy.to_dict()
        return {
            "objective": "energy",
            "target_duration_s": self.target_s,
            "duration_s": self.duration_s,
            "feasible": self.duration_s is not None,
            "reason": self.reason or self.optimal.reason,
            "pump_energy_kj": None if self.energy_j is None else self.energy_j / 1e3,
            "energy": energy,
            "compared_pump_energy_kj": {
                name: None if value is None else value / 1e3
                for name, value in self.comparison.items()
            },
            "method": {
                "solver": "dynamic programme over (s, path speed, time taken), confirmed by "
                "the verdict",
                "grid_points": self.grid_points,
                "levels": self.levels,
                "programme_energy_kj": self.programme_energy_j / 1e3,
                "stretch": self.optimal.stretch,
            },
        }


def programme(
    plant: Plant,
    params: Params,
    path: JointPath,
    duration_s: float,
    intervals: int = INTERVALS,
    levels: int = LEVELS,
) -> Programme:
    """Every stage's admissible transitions on a uniform grid of ``path`` (see the module
    docstring), with the path points, the jumps of q'' and the joints' turning points in it."""
    uniform = np.linspace(0.0, 1.0, intervals + 1)
    grid = np.unique(np.concatenate([uniform, path.fractions, path.jumps, reversals(path)]))
    grid = grid[np.r_[True, np.diff(grid) > 1e-12]]
    grid[-1] = 1.0
    q, dq, ddq = path.evaluate(grid)
    pd = path_dynamics(plant, params, grid, q, dq, ddq)
    along = AlongPath(plant, params, 1.0, pd)
    bands, rows = limits.path_constraints(along)
    x_max = limits.speed_limit(along)
    # The levels are of the pumps' flow, Q = F(s) ṡ (F the flow per unit path speed, held
    # above a floor near the rest-to-rest ends where it vanishes): a motion at constant
    # flow (a coast at constant joint speeds) is then on one level, and a level between two
    # of the optimum's values makes no ripple of the speed, each rise of which would cost
    # its kinetic energy.
    flow = np.sum([pd.pump_flow[c.name] for c in pd.circuits], axis=0)
    per = np.maximum(flow, FLOW_FLOOR * float(np.max(flow)))
    top = LEVEL_TOP / duration_s * float(np.max(per))
    level = np.linspace(0.0, top, levels + 1)
    points = _Points(pd, bands, rows, x_max)
    # Each level leads to its neighbours within the band: a larger change of flow within
    # one step would need a path acceleration beyond what the limits allow.
    shift = np.arange(-BAND, BAND + 1)
    start_level = np.repeat(np.arange(levels + 1)[:, None], len(shift), axis=1)
    end_level = start_level + shift[None, :]
    inside = (end_level >= 0) & (end_level <= levels)
    end_level = np.clip(end_level, 0, levels)
    x_at = (level[None, :] / per[:, None]) ** 2  # (G, M+1) ṡ² of each level at each point
    stages = []
    for k in range(len(grid) - 1):
        step = grid[k + 1] - grid[k]
        x0, x1 = x_at[k][start_level], x_at[k + 1][end_level]
        v0, v1 = np.sqrt(x0), np.sqrt(x1)
        u = (x1 - x0) / (2.0 * step)
        with np.errstate(divide="ignore"):
            dt = np.where(v0 + v1 > 0, 2.0 * step / (v0 + v1), np.inf)
        p0, ok0 = points.power(k, u, x0, v0, side=0)
        p1, ok1 = points.power(k + 1, u, x1, v1, side=1)
        ok = inside & ok0 & ok1 & np.isfinite(dt)
        energy = 0.5 * (p0[ok] + p1[ok]) * dt[ok]
        stages.append(Stage(start_level[ok], end_level[ok], energy, dt[ok]))
    ends = np.abs(np.concatenate([dq[:1], dq[-1:]]))
    at_rest = bool(np.all(ends <= 1e-9 * max(float(np.max(np.abs(dq))), 1e-300)))
    return Programme(grid, x_at, tuple(stages), free_ends=at_rest)


def reversals(path: JointPath, samples: int = 4000) -> np.ndarray:
    """(R,) the values of s inside the path where a joint's q'(s) changes sign (to 1e-12 by
    bisection): a section's direction, so its inlet side and its pressure, jumps there, and a
    stage that spanned it would average across the jump."""
    s = np.linspace(0.0, 1.0, samples + 1)
    dq = path.evaluate(s)[1]
    found = []
    for j in range(dq.shape[1]):
        # Round-off about zero at the rest-to-rest ends is no turn.
        real = np.abs(dq[:, j]) > 1e-9 * max(float(np.max(np.abs(dq[:, j]))), 1e-300)
        turns = (dq[:-1, j] * dq[1:, j] < 0) & real[:-1] & real[1:]
        for i in np.flatnonzero(turns):
            lo, hi = float(s[i]), float(s[i + 1])
            sign = np.sign(dq[i, j])
            while hi - lo > 1e-12:
                mid = 0.5 * (lo + hi)
                if np.sign(path.evaluate(np.array([mid]))[1][0, j]) == sign:
                    lo = mid
                else:
                    hi = mid
            found.append(0.5 * (lo + hi))
    return np.array(found)


@dataclass(frozen=True, eq=False)
class _Points:
    """The limits at the grid points, and the pumps' power there at (u, ṡ²)."""

    pd: PathDynamics
    bands: dict[str, tuple[np.ndarray, np.ndarray]]
    rows: Rows
    x_max: np.ndarray

    def power(
        self, k: int, u: np.ndarray, x: np.ndarray, speed: np.ndarray, side: int
    ) -> tuple[np.ndarray, np.ndarray]:
        """Every pump's input power together (W) at point k for the transitions' (u, x) (and
        ṡ), as the stage that starts there (``side`` 0) or ends there (1) sees it (a section
        that turns at k has its inlet on the other side after), and whether every limit
        holds there (on both sides)."""
        pd = self.pd
        ok = x <= self.x_max[k] * (1 + 1e-12)
        drives = {}
        for model in pd.models:
            j = model.layout.column
            drive = pd.a[k, j] * u + pd.b[k, j] * x + pd.c[k, j]
            drives[model.name] = drive
            if model.name in self.bands:
                lo, hi = self.bands[model.name]
                ok &= (drive >= lo[k]) & (drive <= hi[k])
        rows = self.rows
        if rows.a.shape[1]:
            ra, rb, rc = rows.a[k], rows.b[k], rows.c[k]
            ok &= np.all(ra * u[..., None] + rb * x[..., None] + rc <= 1e-12, axis=-1)
        total = np.zeros(u.shape)
        models = {m.name: m for m in pd.models}
        for circuit in pd.circuits:
            both, seen = [], []
            for name in circuit.feeds:
                model = models[name]
                unit, size = pd.unit[name], drives[name].size
                lever = None if unit.lever is None else np.full(size, unit.lever[k])
                way = pd.direction(model.layout.column)[:, k]
                drive = drives[name].ravel()
                both.append(circuit.section_pressure(model, drive, lever, _ways(way, size)))
                one = np.array([way[side], way[side]])
                seen.append(circuit.section_pressure(model, drive, lever, _ways(one, size)))
            checked = circuit.pressure(np.array(both)).reshape(u.shape)
            pressure = circuit.pressure(np.array(seen)).reshape(u.shape)
            flow = pd.pump_flow[circuit.name][k] * speed
            ok &= circuit.power(checked, flow) <= circuit.max_power_w * (1 + 1e-12)
            ok &= checked <= circuit.relief_pa * (1 + 1e-12)
            total = total + circuit.power(pressure, flow)
        return total, ok & np.isfinite(total)


def _ways(direction: np.ndarray, size: int) -> np.ndarray:
    """(2, size) one point's (2,) direction for ``size`` transitions."""
    return np.repeat(np.asarray(direction, dtype=float)[:, None], size, axis=1)


def least_energy(
    plant: Plant,
    params: Params,
    path: JointPath,
    duration_s: float,
    sample_rate_hz: float,
    intervals: int = INTERVALS,
    levels: int = LEVELS,
    bins: int = TIME_BINS,
) -> LeastEnergy:
    """The least-energy traversal of ``path`` in ``duration_s`` (see the module docstring);
    ``intervals``, ``levels`` and ``bins`` the programme's size (the error falls with each)."""
    prog = programme(plant, params, path, duration_s, intervals, levels)
    empty = Profile(prog.grid, None, "")

    def none(reason: str) -> LeastEnergy:
        optimal = Optimal(None, None, empty, reason=reason)
        return LeastEnergy(duration_s, optimal, math.nan, len(prog.grid), levels, reason)

    fastest = prog.fastest()
    if not math.isfinite(fastest):
        return none("no traversal of the path on the programme's speed levels meets every limit")
    if fastest > duration_s:
        return none(
            f"{duration_s:g} s is shorter than the fastest traversal on the programme's grid "
            f"({fastest:.3f} s): ask for a longer duration (optimize gives the shortest)"
        )
    found = prog.within(duration_s, bins)
    assert found is not None  # the fastest path is within the duration
    path_levels, energy, time = found
    x = prog.levels[np.arange(len(prog.grid)), path_levels]
    # Stretched to the target (within a time bin of it; the confirmation's own 1e-5 stretch
    # included).
    k = duration_s / (time * PRE_STRETCH)
    profile = Profile(prog.grid, x / (k * k), "")
    optimal = confirmed(plant, params, path, profile, sample_rate_hz)
    return LeastEnergy(duration_s, optimal, energy, len(prog.grid), levels)
