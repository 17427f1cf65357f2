"""The one pure evaluation: parameters changed in a loop, pickles, trajectories from outside."""

from __future__ import annotations

import dataclasses
import pickle
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest

from hydrotraj import api
from hydrotraj.case import Case
from hydrotraj.evaluation import evaluate
from hydrotraj.files import build, examples
from hydrotraj.motion.trajectory import Trajectory, TrajectoryError
from hydrotraj.plant.params import ParameterError
from hydrotraj.result import Result

# (parameter path, value, file, text in the example file, its replacement)
MAIN_RELIEF = ("relief_pressure: 230 bar", "relief_pressure: 260 bar")
"""The main pump's relief: the first 'relief_pressure: 230 bar' of the example file is its."""
COUNT_2 = (
    "stroke: 0.65 m\n    eta_m: 0.95\n  - name: jib",
    "stroke: 0.65 m\n    eta_m: 0.95\n    count: 2\n  - name: jib",
)
CHANGES = [
    ("load.mass", "1600 kg", "task.yaml", "mass: 800 kg", "mass: 1600 kg"),
    ("load.mass", "400 kg", "task.yaml", "mass: 800 kg", "mass: 400 kg"),
    ("load.com", ["0 m", "0 m", "1.2 m"], "task.yaml", "[0 m, 0 m, 0.9 m]", "[0 m, 0 m, 1.2 m]"),
    ("load.box", ["1.2 m", "1.2 m", "1.0 m"], "task.yaml", "0.8 m, 1.0 m]", "1.2 m, 1.0 m]"),
    ("actuators.lift_cylinder.bore", "125 mm", "machine.yaml", "bore: 100 mm", "bore: 125 mm"),
    ("actuators.jib_cylinder.rod", "55 mm", "machine.yaml", "rod: 45 mm", "rod: 55 mm"),
    ("actuators.lift_cylinder.count", 2, "machine.yaml", *COUNT_2),
    ("actuators.slew_motor.displacement", "100 cm3/rev", "machine.yaml", "80 cm3", "100 cm3"),
    ("pumps.main_pump.max_flow", "300 L/min", "machine.yaml", "125 L/min", "300 L/min"),
    ("pumps.main_pump.relief_pressure", "260 bar", "machine.yaml", *MAIN_RELIEF),
    ("pumps.main_pump.max_power", "80 kW", "machine.yaml", "max_power: 45 kW", "max_power: 80 kW"),
    (
        "pumps.slew_pump.max_flow",
        "5 L/min",
        "machine.yaml",
        "max_flow: 30 L/min",
        "max_flow: 5 L/min",
    ),
]


def _files_with(tmp_path: Path, file: str, old: str, new: str) -> Case:
    for name in ("machine.yaml", "task.yaml"):
        text = examples.example_text(name)
        if name == file:
            assert old in text, old
            text = text.replace(old, new, 1)
        (tmp_path / name).write_text(text)
    return build.load_case(tmp_path / "machine.yaml", tmp_path / "task.yaml")


def _same(a: Result, b: Result) -> None:
    assert a.verdict.to_dict() == b.verdict.to_dict()
    np.testing.assert_array_equal(a.dynamics.drive, b.dynamics.drive)
    for name in a.pumps:
        np.testing.assert_array_equal(a.pumps[name].flow, b.pumps[name].flow)


@pytest.mark.parametrize(("path", "value", "file", "old", "new"), CHANGES)
def test_replace_gives_exactly_what_the_changed_file_gives(
    example_case: Case, tmp_path: Path, path: str, value, file: str, old: str, new: str
) -> None:
    replaced = example_case.replace(path, value)
    from_files = _files_with(tmp_path, file, old, new)
    assert replaced.params == from_files.params
    for duration in (6.0, 10.0):
        _same(api.check(replaced, duration), api.check(from_files, duration))


