"""Time-optimal timing of load-sensing machines: toppra's rows ask the circuit (the pump's
pressure is the highest moving inlet pressure plus the margin, one-sided bands by the
direction of motion, counterbalance valves' pieces), the profile is confirmed by the normal
verdict, and it agrees with the independent phase-plane reference
(tests/reference_phase_plane.py, hand formulas for the sections) within 0.1 %."""

from __future__ import annotations

import pytest
from load_sensing_cases import DATA, MAST, MAST_TASK
from reference_phase_plane import reference_duration

from hydrotraj import api
from hydrotraj.motion.timelaw import GridTimeLaw

CASES = {
    "example": (DATA / "load_sensing" / "machine.yaml", None),
    "mast": (MAST, MAST_TASK),
    # The power limit binds along much of the mast's lift at 12 kW.
    "mast at 12 kW": (MAST, MAST_TASK),
}


@pytest.mark.parametrize("name", list(CASES))
def test_time_optimal_load_sensing_agrees_with_the_phase_plane(name: str) -> None:
    case = api.load_case(*CASES[name])
    if name == "mast at 12 kW":
        case = case.replace("pumps.pump.max_power", "12 kW")
    run = api.optimize(case)
    assert run.duration_s is not None and run.result.verdict.feasible
    assert run.duration_s < run.uniform.verdict.shortest_duration_s
    # First-order convergence: 10 000 and 20 000 steps extrapolated.
    coarse, fine = reference_duration(case, 10_000), reference_duration(case, 20_000)
    reference = 2.0 * fine - coarse
    raw = GridTimeLaw(run.profile.grid, run.profile.x).duration_s
    assert raw == pytest.approx(reference, rel=1e-3)
    assert run.duration_s == pytest.approx(reference, rel=1e-3)
    assert run.duration_s >= reference * (1 - 1e-3)


def test_load_sensing_is_slower_than_the_ideal_circuit_on_the_example() -> None:
    # The same crane: the margin on top of the lift cylinder's holding pressure and the
    # counterbalance valves' pilot pressures leave the pump less to accelerate with.
    ideal = api.optimize(api.load_case(None, None))
    sensing = api.optimize(api.load_case(*CASES["example"]))
    assert sensing.duration_s > ideal.duration_s
