"""The energy a motion takes and where it goes: per sample, and integrated over the cycle.

For every pump, its shaft power P = p Q / η_total (the pump limit's own series) is split, each
term from its own formula (:meth:`Circuit.power_split`, :mod:`.circuits.chambers`), into

- per fed actuator (section): the work on the load drive · q̇ (negative where the load
  drives the actuator), the compensator's throttling, the metering edges, the
  counterbalance valve, the return line, the actuator's leakage (η_v) and friction (η_m);
- the pump's own loss p Q (1/η_total − 1).

The terms add up to the shaft power only if the pressure formulas agree with each other (the
force balance of each cylinder, the flows and the pump's pressure), which the tests check
sample by sample and integrated (1e-9 relative). Beside them: the change of potential
energy of the load and of the machine, by Pinocchio (independent of the drives), and the
work of the static (gravity) drives ∫ Σ drive_static · q̇ dt, which equals it.

Integration is the trapezoid rule over the samples: an instant sampled twice (left and
right limits where the acceleration jumps) spans no time, so its two values are each the
end of the interval on their side. Energies in J (reports show kJ); a sample where a power
is not finite (a dead point) makes the sums NaN.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hydrotraj.physics.circuits import POWER_TERMS
from hydrotraj.physics.state import PlantState

LOSS_KINDS = ("compensator", "metering", "counterbalance", "return", "actuators", "pump")
"""The losses as reports group them: the valves' (compensator, metering, counterbalance),
the return line's, the actuators' own (leakage and friction) and the pump's."""


@dataclass(frozen=True, eq=False)
class PowerFlow:
    """Where the power goes at every sample (W, each (N,)).

    Attributes:
        t: (N,) the samples' instants (s).
        shaft: per pump, its shaft (input) power; pump_loss: its p Q (1/η − 1).
        sections: per fed actuator, per term of :data:`POWER_TERMS`.
        static_work: Σ over the independent joints of drive_static · q̇.
    """

    t: np.ndarray
    shaft: dict[str, np.ndarray]
    pump_loss: dict[str, np.ndarray]
    sections: dict[str, dict[str, np.ndarray]]
    static_work: np.ndarray

    def accounted(self) -> np.ndarray:
        """(N,) the sum of every term but the shaft power: what it must equal."""
        total = np.zeros_like(self.t)
        for terms in self.sections.values():
            for value in terms.values():
                total = total + value
        for value in self.pump_loss.values():
            total = total + value
        return total

    def total_shaft(self) -> np.ndarray:
        """(N,) the shaft power of every pump together."""
        return np.sum([*self.shaft.values()], axis=0) if self.shaft else np.zeros_like(self.t)


def power_flow(state: PlantState) -> PowerFlow:
    """The power split at every sample of a plant state (see the module docstring)."""
    sections = state.sections()
    shaft, pump_loss, split = {}, {}, {}
    for circuit in state.circuits:
        pump = state.pumps[circuit.name]
        eta = circuit.params.eta_total
        shaft[circuit.name] = pump.power
        with np.errstate(invalid="ignore"):
            pump_loss[circuit.name] = np.where(
                pump.flow > 0, pump.pressure * pump.flow * (1.0 / eta - 1.0), 0.0
            )
        split |= circuit.power_split(sections, pump)
    dyn = state.dynamics
    static_work = np.sum(dyn.drive_static * state.trajectory.qd, axis=1)
    return PowerFlow(state.t, shaft, pump_loss, split, static_work)


def trapezoid_weights(t: np.ndarray) -> np.ndarray:
    """(N,) w with ∫ p dt ≈ w · p by the trapezoid rule: half of each neighbouring step. A
    repeated instant's step is 0, so a jump there is taken exactly. One set of weights
    serves every series of a motion."""
    weights = np.zeros(len(t))
    if len(t) < 2:
        return weights
    half = 0.5 * np.diff(t)
    weights[:-1] += half
    weights[1:] += half
    return weights


@dataclass(frozen=True)
class CycleEnergy:
    """The energy of one motion (J), integrated over its samples.

    Attributes:
        shaft_j: every pump's shaft energy together; pumps: per pump its shaft energy and
            its own loss (``{"shaft": J, "pump_loss": J}``).
        sections: per fed actuator, per term of :data:`POWER_TERMS` (J), and ``overrun``:
            the energy the load gives back where it drives the actuator (∫ max(−drive q̇, 0)).
        kinds: the loss groups of :data:`LOSS_KINDS` and ``work`` (all sections together).
        potential_load_j, potential_machine_j: the change of potential energy of the load
            and of the machine (links, brackets) from the first sample to the last.
        static_work_j: ∫ Σ drive_static · q̇ dt (equals the change of potential energy).
    """

    shaft_j: float
    pumps: dict[str, dict[str, float]]
    sections: dict[str, dict[str, float]]
    kinds: dict[str, float]
    potential_load_j: float
    potential_machine_j: float
    static_work_j: float

    @property
    def work_j(self) -> float:
        """The hydraulic work on the load by every fed actuator together."""
        return self.kinds["work"]

    @property
    def losses_j(self) -> float:
        """Every loss together."""
        return sum(self.kinds[kind] for kind in LOSS_KINDS)

    def to_dict(self) -> dict:
        """The JSON form, in kJ."""
        kj = 1e-3
        return {
            "unit": "kJ",
            "pump_shaft": self.shaft_j * kj,
            "actuator_work": self.work_j * kj,
            "losses": {kind: self.kinds[kind] * kj for kind in LOSS_KINDS},
            "potential_energy_change": {
                "load": self.potential_load_j * kj,
                "machine": self.potential_machine_j * kj,
            },
            "static_drive_work": self.static_work_j * kj,
            "pumps": {
                name: {term: value * kj for term, value in terms.items()}
                for name, terms in self.pumps.items()
            },
            "sections": {
                name: {term: value * kj for term, value in terms.items()}
                for name, terms in self.sections.items()
            },
        }


def cycle_energy(state: PlantState) -> CycleEnergy:
    """The energy of the motion of ``state`` and where it goes."""
    flow = power_flow(state)
    weights = trapezoid_weights(flow.t)

    def energy(power: np.ndarray) -> float:
        return float(weights @ power)

    pumps = {
        name: {"shaft": energy(flow.shaft[name]), "pump_loss": energy(loss)}
        for name, loss in flow.pump_loss.items()
    }
    sections = {}
    for name, terms in flow.sections.items():
        sections[name] = {term: energy(terms[term]) for term in POWER_TERMS}
        sections[name]["overrun"] = energy(np.maximum(-terms["work"], 0.0))
    kinds = {kind: 0.0 for kind in ("work", *LOSS_KINDS)}
    for terms in sections.values():
        kinds["work"] += terms["work"]
        for term in ("compensator", "metering", "counterbalance", "return"):
            kinds[term] += terms[term]
        kinds["actuators"] += terms["leakage"] + terms["friction"]
    kinds["pump"] = sum(p["pump_loss"] for p in pumps.values())
    (start_total, start_load), (end_total, end_load) = state.potential.tolist()
    load = end_load - start_load
    return CycleEnergy(
        shaft_j=sum(p["shaft"] for p in pumps.values()),
        pumps=pumps,
        sections=sections,
        kinds=kinds,
        potential_load_j=load,
        potential_machine_j=(end_total - start_total) - load,
        static_work_j=energy(flow.static_work),
    )
