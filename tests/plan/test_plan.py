"""``plan``: the shortest motion with the path's shape free, checked from outside the planner.

- never longer than ``optimize`` on the task's own path, over ten machines, loads and tasks,
  and its motion FEASIBLE when judged again at instants of its own (the task's rate);
- on the example strictly shorter (the issue's independent collocation found ~13 %);
- its optimum established a second way: on a two-joint arm a search over one and two via
  points, each path timed by ``optimize`` through the public API (the plan's family of
  shapes contains none of these paths exactly: it must match or beat the best within 0.2 %);
- on a one-joint machine (no shape freedom: every monotone path is a re-timing of the same
  one) it equals ``optimize`` within 0.1 %.
"""

from __future__ import annotations

import itertools
import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from hydrotraj import api
from hydrotraj.case import Case
from hydrotraj.errors import InputError
from hydrotraj.plan.run import PlanRun, plan_motion
from hydrotraj.plan.scp import Settings

MACHINES = Path(__file__).parents[1] / "data" / "machines"


def _files(name: str) -> Case:
    return api.load_case(MACHINES / f"{name}.yaml", MACHINES / f"{name}_task.yaml")


CASES = {
    "example": lambda: api.load_case(None, None),
    "example quintic": lambda: api.load_case(None, None).with_profile("quintic"),
    "example trapezoidal": lambda: api.load_case(None, None).with_profile("trapezoidal"),
    "example, 12 kW main pump": lambda: api.load_case(None, None).replace(
        "pumps.main_pump.max_power", "12 kW"
    ),
    "example, 1000 kg": lambda: api.load_case(None, None).replace("load.mass", "1000 kg"),
    "one joint": lambda: _files("arm_1dof"),
    "prismatic mast": lambda: _files("mast_2dof"),
    "three joints": lambda: _files("crane_3dof"),
    "four joints": lambda: _files("tilt_4dof"),
    "five joints": lambda: _files("crane_5dof"),
    "six joints": lambda: _files("crane_6dof"),
    "four-bar jib": lambda: api.load_case(
        MACHINES.parent / "fourbar" / "machine.yaml", MACHINES.parent / "fourbar" / "task.yaml"
    ),
}


def _independently_feasible(case: Case, run: PlanRun) -> bool:
    """The plan's motion sampled at the task's rate (instants of its own, not the re-check's)
    and judged by the public evaluation."""
    trajectory = run.trajectory_at(case.task.sample_rate_hz)
    return api.evaluate(case.plant, case.params, trajectory).verdict.feasible


@pytest.mark.parametrize("name", sorted(CASES))
def test_the_plan_is_never_longer_than_optimize(name: str) -> None:
    """A few steps only (the guarantee is the fallback's, whatever the programme finds)."""
    case = CASES[name]()
    fixed = api.optimize(case)
    run = plan_motion(
        case.plant,
        case.params,
        case.path(),
        fixed,
        case.task.sample_rate_hz,
        settings=Settings(iterations=6),
    )
    assert run.feasible, run.reason
    assert run.duration_s <= fixed.duration_s
    assert run.result.verdict.feasible
    assert _independently_feasible(case, run)
    # Through every path point, at rest at both ends.
    trajectory = run.result.trajectory
    np.testing.assert_allclose(trajectory.waypoints, case.path().waypoints, atol=1e-12)
    assert np.allclose(run.result.qd[[0, -1]], 0.0, atol=1e-9)


@pytest.fixture(scope="module")
def example_plan(example_case: Case) -> PlanRun:
    return api.plan(example_case)


def test_on_the_example_the_plan_is_much_shorter_and_feasible(
    example_case: Case, example_plan: PlanRun
) -> None:
    """The issue's independent collocation of the example found about 13 % below
    ``optimize``'s 4.37 s; the plan must reach at least 8 % (measured: 13.0 %)."""
    run = example_plan
    assert run.improved and run.objective == "time"
    assert run.fixed_path_duration_s == pytest.approx(4.376, abs=0.01)
    assert run.duration_s < 0.92 * run.fixed_path_duration_s
    assert run.result.verdict.feasible and run.result.verdict.violations == ()
    assert _independently_feasible(example_case, run)
    assert run.result.duration_s == pytest.approx(run.duration_s)


def test_the_plan_passes_its_points_and_its_energy_is_that_of_its_samples(
    example_case: Case, example_plan: PlanRun
) -> None:
    """The load at S, M and E where the task puts it (1e-6 m), and the energy reported the
    trapezoidal integral of its time series' pump powers, summed here independently."""
    run = example_plan
    frame = run.to_pandas()
    powers = [c for c in frame.columns if c.startswith("power.")]
    assert powers
    energy = sum(np.trapezoid(frame[c].to_numpy(), frame["t"].to_numpy()) for c in powers)
    assert run.energy_j == pytest.approx(energy, rel=1e-9)
    t = run.result.t
    for target, instant in zip(example_case.task.targets, run.result.trajectory.knots, strict=True):
        sample = int(np.argmin(np.abs(t - instant)))
        np.testing.assert_allclose(run.result.load_position[sample], target.position, atol=1e-6)


