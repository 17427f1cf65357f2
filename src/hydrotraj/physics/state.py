"""What a machine does along a trajectory: motion, joint forces, actuator and pump demand.

:func:`demand_along` runs the physics stages in order (couplings, batched RNEA, actuators,
circuits) and returns a :class:`PlantState` that the limits judge. It reads nothing but its
arguments and keeps nothing: the same plant, parameters and trajectory give the same state.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from hydrotraj.motion.trajectory import Trajectory
from hydrotraj.physics.actuators import ActuatorDemand, ActuatorModel, actuator_models
from hydrotraj.physics.circuits import Circuit, PumpDemand, Section, circuit_models
from hydrotraj.physics.dynamics import DynamicsResult, inverse_dynamics
from hydrotraj.plant.kinematics import BodyPoint
from hydrotraj.plant.linkage import LinkageError
from hydrotraj.plant.params import LoadParams, Params, load_point
from hydrotraj.plant.plant import Plant


@dataclass(frozen=True, eq=False)
class PlantState:
    """The machine along a trajectory at N samples (SI).

    Attributes:
        trajectory: the independent joints' motion, t (N,) and q/qd/qdd (N, n_ind).
        q, qd, qdd: (N, nq) every joint, coupled ones filled in.
        dynamics: tau, tau_static (N, nv), drive, drive_static (N, n_ind), wrenches.
        models: the actuators at their parameters, relief pressures resolved.
        circuits: each pump with the actuators it feeds, at its parameters.
        actuators, pumps: demand series by name.
        params: the parameters the state was computed with.
        load_point: the load point on its link (the load's centre of mass, or the load
            link's origin for the bare machine: what the path points are for); its position
            and velocity are computed when first asked for (they cost ~40 % of an evaluation).
        potential: (2, 2) potential energy (J) at the first and last sample (rows), of the
            machine with its load and of the load alone (columns), by Pinocchio.
        fed: every actuator as its circuit sees it (:meth:`sections`).
    """

    trajectory: Trajectory
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    dynamics: DynamicsResult
    models: tuple[ActuatorModel, ...]
    circuits: tuple[Circuit, ...]
    actuators: dict[str, ActuatorDemand]
    pumps: dict[str, PumpDemand]
    params: Params
    load_point: BodyPoint
    potential: np.ndarray
    fed: dict[str, Section]

    def __repr__(self) -> str:
        return f"<PlantState {len(self.trajectory.t)} samples, {len(self.models)} actuators>"

    @property
    def t(self) -> np.ndarray:
        return self.trajectory.t

    def sections(self) -> dict[str, Section]:
        """Every actuator as a circuit sees it (model, demand, drive, rate, direction)."""
        return self.fed

    @cached_property
    def _load_motion(self) -> tuple[np.ndarray, np.ndarray]:
        return self.load_point.motion(self.q, self.qd)

    @property
    def load_position(self) -> np.ndarray:
        """(N, 3) the load point in the base frame (m)."""
        return self._load_motion[0]

    @property
    def load_velocity(self) -> np.ndarray:
        """(N, 3) the load point's velocity in the base frame (m/s)."""
        return self._load_motion[1]


def load_body_point(plant: Plant, load: LoadParams | None) -> BodyPoint:
    """The load point (the load's centre of mass, or the load link's origin) on its joint."""
    link = plant.chain.links[plant.load_link]
    local = link.placement.act(np.asarray(load_point(load), dtype=float))
    return BodyPoint(plant.fixed_chain, link.joint, local, np.array(link.placement.translation))


def linkage_motion(
    plant: Plant, trajectory: Trajectory, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray
) -> list[tuple[int, int, np.ndarray]]:
    """Fill in the linkages' bracket joints of (N, nq) q, qd, qdd in place from the
    independent joints' motion; return (column, bracket index, φ'(q) (N,)) for the drive.

    Raises:
        LinkageError: a loop that does not close, with the sample's time and pose.
    """
    slopes = []
    for linkage in plant.linkages:
        j = linkage.column
        try:
            state = linkage.geometry.solve(trajectory.q[:, j])
        except LinkageError as err:
            t = float(trajectory.t[err.sample])
            joint = plant.independent_names[j]
            angle = float(np.degrees(trajectory.q[err.sample, j]))
            raise LinkageError(
                f"actuators.{linkage.actuator}.linkage",
                err.sample,
                f"{err.reason} (at t = {t:.3f} s, {joint} {angle:.2f} deg)",
            ) from None
        rate, accel = trajectory.qd[:, j], trajectory.qdd[:, j]
        for index, motion in ((linkage.rocker, state.rocker), (linkage.coupler, state.coupler)):
            q[:, index] = motion.angle
            qd[:, index] = motion.slope * rate
            qdd[:, index] = motion.curvature * rate * rate + motion.slope * accel
            slopes.append((j, index, motion.slope))
    return slopes


def drive_reduction(
    plant: Plant, slopes: list[tuple[int, int, np.ndarray]]
) -> Callable[[np.ndarray], np.ndarray]:
    """(N, nv) joint forces -> (N, n_ind) drives: the couplings' Gᵀ tau, and by virtual work a
    bracket's joint force reaching its linkage's joint through φ'(q)."""

    def reduce(tau: np.ndarray) -> np.ndarray:
        drive = plant.coupling.drive(tau)
        for column, index, slope in slopes:
            drive[:, column] += slope * tau[:, index]
        return drive

    return reduce


def demand_along(
    plant: Plant,
    params: Params,
    trajectory: Trajectory,
    wrenches: bool = False,
    along_motion: bool = True,
) -> PlantState:
    """Joint forces and hydraulic demand of the plant along the trajectory.

    ``along_motion``: the samples follow one another along a motion, so a dead point between
    two of them is put on one; False for samples that are separate poses (a load chart's
    grid), each judged as it is."""
    coupling = plant.coupling
    q = coupling.full(trajectory.q)
    qd = coupling.full_rate(trajectory.qd)
    qdd = coupling.full_rate(trajectory.qdd)
    slopes = linkage_motion(plant, trajectory, q, qd, qdd)

    reduce = drive_reduction(plant, slopes)
    dyn = inverse_dynamics(plant, params.load, q, qd, qdd, wrenches=wrenches, reduce=reduce)
    models = actuator_models(plant, params)
    actuators = {}
    for model in models:
        j = model.layout.column
        actuators[model.name] = model.demand(
            trajectory.q[:, j],
            trajectory.qd[:, j],
            dyn.drive[:, j],
            dyn.drive_static[:, j],
            along_motion=along_motion,
        )
    circuits = circuit_models(plant, params)
    sections = fed_sections(models, actuators, dyn.drive, trajectory.qd, trajectory.qdd)
    for circuit in circuits:
        changed = circuit.actuator_demands(sections)
        actuators |= changed
        sections |= {name: sections[name].with_demand(d) for name, d in changed.items()}
    pumps = {circuit.name: circuit.demand(sections) for circuit in circuits}
    point = load_body_point(plant, params.load)
    potential = potential_energy(plant, params.load, q)
    return PlantState(
        trajectory,
        q,
        qd,
        qdd,
        dyn,
        models,
        circuits,
        actuators,
        pumps,
        params,
        point,
        potential,
        sections,
    )


def fed_sections(
    models: tuple[ActuatorModel, ...],
    demands: dict[str, ActuatorDemand],
    drive: np.ndarray,
    rate: np.ndarray,
    accel: np.ndarray | None,
) -> dict[str, Section]:
    """Every actuator as a circuit sees it: its model, demand, and its joint's (N,) drive,
    rate and direction (columns of (N, n_ind) ``drive``, ``rate`` and ``accel``: q̇ and q̈,
    or along a path q'(s) and q''(s))."""
    sections = {}
    for m in models:
        j = m.layout.column
        along = None if accel is None else accel[:, j]
        sections[m.name] = Section(m, demands[m.name], drive[:, j], rate[:, j], along)
    return sections


def potential_energy(plant: Plant, load: LoadParams | None, q: np.ndarray) -> np.ndarray:
    """(2, 2) the potential energy (J) at the first and last of (N, nq) configurations
    (rows), of the machine with its load and of the load alone (columns), by Pinocchio:
    the load's is the loaded model's less the bare machine's."""
    import pinocchio as pin

    ends = q[[0, -1]]
    energy = np.zeros((2, 2))
    models = [plant.loaded_model(load)] + ([plant.loaded_model(None)] if load is not None else [])
    for column, loaded in enumerate(models):
        for row, qi in enumerate(ends):
            energy[row, column] = pin.computePotentialEnergy(loaded.model, loaded.data, qi)
    if load is not None:
        energy[:, 1] = energy[:, 0] - energy[:, 1]
    return energy
