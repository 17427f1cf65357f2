"""The shortest feasible duration of a motion under uniform time scaling.

Stretching a trajectory by k (t -> k t) keeps its path and gives rates / k and accelerations
/ k², so every drive force is static + dynamic / k² and every flow / k. Each limit
gives the smallest k from which it holds on the reference samples (:meth:`Limit.scale_bound`,
closed form where it can be); the largest of them is the factor. A fresh trajectory at k·T is
sampled at other instants and can show a peak ~1e-4 higher between the reference samples, so
the duration is then re-checked at the task's own sampling and stretched by the worst ratio
found until it passes: the duration reported is one a user can type back and get FEASIBLE.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from hydrotraj.achieved import achieved_motion
from hydrotraj.evaluation import evaluate
from hydrotraj.limits import Limit
from hydrotraj.motion.given import stretched
from hydrotraj.motion.path import JointPath
from hydrotraj.motion.timelaw import TimeLaw
from hydrotraj.motion.trajectory import (
    MAX_SAMPLES,
    MIN_SEGMENT_S,
    Trajectory,
    sample,
    sample_count,
)
from hydrotraj.plant.params import Params
from hydrotraj.plant.plant import Plant
from hydrotraj.result import Result

RECHECKS = 8
"""Stretches tried at most before the re-check gives up."""


@dataclass(frozen=True)
class Shortest:
    """The shortest feasible duration (s) and what sets it; None with the reason if there is
    none (or none could be confirmed)."""

    duration_s: float | None
    reason: str


def scale_factor(limits: Sequence[Limit]) -> tuple[float, str]:
    """Smallest k from which every limit holds on these samples stretched by k.

    Geometric limits first (no k helps them), then the monotone ones (closed forms), then the
    others, each searched from the factor found so far. Returns (inf, why) when no k works.
    """
    order = sorted(limits, key=lambda x: (not x.geometric, not x.monotone))
    k, reason = 0.0, "no limit depends on the speed along this path"
    for limit in order:
        bound = limit.scale_bound(k)
        if math.isinf(bound.k):
            return math.inf, bound.reason
        if bound.k > k * (1 + 1e-9):
            k, reason = bound.k, bound.reason
    return k, reason


def shortest_duration(
    plant: Plant,
    params: Params,
    path: JointPath,
    law: TimeLaw,
    sample_rate_hz: float,
    limits: Sequence[Limit],
) -> Shortest:
    """The shortest duration of ``path`` timed by ``law`` stretched uniformly, confirmed.

    ``limits`` are those of an evaluation of the path timed by ``law`` (any duration).
    """
    k, reason = scale_factor(limits)
    if math.isinf(k):
        return Shortest(None, reason)
    if k == 0.0:
        return Shortest(None, reason)
    duration = k * law.duration_s
    for _ in range(RECHECKS):
        candidate = law.scaled(duration / law.duration_s)
        knots = candidate.instants(path.fractions)
        count = sample_count(knots, sample_rate_hz, len(path.jumps))
        if count > MAX_SAMPLES or float(np.min(np.diff(knots))) < MIN_SEGMENT_S:
            return Shortest(duration, f"{reason} (not re-checked: outside the sampling bounds)")
        result = evaluate(plant, params, sample(path, candidate, sample_rate_hz))
        if result.verdict.feasible:
            return Shortest(duration, reason)
        worst = max(v.worst_ratio for v in result.verdict.violations)
        duration *= min(max(worst, 1 + 1e-6), 1.01)
    return Shortest(None, f"{reason}; no stretched duration passed a re-check")


def check_path(
    plant: Plant,
    params: Params,
    path: JointPath,
    law: TimeLaw,
    sample_rate_hz: float,
    *,
    shortest: bool = True,
    wrenches: bool = False,
) -> Result:
    """``path`` timed by ``law``: sampled at ``sample_rate_hz``, evaluated (with the motion a
    saturated load-sensing pump gives, :mod:`hydrotraj.achieved`), and with ``shortest`` its
    shortest feasible duration under uniform time scaling in the verdict (confirmed, see
    :func:`shortest_duration`): what every driver asks of one path.

    Args:
        wrenches: also compute the (N, nv, 6) joint reaction wrenches (about 4× the cost).
    """
    result = evaluate(plant, params, sample(path, law, sample_rate_hz), wrenches=wrenches)
    achieved = achieved_motion(plant, result, path, law)
    if achieved is not None:
        result = dataclasses.replace(result, achieved=achieved)
    if not shortest:
        return result
    found = shortest_duration(plant, params, path, law, sample_rate_hz, result.limits)
    return result.with_verdict(result.verdict.with_shortest(found.duration_s, found.reason))


def shortest_of_given(
    plant: Plant, params: Params, trajectory: Trajectory, limits: Sequence[Limit]
) -> Shortest:
    """The shortest duration of a given motion's samples stretched uniformly, confirmed on
    the stretched samples themselves (exact: t -> k t, rates / k, accelerations / k²).

    ``limits`` are those of an evaluation of ``trajectory``.
    """
    k, reason = scale_factor(limits)
    if math.isinf(k) or k == 0.0:
        return Shortest(None, reason)
    for _ in range(RECHECKS):
        result = evaluate(plant, params, stretched(trajectory, k))
        if result.verdict.feasible:
            return Shortest(k * trajectory.duration_s, reason)
        worst = max(v.worst_ratio for v in result.verdict.violations)
        k *= min(max(worst, 1 + 1e-6), 1.01)
    return Shortest(None, f"{reason}; no stretched duration passed a re-check")
