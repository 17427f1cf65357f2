"""The hydraulic circuits: one module per type (see :mod:`.base` for the seam).

:data:`CIRCUIT_TYPES` is the one list of them; :func:`circuit_models` builds a plant's
circuits at its parameters.
"""

from __future__ import annotations

from hydrotraj.physics.circuits.base import POWER_TERMS, Circuit, PumpDemand, Section
from hydrotraj.physics.circuits.ideal import IdealCircuit
from hydrotraj.physics.circuits.load_sensing import LoadSensingCircuit
from hydrotraj.plant.params import Params
from hydrotraj.plant.plant import Plant

CIRCUIT_TYPES: dict[str, type[Circuit]] = {
    kind.type: kind for kind in (IdealCircuit, LoadSensingCircuit)
}
"""Every circuit type, by its name in the machine file."""


def circuit_models(plant: Plant, params: Params) -> tuple[Circuit, ...]:
    """Every pump of the plant with the actuators it feeds, at these parameters (in the
    plant's order)."""
    return tuple(
        CIRCUIT_TYPES[params.pump(layout.name).type](layout, params.pump(layout.name))
        for layout in plant.pumps
    )


__all__ = [
    "CIRCUIT_TYPES",
    "POWER_TERMS",
    "Circuit",
    "IdealCircuit",
    "LoadSensingCircuit",
    "PumpDemand",
    "Section",
    "circuit_models",
]
