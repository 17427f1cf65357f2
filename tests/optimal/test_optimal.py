"""Time-optimal timing: against an independent phase-plane integration, a closed form, the
uniform scaling it must beat, and the normal verdict that must pass it."""

from __future__ import annotations

import itertools
import math
from pathlib import Path

import numpy as np
import pytest
from reference_phase_plane import reference_duration

from hydrotraj import api
from hydrotraj.case import Case
from hydrotraj.files import build, examples
from hydrotraj.files.reading import parse_yaml
from hydrotraj.files.schema import machine_from_dict
from hydrotraj.motion.timelaw import GridTimeLaw
from hydrotraj.motion.trajectory import sample
from hydrotraj.optimal.run import OptimalRun, optimize_path
from hydrotraj.optimal.solve import dense_times


@pytest.fixture(scope="module")
def example_run(example_case: Case) -> OptimalRun:
    return api.optimize(example_case)


def _richardson(case: Case, steps: int) -> float:
    """The phase-plane duration extrapolated from ``steps`` and 2·``steps`` (it converges at
    first order in the step)."""
    coarse, fine = reference_duration(case, steps), reference_duration(case, 2 * steps)
    return 2.0 * fine - coarse


@pytest.fixture(scope="module")
def example_reference(example_case: Case) -> float:
    return _richardson(example_case, 20_000)


def test_time_optimal_is_never_slower_than_uniform_scaling(example_run: OptimalRun) -> None:
    uniform = example_run.uniform.verdict.shortest_duration_s
    assert example_run.duration_s is not None and uniform is not None
    assert example_run.duration_s < uniform
    # The example: 8.23 s uniformly scaled, 4.38 s time-optimal.
    assert example_run.duration_s == pytest.approx(4.377, abs=0.005)


def test_toppra_agrees_with_the_phase_plane_within_0_1_percent(
    example_run: OptimalRun, example_reference: float
) -> None:
    """toppra's profile (before the re-check) and the independent forward-backward
    integration (exact power caps, 40 000 steps extrapolated) agree within 0.1 %, and the
    confirmed duration is within 1 % (it is also within 0.1 % here)."""
    profile = example_run.profile
    raw = GridTimeLaw(profile.grid, profile.x).duration_s
    assert raw == pytest.approx(example_reference, rel=1e-3)
    assert example_run.duration_s == pytest.approx(example_reference, rel=1e-2)
    assert example_run.duration_s == pytest.approx(example_reference, rel=1e-3)
    # Both converge at first order in their steps, from either side.
    assert raw >= example_reference * (1 - 1e-3)


def test_a_binding_power_limit_agrees_with_the_phase_plane(example_case: Case) -> None:
    """With a 30 kW main pump its power sets the pace over much of the path: the linearised
    power rows settle on the exact limit the phase plane integrates."""
    case = example_case.replace("pumps.main_pump.max_power", "30 kW")
    run = api.optimize(case)
    assert run.profile.power_rounds >= 2
    assert any(span.limit == "pump_power" for span in run.active)
    reference = _richardson(case, 10_000)
    raw = GridTimeLaw(run.profile.grid, run.profile.x).duration_s
    assert raw == pytest.approx(reference, rel=1e-3)
    assert run.duration_s == pytest.approx(reference, rel=1e-3)


def test_the_confirmed_motion_passes_the_verdict_also_between_its_samples(
    example_case: Case, example_run: OptimalRun
) -> None:
    """The re-check has at least 20 samples per grid segment and passes; sampled anew at 50
    per segment (other instants), no limit exceeds its capacity by more than 0.05 %."""
    result = example_run.result
    assert result.verdict.feasible
    assert len(result.t) >= 20 * len(example_run.profile.grid)
    law = example_run.optimal.law
    finer = sample(example_case.path(), law, 200.0, t=dense_times(law, 50))
    again = api.evaluate(example_case.plant, example_case.params, finer)
    worst = max(float(np.max(limit.ratio)) for limit in again.limits)
    assert worst <= 1.0005


