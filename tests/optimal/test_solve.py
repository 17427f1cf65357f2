"""The confirmation of a time-optimal profile: both dense re-checks judge it, and a law that
fails either is stretched until both pass (never reported as it came from the solver)."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
import pytest

from hydrotraj import api, limits
from hydrotraj.case import Case
from hydrotraj.evaluation import evaluate
from hydrotraj.limits import Limit, ScaleBound
from hydrotraj.motion.timelaw import GridTimeLaw
from hydrotraj.optimal.solve import (
    DENSE_PER_SEGMENT,
    OFFSET_PER_SEGMENT,
    PRE_STRETCH,
    Profile,
    confirmed,
    dense_times,
    dense_trajectory,
)
from hydrotraj.physics.state import PlantState
from hydrotraj.plant.plant import Plant


@pytest.fixture(scope="module")
def profile(example_case: Case) -> Profile:
    """The solver's profile of the example (before any re-check)."""
    return api.optimize(example_case).profile


def test_a_profile_too_fast_is_stretched_until_both_rechecks_pass(
    example_case: Case, profile: Profile
) -> None:
    """The profile 4 % too fast in ṡ² (2 % in speed): the first re-check fails at the pump's
    flow, the law is stretched by the limits' factor (about 2 %) and the reported result, at
    the first re-check's instants, passes."""
    fast = dataclasses.replace(profile, x=profile.x * 1.04)
    case = example_case
    found = confirmed(case.plant, case.params, case.path(), fast, case.task.sample_rate_hz)
    assert found.law is not None and found.result is not None
    assert found.stretch == pytest.approx(1.02, abs=0.005)
    assert found.result.verdict.feasible
    assert found.rechecks == 3  # the first failed, then both passed
    segments = len(profile.grid) - 1
    # The reported result is the first re-check: 20 instants a segment and both sides of
    # every interior grid instant, plus the end.
    assert len(found.result.t) == DENSE_PER_SEGMENT * segments + (segments - 1) + 1
    unstretched = GridTimeLaw(fast.grid, fast.x).duration_s
    assert found.law.duration_s == pytest.approx(unstretched * found.stretch, rel=1e-12)


@dataclass(frozen=True, eq=False)
class _Moment(Limit):
    """A limit exceeded in one moment only (``AT``, set by the test) and held 1 % slower:
    what a limit that peaks between the first re-check's instants looks like to it."""

    kind: ClassVar[str] = "moment"
    title: ClassVar[str] = "moment"
    AT: ClassVar[float] = -1.0

    @classmethod
    def collect(cls, plant: Plant, state: PlantState) -> list[Limit]:
        hit = np.abs(state.t - cls.AT) < 1e-9
        return [cls("test", None, np.where(hit, 1.5, 0.5))]

    def scale_bound(self, floor: float) -> ScaleBound:
        return ScaleBound(1.01 if np.max(self.ratio) > 1 else 0.0, "the moment")

    def demand_text(self, sample: int) -> str:
        return f"{self.ratio[sample]:.1f}"

    def capacity_text(self, sample: int) -> str:
        return "1"


def test_a_limit_exceeded_only_between_the_first_instants_is_caught_by_the_second(
    example_case: Case, profile: Profile, monkeypatch: pytest.MonkeyPatch
) -> None:
    case = example_case
    law = GridTimeLaw(profile.grid, profile.x).scaled(PRE_STRETCH)
    first = dense_times(law)
    second = dense_times(law, OFFSET_PER_SEGMENT, 0.25)
    middle = second[len(second) // 2]
    assert np.min(np.abs(first - middle)) > 1e-6  # the first re-check never samples it
    monkeypatch.setattr(_Moment, "AT", float(middle))
    monkeypatch.setattr(limits, "LIMIT_KINDS", (*limits.LIMIT_KINDS, _Moment))
    path, rate = case.path(), case.task.sample_rate_hz
    # As the test means it: the first re-check passes, the second does not.
    assert evaluate(case.plant, case.params, dense_trajectory(path, law, rate)).verdict.feasible
    second_run = evaluate(case.plant, case.params, dense_trajectory(path, law, rate, 0.25, 10))
    assert [v.limit for v in second_run.verdict.violations] == ["moment"]

    found = confirmed(case.plant, case.params, path, profile, rate)
    assert found.law is not None
    assert found.stretch == pytest.approx(PRE_STRETCH * 1.01, rel=1e-6)
    assert found.rechecks == 4
