"""The energy balance: every term from its own formula, and the shaft power their sum.

On every test machine and profile, with both circuit types: the pump's shaft energy equals
the work on the actuators plus every loss plus the pump's own (1/η − 1) share, sample by
sample and integrated, to 1e-9 relative (the terms are computed from the chambers'
pressures, the flows and the force balance separately, so a pressure formula that disagreed
with another would show here); the losses that cannot be negative are not; and the change
of potential energy that Pinocchio gives equals the work of the static drives (to the
trapezoid rule's error), and the actuators' work (rest to rest, every actuator fed).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from load_sensing_cases import DATA, as_load_sensing, read

from hydrotraj import api
from hydrotraj.case import Case
from hydrotraj.files.build import case_from_dicts
from hydrotraj.files.examples import example_text
from hydrotraj.physics.circuits import LoadSensingCircuit

MACHINES = DATA / "machines"
CASES = {
    "example": (None, None),
    **{
        name: (MACHINES / f"{name}.yaml", MACHINES / f"{name}_task.yaml")
        for name in ("arm_1dof", "crane_3dof", "crane_5dof", "crane_6dof", "mast_2dof", "tilt_4dof")
    },
    "fourbar": (DATA / "fourbar" / "machine.yaml", DATA / "fourbar" / "task.yaml"),
    "urdf": (DATA / "loader_crane_urdf.yaml", None),
    "ls example": (DATA / "load_sensing" / "machine.yaml", None),
    "ls mast": (
        DATA / "load_sensing" / "mast_2dof.yaml",
        DATA / "load_sensing" / "mast_2dof_task.yaml",
    ),
}
PROFILES = ("cubic-via", "quintic", "trapezoidal")
NON_NEGATIVE = ("counterbalance", "return", "leakage", "friction")


def _case(name: str, circuit: str) -> Case:
    machine_path, task_path = CASES[name]
    case = api.load_case(machine_path, task_path)
    if circuit == "as it is":
        return case
    machine = read(machine_path) if machine_path else _example_dict()
    task = read(task_path) if task_path else _example_task_dict()
    base = None if machine_path is None else Path(machine_path).parent
    return case_from_dicts(as_load_sensing(machine), task, base_dir=base)


def _example_dict() -> dict:
    import yaml

    return yaml.safe_load(example_text("machine.yaml"))


def _example_task_dict() -> dict:
    import yaml

    return yaml.safe_load(example_text("task.yaml"))


# Every machine as it is, and every ideal one turned load sensing (the "ls" ones are already).
RUNS = [(name, "as it is") for name in CASES] + [
    (name, "load_sensing") for name in CASES if not name.startswith("ls ")
]


@pytest.mark.parametrize(("name", "circuit"), RUNS)
def test_shaft_energy_is_the_sum_of_its_terms(name: str, circuit: str) -> None:
    base = _case(name, circuit)
    for profile in PROFILES:
        case = base.with_profile(profile)
        run = api.check(case, case.task.durations_s[-1], shortest=False)
        flow = run.power_flow()
        shaft = flow.total_shaft()
        scale = float(np.max(np.abs(shaft)))
        assert scale > 0
        # Sample by sample, then integrated.
        assert np.max(np.abs(flow.accounted() - shaft)) <= 1e-9 * scale
        energy = run.energy
        assert energy.shaft_j > 0
        assert energy.work_j + energy.losses_j == pytest.approx(energy.shaft_j, rel=1e-9)
        for terms in flow.sections.values():
            for term in NON_NEGATIVE:
                assert np.min(terms[term]) >= -1e-9 * scale, (profile, term)
        if any(isinstance(c, LoadSensingCircuit) for c in run.state.circuits):
            for terms in flow.sections.values():
                for term in ("compensator", "metering"):
                    assert np.min(terms[term]) >= -1e-9 * scale, (profile, term)
        # Pinocchio's potential energy against the static drives' work, and rest to rest
        # the actuators' (every actuator of these machines is fed).
        potential = energy.potential_load_j + energy.potential_machine_j
        swing = max(abs(potential), 1e-3 * energy.shaft_j)
        assert energy.static_work_j == pytest.approx(potential, abs=2e-4 * swing)
        assert energy.work_j == pytest.approx(potential, abs=2e-3 * swing)
