"""Sampled joint motion: a path traversed by a time law, or arrays given from outside.

:func:`sample` turns a :class:`~hydrotraj.motion.path.JointPath` and a time law into a
:class:`Trajectory` at the task's rate (every path-point instant included, both sides of every
instant where the acceleration jumps); :meth:`Trajectory.from_arrays` takes a motion made
elsewhere (a hand-written quintic, a time-optimal solver's). Either way the arrays are checked
once, here, so the evaluation can trust them.

Shapes: t (N,); q, qd, qdd (N, n_ind); knots (P,); waypoints (P, n_ind).
"""

from __future__ import annotations

import itertools
import math
import numbers
from dataclasses import dataclass

import numpy as np

from hydrotraj.errors import DomainError
from hydrotraj.motion.path import JointPath
from hydrotraj.motion.timelaw import TimeLaw

MIN_SAMPLES_PER_SEGMENT = 50
"""However low the rate, each segment gets this many intervals: peaks between samples are
then within ~0.05 % for the smooth profiles."""

MAX_SAMPLES = 200_000
"""Samples one run may have: 100 000 take ~210 MB (340 MB with joint wrenches, for --out)."""

MIN_SEGMENT_S = 1e-3
"""No segment between path points may be shorter (s)."""


class TrajectoryError(DomainError):
    """Arrays that are not a trajectory (shapes, order, non-finite values)."""


class SamplingError(DomainError):
    """A duration that cannot be sampled: ``field`` is ``timing`` or ``trajectory.sample_rate``."""


