"""The one-joint arm and the six-joint crane of tests/data/machines/ through the command line,
end to end, and the static columns of the time series it writes; ``hydrotraj --version``.

Each machine is run once, in a subprocess (``check ... --json --out DIR``); the tests read its
JSON and its CSV. Expected numbers: the one-joint arm's torque and pressure by hand (see
tests/test_machines.py), the six-joint crane's static joint forces from Pinocchio's
``computeGeneralizedGravity`` on the case's loaded model and from the reference RNEA, its
lever arms and pressures from tests/hand_model.py.
"""

from __future__ import annotations

import importlib.metadata
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pinocchio as pin
import pytest
from hand_model import MACHINES, hand_machine, one_joint_pressure, one_joint_torque, read, si

from hydrotraj import api

HYDROTRAJ = [sys.executable, "-m", "hydrotraj"]
CYLINDERS_6 = ["mast_cylinder", "lift_cylinder", "jib_cylinder", "tilt_cylinder"]
MOTORS_6 = ["slew_motor", "rotator_motor"]


def run(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([*HYDROTRAJ, *args], capture_output=True, text=True, timeout=300)


def _checked(result: subprocess.CompletedProcess[str]) -> dict:
    assert result.returncode == 0, result.stderr[-2000:]
    assert "Traceback" not in result.stderr
    return json.loads(result.stdout)


@pytest.fixture(scope="module")
def one_joint(tmp_path_factory: pytest.TempPathFactory) -> tuple[dict, Path]:
    """The arm's task with the quintic profile: at rest without acceleration at t = 0."""
    out = tmp_path_factory.mktemp("one") / "out"
    result = run(
        "check", str(MACHINES / "arm_1dof.yaml"), str(MACHINES / "arm_1dof_task.yaml"),
        "--json", "--out", str(out), "--profile", "quintic", "--no-figures",
    )  # fmt: skip
    return _checked(result), out


@pytest.fixture(scope="module")
def six_joint(tmp_path_factory: pytest.TempPathFactory) -> tuple[dict, Path]:
    out = tmp_path_factory.mktemp("six") / "out"
    result = run(
        "check", str(MACHINES / "crane_6dof.yaml"), str(MACHINES / "crane_6dof_task.yaml"),
        "--json", "--out", str(out),
    )  # fmt: skip
    return _checked(result), out


def _csv(out: Path, duration: str) -> pd.DataFrame:
    return pd.read_csv(out / duration / "timeseries.csv")


def test_one_joint_arm_checks_end_to_end(one_joint: tuple[dict, Path]) -> None:
    doc, out = one_joint
    assert [r["duration_s"] for r in doc["runs"]] == [1.5, 4.0]
    for r in doc["runs"]:
        assert r["feasible"] is True
        assert r["profile"] == "quintic"
        assert r["notes"] == []
        assert set(r["margins"]) == {"boom", "boom_motor", "pump"}
        points = r["path_points"]
        assert list(points) == ["low", "high"]
        assert points["low"]["q"]["boom"] == pytest.approx(0.0, abs=1e-9)
        assert points["high"]["q"]["boom"] == pytest.approx(math.pi / 3, abs=1e-9)
        folder = out / f"{r['duration_s']:g}s"
        frame = _csv(out, folder.name)
        assert len(frame) == r["samples"]
        assert frame["t"].iloc[-1] == pytest.approx(r["duration_s"])
        assert json.loads((folder / "verdict.json").read_text())["feasible"] is True
    assert (out / "report.html").is_file()


def test_one_joint_csv_pressures_by_hand(one_joint: tuple[dict, Path]) -> None:
    """pressure = 2π |I q̈ + m g r cos q| / (i D η_m), pressure_static the same without I q̈:
    equal where the arm rests (the quintic's first sample), apart elsewhere."""
    _, out = one_joint
    frame = _csv(out, "4s")
    q, qd, qdd = frame["q.boom"], frame["qd.boom"], frame["qdd.boom"]
    assert "force_static.boom_motor" not in frame  # a motor has no rod force
    np.testing.assert_allclose(frame["tau.boom"], one_joint_torque(q, qdd), rtol=1e-9)
    np.testing.assert_allclose(
        frame["tau_static.boom"], one_joint_torque(q, np.zeros(len(q))), rtol=1e-9
    )
    np.testing.assert_allclose(
        frame["pressure.boom_motor"], one_joint_pressure(one_joint_torque(q, qdd)), rtol=1e-9
    )
    np.testing.assert_allclose(
        frame["pressure_static.boom_motor"],
        one_joint_pressure(one_joint_torque(q, np.zeros(len(q)))),
        rtol=1e-9,
    )
    assert qd.iloc[0] == 0.0 and qdd.iloc[0] == 0.0
    assert frame["pressure_static.boom_motor"].iloc[0] == frame["pressure.boom_motor"].iloc[0]
    moving = np.abs(qdd) > 0.1
    assert moving.sum() > 10
    assert np.all(
        np.abs(frame["pressure.boom_motor"] - frame["pressure_static.boom_motor"])[moving] > 1e3
    )


def test_six_joint_crane_checks_end_to_end(six_joint: tuple[dict, Path]) -> None:
    doc, out = six_joint
    assert [(r["duration_s"], r["feasible"]) for r in doc["runs"]] == [(6.0, False), (12.0, True)]
    names = ["slew", "mast", "boom", "jib", "tilt", "rotator"]
    given = {p["name"]: p["joints"] for p in read("crane_6dof_task.yaml")["path"]}
    for r in doc["runs"]:
        assert list(r["path_points"]) == ["A", "B", "C"]
        for point, joints in given.items():
            q = r["path_points"][point]["q"]
            assert list(q) == names
            assert [q[j] for j in names] == pytest.approx([si(joints[j]) for j in names])
        assert set(r["margins"]) >= {*names, *CYLINDERS_6, *MOTORS_6, "main_pump", "slew_pump"}
        assert r["notes"] == []
        folder = out / f"{r['duration_s']:g}s"
        assert len(_csv(out, folder.name)) == r["samples"]
        assert sorted(p.name for p in folder.glob("*.png"))  # figures drawn for six joints
    six = doc["runs"][0]
    assert ("pump_flow", "main_pump") in {(v["limit"], v["component"]) for v in six["violations"]}
    assert 6.0 < six["shortest_duration_s"] < 12.0
    assert (out / "report.html").is_file()


def test_six_joint_csv_has_static_columns_for_every_actuator(six_joint: tuple[dict, Path]) -> None:
    _, out = six_joint
    columns = set(_csv(out, "12s").columns)
    for name in CYLINDERS_6:
        assert {f"force.{name}", f"force_static.{name}", f"pressure_static.{name}"} <= columns
    for name in MOTORS_6:
        assert f"pressure_static.{name}" in columns
        assert f"force_static.{name}" not in columns


@pytest.mark.parametrize("duration", ["6s", "12s"])
def test_six_joint_static_columns_are_gravity_alone(
    six_joint: tuple[dict, Path], duration: str
) -> None:
    """At the first sample (the quintic at rest, no acceleration) static equals dynamic; at
    every tenth sample the static joint forces are Pinocchio's generalized gravity on the
    loaded model (and the reference RNEA's), the static rod forces that over the lever arm,
    the static pressures from those by the hand formulas."""
    _, out = six_joint
    frame = _csv(out, duration)
    case = api.load_case(MACHINES / "crane_6dof.yaml", MACHINES / "crane_6dof_task.yaml")
    loaded = case.plant.loaded_model(case.params.load)
    data = loaded.model.createData()
    hand = hand_machine("crane_6dof.yaml", "crane_6dof_task.yaml")
    names = hand.names
    first = frame.iloc[0]
    assert all(first[f"qd.{j}"] == 0.0 and first[f"qdd.{j}"] == 0.0 for j in names)
    for name in CYLINDERS_6:
        assert first[f"force_static.{name}"] == pytest.approx(first[f"force.{name}"], rel=1e-12)
    for name in CYLINDERS_6 + MOTORS_6:
        assert first[f"pressure_static.{name}"] == pytest.approx(
            first[f"pressure.{name}"], rel=1e-12
        )
    joint_of = {a["name"]: a["joint"] for a in hand.machine["actuators"]}
    for i in range(0, len(frame), 10):
        row = frame.iloc[i]
        q = np.array([row[f"q.{j}"] for j in names])
        gravity = pin.computeGeneralizedGravity(loaded.model, data, q)
        static = np.array([row[f"tau_static.{j}"] for j in names])
        np.testing.assert_allclose(static, gravity, rtol=1e-9, atol=1e-6)
        np.testing.assert_allclose(static, hand.tau_static(q), rtol=1e-9, atol=1e-6)
        for name in CYLINDERS_6:
            k = names.index(joint_of[name])
            force = gravity[k] / hand.cylinder_lever(name, q)
            assert row[f"force_static.{name}"] == pytest.approx(force, rel=1e-7)
            assert row[f"pressure_static.{name}"] == pytest.approx(
                hand.cylinder_pressure(name, force), rel=1e-7
            )
        for name in MOTORS_6:
            k = names.index(joint_of[name])
            assert row[f"pressure_static.{name}"] == pytest.approx(
                hand.motor_pressure(name, gravity[k]), rel=1e-9, abs=1e-3
            )
    # Moving, the dynamic part shows: static and dynamic differ somewhere.
    assert np.max(np.abs(frame["force.lift_cylinder"] - frame["force_static.lift_cylinder"])) > 10


def test_version_is_the_installed_packages() -> None:
    result = run("--version")
    assert result.returncode == 0, result.stderr
    assert result.stdout == f"hydrotraj {importlib.metadata.version('hydrotraj')}\n"
    assert result.stderr == ""