def test_the_motion_is_at_rest_at_both_ends_and_passes_every_path_point(
    example_case: Case, example_run: OptimalRun
) -> None:
    result = example_run.result
    traj = result.trajectory
    assert np.allclose(traj.qd[[0, -1]], 0.0, atol=1e-12)
    path = example_case.path()
    assert np.allclose(traj.waypoints, path.waypoints)
    law = example_run.optimal.law
    q_at_points = path.evaluate(law.at(traj.knots)[0])[0]
    assert np.allclose(q_at_points, path.waypoints, atol=1e-9)


def test_active_spans_name_a_limit_at_capacity(example_run: OptimalRun) -> None:
    """Spans follow each other along the path, and in each the named limit reaches 99 %
    (the last 0.1 % of the path keeps a 1 % margin: solve.END_ZONE)."""
    spans = example_run.active
    assert spans[0].s_start == 0.0 and spans[-1].s_end >= 0.998
    for before, after in itertools.pairwise(spans):
        assert before.s_end <= after.s_start + 1e-9 and before.t_end <= after.t_start + 1e-9
    result = example_run.result
    for span in spans:
        limit = result.limit(span.limit, span.component)
        inside = (result.t >= span.t_start) & (result.t <= span.t_end)
        assert np.max(limit.ratio[inside]) >= 0.99
    # The example: the lift cylinder's pressure starts the motion, the main pump's flow and
    # power carry it to M, the slew motor brakes it at E.
    assert (spans[0].component, spans[0].limit) == ("lift_cylinder", "actuator_pressure")
    assert ("main_pump", "pump_flow") in {(s.component, s.limit) for s in spans}
    assert (spans[-1].component, spans[-1].limit) == ("slew_motor", "actuator_pressure")


ONE_JOINT = """
name: turntable
gravity: 9.81 m/s^2
dh:
  convention: modified
  joints:
    - name: turn
      body: {name: arm, mass: 120 kg, com: [1.0 m, 0 m, 0 m], box: [2.0 m, 0.2 m, 0.2 m]}
actuators:
  - name: turn_motor
    type: motor
    joint: turn
    displacement: 80 cm3/rev
    gear_ratio: 50
    eta_m: 0.9
    relief_pressure: 50 bar
"""

ONE_JOINT_TASK = """
name: quarter turn
path:
  - {name: A, joints: {turn: 0 deg}}
  - {name: B, joints: {turn: 90 deg}}
timing:
  fractions: [0, 1]
  durations: [2 s]
"""


def test_one_joint_with_a_constant_torque_limit_is_bang_bang(tmp_path: Path) -> None:
    """A vertical turntable axis (no gravity torque) and a motor with a constant torque
    limit: the fastest quarter turn accelerates at τ/J to half way and brakes back, T =
    2 √(Δθ J / τ). J and τ by hand: J = m (a² + b²)/12 + m r², τ = p D i η_m / 2π."""
    (tmp_path / "m.yaml").write_text(ONE_JOINT)
    (tmp_path / "t.yaml").write_text(ONE_JOINT_TASK)
    case = api.load_case(tmp_path / "m.yaml", tmp_path / "t.yaml")
    inertia = 120 * (2.0**2 + 0.2**2) / 12 + 120 * 1.0**2
    torque = 50e5 * 80e-6 * 50 * 0.9 / (2 * math.pi)
    bang_bang = 2 * math.sqrt(math.pi / 2 * inertia / torque)
    run = api.optimize(case)
    assert run.duration_s == pytest.approx(bang_bang, rel=1e-3)
    assert [(s.component, s.limit) for s in run.active] == [("turn_motor", "actuator_pressure")]


def _with_slew_speed(speed: str) -> Case:
    data = parse_yaml(examples.example_text("machine.yaml"), "m.yaml")
    data["dh"]["joints"][0]["max_speed"] = speed
    return build.case_from_specs(machine_from_dict(data, "m.yaml"), build.example_task_spec())


def test_a_joint_speed_limit_caps_the_time_optimal_motion(example_run: OptimalRun) -> None:
    run = api.optimize(_with_slew_speed("10 deg/s"))
    assert run.duration_s > example_run.duration_s
    speed = run.result.limit("joint_speed", "slew")
    assert 0.99 <= float(np.max(speed.ratio)) <= 1.0 + 1e-9
    assert ("slew", "joint_speed") in {(s.component, s.limit) for s in run.active}


