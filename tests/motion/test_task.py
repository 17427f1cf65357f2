"""A Task made in Python holds the bounds the task file's schema holds: a motion timed
outside them is not the task and must be refused, not judged."""

from __future__ import annotations

import math

import pytest

from hydrotraj.motion.task import Target, Task, TaskError

POINTS = (Target("S", (5.5, -2.0, -0.8)), Target("E", (2.0, 3.2, 1.0)))


def _task(**changes) -> Task:
    args = {"name": "t", "targets": POINTS, "fractions": (0.0, 1.0), "durations_s": (6.0,)}
    return Task(**(args | changes))


@pytest.mark.parametrize(
    ("changes", "field", "words"),
    [
        ({"blend_fraction": math.nan}, "trajectory.blend_fraction", "(0, 0.5]"),
        ({"blend_fraction": 5.0}, "trajectory.blend_fraction", "(0, 0.5]"),
        ({"fractions": (0.0, math.nan)}, "timing.fractions", "0 first and 1 last"),
        ({"fractions": (0.0, 1.5)}, "timing.fractions", "0 first and 1 last"),
        ({"fractions": (0.2, 1.0)}, "timing.fractions", "0 first and 1 last"),
        ({"durations_s": (-1.0,)}, "timing.durations", "positive durations"),
        ({"durations_s": (math.nan,)}, "timing.durations", "positive durations"),
        ({"durations_s": ()}, "timing.durations", "positive durations"),
        ({"sample_rate_hz": 0.0}, "trajectory.sample_rate", "positive sample rate"),
        ({"branch": (("jib", "up"),)}, "ik.branch.jib", "positive or negative"),
    ],
)  # fmt: skip
def test_a_task_out_of_bounds_is_refused(changes: dict, field: str, words: str) -> None:
    with pytest.raises(TaskError, match=words.replace("(", r"\(").replace(")", r"\)")) as caught:
        _task(**changes)
    assert caught.value.field == field


def test_fractions_must_increase() -> None:
    three = (*POINTS[:1], Target("M", (3.8, 0.5, 2.4)), POINTS[1])
    with pytest.raises(TaskError, match="strictly increasing"):
        _task(targets=three, fractions=(0.0, 0.0, 1.0))


@pytest.mark.parametrize(
    "target",
    [
        lambda: Target("S", (1.0, 2.0)),
        lambda: Target("S", (1.0, 2.0, math.nan)),
        lambda: Target("S", (1.0, 2.0, 3.0), yaw=math.inf),
        lambda: Target("S", joints=(("boom", math.nan),)),
    ],
)
def test_a_path_point_must_be_three_finite_numbers(target) -> None:
    with pytest.raises(TaskError, match="path point S"):
        target()


def test_a_task_in_bounds_is_kept_as_given() -> None:
    task = _task(profile="trapezoidal", blend_fraction=0.5, branch=(("jib", "negative"),))
    assert task.fractions == (0.0, 1.0) and task.blend_fraction == 0.5
