"""Dynamics stage: hydrotraj's batched inverse dynamics against Pinocchio and RTB.

Over N = 1 000 and 10 000 samples of the example trajectory (the task's first duration,
instants ``np.linspace(0, T, N)``), in one process and one run:

- hydrotraj ``dynamics.inverse_dynamics`` (wrenches=False: tau, its static part and the
  drive forces; and wrenches=True as a separate row),
- (a) a bare Python loop of ``pinocchio.rnea`` over the same samples, the practical limit;
  also the loop that returns the same outputs as the stage (``rnea`` +
  ``computeGeneralizedGravity``, and ``data.f`` for the wrenches),
- (b) roboticstoolbox-python's ``DHRobot.rne`` on the same robot written as a modified-DH
  model (the 800 kg pallet folded into the last link by the parallel-axis theorem), with
  no motor inertia or friction; and its pure-Python ``rne_python`` as information,
- the raw batched ``pinocchio.rneaInParallel`` (one RNEA pass), the floor under the stage.

All of them must give the same torques (max |Δ| / max |tau| ≤ 1e-9) before anything is timed.

Run: ``.venv/bin/python benchmarks/bench_dynamics.py [--repeats 15] [--json out.json]``.
RTB is the ``bench`` extra: ``pip install -e '.[bench]'``.
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pinocchio as pin

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _harness import (
    Goal,
    Stats,
    console,
    fmt_spread,
    fmt_time,
    goal_table,
    measure,
    measure_interleaved,
    parse_args,
    print_machine,
    titled_table,
    write_goals,
)

from hydrotraj.api import Case, load_case
from hydrotraj.files import build
from hydrotraj.physics.dynamics import inverse_dynamics

SIZES = (1_000, 10_000)
TOLERANCE = 1e-9
STAGE = "hydrotraj inverse_dynamics, wrenches=False"
STAGE_W = "hydrotraj inverse_dynamics, wrenches=True"
STAGE_2T = "hydrotraj inverse_dynamics, wrenches=False, threads=2"
PIN_RAW = "pinocchio rneaInParallel, 1 batched pass (tau only)"
PIN_LOOP = "(a) loop pinocchio.rnea (tau only)"
PIN_LOOP_SAME = "loop rnea + computeGeneralizedGravity (= stage outputs)"
PIN_LOOP_W = "loop rnea + data.f + gravity (= wrenches=True outputs)"
RTB_C = "(b) RTB DHRobot.rne (tau only)"
RTB_PY = "RTB DHRobot.rne_python (pure Python, tau only)"


# --------------------------------------------------------------------------------------------
# Samples


def samples(case: Case, duration: float, n: int) -> tuple[np.ndarray, ...]:
    """(N, nq) q, qd, qdd of the example trajectory at N evenly spaced instants."""
    traj = case.trajectory(duration, t=np.linspace(0.0, duration, n))
    coupling = case.plant.coupling
    return coupling.full(traj.q), coupling.full_rate(traj.qd), coupling.full_rate(traj.qdd)


# --------------------------------------------------------------------------------------------
# The same robot in roboticstoolbox-python


def _box_inertia(mass: float, box: tuple[float, float, float]) -> np.ndarray:
    a, b, c = box
    return mass / 12.0 * np.diag([b * b + c * c, a * a + c * c, a * a + b * b])


def _inertia(body) -> np.ndarray:
    """Inertia about the com, from the box (computed here) or the file's tensor."""
    return _box_inertia(body.mass, body.box) if body.box is not None else body.inertia_matrix()


def _about(com_to: np.ndarray, mass: float, inertia: np.ndarray, com: np.ndarray) -> np.ndarray:
    """Parallel-axis theorem: inertia about ``com_to`` of a body with its com at ``com``."""
    d = com - com_to
    return inertia + mass * (d @ d * np.eye(3) - np.outer(d, d))


def rtb_robot(case: Case):
    """The example crane as an RTB modified-DH robot, the load folded into the last link.

    Built from the machine file's DH table and bodies (not from the Pinocchio model), so the
    torque check is also a check of hydrotraj's model building. RTB's gravity is the
    gravitational acceleration in the world frame (default [0, 0, -9.81] for z up:
    ``rne_python`` starts from vd = -gravity), which is what the machine file gives.
    """
    import roboticstoolbox as rtb

    spec = build.example_machine_spec()
    assert spec.dh is not None and spec.dh.convention == "modified"
    rows = spec.dh.joints
    load = build.example_task_spec().load
    assert case.plant.load_link == rows[-1].body.name, "the load must sit on the last link"
    links = []
    for k, row in enumerate(rows):
        assert row.type == "revolute"
        mass, com, inertia = row.body.mass, np.asarray(row.body.com, float), _inertia(row.body)
        if k == len(rows) - 1:  # fold the pallet in
            load_com = np.asarray(load.com, float)
            total = mass + load.mass
            joint_com = (mass * com + load.mass * load_com) / total
            inertia = _about(joint_com, mass, inertia, com) + _about(
                joint_com, load.mass, _inertia(load), load_com
            )
            mass, com = total, joint_com
        links.append(
            rtb.RevoluteMDH(
                a=row.a,
                alpha=row.alpha,
                d=row.d,
                offset=row.offset,
                m=mass,
                r=com,
                I=inertia,
                Jm=0.0,  # no motor inertia
                G=1.0,
                B=0.0,  # no viscous friction
                Tc=[0.0, 0.0],  # no Coulomb friction
            )
        )
    return rtb.DHRobot(links, name="loader crane + pallet", gravity=spec.gravity_vector())


