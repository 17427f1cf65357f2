"""What the machine does when a load-sensing pump cannot deliver the flow its motion commands.

The verdict of the commanded motion says that a pump's flow is exceeded; a load-sensing
circuit does not fail there, it shares the flow (its :meth:`Circuit.shares
<hydrotraj.physics.circuits.Circuit.shares>`), and the motion that results is computed here
from the commanded motion's demand:

- **flow sharing** (post-compensated sections): every section of the pump gets the same
  fraction φ = Q_max / Q_demand of its flow, so the joints keep their ratios and the load
  stays on its path, later. The path is commanded along itself (the command at a path point
  is the commanded motion's there, as a path-following control or an operator who waits
  gives it), so where φ < 1 the path speed is φ times the commanded one:
  dt_achieved = dτ / φ(τ), τ the commanded instant, integrated by the trapezoid rule over
  the commanded samples; the sections of every other pump are slowed alike (the path
  kept). The achieved cycle time and the delay t_achieved(τ) − τ at each path point follow.
- **priority** (pre-compensated sections): the sections in increasing order of their inlet
  pressure take their flow while the pump has it and the most loaded gets what the others
  leave. Each joint j advances along its own commanded motion at the rate its share allows,
  dτ_j/dt = φ_j(t), φ_j from the flows and inlet pressures the commanded motion has at τ_j
  (each section's valve held open until its joint arrives: the operator's command per
  section); integrated explicitly (forward Euler, half the commanded sample spacing; the
  delays from every step, the series kept at up to 1 000 instants). The joints
  fall out of step, so the load leaves its path: its distance from the commanded path over
  time, in m.

The forces are those of the commanded motion at the progress reached (quasi-static in the
lag: the slower joint's own dynamics are not recomputed). The ideal circuit has no such
behaviour: its verdict is all it says.

Shapes: commanded samples (N,); achieved samples (M,); per joint (M, n_ind); positions (M, 3).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hydrotraj.motion.path import JointPath
from hydrotraj.motion.timelaw import TimeLaw
from hydrotraj.physics.circuits import Circuit
from hydrotraj.plant.plant import Plant
from hydrotraj.result import Result

MAX_STEPS = 200_000
"""Explicit integration steps at most (priority)."""
STEPS_PER_SAMPLE = 2
"""Euler steps per commanded sample spacing (priority)."""
KEPT = 1_000
"""Achieved samples kept at most (priority: every so many steps)."""


@dataclass(frozen=True, eq=False)
class Achieved:
    """The motion a saturated load-sensing pump gives (see the module docstring).

    Attributes:
        mode: ``"flow sharing"`` or ``"priority"``.
        pumps: the pumps that cannot deliver the commanded flow.
        commanded_s: the commanded duration; duration_s: the achieved one (s).
        t: (M,) instants of the achieved motion (s).
        progress: (M, n_ind) how far each joint is along its commanded motion, as the
            commanded instant it is at (s).
        load_position: (M, 3) the load point (m); commanded_position: (M, 3) where the
            commanded motion has it at the same instants (at its end after it).
        path_deviation: (M,) the load point's distance from the commanded load path (m; 0
            with flow sharing).
        point_delays: per path point, when the motion reaches it less when it was commanded
            to (s): with priority, when its last joint does.
    """

    mode: str
    pumps: tuple[str, ...]
    commanded_s: float
    duration_s: float
    t: np.ndarray
    progress: np.ndarray
    load_position: np.ndarray
    commanded_position: np.ndarray
    path_deviation: np.ndarray
    point_delays: dict[str, float]

    @property
    def delay(self) -> np.ndarray:
        """(M,) how far the slowest joint is behind its command (s)."""
        return self.t - np.min(self.progress, axis=1)

    @property
    def max_deviation_m(self) -> float:
        return float(np.max(self.path_deviation))

    def to_dict(self) -> dict:
        """The JSON form (SI)."""
        worst = int(np.argmax(self.path_deviation))
        return {
            "mode": self.mode,
            "pumps": list(self.pumps),
            "commanded_duration_s": self.commanded_s,
            "duration_s": self.duration_s,
            "point_delays_s": self.point_delays,
            "max_delay_s": float(np.max(self.delay)),
            "max_path_deviation_m": self.max_deviation_m,
            "t_max_path_deviation": float(self.t[worst]),
        }


def achieved_motion(plant: Plant, result: Result, path: JointPath, law: TimeLaw) -> Achieved | None:
    """The motion that results where a load-sensing pump cannot deliver the commanded flow of
    ``result`` (``path`` timed by ``law``); None where every pump delivers it or no circuit
    shares flow."""
    shared = _shares(result)
    saturated = {c.name: share for c, share in shared.items() if np.any(share < 1.0)}
    if not saturated:
        return None
    circuits = [c for c in shared if c.name in saturated]
    if all(getattr(c, "flow_sharing", False) for c in circuits):
        return _flow_sharing(plant, result, path, law, saturated)
    return _priority(plant, result, path, law, shared, tuple(saturated))


def _shares(result: Result) -> dict[Circuit, np.ndarray]:
    """Per circuit that shares flow, the (A, N) share each fed section gets along the
    commanded motion."""
    sections = result.state.sections()
    found = {}
    for circuit in result.state.circuits:
        flows, pressures = _demand(circuit, sections)
        share = circuit.shares(flows, pressures)
        if share is not None:
            found[circuit] = share
    return found


def _demand(circuit: Circuit, sections) -> tuple[np.ndarray, np.ndarray]:
    """(A, N) the fed sections' demanded flows and their entries in the pump's pressure (0
    where at rest: they then demand no flow)."""
    fed = [sections[name] for name in circuit.feeds]
    flows = np.array([s.demand.flow for s in fed])
    pressures = np.array(
        [circuit.section_pressure(s.model, s.drive, s.demand.lever, s.direction) for s in fed]
    )
    return flows, np.where(np.isfinite(pressures), pressures, 0.0)


def _flow_sharing(
    plant: Plant, result: Result, path: JointPath, law: TimeLaw, saturated: dict
) -> Achieved:
    t = result.t
    phi = np.min(np.array([share[0] for share in saturated.values()]), axis=0)
    achieved = np.concatenate([[0.0], np.cumsum(0.5 * (1 / phi[1:] + 1 / phi[:-1]) * np.diff(t))])
    progress = np.repeat(t[:, None], result.trajectory.n, axis=1)
    position = result.load_position
    commanded = _commanded_at(result, achieved)
    knots = result.trajectory.knots
    delays = np.interp(knots, t, achieved) - knots
    names = result.trajectory.point_names
    return Achieved(
        "flow sharing",
        tuple(saturated),
        float(t[-1]),
        float(achieved[-1]),
        achieved,
        progress,
        position,
        commanded,
        np.zeros(len(t)),
        {name: float(d) for name, d in zip(names, delays, strict=True)},
    )


def _priority(
    plant: Plant,
    result: Result,
    path: JointPath,
    law: TimeLaw,
    shared: dict[Circuit, np.ndarray],
    saturated: tuple[str, ...],
) -> Achieved:
    t = result.t
    duration = float(t[-1])
    n = result.trajectory.n
    sections = result.state.sections()
    fed = []  # (circuit, [(column, flows (N,), pressures (N,))])
    for circuit in shared:
        flows, pressures = _demand(circuit, sections)
        columns = [sections[name].model.layout.column for name in circuit.feeds]
        fed.append((circuit, columns, flows, pressures))
    spacing = np.diff(t)
    dt = max(float(np.median(spacing[spacing > 0])) / STEPS_PER_SAMPLE, duration / MAX_STEPS)
    tau = np.zeros(n)
    times, steps = [0.0], [tau.copy()]
    while np.any(tau < duration) and len(times) < MAX_STEPS:
        rate = np.ones(n)
        for circuit, columns, flows, pressures in fed:
            at = tau[columns]
            demand = np.array([np.interp(a, t, f) for a, f in zip(at, flows, strict=True)])
            load = np.array([np.interp(a, t, p) for a, p in zip(at, pressures, strict=True)])
            rate[columns] = circuit.shares(demand, load)
        tau = np.minimum(tau + rate * dt, duration)
        times.append(times[-1] + dt)
        steps.append(tau.copy())
    all_t, all_progress = np.array(times), np.array(steps)
    every = max(1, -(-len(times) // KEPT))
    kept = np.unique(np.r_[np.arange(0, len(times), every), len(times) - 1])
    achieved_t, progress = all_t[kept], all_progress[kept]
    position = _load_at(plant, result, path, law, progress)
    commanded = _commanded_at(result, achieved_t)
    deviation = _distance_to_path(position, result.load_position)
    delays = {}
    for name, knot in zip(result.trajectory.point_names, result.trajectory.knots, strict=True):
        reached = np.all(all_progress >= knot - 1e-12, axis=1)
        delays[name] = float(all_t[int(np.argmax(reached))] - knot)
    return Achieved(
        "priority",
        saturated,
        duration,
        float(achieved_t[-1]),
        achieved_t,
        progress,
        position,
        commanded,
        deviation,
        delays,
    )


def _load_at(
    plant: Plant, result: Result, path: JointPath, law: TimeLaw, progress: np.ndarray
) -> np.ndarray:
    """(M, 3) the load point with each joint at its own commanded instant (M, n_ind)."""
    q_ind = np.empty_like(progress)
    for j in range(progress.shape[1]):
        s = law.at(progress[:, j])[0]
        q_ind[:, j] = path.evaluate(s)[0][:, j]
    q = plant.coupling.full(q_ind)
    full = np.zeros((len(q), result.q.shape[1]))
    full[:, : q.shape[1]] = q
    return result.state.load_point.motion(full, np.zeros_like(full))[0]


def _commanded_at(result: Result, t: np.ndarray) -> np.ndarray:
    """(M, 3) the commanded load point at instants ``t`` (its end after the end)."""
    position = result.load_position
    clipped = np.minimum(t, result.t[-1])
    return np.column_stack([np.interp(clipped, result.t, position[:, c]) for c in range(3)])


def _distance_to_path(points: np.ndarray, polyline: np.ndarray, block: int = 256) -> np.ndarray:
    """(M,) each of (M, 3) points' distance from the polyline through (N, 3) vertices."""
    a, b = polyline[:-1], polyline[1:]
    ab = b - a
    length2 = np.maximum(np.sum(ab * ab, axis=1), 1e-300)
    out = np.empty(len(points))
    for start in range(0, len(points), block):
        p = points[start : start + block, None, :]
        u = np.clip(np.sum((p - a) * ab, axis=2) / length2, 0.0, 1.0)
        nearest = a + u[..., None] * ab
        out[start : start + block] = np.min(np.linalg.norm(p - nearest, axis=2), axis=1)
    return out
