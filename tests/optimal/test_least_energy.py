"""The least-energy timing (optimize --objective energy) established independently.

A single slew about the vertical axis (tests/data/load_sensing/slew_1dof.yaml: inertia only,
a load-sensing pump, no counterbalance valve) has a closed-form optimum: the pump supplies
(p_in + Δp_LS) Q, the inlet pressure is the accelerating torque's (J α / (η_m k)) and zero
where the inertia overruns the motor (braking is throttled at the metering edge), so

    E = (Δp_LS k Δθ / η_v + J ω_p² / (2 η_m η_v)) / η_total,

least for the least peak speed ω_p that covers Δθ in T: accelerate at the largest torque the
pump's share allows ((p_relief − Δp_LS) k η_m), coast, brake at the motor's relief
(p_relief k η_m), c ω_p² − T ω_p + Δθ = 0 with c = 1/(2 α_a) + 1/(2 α_b). The same motion by
brute force: the trapezoidal profile over blend fractions. The programme converges at first
order in its steps and levels: at its default size its motion is within 7 % of the optimum
(and never below it, being a motion the verdict passes), and refining it halves the gap.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pytest
from load_sensing_cases import DATA, read

from hydrotraj import api
from hydrotraj.files.build import case_from_dicts
from hydrotraj.optimal.energy import least_energy

SLEW = DATA / "load_sensing" / "slew_1dof.yaml"
SLEW_TASK = DATA / "load_sensing" / "slew_1dof_task.yaml"
T = 3.0


def _closed_form(duration_s: float = T) -> float:
    inertia = 500 * (2**2 + (4**2 + 0.3**2) / 12) + 500 * (4**2 + (0.5**2 + 0.5**2) / 12)
    k = 100e-6 * 60 / (2 * math.pi)
    eta_m, eta_v, eta = 0.9, 0.95, 0.85
    relief, margin, travel = 200e5, 10e5, math.pi / 2
    accelerate = (relief - margin) * k * eta_m / inertia
    brake = relief * k * eta_m / inertia
    c = 1 / (2 * accelerate) + 1 / (2 * brake)
    peak = (duration_s - math.sqrt(duration_s**2 - 4 * c * travel)) / (2 * c)
    return (margin * k * travel / eta_v + inertia * peak**2 / (2 * eta_m * eta_v)) / eta


def test_a_slew_reaches_its_closed_form_optimum_within_the_stated_tolerance() -> None:
    case = api.load_case(SLEW, SLEW_TASK)
    best = _closed_form()
    run = api.least_energy(case, T)
    assert run.duration_s == pytest.approx(T, rel=1e-9)
    assert run.optimal.result.verdict.feasible
    assert best * (1 - 1e-3) <= run.energy_j <= best * 1.07
    # The time-optimal motion (bang-bang, the highest peak) and the task's cubic take more.
    assert run.comparison["time_optimal"] > run.energy_j
    assert run.comparison["task_profile"] > run.energy_j * 1.2


def test_brute_force_over_trapezoidal_time_laws_agrees() -> None:
    # The family: the task's path timed as a trapezoid of speed (blend fraction b of T at
    # each end), the only free number; shorter blends reach a lower peak speed, so the best
    # is the shortest blend the limits allow (the symmetric bang-coast-bang), found here by
    # bisection over checks of the family.
    machine, task = read(SLEW), read(SLEW_TASK)

    def run(blend: float):
        task["trajectory"] = {
            "profile": "trapezoidal",
            "sample_rate": "400 Hz",
            "blend_fraction": blend,
        }
        return api.check(case_from_dicts(machine, task), T, shortest=False)

    lo, hi = 0.02, 0.5
    assert not run(lo).verdict.feasible and run(hi).verdict.feasible
    for _ in range(30):
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if run(mid).verdict.feasible else (mid, hi)
    family = run(hi).energy.shaft_j
    energies = [run(b).energy.shaft_j for b in np.linspace(hi, 0.5, 12)]
    assert family == pytest.approx(min(energies), rel=1e-9)
    # Symmetric accelerations, so 0.5 % above the asymmetric optimum.
    assert family == pytest.approx(_closed_form(), rel=0.01)
    found = api.least_energy(api.load_case(SLEW, SLEW_TASK), T)
    assert found.energy_j == pytest.approx(family, rel=0.07)


def test_refining_the_programme_converges() -> None:
    # The error falls about as the square root of the step (8 %, 5.7 %, 4.2 %, 2.8 % at 20,
    # 40, 80 and 160 steps with 10 levels per step and 6 time bins per step).
    case = api.load_case(SLEW, SLEW_TASK)
    best = _closed_form()
    gaps = []
    for intervals in (20, 40, 80):
        run = least_energy(
            case.plant, case.params, case.path(), T, 200.0, intervals, 10 * intervals, 6 * intervals
        )
        assert run.optimal.result.verdict.feasible
        gaps.append(run.energy_j / best - 1)
    assert all(gap > -1e-3 for gap in gaps)
    assert gaps[0] > gaps[1] > gaps[2]
    assert gaps[2] < 0.6 * gaps[0]


def test_load_sensing_crane_takes_less_than_its_profile_and_its_fastest_motion() -> None:
    case = api.load_case(DATA / "load_sensing" / "machine.yaml", None)
    run = api.least_energy(case, 10.0)
    assert run.optimal.result.verdict.feasible
    assert run.duration_s == pytest.approx(10.0, rel=1e-9)
    assert run.energy_j < run.comparison["task_profile"]
    assert run.energy_j < run.comparison["time_optimal"]


def test_cli_energy_objective(tmp_path) -> None:
    def cli(*args: str) -> subprocess.CompletedProcess:
        return subprocess.run(
            [sys.executable, "-m", "hydrotraj", "optimize", str(SLEW), str(SLEW_TASK), *args],
            capture_output=True,
            text=True,
        )

    done = cli("--objective", "energy", "--duration", "3s", "--json")
    assert done.returncode == 0, done.stderr
    document = json.loads(done.stdout)
    assert document["objective"] == "energy" and document["feasible"]
    assert document["pump_energy_kj"] == pytest.approx(document["energy"]["pump_shaft"])
    assert set(document["compared_pump_energy_kj"]) == {"time_optimal", "task_profile"}
    for args, field in (
        (("--objective", "energy"), "--duration"),
        (("--objective", "speed"), "--objective"),
        (("--duration", "3s"), "--duration"),
    ):
        done = cli(*args)
        assert done.returncode == 2, args
        assert "Traceback" not in done.stderr
        if field is not None:
            assert field in done.stderr
    # Too short a duration is said so (the command ran: exit 0): shorter than the fastest.
    done = cli("--objective", "energy", "--duration", "1s")
    assert done.returncode == 0 and "shorter than the fastest" in done.stdout