def rtb_c_path(robot) -> tuple[bool, Callable[[], int]]:
    """Whether RTB's compiled frne is available, and a counter of fallbacks to rne_python."""
    try:
        from roboticstoolbox.robot import frne as frne_module

        available = bool(getattr(frne_module, "_C_AVAILABLE", True))
    except ImportError:
        available = False
    calls = [0]
    python_rne = robot.rne_python

    def counting(*args, **kwargs):
        calls[0] += 1
        return python_rne(*args, **kwargs)

    robot.rne_python = counting  # rne() falls back through self.rne_python
    return available, lambda: calls[0]


# --------------------------------------------------------------------------------------------
# The candidates


def pinocchio_loops(model: pin.Model, coupling) -> dict[str, Callable]:
    data = model.createData()
    njoints = model.njoints

    def tau_only(q, qd, qdd):
        tau = np.empty_like(q)
        for i in range(len(q)):
            tau[i] = pin.rnea(model, data, q[i], qd[i], qdd[i])
        return tau

    def same_outputs(q, qd, qdd):
        tau, static = np.empty_like(q), np.empty_like(q)
        for i in range(len(q)):
            tau[i] = pin.rnea(model, data, q[i], qd[i], qdd[i])
            static[i] = pin.computeGeneralizedGravity(model, data, q[i])
        return tau, static, coupling.drive(tau), coupling.drive(static)

    def with_wrenches(q, qd, qdd):
        n, nv = q.shape
        tau, static, wrench = np.empty_like(q), np.empty_like(q), np.empty((n, nv, 6))
        for i in range(n):
            tau[i] = pin.rnea(model, data, q[i], qd[i], qdd[i])
            f = data.f
            for j in range(1, njoints):
                wrench[i, j - 1] = f[j].vector
            static[i] = pin.computeGeneralizedGravity(model, data, q[i])
        return tau, static, coupling.drive(tau), coupling.drive(static), wrench

    return {"tau": tau_only, "same": same_outputs, "wrenches": with_wrenches}


def rnea_in_parallel(model: pin.Model) -> Callable:
    pool = pin.ModelPool(model, 1)

    def run(q, qd, qdd):
        out = np.empty((model.nv, len(q)))
        pin.rneaInParallel(1, pool, q.T, qd.T, qdd.T, out)
        return out.T

    return run


def rel_error(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))


# --------------------------------------------------------------------------------------------


