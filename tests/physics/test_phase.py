"""The path dynamics (three batched RNEA passes) against the verdict's own physics: at any
path speed and acceleration, drive = a s̈ + b ṡ² + c and flow = (flow at ṡ = 1)·ṡ."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from hydrotraj import api
from hydrotraj.motion.trajectory import Trajectory
from hydrotraj.physics.phase import path_dynamics
from hydrotraj.physics.state import demand_along

DATA = Path(__file__).parents[1] / "data"
CASES = {
    "example": (None, None),
    "four-bar": (DATA / "fourbar" / "machine.yaml", DATA / "fourbar" / "task.yaml"),
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_drive_is_affine_in_path_acceleration_and_squared_speed(name: str) -> None:
    case = api.load_case(*CASES[name])
    path = case.path()
    s = np.linspace(0.0, 1.0, 101)
    q, dq, ddq = path.evaluate(s)
    pd = path_dynamics(case.plant, case.params, s, q, dq, ddq)
    rng = np.random.default_rng(7)
    speed = rng.uniform(0.0, 0.8, len(s))
    accel = rng.uniform(-0.5, 0.5, len(s))
    motion = Trajectory.from_arrays(
        s, q, dq * speed[:, None], ddq * (speed**2)[:, None] + dq * accel[:, None]
    )
    state = demand_along(case.plant, case.params, motion)
    drive = pd.a * accel[:, None] + pd.b * (speed**2)[:, None] + pd.c
    scale = np.max(np.abs(state.dynamics.drive))
    assert np.allclose(drive, state.dynamics.drive, rtol=0, atol=1e-10 * scale)
    for actuator, unit in pd.unit.items():
        assert np.allclose(unit.flow * speed, state.actuators[actuator].flow, rtol=1e-12)
    for pump, flow in pd.pump_flow.items():
        assert np.allclose(flow * speed, state.pumps[pump].flow, rtol=1e-12)
