"""The pipeline as a whole: the same machine described twice, and the result objects."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from hydrotraj import pipeline

DATA = Path(__file__).parent / "data"
EXAMPLE = Path(pipeline.__file__).parent / "examples" / "loader_crane"


@pytest.fixture(scope="module")
def dh_case() -> pipeline.Case:
    return pipeline.load_case(None, None)


def test_urdf_and_dh_descriptions_give_the_same_verdicts(dh_case: pipeline.Case) -> None:
    urdf_case = pipeline.load_case(DATA / "loader_crane_urdf.yaml", EXAMPLE / "task.yaml")
    np.testing.assert_allclose(urdf_case.waypoints, dh_case.waypoints, atol=1e-9)
    for duration in (6.0, 10.0):
        a, b = pipeline.evaluate(urdf_case, duration), pipeline.evaluate(dh_case, duration)
        assert a.verdict.feasible == b.verdict.feasible
        assert [(m.limit, m.component) for m in a.verdict.margins] == [
            (m.limit, m.component) for m in b.verdict.margins
        ]
        np.testing.assert_allclose(
            [m.worst_ratio for m in a.verdict.margins],
            [m.worst_ratio for m in b.verdict.margins],
            rtol=1e-9,
        )
        np.testing.assert_allclose(a.dynamics.drive, b.dynamics.drive, rtol=1e-9, atol=1e-6)


def test_to_pandas_has_one_row_per_sample_and_si_columns(dh_case: pipeline.Case) -> None:
    run = pipeline.evaluate(dh_case, 6.0, wrenches=True)
    frame = run.to_pandas()
    assert len(frame) == len(run.t)
    assert frame["t"].iloc[-1] == pytest.approx(6.0)
    # The pump's flow column is the sum of its actuators' flows.
    fed = ["lift_cylinder", "jib_cylinder", "rotator_motor"]
    np.testing.assert_allclose(
        frame["flow.main_pump"], frame[[f"flow.{a}" for a in fed]].sum(axis=1)
    )
    # drive = Gᵀ tau: the boom drive carries the pantograph's reaction, tau_boom − tau_level.
    np.testing.assert_allclose(frame["drive.boom"], frame["tau.boom"] - frame["tau.level"])


@pytest.mark.parametrize("profile", ["cubic-via", "quintic", "trapezoidal"])
def test_every_profile_runs_and_passes_through_the_path_points(profile: str) -> None:
    case = pipeline.with_profile(pipeline.load_case(None, None), profile)
    assert case.task.trajectory.profile == profile
    run = pipeline.evaluate(case, 10.0)
    knots = np.searchsorted(run.t, run.trajectory.knots)
    np.testing.assert_allclose(run.trajectory.q[knots], case.waypoints, atol=1e-12)
    assert run.verdict.duration_s == 10.0