def test_the_changes_include_verdicts_that_flip(example_case: Case) -> None:
    """The table is not all no-ops: these change FEASIBLE at 10 s to NOT FEASIBLE."""
    assert api.check(example_case, 10.0, shortest=False).verdict.feasible
    for path, value in (("load.mass", "1600 kg"), ("pumps.slew_pump.max_flow", "5 L/min")):
        assert not api.check(example_case.replace(path, value), 10.0).verdict.feasible
    # ... and a higher pump relief clears the lift cylinder at 6 s: its relief is the pump's.
    six = api.check(example_case.replace("pumps.main_pump.relief_pressure", "260 bar"), 6.0)
    assert "lift_cylinder" not in {v.component for v in six.verdict.violations}


def test_a_heavier_load_through_dataclasses_replace_is_not_silently_ignored(
    example_case: Case,
) -> None:
    """The mistake the old Case allowed: a changed case evaluated with the old model."""
    heavier = dataclasses.replace(
        example_case, params=example_case.params.replace("load.mass", "1600 kg")
    )
    assert not api.check(heavier, 10.0).verdict.feasible
    assert api.check(example_case, 10.0).verdict.feasible


def test_plant_params_trajectory_and_result_pickle_after_an_evaluation(example_case: Case) -> None:
    trajectory = example_case.trajectory(6.0)
    before = evaluate(example_case.plant, example_case.params, trajectory, wrenches=True)
    plant_bytes = pickle.dumps(example_case.plant)  # its scratch is full by now
    assert len(plant_bytes) < 64_000
    plant = pickle.loads(plant_bytes)
    params = pickle.loads(pickle.dumps(example_case.params))
    trajectory = pickle.loads(pickle.dumps(trajectory))
    after = evaluate(plant, params, trajectory, wrenches=True)
    _same(before, after)
    np.testing.assert_array_equal(before.dynamics.wrenches, after.dynamics.wrenches)
    result = pickle.loads(pickle.dumps(after))
    _same(result, after)
    assert result.columns().keys() == after.columns().keys()
    case = pickle.loads(pickle.dumps(example_case))
    _same(api.check(case, 6.0), api.check(example_case, 6.0))


def _hand_quintic(knots: np.ndarray, q: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, ...]:
    """The quintic profile written out: via velocity of the clamped cubic spline (one via
    point, closed form), via acceleration of that cubic at M, zero at the ends; each segment's
    six coefficients from a 6×6 solve of its boundary conditions."""
    (t_s, t_m, t_e), (h1, h2) = knots, np.diff(knots)
    q_s, q_m, q_e = q
    v_m = 3 * ((q_m - q_s) * h2**2 + (q_e - q_m) * h1**2) / (2 * h1 * h2 * (h1 + h2))
    a_m = 6 * (q_s - q_m) / h1**2 + 4 * v_m / h1  # the cubic on [S, M] at its end
    segments = [
        (t_s, t_m, q_s, q_m, 0 * v_m, v_m, 0 * a_m, a_m),
        (t_m, t_e, q_m, q_e, v_m, 0 * v_m, a_m, 0 * a_m),
    ]
    out = [np.zeros((len(t), q.shape[1])) for _ in range(3)]
    for start, end, p0, p1, v0, v1, a0, a1 in segments:
        h = end - start
        rows = np.array([
            [1, 0, 0, 0, 0, 0], [0, 1, 0, 0, 0, 0], [0, 0, 2, 0, 0, 0],
            [1, h, h**2, h**3, h**4, h**5], [0, 1, 2 * h, 3 * h**2, 4 * h**3, 5 * h**4],
            [0, 0, 2, 6 * h, 12 * h**2, 20 * h**3],
        ])  # fmt: skip
        coeffs = np.linalg.solve(rows, np.array([p0, v0, a0, p1, v1, a1]))
        inside = (t >= start) & (t <= end)
        x = t[inside] - start
        powers = np.array([x**k for k in range(6)])
        out[0][inside] = powers.T @ coeffs
        out[1][inside] = np.array([k * x ** max(k - 1, 0) for k in range(6)]).T @ coeffs
        out[2][inside] = np.array([k * (k - 1) * x ** max(k - 2, 0) for k in range(6)]).T @ coeffs
    return tuple(out)