@dataclass(frozen=True, eq=False)
class Trajectory:
    """Sampled motion of the independent joints.

    Attributes:
        t: (N,) sample instants in s, non-decreasing, from 0; an instant where the
            acceleration jumps (trapezoidal blends) appears twice, for its left and right
            limits.
        q, qd, qdd: (N, n_ind) positions (rad or m), rates and accelerations.
        knots: (P,) path-point instants in s.
        point_names: (P,) path-point names.
        waypoints: (P, n_ind) joint positions at the path points (the IK solutions).
        label: how the motion was made, for reports (``"cubic-via"``, ``"given"``).
        load_com_m: the load's centre of mass its path was planned for (None: given from
            elsewhere); an evaluation with another refuses it, since its load would miss
            the path points.
        notes: what planning it chose that the verdict should say (a path point with
            several solutions).
    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    knots: np.ndarray
    point_names: tuple[str, ...]
    waypoints: np.ndarray
    label: str = "given"
    load_com_m: tuple[float, float, float] | None = None
    notes: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        _check_arrays(self)
        for name in ("t", "q", "qd", "qdd", "knots", "waypoints"):
            getattr(self, name).setflags(write=False)

    def __repr__(self) -> str:
        return (
            f"<Trajectory {self.label!r}: {len(self.t)} samples over {self.duration_s:g} s, "
            f"{self.n} joints, points {', '.join(self.point_names)}>"
        )

    @property
    def duration_s(self) -> float:
        return float(self.t[-1] - self.t[0])

    @property
    def n(self) -> int:
        """Number of independent joints."""
        return self.q.shape[1]

    @classmethod
    def from_arrays(
        cls,
        t: np.ndarray,
        q: np.ndarray,
        qd: np.ndarray,
        qdd: np.ndarray,
        knots: np.ndarray | None = None,
        point_names: tuple[str, ...] | None = None,
        label: str = "given",
    ) -> Trajectory:
        """A trajectory made elsewhere; knots default to its first and last instants.

        Raises:
            TrajectoryError: shapes that do not agree, t not non-decreasing, non-finite values.
        """
        t = _float_array(t, "t", 1)
        q = _float_array(q, "q", 2)
        if knots is None:
            knots = np.array([t[0], t[-1]]) if len(t) else np.zeros(2)
        knots = _float_array(knots, "knots", 1)
        names = point_names or tuple(f"P{i}" for i in range(len(knots)))
        if len(t) and len(q) == len(t) and q.ndim == 2:
            waypoints = np.array([q[np.argmin(np.abs(t - k))] for k in knots])
        else:
            waypoints = np.zeros((len(knots), q.shape[1] if q.ndim == 2 else 0))
        return cls(
            t,
            q,
            _float_array(qd, "qd", 2),
            _float_array(qdd, "qdd", 2),
            knots,
            names,
            waypoints,
            label,
        )


def _float_array(values: object, name: str, ndim: int) -> np.ndarray:
    """A copy of ``values`` as a float array of ``ndim`` dimensions (complex refused)."""
    if np.iscomplexobj(values):
        raise TrajectoryError(name, "expected real numbers, found complex ones")
    try:
        array = np.array(values, dtype=float)
    except (TypeError, ValueError):
        raise TrajectoryError(
            name, f"expected an array of real numbers, found {type(values).__name__}"
        ) from None
    if array.ndim != ndim:
        shape = "(N,)" if ndim == 1 else "(N, n)"
        raise TrajectoryError(name, f"expected shape {shape}, found {array.shape}")
    return array


def _check_arrays(traj: Trajectory) -> None:
    t = traj.t
    if t.ndim != 1 or len(t) < 2:
        raise TrajectoryError("t", f"expected at least two instants (N,), found shape {t.shape}")
    for name in ("q", "qd", "qdd"):
        array = getattr(traj, name)
        if array.ndim != 2 or array.shape[0] != len(t):
            raise TrajectoryError(name, f"expected shape ({len(t)}, n), found {array.shape}")
        if array.shape != traj.q.shape:
            raise TrajectoryError(
                name, f"expected the shape of q {traj.q.shape}, found {array.shape}"
            )
    if traj.knots.ndim != 1 or len(traj.knots) != len(traj.point_names) or len(traj.knots) < 2:
        raise TrajectoryError("knots", "expected at least two path-point instants, one per name")
    for name in ("t", "q", "qd", "qdd", "knots"):
        if not np.all(np.isfinite(getattr(traj, name))):
            raise TrajectoryError(name, "contains values that are not finite (nan or inf)")
    if np.any(np.diff(t) < 0):
        raise TrajectoryError("t", "instants must not decrease")
    if t[0] != 0.0:
        raise TrajectoryError("t", f"must start at 0 s, found {t[0]:g} s")
    slack = 1e-12 * max(1.0, float(t[-1]))  # a stretched copy may end a few ulp early
    if traj.knots[0] < t[0] or traj.knots[-1] > t[-1] + slack or np.any(np.diff(traj.knots) <= 0):
        raise TrajectoryError("knots", "path-point instants must increase and lie within t")


def segment_sample_counts(knots: np.ndarray, sample_rate_hz: float) -> np.ndarray:
    """(P − 1,) sampling intervals per segment: the rate, but no fewer than the minimum."""
    spans = np.diff(np.asarray(knots, dtype=float))
    counts = np.ceil(spans * sample_rate_hz - 1e-9)
    return np.maximum(counts, MIN_SAMPLES_PER_SEGMENT)


def sample_times(knots: np.ndarray, sample_rate_hz: float) -> np.ndarray:
    """(N,) instants at no less than ``sample_rate_hz`` in every segment, knots included."""
    pieces = []
    counts = segment_sample_counts(knots, sample_rate_hz).astype(int)
    for (start, end), count in zip(itertools.pairwise(knots), counts, strict=True):
        pieces.append(np.linspace(start, end, count + 1)[:-1])
    pieces.append(knots[-1:])
    return np.concatenate(pieces)


def with_jumps(t: np.ndarray, jumps: np.ndarray) -> np.ndarray:
    """Samples ``t`` plus each interior jump instant twice (its left and right limits).

    A sample within round-off of a jump (1e-9 of the duration) is that jump, not a third
    sample beside it.
    """
    inner = jumps[(jumps > t[0]) & (jumps < t[-1])]
    tolerance = 1e-9 * max(1.0, float(t[-1] - t[0]))
    nearest = np.clip(np.searchsorted(t, inner), 1, len(t) - 1)
    close = np.minimum(np.abs(t[nearest] - inner), np.abs(t[nearest - 1] - inner)) <= tolerance
    keep = np.ones(len(t), dtype=bool)
    for jump in inner[close]:
        keep &= np.abs(t - jump) > tolerance
    return np.sort(np.concatenate([t[keep], inner, inner]))


def sample_count(knots: np.ndarray, sample_rate_hz: float, jumps: int = 0) -> int:
    """Number of samples :func:`sample` takes at these path-point instants (s)."""
    return int(np.sum(segment_sample_counts(knots, sample_rate_hz))) + 1 + 2 * jumps


def check_sampling(
    knots: np.ndarray,
    sample_rate_hz: float,
    count: int | None = None,
    jumps: int = 0,
    min_segment_s: float = MIN_SEGMENT_S,
) -> None:
    """Refuse path-point instants that are degenerate or would need too many samples.

    ``min_segment_s``: the shortest segment allowed (a motion sampled at instants given by a
    solver may pass path points closer than a task's timing may place them).

    Raises:
        SamplingError: a segment shorter than :data:`MIN_SEGMENT_S` (field ``timing``), or
            more than :data:`MAX_SAMPLES` samples (field ``trajectory.sample_rate``).
    """
    rate = sample_rate_hz
    if isinstance(rate, bool) or not isinstance(rate, numbers.Real) or not 1.0 <= rate <= 1e5:
        raise SamplingError(
            "trajectory.sample_rate",
            f"expected a rate between 1 Hz and 100 000 Hz, found {rate!r:.40}",
        )
    duration = float(knots[-1] - knots[0])
    shortest = float(np.min(np.diff(knots))) if np.all(np.isfinite(knots)) else math.nan
    if not (shortest >= min_segment_s and shortest > 0):
        raise SamplingError(
            "timing",
            f"a total duration of {duration:g} s leaves a segment of {shortest:.3g} s; "
            f"each segment needs at least {min_segment_s * 1e3:g} ms",
        )
    counts = segment_sample_counts(knots, sample_rate_hz)
    count = int(np.sum(counts)) + 1 + 2 * jumps if count is None else count
    if count > MAX_SAMPLES:
        at_minimum = bool(np.all(counts <= MIN_SAMPLES_PER_SEGMENT))
        hint = "shorten the duration" if at_minimum else "lower the sample rate or the duration"
        raise SamplingError(
            "trajectory.sample_rate",
            f"{duration:g} s at {sample_rate_hz:g} Hz gives {count:,} samples; at most "
            f"{MAX_SAMPLES:,} are supported ({hint})",
        )


def sample(
    path: JointPath,
    law: TimeLaw,
    sample_rate_hz: float = 200.0,
    t: np.ndarray | None = None,
    label: str | None = None,
    min_segment_s: float = MIN_SEGMENT_S,
) -> Trajectory:
    """The path traversed by the time law, sampled at ``sample_rate_hz`` (or at ``t``; then
    path points may be as close as ``min_segment_s``).

    Raises:
        SamplingError: see :func:`check_sampling`.
    """
    knots = law.instants(path.fractions)
    jumps = np.union1d(law.instants(path.jumps), law.jump_instants())
    if t is None:
        check_sampling(knots, sample_rate_hz, jumps=len(jumps))
        t = sample_times(knots, sample_rate_hz)
        if len(jumps):
            # Sampled on both sides of every jump, the peaks are caught whatever the rate.
            t = with_jumps(t, jumps)
    else:
        t = _float_array(t, "t", 1)
        slack = 1e-12 * max(1.0, law.duration_s)
        if len(t) and (np.min(t) < 0.0 or np.max(t) > law.duration_s + slack):
            raise TrajectoryError(
                "t", f"instants must lie within [0, {law.duration_s:g}] s, the motion's duration"
            )
        check_sampling(knots, sample_rate_hz, len(t), min_segment_s=min_segment_s)
    s, sd, sdd = law.at(t)
    q, dq, ddq = path.evaluate(s)
    qd = dq * sd[:, None]
    qdd = ddq * (sd * sd)[:, None] + dq * sdd[:, None]
    names = path.point_names or _names(len(knots))
    label = label or path.profile
    return Trajectory(
        t, q, qd, qdd, knots, names, path.waypoints, label, path.load_com_m, path.notes
    )


def _names(count: int) -> tuple[str, ...]:
    return tuple(f"P{i}" for i in range(count))