def test_the_json_document_and_the_one_line_repr(example_plan: PlanRun) -> None:
    doc = example_plan.to_dict()
    for key in (
        "duration_s",
        "objective",
        "energy_j",
        "feasible",
        "clearance_m",
        "fixed_path_duration_s",
        "method",
        "verdict",
    ):
        assert key in doc
    assert doc["feasible"] is True and doc["objective"] == "time"
    assert doc["verdict"]["feasible"] is True
    assert doc["method"]["steps"] >= doc["method"]["steps_taken"] > 0
    line = repr(example_plan)
    assert "\n" not in line and "FEASIBLE" in line and "3." in line


def _arm(points: list[dict], fractions: list[float]) -> Case:
    machine = yaml.safe_load((MACHINES / "arm_2link.yaml").read_text())
    task = {
        "name": "swing",
        "load": {
            "name": "weight",
            "mass": "60 kg",
            "com": ["0.2 m", "0 m", "0 m"],
            "box": ["0.3 m", "0.3 m", "0.3 m"],
        },
        "path": points,
        "timing": {"fractions": fractions, "durations": ["4 s"]},
        "trajectory": {"profile": "cubic-via", "sample_rate": "100 Hz"},
    }
    return api.case_from_dicts(machine, task)


START = {"name": "A", "joints": {"boom": "-20 deg", "jib": "100 deg"}}
END = {"name": "B", "joints": {"boom": "100 deg", "jib": "-100 deg"}}


def _via(name: str, boom: float, jib: float) -> dict:
    return {"name": name, "joints": {"boom": f"{boom:.6f} deg", "jib": f"{jib:.6f} deg"}}


def _optimized(points: list[dict], fractions: list[float]) -> float:
    """``optimize``'s duration through these points (inf where none)."""
    try:
        run = api.optimize(_arm(points, fractions))
    except InputError:  # a via point outside the joint ranges
        return math.inf
    return run.duration_s if run.duration_s is not None else math.inf


def test_on_a_two_joint_arm_the_plan_beats_a_search_over_via_points() -> None:
    """From A to B (no via point): the search tries one via point on a 6 × 6 grid of joint
    values at half the duration, then two via points with their fractions by Nelder-Mead
    from the best (150 evaluations), each path the cubic through them timed by ``optimize``.
    The plan must be at most 0.2 % above the best (measured: 0.5 % below it)."""
    from scipy.optimize import minimize

    case = _arm([START, END], [0.0, 1.0])
    run = api.plan(case)
    assert run.feasible and run.improved
    best, where = math.inf, (0.0, 0.0)
    for boom, jib in itertools.product(np.linspace(-20, 110, 6), np.linspace(-140, 140, 6)):
        found = _optimized([START, _via("V", boom, jib), END], [0.0, 0.5, 1.0])
        if found < best:
            best, where = found, (boom, jib)

    def two(v: np.ndarray) -> float:
        boom1, jib1, f1, boom2, jib2, f2 = v
        if not 0.05 <= f1 <= f2 - 0.05 <= 0.9:
            return 10.0
        points = [START, _via("V", boom1, jib1), _via("W", boom2, jib2), END]
        return _optimized(points, [0.0, f1, f2, 1.0])

    boom, jib = where
    start = [(boom - 20) / 2, (jib + 100) / 2, 0.3, (boom + 100) / 2, (jib - 100) / 2, 0.7]
    searched = minimize(two, start, method="Nelder-Mead", options={"maxfev": 150})
    best = min(best, float(searched.fun))
    assert best < run.fixed_path_duration_s
    assert run.duration_s <= 1.002 * best


def test_on_one_joint_the_plan_equals_optimize() -> None:
    """No shape helps one joint: the plan is ``optimize``'s motion within 0.1 %."""
    case = _files("arm_1dof")
    run = api.plan(case)
    assert run.feasible
    assert run.duration_s == pytest.approx(run.fixed_path_duration_s, rel=1e-3)
    assert run.duration_s <= run.fixed_path_duration_s
    # A few parts per million shorter is the solvers' round-off, not a new motion.
    assert not run.improved and "0.01 %" in run.reason


def test_an_energy_plan_just_above_the_shortest_is_the_shortest_plan_slowed() -> None:
    """At 3.9 s (the shortest plan takes 3.81 s, the task's own profile is infeasible) the
    programme cannot start within its grid's limits: the plan is the shortest one slowed
    uniformly to 3.9 s, judged feasible again at instants of its own."""
    case = api.load_case(None, None)
    run = api.plan(case, "energy", 3.9)
    assert run.feasible, run.reason
    assert run.duration_s == pytest.approx(3.9, rel=1e-9)
    assert "slowed" in run.reason
    assert _independently_feasible(case, run)