def test_a_trajectory_written_by_hand_equals_the_built_in_profile(example_case: Case) -> None:
    case = example_case.with_profile("quintic")
    built = case.trajectory(6.0)
    knots = np.asarray(case.task.fractions) * 6.0
    q, qd, qdd = _hand_quintic(knots, case.path().waypoints, built.t)
    given = Trajectory.from_arrays(built.t, q, qd, qdd, knots, built.point_names)
    mine = evaluate(case.plant, case.params, given)
    theirs = evaluate(case.plant, case.params, built)
    np.testing.assert_allclose(given.q, built.q, rtol=0, atol=1e-12)
    np.testing.assert_allclose(mine.dynamics.drive, theirs.dynamics.drive, rtol=1e-9, atol=1e-6)
    assert [v.limit for v in mine.verdict.violations] == [
        v.limit for v in theirs.verdict.violations
    ]
    np.testing.assert_allclose(
        [m.worst_ratio for m in mine.verdict.limits],
        [m.worst_ratio for m in theirs.verdict.limits],
        rtol=1e-9,
    )


def test_threads_evaluating_one_plant_get_the_sequential_numbers(example_case: Case) -> None:
    """Each thread builds its own Pinocchio pools: no data race on a shared scratch."""
    trajectories = [example_case.trajectory(d) for d in (6.0, 7.0, 8.0, 9.0, 10.0, 11.0)]
    alone = [evaluate(example_case.plant, example_case.params, tr) for tr in trajectories]
    with ThreadPoolExecutor(max_workers=3) as pool:
        together = list(
            pool.map(
                lambda tr: evaluate(example_case.plant, example_case.params, tr), trajectories * 3
            )
        )
    for i, result in enumerate(together):
        _same(result, alone[i % len(alone)])


def test_evaluate_refuses_parameters_that_bypassed_validation(example_case: Case) -> None:
    lift = dataclasses.replace(example_case.params.actuator("lift_cylinder"), rod_m=0.2)
    broken = dataclasses.replace(
        example_case.params, actuators=(lift, *example_case.params.actuators[1:])
    )
    with pytest.raises(ParameterError) as caught:
        evaluate(example_case.plant, broken, example_case.trajectory(6.0))
    assert caught.value.field == "actuators.lift_cylinder.rod"
    shuffled = dataclasses.replace(
        example_case.params, actuators=tuple(reversed(example_case.params.actuators))
    )
    with pytest.raises(ParameterError, match="the plant has"):
        evaluate(example_case.plant, shuffled, example_case.trajectory(6.0))


@pytest.mark.parametrize(
    "make",
    [
        lambda tr: "6",
        lambda tr: Trajectory.from_arrays(tr.t[::-1], tr.q, tr.qd, tr.qdd),
        lambda tr: Trajectory.from_arrays(tr.t, tr.q[:, :2], tr.qd[:, :2], tr.qdd[:, :2]),
        lambda tr: Trajectory.from_arrays(tr.t, tr.q * np.nan, tr.qd, tr.qdd),
        lambda tr: Trajectory.from_arrays([], tr.q[:0], tr.qd[:0], tr.qdd[:0]),
    ],
)
def test_evaluate_refuses_what_is_not_a_trajectory_of_this_plant(example_case: Case, make) -> None:
    trajectory = example_case.trajectory(6.0)
    with pytest.raises(TrajectoryError):
        evaluate(example_case.plant, example_case.params, make(trajectory))


def _bypassed(params, section: str, name: str | None, **changes):
    """Parameters changed without replace(): the constructor's way, no validation."""
    if section == "load":
        return dataclasses.replace(params, load=dataclasses.replace(params.load, **changes))
    items = tuple(
        dataclasses.replace(x, **changes) if x.name == name else x for x in getattr(params, section)
    )
    return dataclasses.replace(params, **{section: items})