def main() -> None:
    args = parse_args(__doc__.splitlines()[0])
    print_machine("Machine")
    case = load_case(None, None)
    duration = case.task.durations_s[0]
    plant, load = case.plant, case.params.load
    coupling, model = plant.coupling, plant.loaded_model(load).model
    loops = pinocchio_loops(model, coupling)
    raw = rnea_in_parallel(model)
    try:
        robot = rtb_robot(case)
        c_available, python_calls = rtb_c_path(robot)
    except ImportError:
        robot = None
        console.print(
            "[yellow]roboticstoolbox-python is not installed: RTB rows skipped "
            "(pip install -e '.[bench]')[/]"
        )

    rne_fallbacks = 0  # rne() calls that went through rne_python instead of C

    # ---- the same torques first
    q, qd, qdd = samples(case, duration, max(SIZES))
    ht = inverse_dynamics(plant, load, q, qd, qdd, wrenches=True)
    ht_plain = inverse_dynamics(plant, load, q, qd, qdd, wrenches=False)
    ref_tau, ref_static, _, _, ref_wrench = loops["wrenches"](q, qd, qdd)
    checks = [
        ("hydrotraj tau (wrenches=False) vs pinocchio.rnea loop", ht_plain.tau, ref_tau),
        ("hydrotraj tau (wrenches=True) vs pinocchio.rnea loop", ht.tau, ref_tau),
        ("hydrotraj tau_static vs computeGeneralizedGravity", ht_plain.tau_static, ref_static),
        ("hydrotraj drive vs Gᵀ·tau of the loop", ht_plain.drive, coupling.drive(ref_tau)),
        ("hydrotraj wrenches vs pinocchio data.f", ht.wrenches, ref_wrench),
        ("rneaInParallel vs pinocchio.rnea loop", raw(q, qd, qdd), ref_tau),
    ]
    if robot is not None:
        before = python_calls()
        checks.append(("RTB rne vs pinocchio.rnea loop", robot.rne(q, qd, qdd), ref_tau))
        rne_fallbacks += python_calls() - before
        head = slice(0, 200)
        checks.append(
            (
                "RTB rne_python vs pinocchio.rnea loop (first 200 samples)",
                robot.rne_python(q[head], qd[head], qdd[head]),
                ref_tau[head],
            )
        )
    check_table = titled_table(
        f"Same torques? {max(SIZES)} samples of the {duration:g} s example, "
        f"max |Δ| / max |reference|, tolerance {TOLERANCE:g}",
        "comparison",
        "relative difference",
    )
    check_table.add_column("ok")
    all_agree = True
    for name, value, reference in checks:
        err = rel_error(np.asarray(value), reference)
        ok = err <= TOLERANCE
        all_agree &= ok
        check_table.add_row(name, f"{err:.1e}", "[green]yes[/]" if ok else "[bold red]NO[/]")
    console.print(check_table)
    if not all_agree:
        console.print("[bold red]the torques disagree: timings below compare different things[/]")

    # ---- timings
    stats: dict[int, dict[str, Stats]] = {}
    for n in SIZES:
        q, qd, qdd = samples(case, duration, n)
        candidates: dict[str, Callable[[], object]] = {
            STAGE: lambda q=q, qd=qd, qdd=qdd: inverse_dynamics(
                plant, load, q, qd, qdd, wrenches=False
            ),
            STAGE_W: lambda q=q, qd=qd, qdd=qdd: inverse_dynamics(
                plant, load, q, qd, qdd, wrenches=True
            ),
            # Information: the machine has 2 cores.
            STAGE_2T: lambda q=q, qd=qd, qdd=qdd: inverse_dynamics(
                plant, load, q, qd, qdd, wrenches=False, threads=2
            ),
            PIN_RAW: lambda q=q, qd=qd, qdd=qdd: raw(q, qd, qdd),
            PIN_LOOP: lambda q=q, qd=qd, qdd=qdd: loops["tau"](q, qd, qdd),
            PIN_LOOP_SAME: lambda q=q, qd=qd, qdd=qdd: loops["same"](q, qd, qdd),
            PIN_LOOP_W: lambda q=q, qd=qd, qdd=qdd: loops["wrenches"](q, qd, qdd),
        }
        if robot is not None:
            candidates[RTB_C] = lambda q=q, qd=qd, qdd=qdd: robot.rne(q, qd, qdd)
        before = python_calls() if robot is not None else 0
        stats[n] = measure_interleaved(candidates, repeats=args.repeats, warmup=3)
        rne_fallbacks += (python_calls() - before) if robot is not None else 0
        if robot is not None and n == min(SIZES):
            stats[n][RTB_PY] = measure(
                lambda q=q, qd=qd, qdd=qdd: robot.rne_python(q, qd, qdd), repeats=3, warmup=1
            )

    for n in SIZES:
        table = titled_table(
            f"Inverse dynamics over N = {n:,} samples ({duration:g} s example, "
            f"1 thread unless said, median of {args.repeats}, round-robin)",
            "implementation",
            "median",
            "IQR",
            "µs / sample",
            "÷ stage",
            "÷ wrenches=True",
        )
        stage, stage_w = stats[n][STAGE].median, stats[n][STAGE_W].median
        for name, s in stats[n].items():
            table.add_row(
                name,
                fmt_time(s.median),
                fmt_spread(s) if s.repeats >= 4 else f"n={s.repeats}",
                f"{s.median / n * 1e6:.2f}",
                f"{s.median / stage:.2f}",
                f"{s.median / stage_w:.2f}",
            )
        console.print(table)

    # ---- goals
    goals = []
    for n in SIZES:
        s = stats[n]
        ratio = s[STAGE].median / s[PIN_LOOP].median
        same = s[STAGE].median / s[PIN_LOOP_SAME].median
        goals.append(
            Goal(
                f"N={n:,}: stage ÷ bare pinocchio.rnea loop",
                f"{ratio:.2f}×",
                "≤ 1.5×",
                ratio <= 1.5 and all_agree,
                f"stage does 2 RNEA passes; ÷ loop with the same outputs: {same:.2f}×",
            )
        )
    for n in SIZES:
        s = stats[n]
        if robot is None:
            goals.append(Goal(f"N={n:,}: RTB rne ÷ stage", "-", "≥ 5×", None, "RTB missing"))
            continue
        speedup = s[RTB_C].median / s[STAGE].median
        raw_speedup = s[RTB_C].median / s[PIN_RAW].median
        threaded = s[RTB_C].median / s[STAGE_2T].median
        goals.append(
            Goal(
                f"N={n:,}: RTB rne ÷ stage",
                f"{speedup:.2f}×",
                "≥ 5×",
                speedup >= 5 and all_agree,
                f"RTB ÷ stage on 2 threads: {threaded:.2f}×; "
                f"RTB ÷ 1 raw rneaInParallel pass: {raw_speedup:.2f}×",
            )
        )
    console.print(goal_table(goals, "Dynamics goals"))
    if robot is not None:
        path = "C (frne, whole trajectory in one call)" if c_available else "pure Python"
        if rne_fallbacks:
            path += f", but {rne_fallbacks} call(s) fell back to rne_python"
        console.print(f"RTB path used by rne(): {path}; RTB gravity = {robot.gravity.tolist()}")
    write_goals(args.json, "bench_dynamics", goals)


if __name__ == "__main__":
    main()
