"""``size``'s largest load: found up to the files' 1 000 t cap (or said to reach it), and
shown rounded down, so the value a user reads, typed back as the load's mass, passes
``check`` (and 0.5 % more does not, where a limit was found)."""

from __future__ import annotations

import numpy as np
import pytest

from hydrotraj import api
from hydrotraj.case import Case
from hydrotraj.report.terminal import sizing_view
from hydrotraj.sizing import AT_THE_CAP, largest_load, load_written

BIG = {
    "actuators.lift_cylinder.rod": "500 mm",
    "actuators.jib_cylinder.rod": "500 mm",
    "actuators.lift_cylinder.relief_pressure": "2000 bar",
    "actuators.jib_cylinder.relief_pressure": "2000 bar",
    "actuators.slew_motor.relief_pressure": "2000 bar",
    "actuators.slew_motor.displacement": "10000 cm3/rev",
    "actuators.rotator_motor.relief_pressure": "2000 bar",
    "actuators.rotator_motor.displacement": "10000 cm3/rev",
    "pumps.main_pump.relief_pressure": "2000 bar",
    "pumps.main_pump.max_flow": "100000 L/min",
    "pumps.main_pump.max_power": "100000 kW",
    "pumps.slew_pump.relief_pressure": "2000 bar",
    "pumps.slew_pump.displacement": None,
    "pumps.slew_pump.speed": None,
    "pumps.slew_pump.max_flow": "100000 L/min",
}
"""The example grown to carry hundreds of tonnes over 60 s: every pressure at the files'
2 000 bar, pumps of 100 000 L/min; the boom and jib bores decide how much."""
SLOW = 60.0


def _giant(example_case: Case, bore: str) -> Case:
    return example_case.replace_many(
        {**BIG, "actuators.lift_cylinder.bore": bore, "actuators.jib_cylinder.bore": bore}
    )


def _feasible(case: Case, mass: str, duration_s: float) -> bool:
    return api.check(case.replace("load.mass", mass), duration_s, shortest=False).verdict.feasible


def _text(case: Case, sizing) -> str:
    from rich.console import Console

    console = Console(width=200, record=True)
    console.print(sizing_view(case, sizing))
    return console.export_text()


def test_near_the_cap_the_largest_load_is_bisected_not_the_last_doubling(
    example_case: Case,
) -> None:
    """With 800 mm bores the machine passes at 850 t (the issue's `check`) and not at 1 000 t:
    the doubling from the task's 800 kg passed 819.2 t, and the next double was beyond the
    cap; the answer lies between 850 t and 1 000 t, not at 819.2 t "with no limit"."""
    giant = _giant(example_case, "800 mm")
    assert _feasible(giant, "850000 kg", SLOW)
    assert not _feasible(giant, "1000000 kg", SLOW)
    sizing = api.size(giant, SLOW)
    shown = sizing.to_dict()["as_it_is"]
    assert shown["largest_load_reason"] == ""  # a limit, found
    printed = shown["largest_load"]
    assert printed in _text(giant, sizing)
    mass = float(printed.removesuffix(" kg"))
    assert 850e3 <= mass < 1e6
    assert _feasible(giant, printed, SLOW)
    assert not _feasible(giant, f"{mass * 1.005} kg", SLOW)


def test_a_machine_that_carries_the_cap_says_so(example_case: Case) -> None:
    giant = _giant(example_case, "1000 mm")
    assert _feasible(giant, "1000000 kg", SLOW)
    sizing = api.size(giant, SLOW)
    assert sizing.largest_load_kg == 1e6 and sizing.load_reason == AT_THE_CAP
    assert sizing.to_dict()["as_it_is"]["largest_load"] == "1000000.0 kg"
    text = " ".join(_text(giant, sizing).split())
    assert "1000000.0 kg: every load up to 1 000 000 kg, the heaviest a file may give" in text


def _perturbed(example_case: Case, rng: np.random.Generator) -> Case:
    """The example with its bores, main pump and load's centre of mass changed a little."""
    p = example_case.params
    lift, jib = p.actuator("lift_cylinder"), p.actuator("jib_cylinder")
    pump, load = p.pump("main_pump"), p.load
    assert load is not None
    com = (*load.com_m[:2], load.com_m[2] * rng.uniform(0.85, 1.15))
    return example_case.replace_many(
        {
            "actuators.lift_cylinder.bore": lift.bore_m * rng.uniform(0.92, 1.15),
            "actuators.jib_cylinder.bore": jib.bore_m * rng.uniform(0.92, 1.15),
            "pumps.main_pump.max_flow": pump.max_flow_m3s * rng.uniform(0.95, 1.3),
            "pumps.main_pump.max_power": pump.max_power_w * rng.uniform(0.9, 1.3),
            "load.com": com,
        }
    )


@pytest.mark.parametrize("seed", range(22))
def test_the_printed_largest_load_typed_back_passes_check(example_case: Case, seed: int) -> None:
    """On 22 perturbed machines at 10 s: what `size` prints, typed back as the load's mass,
    is FEASIBLE by `check`; 0.5 % more is not (rounding to nearest printed 557.8 kg where
    557.761 kg is the most that passes)."""
    case = _perturbed(example_case, np.random.default_rng([18, seed]))
    duration = 10.0
    mass, reason = largest_load(case.plant, case.params, case.trajectory(duration))
    assert mass is not None and reason == "", reason
    printed = load_written(mass)
    assert _feasible(case, printed, duration), (printed, mass)
    heavier = float(printed.removesuffix(" kg")) * 1.005
    assert not _feasible(case, f"{heavier} kg", duration), (printed, mass)