@pytest.mark.parametrize(
    ("section", "name", "changes", "field"),
    [
        ("load", None, {"mass_kg": -800.0}, "load.mass"),
        ("load", None, {"mass_kg": float("nan")}, "load.mass"),
        ("actuators", "lift_cylinder", {"eta_m": 0.0}, "actuators.lift_cylinder.eta_m"),
        ("actuators", "lift_cylinder", {"eta_m": 2.0}, "actuators.lift_cylinder.eta_m"),
        ("actuators", "lift_cylinder", {"count": 0}, "actuators.lift_cylinder.count"),
        ("actuators", "lift_cylinder", {"stroke_m": 0.0}, "actuators.lift_cylinder.stroke"),
        ("actuators", "lift_cylinder", {"p_relief_pa": float("nan")},
         "actuators.lift_cylinder.relief_pressure"),
        ("actuators", "slew_motor", {"displacement_m3": -8e-5},
         "actuators.slew_motor.displacement"),
        ("pumps", "main_pump", {"max_flow_m3s": -1.0}, "pumps.main_pump.max_flow"),
        ("pumps", "main_pump", {"max_flow_m3s": float("inf")}, "pumps.main_pump.max_flow"),
        ("pumps", "main_pump", {"max_power_w": -1.0}, "pumps.main_pump.max_power"),
        ("pumps", "main_pump", {"eta_total": 0.0}, "pumps.main_pump.eta_total"),
    ],
)  # fmt: skip
def test_evaluate_refuses_out_of_bounds_parameters_made_without_replace(
    example_case: Case, section: str, name: str | None, changes: dict, field: str
) -> None:
    """Each of these once gave a verdict (some FEASIBLE): the bounds hold however parameters
    are made."""
    broken = _bypassed(example_case.params, section, name, **changes)
    with pytest.raises(ParameterError) as caught:
        evaluate(example_case.plant, broken, example_case.trajectory(10.0))
    assert caught.value.field == field


def test_a_trajectory_planned_for_another_centre_of_mass_is_refused(example_case: Case) -> None:
    """Its IK put the old centre of mass on the path points: with the new one the load would
    start 0.6 m off its first point, and the verdict would be about another motion."""
    moved = example_case.replace("load.com", ["0 m", "0 m", "0.3 m"])
    with pytest.raises(TrajectoryError, match="plan it again"):
        evaluate(moved.plant, moved.params, example_case.trajectory(10.0))
    fresh = evaluate(moved.plant, moved.params, moved.trajectory(10.0))
    from hydrotraj.motion.ik import load_pose

    start, _ = load_pose(moved.plant.loaded_model(moved.params.load), fresh.q[:1])
    assert start[0] == pytest.approx(moved.task.targets[0].position, abs=1e-9)


def test_a_path_that_does_not_move_has_no_shortest_duration(example_case: Case) -> None:
    """Holding the load still: no limit depends on the speed, so there is no shortest
    duration (not a made-up one set by the pump's power)."""
    still = dataclasses.replace(
        example_case.task,
        targets=(example_case.task.targets[0], example_case.task.targets[0]),
        fractions=(0.0, 1.0),
    )
    result = api.check(dataclasses.replace(example_case, task=still), 5.0)
    assert result.verdict.shortest_duration_s is None
    assert "no limit depends on the speed" in result.verdict.shortest_reason


def test_plant_and_trajectory_arrays_cannot_be_changed_in_place(example_case: Case) -> None:
    trajectory = example_case.trajectory(6.0)
    for array in (
        example_case.plant.chain.limits,
        example_case.plant.coupling.G,
        trajectory.q,
        trajectory.t,
        example_case.path().waypoints,
    ):
        with pytest.raises(ValueError, match="read-only"):
            array[0] = 0.0


def test_joint_forces_that_overflow_are_refused_not_judged(example_case: Case) -> None:
    """A motion whose numbers are each finite but whose joint forces overflow (a boom rate of
    1e160 rad/s: its square is beyond any float) is an error naming what overflowed, never a
    verdict computed from infinities."""
    from hydrotraj.evaluation import NumericalError

    sampled = example_case.trajectory(6.0)
    qd = sampled.qd.copy()
    qd[:, example_case.plant.independent_names.index("boom")] = 1e160
    fast = Trajectory.from_arrays(sampled.t, sampled.q, qd, sampled.qdd)
    with pytest.raises(NumericalError, match="joint forces are not finite"):
        evaluate(example_case.plant, example_case.params, fast)
