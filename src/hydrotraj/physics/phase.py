"""The machine along a geometric path, as functions of the path speed and acceleration.

On a path q(s) traversed with path speed ṡ and acceleration s̈, the joints move with
qd = q'(s) ṡ and qdd = q''(s) ṡ² + q'(s) s̈, and the drives are exactly

    drive(s) = a(s) s̈ + b(s) ṡ² + c(s),

with c the static drive (RNEA at rest), a = RNEA(q, 0, q') − c (the inertia along the path)
and b = RNEA(q, q', q'') − c (the path's curvature and the velocity-product forces). Every
actuator flow is (flow at ṡ = 1) · ṡ, its direction fixed by the sign of q'(s). Three batched
RNEA passes over the grid give everything the time-optimal parameterization needs; the
physics is the same as the verdict's (:mod:`hydrotraj.physics.state`): the same couplings,
linkage brackets, actuator models and pump sums.

Shapes: s (G,); a, b, c (G, n_ind); per actuator and pump series (G,).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hydrotraj.motion.trajectory import Trajectory
from hydrotraj.physics.actuators import ActuatorDemand, ActuatorModel, actuator_models
from hydrotraj.physics.circuits import Circuit, circuit_models
from hydrotraj.physics.circuits.chambers import directions
from hydrotraj.physics.dynamics import dynamics_of
from hydrotraj.physics.state import drive_reduction, fed_sections, linkage_motion
from hydrotraj.plant.params import Params
from hydrotraj.plant.plant import Plant


@dataclass(frozen=True, eq=False)
class PathMotion:
    """Where a path goes and its flows per unit path speed, at G points (SI): what every
    speed bound needs (no dynamics).

    Attributes:
        s: (G,) path parameters.
        q: (G, n_ind) joint positions; dq: (G, n_ind) q'(s) (rad or m per unit s).
        models: the actuators at their parameters, relief pressures resolved.
        circuits: each pump with the actuators it feeds, at its parameters.
        pump_flow: per pump, its flow at ṡ = 1 (m³/s per 1/s), (G,).
        ddq: (G, n_ind) q''(s), or None where only speeds are asked.
    """

    s: np.ndarray
    q: np.ndarray
    dq: np.ndarray
    models: tuple[ActuatorModel, ...]
    circuits: tuple[Circuit, ...]
    pump_flow: dict[str, np.ndarray]
    ddq: np.ndarray | None

    def direction(self, column: int) -> np.ndarray:
        """(2, G) the direction of motion of q_ind column ``column`` just after and just
        before each point (:func:`~hydrotraj.physics.circuits.chambers.directions`)."""
        accel = None if self.ddq is None else self.ddq[:, column]
        return directions(self.dq[:, column], accel)


@dataclass(frozen=True, eq=False)
class PathDynamics(PathMotion):
    """Drive coefficients along a path at G grid points besides its motion (SI).

    Attributes:
        a, b, c: (G, n_ind) drive = a s̈ + b ṡ² + c (N·m or N; s̈ in 1/s², ṡ² in 1/s²).
        unit: per actuator, its demand at ṡ = 1, s̈ = 0: flow (m³/s per 1/s), lever, and the
            band it delivers at its relief pressure (drive_min, drive_max; (G,) each).
    """

    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    unit: dict[str, ActuatorDemand]


def path_dynamics(
    plant: Plant,
    params: Params,
    s: np.ndarray,
    q: np.ndarray,
    dq: np.ndarray,
    ddq: np.ndarray,
    t: np.ndarray | None = None,
) -> PathDynamics:
    """The drive coefficients along a path from its (G, n_ind) q, q', q'' at (G,) ``s``.

    Args:
        t: (G,) instants to name in a linkage error (default s): those of the task's timing.

    Raises:
        LinkageError: a four-bar loop that does not close at a grid point.
    """
    t = s if t is None else t
    rest = np.zeros_like(q)
    static = _drives(plant, params, t, q, rest, rest)
    speed = _drives(plant, params, t, q, dq, ddq) - static
    accel = _drives(plant, params, t, q, rest, dq) - static
    models = actuator_models(plant, params)
    unit = {}
    for model in models:
        j = model.layout.column
        unit[model.name] = model.demand(
            q[:, j], dq[:, j], speed[:, j] + static[:, j], along_motion=True
        )
    circuits = circuit_models(plant, params)
    # The circuit's valves (a counterbalance valve) change the bands as along a motion: the
    # direction is q'(s)'s, fixed whatever the path speed.
    sections = fed_sections(models, unit, speed + static, dq, ddq)
    for circuit in circuits:
        changed = circuit.actuator_demands(sections)
        unit |= changed
        sections |= {name: sections[name].with_demand(d) for name, d in changed.items()}
    flows = _pump_flows(circuits, {name: demand.flow for name, demand in unit.items()})
    return PathDynamics(s, q, dq, models, circuits, flows, ddq, accel, speed, static, unit)


def _drives(
    plant: Plant, params: Params, t: np.ndarray, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray
) -> np.ndarray:
    """(G, n_ind) drives at (G, n_ind) independent q, qd, qdd: one batched RNEA pass."""
    motion = Trajectory.from_arrays(t, q, qd, qdd)
    coupling = plant.coupling
    q_all = coupling.full(q)
    qd_all, qdd_all = coupling.full_rate(qd), coupling.full_rate(qdd)
    slopes = linkage_motion(plant, motion, q_all, qd_all, qdd_all)
    tau = dynamics_of(plant, params.load).rnea(q_all, qd_all, qdd_all)
    return drive_reduction(plant, slopes)(tau)


def _pump_flows(
    circuits: tuple[Circuit, ...], flows: dict[str, np.ndarray]
) -> dict[str, np.ndarray]:
    return {c.name: c.flow(np.array([flows[name] for name in c.feeds])) for c in circuits}


def path_motion(
    plant: Plant, params: Params, s: np.ndarray, q: np.ndarray, dq: np.ndarray
) -> PathMotion:
    """The path's motion at (G,) ``s`` from its (G, n_ind) q and q'(s), with every pump's
    flow at ṡ = 1 (m³/s per 1/s): flows need no dynamics."""
    models = actuator_models(plant, params)
    zero = np.zeros(len(q))
    flows = {}
    for model in models:
        j = model.layout.column
        flows[model.name] = model.demand(q[:, j], dq[:, j], zero).flow
    circuits = circuit_models(plant, params)
    return PathMotion(s, q, dq, models, circuits, _pump_flows(circuits, flows), None)