def test_a_path_no_speed_makes_feasible_is_reported_as_such(example_case: Case) -> None:
    case = example_case.replace("actuators.jib_cylinder.stroke", "0.55 m")
    run = api.optimize(case)
    assert not run.feasible and run.duration_s is None
    assert run.reason.startswith("infeasible at any speed: ")
    assert "jib_cylinder" in run.reason


def test_a_solver_failure_is_reported_not_raised(example_case: Case, monkeypatch) -> None:
    """Should the solver find no parameterization, the run says so: no duration, the
    reason."""
    from hydrotraj.optimal import solve
    from hydrotraj.optimal.topp_ra import Solved

    why = "no speed along the path satisfies every limit near s = 0.412"
    monkeypatch.setattr(solve, "solve_topp_ra", lambda *a, **k: Solved(None, why))
    run = api.optimize(example_case)
    assert not run.feasible and run.duration_s is None
    assert run.reason == why
    assert run.to_dict()["feasible"] is False


MACHINES = Path(__file__).parents[1] / "data" / "machines"
SWEEP = {
    "example quintic": lambda: api.load_case(None, None).with_profile("quintic"),
    "example trapezoidal": lambda: api.load_case(None, None).with_profile("trapezoidal"),
    "example, 12 kW main pump": lambda: api.load_case(None, None).replace(
        "pumps.main_pump.max_power", "12 kW"
    ),
    "one joint": lambda: api.load_case(MACHINES / "arm_1dof.yaml", MACHINES / "arm_1dof_task.yaml"),
    "one joint, 0.5 L/min pump": lambda: api.load_case(
        MACHINES / "arm_1dof.yaml", MACHINES / "arm_1dof_task.yaml"
    ).replace("pumps.pump.max_flow", "0.5 L/min"),
    "prismatic mast, quintic": lambda: api.load_case(
        MACHINES / "mast_2dof.yaml", MACHINES / "mast_2dof_task.yaml"
    ),
    "three joints": lambda: api.load_case(
        MACHINES / "crane_3dof.yaml", MACHINES / "crane_3dof_task.yaml"
    ),
    "four joints": lambda: api.load_case(
        MACHINES / "tilt_4dof.yaml", MACHINES / "tilt_4dof_task.yaml"
    ),
    "six joints, quintic": lambda: api.load_case(
        MACHINES / "crane_6dof.yaml", MACHINES / "crane_6dof_task.yaml"
    ),
    "four-bar jib": lambda: api.load_case(
        MACHINES.parent / "fourbar" / "machine.yaml", MACHINES.parent / "fourbar" / "task.yaml"
    ),
}


@pytest.mark.parametrize("name", sorted(SWEEP))
def test_other_machines_and_profiles_agree_with_the_phase_plane(name: str) -> None:
    """Every profile, a prismatic joint, a four-bar linkage, one to six joints, a binding
    power limit, a flow-starved pump: the confirmed duration within 0.15 % of the
    phase-plane reference (20 000 steps extrapolated; both converge at first order, the
    quintic's ends most slowly), the re-check's stretch under 0.1 %, never slower than the
    task's profile uniformly scaled."""
    case = SWEEP[name]()
    run = api.optimize(case)
    assert run.feasible, run.reason
    reference = _richardson(case, 10_000)
    assert run.duration_s == pytest.approx(reference, rel=1.5e-3)
    assert run.optimal.stretch < 1.001
    assert run.duration_s < run.uniform.verdict.shortest_duration_s


