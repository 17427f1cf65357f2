"""What a machine does along a trajectory: motion, joint forces, actuator and pump demand.

:func:`demand_along` runs the physics stages in order (couplings, batched RNEA, actuators,
pumps) and returns a :class:`PlantState` that the limits judge. It reads nothing but its
arguments and keeps nothing: the same plant, parameters and trajectory give the same state.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hydrotraj.motion.trajectory import Trajectory
from hydrotraj.physics.actuators import ActuatorDemand, ActuatorModel, actuator_models
from hydrotraj.physics.dynamics import DynamicsResult, inverse_dynamics
from hydrotraj.physics.pumps import PumpDemand, pump_demand
from hydrotraj.plant.params import Params
from hydrotraj.plant.plant import Plant


@dataclass(frozen=True, eq=False)
class PlantState:
    """The machine along a trajectory at N samples (SI).

    Attributes:
        trajectory: the independent joints' motion, t (N,) and q/qd/qdd (N, n_ind).
        q, qd, qdd: (N, nq) every joint, coupled ones filled in.
        dynamics: tau, tau_static (N, nv), drive, drive_static (N, n_ind), wrenches.
        models: the actuators at their parameters, relief pressures resolved.
        actuators, pumps: demand series by name.
        params: the parameters the state was computed with.
    """

    trajectory: Trajectory
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    dynamics: DynamicsResult
    models: tuple[ActuatorModel, ...]
    actuators: dict[str, ActuatorDemand]
    pumps: dict[str, PumpDemand]
    params: Params

    @property
    def t(self) -> np.ndarray:
        return self.trajectory.t


def demand_along(
    plant: Plant, params: Params, trajectory: Trajectory, wrenches: bool = False
) -> PlantState:
    """Joint forces and hydraulic demand of the plant along the trajectory."""
    coupling = plant.coupling
    q = coupling.full(trajectory.q)
    qd = coupling.full_rate(trajectory.qd)
    qdd = coupling.full_rate(trajectory.qdd)
    dyn = inverse_dynamics(plant, params.load, q, qd, qdd, wrenches=wrenches)
    models = actuator_models(plant, params)
    actuators = {}
    for model in models:
        j = model.layout.column
        actuators[model.name] = model.demand(
            trajectory.q[:, j], trajectory.qd[:, j], dyn.drive[:, j]
        )
    pumps = {
        layout.name: pump_demand(params.pump(layout.name), layout.feeds, actuators)
        for layout in plant.pumps
    }
    return PlantState(trajectory, q, qd, qdd, dyn, models, actuators, pumps, params)