def test_a_path_of_many_points_closer_than_a_millisecond_is_fine(tmp_path: Path) -> None:
    """300 joint-space points along one quarter turn, no pump: the optimum passes them
    less than 1 ms apart, which a task's own timing may not do (and need not here). The
    path is the straight quarter turn, so the optimum is bang-bang; the spline through 300
    knots starts from rest within its first knot interval (0.3 % of the path), where the
    grid's steps grow by 5 % each and toppra's stage-end rows cost about 1 %."""
    (tmp_path / "m.yaml").write_text(ONE_JOINT)
    points = "\n".join(
        f"  - {{name: P{i}, joints: {{turn: {90 * i / 299:.6f} deg}}}}" for i in range(300)
    )
    fractions = ", ".join(f"{i / 299:.10f}" for i in range(300))
    task = (
        f"name: many\npath:\n{points}\ntiming:\n  fractions: [{fractions}]\n  durations: [20 s]\n"
    )
    (tmp_path / "t.yaml").write_text(task)
    case = api.load_case(tmp_path / "m.yaml", tmp_path / "t.yaml")
    run = api.optimize(case)
    assert run.feasible, run.reason
    assert float(np.min(np.diff(run.result.trajectory.knots))) < 1e-3
    inertia = 120 * (2.0**2 + 0.2**2) / 12 + 120 * 1.0**2
    torque = 50e5 * 80e-6 * 50 * 0.9 / (2 * math.pi)
    bang_bang = 2 * math.sqrt(math.pi / 2 * inertia / torque)
    assert bang_bang <= run.duration_s <= bang_bang * 1.012


def _one_joint(tmp_path: Path) -> Case:
    (tmp_path / "m.yaml").write_text(ONE_JOINT)
    (tmp_path / "t.yaml").write_text(ONE_JOINT_TASK)
    return api.load_case(tmp_path / "m.yaml", tmp_path / "t.yaml")


def _many_points(tmp_path: Path) -> Case:
    (tmp_path / "m.yaml").write_text(ONE_JOINT)
    points = "\n".join(
        f"  - {{name: P{i}, joints: {{turn: {90 * i / 299:.6f} deg}}}}" for i in range(300)
    )
    fractions = ", ".join(f"{i / 299:.10f}" for i in range(300))
    task = (
        f"name: many\npath:\n{points}\ntiming:\n  fractions: [{fractions}]\n  durations: [20 s]\n"
    )
    (tmp_path / "t.yaml").write_text(task)
    return api.load_case(tmp_path / "m.yaml", tmp_path / "t.yaml")


CROSS_CHECK = {
    "example": lambda tmp: api.load_case(None, None),
    "example, 30 kW main pump": lambda tmp: api.load_case(None, None).replace(
        "pumps.main_pump.max_power", "30 kW"
    ),
    "one joint, bang-bang": _one_joint,
    "one joint, 300 points": _many_points,
    **{name: (lambda tmp, make=make: make()) for name, make in SWEEP.items()},
}


@pytest.mark.parametrize("name", sorted(CROSS_CHECK))
def test_toppra_gives_the_same_profile_and_durations(name: str, tmp_path: Path) -> None:
    """hydrotraj's TOPP-RA and toppra's on the same rows: the same profile (toppra's LPs
    are within ~1e-4 of exact near the path's ends only, where the motion spends little
    time), the same durations before and after the re-check, to 1e-6."""
    case = CROSS_CHECK[name](tmp_path)
    uniform = api.check(case, case.task.durations_s[0])
    ours, theirs = (
        optimize_path(
            case.plant, case.params, case.path(), uniform, case.task.sample_rate_hz, solver=solver
        )
        for solver in ("topp_ra", "toppra")
    )
    assert ours.feasible and theirs.feasible, (ours.reason, theirs.reason)
    assert ours.profile.solver == "topp_ra" and theirs.profile.solver == "toppra"
    raw = [GridTimeLaw(run.profile.grid, run.profile.x).duration_s for run in (ours, theirs)]
    assert raw[0] == pytest.approx(raw[1], rel=1e-6)
    assert ours.duration_s == pytest.approx(theirs.duration_s, rel=1e-6)
    x, x_toppra = ours.profile.x, theirs.profile.x
    assert np.allclose(x, x_toppra, rtol=1e-4, atol=1e-6 * float(np.max(x_toppra)))
    assert ours.to_dict()["method"]["solver"].startswith("TOPP-RA (")
    assert theirs.to_dict()["method"]["solver"].startswith("toppra (")
